<AutomationRequest Series="CMASI">
    <EntityList>
        <int64>5</int64>
        <int64>6</int64>
    </EntityList>
    <TaskList>
        <int64>41</int64>
    </TaskList>
    <TaskRelationships/>
    <OperatingRegion>100</OperatingRegion>
    <RedoAllTasks>true</RedoAllTasks>
</AutomationRequest>
