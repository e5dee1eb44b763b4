"""What the simulated arm's behaviours sensed, as numbers in the I Spy dataset's layout, so the word
classifiers (dialog/grounding) run on simulated things as on the real ones.

- haptics (60): the efforts of the first 6 joints, averaged over 10 equal stretches of the behaviour
  (the I Spy arm had 6 joints; the Panda's seventh turns the wrist and feels almost nothing here);
- audio (100): the simulation's stand-in for sound, the changes of the contact force on the thing,
  as a 10 x 10 spectro-temporal histogram (10 stretches, each's DFT magnitudes in 10 bands);
- proprioception (20, grasp): both fingers' openings (mm) at 10 moments of the grasp;
- look/color (64): the thing's pixels in a 4 x 4 x 4 RGB histogram, summing to 1;
- look/shape (308): a viewpoint feature histogram (VFH's 308 bins) of the thing's points seen in the
  depth image: 3 x 45 bins of the angles between each point's normal and the direction to the centre,
  45 of the distance to the centre, 128 of the angle to the viewing direction.

There is no look/vgg: that needs the VGG network's weights, which the simulation does not carry.
"""

from __future__ import annotations

import numpy as np

from hal.sim.tabletop.scene import Recording

BINS = 10


def features(recordings: list[Recording]) -> dict[tuple[str, str], np.ndarray]:
    """One exploration's numbers for every (behaviour, modality) its recordings give."""
    out: dict[tuple[str, str], np.ndarray] = {}
    for record in recordings:
        if record.behaviour == "look":
            out["look", "color"] = color(record)
            out["look", "shape"] = shape(record)
            continue
        out[record.behaviour, "haptics"] = haptics(record)
        out[record.behaviour, "audio"] = audio(record)
        if record.behaviour == "grasp":
            out["grasp", "proprioception"] = proprioception(record)
    return out


def _stretches(values: np.ndarray) -> list[np.ndarray]:
    return np.array_split(values, BINS)


def haptics(record: Recording) -> np.ndarray:
    return np.concatenate([part[:, :6].mean(axis=0) for part in _stretches(record.efforts)])


def audio(record: Recording) -> np.ndarray:
    sound = np.diff(record.contact, prepend=record.contact[:1])
    rows = []
    for part in _stretches(sound):
        spectrum = np.abs(np.fft.rfft(part))
        rows.append([band.sum() for band in np.array_split(spectrum, BINS)])
    return np.asarray(rows).ravel()


def proprioception(record: Recording) -> np.ndarray:
    moments = np.linspace(0, len(record.fingers) - 1, BINS).round().astype(int)
    return (record.fingers[moments] * 1000.0).ravel()


def color(record: Recording) -> np.ndarray:
    pixels = record.rgb[record.mask] if record.mask is not None and record.mask.any() else np.zeros((1, 3))
    histogram, _ = np.histogramdd(pixels // 64, bins=(4, 4, 4), range=((0, 4), (0, 4), (0, 4)))
    return histogram.ravel() / max(len(pixels), 1)


def shape(record: Recording) -> np.ndarray:
    """A viewpoint feature histogram of the thing's visible surface (308 numbers, summing to 4)."""
    points, normals = _surface(record.depth, record.mask)
    if len(points) < 3:
        return np.zeros(308)
    centre = points.mean(axis=0)
    towards = centre - points
    distance = np.linalg.norm(towards, axis=1)
    towards /= np.maximum(distance, 1e-9)[:, None]
    mean_normal = normals.mean(axis=0)
    mean_normal /= max(np.linalg.norm(mean_normal), 1e-9)
    # the Darboux frame of (centre, mean normal) and each point, as in VFH
    v = np.cross(towards, mean_normal)
    v /= np.maximum(np.linalg.norm(v, axis=1), 1e-9)[:, None]
    w = np.cross(mean_normal, v)
    alpha = np.einsum("ij,ij->i", v, normals)
    phi = normals @ mean_normal
    theta = np.arctan2(np.einsum("ij,ij->i", w, normals), np.einsum("ij,ij->i", np.tile(mean_normal, (len(v), 1)),
                                                                  normals))
    view = -centre / max(np.linalg.norm(centre), 1e-9)
    viewpoint = normals @ view
    parts = [np.histogram(alpha, 45, (-1, 1))[0], np.histogram(phi, 45, (-1, 1))[0],
             np.histogram(theta, 45, (-np.pi, np.pi))[0],
             np.histogram(distance / max(distance.max(), 1e-9), 45, (0, 1))[0],
             np.histogram(viewpoint, 128, (-1, 1))[0]]
    return np.concatenate([part / len(points) for part in parts]).astype(float)


def _surface(depth: np.ndarray | None, mask: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """The masked pixels as camera-frame points (metres) with normals from the depth's gradients."""
    if depth is None or mask is None or not mask.any():
        return np.zeros((0, 3)), np.zeros((0, 3))
    size = depth.shape[0]
    focal = size / (2 * np.tan(np.radians(25)))  # the camera's 50 degree field of view
    rows, cols = np.indices(depth.shape)
    x = (cols - size / 2) * depth / focal
    y = (rows - size / 2) * depth / focal
    cloud = np.stack([x, y, depth], axis=-1)
    dy, dx = np.gradient(cloud, axis=(0, 1))
    normals = np.cross(dx, dy)
    normals /= np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-12)
    return cloud[mask], normals[mask]
