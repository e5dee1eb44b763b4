"""Localization in the simulation as a robot meets it: tracking while it drives with a noisy lidar
in a world that is not its map (furniture the map lacks, people), with the recovery (augmented
MCL) off and on, and noticing a wrong start several metres away.

Recovering from that wrong start is not tested: on the default building's identical offices and
evenly spaced doors, the random particles settle on another room that fits the scans as well
(measured for issue 13; global relocalization belongs to the recovery behaviours of issue 21)."""

import math
from dataclasses import replace

import numpy as np
import pybullet

from hal.interfaces import Pose2D
from hal.sim import SimBackend, SimConfig, bodies
from world.loader import load_building

DT = 0.1
NOISY = SimConfig(lidar_noise=0.03)  # a Hokuyo UST-10LX's accuracy is +-40 mm
FURNITURE = [(6.0, 6.4, 0.6, 0.3), (14.0, 8.6, 0.4, 0.3), (20.0, 6.5, 0.3, 0.3), (28.0, 8.5, 0.8, 0.3),
             (12.5, 7.0, 0.3, 0.2)]  # x, y, half sizes: boxes in the first floor's corridor, not on the map


def furnish(world):
    for x, y, hx, hy in FURNITURE:
        shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[hx, hy, 0.5],
                                              physicsClientId=world.client)
        bodies.place(world.client, pybullet.createMultiBody(0, shape, physicsClientId=world.client),
                     *world.to_sim("1", x, y, 0.5))


def recovering(navigator):
    navigator.filter.config = replace(navigator.filter.config, alpha_slow=0.001, alpha_fast=0.1)


def error(backend):
    truth, estimate = backend.world.robot_poses["r"], backend.robots[0].navigator.pose()
    return math.hypot(truth.x - estimate.x, truth.y - estimate.y)


def patrol_corridor(backend, seconds):
    """Drive the corridor end to end and back on the navigator; the localization error each tick."""
    robot, errors = backend.robots[0], []
    goals = [Pose2D(33.0, 7.5, 0.0, "1"), Pose2D(3.0, 7.5, math.pi, "1")]
    request, turn = robot.navigator.go_to(goals[0]), 0
    for _ in range(int(seconds / DT)):
        backend.step(DT)
        errors.append(error(backend))
        if not request.pending:
            assert request.status == "done", request.reason
            turn += 1
            request = robot.navigator.go_to(goals[turn % 2])
    return np.array(errors)


def test_tracking_while_driving_with_a_noisy_lidar_past_furniture_and_people_the_map_lacks():
    for recovery in (False, True):
        b = SimBackend(load_building("default"), [("r", Pose2D(10.0, 7.5, 0.0, "1"))], 1, lambda e: None, NOISY)
        furnish(b.world)
        bob = b.world.people["bob"]
        bob.x, bob.y = 24.0, 8.2  # standing in the corridor
        if recovery:
            recovering(b.robots[0].navigator)
        errors = patrol_corridor(b, 150.0)
        pf = b.robots[0].navigator.filter
        assert errors.max() < 0.3 and errors.mean() < 0.08, (recovery, errors.max(), errors.mean())
        assert not pf.lost
        b.close()


def test_a_filter_that_starts_wrong_knows_it_is_lost_and_one_that_starts_right_does_not():
    b = SimBackend(load_building("default"), [("r", Pose2D(10.0, 7.5, 0.0, "1"))], 1, lambda e: None, NOISY)
    furnish(b.world)
    nav = b.robots[0].navigator
    recovering(nav)
    pf, scan = nav.filter, b.robots[0].lidar.scan()
    for _ in range(20):
        pf.correct(scan)
    assert not pf.lost  # furniture in view is not being lost
    pf.initialise(Pose2D(10.0, 12.0, 0.0, "1"), std=(0.3, 0.3, 0.1))  # 4.5 m off, in the next room
    for _ in range(20):
        pf.correct(scan)
    assert pf.lost
    b.close()
