<PointSearchTask Series="CMASI">
    <TaskID>51</TaskID>
    <Label>well</Label>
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
            <Latitude>35.0590138</Latitude>
            <Longitude>-117.621922</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </SearchLocation>
    <StandoffDistance>0.0</StandoffDistance>
    <ViewAngleList/>
</PointSearchTask>
