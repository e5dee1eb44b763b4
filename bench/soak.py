"""The soak run: a patrol of GDC floor 3 (the real map) for 8 simulated hours, with people walking and
random faults, in one process, as a robot left on all day would run.

What it carries: missions/patrol.yaml (every door of the floor, round after round, recharging when
the battery runs low) on maps/real/3 with a people file this script writes (a charger in l3_414b,
the BWI lab, and ten people walking lines from a room across a corridor into another room and back,
through both doors), people doing things near the robot every minute (world: activities, with the
activity-recognition tree the patrol runs), and a fault every `--every` seconds on average, drawn
with the seed from the kinds a patrol meets: lidar dropout and phantom returns, odometry slip,
kidnapping, a door that jams (until someone frees it, 10 to 60 minutes later: a door of GDC floor 3
jammed for good can cut the floor in two, the charger on one side and a kidnapped robot on the
other), a battery reading that glitches. (The kinds about people answering, elevators and SIGKILL
have their scenarios in tests/test_faults.py and tests/test_resume.py: a patrol of one floor asks
nobody anything.) A share of the walkers (`--non-yielding`, default 0.3: world `non_yielding`,
hal/sim/people.py; other missions keep the default of none) do not yield to robots: they walk their
lines at 1.0-1.4 m/s through whatever is in their way, the robot too.

What it records:
- by_kind: for each kind of fault, how many were injected, how many recovered by that kind's own
  definition, judged from the ground truth tick by tick (hal/sim/recovered.py: kidnap, localization
  within 0.5 m and the errand resumed; door jam, replanned around or reported; lidar dropout,
  stopped within its stopping distance and moving again when the scan came back; odometry slip and
  phantom returns, localization error back under 0.3 m; battery glitch, the reading refused or a
  recharge started), and the time to recover (median, max, simulated seconds). A fault not recovered
  by the time the next one comes is judged then, not later (its why says so): not_recovered lists each
  with why. A door jam the robot never came near while it lasted is `unmet`, out of its share;
- non_yielding_share: the share of the walkers who did not yield (and who, at what speed);
- collisions: ground truth, tick by tick (hal/sim/safety.py): the base pressing into anything, or a
  body inside a wall's margin or a person, with the robot moving into them. A person who walks into a
  robot that stands still (or draws away) is not the robot's doing: struck_while_stopped, apart;
- mission_failures: the patrol's outcome other than succeeded (1 or 0), and the stops it skipped;
- rss_growth_mb: this process's resident memory, the mean of the last simulated hour less the mean
  of the first (sampled every 10 simulated minutes; the sample taken before the first tick, before
  the run has made its maps and filters, is in rss_mb_over_time but not in the first hour's mean);
- tick_ms_p99 (and the median): the wall time of every tick, the whole tick (tree, world, sensors,
  navigation, perception), sampled in full;
- events_digest: a checksum of the events above (faults, goals reached, recoveries, skipped stops)
  with their times. The same seed must give the same digest in every process; the JSON also lists
  the events, to find where two runs parted.

    python bench/soak.py [--hours 8] [--every 900] [--seed 0] [--non-yielding 0.3] [--json FILE]
"""

from __future__ import annotations

import argparse
import array
import hashlib
import json
import statistics
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench_data import data_file  # noqa: E402  (bench/, beside this script)

from app.run.beliefs import fault_data  # noqa: E402
from app.run.mission import load_mission  # noqa: E402
from app.run.runner import Runner  # noqa: E402
from hal.sim.faults import Fault, make_fault  # noqa: E402
from hal.sim.recovered import RecoveryJudge, Truth  # noqa: E402
from hal.sim.safety import SafetyWatch  # noqa: E402
from world.loader import load_building  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
GDC3 = "data://utexas_gdc/maps/real/3/3.yaml"
PATROL = ROOT / "missions" / "patrol.yaml"
CHARGER = {"room": "l3_414b", "at": [-35.9, -8.0, 0.0]}
KINDS = ("lidar_dropout", "lidar_spurious", "odometry_slip", "kidnap", "door_jam", "battery_glitch")
RECOVERIES = {("nav", "recovery"), ("nav", "sensor silent"), ("battery_reading_refused", ""), ("door_jammed", ""),
              ("nav", "relocalized")}
SAMPLE_EVERY = 600.0  # simulated seconds between memory samples
WALKERS = 10  # people walking their lines (30 % of ten: three who do not yield)


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


