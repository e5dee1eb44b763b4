"""`bwi run MISSION`: its options, read once into `RunOptions`, and the run as five named steps, each
testable alone: check the inputs, build the mission, start the runner and attach its outputs (trace,
MCAP, people log, live view, pace), run it, report what it did.

Exit codes: 0 succeeded, 1 failed, 2 invalid input (nothing has moved), 3 partly done (the summary says
what was skipped), 130 interrupted (the robot is stopped first: a Ctrl-C is a stop request the runner
honours at the end of its tick, app/cli/interrupt.py).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from app.cli.run_outputs import Outputs
from world.diagnostics import LoadError

if TYPE_CHECKING:
    from app.run.journal import Journal
    from app.run.mission import Mission
    from app.run.progress import StatusLine
    from app.run.runner import Runner, RunResult
    from world.stop import StopRequest

EXIT_FAILED, EXIT_INVALID, EXIT_INTERRUPTED = 1, 2, 130


class RunInputError(Exception):
    """An option or input of `bwi run` that is wrong: said as `bwi run: ...`, exit 2, before anything moves."""


@dataclass(frozen=True)
class RunOptions:
    """Everything `bwi run` was told, as plain data (one field per option of its parser)."""

    mission: str
    overrides: list[str] = field(default_factory=list)
    building: str | None = None
    seed: int | None = None
    people: list[str] = field(default_factory=list)
    people_file: str | None = None
    faults: list[Any] = field(default_factory=list)
    start: str | None = None
    hal: str | None = None
    ns: str | None = None
    journal: str | None = None
    resume: str | None = None
    trace: str | None = None
    mcap: str | None = None
    start_time: str | None = None
    foxglove: int | None = None
    data: str | None = None
    quiet: bool = False
    summary: str = "text"
    gui: bool = False
    interactive: bool = False
    speech: bool = False
    plot: str | None = None
    view: bool = False
    pace: float = 0.0
    record_people: str | None = None
    host: str = "127.0.0.1"
    port: int = 0
    bind: str | None = None
    tls: list[str] | None = None
    timings: bool = False

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> RunOptions:
        return cls(**{f.name: getattr(args, f.name) for f in fields(cls)})

    @property
    def shows_progress(self) -> bool:
        """A status line while it runs: not with --quiet, nor when the summary is a JSON document."""
        return not self.quiet and self.summary != "json"


def seed(text: str) -> int:
    """A random seed as numpy takes it: a whole number, 0 or more."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid seed {text!r}: a whole number, 0 or more") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"invalid seed {value}: a whole number, 0 or more")
    return value


