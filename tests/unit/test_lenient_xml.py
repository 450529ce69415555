"""Lenient reading of malformed XML (lxml recover) and of a struct without its field element
(uxas-tasks-extended.md §16): what is read, the one warning line, what stays an error, and the
`gcs: warning:` lines of the CLI. Every file here is written by the test."""

import json
import re
from pathlib import Path

import pytest

from gcs.cli import main
from services.messages import LmcpError, cmasi, impact, read_xml, route, write_xml
from services.scenario import ScenarioError, load_scenario


def loc(lat: float, lon: float, alt: float = 300.0) -> cmasi.Location3D:
    return cmasi.Location3D(Latitude=lat, Longitude=lon, Altitude=alt)


POINTS = [loc(45.3456, -120.7012), loc(45.3502, -120.6950), loc(45.3588, -120.6877)]
LINE_TASK = cmasi.LineSearchTask(
    TaskID=3, Label="ridge", PointList=POINTS, UseInertialViewAngles=True
)


def cut_after(text: str, marker: str, occurrence: int = 1, keep: int | None = None) -> str:
    """``text`` cut after the ``occurrence``-th ``marker`` (or ``keep`` characters into it)."""
    at = -1
    for _ in range(occurrence):
        at = text.index(marker, at + 1)
    return text[: at + (len(marker) if keep is None else keep)]


def read_cut(tmp_path: Path, text: str, name: str = "Task_3.xml"):
    path = tmp_path / name
    path.write_text(text)
    warnings: list[str] = []
    return read_xml(path, warnings=warnings), warnings, path


def eof_line(text: str) -> int:
    return text.count("\n") + 1


def elements(text: str) -> int:
    return len(re.findall(r"<[A-Za-z]", text))


# -- message files cut off -------------------------------------------------------------------
def test_cut_between_elements_reads_the_elements_there_with_one_warning(tmp_path):
    text = cut_after(write_xml(LINE_TASK), "</Location3D>", occurrence=2)
    task, warnings, path = read_cut(tmp_path, text)
    assert isinstance(task, cmasi.LineSearchTask)
    assert task.TaskID == 3 and task.Label == "ridge"
    assert task.PointList == POINTS[:2]  # every value present, exactly
    assert task.UseInertialViewAngles is False  # it came after the cut: the default
    assert len(warnings) == 1
    (w,) = warnings
    assert w.startswith(f"{path}: line {eof_line(text)}: XML cut off (no element found)")
    assert w.endswith(f"read what was there: a LineSearchTask with {elements(text) - 1} elements")
    assert "\n" not in w


def test_cut_inside_a_value_takes_what_parses(tmp_path):
    text = cut_after(write_xml(LINE_TASK), "<Latitude>45.3588", keep=len("<Latitude>45.3"))
    task, warnings, path = read_cut(tmp_path, text)
    assert task.PointList[:2] == POINTS[:2]
    assert len(task.PointList) == 3 and task.PointList[2].Latitude == pytest.approx(45.3)
    assert task.PointList[2].Longitude == 0.0  # not written before the cut
    assert len(warnings) == 1
    assert f"{path}: line {eof_line(text)}: XML cut off" in warnings[0]
    assert "its last element <Latitude> is cut off: took '45.3'" in warnings[0]


def test_cut_enum_that_does_not_read_is_left_out(tmp_path):
    points = [POINTS[0], cmasi.Location3D(Latitude=45.3588, AltitudeType=cmasi.AltitudeType.AGL)]
    text = write_xml(cmasi.LineSearchTask(TaskID=3, PointList=points))
    task, warnings, _ = read_cut(tmp_path, cut_after(text, "<AltitudeType>AGL", keep=16))
    assert task.PointList == [POINTS[0], cmasi.Location3D(Latitude=45.3588)]  # MSL: default
    assert len(warnings) == 1
    assert (
        "its last element <AltitudeType> is cut off and left out ('AG' does not read)"
        in (warnings[0])
    )


