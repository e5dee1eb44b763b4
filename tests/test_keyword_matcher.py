"""The keyword matcher (bench/keywords.py), the baseline the study's figures stand beside: the
building's unambiguous words found in a command, on the default building."""

import pytest

from bench.keywords import Guess, KeywordMatcher
from world.loader import load_building


@pytest.fixture(scope="module")
def matcher():
    return KeywordMatcher(load_building("default"))


def test_people_by_name_full_name_nickname_or_a_title_one_person_has(matcher):
    assert matcher.match("bring java to Robert Brown", "bring") == Guess(person="bob", item="coffee")
    assert matcher.match("Brown needs a tea", "bring").person == "bob"  # a full name's part
    assert matcher.match("take the tea to the secretary", "bring") == Guess(person="carol", item="tea")
    assert matcher.match("bring a hoagie to somebody", "bring") == Guess()


def test_rooms_by_number_own_name_unique_kind_or_owner(matcher):
    assert matcher.match("go to 101", "walk").location == "l1_101"
    assert matcher.match("go to the robotics lab", "walk").location == "l1_lab"
    assert matcher.match("go to the conference room", "walk").location == "l1_112"  # the only one
    assert matcher.match("go to the kitchen", "walk").location is None  # one on each floor: not a keyword
    assert matcher.match("go to Bob's office", "walk").location == "l1_110"
    assert matcher.match("go to the office of Carol", "walk").location == "l2_201"
    assert matcher.match("go see dan", "walk").location == "l2_210"  # a person alone: their office
    assert matcher.match("go to bobs ofice", "walk").location is None  # no misspelling forgiven


def test_a_move_takes_its_rooms_from_from_and_to_else_in_the_order_said(matcher):
    assert matcher.match("take the tea from 101 to the robotics lab", "move") == \
        Guess(location="l1_lab", item="tea", source="l1_101")
    assert matcher.match("put the coffee in Carol's office, take it out of 102", "move") == \
        Guess(location="l2_201", item="coffee", source="l1_102")
    assert matcher.match("101 then 102", "move") == Guess(location="l1_102", source="l1_101")
    assert matcher.match("move the soda to Eve", "move") == Guess(location="l2_lab", item="soda")
