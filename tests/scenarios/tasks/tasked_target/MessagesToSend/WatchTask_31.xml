<WatchTask Series="IMPACT">
    <TaskID>31</TaskID>
    <Label>watch</Label>
    <EligibleEntities>
        <int64>3</int64>
    </EligibleEntities>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <WatchedEntityID>10</WatchedEntityID>
</WatchTask>
