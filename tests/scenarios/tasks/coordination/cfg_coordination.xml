<?xml version="1.0" encoding="UTF-8"?>
<!-- AssignmentCoordinatorTask: a CoordinatedAutomationRequest planned once both vehicles' planning states are in; a BatchSummaryRequest. Written by tools/gen_task_scenarios.py. -->
<UxAS EntityID="1" FormatVersion="1.0" EntityType="Aircraft">
    <Service Type="TaskManagerService"/>
    <Service Type="AutomationRequestValidatorService" MaxResponseTime_ms="60000"/>
    <Service Type="SensorManagerService"/>
    <Service Type="RouteAggregatorService"/>
    <Service Type="RoutePlannerVisibilityService" MinimumWaypointSeparation_m="50.0"/>
    <Service Type="AssignmentTreeBranchBoundService" CostFunction="MINMAX"/>
    <Service Type="PlanBuilderService" AssignmentStartPointLead_m="50.0"/>
    <Service Type="BatchSummaryService"/>
    <Service Type="AutomationDiagramDataService"/>
    <Service Type="Test_SimulationTime"/>
    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">
        <Message MessageFileName="AirVehicleConfiguration_1.xml" SendTime_ms="100"/>
        <Message MessageFileName="AirVehicleState_1.xml" SendTime_ms="110"/>
        <Message MessageFileName="AirVehicleConfiguration_2.xml" SendTime_ms="120"/>
        <Message MessageFileName="AirVehicleState_2.xml" SendTime_ms="130"/>
        <Message MessageFileName="KeepInZone_1.xml" SendTime_ms="140"/>
        <Message MessageFileName="KeepOutZone_2.xml" SendTime_ms="150"/>
        <Message MessageFileName="OperatingRegion_100.xml" SendTime_ms="160"/>
        <Message MessageFileName="PointSearchTask_51.xml" SendTime_ms="170"/>
        <Message MessageFileName="PointSearchTask_52.xml" SendTime_ms="180"/>
        <Message MessageFileName="AssignmentCoordinatorTask_10000.xml" SendTime_ms="190"/>
        <Message MessageFileName="CoordinatedAutomationRequest_100000.xml" SendTime_ms="5000"/>
        <Message MessageFileName="AssignmentCoordination_0.xml" SendTime_ms="6000"/>
        <Message MessageFileName="BatchSummaryRequest_7.xml" SendTime_ms="7000"/>
    </Service>
</UxAS>
