"""The soak run: a patrol of GDC floor 3 (the real map) for 8 simulated hours, with people walking and
random faults, in one process, as a robot left on all day would run.

What it carries: missions/patrol.yaml (every door of the floor, round after round, recharging when
the battery runs low) on maps/real/3 with a people file this script writes (a charger in l3_414b,
the BWI lab, and six people walking between rooms through doors), people doing things near the
robot every minute (world: activities, with the activity-recognition tree the patrol runs), and a
fault every `--every` seconds on average, drawn with the seed from the kinds a patrol meets: lidar
dropout and phantom returns, odometry slip, kidnapping, a door that jams (until someone frees it,
10 to 60 minutes later: a door of GDC floor 3 jammed for good can cut the floor in two, the
charger on one side and a kidnapped robot on the other), a battery reading that glitches. (The
kinds about people answering, elevators and SIGKILL have their scenarios in tests/test_faults.py
and tests/test_resume.py: a patrol of one floor asks nobody anything.)

What it records:
- faults_injected, and recovered: a fault is recovered when the robot reaches a goal again before
  the next fault comes (or ends the mission safely, with a reason); each recovery event the trace
  shows (relocalize, escape, sensor silent, a refused battery reading, a jammed door) is counted;
- collisions: ground truth, tick by tick (hal/sim/safety.py): the base pressing into anything, or a
  body inside a wall's margin or a person;
- mission_failures: the patrol's outcome other than succeeded (1 or 0), and the stops it skipped;
- rss_growth_mb: this process's resident memory, the mean of the last simulated hour less the mean
  of the first (sampled every 10 simulated minutes; the sample taken before the first tick, before
  the run has made its maps and filters, is in rss_mb_over_time but not in the first hour's mean);
- tick_ms_p99 (and the median): the wall time of every tick, the whole tick (tree, world, sensors,
  navigation, perception), sampled in full;
- events_digest: a checksum of the events above (faults, goals reached, recoveries, skipped stops)
  with their times. The same seed must give the same digest in every process; the JSON also lists
  the events, to find where two runs parted.

    python bench/soak.py [--hours 8] [--every 900] [--seed 0] [--json FILE]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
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


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20


def people_file(folder: Path, rng: np.random.Generator) -> Path:
    """Six people who walk between a room and the corridor beside it (through its door), and the charger."""
    building = load_building(data_file(GDC3))
    doors = sorted(d.name for d in building.doors.values() if len(d.approach) == 2 and "elev" not in d.name
                   and d.open_by_default)
    lines = ["people:"]
    for i, door in enumerate(rng.choice(doors, size=6, replace=False)):
        a, b = sorted(building.doors[str(door)].approach)
        lines.append(f"  walker{i}: {{office: {a if not a.endswith('cor') else b}, at: {a}, route: [{a}, {b}]}}")
    lines.append(f"charger: {json.dumps(CHARGER)}")
    path = folder / "gdc3_people.yaml"
    path.write_text("\n".join(lines) + "\n")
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


def soak(hours: float, every: float, seed: int) -> dict:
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
        mission.world = {**mission.world, "activities": {"every": 60.0}, "faults": [fault_data(f) for f in faults]}
        runner = Runner(mission, trace=False, data=Path(folder) / "data")
        safety = SafetyWatch(runner.backend)
        seen: list[tuple[float, str, str]] = []  # (time, kind, what) of the events that matter here

        def watch(event: dict) -> None:
            kind = event.get("kind", "")
            what = str(event.get("event", ""))
            if kind == "fault" and what == "start":
                seen.append((runner.clock.now(), "fault", event["fault"]))
            elif kind == "nav" and what == "arrived":
                seen.append((runner.clock.now(), "arrived", ""))
            elif (kind, what) in RECOVERIES or (kind, "") in RECOVERIES:
                seen.append((runner.clock.now(), "recovery", f"{kind} {what}".strip()))
            elif kind == "skipped":
                seen.append((runner.clock.now(), "skipped", str(event.get("reason", ""))))

        runner.watch(watch)
        ticks_ms: list[float] = []
        memory: list[tuple[float, float]] = [(0.0, rss_mb())]
        last = time.perf_counter()
        started = last

        def after_tick() -> None:
            nonlocal last
            now = time.perf_counter()
            ticks_ms.append((now - last) * 1000)
            last = now
            safety.step()
            if runner.clock.now() - memory[-1][0] >= SAMPLE_EVERY - 1e-9:
                memory.append((runner.clock.now(), rss_mb()))
                if len(memory) % 6 == 1:  # every simulated hour, how it is going (on stderr)
                    print(f"{runner.clock.now() / 3600:.0f} h: {sum(k == 'fault' for _, k, _ in seen)} faults, "
                          f"{sum(k == 'arrived' for _, k, _ in seen)} goals reached, "
                          f"{safety.safety.collisions} collisions, {memory[-1][1]:.0f} MB, "
                          f"{time.perf_counter() - started:.0f} s wall", file=sys.stderr, flush=True)

        result = runner.run(after_tick=after_tick)
        wall = time.perf_counter() - started
    starts = [(t, what) for t, kind, what in seen if kind == "fault"]
    recovered, how = 0, Counter()
    for i, (t, what) in enumerate(starts):
        until = starts[i + 1][0] if i + 1 < len(starts) else math.inf
        after = [(k, w) for s, k, w in seen if t <= s < until]
        if any(k == "arrived" for k, _ in after) or (until == math.inf and result.outcome != "succeeded"
                                                    and result.reason):
            recovered += 1
        how.update(w for k, w in after if k == "recovery")
    sim_hours = result.time / 3600
    first = [m for t, m in memory[1:] if t <= 3600]  # memory[0]: before the run made anything
    last_hour = [m for t, m in memory if t >= result.time - 3600]
    return {
        "sim_hours": round(sim_hours, 3), "wall_s": round(wall, 1), "real_time_factor": round(result.time / wall, 2),
        "outcome": result.outcome, "reason": result.reason,
        "faults_injected": len(starts), "faults_by_kind": dict(Counter(w for _, w in starts)),
        "recovered": recovered, "recovery_events": dict(how),
        "collisions": safety.safety.collisions, "touches": safety.safety.touches,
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
    parser.add_argument("--json", metavar="FILE", help="write the figures here")
    args = parser.parse_args()
    if args.hours * 3600 < 2 * SAMPLE_EVERY:
        parser.error(f"--hours {args.hours:g}: at least {2 * SAMPLE_EVERY / 3600:.2f} (memory is sampled every "
                     f"{SAMPLE_EVERY:g} simulated seconds, and its growth compares the first hour with the last)")
    if args.hours <= 0 or args.every <= 0:
        parser.error("--hours and --every must be above 0")
    figures = soak(args.hours, args.every, args.seed)
    rows = [("simulated hours", figures["sim_hours"], ">= 8"),
            ("faults injected", figures["faults_injected"], ""),
            ("recovered or safely stopped", figures["recovered"], f"= {figures['faults_injected']}"),
            ("collisions", figures["collisions"], "0"),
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
    print(f"outcome: {figures['outcome']} {figures['reason']}".rstrip())
    print(f"faults: {figures['faults_by_kind']}; recovery events: {figures['recovery_events']}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
