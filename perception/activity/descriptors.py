"""The four descriptors computed from joints (Section 9.1), each a feature vector per frame of a
detection's joint sequence (T, 16, 3), camera frame (x right, y up, z forward):

- COV (Hussein et al. 2013): the covariance of the joints' positions (relative to the spine base)
  over the frames up to this one; a person standing still has none.
- HOJ3D (Xia et al. 2012): a histogram of where the joints are around the hip centre, in spherical
  coordinates aligned with the hips: 12 azimuth x 7 inclination bins, each joint's vote spread over
  the bins by a Gaussian of its angle to their centres.
- PRM (Gori et al. 2015): the pairwise joint relation matrix: every pair's distance (in torso lengths,
  so that tall and short people match) and how it changed since the frame before.
- HODV (Chrungoo et al. 2014): histograms of the directions of vectors projected onto the three
  planes (8 bins each): the spine base to each joint (the pose), and each joint's motion since the
  frame before (the movement), weighted by length.

A joint the camera did not track (NaN) takes its last known place, or the spine base's if it never
had one; `fill` does this once for all descriptors.
"""

from __future__ import annotations

import math

import numpy as np

from perception.activity.detection import JOINTS, J

COV_JOINTS = ("Head", "WristLeft", "WristRight", "ElbowLeft", "ElbowRight", "KneeLeft", "KneeRight", "AnkleLeft",
              "AnkleRight", "SpineMid")
COV_WINDOW = 10  # frames (1 s at the tracker's 10 Hz)
HOJ_JOINTS = ("Head", "Neck", "ShoulderLeft", "ElbowLeft", "WristLeft", "ShoulderRight", "ElbowRight", "WristRight",
              "KneeLeft", "AnkleLeft", "KneeRight", "AnkleRight")
AZIMUTHS = 12
INCLINATIONS = (0.0, 15.0, 45.0, 75.0, 105.0, 135.0, 165.0, 180.0)  # degrees from straight up (Xia's 7 bins)
HOJ_SPREAD = math.radians(15.0)
HODV_BINS = 8
PAIRS = [(a, b) for a in range(len(JOINTS)) for b in range(a + 1, len(JOINTS))]


def fill(joints: np.ndarray) -> np.ndarray:
    """The sequence with every untracked joint at its last known place (else the spine base's)."""
    out = np.array(joints, dtype=float)
    for t in range(len(out)):
        missing = np.isnan(out[t]).any(axis=1)
        if missing.any():
            before = out[t - 1] if t else np.broadcast_to(out[t, J["SpineBase"]], out[t].shape)
            out[t, missing] = before[missing]
    return np.nan_to_num(out)


def cov(joints: np.ndarray, window: int = COV_WINDOW) -> np.ndarray:
    """(T, 465): the upper triangle of the covariance of 10 joints' coordinates (30) over the last
    `window` frames, relative to the spine base."""
    rel = joints[:, [J[n] for n in COV_JOINTS]] - joints[:, [J["SpineBase"]]]
    flat = rel.reshape(len(rel), -1)
    upper = np.triu_indices(flat.shape[1])
    out = np.zeros((len(flat), len(upper[0])))
    for t in range(len(flat)):
        span = flat[max(0, t - window + 1):t + 1]
        if len(span) >= 2:
            out[t] = np.cov(span, rowvar=False, bias=True)[upper]
    return out


def _bin_centres() -> np.ndarray:
    """(84, 3) unit vectors at the centres of HOJ3D's bins, in the hips' frame (x along the hips to
    the right, y up, z = x cross y)."""
    centres = []
    for i in range(len(INCLINATIONS) - 1):
        theta = math.radians((INCLINATIONS[i] + INCLINATIONS[i + 1]) / 2)
        for k in range(AZIMUTHS):
            alpha = 2 * math.pi * k / AZIMUTHS
            centres.append((math.sin(theta) * math.cos(alpha), math.cos(theta), math.sin(theta) * math.sin(alpha)))
    return np.array(centres)


CENTRES = _bin_centres()


