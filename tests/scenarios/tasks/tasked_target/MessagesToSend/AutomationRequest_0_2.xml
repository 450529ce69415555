<AutomationRequest Series="CMASI">
    <EntityList>
        <int64>3</int64>
        <int64>4</int64>
    </EntityList>
    <TaskList>
        <int64>31</int64>
        <int64>32</int64>
    </TaskList>
    <TaskRelationships/>
    <OperatingRegion>100</OperatingRegion>
    <RedoAllTasks>true</RedoAllTasks>
</AutomationRequest>