def test_cut_number_that_does_not_read_is_left_out(tmp_path):
    text = write_xml(LINE_TASK).replace("<Latitude>45.3588<", "<Latitude>4.53588e+1<")
    text = cut_after(text, "<Latitude>4.53588e+1", keep=len("<Latitude>4.53588e"))
    task, warnings, _ = read_cut(tmp_path, text)
    assert task.PointList == [*POINTS[:2], cmasi.Location3D()]  # its one element left out
    assert len(warnings) == 1
    assert (
        "its last element <Latitude> is cut off and left out ('4.53588e' does not" in (warnings[0])
    )


def test_cut_inside_a_start_tag_leaves_that_element_out(tmp_path):
    text = cut_after(write_xml(LINE_TASK), '<Location3D Series="CMASI">', 3, keep=15)
    assert text.endswith("<Location3D Ser")
    task, warnings, _ = read_cut(tmp_path, text)
    assert task.PointList == POINTS[:2]  # no default (0, 0) point made of the cut tag
    assert len(warnings) == 1
    assert "XML cut off (unclosed token)" in warnings[0]
    assert "its last element <Location3D> is cut off inside its tag, left out" in warnings[0]


def test_warning_line_counts_the_hash_lines(tmp_path):
    text = cut_after(write_xml(LINE_TASK), "</Location3D>")
    _, warnings, path = read_cut(tmp_path, "# exported\n# by hand\n" + text)
    assert warnings[0].startswith(f"{path}: line {eof_line(text) + 2}: ")


def test_wrong_value_in_a_cut_file_is_still_an_error(tmp_path):
    text = cut_after(write_xml(LINE_TASK), "</Location3D>").replace(
        "<TaskID>3</TaskID>", "<TaskID>three</TaskID>"
    )
    path = tmp_path / "Task_3.xml"
    path.write_text(text)
    with pytest.raises(LmcpError, match=r"Task_3\.xml: LineSearchTask/TaskID: 'three' is not"):
        read_xml(path, warnings=[])


def test_well_formed_file_gives_no_warning(tmp_path):
    task, warnings, _ = read_cut(tmp_path, write_xml(LINE_TASK))
    assert task == LINE_TASK and warnings == []


@pytest.mark.parametrize(
    "text",
    ["garbage", "<", "", "<!-- only a comment -->\n", '<LineSearchTask Series="CMA'],
    ids=["garbage", "lt", "empty", "comment", "cut in root tag"],
)
def test_nothing_recoverable_is_an_error_naming_the_file(tmp_path, text):
    path = tmp_path / "Broken_1.xml"
    path.write_text(text)
    warnings: list[str] = []
    with pytest.raises(LmcpError) as err:
        read_xml(path, warnings=warnings)
    assert str(err.value).startswith(str(path)) and "\n" not in str(err.value)
    assert warnings == []
    with pytest.raises(ScenarioError, match="Broken_1.xml"):
        load_scenario(path)


# -- §16: a struct without its field element -------------------------------------------------
BARE_LOITER = (
    '<LoiterAction Series="CMASI"><Radius>250</Radius>'
    '<Location3D Series="CMASI"><Latitude>45.31</Latitude><Longitude>-120.68</Longitude>'
    "<Altitude>400</Altitude></Location3D></LoiterAction>"
)


def test_loiter_action_with_a_bare_location3d_gets_it_as_its_location():
    warnings: list[str] = []
    action = read_xml(BARE_LOITER, name="Loiter.xml", warnings=warnings)
    assert action.Radius == 250.0
    assert action.Location == loc(45.31, -120.68, 400.0)  # not the strict reader's (0, 0)
    assert warnings == [
        "Loiter.xml: LoiterAction has a Location3D without its <Location> field element;"
        " read as its Location"
    ]


