"""The `bwi` command: run missions, check and draw trees, list skills, replay traces.

Input mistakes print `file:line:col: message` lines and exit 2; a wrong argument prints
usage and exits 2. Exit codes of `bwi run`: 0 succeeded, 1 failed, 2 invalid input,
3 partly done (the tree succeeded but part of the job was skipped: the summary says what),
130 interrupted (the robot is stopped first).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from skills.base import PluginError
from world.diagnostics import LoadError

if TYPE_CHECKING:
    from world.stop import StopRequest

EXIT_OK, EXIT_FAILED, EXIT_INVALID, EXIT_INTERRUPTED = 0, 1, 2, 130


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("bwibots")
    except PackageNotFoundError:  # run from a checkout that was never installed
        return "unknown (not installed)"


def _seed(text: str) -> int:
    """A random seed as numpy takes it: a whole number, 0 or more."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid seed {text!r}: a whole number, 0 or more") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"invalid seed {value}: a whole number, 0 or more")
    return value


def _fault(text: str) -> object:
    from hal.sim.faults import FaultError, parse_fault

    try:
        return parse_fault(text)
    except FaultError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _package_folder(text: str) -> Path:
    from app.scaffold import package_folder

    try:
        return package_folder(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _parser() -> argparse.ArgumentParser:
    from app.cli_view import add_server_arguments

    p = argparse.ArgumentParser(prog="bwi", description="bwibots: building-wide service robots.")
    p.add_argument("--version", action="version", version=f"bwi {_version()}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="run a mission (in simulation by default)")
    run.add_argument("mission", help="mission file, or the name of an example (bwi examples lists them)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                     help="set one of the mission's params: (repeatable), e.g. --set person=carol")
    run.add_argument("--building", help="use this building instead of the mission's")
    run.add_argument("--seed", type=_seed, help="random seed, 0 or more (default: the mission's)")
    run.add_argument("--person", dest="people", action="append", default=[], metavar="NAME@LOCATION",
                     help="put a person in a location (repeatable); new people join the building")
    run.add_argument("--people", dest="people_file", metavar="FILE",
                     help="a people and items file for the building (world/people_file.py; for BWI map folders)")
    run.add_argument("--fault", dest="faults", action="append", default=[], type=_fault, metavar="KIND@TIME[:ARGS]",
                     help="make something go wrong in the simulation (repeatable), e.g. lidar_dropout@30:5, "
                          "door_jam@0:d1_101, kidnap@40, elevator_out@0:elev_east, kill@60 (README: Faults)")
    run.add_argument("--start", metavar="LOCATION",
                     help="start the robot in this location, or 'charger' (the default, where there is one)")
    run.add_argument("--hal", choices=["sim", "ros"], help="the backend: the simulation (default) or a robot over "
                     "ROS 1 (move_base and amcl running, or bwi sim serve)")
    run.add_argument("--ns", metavar="NAMESPACE", help="with --hal ros: the robot's ROS namespace, e.g. /r1")
    run.add_argument("--journal", metavar="FILE", help="keep a journal of what the mission must not lose "
                     "(written atomically after every action), to --resume from after a crash")
    run.add_argument("--resume", metavar="JOURNAL", help="continue the mission a crashed run journalled in JOURNAL "
                     "(same mission, seed and --set), and go on journalling there")
    run.add_argument("--trace", metavar="FILE", help="write the trace as JSON Lines")
    run.add_argument("--mcap", metavar="FILE", help="record the run as MCAP for Foxglove (maps, poses, scans, "
                     "events, node statuses)")
    run.add_argument("--data", metavar="DIR", help="keep learned data and caches here (default: $BWI_DATA, else "
                     "the user's data folder; bwi data says where)")
    run.add_argument("--quiet", action="store_true", help="no status line or progress bar while it runs (the "
                     "summary is still printed: --summary json for one document, or send it to /dev/null)")
    run.add_argument("--summary", choices=["text", "json"], default="text",
                     help="how to print what the run did (json: one document on standard output)")
    run.add_argument("--gui", action="store_true", help="open the simulation's window to watch (needs a display)")
    run.add_argument("--interactive", action="store_true",
                     help="answer the robot's questions yourself, at the terminal, for whoever it asks")
    run.add_argument("--speech", action="store_true",
                     help="speak and listen for real: Festival and pocketsphinx (scripts/install-debian.sh)")
    run.add_argument("--plot", metavar="FILE", help="draw the robot's route and where it asked on the floor maps "
                     "(.png, .svg or .pdf)")
    run.add_argument("--view", action="store_true",
                     help="watch it in the browser: serve a live page (and each robot's touchscreen) beside the run; "
                          "at a terminal, kept open after it until Ctrl-C")
    run.add_argument("--pace", type=float, metavar="RATE", default=0.0,
                     help="hold the simulation to RATE times real time, to watch it (default: as fast as it can)")
    run.add_argument("--record-people", metavar="DIR",
                     help="save each person the robot's body tracker followed, with what they were doing, here "
                          "(for bench/activity.py); in the simulation, people then do things near the robot "
                          "(the mission's world: activities, else a scene about every 20 s)")
    add_server_arguments(run)
    run.add_argument("--timings", action="store_true",
                     help="put planner wall times (ms) into the trace (it is then no longer the same on every run)")

    val = sub.add_parser("validate", help="check tree and mission files (folders recursively)")
    val.add_argument("paths", nargs="+", metavar="PATH")

    sk = sub.add_parser("skills", help="list the skills with their ports")
    sk.add_argument("--json", action="store_true", help="machine-readable output")
    sk.add_argument("--groot", metavar="FILE.xml", help="write every skill's BT.CPP node model here, for Groot2's "
                    "palette")

    cv = sub.add_parser("convert", help="convert a tree between YAML and BehaviorTree.CPP v4 XML (Groot2)")
    cv.add_argument("tree", help="tree file (.yaml or .xml)")
    cv.add_argument("--to", choices=["yaml", "xml"], required=True, help="the format to write")
    cv.add_argument("-o", "--output", metavar="FILE", help="write here (to YAML: the main tree; each subtree it uses "
                    "goes beside it as ID.yaml) instead of standard output")

    sc = sub.add_parser("schema", help="write JSON Schemas for tree and mission files")
    sc.add_argument("--out", metavar="DIR", help="write tree.schema.json and mission.schema.json here "
                    "(default: print both as one JSON document)")

    rp = sub.add_parser("replay", help="show the tree with each node's status at a tick of a trace")
    rp.add_argument("trace", help="trace file (.jsonl) from bwi run --trace")
    rp.add_argument("--tick", type=int, help="tick to show (default: the last)")

    rd = sub.add_parser("render", help="draw a tree file")
    rd.add_argument("tree", help="tree file (trees/*.yaml, or BT.CPP .xml)")
    rd.add_argument("--format", choices=["unicode", "dot", "svg"], default="unicode")
    rd.add_argument("-o", "--output", metavar="FILE", help="write here instead of standard output")
    rd.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    world = sub.add_parser("world", help="inspect a building")
    wsub = world.add_subparsers(dest="world_command", required=True, metavar="WHAT")
    info = wsub.add_parser("info", help="floors, sizes and counts")
    info.add_argument("building", help="'default', a multimap, a floor's map YAML or a compact building")
    info.add_argument("--json", action="store_true")
    info.add_argument("--people", metavar="FILE", help="a people and items file for it (world/people_file.py)")
    draw = wsub.add_parser("render", help="draw a floor with rooms, doors and objects labelled")
    draw.add_argument("building")
    draw.add_argument("--floor", help="floor name, or 'all' for every floor (default: the first)")
    draw.add_argument("-o", "--output", required=True, metavar="FILE", help="picture file: .png, .svg or .pdf")
    sub.add_parser("examples", help="list the example missions that ship with bwibots (bwi run NAME runs one)")
    new = sub.add_parser("new", help="start a package of your own: skills, trees, missions and a trace test")
    new.add_argument("folder", metavar="DIR", type=_package_folder,
                     help="folder to create; its name is the package's (e.g. mylab)")
    data = sub.add_parser("data", help="the reference data sets (where they come from, where they are; get fetches "
                          "them) and where learned data and caches are kept (--clear removes those)")
    data.add_argument("action", nargs="?", choices=["list", "get"], default="list",
                      help="list (the default): each data set's origin and where it is found, and the learned data; "
                           "get: download data sets (all, or those named) into the data folder")
    data.add_argument("names", nargs="*", metavar="NAME", help="data sets (utexas_gdc, ispy; default: all)")
    data.add_argument("--data", metavar="DIR", help="this folder instead of $BWI_DATA or the user's data folder")
    data.add_argument("--clear", action="store_true", help="delete the learned data kept there (dialog policies, "
                      "values); data sets stay")
    data.add_argument("--force", action="store_true", help="with get: download even where the data set is found")
    data.add_argument("--archives", metavar="URL", help="with get: fetch repository archives from this server, laid "
                      "out as GitHub's (default: $BWI_DATA_ARCHIVES, else https://github.com)")
    from app import cli_fleet, cli_language, cli_sim, cli_sweep, cli_view

    cli_language.add_parser(sub)
    cli_sweep.add_parsers(sub)
    cli_sim.add_parser(sub)
    cli_view.add_view_command(sub)
    cli_fleet.add_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    try:
        return _main(argv)
    except KeyboardInterrupt:  # Ctrl-C where there is nothing to stop first (bwi chat, understand, the parser ...)
        print("\nbwi: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _main(argv: list[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:2] == ["sweep", "report"]:  # a command of its own, under the name people look for
        argv[:2] = ["sweep-report"]
    args = _parser().parse_args(argv)
    from app import cli_data, cli_fleet, cli_language, cli_sim, cli_sweep, cli_trees, cli_view, cli_world

    handler = {"run": _run, "validate": cli_trees.validate, "skills": cli_trees.skills, "schema": cli_trees.schema,
               "replay": cli_trees.replay, "render": cli_trees.render, "convert": cli_trees.convert,
               "world": cli_world.world, "data": cli_data.data, "examples": _examples, "new": _new, "sim": cli_sim.sim,
               "view": cli_view.view, "fleet": cli_fleet.fleet, "understand": cli_language.understand,
               "chat": cli_language.chat, "lexicon": cli_language.lexicon, "sweep": cli_sweep.sweep,
               "sweep-report": cli_sweep.report}[args.command]
    try:
        return handler(args)
    except LoadError as exc:
        for d in exc.diagnostics:
            print(d, file=sys.stderr)
        return EXIT_INVALID
    except PluginError as exc:
        print(f"bwi: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except BrokenPipeError:  # `bwi examples | head`: the reader has gone
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except OSError as exc:  # an output path that cannot be written, say
        print(f"bwi {args.command}: {exc.strerror or exc}: {exc.filename or ''}", file=sys.stderr)
        return EXIT_INVALID


def _run(args: argparse.Namespace) -> int:
    from app.interrupt import ctrl_c_requests
    from world.stop import StopRequest

    stop = StopRequest()  # Ctrl-C from here to the end of the run: the runner stops at the end of its tick
    restore = ctrl_c_requests(stop)
    try:
        return _run_mission(args, stop, restore)
    finally:
        restore()


def _run_mission(args: argparse.Namespace, stop: StopRequest, restore: Callable[[], None]) -> int:
    from app.run.examples import mission_path
    from app.run.mission import load_mission, parse_overrides
    from app.run.progress import StatusLine
    from app.run.runner import MissionAborted, Runner
    from hal.interfaces import BackendError
    from hal.sim.world import SimulationError
    from world.render import output_problem

    if args.plot and (problem := output_problem(args.plot)):
        print(f"bwi run: --plot: {problem}", file=sys.stderr)
        return EXIT_INVALID
    mission = load_mission(mission_path(args.mission), parse_overrides(args.overrides), args.building, args.seed,
                           args.people, args.start, args.hal, args.people_file, args.faults)
    if args.ns is not None:
        if mission.hal != "ros":
            print("bwi run: --ns is for a robot over ROS (--hal ros)", file=sys.stderr)
            return EXIT_INVALID
        options = mission.hal_options.get("ros", {})
        mission.hal_options = {**mission.hal_options, "ros": {**options, "namespace": args.ns}}
    if args.interactive:
        mission.world = {**mission.world, "interactive": True}
    if args.speech:
        from dialog.speech import available

        if missing := available():
            print(f"bwi run: --speech needs {missing}", file=sys.stderr)
            return EXIT_INVALID
        mission.world = {**mission.world, "speech": True}
    if args.record_people and "activities" not in mission.world:
        mission.world = {**mission.world, "activities": {"every": 20.0}}
    resume = None
    if args.resume:
        from app.run.journal import Journal

        resume = Journal.load(args.resume)
        why = resume.differs(str(Path(mission.file).resolve()), mission.seed, dict(mission.params), mission.building)
        if why or resume.outcome:
            why = why or f"that mission already ended ({resume.outcome}): nothing to resume"
            print(f"bwi run: --resume {args.resume}: {why}", file=sys.stderr)
            return EXIT_INVALID
    journal = Path(args.journal) if args.journal else Path(args.resume) if args.resume else None
    if args.trace:
        Path(args.trace).parent.mkdir(parents=True, exist_ok=True)
    if args.pace < 0:
        print("bwi run: --pace: a rate of 0 or more (0: as fast as it can)", file=sys.stderr)
        return EXIT_INVALID
    stream = open(args.trace, "w", encoding="utf-8") if args.trace else None
    status = StatusLine(None, enabled=not args.quiet and args.summary != "json",
                        narrate=(args.interactive or args.speech) and not args.quiet and args.summary != "json")
    view = None
    try:
        try:
            runner = Runner(mission, trace_stream=stream, keep_trace=False,
                            trace=stream is not None or bool(args.mcap) or args.view, gui=args.gui,
                            timings=args.timings, data=args.data, progress=status.progress, journal=journal,
                            resume=resume, stop=stop)
        except (SimulationError, BackendError) as exc:
            print(f"bwi run: {exc}", file=sys.stderr)
            return EXIT_INVALID
        if problems := runner.unknown_names():
            runner.backend.close()
            raise LoadError(problems)
        status.watch(runner)
        after = [status.tick]
        recording = None
        if args.mcap:
            from app.run.mcap_log import McapLog

            Path(args.mcap).parent.mkdir(parents=True, exist_ok=True)
            recording = McapLog(args.mcap, runner)
            after.append(recording.tick)
        people_log = None
        if args.record_people:
            from app.run.people_log import PeopleLog

            people_log = PeopleLog(args.record_people, runner)
            after.append(people_log.tick)
        if args.view:
            from app.cli_view import LiveView
            from app.view.live import Watched
            from app.view.server import ViewError

            try:
                view = LiveView(Watched.of(runner), args.host, args.port)
                view.start(args.quiet)
            except ViewError as exc:
                runner.backend.close()
                print(f"bwi run: --view: {exc}", file=sys.stderr)
                return EXIT_INVALID
            after.append(view.tick)
        if args.pace > 0:
            from hal.clock import Pacer

            pacer = Pacer(args.pace)
            after.append(lambda: pacer.wait(runner.clock.now()))
        started = time.perf_counter()
        try:
            result = runner.run(after_tick=lambda: [step() for step in after])
        finally:
            if recording is not None:
                recording.close()
            if people_log is not None:
                saved = people_log.close()
                if args.summary != "json":
                    print(f"bwi run: {saved} detections of people saved in {args.record_people}", file=sys.stderr)
            if view is not None:
                view.end()
        wall = time.perf_counter() - started
    except (MissionAborted, KeyboardInterrupt) as exc:
        status.close()
        if view is not None:
            view.stop()
        if isinstance(exc, KeyboardInterrupt):
            print("bwi: interrupted; the robot was stopped", file=sys.stderr)
            return EXIT_INTERRUPTED
        print(f"bwi: {exc} (the robot was stopped)", file=sys.stderr)
        return EXIT_FAILED
    finally:
        restore()  # the run is over: Ctrl-C is Ctrl-C again (it ends the view kept open after it)
        status.close()
        if stream is not None:
            stream.close()
    if stop.requested:  # after the run's last tick: it ended, and the robot with it
        print("bwi: interrupted; the robot was stopped", file=sys.stderr)
        return EXIT_INTERRUPTED
    if args.summary == "json":
        print(json.dumps({**runner.report(result, wall), **({"route_picture": args.plot} if args.plot else {})},
                         indent=1))
    else:  # --quiet hides what goes by while it runs, not what it did
        why = f" ({result.reason})" if result.reason else ""
        resumed_at = runner.summary.earlier_seconds
        print(f"mission {mission.name} {result.outcome}{why} after {result.ticks} ticks, "
              f"{result.time:.1f} s of mission time" + (f" in this part, resumed at {resumed_at:.1f} s" if resumed_at else ""))
        print("\n".join(runner.summary.lines(result.time, wall, width=shutil.get_terminal_size((100, 24)).columns)))
    if args.plot:
        from app.run.route_plot import plot_route

        plot_route(runner.context.building, runner.summary.route, runner.summary.asked, args.plot)
        if args.summary != "json":
            print(f"  route: {args.plot}")
    if view is not None:
        if sys.stdin.isatty():  # a person at a terminal may still want to look; a script goes on
            view.linger()
        view.stop()
    return result.exit_code


def _examples(args: argparse.Namespace) -> int:
    import textwrap

    from app.run.examples import describe, example_missions, missions_folder, trees_folder

    width = shutil.get_terminal_size((100, 24)).columns
    print(f"example missions ({missions_folder()}):")
    for name, path in example_missions().items():
        print("\n".join(textwrap.wrap(describe(path), width, initial_indent=f"  {name:16} ",
                                      subsequent_indent=" " * 19)))
    print(f"their trees: {trees_folder()}")
    print("run one by name (bwi run delivery --set person=carol); start your own with bwi new DIR")
    return EXIT_OK


def _new(args: argparse.Namespace) -> int:
    from app.scaffold import scaffold

    made = scaffold(args.folder)
    for line in made:
        print(line)
    return EXIT_OK


def entry() -> None:
    """Console-script entry point."""
    sys.exit(main())