def hoj3d_bin(direction: np.ndarray) -> int:
    """The bin (inclination row x 12 + azimuth) a direction in the hips' frame falls in; azimuth bins
    are centred on 0, 30, ... degrees from the hips' axis."""
    x, y, z = direction / np.linalg.norm(direction)
    theta = math.degrees(math.acos(max(-1.0, min(1.0, y))))
    row = min(int(np.searchsorted(INCLINATIONS, theta, side="right")) - 1, len(INCLINATIONS) - 2)
    alpha = math.degrees(math.atan2(z, x)) % 360.0
    return row * AZIMUTHS + int(((alpha + 15.0) % 360.0) // 30.0)


def hoj3d(joints: np.ndarray) -> np.ndarray:
    """(T, 84): each frame's histogram of 12 joints around the hip centre, votes summing to 1 per joint."""
    idx = [J[n] for n in HOJ_JOINTS]
    # each frame's hips' frame: x level from the left hip to the right, y up, z = x cross y = (-x_z, 0, x_x)
    across = joints[:, J["HipRight"]] - joints[:, J["HipLeft"]]
    across[:, 1] = 0.0
    norm = np.linalg.norm(across, axis=1, keepdims=True)
    x = np.where(norm > 1e-6, across / np.maximum(norm, 1e-12), [1.0, 0.0, 0.0])
    rel = joints[:, idx] - joints[:, [J["SpineBase"]]]  # (T, 12, 3)
    rel = np.stack([np.einsum("tjk,tk->tj", rel, x), rel[:, :, 1],
                    rel[:, :, 2] * x[:, None, 0] - rel[:, :, 0] * x[:, None, 2]], axis=2)
    unit = rel / np.maximum(np.linalg.norm(rel, axis=2, keepdims=True), 1e-9)
    angle = np.arccos(np.clip(unit @ CENTRES.T, -1.0, 1.0))  # (T, 12, 84)
    votes = np.exp(-0.5 * (angle / HOJ_SPREAD) ** 2)
    return (votes / votes.sum(axis=2, keepdims=True)).sum(axis=1) / len(idx)


def torso(joints: np.ndarray) -> np.ndarray:
    """(T,) each frame's torso length (neck to spine base), metres."""
    return np.maximum(np.linalg.norm(joints[:, J["Neck"]] - joints[:, J["SpineBase"]], axis=1), 0.05)


def prm(joints: np.ndarray) -> np.ndarray:
    """(T, 240): the 120 pairwise joint distances in torso lengths, and their change since the frame before."""
    a, b = np.array(PAIRS).T
    dist = np.linalg.norm(joints[:, a] - joints[:, b], axis=2) / torso(joints)[:, None]
    change = np.vstack([np.zeros((1, dist.shape[1])), np.diff(dist, axis=0)])
    return np.hstack([dist, change])


def _plane_histograms(vectors: np.ndarray) -> np.ndarray:
    """(3 x 8,) the directions of `vectors` (N, 3) projected onto the xy, yz and zx planes, 8 bins of
    45 degrees each, weighted by the projection's length."""
    out = []
    for u, v in ((0, 1), (1, 2), (2, 0)):
        angle = np.arctan2(vectors[:, v], vectors[:, u]) % (2 * math.pi)
        weight = np.hypot(vectors[:, u], vectors[:, v])
        out.append(np.bincount((angle // (2 * math.pi / HODV_BINS)).astype(int) % HODV_BINS, weight, HODV_BINS))
    return np.concatenate(out)


def hodv(joints: np.ndarray) -> np.ndarray:
    """(T, 48): 24 bins of the pose's direction vectors (spine base to each joint, in torso lengths),
    then 24 of the joints' motion since the frame before (torso lengths per frame)."""
    scale = torso(joints)
    others = [i for i in range(len(JOINTS)) if i != J["SpineBase"]]
    out = np.zeros((len(joints), 6 * HODV_BINS))
    for t, pose in enumerate(joints):
        out[t, :3 * HODV_BINS] = _plane_histograms((pose[others] - pose[J["SpineBase"]]) / scale[t])
        if t:
            out[t, 3 * HODV_BINS:] = _plane_histograms((pose - joints[t - 1]) / scale[t])
    return out


JOINT_DESCRIPTORS = {"COV": cov, "HOJ3D": hoj3d, "PRM": prm, "HODV": hodv}
DESCRIPTORS = ("COV", "HOJ3D", "PRM", "HODV", "HON4D")  # HON4D, from the depth, is hon4d.py's
