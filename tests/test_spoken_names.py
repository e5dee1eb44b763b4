"""What the robot calls the building's things when it talks to people: the words people use."""

from pathlib import Path

import pytest

from world.loader import load_building
from world.spoken import in_words, spoken_name


@pytest.fixture(scope="module")
def default():
    return load_building("default")


@pytest.fixture(scope="module")
def ispy_lab():
    return load_building(str(Path(__file__).parents[1] / "world" / "buildings" / "ispy_lab.yaml"))


@pytest.mark.parametrize("name, said", [
    ("l1_lab", "the robotics lab"),  # its own name
    ("l1_101", "office 101"),  # a number, said with the room's kind
    ("l1_112", "conference room 112"),
    ("l1_cor", "the corridor"),  # no name of its own: its kind
    ("d2_201", "the door to office 201"),  # a door by the room it opens
    ("d1_103_lab", "the door between office 103 and the robotics lab"),
    ("d1_elev_east", "the elevator door"),
    ("alice", "alice"), ("coffee", "coffee"),  # people and items are called what the building calls them
])
def test_places_doors_people_and_items_of_the_default_building(default, name, said):
    assert spoken_name(default, name) == said


def test_a_thing_is_its_name_without_the_floor_and_a_possessive_place_takes_no_article(ispy_lab):
    assert spoken_name(ispy_lab, "o1_red_water_bottle") == "the red water bottle"
    assert spoken_name(ispy_lab, "o1_red_water_bottle", article=False) == "red water bottle"
    assert spoken_name(ispy_lab, "l1_office") == "ann's office"
    assert spoken_name(ispy_lab, "d1_office") == "the door to ann's office"


def test_a_text_with_ids_in_it_is_said_in_words(default, ispy_lab):
    assert in_words(default, "I am taking the coffee to l1_101.") == "I am taking the coffee to office 101."
    assert in_words(default, "Meet me in the l1_lab by d1_lab.") == \
        "Meet me in the robotics lab by the door to the robotics lab."
    assert in_words(ispy_lab, "I gave the o1_red_water_bottle to ann.") == "I gave the red water bottle to ann."
    assert in_words(default, "not_a_name stays") == "not_a_name stays"
