<EscortTask Series="IMPACT">
    <TaskID>32</TaskID>
    <Label>ahead</Label>
    <EligibleEntities>
        <int64>1</int64>
    </EligibleEntities>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <SupportedEntityID>10</SupportedEntityID>
    <RouteID>40</RouteID>
    <PrescribedWaypoints/>
    <StandoffDistance>500.0</StandoffDistance>
</EscortTask>
