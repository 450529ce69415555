<RendezvousTask Series="UXTASK">
    <TaskID>41</TaskID>
    <Label>meet</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <NumberOfParticipants>2</NumberOfParticipants>
    <RendezvousStates>
        <PlanningState Series="UXTASK">
            <EntityID>5</EntityID>
            <PlanningPosition>
                <Location3D Series="CMASI">
                    <Latitude>35.0815482</Latitude>
                    <Longitude>-117.556156</Longitude>
                    <Altitude>300.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </PlanningPosition>
            <PlanningHeading>0.0</PlanningHeading>
        </PlanningState>
        <PlanningState Series="UXTASK">
            <EntityID>6</EntityID>
            <PlanningPosition>
                <Location3D Series="CMASI">
                    <Latitude>35.0815482</Latitude>
                    <Longitude>-117.5517716</Longitude>
                    <Altitude>300.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </PlanningPosition>
            <PlanningHeading>0.0</PlanningHeading>
        </PlanningState>
    </RendezvousStates>
</RendezvousTask>
