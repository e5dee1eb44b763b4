"""What the simulated Kinect leaves out to stay fast, and that it loses nothing by it: bodies that
cannot be in view are not posed, depth is rendered only once someone asks for it, and a person's
label is scored with the same chi-squared distance scikit-learn gives."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from sklearn.metrics.pairwise import additive_chi2_kernel

from app.run.mission import load_mission
from app.run.runner import Runner
from hal.sim.humans.body import Body
from hal.sim.humans.kinect import FAR, NEAR, _in_camera, _in_view
from hal.sim.humans.scenes import clip
from hal.sim.skeletons import BODY_REACH, _may_be_in_view
from perception.activity.model import chi2_distances

MISSIONS = Path(__file__).parent / "missions"
CAMERA_HEIGHT = 0.723  # the BWIBot's Kinect, hal/descriptions/segbot_v2.urdf


def test_no_part_of_a_walking_or_standing_body_is_further_than_its_reach_from_where_it_stands():
    body = Body(np.random.default_rng(2))
    try:
        for name in ("walk", "still"):
            for t in np.arange(0.0, 2.0, 0.05):
                pose = clip(name).at(float(t))
                pose.root = np.array([0.0, pose.root[1], 0.0])  # as the walkers are posed: on the spot
                joints = body.pose(pose, 3.0, -1.0, float(t) * 2.0)
                assert max(math.hypot(p[0] - 3.0, p[1] + 1.0) for p in joints.values()) < BODY_REACH
    finally:
        body.close()


def test_the_view_cull_drops_only_bodies_no_part_of_which_the_kinect_could_see():
    rng = np.random.default_rng(0)
    culled = 0
    for _ in range(3000):
        heading = rng.uniform(-math.pi, math.pi)
        dx, dy = rng.uniform(-6.0, 6.0, 2)
        if _may_be_in_view(dx, dy, heading):
            continue
        culled += 1
        forward = np.array([math.cos(heading), math.sin(heading), 0.0])
        left = np.array([-math.sin(heading), math.cos(heading), 0.0])
        # anything of the body: points within its reach of where it stands, feet to head
        for _ in range(20):
            r, a = BODY_REACH * math.sqrt(rng.random()), rng.uniform(0, 2 * math.pi)
            point = np.array([dx + r * math.cos(a), dy + r * math.sin(a), rng.uniform(0.0, 1.9) - CAMERA_HEIGHT])
            local = _in_camera(point, forward, left)
            assert not (_in_view(local) and NEAR <= local[2] <= FAR)
    assert culled > 1500  # behind the robot, to the side, too far: most places


def test_depth_is_rendered_only_once_someone_asks_for_it():
    runner = Runner(load_mission(MISSIONS / "patrol_picture.yaml"))
    robot = runner.robots[0]
    seen: list[tuple[int, bool]] = []

    def after_tick() -> None:
        frame = robot.skeletons.frame()
        seen.extend((runner.ticks, body.depth is not None) for body in frame.bodies)
        if runner.ticks == 70:
            robot.skeletons.want_depth()

    try:
        while runner.ticks < 90:
            runner.tick()
            after_tick()
    finally:
        runner.backend.close()
    # the actor comes into view 4 s in; the shipped model reads skeletons only
    assert any(t < 70 for t, _ in seen) and not any(depth for t, depth in seen if t <= 70)
    assert [t for t, depth in seen if t > 70 and not depth] == [] and any(t > 70 for t, _ in seen)


def test_a_label_is_scored_with_scikit_learns_chi_squared_distance():
    rng = np.random.default_rng(3)
    bags = rng.random((200, 56))
    bags[bags < 0.6] = 0.0  # most words absent from a bag: the 0 / 0 terms count nothing
    one = bags[:2] * rng.random((2, 56))
    assert np.allclose(chi2_distances(one, bags), -additive_chi2_kernel(one, bags), rtol=0, atol=1e-12)
