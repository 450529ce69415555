<AutomationRequest Series="CMASI">
    <EntityList>
        <int64>1</int64>
        <int64>2</int64>
    </EntityList>
    <TaskList>
        <int64>21</int64>
    </TaskList>
    <TaskRelationships/>
    <OperatingRegion>100</OperatingRegion>
    <RedoAllTasks>true</RedoAllTasks>
</AutomationRequest>
