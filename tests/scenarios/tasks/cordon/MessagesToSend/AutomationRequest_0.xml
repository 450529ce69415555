<AutomationRequest Series="CMASI">
    <EntityList>
        <int64>61</int64>
        <int64>62</int64>
    </EntityList>
    <TaskList>
        <int64>36</int64>
    </TaskList>
    <TaskRelationships/>
    <OperatingRegion>0</OperatingRegion>
    <RedoAllTasks>true</RedoAllTasks>
</AutomationRequest>
