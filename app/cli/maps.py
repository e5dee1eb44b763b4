"""`bwi map serve BUILDING`: the multimap server (hal/serve/maps.py) for a real robot that has none:
the current floor's `map`, `map_metadata`, `floor`, the `doors` and `locations` layers, `static_map`
and `change_floor`, under the robot's namespace, until Ctrl-C or SIGTERM."""

from __future__ import annotations

import argparse
import signal
import sys
import threading

EXIT_OK, EXIT_INVALID = 0, 2


def add_parser(sub: argparse._SubParsersAction) -> None:
    maps = sub.add_parser("map", help="a robot's maps over ROS (needs ROS 1: scripts/install-debian.sh)")
    msub = maps.add_subparsers(dest="map_command", required=True, metavar="WHAT")
    serve = msub.add_parser("serve", help="serve a building's floors as a multimap server: the current floor's map, "
                            "its doors and locations, and a change_floor service")
    serve.add_argument("building", help="'default', a multimap, a floor's map YAML or a compact building")
    serve.add_argument("--floor", help="the floor the robot is on at start (default: the building's first)")
    serve.add_argument("--ns", default="", metavar="NAMESPACE", help="the robot's namespace (default: the root)")
    serve.add_argument("--frame", default="map", help="the maps' frame id (default: map)")
    serve.set_defaults(usage=serve.format_usage())


def map_command(args: argparse.Namespace) -> int:
    from world.diagnostics import LoadError, nearest
    from world.loader import load_building

    try:
        building = load_building(args.building)
    except LoadError as exc:
        print(args.usage, end="", file=sys.stderr)
        for d in exc.diagnostics:
            print(d, file=sys.stderr)
        return EXIT_INVALID
    floor = args.floor or next(iter(building.floors))
    if floor not in building.floors:
        print(args.usage, end="", file=sys.stderr)
        print(f"bwi map serve: --floor: no floor '{floor}' in {building.name}{nearest(floor, building.floors)}; "
              f"floors: {', '.join(building.floors)}", file=sys.stderr)
        return EXIT_INVALID
    from hal.ros import RosUnavailable, reach_ros

    try:
        reach_ros()
    except RosUnavailable as exc:
        print(f"bwi map serve: {exc}", file=sys.stderr)
        return EXIT_INVALID
    import rospy

    from hal.ros.config import RosConfig
    from hal.ros.node import MasterUnreachable, check_master
    from hal.serve.maps import MultimapServer

    try:
        uri = check_master(RosConfig().master_timeout)
    except MasterUnreachable as exc:
        print(f"bwi map serve: {exc}", file=sys.stderr)
        return EXIT_INVALID
    rospy.init_node("bwi_map_server", anonymous=True, disable_signals=True)
    server = MultimapServer(building, args.ns, args.frame, floor)
    stopped = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stopped.set())
    print(f"serving the maps of {building.name} (floors {', '.join(building.floors)}; floor {floor} now) at "
          f"{rospy.resolve_name(server.topics['map'])} on {uri}; Ctrl-C stops", flush=True)
    try:
        while not stopped.wait(0.5) and not rospy.is_shutdown():
            pass
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
        rospy.signal_shutdown("bwi map serve stopped")
    return EXIT_OK
