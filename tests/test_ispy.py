"""Grounded words on the real I Spy data: reading the dataset and the games as they are, the word
classifiers, and the paper's evaluations (Figure 13 replayed; Table 3's measure on a few words)."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from app.run.mission import load_mission
from dialog.grounding.classifiers import WordClassifiers, _kappa
from dialog.grounding.dataset import CONTEXTS, VISION, Context, DatasetError, load_dataset
from dialog.grounding.evaluation import expected_guesses, guesses_by_fold, leave_one_object_out
from dialog.grounding.game import CorruptWords, Words, load_words, request_words, save_words, words_of
from dialog.grounding.games import HumanTurn, games_for, labels_of, load_games
from tests.conftest import REPO, data_set
from world.diagnostics import LoadError

ISPY = data_set("ispy")


@pytest.fixture(scope="module")
def dataset():
    return load_dataset(ISPY)


@pytest.fixture(scope="module")
def games():
    return load_games(ISPY)


@pytest.mark.data("ispy")
def test_the_dataset_has_32_objects_explored_5_times_in_18_contexts(dataset):
    assert len(dataset.objects) == 32 and dataset.objects[1] == "diced_tomatoes_can_full"
    assert len(CONTEXTS) == 18 and len(VISION) == 3
    widths = {str(c): d.features.shape for c, d in dataset.contexts.items()}
    assert widths["look/vgg"] == (160, 4096) and widths["grasp/proprioception"] == (160, 20)
    assert widths["lift/haptics"] == (160, 60) and widths["drop/audio"] == (160, 100)
    for data in dataset.contexts.values():
        assert sorted(np.unique(data.objects, return_counts=True)[1]) == [5] * 32


@pytest.mark.data("ispy")
def test_a_truncated_or_missing_file_is_named_with_its_row(tmp_path):
    copy = tmp_path / "ispy"
    shutil.copytree(ISPY / "data", copy / "data")
    haptics = copy / "data" / "haptics" / "lift_haptics" / "haptic_extracted_features.csv"
    lines = haptics.read_text().splitlines()
    lines[6] = ",".join(lines[6].split(",")[:30])  # a row cut short
    haptics.write_text("\n".join(lines) + "\n")
    with pytest.raises(DatasetError, match=r"lift_haptics/haptic_extracted_features.csv:7: 29 numbers, expected 60"):
        load_dataset(copy)
    (copy / "data" / "extracted_feature_color.csv").unlink()
    with pytest.raises(DatasetError, match=r"extracted_feature_color.csv: missing"):
        load_dataset(copy)


@pytest.mark.data("ispy")
def test_the_games_are_read_as_they_are_into_folds_and_labels(games):
    assert len(games) == 148  # player -1's trial games are outside the folds
    assert {(g.condition, g.fold) for g in games} == {("", 0), ("con", 1), ("con", 2), ("con", 3),
                                                      ("exp", 1), ("exp", 2), ("exp", 3)}
    first = next(g for g in games if g.source == "0_29-27-19-26.trans.log")
    assert first.human[0].description == "something light and tall and white" and first.human[0].target == 29
    assert first.robot[0].target == 27 and ("light", True) in first.robot[0].answers
    assert ("white", False) in first.robot[0].answers
    for condition, words in (("con", 67), ("exp", 62)):  # the paper's Table 3 had 66 and 61
        labels = labels_of(games_for(games, condition, range(4)))
        both = [w for w, by in labels.items() if {True, False} <= {v for vs in by.values() for v in vs}]
        assert len(both) == words


@pytest.mark.data("ispy")
def test_kappa_weights_the_contexts_and_a_word_with_one_kind_of_label_cannot_judge(dataset):
    assert _kappa([1, 1, -1, -1], [1, 1, -1, -1]) == 1.0 and _kappa([1, -1, 1, -1], [-1, 1, -1, 1]) == 0.0
    # by the weights in subjects_testing/measurements.csv: the six heaviest (over 420 g), the six lightest (under 35 g)
    heavy, light = [22, 31, 19, 1, 25, 30], [27, 29, 4, 21, 28, 15]
    labels = {"heavy": {**{o: [True] for o in heavy}, **{o: [False] for o in light}}, "new": {3: [True]}}
    classifiers = WordClassifiers(dataset)
    classifiers.train(labels)
    assert "new" not in classifiers.words and classifiers.score("new", 3) == 0.0
    reliability = classifiers.reliability("heavy")
    assert set(reliability) == set(CONTEXTS) and max(reliability.values()) > 0.5
    for obj in heavy:
        assert classifiers.decide("heavy", obj)
    for obj in light:
        assert not classifiers.decide("heavy", obj)


@pytest.mark.data("ispy")
def test_guesses_are_expected_with_ties_broken_at_random(dataset):
    untrained = WordClassifiers(dataset)
    turn = HumanTurn("a red can", [["red"], ["can"]], target=9)
    assert expected_guesses(untrained, turn, [1, 9, 12, 24]) == 2.5  # four tied: (4 + 1) / 2


@pytest.mark.data("ispy")
def test_figure_13_multimodal_words_need_fewer_guesses_than_vision_by_fold_2(dataset, games):
    folds = guesses_by_fold(dataset, games, [0, 2])
    means = {system: [float(np.mean(f)) for f in fs] for system, fs in folds.items()}
    assert means["multimodal"][0] == means["vision"][0] == 2.5  # nothing learned before fold 0
    assert means["multimodal"][1] < means["vision"][1] - 0.5  # fold 2
    assert means["multimodal"][1] < 2.0


@pytest.mark.data("ispy")
def test_leave_one_object_out_scores_each_held_out_label(dataset, games):
    labels = labels_of(games_for(games, "exp", range(4)))
    few = {w: labels[w] for w in ("heavy", "light", "tall", "empty")}
    senses = [Context("look", "shape"), Context("lift", "haptics"), Context("hold", "haptics"),
              Context("drop", "audio")]
    agreements = {a.word: a for a in leave_one_object_out(dataset.subset(senses), few)}
    assert set(agreements) == set(few)
    assert agreements["heavy"].labels == sum(len(v) for v in few["heavy"].values())
    assert max(a.f1 for a in agreements.values()) > 0.5
    assert all(0 <= a.precision <= 1 and 0 <= a.recall <= 1 for a in agreements.values())
    assert Context("look", "vgg") in dataset.contexts


def test_kept_words_round_trip_and_a_corrupt_file_is_named(tmp_path):
    words = Words()
    words.explored("o1_mug", {("lift", "haptics"): np.arange(60.0)})
    words.label("heavy", "o1_mug", True)
    path = tmp_path / "learned" / "ispy.json"
    save_words(path, words)
    again = load_words(path)
    assert again.labels == {"heavy": {"o1_mug": [True]}} and len(again.explorations["o1_mug"][0]["lift/haptics"]) == 60
    path.write_text('{"format": 1, "explorations": ')
    with pytest.raises(CorruptWords, match=r"ispy.json: cannot be read as kept I Spy words"):
        load_words(path)
    assert request_words("Bring me the full red bottle, please") == ["full", "red", "bottle"]
    assert words_of("a tall empty blue can") == ["tall", "empty", "blue", "can"]


def test_a_mission_whose_ispy_folder_is_missing_is_refused_with_the_place(tmp_path):
    mission = tmp_path / "m.yaml"
    mission.write_text(f"mission: m\nbuilding: {REPO / 'world/buildings/ispy_lab.yaml'}\n"
                       "robots: [{name: r, start: {x: 4.0, y: 2.5, theta: 0.0, floor: '1'}}]\n"
                       f"world:\n  ispy: nowhere\ntree: {REPO / 'trees/ispy.yaml'}\n"
                       "params: {objects: [o1_soda_can_full]}\n")
    with pytest.raises(LoadError, match=r"m.yaml:5:\d+: world.ispy: .*nowhere/subjects_testing/logs: missing"):
        load_mission(mission)
