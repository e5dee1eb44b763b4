"""The words of a building: rooms' kinds and other names, people's full names, nicknames and
titles, and the items the robot can bring with their aliases, as the compact format says them."""

from pathlib import Path

import pytest

from world.building import KINDS, ROOM_KINDS
from world.diagnostics import LoadError
from world.loader import load_building


def test_the_default_building_says_what_its_rooms_are_who_its_people_are_and_what_it_has():
    b = load_building("default")
    assert b.locations["l1_lab"].kind == "lab" and b.locations["l1_lab"].names == ["robotics lab"]
    assert b.locations["l1_101"].kind == "office" and b.locations["l1_101"].names == ["101"]
    assert [n for n, loc in b.locations.items() if loc.kind == "lounge"] == ["l1_113", "l2_213"]  # two: ask which
    assert all(loc.is_room == (loc.kind in ROOM_KINDS) for loc in b.locations.values())
    assert not b.locations["l1_cor"].is_room and not b.locations["l1_elev_east"].is_room
    assert "l1_112" in b.rooms_on("1")  # a conference room is a room
    bob = b.people["bob"]
    assert (bob.full_name, bob.nicknames, bob.title) == ("Robert Brown", ["Bob", "Rob"], "")
    assert b.people["carol"].title == "the secretary"
    assert b.items["coffee"].aliases == ["java"] and b.items["calendar"].aliases == []
    assert set(b.items) == {"coffee", "tea", "sandwich", "soda", "calendar"}


def test_mistakes_in_the_words_are_located(tmp_path):
    path = tmp_path / "words.yaml"
    path.write_text("""building: words
floors:
  "1":
    rooms:
      a: {rect: [0, 0, 4, 4], kind: loung}
      b: {rect: [4, 0, 8, 4], names: robotics lab}
    doors:
      d_ab: {between: [a, b], at: [4, 2]}
people:
  pat: {office: a, full_name: 7, nicknames: [Patty, ""], titel: boss}
items:
  coffee: {aliases: java}
  tea: [green]
  soda: {alias: [pop]}
""")
    with pytest.raises(LoadError) as err:
        load_building(path)
    text = str(err.value)
    assert f"words.yaml:5:37: room 'a': kind is one of {', '.join(KINDS)} (did you mean 'lounge'?)" in text
    assert "words.yaml:6:38: room 'b': names must be a list of non-empty texts" in text
    assert "words.yaml:10:58: person 'pat': unknown key 'titel' (did you mean 'title'?)" in text
    assert "person 'pat': full_name must be a non-empty text" in text
    assert "person 'pat': nicknames must be a list of non-empty texts" in text
    assert "item 'coffee': aliases must be a list of non-empty texts" in text
    assert "item 'tea' must be {aliases: [WORD, ...]} or nothing" in text
    assert "item 'soda': unknown key 'alias' (did you mean 'aliases'?)" in text


@pytest.mark.data("utexas_gdc")
def test_a_bwi_map_folder_takes_its_people_and_items_from_a_people_file(tmp_path, capsys):
    from app.cli import main
    from tests.conftest import data_set
    from world.people_file import with_people

    gdc = load_building(str(data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"))
    people = tmp_path / "people.yaml"
    people.write_text("people:\n  peter: {office: l3_508, full_name: Peter Stone, title: the professor}\n"
                      "items:\n  coffee: {aliases: [java]}\ncharger: {room: l3_414b, at: [-35.9, -8.0, 0.0]}\n")
    b = with_people(gdc, people)
    assert b.charger is not None and b.charger.floor == "3" and gdc.charger is None
    assert b.people["peter"].office == "l3_508" and b.people["peter"].title == "the professor"
    assert b.items["coffee"].aliases == ["java"] and not gdc.people and not gdc.items  # the shared one untouched
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("people:\n  peter: {office: l3_5088}\nitem:\n  tea:\ncharger: {room: l3_414b, at: [0, 0, 0]}\n")
    with pytest.raises(LoadError) as err:
        with_people(gdc, wrong)
    text = str(err.value)
    assert "wrong.yaml:2:10: person 'peter': office must be a room (did you mean 'l3_508'" in text
    assert "wrong.yaml:3:1: people file: unknown key 'item' (did you mean 'items'?)" in text
    assert "wrong.yaml:5:30: charger: (0, 0) is not inside l3_414b" in text
    gdc_map = str(data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml")
    assert main(["world", "info", gdc_map, "--people", str(people)]) == 0
    assert "peter (l3_508)" in capsys.readouterr().out
    shipped = with_people(gdc, Path(__file__).parents[1] / "world" / "buildings" / "people" / "gdc.yaml")
    assert len(shipped.people) == 5 and shipped.charger is not None and "coffee" in shipped.items
    assert main(["world", "info", gdc_map, "--people", str(wrong)]) == 2
    assert "wrong.yaml:2:10" in capsys.readouterr().err
