<LineSearchTask Series="CMASI">
    <TaskID>20</TaskID>
    <Label>road</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <PointList>
        <Location3D Series="CMASI">
            <Latitude>35.0364794</Latitude>
            <Longitude>-117.6</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.042789</Latitude>
            <Longitude>-117.5934234</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.0472959</Latitude>
            <Longitude>-117.5956156</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </PointList>
    <ViewAngleList>
        <Wedge Series="CMASI">
            <AzimuthCenterline>0.0</AzimuthCenterline>
            <VerticalCenterline>-60.0</VerticalCenterline>
            <AzimuthExtent>0.0</AzimuthExtent>
            <VerticalExtent>0.0</VerticalExtent>
        </Wedge>
    </ViewAngleList>
    <UseInertialViewAngles>false</UseInertialViewAngles>
</LineSearchTask>