def without_field_element(text: str, field: str = "Location") -> str:
    """``text`` with the struct of its one ``<field>`` written straight inside the parent."""
    assert text.count(f"<{field}>") == 1
    return text.replace(f"<{field}>", "").replace(f"</{field}>", "")


def test_impact_point_search_whose_desired_action_has_a_bare_location3d(tmp_path):
    task = impact.ImpactPointSearchTask(
        TaskID=33,
        SearchLocation=loc(45.30, -120.70),
        DesiredAction=cmasi.LoiterAction(Location=loc(45.32, -120.66), Radius=150.0),
    )
    path = tmp_path / "ImpactPointSearchTask_Id_33.xml"
    path.write_text(without_field_element(write_xml(task)))
    warnings: list[str] = []
    assert read_xml(path, warnings=warnings) == task  # SearchLocation untouched
    assert warnings == [
        f"{path}: ImpactPointSearchTask/DesiredAction/LoiterAction has a Location3D without"
        " its <Location> field element; read as its Location"
    ]


def test_bare_struct_that_fits_no_field_several_or_a_given_one_stays_ignored():
    warnings: list[str] = []
    given = read_xml(
        '<LoiterAction Series="CMASI"><Location><Location3D Series="CMASI"><Latitude>1'
        '</Latitude></Location3D></Location><Location3D Series="CMASI"><Latitude>2</Latitude>'
        '</Location3D><Circle Series="CMASI"><Radius>9</Radius></Circle></LoiterAction>',
        warnings=warnings,
    )
    assert given.Location.Latitude == 1.0
    both_open = read_xml(
        '<RouteConstraints Series="ROUTE"><Location3D Series="CMASI"><Latitude>3</Latitude>'
        "</Location3D></RouteConstraints>",
        warnings=warnings,
    )
    assert both_open == route.RouteConstraints()  # Start or End? neither
    only_array = read_xml(
        '<Polygon Series="CMASI"><Location3D Series="CMASI"><Latitude>4</Latitude></Location3D>'
        "</Polygon>",
        warnings=warnings,
    )
    assert only_array.BoundaryPoints == []
    assert warnings == []
    one_left = read_xml(
        '<RouteConstraints Series="ROUTE"><StartLocation><Location3D Series="CMASI"><Latitude>5'
        '</Latitude></Location3D></StartLocation><Location3D Series="CMASI"><Latitude>6'
        "</Latitude></Location3D></RouteConstraints>",
        warnings=warnings,
    )
    assert (one_left.StartLocation.Latitude, one_left.EndLocation.Latitude) == (5.0, 6.0)
    assert len(warnings) == 1 and "without its <EndLocation> field element" in warnings[0]


# -- scenarios: cfg, folder and the CLI ------------------------------------------------------
def write_messages(folder: Path) -> dict[str, str]:
    """One aircraft, one loiter task and a request for it; the files' texts by name."""
    folder.mkdir(exist_ok=True)
    msgs = {
        "AirVehicleConfiguration_1.xml": cmasi.AirVehicleConfiguration(
            ID=1, NominalSpeed=20.0, NominalAltitude=300.0, MinimumSpeed=15.0, MaximumSpeed=30.0
        ),
        "AirVehicleState_1.xml": cmasi.AirVehicleState(
            ID=1, Location=loc(45.30, -120.70), Heading=90.0, Airspeed=20.0, Groundspeed=20.0
        ),
        "LoiterTask_10.xml": cmasi.LoiterTask(
            TaskID=10,
            DesiredAction=cmasi.LoiterAction(
                Location=loc(45.31, -120.68),
                Radius=200.0,
                Duration=60000,
                LoiterType=cmasi.LoiterType.Circular,
            ),
        ),
        "AutomationRequest_1.xml": cmasi.AutomationRequest(EntityList=[1], TaskList=[10]),
    }
    texts = {name: write_xml(m) for name, m in msgs.items()}
    for name, text in texts.items():
        (folder / name).write_text(text)
    return texts


