"""Imports every service module so that each registers its UxAS type name (one line each)."""

from services import send_messages  # noqa: F401
from services.tasks import point_search  # noqa: F401
from services.tasks import task_manager  # noqa: F401
from services.routing import visibility_planner  # noqa: F401
