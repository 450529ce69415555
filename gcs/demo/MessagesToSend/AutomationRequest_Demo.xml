<AutomationRequest Series="CMASI">
    <EntityList>
        <int64>1</int64>
        <int64>2</int64>
        <int64>3</int64>
    </EntityList>
    <TaskList>
        <int64>10</int64>
        <int64>11</int64>
        <int64>20</int64>
        <int64>30</int64>
    </TaskList>
    <TaskRelationships>|(.(p20 p30) p10 p11)</TaskRelationships>
    <OperatingRegion>200</OperatingRegion>
    <RedoAllTasks>false</RedoAllTasks>
</AutomationRequest>
