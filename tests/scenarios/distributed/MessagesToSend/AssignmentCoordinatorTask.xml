<AssignmentCoordinatorTask Series="UXTASK">
    <TaskID>10000</TaskID>
    <Label>coordinator</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
</AssignmentCoordinatorTask>
