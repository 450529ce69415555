<AngledAreaSearchTask Series="IMPACT">
    <TaskID>22</TaskID>
    <Label>field</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <SearchAreaID>9</SearchAreaID>
    <SweepAngle>30.0</SweepAngle>
    <StartPoint/>
</AngledAreaSearchTask>
