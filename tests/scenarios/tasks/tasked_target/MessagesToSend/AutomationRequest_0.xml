<AutomationRequest Series="CMASI">
    <EntityList>
        <int64>10</int64>
    </EntityList>
    <TaskList>
        <int64>21</int64>
    </TaskList>
    <TaskRelationships/>
    <OperatingRegion>100</OperatingRegion>
    <RedoAllTasks>true</RedoAllTasks>
</AutomationRequest>
