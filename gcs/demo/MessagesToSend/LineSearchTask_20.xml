<LineSearchTask Series="CMASI">
    <TaskID>20</TaskID>
    <Label>creek</Label>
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
            <Latitude>45.3000044</Latitude>
            <Longitude>-121.7212607</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>45.3072026</Latitude>
            <Longitude>-121.7085071</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>45.3045033</Latitude>
            <Longitude>-121.6919275</Longitude>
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
