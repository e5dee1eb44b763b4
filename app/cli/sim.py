"""`bwi sim serve`: serve a mission's simulated world over ROS, for `bwi run ... --hal ros` (and, with
--foxglove, live to Foxglove: app/view/foxglove_live.py)."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # imported where used: the parser of every `bwi` command reads this module (numpy, cv2)
    from hal.interfaces import Pose2D
    from world.building import Building

EXIT_OK, EXIT_INVALID = 0, 2
FOXGLOVE_PORT = 8766  # app/view/foxglove_live.py's DEFAULT_PORT, kept here so the parser stays light


def add_parser(sub: argparse._SubParsersAction) -> None:
    from app.cli.view import port_number

    sim = sub.add_parser("sim", help="the simulation as a ROS robot (needs ROS 1: scripts/install-debian.sh)")
    ssub = sim.add_subparsers(dest="sim_command", required=True, metavar="WHAT")
    serve = ssub.add_parser("serve", help="serve the world of a mission over ROS (one robot at the root "
                            "namespace, several under /<name>)")
    serve.add_argument("mission", nargs="?",
                       help="mission whose building, robots and world: to serve (default: just the building)")
    serve.add_argument("--robot", dest="robots", action="append", default=[], metavar="NAME[@WHERE]",
                       help="serve this robot instead of the mission's (repeatable); WHERE is a location or "
                       "x,y,theta[,floor]; at the charger by default")
    serve.add_argument("--building", help="use this building instead of the mission's")
    serve.add_argument("--seed", type=int, help="random seed (default: the mission's)")
    serve.add_argument("--rate", type=float, default=1.0, help="times real time (0: as fast as it can; default 1)")
    serve.add_argument("--seconds", type=float, help="stop after this much simulated time (default: until Ctrl-C)")
    serve.add_argument("--description", metavar="URDF", help="mount the lidar (base_laser), camera (camera_link) and "
                       "arm (arm_base) as this URDF's fixed joints do (default: a BWIBot's, hal/robot_description.py)")
    serve.add_argument("--foxglove", nargs="?", const=FOXGLOVE_PORT, type=port_number, metavar="PORT",
                       help=f"serve the world live to Foxglove too (foxglove-sdk's WebSocket server, default port "
                            f"{FOXGLOVE_PORT}): maps, tf, poses, scans, the scene")
    serve.add_argument("--host", default="127.0.0.1", metavar="NAME",
                       help="with --foxglove: the name or address viewers connect by (default 127.0.0.1, this "
                            "machine only); it answers to no other, and any but loopback needs the token bwi prints")
    serve.add_argument("--bind", metavar="ADDRESS", help="with --foxglove: the address to listen on (default: --host "
                       "when it is an address, 127.0.0.1 for localhost, every address for any other name)")
    serve.add_argument("--tls", nargs=2, metavar=("CERT", "KEY"), help="with --foxglove: serve WSS with this "
                       "certificate and its key (PEM files)")


def sim(args: argparse.Namespace) -> int:
    from app.run.examples import mission_path
    from app.run.mission import building_of, load_mission, start_pose
    from hal.ros import RosUnavailable, reach_ros
    from world.loader import load_building

    if args.foxglove is None and (given := foxglove_options_given(args)):
        print(f"bwi sim serve: {', '.join(given)}: the Foxglove server's options, and there is no --foxglove",
              file=sys.stderr)
        return EXIT_INVALID
    try:
        reach_ros()
    except RosUnavailable as exc:
        print(f"bwi sim serve: {exc}", file=sys.stderr)
        return EXIT_INVALID
    from hal.backends import sim_config
    from hal.ros.config import RosConfig, namespace_of
    from hal.ros.node import MasterUnreachable, check_master
    from hal.serve.server import SimServer

    if args.mission is not None:
        mission = load_mission(mission_path(args.mission), {}, args.building, args.seed)
        building = building_of(mission)
        robots, seed, world = [(r.name, r.start) for r in mission.robots], mission.seed, mission.world
    else:
        building = load_building(args.building or "default")
        robots, seed, world = [("bwibot", start_pose(building))], args.seed or 0, {}
    if args.robots:
        try:
            robots = [robot_at(text, building, len(args.robots)) for text in args.robots]
        except ValueError as exc:
            print(f"bwi sim serve: --robot: {exc}", file=sys.stderr)
            return EXIT_INVALID
    config = sim_config({k: v for k, v in world.items() if k != "interactive"})
    if args.description is not None:
        from hal.robot_description import DescriptionError, from_urdf

        try:
            config.robot = from_urdf(Path(args.description).read_text(), args.description)
        except (OSError, DescriptionError) as exc:
            print(f"bwi sim serve: --description: {exc}", file=sys.stderr)
            return EXIT_INVALID
    try:
        uri = check_master(RosConfig().master_timeout)
    except MasterUnreachable as exc:
        print(f"bwi sim serve: {exc}", file=sys.stderr)
        return EXIT_INVALID
    import rospy

    rospy.init_node("bwi_sim", disable_signals=True)
    server = SimServer(building, robots, seed, args.rate, config)
    live = None
    if args.foxglove is not None:
        from app.view.foxglove_live import FoxgloveSim
        from app.view.server import ViewError

        live = FoxgloveSim(server.backend, args.host, args.foxglove, args.bind, args.tls)
        try:
            url = live.start()
        except ViewError as exc:
            server.close()
            rospy.signal_shutdown("bwi sim serve stopped")
            print(f"bwi sim serve: --foxglove: {exc}", file=sys.stderr)
            return EXIT_INVALID
        server.on_step = live.tick
    names = ", ".join(f"{name} at {namespace_of(name, len(robots)) or '/'}" for name, _ in robots)
    print(f"serving {names} of {building.name} at {uri} ({args.rate:g}x real time); Ctrl-C stops", flush=True)
    if live is not None:
        print(f"foxglove: {url} (Foxglove: Open connection, Foxglove WebSocket)", flush=True)
    signal.signal(signal.SIGTERM, lambda *_: server.stopped.set())  # a clean stop: goals aborted, nodes gone
    try:
        server.serve(args.seconds if args.seconds is not None else float("inf"))
    except KeyboardInterrupt:
        pass
    finally:
        if live is not None:
            live.stop()
        server.close()
        rospy.signal_shutdown("bwi sim serve stopped")
    print(f"stopped after {server.now:.1f} s of simulated time", file=sys.stderr)
    return EXIT_OK


def foxglove_options_given(args: argparse.Namespace) -> list[str]:
    """The Foxglove server's options given other than as their defaults."""
    given = {"--host": args.host != "127.0.0.1", "--bind": args.bind is not None, "--tls": args.tls is not None}
    return [option for option, differs in given.items() if differs]


