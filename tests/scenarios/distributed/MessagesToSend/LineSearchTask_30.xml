<LineSearchTask Series="CMASI">
    <TaskID>30</TaskID>
    <Label>ridge</Label>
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
            <Latitude>35.0725344</Latitude>
            <Longitude>-117.6274025</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.0770413</Latitude>
            <Longitude>-117.6164415</Longitude>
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
