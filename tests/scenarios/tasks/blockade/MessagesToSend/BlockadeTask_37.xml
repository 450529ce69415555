<BlockadeTask Series="IMPACT">
    <TaskID>37</TaskID>
    <Label>block</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <BlockedEntityID>10</BlockedEntityID>
    <StandoffDistance>300.0</StandoffDistance>
    <NumberVehicles>2</NumberVehicles>
    <ProtectedLocation>
        <Location3D Series="CMASI">
            <Latitude>35.0680275</Latitude>
            <Longitude>-117.6</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </ProtectedLocation>
</BlockadeTask>