def fault(text: str) -> object:
    """A fault as `--fault KIND@TIME[:ARGS]` writes it (hal/sim/faults.py)."""
    from hal.sim.faults import FaultError, parse_fault

    try:
        return parse_fault(text)
    except FaultError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def add_parser(sub: argparse._SubParsersAction) -> None:
    from app.cli.view import add_server_arguments, port_number

    FOXGLOVE_PORT = 8766  # app/view/foxglove_live.py's DEFAULT_PORT, kept here so the parser stays light

    run = sub.add_parser("run", help="run a mission (in simulation by default)")
    run.add_argument("mission", help="mission file, or the name of an example (bwi examples lists them)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                     help="set one of the mission's params: (repeatable), e.g. --set person=carol")
    run.add_argument("--building", help="use this building instead of the mission's")
    run.add_argument("--seed", type=seed, help="random seed, 0 or more (default: the mission's)")
    run.add_argument("--person", dest="people", action="append", default=[], metavar="NAME@LOCATION",
                     help="put a person in a location (repeatable); new people join the building")
    run.add_argument("--people", dest="people_file", metavar="FILE",
                     help="a people and items file for the building (world/people_file.py; for BWI map folders)")
    run.add_argument("--fault", dest="faults", action="append", default=[], type=fault, metavar="KIND@TIME[:ARGS]",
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
    run.add_argument("--mcap", metavar="FILE", help="record the run as MCAP for Foxglove (maps, tf, scans, the "
                     "scene: doors, people, paths; events, node statuses)")
    run.add_argument("--start-time", metavar="ISO", help="with --mcap or --foxglove: the wall-clock time the run's "
                     "log times start from, e.g. 2026-12-24T10:00:00Z (default: now; the same one, the same file)")
    run.add_argument("--foxglove", nargs="?", const=FOXGLOVE_PORT, type=port_number, metavar="PORT",
                     help=f"serve the run live to Foxglove (foxglove-sdk's WebSocket server, default port "
                          f"{FOXGLOVE_PORT}), the channels --mcap records; --host, --bind and --tls as for --view")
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


def run_command(args: argparse.Namespace) -> int:
    """`bwi run`: Ctrl-C, from here to the end of the run, asks the runner to stop at the end of its tick."""
    from app.cli.interrupt import ctrl_c_requests
    from world.stop import StopRequest

    options = RunOptions.from_args(args)
    stop = StopRequest()
    restore = ctrl_c_requests(stop)
    try:
        return run_mission(options, stop, restore)
    except RunInputError as error:
        print(f"bwi run: {error}", file=sys.stderr)
        return EXIT_INVALID
    finally:
        restore()


def run_mission(options: RunOptions, stop: StopRequest, restore: Callable[[], None] = lambda: None) -> int:
    """The five steps; raises RunInputError or LoadError for inputs that are wrong."""
    from app.run.progress import StatusLine
    from app.run.runner import MissionAborted

    check_inputs(options)
    mission, resume = build_mission(options)
    if options.trace:
        Path(options.trace).parent.mkdir(parents=True, exist_ok=True)
    stream = open(options.trace, "w", encoding="utf-8") if options.trace else None
    status = StatusLine(None, enabled=options.shows_progress,
                        narrate=(options.interactive or options.speech) and options.shows_progress)
    outputs: Outputs | None = None
    try:
        try:
            runner = start_runner(options, mission, resume, stop, status, stream)
            outputs = attach_outputs(options, runner, status)
            result, wall = run_ticks(runner, outputs, options)
        except (MissionAborted, KeyboardInterrupt) as exc:
            status.close()
            if outputs is not None:
                outputs.stop_servers()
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
    report(options, mission, runner, result, wall)
    if (outputs.view is not None or outputs.foxglove is not None) and sys.stdin.isatty():
        outputs.linger()  # a person at a terminal may still want to look; a script goes on
    outputs.stop_servers()
    return result.exit_code


def check_inputs(options: RunOptions) -> None:
    """The options that can be judged before the mission is read."""
    if options.plot:
        from world.render import output_problem  # matplotlib: half a second of every run's start, for --plot only

        if problem := output_problem(options.plot):
            raise RunInputError(f"--plot: {problem}")
    if options.pace < 0:
        raise RunInputError("--pace: a rate of 0 or more (0: as fast as it can)")
    given = view_options_given(options)
    if not options.view and options.foxglove is None and given:
        raise RunInputError(f"{', '.join(given)}: the view's options, and there is no view (add --view)")
    if not options.view and "--port" in given:
        raise RunInputError("--port is the view's, and there is no view: Foxglove's port is --foxglove PORT")
    if options.start_time is not None:
        from app.run.mcap_log import start_time_ns

        if not options.mcap and options.foxglove is None:
            raise RunInputError("--start-time is for --mcap or --foxglove")
        try:
            start_time_ns(options.start_time)
        except ValueError as error:
            raise RunInputError(str(error)) from None


def view_options_given(options: RunOptions) -> list[str]:
    """The view's options given other than as their defaults."""
    from app.cli.view import DEFAULT_PORT

    given = {"--host": options.host != "127.0.0.1", "--bind": options.bind is not None,
             "--port": options.port not in (0, DEFAULT_PORT), "--tls": options.tls is not None}
    return [option for option, differs in given.items() if differs]


def build_mission(options: RunOptions) -> tuple[Mission, Journal | None]:
    """The mission file read and checked (LoadError), with what the command line adds to it, and the
    journal it resumes from, if any."""
    from app.run.examples import mission_path
    from app.run.mission import load_mission, parse_overrides

    mission = load_mission(mission_path(options.mission), parse_overrides(options.overrides), options.building,
                           options.seed, options.people, options.start, options.hal, options.people_file,
                           options.faults)
    if options.ns is not None:
        if mission.hal != "ros":
            raise RunInputError("--ns is for a robot over ROS (--hal ros)")
        ros = mission.hal_options.get("ros", {})
        mission.hal_options = {**mission.hal_options, "ros": {**ros, "namespace": options.ns}}
    if options.interactive:
        mission.world = {**mission.world, "interactive": True}
    if options.speech:
        from dialog.speech import available

        if missing := available():
            raise RunInputError(f"--speech needs {missing}")
        mission.world = {**mission.world, "speech": True}
    if options.record_people and "activities" not in mission.world:
        mission.world = {**mission.world, "activities": {"every": 20.0}}
    resume = None
    if options.resume:
        from app.run.journal import Journal

        resume = Journal.load(options.resume)
        why = resume.differs(str(Path(mission.file).resolve()), mission.seed, dict(mission.params), mission.building)
        if why or resume.outcome:
            raise RunInputError(f"--resume {options.resume}: "
                                f"{why or f'that mission already ended ({resume.outcome}): nothing to resume'}")
    return mission, resume


def start_runner(options: RunOptions, mission: Mission, resume: Journal | None, stop: StopRequest,
                 status: StatusLine, stream: IO[str] | None) -> Runner:
    """The runner with its backend up, once the names the mission uses are found in the building."""
    from app.run.runner import Runner
    from hal.interfaces import BackendError
    from hal.sim.world import SimulationError

    journal = Path(options.journal) if options.journal else Path(options.resume) if options.resume else None
    try:
        runner = Runner(mission, trace_stream=stream, keep_trace=False,
                        trace=stream is not None or bool(options.mcap) or options.view or options.foxglove is not None,
                        gui=options.gui,
                        timings=options.timings, data=options.data, progress=status.progress, journal=journal,
                        resume=resume, stop=stop)
    except (SimulationError, BackendError) as exc:
        raise RunInputError(str(exc)) from exc
    if problems := runner.unknown_names():
        runner.backend.close()
        raise LoadError(problems)
    status.watch(runner)
    return runner


def attach_outputs(options: RunOptions, runner: Runner, status: StatusLine) -> Outputs:
    """The status line, the MCAP recording, the people log, the live view and the pace, as asked."""
    outputs = Outputs([status.tick])
    start_ns = None
    if options.mcap or options.foxglove is not None:
        from app.run.mcap_log import start_time_ns

        start_ns = start_time_ns(options.start_time)  # the MCAP and the live server on one clock
    if options.mcap:
        from app.run.mcap_log import McapLog

        Path(options.mcap).parent.mkdir(parents=True, exist_ok=True)
        outputs.recording = McapLog(options.mcap, runner, start_ns)
        outputs.steps.append(outputs.recording.tick)
    if options.foxglove is not None:
        from app.view.foxglove_live import FoxgloveLive
        from app.view.server import ViewError

        outputs.foxglove = FoxgloveLive(runner, options.host, options.foxglove, options.bind, options.tls, start_ns)
        try:
            url = outputs.foxglove.start()
        except ViewError as exc:
            runner.backend.close()
            raise RunInputError(f"--foxglove: {exc}") from exc
        print(f"foxglove: {url} (Foxglove: Open connection, Foxglove WebSocket)", file=sys.stderr, flush=True)
        outputs.steps.append(outputs.foxglove.tick)
    if options.record_people:
        from app.run.people_log import PeopleLog

        outputs.people_log = PeopleLog(options.record_people, runner)
        outputs.steps.append(outputs.people_log.tick)
    if options.view:
        from app.cli.view import LiveView
        from app.view.live import Watched
        from app.view.server import ViewError

        try:
            outputs.view = LiveView(Watched.of(runner), options.host, options.port, options.bind, options.tls)
            outputs.view.start(options.quiet)
        except ViewError as exc:
            runner.backend.close()
            raise RunInputError(f"--view: {exc}") from exc
        outputs.steps.append(outputs.view.tick)
    if options.pace > 0:
        from hal.clock import Pacer

        pacer = Pacer(options.pace)
        outputs.steps.append(lambda: pacer.wait(runner.clock.now()))
    return outputs


def run_ticks(runner: Runner, outputs: Outputs, options: RunOptions) -> tuple[RunResult, float]:
    """Tick to the end (MissionAborted, KeyboardInterrupt: the robot is stopped first); the result and the
    wall time it took."""
    started = time.perf_counter()
    try:
        result = runner.run(after_tick=outputs.after_tick)
    finally:
        outputs.close(options)
    return result, time.perf_counter() - started


def report(options: RunOptions, mission: Mission, runner: Runner, result: RunResult, wall: float) -> None:
    """What the run did: the summary (text or one JSON document) and the route picture, as asked. --quiet
    hides what goes by while it runs, not this."""
    if options.summary == "json":
        print(json.dumps({**runner.report(result, wall), **({"route_picture": options.plot} if options.plot else {})},
                         indent=1))
    else:
        why = f" ({result.reason})" if result.reason else ""
        resumed_at = runner.summary.earlier_seconds
        part = f" in this part, resumed at {resumed_at:.1f} s" if resumed_at else ""
        print(f"mission {mission.name} {result.outcome}{why} after {result.ticks} ticks, "
              f"{result.time:.1f} s of mission time{part}")
        print("\n".join(runner.summary.lines(result.time, wall, width=shutil.get_terminal_size((100, 24)).columns)))
    if options.plot:
        from app.run.route_plot import plot_route

        plot_route(runner.context.building, runner.summary.route, runner.summary.asked, options.plot)
        if options.summary != "json":
            print(f"  route: {options.plot}")
