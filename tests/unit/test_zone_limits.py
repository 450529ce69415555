"""zone_limits.allowed_area: the keep-ins minus the keep-outs, built once for every task that
asks with the very same zone messages, and built again when a zone is a new message."""

from __future__ import annotations

from types import SimpleNamespace

from services.messages import cmasi
from services.tasks.zone_limits import allowed_area, inside
from tests.unit.impact_support import square_keep_in, square_keep_out
from tests.unit.tasks_support import FRAME


def _task(zones: list, warned: list[str]) -> SimpleNamespace:
    keep_in = [z.ZoneID for z in zones if isinstance(z, cmasi.KeepInZone)]
    keep_out = [z.ZoneID for z in zones if isinstance(z, cmasi.KeepOutZone)] + [99]  # unknown
    region = cmasi.OperatingRegion(ID=7, KeepInAreas=keep_in, KeepOutAreas=keep_out)
    return SimpleNamespace(
        regions={7: region},
        zones={z.ZoneID: z for z in zones},
        context=SimpleNamespace(frame=FRAME),
        warn=warned.append,
    )


def test_the_area_is_the_keep_in_minus_the_keep_outs() -> None:
    zones = [square_keep_in(1, 0, 0, 1000), square_keep_out(2, 0, 0, 100)]
    area = allowed_area(_task(zones, []), 7)
    assert inside(area, 500, 500)
    assert not inside(area, 0, 0)  # in the keep-out
    assert not inside(area, 2000, 0)  # outside the keep-in
    assert allowed_area(_task(zones, []), 8) is None  # no such region: anywhere


def test_tasks_with_the_same_zone_messages_share_one_area() -> None:
    zones = [square_keep_in(1, 0, 0, 1000), square_keep_out(2, 0, 0, 100)]
    first = allowed_area(_task(zones, []), 7)
    assert allowed_area(_task(list(zones), []), 7) is first


def test_a_zone_sent_again_as_a_new_message_is_read_again() -> None:
    zones = [square_keep_in(1, 0, 0, 1000), square_keep_out(2, 0, 0, 100)]
    first = allowed_area(_task(zones, []), 7)
    moved = [zones[0], square_keep_out(2, 500, 500, 100)]  # same ZoneID, new boundary
    second = allowed_area(_task(moved, []), 7)
    assert second is not first
    assert inside(second, 0, 0) and not inside(second, 500, 500)


def test_every_task_hears_of_a_zone_that_cannot_be_read() -> None:
    bad = square_keep_out(3, 0, 0, 100)
    bad.Boundary.BoundaryPoints[0].Latitude = float("nan")
    zones = [square_keep_in(1, 0, 0, 1000), bad]
    for _ in range(2):
        warned: list[str] = []
        area = allowed_area(_task(zones, warned), 7)
        assert len(warned) == 1 and "zone 3 ignored" in warned[0], warned
        assert inside(area, 0, 0)  # the unreadable keep-out is left out
