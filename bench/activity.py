"""Activity recognition from patrols (Section 9, Figure 15): the five descriptors, with and without
the non-visual features, on a dataset the robot records while it patrols the simulated building
with people doing things near it.

The dataset: `missions/patrol.yaml` patrolling for `--seconds` of simulated time per seed, with a
scene every `--every` seconds (hal/sim/humans/director.py: the ten activities, mixed as there
assumed, passers-by common and gestures rare), each detection recorded by the robot's own body
tracker with its true label (bwi run --record-people). Seeds run on a local Ray with `--workers`
workers, or on a cluster (`--address`; its workers must share the `--data` folder). A
recording folder (`--data`) is reused when it holds every seed asked for (`--fresh`: record again).

The evaluation: stratified 6-fold cross-validation repeated 10 times (perception/activity/
evaluation.py), codebooks and SVM learned inside each fold; kappa per repetition, its mean and
standard error. Per-frame features are computed once per detection for all folds; recording time,
feature time and evaluation time are reported apart.

    python bench/activity.py [--seeds 8] [--seconds 1500] [--every 6] [--workers 2 | --address A] [--data DIR]
                             [--json FILE] [--save-model FILE --model-descriptor HOJ3D]

JSON keys: kappa: {COV: {visual, visual+nonvisual, se, se_nonvisual}, HOJ3D, PRM, HODV, HON4D},
detections, unknown (too short to describe), labels (counts), confusion (HON4D+non-visual: labels,
rows true), seconds: {record, features, evaluate}.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.sweep.pool import map_jobs  # noqa: E402
from perception.activity.descriptors import DESCRIPTORS  # noqa: E402
from perception.activity.detection import (  # noqa: E402
    MIN_FRAMES,  # noqa: E402
    RecordingError,
    load_recording,
)
from perception.activity.evaluation import cross_validate  # noqa: E402
from perception.activity.model import ActivityModel, FeatureSet, describe  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FOLDS = 6  # stratified k-fold, as the paper's Figure 15


def record(seed: int, seconds: float, every: float, folder: Path) -> int:
    """One seed's patrol with people doing things, its detections saved in `folder`."""
    from app.run.mission import load_mission
    from app.run.people_log import PeopleLog
    from app.run.runner import Runner

    mission = load_mission(ROOT / "missions" / "patrol.yaml", {"rounds": 0, "for_seconds": seconds,
                                                               "activity_model": "none"}, seed=seed)
    mission.world = {**mission.world, "activities": {"every": every}}
    mission.limits = dataclasses.replace(mission.limits, seconds=seconds + 600)
    runner = Runner(mission, trace=False)
    log = PeopleLog(folder, runner)
    try:
        runner.run(after_tick=log.tick)
    finally:
        runner.backend.close()
    return log.close()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--seconds", type=float, default=1500.0, help="simulated seconds of patrol per seed")
    parser.add_argument("--every", type=float, default=6.0, help="mean seconds between scenes")
    parser.add_argument("--workers", type=int, default=2, help="record the seeds on a local Ray with N workers")
    parser.add_argument("--address", help="... or on this Ray cluster, whose workers share --data's folder")
    parser.add_argument("--data", type=Path, default=Path("/tmp/bwi-activity"), help="recording folder")
    parser.add_argument("--fresh", action="store_true", help="record again even if --data holds the seeds")
    parser.add_argument("--repetitions", type=int, default=10)
    parser.add_argument("--json", metavar="FILE")
    parser.add_argument("--save-model", metavar="FILE", help="train one model on all detections and save it")
    parser.add_argument("--model-descriptor", default="HOJ3D", choices=DESCRIPTORS)
    args = parser.parse_args()
    if args.seeds < 1 or args.seconds <= 0 or args.every <= 0 or args.workers < 1:
        parser.error("--seeds, --seconds, --every and --workers must be above 0")

    started = time.perf_counter()
    folders = [args.data / f"seed_{seed}" for seed in range(args.seeds)]
    missing = [i for i, f in enumerate(folders) if args.fresh or not (f / "index.json").exists()]
    counts = map_jobs(record, [(i, args.seconds, args.every, folders[i]) for i in missing], args.workers, args.address)
    for seed, n in zip(missing, counts):
        print(f"seed {seed}: {n} detections", file=sys.stderr)
    recorded = time.perf_counter()
    try:
        detections = [d for f in folders for d in load_recording(f)]
    except RecordingError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    usable = [d for d in detections if d.frames >= MIN_FRAMES and d.label != "unknown"]
    described = [describe(d) for d in usable]
    labels = [d.label for d in usable]
    featured = time.perf_counter()

    if few := {label: n for label, n in Counter(labels).items() if n < FOLDS}:
        print(f"error: {FOLDS}-fold cross-validation needs {FOLDS} detections of each activity; these have fewer: "
              f"{', '.join(f'{label} {n}' for label, n in sorted(few.items()))} (record more: --seeds, --seconds)",
              file=sys.stderr)
        return 2
    results = {name: cross_validate(described, labels, name, args.repetitions, folds=FOLDS) for name in DESCRIPTORS}
    evaluated = time.perf_counter()
    counts = Counter(labels)
    print(f"{len(usable)} detections ({len(detections) - len(usable)} too short or unlabelled) from "
          f"{args.seeds} patrols of {args.seconds:.0f} s; {args.repetitions} x stratified 6-fold CV")
    print("labels: " + ", ".join(f"{k} {v}" for k, v in counts.most_common()))
    print(f"{'descriptor':10} {'visual':>15} {'+non-visual':>15} {'gain':>7}")
    for name, scores in results.items():
        v, b = scores["visual"], scores["visual+nonvisual"]
        print(f"{name:10} {v.kappa:8.3f} ± {v.se:.3f} {b.kappa:8.3f} ± {b.se:.3f} {b.kappa - v.kappa:+7.3f}")
    best = results["HON4D"]["visual+nonvisual"]
    print("confusion, HON4D + non-visual (rows: true; summed over repetitions)")
    short = [label[:7] for label in best.labels]
    print(" " * 13 + " ".join(f"{s:>7}" for s in short))
    for label, row in zip(best.labels, best.confusion):
        print(f"{label:12} " + " ".join(f"{n:7d}" for n in row))
    seconds = {"record": round(recorded - started, 1), "features": round(featured - recorded, 1),
               "evaluate": round(evaluated - featured, 1)}
    print(f"seconds: {seconds}")

    if args.save_model:
        model = ActivityModel.fit(described, labels, FeatureSet(descriptor=args.model_descriptor))
        model.save(args.save_model)
        print(f"model ({args.model_descriptor} + non-visual, {len(labels)} detections) saved to {args.save_model}")
    if args.json:
        out = {"kappa": {name: {"visual": round(s["visual"].kappa, 4), "visual+nonvisual": round(
            s["visual+nonvisual"].kappa, 4), "se": round(s["visual"].se, 4), "se_nonvisual": round(
            s["visual+nonvisual"].se, 4)} for name, s in results.items()},
            "detections": len(usable), "unknown": len(detections) - len(usable), "labels": dict(counts),
            "confusion": {"labels": best.labels, "rows": best.confusion.tolist()}, "seconds": seconds}
        Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
