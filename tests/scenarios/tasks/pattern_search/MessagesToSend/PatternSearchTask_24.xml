<PatternSearchTask Series="IMPACT">
    <TaskID>24</TaskID>
    <Label>sector</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <SearchLocationID>21</SearchLocationID>
    <SearchLocation/>
    <Pattern>Sector</Pattern>
    <Extent>400.0</Extent>
</PatternSearchTask>
