"""Imports every service module so that each registers its UxAS type name (one line each)."""
# ruff: noqa: I001 - one line per module, appended by whoever adds a service

from services import send_messages  # noqa: F401
from services.tasks import point_search  # noqa: F401
from services.tasks import task_manager  # noqa: F401
from services.routing import visibility_planner  # noqa: F401
from services.automation import validator  # noqa: F401
from services.automation import plan_builder  # noqa: F401
from services.sensors import sensor_manager  # noqa: F401
from services.routing import aggregator  # noqa: F401
from services.tasks import area_search  # noqa: F401
from services.assignment import service  # noqa: F401
from services.routing import region_state  # noqa: F401
from services.routing import osm_planner  # noqa: F401
from services.tasks import line_search  # noqa: F401
from services.tasks import loiter  # noqa: F401
from services.tasks import must_fly  # noqa: F401
from services import waypoint_plan_manager  # noqa: F401
from services.tasks import assignment_coordinator  # noqa: F401
from services.tasks import watch  # noqa: F401
from services.tasks import escort  # noqa: F401
from services.tasks import comm_relay  # noqa: F401
from services.tasks import task_tracker  # noqa: F401
from services.tasks import multi_vehicle_watch  # noqa: F401
from services.tasks import blockade  # noqa: F401
from services.tasks import cordon  # noqa: F401
from services import batch_summary  # noqa: F401
from services.tasks import impact_point_search  # noqa: F401
from services.tasks import impact_line_search  # noqa: F401
from services.tasks import angled_area_search  # noqa: F401
from services.tasks import pattern_search  # noqa: F401
from services import automation_diagram  # noqa: F401
from services.tasks import rendezvous  # noqa: F401
