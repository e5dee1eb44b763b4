"""The patrol mission: a simulated hour on the default building with a recharge, and the
default patrol of every door of whatever building it runs in."""

from pathlib import Path

import pytest

from app.testing import run_mission
from skills.patrol import patrol_doors
from world.loader import load_building

ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def an_hour():
    return run_mission(Path(__file__).parent / "missions" / "patrol_an_hour.yaml")


def test_an_hour_of_patrol_with_a_recharge(an_hour):
    trace = an_hour.trace
    assert an_hour.outcome == "succeeded" and an_hour.time >= 3600.0
    stops = [(t, e) for t, e in trace.events("patrolled")]
    (_, started), = trace.events("patrol")
    targets = started["targets"]  # the mission's four, in the shortest round back to where it started
    assert sorted(targets) == sorted(["d1_110", "d1_101", "d1_111", "d1_102"])
    assert [e["target"] for _, e in stops] == (targets * 10)[:len(stops)] and len(stops) >= 10
    # Five minutes of watching at each stop: consecutive stops at least 300 s apart.
    times = [t / 10 for t, _ in stops]
    assert all(b - a >= 300.0 for a, b in zip(times, times[1:]))
    (low_at, low), = trace.events("low_battery")
    assert low["level"] < 25
    (charged_at, charged), = trace.events("charged")
    assert charged["level"] == 100.0
    recharge = [e["action"] for t, e in trace.events("action") if low_at <= t <= charged_at and e["event"] == "done"]
    assert recharge[-2:] == ["goto(charger)", "recharge"]
    assert any(t > charged_at for t, _ in stops)  # and the patrol went on
    (_, done), = trace.events("patrol_done")
    assert done["visits"] == len(stops) and not list(trace.events("skipped"))


def test_with_no_list_every_door_but_the_elevators_is_patrolled():
    building = load_building("default")
    doors = patrol_doors(building)
    assert len(doors) == len(building.doors) - 2 and "d1_elev_east" not in doors
    assert [building.doors[d].floor for d in doors] == sorted(building.doors[d].floor for d in doors)
