"""Descriptions resolved with their relations over the floor plan (dialog/language/layout.py,
places.py, relations.py, grounding.py): next to, between, across from, behind, at the end of, the
north / upper left / corner / middle one, on the default building and on GDC floor 3 with room
kinds of our own; the building's north (compact `north:`); the agent asks only when the whole
description fits several places."""

from dataclasses import replace

import pytest

from dialog.language.agent import DialogAgent
from dialog.language.grounding import Grounder
from dialog.language.layout import Frame, facing, shared_wall
from dialog.language.lexicon import Lexicon
from dialog.language.parser import Parser
from tests.conftest import data_set
from world.building import Building
from world.diagnostics import LoadError
from world.loader import load_building
from world.people_file import with_people
from world.spoken import place_name

# What the study's floor plan of GDC 3 calls its rooms (the real map says no kinds), and its corridors.
GDC_KINDS = {
    **{f"l3_{n}": "corridor" for n in ("200", "300", "400", "500", "700", "800")},
    **{f"l3_{n}": "office" for n in ("402", "404", "418", "420", "422", "430", "432", "502", "508", "510", "512")},
    **{f"l3_{n}": "pod" for n in ("408", "410", "424", "504", "518")},
    **{f"l3_{n}": "lab" for n in ("414", "414a", "414b", "436")},
    "l3_416": "conference room", "l3_516": "conference room", "l3_406": "lounge", "l3_514": "lounge",
    "l3_520": "kitchen", "l3_506": "printer room",
}
GDC_PEOPLE = ("people:\n  nagel: {office: l3_404, full_name: Ned Nagel}\n"
              "  peter: {office: l3_508, full_name: Peter Stone}\n  smalt: {office: l3_430, full_name: Sybil Smalt}\n")


def with_kinds(building: Building, kinds: dict[str, str], north: float = 90.0) -> Building:
    """The building with these rooms' kinds (and north): a new Building, loaded ones are shared."""
    return replace(building, north=north,
                   locations={n: replace(loc, kind=kinds.get(n, loc.kind)) for n, loc in building.locations.items()})


def places(building: Building):
    parser, grounder = Parser(Lexicon(building)), Grounder(building)

    def where(text: str) -> set[str]:
        return {g.location for p in parser.read(text).parses for g in grounder.goals(p.meaning)}

    return where, parser, grounder


@pytest.fixture(scope="module")
def default():
    return places(load_building("default"))


