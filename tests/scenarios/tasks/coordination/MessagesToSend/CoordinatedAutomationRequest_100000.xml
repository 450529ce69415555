<CoordinatedAutomationRequest Series="UXTASK">
    <RequestID>100000</RequestID>
    <MaximumResponseTime>10000</MaximumResponseTime>
    <OriginalRequest>
        <AutomationRequest Series="CMASI">
            <EntityList>
                <int64>1</int64>
                <int64>2</int64>
            </EntityList>
            <TaskList>
                <int64>51</int64>
                <int64>52</int64>
            </TaskList>
            <TaskRelationships/>
            <OperatingRegion>100</OperatingRegion>
            <RedoAllTasks>true</RedoAllTasks>
        </AutomationRequest>
    </OriginalRequest>
    <PlanningStates/>
</CoordinatedAutomationRequest>
