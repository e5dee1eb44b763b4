"""`bwi sim serve`: serve a mission's simulated world over ROS, for `bwi run ... --hal ros`."""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from hal.interfaces import Pose2D
from world.building import Building

EXIT_OK, EXIT_INVALID = 0, 2


def add_parser(sub: argparse._SubParsersAction) -> None:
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


def sim(args: argparse.Namespace) -> int:
    from app.run.examples import mission_path
    from app.run.mission import building_of, load_mission, start_pose
    from hal.ros import RosUnavailable, reach_ros
    from world.loader import load_building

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
    names = ", ".join(f"{name} at {namespace_of(name, len(robots)) or '/'}" for name, _ in robots)
    print(f"serving {names} of {building.name} at {uri} ({args.rate:g}x real time); Ctrl-C stops", flush=True)
    signal.signal(signal.SIGTERM, lambda *_: server.stopped.set())  # a clean stop: goals aborted, nodes gone
    try:
        server.serve(args.seconds if args.seconds is not None else float("inf"))
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
        rospy.signal_shutdown("bwi sim serve stopped")
    print(f"stopped after {server.now:.1f} s of simulated time", file=sys.stderr)
    return EXIT_OK


def robot_at(text: str, building: Building, robots: int) -> tuple[str, Pose2D]:
    """NAME@LOCATION -> (name, pose at the location's centre); NAME@X,Y,THETA[,FLOOR] -> that pose;
    NAME alone: at the charger (one robot only)."""
    from app.run.mission import start_pose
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
