<?xml version="1.0" encoding="UTF-8"?>
<!-- ImpactPointSearch: at a point of interest with a standoff, and at a loiter point inside a keep-out zone. Written by tools/gen_task_scenarios.py. -->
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
        <Message MessageFileName="KeepInZone_1.xml" SendTime_ms="140"/>
        <Message MessageFileName="KeepOutZone_2.xml" SendTime_ms="150"/>
        <Message MessageFileName="OperatingRegion_100.xml" SendTime_ms="160"/>
        <Message MessageFileName="PointOfInterest_7.xml" SendTime_ms="170"/>
        <Message MessageFileName="ImpactPointSearchTask_11.xml" SendTime_ms="180"/>
        <Message MessageFileName="ImpactPointSearchTask_12.xml" SendTime_ms="190"/>
        <Message MessageFileName="AutomationRequest_0.xml" SendTime_ms="5000"/>
    </Service>
</UxAS>
