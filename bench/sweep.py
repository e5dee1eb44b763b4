"""What a sweep on Ray buys on this machine: 20 delivery runs one after another, then the same 20 on
a local Ray with 2 workers, in the same run of this script.

Both sides run the same job (app/sweep/mission_run.py: load the mission, build the Runner with its
pybullet world, run it to the end), seeds 1..N of missions/delivery.yaml:
- serial: in this process, one after another (SerialPool): no Ray, nothing to start, the modules
  already imported once: the best a researcher's for-loop does;
- ray: a local Ray started for the sweep (its start counted), 2 workers that import bwibots on
  their first job, the summaries shipped back to this process.

- cluster: the same on a Ray that was already running (a head started by `ray start`, not timed),
  as for a researcher who keeps one up: the sweep connects, and its 2 new workers import bwibots.

The summaries must be the same (but for wall time). Figures: speedup_2 = serial wall / Ray wall,
and overhead_s = Ray wall - (sum of the runs' own times on the workers) / 2: Ray's start, the
workers' imports, scheduling, and the last run's wait for company; the same for the running
cluster under `cluster`.

    python bench/sweep.py [--runs 20] [--workers 2] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.sweep.head import start_ray_head  # noqa: E402
from app.sweep.mission_run import RunTask, run_mission  # noqa: E402
from app.sweep.plan import Sweep, runs  # noqa: E402
from app.sweep.pool import Job, Outcome, RayPool, SerialPool  # noqa: E402

MISSION = Path(__file__).resolve().parents[1] / "missions" / "delivery.yaml"


def sweep_with(pool: SerialPool | RayPool, jobs: list[Job]) -> list[Outcome]:
    outcomes = {o.key: o for o in pool.run(run_mission, jobs)}
    return [outcomes[j.key] for j in jobs]


def spread(seconds: list[float]) -> str:
    q = statistics.quantiles(seconds, n=4) if len(seconds) > 1 else [seconds[0]] * 3
    return f"{statistics.median(seconds):6.2f} ({q[0]:.2f}-{q[2]:.2f}, {min(seconds):.2f}-{max(seconds):.2f})"


def run_seconds(outcomes: list[Outcome]) -> dict[str, float]:
    seconds = [o.seconds for o in outcomes]
    return {"median": round(statistics.median(seconds), 3), "min": round(min(seconds), 3),
            "max": round(max(seconds), 3)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    plan = Sweep(mission=str(MISSION), seeds=list(range(1, args.runs + 1)))
    jobs = [Job(r.key, (RunTask(plan, r.seed, r.params, "/"),)) for r in runs(plan)]

    # The running cluster's head is started first, before anything is timed, and stands idle until its
    # turn: Ray keeps the first authentication token a process uses (the local Ray must take the head's
    # too), and a head still coming up while the local Ray is timed would take CPU from that alone; idle,
    # it is in the background of all three the same.
    head = start_ray_head(cpus=args.workers)
    try:
        started = time.perf_counter()
        serial = sweep_with(SerialPool(), jobs)
        serial_wall = time.perf_counter() - started

        started = time.perf_counter()
        pool = RayPool(workers=args.workers)
        try:
            ray_start = pool.start_seconds
            distributed = sweep_with(pool, jobs)
        finally:
            pool.close()
        ray_wall = time.perf_counter() - started

        started = time.perf_counter()
        pool = RayPool(address=head.address)
        try:
            on_cluster = sweep_with(pool, jobs)
        finally:
            pool.close()
        cluster_wall = time.perf_counter() - started
    finally:
        head.stop()

    failed = [o for o in serial + distributed + on_cluster if not o.ok]
    if failed:
        print(f"runs failed: {failed[0].error}", file=sys.stderr)
        return 1

    def plain(o: Outcome) -> dict:
        return {k: v for k, v in o.value["summary"].items() if k != "wall_seconds"}

    same = [plain(a) for a in serial] == [plain(b) for b in distributed] == [plain(c) for c in on_cluster]
    busy = sum(o.seconds for o in distributed)
    figures = {
        "runs": args.runs, "workers": args.workers, "mission": MISSION.name,
        "serial_wall_s": round(serial_wall, 2), "ray_wall_s": round(ray_wall, 2),
        "speedup_2": round(serial_wall / ray_wall, 3),
        "overhead_s": round(ray_wall - busy / args.workers, 2), "ray_start_s": round(ray_start, 2),
        "serial_run_s": run_seconds(serial), "ray_run_s": run_seconds(distributed),
        "cluster": {"wall_s": round(cluster_wall, 2), "speedup_2": round(serial_wall / cluster_wall, 3),
                    "overhead_s": round(cluster_wall - sum(o.seconds for o in on_cluster) / args.workers, 2),
                    "run_s": run_seconds(on_cluster)},
        "workers_used": len({o.worker for o in distributed}), "same_summaries": same,
        "outcomes": sorted({o.value["summary"]["outcome"] for o in serial}),
    }
    print(f"{args.runs} runs of {MISSION.name} (seeds 1-{args.runs}); per run: median (quartiles, min-max) seconds")
    print(f"{'':10} {'wall s':>8} {'per run s':>34} {'speedup':>8}")
    print(f"{'serial':10} {serial_wall:8.1f} {spread([o.seconds for o in serial]):>34} {1.0:8.2f}")
    print(f"{'ray x' + str(args.workers):10} {ray_wall:8.1f} {spread([o.seconds for o in distributed]):>34} "
          f"{serial_wall / ray_wall:8.2f}")
    print(f"{'cluster x' + str(args.workers):10} {cluster_wall:8.1f} {spread([o.seconds for o in on_cluster]):>34} "
          f"{serial_wall / cluster_wall:8.2f}")
    print(f"Ray overhead {figures['overhead_s']:.1f} s per sweep (of which starting Ray {ray_start:.1f} s), "
          f"{figures['cluster']['overhead_s']:.1f} s on a running cluster; "
          f"{figures['workers_used']} worker processes; summaries the same: {same}")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
