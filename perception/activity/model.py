"""The activity classifier of Section 9.1: per-frame features quantised by k-means into a bag of
words per detection, and a support vector machine with the chi-squared kernel over those bags.

A feature set names the visual descriptor (COV, HOJ3D, PRM, HODV, HON4D), its codebook's size, and
whether the three non-visual features (each with a codebook of its own) are added. Features are
standardised before k-means (their scales differ by descriptor); bags are normalised to sum 1 per
codebook. The kernel is exp(-D / mean D) over the summed chi-squared distances D of the training
bags; classes are weighted against their frequency, as the data is very imbalanced.

A model is saved (atomically) with its feature set and training bags, and refused on load when it
was made for another feature set than the one asked for. scikit-learn (seconds to import) is
imported only when a model is fitted or loaded: `features_of` reads a file's feature set without it.
"""

from __future__ import annotations

import io
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from perception.activity.descriptors import DESCRIPTORS, JOINT_DESCRIPTORS, fill
from perception.activity.detection import JOINTS, MIN_FRAMES, UNKNOWN, Detection
from perception.activity.hon4d import hon4d
from perception.activity.nonvisual import GROUPS, nonvisual
from world.storage import write_atomically

VERSION = 1  # of the descriptors' definitions: a model of features computed otherwise is refused
SAMPLE = 6000  # training frames a codebook is fitted on


class ModelError(ValueError):
    """A model file that cannot be used: missing, corrupt, or made for other features."""


@dataclass(frozen=True)
class FeatureSet:
    descriptor: str = "HOJ3D"
    words: int = 40
    nonvisual: bool = True
    nonvisual_words: int = 8
    version: int = VERSION
    # which non-visual groups (nonvisual.GROUPS) are used: Figure 15's ablation leaves `location` out
    nonvisual_groups: tuple[str, ...] = tuple(GROUPS)
    joints: tuple[str, ...] = JOINTS


def describe(detection: Detection, descriptors: tuple[str, ...] = DESCRIPTORS) -> dict[str, np.ndarray]:
    """The detection's per-frame features: one (T, D) array per descriptor asked, and `nonvisual`."""
    joints = fill(detection.joints)
    out = {name: (hon4d(detection.depth) if name == "HON4D" else JOINT_DESCRIPTORS[name](joints))
           for name in descriptors}
    out["nonvisual"] = nonvisual(detection, joints)
    return out


class Codebook:
    """k-means words for one kind of per-frame feature."""

    def __init__(self, mean: np.ndarray, scale: np.ndarray, centres: np.ndarray):
        self.mean, self.scale, self.centres = mean, scale, centres

    @classmethod
    def fit(cls, frames: list[np.ndarray], words: int, seed: int) -> Codebook:
        data = np.vstack(frames)
        rng = np.random.default_rng(seed)
        if len(data) > SAMPLE:
            data = data[rng.choice(len(data), SAMPLE, replace=False)]
        mean, scale = data.mean(axis=0), data.std(axis=0)
        scale = np.where(scale > 1e-9, scale, 1.0)
        z = (data - mean) / scale
        k = min(words, len(np.unique(z, axis=0)))
        from sklearn.cluster import MiniBatchKMeans
        from threadpoolctl import threadpool_limits

        # one thread: at most SAMPLE frames gain nothing from more, and on a busy machine OpenMP's
        # spinning threads made each fit ~15 times slower (a figure-15 fold's fits, 1 s to 17 s)
        with threadpool_limits(1):
            means = MiniBatchKMeans(n_clusters=k, n_init=3, batch_size=2048, random_state=seed).fit(z)
        return cls(mean, scale, means.cluster_centers_)

    def words(self, frames: np.ndarray) -> np.ndarray:
        """Each frame's nearest word."""
        z = (frames - self.mean) / self.scale
        distances = (self.centres ** 2).sum(axis=1)[None, :] - 2.0 * z @ self.centres.T
        return distances.argmin(axis=1)

    def bags(self, detections: list[np.ndarray]) -> np.ndarray:
        """(detections, words): each detection's normalised histogram of its frames' words, all
        frames looked up at once."""
        lengths = [len(frames) for frames in detections]
        owner = np.repeat(np.arange(len(detections)), lengths)
        words = self.words(np.vstack(detections)) if sum(lengths) else np.zeros(0, int)
        counts = np.zeros((len(detections), len(self.centres)))
        np.add.at(counts, (owner, words), 1.0)
        return counts / np.maximum(counts.sum(axis=1, keepdims=True), 1.0)


def bags_of(described: list[dict[str, np.ndarray]], codebooks: dict[str, Codebook], features: FeatureSet
            ) -> np.ndarray:
    """(detections, columns): each detection's bags of words side by side (visual, then the
    non-visual groups)."""
    parts = [codebooks["visual"].bags([d[features.descriptor] for d in described])]
    if features.nonvisual:
        parts += [codebooks[g].bags([d["nonvisual"][:, cols] for d in described]) for g, cols in GROUPS.items()
                  if g in features.nonvisual_groups]
    return np.hstack(parts)


