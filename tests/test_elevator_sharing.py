"""One elevator, two robots, in one simulated world (as `bwi fleet sim` has them, without MQTT or
threads): the car does not leave with a robot still getting out or in. Whichever robot a fleet's
auction sends where, one may ride off while the other is on its way through the cab's door;
carried off mid-doorway, the other's navigation was cancelled and its plan left it nowhere."""

from hal.interfaces import Pose2D
from hal.nav.floor_maps import FLEET_NAVIGATION
from hal.request import DONE
from hal.sim import SimBackend, SimConfig
from world.loader import load_building

TICKS = 600  # a minute of simulated time: far more than getting out of the cab takes


def world(poses: dict[str, Pose2D]) -> tuple[SimBackend, list[dict]]:
    events: list[dict] = []
    backend = SimBackend(load_building("default"), list(poses.items()), 0, events.append,
                         SimConfig(navigation=FLEET_NAVIGATION, navigation_threads=1))
    return backend, events


def step_until(backend: SimBackend, done) -> int:
    for tick in range(TICKS):
        if done():
            return tick
        backend.step(0.1)
    raise AssertionError("not done within a minute")


def test_the_car_waits_for_a_robot_leaving_the_cab_before_it_rides_off_with_another():
    landing = load_building("default").doors["d2_elev_east"].approach["l2_cor"]
    backend, events = world({"r1": Pose2D(21.7, 3.7, 0.0, "2"), "r2": Pose2D(23.3, 3.7, 1.57, "2")})
    r1, r2 = backend.robots
    called = r1.elevator.call("elev_east", "2")  # the car comes up, the door opens
    step_until(backend, lambda: not called.pending)
    out = r2.navigator.go_to(Pose2D(landing.x, landing.y, landing.theta, "2"))
    backend.step(0.1)
    ride = r1.elevator.ride("elev_east", "1")  # r2 is on its way out, inside the cab
    truth, building = backend.world.robot_poses, backend.world.building
    closed_with_r2_in = None

    def both_done() -> bool:
        nonlocal closed_with_r2_in
        if closed_with_r2_in is None and not backend.world.door_open["d2_elev_east"]:
            there = truth["r2"]
            closed_with_r2_in = building.location_at(there.x, there.y, there.floor) != "l2_cor" or there.y < 6.4
        return not ride.pending and not out.pending

    step_until(backend, both_done)
    assert out.status == DONE and ride.status == DONE  # r2's way out was not cancelled by a ride it never took
    assert truth["r1"].floor == "1" and truth["r2"].floor == "2"
    assert building.location_at(truth["r2"].x, truth["r2"].y, "2") == "l2_cor"
    assert closed_with_r2_in is False  # the door closed behind it, once it was out of the doorway
    held = [e for e in events if e.get("held_by")]
    assert held == [{"kind": "world", "elevator": "elev_east", "floor": "2", "held_by": "r2"}]
    assert not [e for e in events if e.get("robot") == "r2" and e.get("elevator")]  # never carried
    backend.close()


def test_a_robot_getting_in_rides_along_once_it_stands_in_the_cab():
    door = load_building("default").doors["d2_elev_east"]
    landing, inside = door.approach["l2_cor"], door.approach["l2_elev_east"]
    backend, events = world({"r1": Pose2D(21.7, 3.7, 0.0, "2"), "r2": Pose2D(landing.x, landing.y, landing.theta, "2")})
    r1, r2 = backend.robots
    called = r1.elevator.call("elev_east", "2")
    step_until(backend, lambda: not called.pending)
    boarding = r2.navigator.go_to(Pose2D(inside.x, inside.y, landing.theta, "2"))
    step_until(backend, lambda: backend.world.robot_poses["r2"].y < door.centre[1] + 0.1)  # in the doorway
    ride = r1.elevator.ride("elev_east", "1")
    step_until(backend, lambda: not ride.pending)
    assert boarding.status == DONE  # it got in before the car left, and was not cancelled
    assert {name: pose.floor for name, pose in backend.world.robot_poses.items()} == {"r1": "1", "r2": "1"}
    assert r2.navigator.pose().floor == "1"  # its own estimate went along
    backend.close()
