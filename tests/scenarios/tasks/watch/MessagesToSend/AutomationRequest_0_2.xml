<AutomationRequest Series="CMASI">
    <EntityList>
        <int64>2</int64>
        <int64>3</int64>
    </EntityList>
    <TaskList>
        <int64>33</int64>
    </TaskList>
    <TaskRelationships/>
    <OperatingRegion>100</OperatingRegion>
    <RedoAllTasks>true</RedoAllTasks>
</AutomationRequest>