SERVICES = [
    "TaskManagerService",
    "AutomationRequestValidatorService",
    "RouteAggregatorService",
    "RoutePlannerVisibilityService",
    "AssignmentTreeBranchBoundService",
    "PlanBuilderService",
    "SendMessagesService",
]
MESSAGE_FILES = [
    "AirVehicleConfiguration_1.xml",
    "AirVehicleState_1.xml",
    "LoiterTask_10.xml",
    "AutomationRequest_1.xml",
]


def cfg_text() -> str:
    """A cfg with `<!--- … --->` comments: before the root, among the services (with a plain
    comment further on, which libxml2 alone would read as that comment's end), and at the end."""
    services = "\n".join(f'    <Service Type="{t}"/>' for t in SERVICES[:-1])
    messages = "\n".join(
        f'        <Message MessageFileName="{name}" SendTime_ms="{100 * (i + 1)}"/>'
        for i, name in enumerate(MESSAGE_FILES)
    )
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        "<!--- a cfg for the lenient reader --->\n"
        '<UxAS EntityID="100" FormatVersion="1.0" EntityType="Aircraft">\n'
        "    <!--- the planning services --->\n"
        f"{services}\n"
        "    <!-- the messages -->\n"
        '    <Service Type="SendMessagesService" PathToMessageFiles="msgs/">\n'
        f"{messages}\n"
        "    </Service>\n"
        "    <!--- end --->\n"
        "</UxAS>\n"
    )


def test_cfg_with_dash_comments_loads_every_service_and_message_with_a_warning(tmp_path):
    write_messages(tmp_path / "msgs")
    cfg = tmp_path / "cfg_Lenient.xml"
    cfg.write_text(cfg_text())
    scenario = load_scenario(cfg)
    assert scenario.kind == "cfg" and [el.get("Type") for el in scenario.services] == SERVICES
    assert [Path(m.source).name for m in scenario.messages] == MESSAGE_FILES
    assert [m.t_ms for m in scenario.messages] == [100, 200, 300, 400]
    assert scenario.warnings == [
        f"{cfg}: line 2: '--' inside a comment (not well-formed (invalid token));"
        f" read what was there: <UxAS> with {len(SERVICES) + len(MESSAGE_FILES)} elements"
    ]


def test_cfg_cut_off_loads_what_was_there_with_a_warning(tmp_path):
    write_messages(tmp_path / "msgs")
    cfg = tmp_path / "cfg_Cut.xml"
    text = cut_after(cfg_text(), 'MessageFileName="LoiterTask', keep=len("MessageFileName="))
    cfg.write_text(text)
    scenario = load_scenario(cfg)
    assert [el.get("Type") for el in scenario.services] == SERVICES
    assert [Path(m.source).name for m in scenario.messages] == MESSAGE_FILES[:2]
    (w,) = scenario.warnings
    assert w.startswith(f"{cfg}: line 2: '--' inside a comment")  # the first problem's line
    assert "its last element <Message> is cut off inside its tag, left out" in w


def test_message_file_warnings_are_the_scenarios_in_send_order(tmp_path):
    texts = write_messages(tmp_path / "msgs")
    state = tmp_path / "msgs" / "AirVehicleState_1.xml"
    state.write_text(cut_after(texts[state.name], "</Location>"))
    loiter = tmp_path / "msgs" / "LoiterTask_10.xml"
    loiter.write_text(without_field_element(texts[loiter.name]))
    cfg = tmp_path / "cfg_Lenient.xml"
    cfg.write_text(cfg_text().replace("<!--- ", "<!-- ").replace(" --->", " -->"))
    scenario = load_scenario(cfg)
    assert [Path(w.split(":")[0]).name for w in scenario.warnings] == [state.name, loiter.name]
    assert "XML cut off" in scenario.warnings[0]
    state_msg = scenario.objects(cmasi.AirVehicleState)[0]
    assert state_msg.Location == loc(45.30, -120.70) and state_msg.Airspeed == 0.0
    task = scenario.objects(cmasi.LoiterTask)[0]
    assert task.DesiredAction.Location == loc(45.31, -120.68)


