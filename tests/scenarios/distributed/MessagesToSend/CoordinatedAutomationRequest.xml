<CoordinatedAutomationRequest Series="UXTASK">
    <RequestID>100000</RequestID>
    <MaximumResponseTime>10000</MaximumResponseTime>
    <OriginalRequest>
        <AutomationRequest Series="CMASI">
            <EntityList>
                <int64>1000</int64>
                <int64>2000</int64>
            </EntityList>
            <TaskList>
                <int64>50</int64>
                <int64>51</int64>
                <int64>21</int64>
                <int64>20</int64>
                <int64>30</int64>
            </TaskList>
            <TaskRelationships/>
            <OperatingRegion>100</OperatingRegion>
            <RedoAllTasks>true</RedoAllTasks>
        </AutomationRequest>
    </OriginalRequest>
    <PlanningStates/>
</CoordinatedAutomationRequest>
