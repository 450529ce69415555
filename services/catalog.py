"""Imports every service module so that each registers its UxAS type name (one line each)."""

from services import send_messages  # noqa: F401
