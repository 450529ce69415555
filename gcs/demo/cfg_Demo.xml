<?xml version="1.0" encoding="UTF-8"?>
<!-- The gcs demo: written by tools/gen_demo.py. -->
<UxAS EntityID="100" FormatVersion="1.0" EntityType="Aircraft">
    <Service Type="TaskManagerService"/>
    <Service Type="AutomationRequestValidatorService" MaxResponseTime_ms="15000"/>
    <Service Type="SensorManagerService"/>
    <Service Type="RouteAggregatorService"/>
    <Service Type="RoutePlannerVisibilityService" MinimumWaypointSeparation_m="50.0"/>
    <Service Type="AssignmentTreeBranchBoundService" CostFunction="MINMAX"/>
    <Service Type="PlanBuilderService" AssignmentStartPointLead_m="50.0"/>
    <Service Type="WaypointPlanManagerService" VehicleID="1" NumberWaypointsToServe="100" NumberWaypointsOverlap="3"/>
    <Service Type="WaypointPlanManagerService" VehicleID="2" NumberWaypointsToServe="100" NumberWaypointsOverlap="3"/>
    <Service Type="WaypointPlanManagerService" VehicleID="3" NumberWaypointsToServe="100" NumberWaypointsOverlap="3"/>
    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">
        <Message MessageFileName="AirVehicleConfiguration_V1.xml" SendTime_ms="110"/>
        <Message MessageFileName="AirVehicleState_V1.xml" SendTime_ms="120"/>
        <Message MessageFileName="AirVehicleConfiguration_V2.xml" SendTime_ms="130"/>
        <Message MessageFileName="AirVehicleState_V2.xml" SendTime_ms="140"/>
        <Message MessageFileName="AirVehicleConfiguration_V3.xml" SendTime_ms="150"/>
        <Message MessageFileName="AirVehicleState_V3.xml" SendTime_ms="160"/>
        <Message MessageFileName="KeepInZone_100.xml" SendTime_ms="170"/>
        <Message MessageFileName="KeepOutZone_101.xml" SendTime_ms="180"/>
        <Message MessageFileName="KeepOutZone_102.xml" SendTime_ms="190"/>
        <Message MessageFileName="OperatingRegion_200.xml" SendTime_ms="200"/>
        <Message MessageFileName="PointSearchTask_10.xml" SendTime_ms="210"/>
        <Message MessageFileName="PointSearchTask_11.xml" SendTime_ms="220"/>
        <Message MessageFileName="LineSearchTask_20.xml" SendTime_ms="230"/>
        <Message MessageFileName="AreaSearchTask_30.xml" SendTime_ms="240"/>
        <Message MessageFileName="AutomationRequest_Demo.xml" SendTime_ms="3000"/>
    </Service>
</UxAS>