def people_file(folder: Path, rng: np.random.Generator, walkers: int = WALKERS) -> Path:
    """`walkers` people, each walking from a room across the corridor outside it into another room
    off that corridor and back (through both doors), and the charger."""
    building = load_building(data_file(GDC3))
    doors = [d for d in sorted(building.doors.values(), key=lambda d: d.name)
             if len(d.approach) == 2 and "elev" not in d.name and d.open_by_default]
    joined = Counter(place for d in doors for place in d.approach)  # the corridor: the side more doors open on
    rooms: dict[str, list[str]] = {}  # corridor -> the rooms opening onto it
    for d in doors:
        room, corridor = sorted(d.approach, key=lambda place: (joined[place], place))
        if joined[corridor] > 2:
            rooms.setdefault(corridor, []).append(room)
    # not from the charger's room: the robot starts there, and a walker set down on it is in it
    lines = [(c, a, b) for c, rs in sorted(rooms.items()) for i, a in enumerate(rs) for b in rs[i + 1:]
             if CHARGER["room"] not in (a, b)]
    lines = [lines[int(k)] for k in rng.choice(len(lines), size=min(walkers, len(lines)), replace=False)]
    people = ["people:"]
    for i, (corridor, a, b) in enumerate(lines):
        people.append(f"  walker{i}: {{office: {a}, at: {a}, route: [{a}, {corridor}, {b}, {corridor}]}}")
    people.append(f"charger: {json.dumps(CHARGER)}")
    path = folder / "gdc3_people.yaml"
    path.write_text("\n".join(people) + "\n")
    return path


def draw_faults(rng: np.random.Generator, seconds: float, every: float, doors: list[str]) -> list[Fault]:
    faults, t = [], 0.0
    while True:
        t += float(rng.uniform(0.5, 1.5) * every)
        if t >= seconds - 600:  # leave the last ten minutes to show it recovered
            return faults
        kind = KINDS[int(rng.integers(len(KINDS)))]
        args: dict[str, object] = {}
        if kind == "lidar_dropout":
            args = {"seconds": round(float(rng.uniform(2, 20)), 1)}
        elif kind == "lidar_spurious":
            args = {"seconds": round(float(rng.uniform(5, 30)), 1), "returns": int(rng.integers(5, 40))}
        elif kind == "odometry_slip":
            args = {"seconds": round(float(rng.uniform(5, 20)), 1), "slip": round(float(rng.uniform(0.2, 0.5)), 2)}
        elif kind == "door_jam":
            args = {"door": doors[int(rng.integers(len(doors)))], "seconds": round(float(rng.uniform(600, 3600)), 1)}
        elif kind == "battery_glitch":
            args = {"seconds": round(float(rng.uniform(5, 30)), 1), "reading": float(rng.choice([0.0, 5.0, 99.0]))}
        faults.append(make_fault(kind, round(t, 1), args))


def contacts(times: list[float], gap: float = 0.15) -> int:
    """Distinct contacts among collision records (a tick's touch and each tick inside someone, in a row, are one)."""
    return sum(1 for i, t in enumerate(times) if i == 0 or t - times[i - 1] > gap)


def truth_of(runner: Runner, jammed_at: dict[str, tuple[float, float, str]]) -> Truth:
    """The first robot's ground truth this tick, for the recovery judge."""
    robot, world = runner.backend.robots[0], runner.backend.world
    pose, estimate = world.robot_poses[robot.name], robot.navigator.pose()
    faulty = {kind for kind, on in (("odometry_slip", robot.base.slip > 0), ("battery_glitch", robot.battery.glitch
                                    is not None), ("lidar_spurious", robot.lidar.phantoms is not None and
                                    robot.lidar.phantoms[0] > world.now + 1e-9)) if on}
    return Truth(world.now, pose.x, pose.y, pose.theta, pose.floor, estimate.x, estimate.y, estimate.floor,
                 navigating=robot.navigator.goal is not None, scan_ok=world.now >= robot.lidar.silent_until - 1e-9,
                 faulty=frozenset(faulty), jammed={d: jammed_at[d] for d in world.jammed},
                 battery=robot.battery.true_level)


