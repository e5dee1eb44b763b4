"""Items by their looks (dialog/language/looks.py) on the real I Spy data: held-out descriptions
ground among the objects at hand better than chance, words no classifier knows are reported and
make it ask, look-alikes are an ambiguity, the dialog agent fills the item slot from a description;
and the study's objects paired with the I Spy objects from photos and labels (fixtures of our own
made from the I Spy photos, no corpus)."""

from __future__ import annotations

import copy
import pickle
import random

import cv2
import numpy as np
import pytest

from dialog.grounding.dataset import DatasetError, load_dataset
from dialog.grounding.games import labels_of, load_games
from dialog.grounding.study import ANNOTATIONS, ISPY_FRAME, pair_objects, study_annotations, study_labels
from dialog.language.agent import DialogAgent
from dialog.language.learning import Learner
from dialog.language.looks import Looks, ground_item, study_looks, train_looks
from tests.conftest import data_set
from world.building import Item
from world.loader import load_building

ISPY = data_set("ispy")
# I Spy ids: 6 yellow cooking spray, 9 big open metal jar, 31 red water bottle, 29 white styrofoam block
TABLE = {"spray": 6, "jar": 9, "bottle": 31, "block": 29}
WORDS = ["yellow", "short", "tall", "red", "can"]


@pytest.fixture(scope="module")
def games():
    return load_games(ISPY)


@pytest.fixture(scope="module")
def dataset():
    return load_dataset(ISPY)


@pytest.fixture(scope="module")
def looks(dataset, games):
    return train_looks(dataset, labels_of(games), TABLE, words=WORDS)


@pytest.mark.data("ispy")
def test_held_out_descriptions_ground_among_the_four_at_hand_better_than_chance(dataset, games):
    held_out = [(turn.description, turn.target, game.objects) for game in games if game.fold == 3
                for turn in game.human]
    labels = labels_of([g for g in games if g.fold != 3])
    looks = train_looks(dataset, labels, {str(i): i for i in dataset.objects},
                        words=sorted({w for d, _, _ in held_out for w in d.lower().split()} & set(labels)))
    right = sum(ground_item(looks, text, [str(o) for o in table]).ranked[0][0] == str(target)
                for text, target, table in held_out)
    # 48 descriptions, 4 objects each: chance is 12 right (sd 3); the classifiers get 23
    assert len(held_out) == 48 and right >= 18


@pytest.mark.data("ispy")
def test_the_best_match_stands_clear_with_a_confidence_and_ignored_words_reported(looks):
    # "can" has labels but no sense of looking that judges it better than chance: ignored, as "walter"
    answer = ground_item(looks, "please bring the yellow can to walter")
    assert answer.item == "spray" and answer.ask == [] and answer.confidence > 0.5
    assert answer.words == ["yellow"] and answer.ignored == ["can", "walter"]
    assert [name for name, _ in answer.ranked][0] == "spray" and len(answer.ranked) == 4
    assert ground_item(looks, "the red one", ["jar", "bottle", "spray"]).item == "bottle"
    assert looks.knows("yellows") == "yellow" and looks.knows("cans") is None


@pytest.mark.data("ispy")
def test_what_the_object_has_counts_as_its_looks(dataset, games):
    # 23 a plastic jar of beans with a red lid, 10 a red coffee jar with a black lid, 6 and 9 as above
    jars = train_looks(dataset, labels_of(games), {"beans": 23, "coffee": 10, "spray": 6, "jar": 9},
                       words=["red", "lid"])
    answer = ground_item(jars, "the jar with a red lid")
    assert answer.item == "beans" and answer.words == ["red", "lid"] and answer.ignored == ["jar"]


@pytest.mark.data("ispy")
def test_a_description_of_unknown_words_only_asks_among_all(looks):
    answer = ground_item(looks, "bring walter the thingamajig", ["spray", "jar", "block"])
    assert answer.item is None and answer.words == []
    assert answer.ignored == ["walter", "thingamajig"] and answer.ask == ["spray", "jar", "block"]
    assert answer.confidence == pytest.approx(1 / 3)


@pytest.mark.data("ispy")
def test_look_alikes_are_an_ambiguity_to_ask_about(dataset, games):
    twins = train_looks(dataset, labels_of(games), {"left can": 6, "right can": 6, "jar": 9}, words=["yellow"])
    answer = ground_item(twins, "the yellow one")
    assert answer.item is None and answer.ask == ["left can", "right can"]
    with pytest.raises(ValueError, match="no looks for item"):
        ground_item(twins, "the yellow one", ["coffee"])
    with pytest.raises(ValueError, match="not in the dataset"):
        train_looks(dataset, labels_of(games), {"mug": 99})


