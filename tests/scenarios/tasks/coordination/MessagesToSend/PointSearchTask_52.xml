<PointSearchTask Series="CMASI">
    <TaskID>52</TaskID>
    <Label>tank</Label>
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
            <Latitude>35.0635206</Latitude>
            <Longitude>-117.5725975</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </SearchLocation>
    <StandoffDistance>0.0</StandoffDistance>
    <ViewAngleList/>
</PointSearchTask>