def plan_json(capsys, *argv: str) -> tuple[int, dict | None, list[str]]:
    code = main(["plan", *argv, "--json"])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if code == 0 else None), err.strip().splitlines()


def missions(plan: dict) -> list[int]:
    return [
        m["VehicleID"] for resp in plan["AutomationResponses"] for m in resp["MissionCommandList"]
    ]


def test_gcs_plan_folder_with_a_cut_file_warns_on_stderr_and_plans(tmp_path, capsys):
    folder = tmp_path / "scenario"
    texts = write_messages(folder)
    state = folder / "AirVehicleState_1.xml"
    text = cut_after(texts[state.name], "</Location>")
    state.write_text(text)
    code, plan, err = plan_json(capsys, str(folder))
    assert code == 0
    assert err == [
        f"gcs: warning: {state}: line {eof_line(text)}: XML cut off (no element found);"
        f" read what was there: an AirVehicleState with {elements(text) - 1} elements"
    ]
    assert missions(plan) == [1]
    assert not [s for s in plan["ServiceStatuses"] if s["StatusType"] == "Error"]


def test_gcs_plan_cfg_with_dash_comments_warns_and_plans(tmp_path, capsys):
    write_messages(tmp_path / "msgs")
    cfg = tmp_path / "cfg_Lenient.xml"
    cfg.write_text(cfg_text())
    code, plan, err = plan_json(capsys, str(cfg))
    assert code == 0 and len(err) == 1 and err[0].startswith(f"gcs: warning: {cfg}: line 2: ")
    assert missions(plan) == [1]


def test_gcs_plan_folder_with_nothing_recoverable_is_one_line_and_exit_2(tmp_path, capsys):
    folder = tmp_path / "scenario"
    write_messages(folder)
    (folder / "Broken_9.xml").write_text("<")
    code, _, err = plan_json(capsys, str(folder))
    assert code == 2 and len(err) == 1
    assert err[0].startswith(f"gcs plan: {folder / 'Broken_9.xml'}: not well-formed XML")


def test_amase_file_cut_inside_its_last_event_loads_the_events_with_a_warning(tmp_path):
    config = cmasi.AirVehicleConfiguration(ID=1, NominalSpeed=20.0)
    state = cmasi.AirVehicleState(ID=1, Location=loc(45.30, -120.70), Heading=45.0)
    text = f"<AMASE>\n<ScenarioEventList>\n{write_xml(config)}{write_xml(state)}"
    text = cut_after(text.replace("<Heading>45.0<", "<Heading>4.5e+1<"), "<Heading>4.5e")
    amase = tmp_path / "Scenario_Cut.xml"
    amase.write_text(text)
    scenario = load_scenario(amase)
    assert scenario.kind == "amase"
    assert scenario.objects() == [config, cmasi.AirVehicleState(ID=1)]  # Heading: left out
    (w,) = scenario.warnings
    assert w.startswith(f"{amase}: line {eof_line(text)}: XML cut off (no element found)")
    assert "its last element <Heading> is cut off and left out ('4.5e' does not read)" in w


def test_gcs_replay_with_a_lenient_cfg_warns_on_stderr(tmp_path, capsys):
    write_messages(tmp_path / "msgs")
    cfg = tmp_path / "cfg_Lenient.xml"
    cfg.write_text(cfg_text())
    log = tmp_path / "plan.jsonl"
    assert main(["plan", str(cfg), "--log", str(log)]) == 0
    capsys.readouterr()
    assert main(["replay", str(log), "--scenario", str(cfg)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"gcs: warning: {cfg}: line 2: '--' inside")