class ActivityModel:
    """Codebooks and an SVM for one feature set."""

    def __init__(self, features: FeatureSet, codebooks: dict[str, Codebook], bags: np.ndarray, labels: list[str],
                 c: float = 10.0):
        self.features, self.codebooks, self.c = features, codebooks, c
        self.bags, self.labels = bags, list(labels)
        from sklearn.metrics.pairwise import additive_chi2_kernel  # memory-light for the many training bags
        from sklearn.svm import SVC

        distances = -additive_chi2_kernel(bags)
        self.gamma = 1.0 / max(float(distances.mean()), 1e-9)
        self.svm = SVC(kernel="precomputed", C=c, class_weight="balanced").fit(np.exp(-self.gamma * distances),
                                                                               self.labels)

    @classmethod
    def fit(cls, described: list[dict[str, np.ndarray]], labels: list[str], features: FeatureSet,
            seed: int = 0, codebooks: dict[str, Codebook] | None = None) -> ActivityModel:
        """Train on detections' per-frame features (`describe`) and their labels (with `codebooks`:
        these, fitted on the same detections, where they are given)."""
        codebooks = dict(codebooks or {})
        if "visual" not in codebooks:
            codebooks["visual"] = Codebook.fit([d[features.descriptor] for d in described], features.words, seed)
        for group, columns in GROUPS.items() if features.nonvisual else ():
            if group not in codebooks and group in features.nonvisual_groups:
                codebooks[group] = Codebook.fit([d["nonvisual"][:, columns] for d in described],
                                                features.nonvisual_words, seed + 1)
        codebooks = {k: v for k, v in codebooks.items()
                     if k == "visual" or features.nonvisual and k in features.nonvisual_groups}
        return cls(features, codebooks, bags_of(described, codebooks, features), labels)

    def predict(self, described: list[dict[str, np.ndarray]]) -> list[str]:
        if not described:
            return []
        bags = bags_of(described, self.codebooks, self.features)
        kernel = np.exp(-self.gamma * chi2_distances(bags, self.bags))
        import sklearn

        # a robot labels a detection every few ticks: sklearn's checks of the kernel it is handed
        # (finite by construction) were ~40 % of each prediction
        with sklearn.config_context(assume_finite=True, skip_parameter_validation=True):
            return [str(label) for label in self.svm.predict(kernel)]

    def label(self, detection: Detection) -> str:
        """The activity of one detection (`unknown` when it has too few frames to describe)."""
        if detection.frames < MIN_FRAMES:
            return UNKNOWN
        return self.predict([describe(detection, (self.features.descriptor,))])[0]

    # -- files ----------------------------------------------------------------------------

    def save(self, path: str | Path) -> None:
        arrays = {"bags": self.bags, "labels": np.array(self.labels)}
        for name, book in self.codebooks.items():
            arrays.update({f"{name}.mean": book.mean, f"{name}.scale": book.scale, f"{name}.centres": book.centres})
        meta = {"features": asdict(self.features), "c": self.c, "codebooks": sorted(self.codebooks)}
        buffer = io.BytesIO()
        np.savez_compressed(buffer, meta=np.array(json.dumps(meta)), **arrays)
        write_atomically(path, buffer.getvalue())

    @staticmethod
    def features_of(path: str | Path) -> FeatureSet:
        """The feature set a saved model was made for (without loading scikit-learn)."""
        try:
            with np.load(path) as data:
                return _features(json.loads(str(data["meta"])))
        except FileNotFoundError:
            raise ModelError(f"{path}: no such model file (bench/activity.py --save-model writes one)") from None
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise ModelError(f"{path}: not an activity model ({error})") from None

    @classmethod
    def load(cls, path: str | Path, expect: FeatureSet | None = None) -> ActivityModel:
        """A saved model; with `expect`, refused unless it was made for those features."""
        try:
            with np.load(path) as data:
                meta = json.loads(str(data["meta"]))
                features = _features(meta)
                books = {n: Codebook(data[f"{n}.mean"], data[f"{n}.scale"], data[f"{n}.centres"])
                         for n in meta["codebooks"]}
                bags, labels = np.asarray(data["bags"], float), [str(x) for x in data["labels"]]
        except FileNotFoundError:
            raise ModelError(f"{path}: no such model file (bench/activity.py --save-model writes one)") from None
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise ModelError(f"{path}: not an activity model ({error})") from None
        if features.version != VERSION or features.joints != JOINTS:
            raise ModelError(f"{path}: made for descriptors version {features.version} over {len(features.joints)} "
                             f"joints; this version computes version {VERSION} over {len(JOINTS)}: train it again")
        if expect is not None and features != expect:
            raise ModelError(f"{path}: made for {_name(features)}; expected {_name(expect)}")
        return cls(features, books, bags, labels, meta["c"])


def chi2_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(len(a), len(b)): the additive chi-squared distance sum((x - y)^2 / (x + y)) between rows of
    bags: scikit-learn's additive_chi2_kernel, negated, without its per-call checks (they cost a
    label of one person a few milliseconds); for a few bags `a` at a time (it holds a x b x words)."""
    total = a[:, None, :] + b[None, :, :]
    difference = a[:, None, :] - b[None, :, :]
    return np.where(total > 0, difference ** 2 / np.where(total > 0, total, 1.0), 0.0).sum(axis=2)


def _features(meta: dict) -> FeatureSet:
    given = meta["features"]
    return FeatureSet(**{**given, "joints": tuple(given["joints"]),
                         "nonvisual_groups": tuple(given.get("nonvisual_groups", GROUPS))})


def _name(f: FeatureSet) -> str:
    groups = "" if set(f.nonvisual_groups) == set(GROUPS) else f": {', '.join(f.nonvisual_groups)}"
    extra = f" + non-visual{groups} ({f.nonvisual_words} words each)" if f.nonvisual else ""
    return f"{f.descriptor} ({f.words} words){extra}"
