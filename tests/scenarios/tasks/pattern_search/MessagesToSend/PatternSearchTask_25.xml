<PatternSearchTask Series="IMPACT">
    <TaskID>25</TaskID>
    <Label>sweep</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <SearchLocationID>0</SearchLocationID>
    <SearchLocation>
        <Location3D Series="CMASI">
            <Latitude>35.0770413</Latitude>
            <Longitude>-117.5616365</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </SearchLocation>
    <Pattern>Sweep</Pattern>
    <Extent>400.0</Extent>
</PatternSearchTask>
