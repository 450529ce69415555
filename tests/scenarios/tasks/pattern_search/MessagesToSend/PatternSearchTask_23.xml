<PatternSearchTask Series="IMPACT">
    <TaskID>23</TaskID>
    <Label>spiral</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <SearchLocationID>20</SearchLocationID>
    <SearchLocation/>
    <Pattern>Spiral</Pattern>
    <Extent>300.0</Extent>
</PatternSearchTask>
