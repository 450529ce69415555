<?xml version="1.0" encoding="UTF-8"?>
<!-- RendezvousTask: two aircraft 8 km and 4.7 km away arrive at their meeting states together. Written by tools/gen_task_scenarios.py. -->
<UxAS EntityID="100" FormatVersion="1.0" EntityType="Aircraft">
    <Service Type="TaskManagerService"/>
    <Service Type="AutomationRequestValidatorService" MaxResponseTime_ms="60000"/>
    <Service Type="SensorManagerService"/>
    <Service Type="RouteAggregatorService"/>
    <Service Type="RoutePlannerVisibilityService" MinimumWaypointSeparation_m="50.0"/>
    <Service Type="AssignmentTreeBranchBoundService" CostFunction="MINMAX"/>
    <Service Type="PlanBuilderService" AssignmentStartPointLead_m="50.0"/>
    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">
        <Message MessageFileName="AirVehicleConfiguration_5.xml" SendTime_ms="100"/>
        <Message MessageFileName="AirVehicleState_5.xml" SendTime_ms="110"/>
        <Message MessageFileName="AirVehicleConfiguration_6.xml" SendTime_ms="120"/>
        <Message MessageFileName="AirVehicleState_6.xml" SendTime_ms="130"/>
        <Message MessageFileName="KeepInZone_1.xml" SendTime_ms="140"/>
        <Message MessageFileName="KeepOutZone_2.xml" SendTime_ms="150"/>
        <Message MessageFileName="OperatingRegion_100.xml" SendTime_ms="160"/>
        <Message MessageFileName="RendezvousTask_41.xml" SendTime_ms="170"/>
        <Message MessageFileName="AutomationRequest_0.xml" SendTime_ms="5000"/>
    </Service>
</UxAS>
