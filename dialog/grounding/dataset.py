"""The I Spy dataset's features (Thomason et al. 2016): what the robot sensed of each of 32 objects,
5 trials each, in 18 behaviour x modality contexts.

A context is one behaviour and one sense: look/color (64 numbers), look/shape (FPFH, 308),
look/vgg (VGG fc7, 4096), grasp/proprioception (finger positions, 20), and audio (DFT, 100) and
haptics (joint efforts, 60) for each of drop, grasp, hold, lift, lower, press and push. Rows are
named `<object>_<trial>` (look rows `<object>_` or `pics/<object>_<trial>.JPG`), objects by
`data/etc/object_list.csv` (name, id). The same layout comes out of the simulated arm
(hal/sim/explore.py), so the classifiers run on either.

    dataset = load_dataset(locate("ispy"))   # world.datasets: ../shared/data/ispy, $BWI_DATA/ispy, ...
    dataset.contexts[Context("lift", "haptics")].features   # (160, 60)
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

BEHAVIOURS = ("drop", "grasp", "hold", "lift", "lower", "press", "push")


@dataclass(frozen=True, order=True)
class Context:
    behaviour: str
    modality: str

    def __str__(self) -> str:
        return f"{self.behaviour}/{self.modality}"

    @property
    def vision(self) -> bool:
        return self.behaviour == "look"


# (context, file under data/, numbers a row has)
FILES: list[tuple[Context, str, int]] = [
    (Context("look", "color"), "extracted_feature_color.csv", 64),
    (Context("look", "shape"), "extracted_feature_fpfh.csv", 308),
    (Context("look", "vgg"), "pics_vgg_fc7.csv", 4096),
    (Context("grasp", "proprioception"), "finger_position_vector.csv", 20),
    *[(Context(b, "audio"), f"audio/{b}_audio/dft_extracted_features.csv", 100) for b in BEHAVIOURS],
    *[(Context(b, "haptics"), f"haptics/{b}_haptics/haptic_extracted_features.csv", 60) for b in BEHAVIOURS],
]
CONTEXTS = [context for context, _, _ in FILES]
VISION = [c for c in CONTEXTS if c.vision]


class DatasetError(ValueError):
    """A dataset file that is missing or wrong; the message names the file and the row."""


@dataclass
class ContextData:
    """Every observation of one context: a row of numbers and the object it is of."""

    features: np.ndarray  # (observations, numbers)
    objects: np.ndarray  # (observations,) object ids
    _gram: np.ndarray | None = field(default=None, repr=False)

    def gram(self) -> np.ndarray:
        """The SVM kernel between every two observations, computed once for the context: the I Spy
        robot's degree-2 polynomial on the numbers as they are, (x . y)^2 (OpenCV's POLY, gamma 1,
        coef0 0)."""
        if self._gram is None:
            self._gram = (self.features @ self.features.T) ** 2
        return self._gram

    def rows_of(self, objects) -> np.ndarray:
        return np.flatnonzero(np.isin(self.objects, list(objects)))


@dataclass
class Dataset:
    objects: dict[int, str]  # id -> name
    contexts: dict[Context, ContextData]

    def subset(self, contexts: list[Context]) -> Dataset:
        return Dataset(self.objects, {c: self.contexts[c] for c in contexts})


def dataset_of(objects: dict[int, str], trials: dict[int, list[dict[tuple[str, str], np.ndarray]]]) -> Dataset:
    """A dataset from explorations (the simulated arm's `features()`: (behaviour, modality) -> numbers),
    several trials per object; the contexts are those every trial has."""
    every = [set(t) for ts in trials.values() for t in ts]
    shared = set.intersection(*every) if every else set()
    contexts = {}
    for context in sorted(Context(*key) for key in shared):
        rows = [(obj, trial[(context.behaviour, context.modality)]) for obj, ts in trials.items() for trial in ts]
        contexts[context] = ContextData(np.asarray([r for _, r in rows], dtype=np.float64),
                                        np.asarray([obj for obj, _ in rows]))
    return Dataset(dict(objects), contexts)


def load_dataset(folder: Path) -> Dataset:
    """The features under `folder`/data (the I Spy folder); DatasetError names a missing or bad file."""
    data = Path(folder) / "data"
    objects = _objects(data / "etc" / "object_list.csv")
    ids = {name: number for number, name in objects.items()}
    return Dataset(objects, {context: _context(data / path, width, ids) for context, path, width in FILES})


def _rows(path: Path) -> list[list[str]]:
    if not path.is_file():
        raise DatasetError(f"{path}: missing (the I Spy dataset's folder should hold it)")
    try:
        with path.open(newline="") as f:
            return [row for row in csv.reader(f) if row]
    except (OSError, UnicodeDecodeError, csv.Error) as error:
        raise DatasetError(f"{path}: cannot be read: {error}") from None


def _objects(path: Path) -> dict[int, str]:
    objects = {}
    for line, row in enumerate(_rows(path), 1):
        if len(row) != 2 or not row[1].strip().isdigit():
            raise DatasetError(f"{path}:{line}: expected `name,id`, got {','.join(row)!r}")
        objects[int(row[1])] = row[0].strip()
    if not objects:
        raise DatasetError(f"{path}: lists no objects")
    return objects


def _context(path: Path, width: int, ids: dict[str, int]) -> ContextData:
    features, owners = [], []
    for line, row in enumerate(_rows(path), 1):
        name = row[0].removeprefix("pics/").removesuffix(".JPG").rpartition("_")[0]
        if name not in ids:
            raise DatasetError(f"{path}:{line}: {row[0]!r} is of no object in object_list.csv")
        if len(row) != width + 1:
            raise DatasetError(f"{path}:{line}: {len(row) - 1} numbers, expected {width} (truncated?)")
        try:
            features.append([float(x) for x in row[1:]])
        except ValueError as error:
            raise DatasetError(f"{path}:{line}: not a number: {error}") from None
        owners.append(ids[name])
    missing = sorted(set(ids.values()) - set(owners))
    if missing:
        raise DatasetError(f"{path}: no rows for object(s) {missing}")
    return ContextData(np.asarray(features, dtype=np.float64), np.asarray(owners))
