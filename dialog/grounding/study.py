"""The objects of the dialog study (Thomason et al. ICRA 2019, `oidx_0` .. `oidx_31`) as objects of
the I Spy dataset, and the study's word annotations of them.

The study's corpus has photos of its objects (`www/images/objects/oidx_N.jpg`) and a yes/no label
of 81 words for every one of them (`ispy_setting/perception_resources/aaai18_preds_labels`), but
not the features the robot sensed. The I Spy dataset has the features of its 32 objects and a
photo of each (`images/N.JPG`). Which study object is which I Spy object is found at run time, from
two independent pieces of evidence, each a 32 x 32 cost (z-scored, then added):

- the photos: the object cut out of each (pixels far from the table's colour, the table white
  balanced to white), compared by a CIE Lab colour histogram (Bhattacharyya distance) and by the
  log of its height / width;
- the words: how often the study's annotation of a word disagrees with the I Spy players' majority
  label of it.

and the assignment of least total cost (Hungarian) is the mapping. Either alone gets 24-26 of 32
pairs right (against the photos compared by eye); together all 32. A pair's `margin` is how much
the best assignment without that pair costs more.
"""

from __future__ import annotations

import pickle
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from scipy.optimize import linear_sum_assignment

from dialog.grounding.dataset import DatasetError
from dialog.grounding.games import Labels, labels_of, load_games

PHOTOS = Path("www/images/objects")
ANNOTATIONS = Path("ispy_setting/perception_resources/aaai18_preds_labels")
# what the study's agent had gathered from its dialogs before fold 0, in each experiment (20-odd
# words of the objects people were shown nearby, never of the 8 objects its tasks asked for)
DIALOG_LABELS = (Path("mturk_experiment/fold0/perception_source"),
                 Path("mturk_v2_experiments/fold0/train/perception_source"))
OBJECTS = 32
TABLE = 235.0  # the table's colour once white balanced
FAR_FROM_TABLE = 60.0  # colour distance of an object's pixels
# where the object stands in each kind of photo (x0, x1, y0, y1 as shares of the frame): the study's
# photos are centred; the I Spy robot's camera sees the object left of its arm
STUDY_FRAME = (0.25, 0.75, 0.15, 0.85)
ISPY_FRAME = (0.28, 0.60, 0.30, 0.75)
SHAPE_WEIGHT = 0.2  # of the log aspect ratio, against the histogram distance (0..1)


@dataclass
class Pairing:
    """The study object (`oidx_N`) each I Spy object id is, with how clear each pair was."""

    objects: dict[str, int]  # "oidx_N" -> I Spy id
    margin: dict[str, float]  # "oidx_N" -> extra cost of the best assignment without its pair (z units)


def study_annotations(corpus: Path, folder: Path = ANNOTATIONS) -> dict[str, dict[str, list[bool]]]:
    """The study's labels: word -> "oidx_N" -> the labels given. `folder` (under the corpus) holds
    `predicates.pickle` and `labels.pickle` of (predicate index, object index, 0/1): by default the
    annotation of 81 words for all 32 objects; each fold's `perception_source` holds those the
    study's agent had gathered from its dialogs before that fold."""
    folder = Path(corpus) / folder
    words = _unpickle(folder / "predicates.pickle")
    triples = _unpickle(folder / "labels.pickle")
    if not isinstance(words, list) or not isinstance(triples, list):
        raise DatasetError(f"{folder}: expected lists of predicates and of (predicate, object, label)")
    out: dict[str, dict[str, list[bool]]] = {}
    for number, triple in enumerate(triples, 1):
        try:
            word, obj, label = _text(words[int(triple[0])]), int(triple[1]), int(triple[2])
        except (TypeError, ValueError, IndexError, UnicodeDecodeError):
            raise DatasetError(f"{folder / 'labels.pickle'}: entry {number} is not (predicate, object, label): "
                               f"{triple!r}") from None
        out.setdefault(word, {}).setdefault(f"oidx_{obj}", []).append(bool(label))
    return out


def merged(*annotations: dict[str, dict[str, list[bool]]]) -> dict[str, dict[str, list[bool]]]:
    """Several sources' labels together (each label a vote)."""
    out: dict[str, dict[str, list[bool]]] = {}
    for source in annotations:
        for word, by in source.items():
            for obj, labels in by.items():
                out.setdefault(word, {}).setdefault(obj, []).extend(labels)
    return out


def study_labels(annotations: dict[str, dict[str, list[bool]]], pairing: Pairing) -> Labels:
    """The annotations as labels of I Spy objects, for the word classifiers."""
    return {word: {pairing.objects[o]: list(labels) for o, labels in by.items() if o in pairing.objects}
            for word, by in annotations.items()}


def _text(word) -> str:
    """A predicate's name (the later pickles have some as bytes)."""
    return word.decode() if isinstance(word, bytes) else str(word)


