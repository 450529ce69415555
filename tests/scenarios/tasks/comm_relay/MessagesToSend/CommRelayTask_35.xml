<CommRelayTask Series="IMPACT">
    <TaskID>35</TaskID>
    <Label>relay</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <SupportedEntityID>10</SupportedEntityID>
    <DestinationLocation/>
    <TowerID>50</TowerID>
</CommRelayTask>
