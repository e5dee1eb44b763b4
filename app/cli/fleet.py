"""`bwi fleet ...`: several robots and one coordinator over MQTT (app/fleet): `up` (a local Mosquitto
broker with a password for every member and an ACL of the contract), `serve` (the coordinator),
`submit`, `status`, `robot` (one robot in a world of its own) and `sim` (several in one world)."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

EXIT_OK, EXIT_INVALID = 0, 2
DEFAULT_FOLDER = "fleet"


def _robots(text: str) -> list[str]:
    import re

    from app.fleet.broker import ROLES
    from app.fleet.contract import ROBOT_NAME

    names = [n for n in text.split(",") if n]
    bad = [n for n in names if not re.match(ROBOT_NAME, n) or n in ROLES]
    if not names or bad:
        raise argparse.ArgumentTypeError(f"robot names are lower case letters, digits and _ (up to 32, not "
                                         f"{', '.join(ROLES)}), separated by commas: not "
                                         f"{', '.join(bad) or repr(text)}")
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"a robot named twice in '{text}'")
    return names


def add_parser(sub: argparse._SubParsersAction) -> None:
    from app.cli.view import add_server_arguments, port_number

    fleet = sub.add_parser("fleet", help="several robots and a coordinator over MQTT (Mosquitto)")
    fsub = fleet.add_subparsers(dest="fleet_command", required=True, metavar="WHAT")
    up = fsub.add_parser("up", help="start a local MQTT broker for a fleet (until Ctrl-C)")
    up.add_argument("--robots", type=_robots, required=True, metavar="NAME,NAME,...",
                    help="the robots that may connect (each gets its own password and topics)")
    up.add_argument("--folder", default=DEFAULT_FOLDER, metavar="DIR",
                    help=f"where the broker's configuration, log and credentials.json go (default ./{DEFAULT_FOLDER})")
    up.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    up.add_argument("--port", type=port_number, default=1883, help="port to listen on (default 1883; 0: any free one)")
    serve = fsub.add_parser("serve", help="the coordinator: take tasks, auction them to the robots, keep the board")
    _connection(serve)
    serve.add_argument("--journal", metavar="FILE", help="the task board's SQLite journal (default: beside the "
                       "credentials, board.sqlite); started again on it, the coordinator goes on from it")
    serve.add_argument("--allocation", choices=("auction", "random", "round_robin", "greedy"), default="auction",
                       help="who gets a task: the lowest bid (default), or a baseline: any robot that can do it, "
                       "the robots in turn, or the nearest idle robot (else the one that frees soonest)")
    serve.add_argument("--seed", type=int, default=0, help="with --allocation random: its seed")
    serve.add_argument("--guide-in", metavar="BUILDING", help="guide visitors in this building (name, map folder or "
                       "data://...): a task `guide --set to=ROOM --set visitor=NAME` is then planned, robots sent to "
                       "stand along the visitor's way (app.fleet.guiding)")
    serve.add_argument("--sim-time", action="store_true", help="keep a simulated world's time (bwi fleet sim), "
                       "answering it step by step, instead of the wall clock: the same course at any machine speed")
    submit = fsub.add_parser("submit", help="give the fleet a task: a mission and its parameters")
    submit.add_argument("mission", type=_mission_name, help="a mission of the robots' catalogues, by name "
                        "(bwi examples, or one of a robot's --missions folder); never a file")
    submit.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    submit.add_argument("--task", metavar="ID", help="the task's name (default: one made up and printed)")
    _connection(submit)
    status = fsub.add_parser("status", help="print the robots and the task board")
    _connection(status)
    robot = fsub.add_parser("robot", help="be one robot of the fleet: bid for tasks, run the missions given")
    robot.add_argument("--name", required=True, help="the robot's name (its broker user)")
    robot.add_argument("--start", metavar="WHERE", help="where it starts: a location or x,y,theta[,floor] "
                       "(default: at the charger)")
    robot.add_argument("--building", default="default", help="the building it is in (default: the default one)")
    robot.add_argument("--pace", type=float, default=0.0, metavar="RATE",
                       help="hold its missions to RATE times real time (default: as fast as they can run)")
    robot.add_argument("--missions", metavar="DIR", help="its own missions (DIR/NAME.yaml, by NAME) besides "
                       "the shipped ones: the catalogue tasks name, read (and their modules imported) at its start")
    _connection(robot)
    sim = fsub.add_parser("sim", help="several robots of the fleet in one simulated world, on one clock "
                          "(they see each other and pass each other in corridors)")
    sim.add_argument("--robots", type=_sim_robots, required=True, metavar="N|NAME,...",
                     help="how many (named r1 ... rN) or their names; each needs its user on the broker")
    sim.add_argument("--building", default="default", help="the building they are in (default: the default one)")
    sim.add_argument("--seed", type=int, default=0, help="the world's seed (default 0)")
    sim.add_argument("--pace", type=float, default=0.0, metavar="RATE",
                     help="hold the world to RATE times real time (default: as fast as it can run)")
    sim.add_argument("--view", action="store_true", help="watch all the robots in the browser (a live page)")
    add_server_arguments(sim)
    _connection(sim)


def _mission_name(text: str) -> str:
    import re

    from app.fleet.contract import MISSION_NAME

    if not re.match(MISSION_NAME, text):
        raise argparse.ArgumentTypeError(f"'{text}' is not a mission's name: a task names a mission of the "
                                         "robots' catalogues (letters, digits, _ and -; bwi examples lists the "
                                         "shipped ones), never a file (give it to a robot: bwi fleet robot --missions)")
    return text


def _sim_robots(text: str) -> list[str]:
    if text.isdigit():
        if not 1 <= int(text) <= 500:
            raise argparse.ArgumentTypeError(f"between 1 and 500 robots, not {text}")
        return [f"r{i}" for i in range(1, int(text) + 1)]
    return _robots(text)


def _connection(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--credentials", default=f"{DEFAULT_FOLDER}/credentials.json", metavar="FILE",
                        help="the broker's credentials.json (bwi fleet up writes it; default "
                             f"./{DEFAULT_FOLDER}/credentials.json)")
    parser.add_argument("--broker", metavar="HOST:PORT", help="the broker (default: the one the credentials name)")


def _credentials(args: argparse.Namespace, user: str) -> tuple[str, str]:
    """(broker, password of `user`) from --credentials and --broker; raises ValueError."""
    import json

    path = Path(args.credentials)
    try:
        written = json.loads(path.read_text())
        users = written["users"]
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file (bwi fleet up writes it; or give --credentials)") from None
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not a fleet's credentials ({exc})") from None
    if not isinstance(users, dict):
        raise ValueError(f"{path}: not a fleet's credentials (its users are not a mapping)")
    if not isinstance(users.get(user), str):
        raise ValueError(f"{path}: the fleet has no user '{user}' (its users: {', '.join(sorted(users))}; "
                         "bwi fleet up --robots names the robots)")
    return args.broker or written.get("broker", ""), users[user]


def fleet(args: argparse.Namespace) -> int:
    command = {"up": _up, "serve": _serve, "submit": _submit, "status": _status,
               "robot": _robot, "sim": _sim}[args.fleet_command]
    from app.fleet.link import LinkError

    try:
        return command(args)
    except (ValueError, LinkError) as exc:
        print(f"bwi fleet {args.fleet_command}: {exc}", file=sys.stderr)
        return EXIT_INVALID


def _serve(args: argparse.Namespace) -> int:
    import threading

    from app.fleet.serve import serve

    broker, password = _credentials(args, "coordinator")
    building = None
    if args.guide_in:
        from world.loader import load_building

        building = load_building(args.guide_in)
    journal = Path(args.journal) if args.journal else Path(args.credentials).parent / "board.sqlite"
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    clock = "a simulated world's clock" if args.sim_time else "the wall clock"
    print(f"coordinating through {broker} on {clock}; the board is journalled in {journal}; Ctrl-C stops", flush=True)
    try:
        serve(broker, password, journal, stop, args.allocation, args.seed, building, args.sim_time)
    except KeyboardInterrupt:
        pass
    return EXIT_OK


BOARD_WAIT = 2.0  # seconds for the board, retained, to come after subscribing (none: no coordinator yet)


def _submit(args: argparse.Namespace) -> int:
    import secrets

    from app.fleet import contract
    from app.fleet.guiding import asks_the_way
    from app.fleet.link import Link
    from app.run.examples import example_missions
    from app.run.mission import load_mission, parse_overrides

    overrides = parse_overrides(args.overrides)
    # A mistake is found here, not by a robot (others are the robots' own); a visitor's request is the coordinator's
    if args.mission in example_missions() and not asks_the_way(args.mission, overrides):
        load_mission(example_missions()[args.mission], overrides)
    broker, password = _credentials(args, "submit")
    params = {k: v if isinstance(v, (str, int, float, bool)) else str(v)
              for k, v in overrides.items()}
    task = args.task or f"s{secrets.token_hex(4)}"
    payload = contract.write("submit", mission=args.mission, params=params, task=task)
    # A name given: the board (retained) says whether it is taken, as the coordinator would refuse it
    link = Link(broker, "submit", password, [contract.topic("tasks")] if args.task else []).connect()
    if args.task and (board := link.take(BOARD_WAIT)) is not None:
        if taken := [t for t in board.body["tasks"] if t["task"] == task]:
            link.close()
            raise ValueError(f"task '{task}' is already on the board ({taken[0]['status']}): give another --task")
    link.publish(contract.topic("submit"), payload)
    link.close()
    if link.denied:
        raise ValueError(f"the broker refused the task: {link.denied[0][1]}")
    print(task)
    return EXIT_OK


def _status(args: argparse.Namespace) -> int:
    from app.fleet import contract
    from app.fleet.broker import WATCH
    from app.fleet.link import Link

    broker, password = _credentials(args, WATCH)
    listens = [contract.topic("tasks"), f"{contract.PREFIX}/+/state", f"{contract.PREFIX}/+/connection"]
    link = Link(broker, WATCH, password, listens).connect()
    board, states, connections = None, {}, {}
    # all of it is retained: it comes at once after subscribing; a quiet half second means that was all
    while (message := link.take(5.0 if board is None else 0.5)) is not None:
        if message.kind == "tasks":
            board = message.body
        elif message.kind == "state":
            states[message.robot] = message.body
        elif message.kind == "connection":
            connections[message.robot] = message.body["state"]
    link.close()
    robots = sorted(set(states) | set(connections))
    if robots:
        print(f"{'robot':8} {'link':8} {'doing':6} {'task':12} where")
        for name in robots:
            state = states.get(name, {})
            pose = state.get("pose")
            where = f"floor {pose['floor']} ({pose['x']:.1f}, {pose['y']:.1f})" if pose else "-"
            doing = "-" if not state else "busy" if state.get("busy") else "idle"
            print(f"{name:8} {connections.get(name, '?'):8} {doing:6} {state.get('task') or '-':12} {where}")
        print()
    if board is None:
        print("no task board yet (is bwi fleet serve running?)")
        return EXIT_OK
    print(f"{'task':12} {'status':9} {'robot':8} mission")
    for task in board["tasks"]:
        params = " ".join(f"{k}={v}" for k, v in sorted(task.get("params", {}).items()))
        why = f"  ({task['reason']})" if task.get("reason") else ""
        print(f"{task['task']:12} {task['status']:9} {task.get('robot') or '-':8} {task['mission']} {params}{why}")
    return EXIT_OK


def _robot(args: argparse.Namespace) -> int:
    import threading

    from app.cli.sim import robot_at
    from app.fleet.agent import serve_robot
    from app.fleet.catalogue import Catalogue
    from world.loader import load_building

    building = load_building(args.building)
    name, start = robot_at(f"{args.name}@{args.start}" if args.start else args.name, building, 1)
    broker, password = _credentials(args, name)
    catalogue = Catalogue.read(name, Path(args.missions) if args.missions else None)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    print(f"{name} in {building.name} at ({start.x:.2f}, {start.y:.2f}) on floor {start.floor}, doing "
          f"{', '.join(catalogue.names())}; taking tasks through {broker}; Ctrl-C stops", flush=True)
    for left_out, why in sorted(catalogue.local.items()):
        print(f"{name}: mission {left_out} left out of its catalogue: {why}", file=sys.stderr, flush=True)
    try:
        serve_robot(name, broker, password, start, stop, args.pace, catalogue)
    except KeyboardInterrupt:
        pass
    return EXIT_OK


def _up(args: argparse.Namespace) -> int:
    from app.cli.view import forever
    from app.fleet.broker import BrokerError, start_broker

    folder = Path(args.folder)
    try:
        broker = start_broker(folder, args.robots, args.port, args.host)
    except BrokerError as exc:
        print(f"bwi fleet up: {exc}", file=sys.stderr)
        return EXIT_INVALID
    print(f"broker at {broker.address} for {', '.join(args.robots)}; credentials in "
          f"{folder / 'credentials.json'}; Ctrl-C stops", flush=True)
    signal.signal(signal.SIGTERM, _interrupt)  # stopped by its pid: the broker goes with it
    try:
        forever()
    finally:
        broker.stop()
    return EXIT_OK


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _sim(args: argparse.Namespace) -> int:
    import threading

    from app.fleet.sim import FleetSim
    from world.loader import load_building

    building = load_building(args.building)
    broker = _credentials(args, args.robots[0])[0]
    passwords = {name: _credentials(args, name)[1] for name in args.robots}
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    world = FleetSim(building, args.robots, broker, passwords, args.seed, args.pace)
    view = watcher = None
    if args.view:
        from app.cli.view import LiveView
        from app.view.server import ViewError

        try:
            view = LiveView(world.watched(), args.host, args.port, args.bind, args.tls)
            view.start(quiet=False)
        except ViewError as exc:  # the port is taken, the address is not this machine's
            world.close()
            raise ValueError(str(exc)) from None
        watcher = _watch(args, view.feed.fleet_heard)
    print(f"{len(args.robots)} robots ({', '.join(args.robots)}) in one world of {building.name}, taking tasks "
          f"through {broker}; Ctrl-C stops", flush=True)
    try:
        world.run(stop, view.tick if view else lambda: None)
    except KeyboardInterrupt:
        pass
    finally:
        if view is not None:
            view.stop()
        if watcher is not None:
            watcher.stop()
    return EXIT_OK


def _watch(args: argparse.Namespace, heard):
    """The coordinator's reservations and visitors for the page, as the `view` user (None, said, when
    the credentials have no such user, as those of a broker set up before there was one: the page
    shows the robots only)."""
    from app.fleet.broker import VIEW
    from app.fleet.watching import Watcher

    try:
        broker, password = _credentials(args, VIEW)
    except ValueError as exc:
        print(f"view: no reservations or visitors on the page: {exc}", file=sys.stderr, flush=True)
        return None
    return Watcher(broker, password, heard).start()
