"""The soak's judges: people who do not yield to robots, and each fault kind's recovery judged from
ground truth (hal/sim/recovered.py) on small scripted cases."""

import math

from hal.interfaces import Pose2D
from hal.sim import SimBackend, SimConfig
from hal.sim.people import HURRIED_SPEED, PeopleConfig
from hal.sim.recovered import RecoveryJudge, Truth
from hal.sim.safety import SafetyWatch
from world.loader import load_building


def test_a_person_who_does_not_yield_walks_through_a_standing_robot_tick_by_tick_and_it_is_not_its_collision():
    events = []
    config = SimConfig(people=PeopleConfig(non_yielding=1.0))
    b = SimBackend(load_building("default"), [("r", Pose2D(21.5, 7.9, 0.0, "2"))], 0, events.append, config)
    dan, robot = b.world.people["dan"], b.world.robot_poses["r"]  # the robot stands on dan's way to the lab
    (said,) = [e["non_yielding"] for e in events if "non_yielding" in e]
    assert not dan.yields and said == {"dan": round(dan.speed, 3)} and HURRIED_SPEED[0] <= dan.speed <= HURRIED_SPEED[1]
    watch = SafetyWatch(b)
    closest, steps = math.inf, []
    for _ in range(900):
        if closest < 0.3 and math.hypot(dan.x - robot.x, dan.y - robot.y) > 1.0:
            break  # walked into it and out the other side
        before = (dan.x, dan.y, dan.next)
        b.step(0.1)
        watch.step()
        if (dan.next == before[2]) and dan.busy_until <= b.world.now:  # on one leg of his line: a full stride
            steps.append(math.hypot(dan.x - before[0], dan.y - before[1]))
        closest = min(closest, math.hypot(dan.x - robot.x, dan.y - robot.y))
    assert closest < 0.3  # he walked into it, and did not stop
    assert min(steps) > 0.1 * dan.speed - 1e-6  # not one tick stood still, or slowed
    assert watch.safety.struck_while_stopped >= 1 and watch.safety.collisions == 0
    assert any("struck by dan while stopped" in what for _, _, what in watch.safety.where)
    b.close()


def truths(start: float, seconds: float, **at) -> list[Truth]:
    """Ticks of 0.1 s; each keyword a function of t giving that field (defaults: standing, well localized)."""
    out = []
    for k in range(int(round(seconds / 0.1))):
        t = round(start + 0.1 * k, 3)
        f = {"x": 0.0, "y": 0.0, "theta": 0.0, "floor": "3", "est_x": 0.0, "est_y": 0.0, "est_floor": "3",
             "navigating": True, "scan_ok": True, "faulty": frozenset(), "jammed": {}}
        f.update({name: fn(t) for name, fn in at.items()})
        out.append(Truth(t=t, **f))
    return out


def judged(kind: str, args: dict, ticks: list[Truth], events: tuple = (), next_fault: float | None = None) -> dict:
    judge = RecoveryJudge()
    judge.tick(ticks[0])
    judge.fault(ticks[0].t, kind, args)
    for truth in ticks[1:]:
        for t, event in events:
            if abs(t - truth.t) < 0.05:
                judge.event(t, event)
        judge.tick(truth)
        if next_fault is not None and abs(truth.t - next_fault) < 0.05:
            judge.fault(truth.t, "lidar_dropout", {"seconds": 1.0})
    judge.close(ticks[-1].t)
    return judge.report()


def test_an_odometry_slip_whose_error_comes_back_under_0_3_m_is_recovered_and_one_that_does_not_is_not():
    slipping = lambda t: frozenset({"odometry_slip"}) if t < 5 else frozenset()  # noqa: E731
    healed = judged("odometry_slip", {"seconds": 5}, truths(0, 20, est_x=lambda t: 0.6 if t < 8 else 0.1,
                                                             faulty=slipping))
    assert healed["by_kind"]["odometry_slip"] == {"injected": 1, "recovered": 1, "recover_s_median": 8.0,
                                                  "recover_s_max": 8.0, "share": 1.0}
    stuck = judged("odometry_slip", {"seconds": 5}, truths(0, 20, est_x=lambda t: 0.6, faulty=slipping))
    assert stuck["by_kind"]["odometry_slip"]["recovered"] == 0
    assert stuck["not_recovered"][0]["why"] == "the run ended at 19.9 s"
    cut = judged("odometry_slip", {"seconds": 5}, truths(0, 20, est_x=lambda t: 0.6 if t < 15 else 0.1,
                                                          faulty=slipping), next_fault=10.0)
    assert cut["not_recovered"][0]["why"] == "the next fault (lidar_dropout) came at 10.0 s"


def test_a_kidnapped_robot_recovers_when_localized_within_0_5_m_and_driving_its_errand_again():
    # carried 10 m at t = 0; relocalized at 6 s; drives 0.5 m/s from 8 s: 1 m driven at 10 s
    x = lambda t: 10.0 + max(0.0, t - 8) * 0.5  # noqa: E731
    found = judged("kidnap", {}, truths(0, 20, x=x, est_x=lambda t: 0.0 if t < 6 else x(t) + 0.2))
    assert found["by_kind"]["kidnap"]["recovered"] == 1 and found["by_kind"]["kidnap"]["recover_s_max"] == 10.0
    # localized, but it never drives again: the errand did not resume
    idle = judged("kidnap", {}, truths(0, 20, x=lambda t: 10.0, est_x=lambda t: 0.0 if t < 6 else 10.1))
    assert idle["by_kind"]["kidnap"]["recovered"] == 0
    # drives, believing itself elsewhere: not found
    wrong = judged("kidnap", {}, truths(0, 20, x=x, est_x=lambda t: x(t) + 3.0))
    assert wrong["by_kind"]["kidnap"]["recovered"] == 0


