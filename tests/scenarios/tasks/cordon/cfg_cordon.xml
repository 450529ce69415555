<?xml version="1.0" encoding="UTF-8"?>
<!-- CordonTask: two ground vehicles close the roads leaving a circle, on an OSM road grid. Written by tools/gen_task_scenarios.py. -->
<UxAS EntityID="100" FormatVersion="1.0" EntityType="Aircraft">
    <Service Type="TaskManagerService"/>
    <Service Type="AutomationRequestValidatorService" MaxResponseTime_ms="60000"/>
    <Service Type="SensorManagerService"/>
    <Service Type="RouteAggregatorService"/>
    <Service Type="RoutePlannerVisibilityService" MinimumWaypointSeparation_m="50.0"/>
    <Service Type="AssignmentTreeBranchBoundService" CostFunction="MINMAX"/>
    <Service Type="PlanBuilderService" AssignmentStartPointLead_m="50.0"/>
    <Service Type="OsmPlannerService" OsmFile="roads.osm"/>
    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">
        <Message MessageFileName="GroundVehicleConfiguration_61.xml" SendTime_ms="100"/>
        <Message MessageFileName="GroundVehicleState_61.xml" SendTime_ms="110"/>
        <Message MessageFileName="GroundVehicleConfiguration_62.xml" SendTime_ms="120"/>
        <Message MessageFileName="GroundVehicleState_62.xml" SendTime_ms="130"/>
        <Message MessageFileName="CordonTask_36.xml" SendTime_ms="140"/>
        <Message MessageFileName="AutomationRequest_0.xml" SendTime_ms="5000"/>
    </Service>
</UxAS>
