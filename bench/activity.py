"""Activity recognition from patrols (Section 9, Figure 15): the five descriptors, with and without
the non-visual features, on a dataset the robot records while it patrols the simulated building
with people doing things near it, and with them but the robot's position left out (the position
feature could tell where an activity was staged rather than what it looked like).

The dataset: `missions/patrol.yaml` patrolling for `--seconds` of simulated time per seed, with a
scene every `--every` seconds (hal/sim/humans/director.py: the ten activities, mixed as there
assumed, passers-by common and gestures rare, staged wherever the robot is) and the building's
people walking their routes about it, each detection recorded by the robot's own body tracker with
its true label and what it was of (a person, or clutter, a partial body, two people overlapping:
bwi run --record-people). Seeds run on a local Ray with `--workers` workers, or on a cluster
(`--address`; its workers must share the `--data` folder).

Recordings are kept in `--data`/KEY/seed_N, KEY a hash of the settings that make them (seconds,
every) and of the source of every module that does (`recording_key`): a recording is reused only
when it was made by the same code with the same settings (`--fresh`: record again all the same).

The evaluation: stratified 6-fold cross-validation repeated 10 times (perception/activity/
evaluation.py), codebooks and SVM learned inside each fold; kappa per repetition, its mean and
standard error. Per-frame features are computed once per detection for all folds; recording time,
feature time and evaluation time are reported apart.

    python bench/activity.py [--seeds 8] [--seconds 1500] [--every 6] [--workers 2 | --address A] [--data DIR]
                             [--json FILE] [--save-model FILE --model-descriptor HOJ3D]

JSON keys: kappa: {COV: {visual, visual+nonvisual, visual+nonvisual-position, se, se_nonvisual,
se_nonvisual_position}, HOJ3D, PRM, HODV, HON4D}, detections, unknown (too short to describe),
labels (counts), detections_by_source ({person, clutter, partial, overlap}: counts), by_label_source
({label: {source: count}}), confusion (HON4D+non-visual: labels, rows true), recording (key,
settings, reused), seconds: {record, features, evaluate}.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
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
    SOURCES,
    RecordingError,
    load_recording,
)
from perception.activity.evaluation import cross_validate  # noqa: E402
from perception.activity.model import ActivityModel, FeatureSet, describe  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FOLDS = 6  # stratified k-fold, as the paper's Figure 15
# What makes a recording: the patrol, the simulation of people and their bodies, the Kinect, the
# tracker and how detections are saved. A change to any of them is a new recording.
RECORDED_BY = ("bench/activity.py", "missions/patrol.yaml", "hal/sim/humans", "hal/sim/skeletons.py",
               "hal/sim/people.py", "hal/sim/bodies.py", "perception/activity/tracker.py",
               "perception/activity/detection.py", "app/run/people_log.py")
CONDITIONS = (("visual", "se"), ("visual+nonvisual", "se_nonvisual"),
              ("visual+nonvisual-position", "se_nonvisual_position"))


def recording_key(settings: dict, root: Path = ROOT) -> str:
    """A hash of the recording settings and of the source of the modules that make recordings."""
    digest = hashlib.sha256(json.dumps(settings, sort_keys=True).encode())
    for name in RECORDED_BY:
        path = root / name
        for file in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            digest.update(str(file.relative_to(root)).encode() + b"\0" + file.read_bytes())
    return digest.hexdigest()[:16]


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
    settings = {"seconds": args.seconds, "every": args.every}
    key = recording_key(settings)
    home = args.data / key
    home.mkdir(parents=True, exist_ok=True)
    (home / "settings.json").write_text(json.dumps({**settings, "modules": list(RECORDED_BY)}, indent=1))
    folders = [home / f"seed_{seed}" for seed in range(args.seeds)]
    missing = [i for i, f in enumerate(folders) if args.fresh or not (f / "index.json").exists()]
    print(f"recordings {home}: {args.seeds - len(missing)} of {args.seeds} seeds reused, {len(missing)} to record",
          file=sys.stderr)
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
    sources = Counter(d.source for d in usable)
    by_label_source = {label: dict(Counter(d.source for d in usable if d.label == label))
                       for label in sorted(set(labels))}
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
    print("sources: " + ", ".join(f"{s} {sources.get(s, 0)}" for s in SOURCES) + "; by label: " +
          "; ".join(f"{label} " + ", ".join(f"{s} {n}" for s, n in split.items())
                    for label, split in by_label_source.items()))
    print(f"{'descriptor':10} {'visual':>15} {'+non-visual':>15} {'gain':>7} {'+nv - position':>15} {'gain':>7}")
    for name, scores in results.items():
        v, b, p = scores["visual"], scores["visual+nonvisual"], scores["visual+nonvisual-position"]
        print(f"{name:10} {v.kappa:8.3f} ± {v.se:.3f} {b.kappa:8.3f} ± {b.se:.3f} {b.kappa - v.kappa:+7.3f} "
              f"{p.kappa:8.3f} ± {p.se:.3f} {p.kappa - v.kappa:+7.3f}")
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
        kappa = {name: {**{c: round(s[c].kappa, 4) for c, _ in CONDITIONS}, **{se: round(s[c].se, 4)
                                                                                for c, se in CONDITIONS}}
                 for name, s in results.items()}
        out = {"kappa": kappa, "detections": len(usable), "unknown": len(detections) - len(usable),
               "labels": dict(counts), "detections_by_source": {s: sources.get(s, 0) for s in SOURCES},
               "by_label_source": by_label_source,
               "confusion": {"labels": best.labels, "rows": best.confusion.tolist()},
               "recording": {"key": key, "settings": settings, "seeds": args.seeds,
                             "reused": args.seeds - len(missing)}, "seconds": seconds}
        Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
