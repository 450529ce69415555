<?xml version="1.0" encoding="UTF-8"?>
<!-- Distributed cooperation, node 1000 (node 2000 runs cfg_2000.xml): the coordinated request is planned once both vehicles' planning states are in. Give gcs run the network device lo to keep ZRE on loopback. Written by tools/gen_distributed_scenario.py. -->
<UxAS EntityID="1000" FormatVersion="1.0" EntityType="Aircraft">
    <Bridge Type="LmcpObjectNetworkZeroMqZyreBridge" NetworkDevice="eth0">
        <SubscribeToExternalMessage MessageType="afrl.cmasi.AirVehicleState"/>
        <SubscribeToExternalMessage MessageType="uxas.messages.task.AssignmentCoordination"/>
    </Bridge>
    <Bridge Type="LmcpObjectNetworkTcpBridge" TcpAddress="tcp://127.0.0.1:9800" Server="FALSE" ConsiderSelfGenerated="TRUE">
        <SubscribeToMessage MessageType="afrl.cmasi.MissionCommand"/>
        <SubscribeToMessage MessageType="afrl.cmasi.LineSearchTask"/>
        <SubscribeToMessage MessageType="afrl.impact.ImpactLineSearchTask"/>
        <SubscribeToMessage MessageType="afrl.impact.AngledAreaSearchTask"/>
        <SubscribeToMessage MessageType="afrl.cmasi.AreaSearchTask"/>
        <SubscribeToMessage MessageType="afrl.cmasi.VehicleActionCommand"/>
        <SubscribeToMessage MessageType="afrl.cmasi.KeepInZone"/>
        <SubscribeToMessage MessageType="afrl.cmasi.KeepOutZone"/>
    </Bridge>
    <Service Type="Test_SimulationTime"/>
    <Service Type="TaskManagerService"/>
    <Service Type="AutomationRequestValidatorService" MaxResponseTime_ms="60000"/>
    <Service Type="SensorManagerService"/>
    <Service Type="RouteAggregatorService"/>
    <Service Type="RoutePlannerVisibilityService" MinimumWaypointSeparation_m="50.0"/>
    <Service Type="AssignmentTreeBranchBoundService" CostFunction="MINMAX"/>
    <Service Type="PlanBuilderService" AssignmentStartPointLead_m="50.0"/>
    <Service Type="WaypointPlanManagerService" VehicleID="1000" NumberWaypointsToServe="1000" NumberWaypointsOverlap="5" DefaultLoiterRadius_m="250" AddLoiterToEndOfSegments="FALSE" AddLoiterToEndOfMission="FALSE" LoopBackToFirstTask="FALSE"/>
    <Service Type="SendMessagesService" PathToMessageFiles="MessagesToSend/">
        <Message MessageFileName="AirVehicleConfiguration_V1000.xml" SendTime_ms="50"/>
        <Message MessageFileName="AirVehicleConfiguration_V2000.xml" SendTime_ms="60"/>
        <Message MessageFileName="AirVehicleState_V1000.xml" SendTime_ms="70"/>
        <Message MessageFileName="AirVehicleState_V2000.xml" SendTime_ms="80"/>
        <Message MessageFileName="KeepOutZone_10.xml" SendTime_ms="200"/>
        <Message MessageFileName="KeepOutZone_11.xml" SendTime_ms="210"/>
        <Message MessageFileName="OperatingRegion_100.xml" SendTime_ms="240"/>
        <Message MessageFileName="AreaOfInterest_100.xml" SendTime_ms="300"/>
        <Message MessageFileName="LineOfInterest_101.xml" SendTime_ms="310"/>
        <Message MessageFileName="AreaSearchTask_50.xml" SendTime_ms="400"/>
        <Message MessageFileName="AngledAreaSearchTask_51.xml" SendTime_ms="410"/>
        <Message MessageFileName="ImpactLineSearchTask_21.xml" SendTime_ms="490"/>
        <Message MessageFileName="LineSearchTask_20.xml" SendTime_ms="500"/>
        <Message MessageFileName="LineSearchTask_30.xml" SendTime_ms="510"/>
        <Message MessageFileName="AssignmentCoordinatorTask.xml" SendTime_ms="1000"/>
        <Message MessageFileName="CoordinatedAutomationRequest.xml" SendTime_ms="5000"/>
    </Service>
</UxAS>
