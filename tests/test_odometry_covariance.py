"""The odometry covariance `bwi sim serve` publishes (hal/serve/covariance.py) is the spread the
simulated base's odometry really has: propagated along one drive, it matches the covariance of where
the odometry ends up over many drives with other seeds; and it lays out as ROS's 6 x 6."""

import math

import numpy as np

from hal.interfaces import Pose2D, Velocity
from hal.ros import messages as m
from hal.serve.covariance import OdometryCovariance
from hal.sim.base import OdometryNoise, SimBase

DT, STEPS, RUNS = 0.05, 120, 400
NOISE = OdometryNoise(rot_rot=0.02, rot_trans=0.004, trans_trans=0.01, trans_rot=0.004)


def drive(seed: int, covariance: OdometryCovariance | None = None) -> Pose2D:
    truth = [Pose2D(0.0, 0.0, 0.0, "1")]

    def move(pose: Pose2D) -> bool:
        truth[0] = pose
        return True

    base = SimBase("r", lambda: truth[0], move, lambda event: None, np.random.default_rng(seed), noise=NOISE)
    for step in range(STEPS):
        base.set_velocity(Velocity(0.5, 0.4 if step < STEPS // 2 else -0.3))
        base.step(DT)
        if covariance is not None:
            odometry = base.odometry()
            covariance.update(odometry.pose, odometry.stamp)
    return base.odometry().pose


def test_propagated_covariance_matches_the_spread_of_many_drives():
    propagated = OdometryCovariance(NOISE)
    propagated.update(Pose2D(0.0, 0.0, 0.0, "1"), 0.0)
    drive(0, propagated)
    ends = np.array([(p.x, p.y, p.theta) for p in (drive(seed) for seed in range(1, RUNS + 1))])
    empirical = np.cov(ends.T)
    scale = np.sqrt(np.diag(empirical))
    # variances within a quarter (400 drives: a variance's own error is about 7%), correlations within 0.15
    assert np.allclose(np.diag(propagated.pose), np.diag(empirical), rtol=0.25), (propagated.pose, empirical)
    assert np.allclose(propagated.pose / np.outer(scale, scale), empirical / np.outer(scale, scale), atol=0.15)
    assert propagated.twist[0, 0] > 0 and propagated.twist[2, 2] > 0


def test_a_standing_robot_is_as_sure_as_it_was_and_the_ros_layout_is_positive_definite():
    covariance = OdometryCovariance(NOISE)
    for k in range(5):
        covariance.update(Pose2D(1.0, 2.0, 0.5, "1"), k * DT)
    assert np.all(covariance.pose == 0.0) and np.all(covariance.twist == 0.0)
    full = np.array(m.covariance_6x6(covariance.pose)).reshape(6, 6)
    assert np.all(np.linalg.eigvalsh(full) > 0)
    covariance.update(Pose2D(1.0 + 0.05 * math.cos(0.5), 2.0 + 0.05 * math.sin(0.5), 0.5, "1"), 5 * DT)
    assert covariance.pose[0, 0] > 0 and np.allclose(m.planar_covariance(m.covariance_6x6(covariance.pose)),
                                                     covariance.pose, atol=1e-8)
