<?xml version="1.0" encoding="UTF-8"?>
<!-- Flown end to end: ImpactLineSearch, AngledAreaSearch, PatternSearch, Watch, Escort and Rendezvous. Written by tools/gen_task_scenarios.py. -->
<UxAS EntityID="100" FormatVersion="1.0" EntityType="Aircraft">
    <Service Type="TaskManagerService"/>
    <Service Type="AutomationRequestValidatorService" MaxResponseTime_ms="60000"/>
    <Service Type="SensorManagerService"/>
    <Service Type="RouteAggregatorService"/>
    <Service Type="RoutePlannerVisibilityService" MinimumWaypointSeparation_m="50.0"/>
    <Service Type="AssignmentTreeBranchBoundService" CostFunction="MINMAX"/>
    <Service Type="PlanBuilderService" AssignmentStartPointLead_m="50.0"/>
    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">
        <Message MessageFileName="AirVehicleConfiguration_1.xml" SendTime_ms="100"/>
        <Message MessageFileName="AirVehicleState_1.xml" SendTime_ms="110"/>
        <Message MessageFileName="AirVehicleConfiguration_2.xml" SendTime_ms="120"/>
        <Message MessageFileName="AirVehicleState_2.xml" SendTime_ms="130"/>
        <Message MessageFileName="AirVehicleConfiguration_3.xml" SendTime_ms="140"/>
        <Message MessageFileName="AirVehicleState_3.xml" SendTime_ms="150"/>
        <Message MessageFileName="AirVehicleConfiguration_4.xml" SendTime_ms="160"/>
        <Message MessageFileName="AirVehicleState_4.xml" SendTime_ms="170"/>
        <Message MessageFileName="AirVehicleConfiguration_5.xml" SendTime_ms="180"/>
        <Message MessageFileName="AirVehicleState_5.xml" SendTime_ms="190"/>
        <Message MessageFileName="AirVehicleConfiguration_6.xml" SendTime_ms="200"/>
        <Message MessageFileName="AirVehicleState_6.xml" SendTime_ms="210"/>
        <Message MessageFileName="AirVehicleConfiguration_10.xml" SendTime_ms="220"/>
        <Message MessageFileName="AirVehicleState_10.xml" SendTime_ms="230"/>
        <Message MessageFileName="KeepInZone_1.xml" SendTime_ms="240"/>
        <Message MessageFileName="KeepOutZone_2.xml" SendTime_ms="250"/>
        <Message MessageFileName="OperatingRegion_100.xml" SendTime_ms="260"/>
        <Message MessageFileName="LineOfInterest_8.xml" SendTime_ms="270"/>
        <Message MessageFileName="ImpactLineSearchTask_21.xml" SendTime_ms="280"/>
        <Message MessageFileName="AreaOfInterest_9.xml" SendTime_ms="290"/>
        <Message MessageFileName="AngledAreaSearchTask_22.xml" SendTime_ms="300"/>
        <Message MessageFileName="PointOfInterest_20.xml" SendTime_ms="310"/>
        <Message MessageFileName="PatternSearchTask_23.xml" SendTime_ms="320"/>
        <Message MessageFileName="WatchTask_31.xml" SendTime_ms="330"/>
        <Message MessageFileName="EscortTask_32.xml" SendTime_ms="340"/>
        <Message MessageFileName="RendezvousTask_41.xml" SendTime_ms="350"/>
        <Message MessageFileName="AutomationRequest_0.xml" SendTime_ms="5000"/>
        <Message MessageFileName="AutomationRequest_0_2.xml" SendTime_ms="6000"/>
        <Message MessageFileName="AutomationRequest_0_3.xml" SendTime_ms="7000"/>
    </Service>
</UxAS>
