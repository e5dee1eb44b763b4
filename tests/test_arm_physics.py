"""The simulated arm as physics: a Panda at a table grasps, lifts, holds and drops things made like
the I Spy objects, and what it senses has the dataset's layout."""

from __future__ import annotations

import numpy as np
import pytest

from dialog.grounding.classifiers import WordClassifiers
from dialog.grounding.dataset import Context, dataset_of
from hal.sim.tabletop.features import features
from hal.sim.tabletop.scene import Tabletop
from hal.sim.tabletop.things import load_things
from world.diagnostics import LoadError


@pytest.fixture(scope="module")
def things():
    return load_things()


def explore(make, seed: int):
    table = Tabletop(make, np.random.default_rng(seed))
    try:
        return [table.look(), table.grasp(), table.lift(), table.hold(), table.lower(), table.drop(), table.push(),
                table.press()]
    finally:
        table.close()


def test_a_bottle_is_grasped_lifted_above_the_table_released_and_falls(things):
    table = Tabletop(things["water_bottle_full"], np.random.default_rng(3))
    try:
        standing = table.thing_height
        grasp = table.grasp()
        assert grasp.fingers[-1].sum() < 0.08 - 0.005  # the fingers closed on it, not all the way
        lift = table.lift()
        assert table.holding and table.thing_height > standing + 0.15
        # it weighs on the hand: 0.67 kg
        assert lift.wrist[-30:, 2].mean() == pytest.approx(-0.67 * 9.81, rel=0.1)
        drop = table.drop()
        assert not table.holding and table.thing_height < standing  # fell, and lies on its side
        assert drop.contact.max() > 20  # it hit the table
    finally:
        table.close()


def test_too_wide_a_thing_cannot_be_lifted(things):
    table = Tabletop(things["crate"], np.random.default_rng(1))
    try:
        table.grasp()
        table.lift()
        assert not table.holding and table.thing_height < 0.1
    finally:
        table.close()


def test_full_and_empty_bottles_feel_different_and_look_the_same(things):
    full, empty, again = (features(explore(things[name], seed)) for name, seed in
                          (("water_bottle_full", 1), ("water_bottle_empty", 1), ("water_bottle_full", 2)))
    widths = {context: len(values) for context, values in full.items()}
    assert widths[("lift", "haptics")] == 60 and widths[("drop", "audio")] == 100
    assert widths[("grasp", "proprioception")] == 20 and widths[("look", "color")] == 64
    assert widths[("look", "shape")] == 308 and len(full) == 17  # all but look/vgg
    for behaviour in ("lift", "hold", "lower"):
        context = (behaviour, "haptics")
        apart = np.linalg.norm(full[context] - empty[context])
        assert apart > 10 * np.linalg.norm(full[context] - again[context])
    assert np.linalg.norm(full["look", "color"] - empty["look", "color"]) < 0.05
    assert full["look", "color"].sum() == pytest.approx(1.0)


def test_a_things_table_with_a_mistake_is_located(tmp_path):
    bad = tmp_path / "things.yaml"
    bad.write_text("bottle: {shape: cylinder, size: [0.03, 0.2], mass: 0.1, friction: 0.5, color: [1, 1, 1]}\n"
                   "can: {shape: cone, size: [0.03], mass: 0.1, friction: 0.5, color: [1, 1, 1]}\n")
    with pytest.raises(LoadError, match=r"things.yaml:2:\d+: can: shape 'cone' is not one of cylinder, box, sphere"):
        load_things(bad)


def test_the_word_classifiers_run_on_simulated_explorations(things):
    """The same classifier code on the simulated arm's numbers: `heavy` learned from full and empty
    things tells a full can it never felt from an empty one."""
    names = ["water_bottle_full", "water_bottle_empty", "red_water_bottle", "paper_roll_tube", "tomato_can_full",
             "styrofoam_block", "soda_can_full", "soda_can_empty"]
    objects = dict(enumerate(names, 1))
    trials = {i: [features(explore(things[name], 1))] for i, name in objects.items()}
    dataset = dataset_of(objects, trials)
    assert len(dataset.contexts) == 17 and dataset.contexts[Context("lift", "haptics")].features.shape == (8, 60)
    heavy = {i: [things[name].total_mass > 0.3] for i, name in objects.items() if not name.startswith("soda")}
    classifiers = WordClassifiers(dataset)
    classifiers.train({"heavy": heavy})
    assert classifiers.decide("heavy", names.index("soda_can_full") + 1)
    assert not classifiers.decide("heavy", names.index("soda_can_empty") + 1)
    vision = WordClassifiers(dataset.subset([c for c in dataset.contexts if c.vision]))
    vision.train({"heavy": heavy})
    assert vision.score("heavy", 7) == vision.score("heavy", 8)  # it cannot see what a can holds