def test_a_lidar_dropout_is_recovered_when_the_robot_stopped_in_its_stopping_distance_and_went_on():
    silent = lambda t: not 0 < t < 5  # noqa: E731  (no scans from 0 to 5 s)

    def drive(stop_at: float):
        return lambda t: 0.5 * min(t + 1, stop_at + 1) + (0.5 * (t - 6) if t > 6 else 0.0)
    # 0.5 m/s: 1 s to notice and 0.5 s braking, 0.5 + 0.125 + 0.05 m allowed; it stops after 1.2 s
    ticks = truths(-1, 15, x=drive(1.2), scan_ok=silent)
    judge = RecoveryJudge()
    for truth in ticks:
        if truth.t == 0:
            judge.fault(0.0, "lidar_dropout", {"seconds": 5})
        judge.tick(truth)
    judge.close(14.0)
    (case,) = judge.cases
    assert case.recovered_at is not None and 6.0 <= case.recovered_at <= 6.2 and "stopped after" in case.why
    blind = RecoveryJudge()
    for truth in truths(-1, 15, x=drive(4.0), scan_ok=silent):
        if truth.t == 0:
            blind.fault(0.0, "lidar_dropout", {"seconds": 5})
        blind.tick(truth)
    blind.close(14.0)
    assert blind.cases[0].recovered_at is None and "blind" in blind.cases[0].why


def test_a_battery_glitch_is_recovered_when_refused_or_a_recharge_starts_and_not_when_nobody_looked():
    glitch = lambda t: frozenset({"battery_glitch"}) if t < 10 else frozenset()  # noqa: E731
    refused = judged("battery_glitch", {"reading": 0.0}, truths(0, 20, faulty=glitch),
                     events=((3.0, {"kind": "battery_reading_refused", "reading": 0.0}),))
    assert refused["by_kind"]["battery_glitch"]["recovered"] == 1
    assert refused["by_kind"]["battery_glitch"]["recover_s_median"] == 3.0
    recharge = judged("battery_glitch", {"reading": 5.0}, truths(0, 20, faulty=glitch),
                      events=((4.0, {"kind": "low_battery", "level": 5}),))
    assert recharge["by_kind"]["battery_glitch"]["recovered"] == 1
    late = judged("battery_glitch", {"reading": 0.0}, truths(0, 20, faulty=glitch),
                  events=((15.0, {"kind": "battery_reading_refused", "reading": 0.0}),))
    assert late["by_kind"]["battery_glitch"]["recovered"] == 0
    assert "neither refused nor making it recharge" in late["not_recovered"][0]["why"]
    # 99 % read off a battery holding 98.5 %: no wrong reading to refuse, left out of the share
    right = judged("battery_glitch", {"reading": 99.0}, truths(0, 20, faulty=glitch, battery=lambda t: 98.5))
    assert right["by_kind"]["battery_glitch"]["unmet"] == 1 and right["by_kind"]["battery_glitch"]["share"] is None


def test_a_door_jam_is_recovered_when_reported_or_gone_round_once_met_and_unmet_when_never_near():
    jam = lambda t: {"d3_416": (5.0, 0.0, "3")} if t < 30 else {}  # noqa: E731
    near = lambda t: min(t, 4.0)  # noqa: E731  (drives up to 1 m from the door by 4 s)
    reported = judged("door_jam", {"door": "d3_416"}, truths(0, 40, x=near, jammed=jam),
                      events=((8.0, {"kind": "door_jammed", "door": "d3_416"}),))
    assert reported["by_kind"]["door_jam"]["recovered"] == 1
    assert reported["by_kind"]["door_jam"]["recover_s_median"] == 5.0  # from the meeting at 3 s (2 m off)
    went_round = judged("door_jam", {"door": "d3_416"}, truths(0, 40, x=near, jammed=jam),
                        events=((12.0, {"kind": "nav", "event": "arrived"}),))
    assert went_round["by_kind"]["door_jam"]["recovered"] == 1
    far = judged("door_jam", {"door": "d3_416"}, truths(0, 40, x=lambda t: -20.0, jammed=jam),
                 events=((12.0, {"kind": "nav", "event": "arrived"}),))
    assert far["by_kind"]["door_jam"] == {"injected": 1, "recovered": 0, "recover_s_median": None,
                                          "recover_s_max": None, "share": None, "unmet": 1}
    assert far["not_recovered"] == [] and "before the robot came near it" in far["unmet"][0]["why"]
    stuck = judged("door_jam", {"door": "d3_416"}, truths(0, 40, x=near, jammed=jam))
    assert stuck["by_kind"]["door_jam"]["share"] == 0.0


def test_a_patrolling_robot_refuses_a_battery_glitch_of_a_few_seconds_while_it_lasts():
    from pathlib import Path

    from app.run.mission import load_mission
    from app.run.runner import Runner
    from hal.sim.faults import parse_fault

    patrol = Path(__file__).parents[1] / "missions" / "patrol.yaml"
    mission = load_mission(patrol, {"targets": ["d1_101", "d1_110"]},
                           faults=[parse_fault("battery_glitch@12:3,reading=5")])
    mission.limits = type(mission.limits)(seconds=20.0, ticks=10**6)
    result = Runner(mission).run()
    assert result.trace is not None
    refused = [(t / 10, e) for t, e in result.trace.events("battery_reading_refused")]
    assert len(refused) == 1 and 12.0 <= refused[0][0] <= 13.1 and refused[0][1]["reading"] == 5.0
