<AssignmentCoordination Series="UXTASK">
    <CoordinatedAutomationRequestID>100000</CoordinatedAutomationRequestID>
    <PlanningState>
        <PlanningState Series="UXTASK">
            <EntityID>2</EntityID>
            <PlanningPosition>
                <Location3D Series="CMASI">
                    <Latitude>35.0229587</Latitude>
                    <Longitude>-117.589039</Longitude>
                    <Altitude>300.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </PlanningPosition>
            <PlanningHeading>0.0</PlanningHeading>
        </PlanningState>
    </PlanningState>
</AssignmentCoordination>
