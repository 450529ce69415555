"""Where every service type lives, so a scenario imports only the services it runs.

Keys are the UxAS type names a cfg ``<Service Type=…>`` uses and, for a task service, the LMCP
task type the TaskManager creates it for; values the module whose ``@register`` /
``@register_task`` registers it. ``SERVICE_TYPES`` (services/service.py) imports a module the
first time one of its names is looked up: most of a plan's start is imports, and a plan of point
searches has no use for the IMPACT tasks. tests/unit/test_service_catalog.py checks this table
against what the modules register.
"""

from __future__ import annotations

import importlib

MODULES: dict[str, str] = {
    "AssignmentTreeBranchBoundService": "services.assignment.service",
    "PlanBuilderService": "services.automation.plan_builder",
    "AutomationRequestValidatorService": "services.automation.validator",
    "AutomationDiagramDataService": "services.automation_diagram",
    "BatchSummaryService": "services.batch_summary",
    "RouteAggregatorService": "services.routing.aggregator",
    "OsmPlannerService": "services.routing.osm_planner",
    "OperatingRegionStateService": "services.routing.region_state",
    "RoutePlannerVisibilityService": "services.routing.visibility_planner",
    "SendMessagesService": "services.send_messages",
    "SensorManagerService": "services.sensors.sensor_manager",
    "AngledAreaSearchTaskService": "services.tasks.angled_area_search",
    "afrl.impact.AngledAreaSearchTask": "services.tasks.angled_area_search",
    "CmasiAreaSearchTaskService": "services.tasks.area_search",
    "afrl.cmasi.AreaSearchTask": "services.tasks.area_search",
    "AssignmentCoordinatorTaskService": "services.tasks.assignment_coordinator",
    "uxas.messages.task.AssignmentCoordinatorTask": "services.tasks.assignment_coordinator",
    "BlockadeTaskService": "services.tasks.blockade",
    "afrl.impact.BlockadeTask": "services.tasks.blockade",
    "CommRelayTaskService": "services.tasks.comm_relay",
    "afrl.impact.CommRelayTask": "services.tasks.comm_relay",
    "CordonTaskService": "services.tasks.cordon",
    "afrl.impact.CordonTask": "services.tasks.cordon",
    "EscortTaskService": "services.tasks.escort",
    "afrl.impact.EscortTask": "services.tasks.escort",
    "ImpactLineSearchTaskService": "services.tasks.impact_line_search",
    "afrl.impact.ImpactLineSearchTask": "services.tasks.impact_line_search",
    "ImpactPointSearchTaskService": "services.tasks.impact_point_search",
    "afrl.impact.ImpactPointSearchTask": "services.tasks.impact_point_search",
    "CmasiLineSearchTaskService": "services.tasks.line_search",
    "afrl.cmasi.LineSearchTask": "services.tasks.line_search",
    "LoiterTaskService": "services.tasks.loiter",
    "afrl.cmasi.LoiterTask": "services.tasks.loiter",
    "MultiVehicleWatchTaskService": "services.tasks.multi_vehicle_watch",
    "afrl.impact.MultiVehicleWatchTask": "services.tasks.multi_vehicle_watch",
    "MustFlyTaskService": "services.tasks.must_fly",
    "afrl.cmasi.MustFlyTask": "services.tasks.must_fly",
    "PatternSearchTaskService": "services.tasks.pattern_search",
    "afrl.impact.PatternSearchTask": "services.tasks.pattern_search",
    "CmasiPointSearchTaskService": "services.tasks.point_search",
    "afrl.cmasi.PointSearchTask": "services.tasks.point_search",
    "RendezvousTask": "services.tasks.rendezvous",
    "uxas.messages.task.RendezvousTask": "services.tasks.rendezvous",
    "ServiceManager": "services.tasks.service_manager",
    "TaskManagerService": "services.tasks.task_manager",
    "TaskTrackerService": "services.tasks.task_tracker",
    "OverwatchTaskService": "services.tasks.watch",
    "afrl.impact.WatchTask": "services.tasks.watch",
    "WaypointPlanManagerService": "services.waypoint_plan_manager",
}


def import_for(type_name: str) -> bool:
    """Import the module registering ``type_name``; False if no module does."""
    module = MODULES.get(type_name)
    if module is None:
        return False
    importlib.import_module(module)
    return True


def import_all() -> None:
    """Import every service module (for what lists them all)."""
    for module in dict.fromkeys(MODULES.values()):
        importlib.import_module(module)