@pytest.mark.data("ispy")
def test_the_agent_fills_the_item_from_its_looks_only_in_a_building_whose_items_have_looks(looks):
    default = load_building("default")
    sensed = copy.deepcopy(default)
    sensed.items = {name: Item(name) for name in TABLE}
    learner = Learner(sensed)
    agent = DialogAgent(learner.parser, learner.grounder, looks=looks)
    agent.start()
    assert agent.hear("bring the yellow can to bob").text == "You want me to bring spray to bob?"
    assert agent.hear("yes").goal.item == "spray"
    agent = DialogAgent(learner.parser, learner.grounder, looks=looks)
    agent.start()
    assert agent.hear("bring the short thing to bob").text == "Which do you mean: jar or block?"
    assert agent.hear("the tall one").text == "You want me to bring block to bob?"
    five = copy.deepcopy(default)  # five jars alike: too many to ask which, it asks again
    five.items = {name: Item(name) for name in "abcde"}
    learner = Learner(five)
    agent = DialogAgent(learner.parser, learner.grounder, looks=Looks(looks.classifiers, dict.fromkeys("abcde", 9)))
    agent.start()
    assert agent.hear("bring the short thing to bob").text == "What should I bring to bob?"
    plain = Learner(default)  # coffee and tea have no looks: the names alone, as before
    agent = DialogAgent(plain.parser, plain.grounder, looks=looks)
    agent.start()
    assert agent.hear("bring the yellow can to bob").text == "What should I bring to bob?"


# -- the study's objects as I Spy objects -------------------------------------------------------

def _study_photo(ispy_photo: np.ndarray) -> np.ndarray:
    """A photo as the study took them: the object large, at the centre of a 3024 x 3024 white table."""
    h, w = ispy_photo.shape[:2]
    x0, x1, y0, y1 = ISPY_FRAME
    crop = ispy_photo[int(y0 * h):int(y1 * h), int(x0 * w):int(x1 * w)]
    table = np.full((3024, 3024, 3), 235, np.uint8)
    big = cv2.resize(crop, (crop.shape[1] * 6, crop.shape[0] * 6))
    top, left = (3024 - big.shape[0]) // 2, (3024 - big.shape[1]) // 2
    table[top:top + big.shape[0], left:left + big.shape[1]] = big
    return table


def _write_corpus(root, shuffled: list[int], annotations: dict[str, dict[int, bool]]) -> None:
    photos = root / "www" / "images" / "objects"
    photos.mkdir(parents=True)
    for n, ispy_id in enumerate(shuffled):
        cv2.imwrite(str(photos / f"oidx_{n}.jpg"), _study_photo(cv2.imread(str(ISPY / "images" / f"{ispy_id}.JPG"))))
    folder = root / "ispy_setting" / "perception_resources" / "aaai18_preds_labels"
    folder.mkdir(parents=True)
    words = sorted(annotations)
    triples = [(i, n, np.int64(annotations[w].get(ispy_id, False))) for i, w in enumerate(words)
               for n, ispy_id in enumerate(shuffled)]
    (folder / "predicates.pickle").write_bytes(pickle.dumps(words, protocol=2))
    (folder / "labels.pickle").write_bytes(pickle.dumps(triples, protocol=2))


@pytest.mark.data("ispy")
def test_the_study_objects_are_paired_with_the_ispy_objects_from_their_photos(tmp_path, games):
    shuffled = list(range(1, 33))
    random.Random(7).shuffle(shuffled)
    yellow = {i: True for i in (5, 6, 12, 20, 24)}  # pineapple cup, cooking spray, can, wipes, ketchup
    _write_corpus(tmp_path, shuffled, {"yellow": yellow})  # one word: the photos decide
    pairing = pair_objects(tmp_path, ISPY)
    assert pairing.objects == {f"oidx_{n}": ispy_id for n, ispy_id in enumerate(shuffled)}
    assert min(pairing.margin.values()) > 0
    annotations = study_annotations(tmp_path)
    assert annotations["yellow"][f"oidx_{shuffled.index(6)}"] == [True]
    labels = study_labels(annotations, pairing)
    assert labels["yellow"][6] == [True] and labels["yellow"][9] == [False] and len(labels["yellow"]) == 32
    looks = study_looks(tmp_path, ISPY, sources=(ANNOTATIONS,))
    spray, jar = f"oidx_{shuffled.index(6)}", f"oidx_{shuffled.index(9)}"
    assert looks.objects[spray] == 6 and ground_item(looks, "the yellow one", [jar, spray]).item == spray


def test_a_pickle_that_would_run_code_is_refused_and_named(tmp_path):
    folder = tmp_path / "ispy_setting" / "perception_resources" / "aaai18_preds_labels"
    folder.mkdir(parents=True)
    (folder / "predicates.pickle").write_bytes(b"cos\nsystem\n(S'true'\ntR.")  # os.system('true')
    with pytest.raises(DatasetError, match=r"predicates.pickle: cannot be read: os.system is not allowed"):
        study_annotations(tmp_path)
    (folder / "predicates.pickle").write_bytes(pickle.dumps(["red"]))
    (folder / "labels.pickle").write_bytes(pickle.dumps([(0, 1, 1), (5, 1, 0)]))
    with pytest.raises(DatasetError, match=r"labels.pickle: entry 2 is not"):
        study_annotations(tmp_path)
    (folder / "labels.pickle").unlink()
    with pytest.raises(DatasetError, match=r"labels.pickle: missing"):
        study_annotations(tmp_path)