@pytest.fixture(scope="module")
def gdc_map():
    return load_building(str(data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"))


@pytest.fixture(scope="module")
def gdc(gdc_map, tmp_path_factory):
    people = tmp_path_factory.mktemp("gdc") / "people.yaml"
    people.write_text(GDC_PEOPLE)
    return places(with_people(with_kinds(gdc_map, GDC_KINDS), people))


@pytest.mark.parametrize("text, expected", [
    ("go to the office next to 102", {"l1_101", "l1_103"}),  # shared walls
    ("go to the office adjacent to the robotics lab", {"l1_103", "l1_104"}),  # a wall, and a door
    ("go to the room beside the lounge on the first floor", {"l1_kitchen"}),
    ("go to the office between 101 and 103", {"l1_102"}),
    ("go to the office across from alice's", {"l1_110"}),  # facing doors
    ("go to the lab opposite the kitchen on the first floor", {"l1_lab"}),
    ("go to the office that backs up to the robotics lab", {"l1_104"}),  # 103 has a door to the lab
    ("go to the room behind the lounge on the second floor", {"l2_kitchen"}),
    ("go to the lounge at the end of the corridor on the first floor", {"l1_113"}),
    ("go to the office at the end of the hall", {"l1_101", "l1_104", "l1_110", "l2_201", "l2_204", "l2_210"}),
    ("go to the north office on the first floor", {"l1_101", "l1_102", "l1_103", "l1_104"}),
    ("go to the upper left office on the first floor", {"l1_101"}),
    ("go to the lower right room on the second floor", {"l2_213"}),
    ("go to the east lab", {"l1_lab", "l2_lab"}),
    ("go to the office furthest to the east on the second floor", {"l2_204"}),
    ("go to the office closest to the west on the second floor", {"l2_201", "l2_210"}),
    ("go to the corner office on the second floor", {"l2_201", "l2_204", "l2_210"}),
    ("go to the corner room next to the kitchen", {"l1_113", "l2_213"}),
    ("go to the middle office on the first floor", {"l1_102"}),  # between 101 and 103, next to both
    # a direction from a place, as a relation: the closest of those that way (the next one, not all)
    ("go to the office north of the conference room", {"l1_103"}),
    ("go to the office to the left of the robotics lab", {"l1_103"}),
    ("go to the office above the conference room", {"l1_103"}),  # a plan's up is north
    ("go to the kitchen near the learning lab", {"l2_kitchen"}),  # the nearest, on its floor
    ("go to the office next to 101 and next to 103", {"l1_102"}),  # two relations of one noun
    ("go to the office next to the robotics lab and across from 111", {"l1_103"}),
    ("go to the room that is behind lounge on the first floor", {"l1_kitchen"}),  # no determiner, after "is"
    ("go across the hall from alice's office", {"l1_110"}),
    ("go to the office beside bob", {"l1_111"}),  # someone stands for their office
    ("go to the largest room on the first floor", {"l1_lab"}),
    ("go to the smallest office next to 112", {"l1_111"}),
    ("go to the room in the bottom right corner of the first floor", {"l1_113"}),
    ("go to the room that is in the middle between 101 and 103", {"l1_102"}),
])
def test_each_relation_on_the_default_building(default, text, expected):
    assert default[0](text) == expected


@pytest.mark.data("utexas_gdc")
@pytest.mark.parametrize("text, expected", [
    ("go to the pod room next to the lounge", {"l3_410"}),  # two lounges: only 406 has a pod beside it
    ("go to the lounge next to the pod", {"l3_406"}),
    ("go to the pod between the conference room and nagel's office", {"l3_408"}),  # two conference rooms
    ("go to the lab that backs up to the kitchen", {"l3_414"}),
    ("go to the office across from the printer room", {"l3_508"}),
    ("go to the office next to peter's office", {"l3_510"}),  # 504 is a pod
    ("go to the lab at the end of the corridor", {"l3_436"}),
    ("go to the east lab", {"l3_414a"}),
    ("go to the upper left office", {"l3_512"}),  # the top row's leftmost, not the floor's far west
    ("go to the lower right office", {"l3_402"}),
    ("go to the corner lab", {"l3_436"}),  # in a corner of the floor's outline
    ("go to the corner office", {"l3_432"}),  # none is: the one at the south-west extreme
    ("go to the middle lab", {"l3_414"}),  # between 414a and 414b, joined to both
    ("go to the middle pod", {"l3_410"}),  # between 408 and 504, across both corridors
    ("go to the lounge west of the printer room", {"l3_514"}),
    ("go to the pod in the center of the building between the printer room and the lounge", {"l3_410"}),
    ("go to the middle lab next to the kitchen", {"l3_414"}),  # the only one next to it: no middle one needed
    ("go to the conference room that is between a pod and a lounge and across from a lab", {"l3_516"}),
    ("go to lab near kitchen", {"l3_414"}),
    ("go to the lab across from smalt's office", {"l3_414b"}),  # no lab faces 430: the one a little askew
    ("go to the pod near nagel's office", {"l3_408"}),  # next to it: near, though 7 m from centre to centre
    ("go to the pod next to the office of nagel", {"l3_408"}),
])
def test_each_relation_on_gdc_3(gdc, text, expected):
    assert gdc[0](text) == expected


@pytest.mark.data("utexas_gdc")
def test_the_study_s_north_turns_the_plan_around(gdc_map):
    """The study drew GDC 3 turned by 180 degrees: its north is the map's -y (north: 270)."""
    turned = places(with_kinds(gdc_map, GDC_KINDS, north=270))[0]
    assert turned("go to the east lab") == {"l3_436"}
    assert turned("go to the lab on the right side of the map") == {"l3_436"}  # the plan's right: its east
    assert turned("go to the upper left office") == {"l3_402"}
    assert turned("go to the west lounge") == {"l3_406"}
    assert turned("go to the lab that backs up to the kitchen") == {"l3_414"}  # no direction in it: the same


@pytest.mark.data("utexas_gdc")
def test_the_agent_asks_only_when_the_whole_description_fits_several(gdc):
    _, parser, grounder = gdc

    def first_reply(text: str) -> str:
        agent = DialogAgent(parser, grounder)
        agent.start()
        return agent.hear(text).text

    assert first_reply("enter the pod room next to the lounge") == "You want me to go to pod 410 on floor 3?"
    assert first_reply("Move to the lab that backs up to the kitchen") == "You want me to go to lab 414 on floor 3?"
    assert first_reply("Move to the pod between the conference room and Nagel's office.") == \
        "You want me to go to pod 408 on floor 3?"
    assert first_reply("go to the lounge").startswith("Which do you mean: lounge 406 on floor 3 or lounge 514")
    assert first_reply("go to the corner pod").startswith("Which do you mean:")


@pytest.mark.data("utexas_gdc")
def test_a_room_kind_is_called_by_its_first_word_and_an_office_by_its_owner(gdc):
    where, parser, grounder = gdc
    assert where("go to the printer") == {"l3_506"}  # the printer room: GDC 3 has no printer of its own
    assert where("go to the conference") == {"l3_416", "l3_516"}
    assert where("go to the pod next to the printer") == {"l3_410"}
    assert where("go to office nagel") == {"l3_404"}  # a plan that marks offices by their owners
    # a BWI map's rooms have no names: their ids' numbers, as GDC writes them too
    assert where("go to 414b") == where("go to room 3.414B") == where("go to 3414b") == {"l3_414b"}
    assert place_name(grounder.building.locations["l3_elev_east"]) == "the east elevator"  # not one of three alike
    agent = DialogAgent(parser, grounder)
    agent.start()
    # a relation the fragments cannot place still leaves the person: going to someone is to their office
    assert agent.hear("go to smalt next to pod").text == "You want me to go to office 430 on floor 3?"


def test_a_thing_keeps_its_word_from_a_room_kind(default):
    where, parser, _ = default
    assert "printer" not in parser.lexicon.words or all(
        e.meaning.startswith(r"\x.is_thing") for e in parser.lexicon.entries_of("printer"))
    assert "printer_room" in parser.lexicon.words and where("go to the conference") == {"l1_112"}


def test_the_default_building_asks_which_middle_office_of_a_row_of_four(default):
    _, parser, grounder = default
    agent = DialogAgent(parser, grounder)
    agent.start()
    assert agent.hear("go to the middle office on the second floor").text == \
        "Which do you mean: office 202 on floor 2 or office 211 on floor 2?"


def test_the_geometry_of_walls_doors_and_north():
    assert shared_wall([(0, 0), (4, 0), (4, 3), (0, 3)], [(4.2, 1), (8, 1), (8, 5), (4.2, 5)]) == pytest.approx(2.0)
    assert shared_wall([(0, 0), (4, 0), (4, 3), (0, 3)], [(5.5, 0), (8, 0), (8, 3), (5.5, 3)]) == 0.0
    b = load_building("default")
    assert facing(b.doors["d1_101"], b.doors["d1_110"]) and not facing(b.doors["d1_101"], b.doors["d1_111"])
    assert Frame(90).east_north(3, 4) == pytest.approx((3, 4))
    assert Frame(270).east_north(3, 4) == pytest.approx((-3, -4))
    assert Frame(0).east_north(3, 4) == pytest.approx((-4, 3))  # north is +x: east is -y


def test_a_compact_building_says_where_north_is(tmp_path):
    rooms = """floors:
  "1":
    rooms:
      cor: {rect: [0, 3, 12, 6], kind: corridor}
      a: {rect: [0, 6, 4, 10], kind: office}
      b: {rect: [8, 6, 12, 10], kind: office}
"""
    (tmp_path / "plain.yaml").write_text("building: plain\n" + rooms)
    (tmp_path / "turned.yaml").write_text("building: turned\nnorth: 270\n" + rooms)
    assert places(load_building(tmp_path / "plain.yaml"))[0]("go to the east office") == {"b"}
    assert places(load_building(tmp_path / "turned.yaml"))[0]("go to the east office") == {"a"}
    (tmp_path / "bad.yaml").write_text("building: bad\nnorth: west\n" + rooms)
    with pytest.raises(LoadError, match=r"bad.yaml:2:8: north must be a number from 0 to 360"):
        load_building(tmp_path / "bad.yaml")
