<PointSearchTask Series="CMASI">
    <TaskID>10</TaskID>
    <Label>hut</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <SearchLocation>
        <Location3D Series="CMASI">
            <Latitude>45.3395948</Latitude>
            <Longitude>-121.7161593</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </SearchLocation>
    <StandoffDistance>0.0</StandoffDistance>
    <ViewAngleList/>
</PointSearchTask>