def robot_at(text: str, building: Building, robots: int) -> tuple[str, Pose2D]:
    """NAME@LOCATION -> (name, pose at the location's centre); NAME@X,Y,THETA[,FLOOR] -> that pose;
    NAME alone: at the charger (one robot only)."""
    from app.run.mission import start_pose
    from hal.interfaces import Pose2D
    from world.diagnostics import choices

    name, _, location = text.partition("@")
    if not name:
        raise ValueError(f"'{text}' has no robot name")
    if "," in location:
        parts = location.split(",")
        try:
            x, y, theta = (float(v) for v in parts[:3])
        except ValueError:
            raise ValueError(f"'{location}' is not x,y,theta[,floor]") from None
        floor = parts[3] if len(parts) > 3 else next(iter(building.floors))
        if floor not in building.floors or not building.floors[floor].grid.is_free(x, y):
            raise ValueError(f"({x}, {y}) is not free space on floor {floor} of {building.name}")
        return name, Pose2D(x, y, theta, floor)
    if not location:
        if robots > 1:
            raise ValueError(f"'{name}' needs a place to start (NAME@LOCATION) when several robots are served")
        return name, start_pose(building)
    if location not in building.locations:
        raise ValueError(f"no location '{location}' in {building.name}"
                         f"{choices(location, building.locations, 'places')}")
    loc = building.locations[location]
    return name, Pose2D(loc.centre[0], loc.centre[1], 0.0, loc.floor)
