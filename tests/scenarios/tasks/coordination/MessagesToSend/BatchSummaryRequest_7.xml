<BatchSummaryRequest Series="IMPACT">
    <RequestID>7</RequestID>
    <Vehicles>
        <int64>1</int64>
        <int64>2</int64>
    </Vehicles>
    <TaskList>
        <int64>51</int64>
        <int64>52</int64>
    </TaskList>
    <TaskRelationships/>
    <InterTaskPercentage/>
    <OperatingRegion>0</OperatingRegion>
</BatchSummaryRequest>