def soak(hours: float, every: float, seed: int, non_yielding: float = 0.3) -> dict:
    rng = np.random.default_rng(seed)
    seconds = hours * 3600
    with tempfile.TemporaryDirectory() as folder:
        people = people_file(Path(folder), rng)
        building = load_building(data_file(GDC3))
        doors = sorted(d for d in building.doors if "elev" not in d)
        faults = draw_faults(rng, seconds, every, doors)
        mission = load_mission(PATROL, {"rounds": 0, "for_seconds": seconds}, str(data_file(GDC3)), seed,
                               people_file=str(people))
        mission.limits = type(mission.limits)(seconds=seconds + 3600, ticks=10**9)
        mission.world = {**mission.world, "activities": {"every": 60.0}, "faults": [fault_data(f) for f in faults],
                         "non_yielding": non_yielding}
        runner = Runner(mission, trace=False, data=Path(folder) / "data")
        safety = SafetyWatch(runner.backend)
        judge = RecoveryJudge(scan_period=runner.backend.robots[0].lidar.period)
        door_at = {d.name: ((d.corners[0][0] + d.corners[1][0]) / 2, (d.corners[0][1] + d.corners[1][1]) / 2, d.floor)
                   for d in building.doors.values()}
        walkers = runner.backend.world.people
        hurried = {n: round(p.speed, 3) for n, p in sorted(walkers.items()) if not p.yields}
        walking = [n for n, p in walkers.items() if p.waypoints]
        seen: list[tuple[float, str, str]] = []  # (time, kind, what) of the events that matter here

        def watch(event: dict) -> None:
            kind, what, now = event.get("kind", ""), str(event.get("event", "")), runner.clock.now()
            if kind == "fault" and what == "start":
                seen.append((now, "fault", event["fault"]))
                judge.fault(now, event["fault"], {k: v for k, v in event.items()
                                                  if k not in ("kind", "fault", "event", "robot")})
                return
            judge.event(now, event)
            if kind == "nav" and what == "arrived":
                seen.append((now, "arrived", ""))
            elif (kind, what) in RECOVERIES or (kind, "") in RECOVERIES:
                seen.append((now, "recovery", f"{kind} {what}".strip()))
            elif kind == "skipped":
                seen.append((now, "skipped", str(event.get("reason", ""))))

        runner.watch(watch)
        # 8 bytes a tick, not a float object's 32: 8 simulated hours are 288,000 ticks (9 MB as a list, counted in
        # the growth this run measures as if the robot's)
        ticks_ms = array.array("d")
        memory: list[tuple[float, float]] = [(0.0, rss_mb())]
        last = time.perf_counter()
        started = last

        def after_tick() -> None:
            nonlocal last
            now = time.perf_counter()
            ticks_ms.append((now - last) * 1000)
            last = now
            safety.step()
            judge.tick(truth_of(runner, door_at))
            if runner.clock.now() - memory[-1][0] >= SAMPLE_EVERY - 1e-9:
                memory.append((runner.clock.now(), rss_mb()))
                if len(memory) % 6 == 1:  # every simulated hour, how it is going (on stderr)
                    print(f"{runner.clock.now() / 3600:.0f} h: {sum(k == 'fault' for _, k, _ in seen)} faults, "
                          f"{sum(k == 'arrived' for _, k, _ in seen)} goals reached, "
                          f"{safety.safety.collisions} collisions, {memory[-1][1]:.0f} MB, "
                          f"{time.perf_counter() - started:.0f} s wall", file=sys.stderr, flush=True)

        result = runner.run(after_tick=after_tick)
        judge.close(result.time)
        wall = time.perf_counter() - started
    starts = [(t, what) for t, kind, what in seen if kind == "fault"]
    how = Counter(w for _, k, w in seen if k == "recovery")
    judged = judge.report(KINDS)
    sim_hours = result.time / 3600
    first = [m for t, m in memory[1:] if t <= 3600]  # memory[0]: before the run made anything
    last_hour = [m for t, m in memory if t >= result.time - 3600]
    return {
        "sim_hours": round(sim_hours, 3), "wall_s": round(wall, 1), "real_time_factor": round(result.time / wall, 2),
        "outcome": result.outcome, "reason": result.reason,
        "faults_injected": len(starts), "faults_by_kind": dict(Counter(w for _, w in starts)),
        "recovered": sum(row["recovered"] for row in judged["by_kind"].values()),
        "by_kind": judged["by_kind"], "not_recovered": judged["not_recovered"], "unmet": judged["unmet"],
        "recovery_events": dict(how),
        "non_yielding_share": round(len(hurried) / len(walking), 3) if walking else 0.0,
        "non_yielding": hurried,
        "collisions": safety.safety.collisions, "touches": safety.safety.touches,
        "collision_events": contacts([t for t, _, what in safety.safety.where if not what.startswith("struck")]),
        "struck_while_stopped": safety.safety.struck_while_stopped,
        "collisions_at": [[t, what] for t, _, what in safety.safety.where],
        "closest_wall_m": round(safety.safety.wall_m, 3), "closest_person_m": round(safety.safety.person_m, 3),
        "mission_failures": int(result.outcome != "succeeded"),
        "stops_skipped": sum(1 for _, k, _ in seen if k == "skipped"),
        "goals_reached": sum(1 for _, k, _ in seen if k == "arrived"),
        "rss_first_hour_mb": round(statistics.mean(first), 1), "rss_last_hour_mb": round(statistics.mean(last_hour), 1),
        "rss_growth_mb": round(statistics.mean(last_hour) - statistics.mean(first), 1),
        "rss_mb_over_time": [[round(t / 3600, 2), round(m, 1)] for t, m in memory],
        "tick_ms_p99": round(float(np.percentile(ticks_ms, 99)), 2),
        "tick_ms_median": round(float(np.median(ticks_ms)), 2),
        "tick_ms_max": round(float(np.max(ticks_ms)), 1),
        # the same seed must give the same run: compare two soaks' digests (and their events, to see where)
        "events_digest": hashlib.sha256(json.dumps(seen).encode()).hexdigest()[:16],
        "events": [[round(t, 2), kind, what] for t, kind, what in seen],
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=8.0, help="simulated hours (default 8)")
    parser.add_argument("--every", type=float, default=900.0, help="mean simulated seconds between faults")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--non-yielding", type=float, default=0.3, metavar="SHARE",
                        help="share of the walkers who do not yield to robots (default 0.3)")
    parser.add_argument("--json", metavar="FILE", help="write the figures here")
    args = parser.parse_args()
    if args.hours * 3600 < 2 * SAMPLE_EVERY:
        parser.error(f"--hours {args.hours:g}: at least {2 * SAMPLE_EVERY / 3600:.2f} (memory is sampled every "
                     f"{SAMPLE_EVERY:g} simulated seconds, and its growth compares the first hour with the last)")
    if args.hours <= 0 or args.every <= 0:
        parser.error("--hours and --every must be above 0")
    if not 0 <= args.non_yielding <= 1:
        parser.error(f"--non-yielding {args.non_yielding:g}: a share, 0 to 1")
    figures = soak(args.hours, args.every, args.seed, args.non_yielding)
    rows = [("simulated hours", figures["sim_hours"], ">= 8"),
            ("faults injected", figures["faults_injected"], ""),
            ("recovered (each kind by its own definition)", figures["recovered"], ">= 95 % of every kind"),
            ("walkers not yielding (share)", figures["non_yielding_share"], "0.3"),
            ("collisions (the robot moving into something)", figures["collisions"], "0"),
            ("  of them distinct contacts", figures["collision_events"], "0"),
            ("struck by a person while stopped", figures["struck_while_stopped"], ""),
            ("mission failures", figures["mission_failures"], "0"),
            ("stops skipped", figures["stops_skipped"], ""),
            ("RSS growth, last hour over first (MB)", figures["rss_growth_mb"], "< 50"),
            ("tick wall time p99 / median (ms)", f"{figures['tick_ms_p99']} / {figures['tick_ms_median']}", ""),
            ("real-time factor", figures["real_time_factor"], ""),
            ("events digest", figures["events_digest"], "the same for the same seed")]
    width = max(len(r[0]) for r in rows)
    print(f"{'':{width}}  {'measured':>14}  goal")
    for name, value, goal in rows:
        print(f"{name:{width}}  {value!s:>14}  {goal}")
    print(f"\n{'kind':16} {'injected':>8} {'recovered':>9} {'share':>6} {'median s':>9} {'max s':>8}")
    for kind, row in figures["by_kind"].items():
        share = "-" if row["share"] is None else f"{row['share']:.0%}"
        unmet = f"  ({row['unmet']} never met)" if row.get("unmet") else ""
        print(f"{kind:16} {row['injected']:>8} {row['recovered']:>9} {share:>6} {row['recover_s_median']!s:>9} "
              f"{row['recover_s_max']!s:>8}{unmet}")
    for case in figures["not_recovered"]:
        print(f"not recovered: {case['kind']} at {case['at']} s: {case['why']}")
    print(f"outcome: {figures['outcome']} {figures['reason']}".rstrip())
    print(f"faults: {figures['faults_by_kind']}; recovery events: {figures['recovery_events']}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
