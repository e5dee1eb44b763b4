"""`bwi sweep`: a mission for every seed and grid combination, on Ray; `bwi sweep report`: its figures.

Exit codes: 0 every run finished (whatever each mission's outcome: that is data), 1 some run crashed
twice (its error is in its file and the table), 2 invalid input (nothing was launched), 130
interrupted (the finished runs are kept: the same command with --resume runs the rest).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

EXIT_OK, EXIT_FAILED, EXIT_INVALID, EXIT_INTERRUPTED = 0, 1, 2, 130


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"invalid number of workers {text!r}: 1 or more")
    return value


def add_parsers(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run a mission for many seeds and parameters on Ray "
                                     "(bwi sweep report DIR: means, confidence intervals, plots)")
    p.add_argument("mission", help="mission file, or the name of an example")
    p.add_argument("--seeds", default="0", help="seeds: 1-100, 7, or a list: 1-5,9 (default: 0)")
    p.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2,...",
                   help="run every value (repeatable: every combination); KEY is a parameter of the "
                        "mission's tree, or building, people (a people file) or start")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="set one of the mission's params in every run (repeatable)")
    p.add_argument("--building", help="use this building in every run instead of the mission's")
    p.add_argument("--person", dest="people", action="append", default=[], metavar="NAME@LOCATION",
                   help="put a person in a location in every run (repeatable), as bwi run --person does")
    p.add_argument("--out", required=True, metavar="DIR", help="the sweep's folder: one file per run, and the table")
    p.add_argument("--resume", action="store_true", help="go on with the sweep in --out: run only what is missing")
    p.add_argument("--trace", action="store_true", help="keep each run's trace (runs/KEY.trace.jsonl)")
    p.add_argument("--workers", type=_workers, metavar="N",
                   help="runs at once (default: the machine's cores, or the cluster's CPUs)")
    p.add_argument("--address", metavar="ADDRESS", help="a running Ray cluster: HOST:PORT of its head, "
                   "ray://HOST:PORT (Ray Client) or auto (default: start a local Ray for the sweep)")
    p.add_argument("--no-ship", action="store_true", help="with --address: the workers see this folder at the same "
                   "path (a shared file system), so do not copy it to them")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")

    r = sub.add_parser("sweep-report", prog="bwi sweep report")  # `bwi sweep report DIR`: cli.main maps it
    r.add_argument("folder", metavar="DIR", help="a sweep's --out folder")
    r.add_argument("--plot", metavar="FILE", help="where to draw the plots (default: DIR/report.png)")


def sweep(args: argparse.Namespace) -> int:
    from app.cli.interrupt import ctrl_c_requesting
    from app.run.mission import parse_overrides
    from app.sweep.mission_run import RunTask, run_mission
    from app.sweep.plan import Sweep, check, parse_grid, parse_seeds, runs
    from app.sweep.pool import Job, PoolError, RayPool, reachable, shipped
    from app.sweep.store import SweepFolder
    from world.stop import StopRequest

    if args.address:  # a cluster that does not answer is found out in seconds, before the missions are checked
        try:
            reachable(args.address)
        except PoolError as exc:
            print(f"bwi sweep: {exc}", file=sys.stderr)
            return EXIT_INVALID
    plan = Sweep(mission=args.mission, seeds=parse_seeds(args.seeds), grid=parse_grid(args.grid),
                 set=parse_overrides(args.overrides), building=args.building, trace=args.trace, people=args.people)
    every = runs(plan)
    base = Path.cwd()
    check(plan, base)
    folder = SweepFolder.open(args.out, plan, args.resume)
    done = folder.done()
    todo = [r for r in every if r.key not in done]
    say = (lambda text: None) if args.quiet else (lambda text: print(text, file=sys.stderr, flush=True))
    say(f"sweep: {len(every)} runs of {args.mission}" + (f"; {len(done)} already done, running {len(todo)}"
                                                         if done else ""))
    crashed = 0
    interrupted = False
    started = time.perf_counter()
    if todo:
        ship = bool(args.address) and not args.no_ship
        out = Path(args.out).resolve()
        leave_out = [str(out.relative_to(base))] if out.is_relative_to(base) else []
        try:
            pool = RayPool(args.workers, args.address, shipped(base, leave_out) if ship else None)
        except PoolError as exc:
            print(f"bwi sweep: {exc}", file=sys.stderr)
            return EXIT_INVALID
        folder.begin(plan)
        by_key = {r.key: r for r in todo}
        jobs = [Job(r.key, (RunTask(plan, r.seed, r.params, None if ship else str(base)),)) for r in todo]
        progress = _Progress(len(every), len(done), pool.slots, enabled=not args.quiet)
        stop = StopRequest()
        try:
            with ctrl_c_requesting(stop):  # a first Ctrl-C asks the loop to stop; a second one raises at once
                for outcome in pool.run(run_mission, jobs, stop):
                    record = folder.save(by_key[outcome.key], outcome)
                    crashed += not outcome.ok
                    progress.finished(record)
        except KeyboardInterrupt:  # the second Ctrl-C, inside Ray
            stop.request()
        finally:
            interrupted = stop.requested
            progress.close()
            pool.close()
    rows = folder.write_table(every)
    finished = sum(r["status"] == "done" for r in rows)
    wall = time.perf_counter() - started
    say(f"sweep: {finished} of {len(every)} runs done, {crashed} crashed twice; wall {wall:.1f} s; "
        f"table: {Path(args.out) / 'results.csv'} ({len(rows)} rows)")
    if interrupted:
        print(f"bwi sweep: interrupted with {len(every) - finished} runs to go; the same command with --resume "
              f"runs them", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_FAILED if crashed else EXIT_OK


def report(args: argparse.Namespace) -> int:
    from app.sweep import report as figures
    from app.sweep.store import read_results

    rows = read_results(args.folder)
    if not rows:
        print(f"bwi sweep report: {args.folder} has no finished runs yet", file=sys.stderr)
        return EXIT_FAILED
    table = figures.groups(rows)
    print("\n".join(figures.lines(table)))
    path = args.plot or os.path.join(args.folder, "report.png")
    figures.plot(table, path)
    print(f"plot: {path}")
    return EXIT_OK


class _Progress:
    """A rich progress bar at a terminal (done / running / failed, ETA); a line per run elsewhere."""

    def __init__(self, total: int, done: int, slots: int, enabled: bool):
        self.done, self.failed, self.slots, self.total = done, 0, slots, total
        self.enabled, self.bar = enabled, None
        if enabled and sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

            self.bar = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                                TextColumn("done {task.fields[done]} · running {task.fields[running]} · "
                                           "failed {task.fields[failed]}"), TextColumn("ETA"), TimeRemainingColumn(),
                                console=Console(stderr=True))
            self.task = self.bar.add_task("sweep", total=total, completed=done, **self._fields())
            self.bar.start()

    def _fields(self) -> dict[str, int]:
        return {"done": self.done, "failed": self.failed,
                "running": min(self.slots, self.total - self.done - self.failed)}

    def finished(self, record: dict) -> None:
        if record["status"] == "done":
            self.done += 1
        else:
            self.failed += 1
        if self.bar is not None:
            self.bar.update(self.task, advance=1, **self._fields())
        elif self.enabled:
            params = "".join(f" {k}={v}" for k, v in record["params"].items())
            what = (f"{record['summary']['outcome']} in {record['seconds']:.1f} s" if record["status"] == "done"
                    else f"crashed {record['attempts']} times: {record['error']}")
            print(f"run {self.done + self.failed}/{self.total} seed={record['seed']}{params}: {what}", file=sys.stderr,
                  flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()
