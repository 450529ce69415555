<EscortTask Series="IMPACT">
    <TaskID>32</TaskID>
    <Label>escort</Label>
    <EligibleEntities>
        <int64>4</int64>
    </EligibleEntities>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <SupportedEntityID>10</SupportedEntityID>
    <RouteID>0</RouteID>
    <PrescribedWaypoints/>
    <StandoffDistance>300.0</StandoffDistance>
</EscortTask>