def pair_objects(corpus: Path, ispy: Path) -> Pairing:
    """Which I Spy object each study object is (see the module's docstring)."""
    corpus, ispy = Path(corpus), Path(ispy)
    study = [f"oidx_{n}" for n in range(OBJECTS)]
    looks = [_look(corpus / PHOTOS / f"{name}.jpg", STUDY_FRAME, reduced=True) for name in study]
    ids = sorted(load_games_ids(ispy))
    theirs = [_look(ispy / "images" / f"{i}.JPG", ISPY_FRAME, reduced=False) for i in ids]
    photos = np.array([[_bhattacharyya(a[0], b[0]) + SHAPE_WEIGHT * abs(a[1] - b[1]) for b in theirs] for a in looks])
    words = _disagreement(study_annotations(corpus), labels_of(load_games(ispy)), study, ids)
    cost = _z(photos) + _z(words)
    rows, cols = linear_sum_assignment(cost)
    best = float(cost[rows, cols].sum())
    objects, margin = {}, {}
    for r, c in zip(rows, cols):
        objects[study[r]] = ids[c]
        without = cost.copy()
        without[r, c] = cost.max() * OBJECTS  # forbidden
        other_rows, other_cols = linear_sum_assignment(without)
        margin[study[r]] = float(without[other_rows, other_cols].sum()) - best
    return Pairing(objects, margin)


def load_games_ids(ispy: Path) -> list[int]:
    """The I Spy object ids that have a photo."""
    found = [int(p.stem) for p in (Path(ispy) / "images").glob("*.JPG") if p.stem.isdigit()]
    if len(found) != OBJECTS:
        raise DatasetError(f"{Path(ispy) / 'images'}: {len(found)} photos N.JPG, expected {OBJECTS}")
    return found


# -- the photos ------------------------------------------------------------------------------------

def _look(path: Path, frame: tuple[float, float, float, float], reduced: bool) -> tuple[np.ndarray, float]:
    """The object's colour histogram (Lab, 4 x 6 x 6, summing to 1) and log height / width."""
    image = cv2.imread(str(path), cv2.IMREAD_REDUCED_COLOR_8 if reduced else cv2.IMREAD_COLOR)
    if image is None:
        raise DatasetError(f"{path}: missing or not an image")
    h, w = image.shape[:2]
    x0, x1, y0, y1 = frame
    crop = image[int(y0 * h):int(y1 * h), int(x0 * w):int(x1 * w)].astype(np.float32)
    table = np.median(crop.reshape(-1, 3), axis=0)
    balanced = np.clip(crop * (TABLE / np.maximum(table, 1.0)), 0, 255)
    mask = (np.linalg.norm(balanced - TABLE, axis=2) > FAR_FROM_TABLE).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    x, y, bw, bh = _object_box(mask)
    part = balanced[y:y + bh, x:x + bw].astype(np.uint8)
    lab = cv2.cvtColor(part, cv2.COLOR_BGR2LAB)
    hist = cv2.calcHist([lab], [0, 1, 2], None, [4, 6, 6], [0, 256, 0, 256, 0, 256]).flatten()
    return hist / max(float(hist.sum()), 1.0), float(np.log(bh / bw))


def _object_box(mask: np.ndarray) -> tuple[int, int, int, int]:
    """The box around the largest blob near the frame's centre and whatever else is inside it (a
    lid, a label); a white object on the white table shows nothing: a small box at the centre."""
    count, _, stats, centres = cv2.connectedComponentsWithStats(mask)
    h, w = mask.shape
    if count < 2:
        return w // 2 - 5, h // 2 - 5, 10, 10
    # a blob's size, discounted by its distance from the centre (in 20-pixel steps)
    best = max(range(1, count), key=lambda k: stats[k, 4] / (1 + np.hypot(centres[k][0] - w / 2,
                                                                          centres[k][1] - h / 2) / 20))
    x, y, bw, bh = (int(v) for v in stats[best, :4])
    return x, y, max(bw, 1), max(bh, 1)


def _bhattacharyya(p: np.ndarray, q: np.ndarray) -> float:
    return float(np.sqrt(max(0.0, 1.0 - float(np.sum(np.sqrt(p * q))))))


# -- the words -------------------------------------------------------------------------------------

def _disagreement(annotations: dict[str, dict[str, list[bool]]], labels: Labels, study: list[str],
                  ids: list[int]) -> np.ndarray:
    """Share of the words both have where the study's label and the I Spy players' majority differ."""
    differ = np.zeros((len(study), len(ids)))
    compared = np.zeros_like(differ)
    for word, by in annotations.items():
        for c, obj in enumerate(ids):  # by: "oidx_N" -> labels (the annotation has one each)
            balance = sum(1 if fits else -1 for fits in labels.get(word, {}).get(obj, []))
            if not balance:
                continue
            for r, name in enumerate(study):
                for fits in by.get(name, []):
                    differ[r, c] += fits != (balance > 0)
                    compared[r, c] += 1
    return differ / np.maximum(compared, 1)


def _z(cost: np.ndarray) -> np.ndarray:
    return (cost - cost.mean()) / (cost.std() or 1.0)


# -- Python 2 pickles ------------------------------------------------------------------------------

class _Numbers(pickle.Unpickler):
    """Lists, tuples, strings and numpy numbers only: a pickle can run code, this one cannot."""

    # numpy numbers, and the bytes of their values as Python 3 writes them (_codecs.encode: text to bytes)
    ALLOWED = {("numpy.core.multiarray", "scalar"), ("numpy._core.multiarray", "scalar"), ("numpy", "dtype"),
               ("_codecs", "encode")}

    def find_class(self, module: str, name: str):
        if (module, name) in self.ALLOWED:
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"{module}.{name} is not allowed")


def _unpickle(path: Path):
    try:
        with path.open("rb") as f:
            return _Numbers(f, encoding="latin1").load()
    except FileNotFoundError:
        raise DatasetError(f"{path}: missing (the study's corpus folder should hold it)") from None
    except (OSError, pickle.UnpicklingError, EOFError, ValueError, TypeError) as error:
        raise DatasetError(f"{path}: cannot be read: {error}") from None
