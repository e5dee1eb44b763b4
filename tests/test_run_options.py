"""bwi run's options for missions on any building: --person, --start, --plot, the summary and the
status line; and the parts they rest on (a battery that drains and charges, open connections)."""

import io
from pathlib import Path

import cv2
import pytest

from app.cli import main
from app.run.mission import load_mission
from app.run.progress import StatusLine
from app.run.runner import PLANNER_CONFLICTS, Runner
from hal.interfaces import Pose2D
from hal.sim.battery import BatteryModel, SimBattery
from tests.conftest import data_set
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.planner import Planner
from world.spoken import spoken_name

ROOT = Path(__file__).parents[1]
DELIVERY = ROOT / "missions" / "delivery.yaml"
FIGURE4 = Path(__file__).parent / "buildings" / "figure4.yaml"
GDC3 = data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"


def test_person_and_start_place_people_and_the_robot(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("COLUMNS", "120")  # the summary wraps at the terminal's width (pytest-xdist's workers: 80)
    plot = tmp_path / "route.png"
    code = main(["run", str(DELIVERY), "--building", str(FIGURE4), "--person", "zoe@o3", "--set", "person=zoe",
                 "--start", "o1", "--plot", str(plot)])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "done (5): approach(d1), gothrough(d1), approach(d3), gothrough(d3), deliver(zoe,coffee)" in out
    assert "1 question asked" in out and "m driven" in out and "x real time" in out
    image = cv2.imread(str(plot))
    assert image is not None and image.shape[0] > 100
    assert (abs(image.astype(int) - (192, 101, 21)).sum(axis=2) < 30).sum() > 200  # the route is drawn (BGR)


def test_person_and_start_name_places_that_exist(capsys):
    assert main(["run", str(DELIVERY), "--building", str(FIGURE4), "--person", "zoe@o9"]) == 2
    assert "--person zoe@o9: no location 'o9' in figure4 (did you mean 'o3', 'o2', 'o1'?)" in capsys.readouterr().err
    assert main(["run", str(DELIVERY), "--building", str(FIGURE4), "--start", "lab"]) == 2
    assert "--start: no location 'lab' in figure4 (did you mean 'lab1'?)" in capsys.readouterr().err
    assert main(["run", str(DELIVERY), "--person", "zoe"]) == 2
    assert "--person expects NAME@LOCATION, got 'zoe'" in capsys.readouterr().err


def test_the_status_line_says_time_node_and_place():
    runner = Runner(load_mission(DELIVERY), trace=False)
    for _ in range(5):
        runner.tick()
    line = StatusLine(runner, enabled=False).text()
    assert line.strip().startswith("0.5 s simulated") and "deliver/parallel/sequence/execute_plan" in line
    assert line.endswith("at the robotics lab")  # l1_lab, as people call it
    building, robot = runner.context.building, runner.context.robot
    for _ in range(400):  # the line follows the robot, not the last action the knowledge base took in
        runner.tick()
        here = building.nearest_location(robot.navigator.pose())
        if here != runner.context.knowledge.location():
            break
    assert here != runner.context.knowledge.location()
    assert StatusLine(runner, enabled=False).text().endswith(f"at {spoken_name(building, here)}")
    runner.backend.close()


def test_the_battery_drains_standing_and_driving_and_charges_at_the_charger():
    building = load_building("default")
    battery = SimBattery(building, 50.0, BatteryModel(idle_drain=0.01, drive_drain=0.1, charge_rate=1.0))
    far = Pose2D(10.0, 7.5, 0.0, "1")
    for _ in range(10):
        battery.step(far, 1.0)
    assert abs(battery.level() - 49.9) < 1e-9 and not battery.charging()
    battery.step(Pose2D(20.0, 7.5, 0.0, "1"), 1.0)  # 10 m in a second
    assert abs(battery.level() - (49.9 - 0.01 - 1.0)) < 1e-9
    dock = building.charger.pose
    battery.step(Pose2D(dock.x, dock.y, 0.0, "1"), 1.0)  # arriving
    battery.step(Pose2D(dock.x, dock.y, 0.0, "1"), 1.0)  # standing on it
    assert battery.charging() and battery.level() > 48.0


@pytest.mark.data("utexas_gdc")
def test_doors_of_openly_joined_locations_are_approached_across_them():
    building = load_building(GDC3)
    start = "l3_100"
    assert building.approach_side("d3_436", start) is None  # across doors, not openly joined
    planner = Planner(building, KnowledgeBase.from_building(building, start), conflicts=PLANNER_CONFLICTS)
    plan = planner.plan("facing(d3_436)")
    assert plan.found and plan.actions[-1] == "approach(d3_436)"
    # Through d3_500 into l3_500, whose open connections lead to the corridor l3_400 with d3_436 in it.
    assert plan.actions[-3:-1] == ["approach(d3_500)", "gothrough(d3_500)"]
    assert "l3_400" in building.open_group("l3_500")
    assert building.approach_side("d3_436", "l3_500") == "l3_400"


def test_interactive_answers_come_from_the_terminal(monkeypatch, capsys):
    monkeypatch.setattr("sys.stdin", io.StringIO("yes\n"))
    assert main(["run", str(DELIVERY), "--interactive", "--quiet"]) == 0
    assert "[alice is asked] Hello alice, I have your coffee." in capsys.readouterr().out


def test_people_are_sometimes_not_where_the_building_says(write):
    mission = write("m.yaml", f"tree: {ROOT / 'trees' / 'deliver.yaml'}\nparams: {{person: bob, item: tea}}\n"
                              "knowledge: {holding: [tea]}\nworld: {misplaced: 1.0, error_rate: 0.0}\nseed: 3\n")
    runner = Runner(load_mission(mission))
    (moved,) = [e["people_at"] for _, e in runner.result().trace.events("world")]
    runner.backend.close()
    assert set(moved) == {"alice", "bob", "carol", "eve"}  # dan walks his route
    building = load_building("default")
    assert all(moved[p] != building.people[p].office for p in moved)


@pytest.mark.parametrize("given, named", [(["--tls", "c.pem", "k.pem"], "--tls"), (["--host", "robot.test"], "--host"),
                                          (["--bind", "127.0.0.1", "--port", "9999"], "--bind, --port")])
def test_the_view_s_options_without_a_view_are_refused_not_ignored(capsys, given, named):
    assert main(["run", "hello", *given]) == 2
    assert capsys.readouterr().err == f"bwi run: {named}: the view's options, and there is no view (add --view)\n"
