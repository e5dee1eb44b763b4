"""Names as people write them and words as people mistype them (dialog/language/names.py,
spelling.py): on a small building whose people are written the way the study's were (Robert "Bob"
Brown, Dr. Sybil Smalt, Walter Ward, Supervisor), every order and form of a name, possessives,
titles after a name, misspellings mended with a confidence, words run together, and words that
must not be mended (far from every word of the building, or too short)."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rapidfuzz.distance import OSA

from dialog.language.agent import DialogAgent
from dialog.language.grounding import Goal, Grounder
from dialog.language.lexicon import Lexicon
from dialog.language.names import name_phrases, read_name, titles_of
from dialog.language.parser import Parser
from dialog.language.spelling import ENGLISH_DOUBT, MISSPELT, max_edits
from world.building import Person
from world.loader import load_building

BUILDING = """building: written_names
floors:
  "3":
    rooms:
      cor: {rect: [0, 6, 40, 9], kind: corridor}
      o1: {rect: [0, 9, 6, 15], kind: office, names: ["3402"]}
      o2: {rect: [6, 9, 12, 15], kind: office, names: ["3404"]}
      o3: {rect: [12, 9, 18, 15], kind: office, names: ["3406"]}
      o4: {rect: [18, 9, 24, 15], kind: office, names: ["3408"]}
      o5: {rect: [24, 9, 30, 15], kind: office, names: ["3410"]}
      o6: {rect: [30, 9, 36, 15], kind: office, names: ["3412"]}
      o7: {rect: [0, 0, 6, 6], kind: office, names: ["3414"]}
      o8: {rect: [6, 0, 12, 6], kind: office, names: ["3416"]}
      conf: {rect: [12, 0, 20, 6], kind: conference room, names: ["3420"]}
      kitchen: {rect: [20, 0, 26, 6], kind: kitchen, names: ["3418"]}
      lounge: {rect: [26, 0, 34, 6], kind: lounge, names: ["3430"]}
    doors:
      d1: {between: [o1, cor], at: [3, 9]}
      d2: {between: [o2, cor], at: [9, 9]}
      d3: {between: [o3, cor], at: [15, 9]}
      d4: {between: [o4, cor], at: [21, 9]}
      d5: {between: [o5, cor], at: [27, 9]}
      d6: {between: [o6, cor], at: [33, 9]}
      d7: {between: [o7, cor], at: [3, 6]}
      d8: {between: [o8, cor], at: [9, 6]}
      dc: {between: [conf, cor], at: [16, 6]}
      dk: {between: [kitchen, cor], at: [23, 6]}
      dl: {between: [lounge, cor], at: [30, 6]}
people:
  b: {office: o1, full_name: 'Robert "Bob" Brown'}
  n: {office: o2, full_name: Dr. Nancy Nagel}
  s: {office: o3, full_name: Dr. Sybil Smalt}
  p: {office: o4, full_name: 'Peggy Parker, Intern'}
  r: {office: o5, full_name: 'Richard Rogue, Secretary'}
  w: {office: o6, full_name: 'Walter Ward, Supervisor'}
  m: {office: o7, full_name: Maggie Marker}
  tom: {office: o8, full_name: Tom Tate}
items:
  cleaning_wipes: {aliases: [cleaning wipes, wipes]}
  coffee: {aliases: [java]}
"""


@pytest.fixture(scope="module")
def building(tmp_path_factory):
    path = tmp_path_factory.mktemp("names") / "names.yaml"
    path.write_text(BUILDING)
    return load_building(path)


@pytest.fixture(scope="module")
def parser(building):
    return Parser(Lexicon(building))


@pytest.fixture(scope="module")
def goals(building, parser):
    grounder = Grounder(building)

    def of(text):
        return [g for p in parser.read(text).parses for g in grounder.goals(p.meaning)]

    return of


def test_a_full_name_is_read_apart_into_honorific_names_nickname_and_title():
    bob = read_name(Person("b", "o1", full_name='Robert "Bob" Brown'))
    assert (bob.given, bob.family, bob.nicknames, bob.honorific, bob.titles) == ("robert", "brown", ["Bob"], "", [])
    smalt = read_name(Person("s", "o3", full_name="Dr. Sybil Smalt"))
    assert (smalt.given, smalt.family, smalt.honorific) == ("sybil", "smalt", "dr")
    ward = read_name(Person("w", "o6", full_name="Walter Ward, Supervisor", title="the boss"))
    assert (ward.given, ward.family, ward.titles) == ("walter", "ward", ["the boss", "Supervisor"])
    family_first = read_name(Person("b", "o1", full_name="Brown, Robert", nicknames=["Rob"]))
    assert (family_first.given, family_first.family, family_first.nicknames) == ("robert", "brown", ["Rob"])
    titled = Person("sybil", "o3", full_name="Sybil Smalt", title="Dr.")  # the honorific given as a title
    assert set(name_phrases(titled)) == set(name_phrases(Person("s", "o3", full_name="Dr. Sybil Smalt"))) - {"s"}
    assert titles_of(titled) == ["doctor"] and read_name(titled).honorific == "dr"
    obrien = read_name(Person("o", "o1", full_name="Mary O'Brien"))
    assert (obrien.given, obrien.family, obrien.nicknames) == ("mary", "o'brien", [])


@pytest.mark.parametrize("said, person", [
    ('Robert "Bob" Brown', "b"), ("bob", "b"), ("brown", "b"), ("bob brown", "b"), ("robert brown", "b"),
    ("Brown, Robert", "b"), ("Mr. Brown", "b"), ("robert bob brown", "b"),
    ("Dr. Nagel", "n"), ("Doctor Nancy Nagel", "n"), ("nancy", "n"), ("Nagel", "n"), ("Nagel Nancy", "n"),
    ("Dr. Sybil Smalt", "s"), ("Dr Smalt", "s"), ("sybil smalt", "s"),
    ("Peggy Parker, Intern", "p"), ("the intern", "p"), ("parker", "p"),
    ("Richard Rogue, Secretary", "r"), ("the secretary", "r"), ("Secretary Rogue", "r"),
    ("Walter Ward, Supervisor", "w"), ("the supervisor", "w"), ("ward", "w"), ("walter", "w"),
])
def test_every_form_of_a_name_names_its_person(goals, said, person):
    assert goals(f"bring the coffee to {said}") == [Goal("bring", item="coffee", person=person)]


def test_the_recipient_before_the_item_and_the_doctor_who_is_two(goals):
    assert goals("Bring smalt the cleaning wipes") == [Goal("bring", item="cleaning_wipes", person="s")]
    assert goals("bring Walter Ward, Supervisor some java") == [Goal("bring", item="coffee", person="w")]
    assert {g.person for g in goals("bring coffee to the doctor")} == {"n", "s"}  # two doctors: which one


@pytest.mark.parametrize("said, office", [
    ("go to Nagel's office", "o2"), ("go to Dr. Smalt's", "o3"), ("go to Dr. Smalt's office", "o3"),
    ("walk to bob brown's office", "o1"), ("go to nagels office", "o2"), ("go to the intern's office", "o4"),
    ("go to Walter Ward, Supervisor's office", "o6"), ("go to Dr. Nancy Nagel office", "o2"), ("go to bob room", "o1"),
])
def test_possessives_of_every_form_of_a_name(goals, said, office):
    assert goals(said) == [Goal("walk", location=office)]


@pytest.mark.parametrize("said, goal", [
    ("bring coffee to Dr. Sybil Smlat", Goal("bring", item="coffee", person="s")),
    ("bring coffee to Nagle", Goal("bring", item="coffee", person="n")),
    ("go to Dr. Nagle's offce", Goal("walk", location="o2")),
    ("go to the kitchin", Goal("walk", location="kitchen")),
    ("brnig the cleaning wipse to walter", Goal("bring", item="cleaning_wipes", person="w")),
    ("Bring smlat the coffee", Goal("bring", item="coffee", person="s")),
    ("go to the confrence room", Goal("walk", location="conf")),
    ("bring coffee to the secetary", Goal("bring", item="coffee", person="r")),
])
def test_misspelt_and_reordered_names_and_words_are_mended(goals, said, goal):
    assert goals(said) == [goal]


def test_a_mended_word_has_a_confidence_and_costs_the_parse_its_logarithm(parser):
    right, slip = parser.read("bring coffee to dr sybil smalt"), parser.read("bring coffee to dr sybil smlat")
    assert right.confidence == 1.0 and right.mended == []
    (mended,) = slip.mended
    assert (mended.typed, mended.words, mended.how, mended.english) == ("smlat", ("smalt",), MISSPELT, False)
    assert mended.confidence == pytest.approx(0.8)  # one swap in five letters
    assert slip.confidence == pytest.approx(0.8) and slip.parses[0].confidence == pytest.approx(0.8)
    assert slip.parses[0].score == pytest.approx(right.parses[0].score + math.log(0.8))
    assert slip.unknown == [] and slip.tokens == ["bring", "coffee", "to", "dr_sybil_smalt"]


def test_a_word_of_english_is_mended_only_where_as_typed_it_says_nothing(parser, goals):
    (nagle,) = parser.read("bring coffee to nagle").mended  # Nagle is an English surname too
    assert nagle.english and nagle.words == ("nagel",) and nagle.confidence == pytest.approx(0.8 * ENGLISH_DOUBT)
    water = parser.read("go to the kitchen for water")
    assert "water" in water.unknown and water.mended == []  # not Walter Ward
    assert goals("go to the kitchen for water") == [Goal("walk", location="kitchen")]
    assert all("p_w" not in str(f.meaning) for f in parser.read("pick up the water bottle for bob").fragments)
    assert goals("go forward to the kitchen") == [Goal("walk", location="kitchen")]  # not "for ward"


def test_a_family_name_after_its_given_name_is_mended_further(goals, parser):
    for said in ("go to Dr. Nancy Negal's office", "go to dr nancy nag office", "go to Dr Nancy Bagels office"):
        assert goals(said) == [Goal("walk", location="o2")], said
    assert goals("go to dr nancy office") == [Goal("walk", location="o2")]
    assert parser.read("bring coffee to sybil nag").unknown == ["nag"]  # Nagel is no family name of Sybil's
    (nagle,) = parser.read("bring coffee to Dr. Nancy Nagle").mended
    assert nagle.words == ("nagel",) and not nagle.english  # after her given name, English or not


def test_a_slip_as_near_two_names_is_two_readings_and_the_agent_asks_which(building, parser, goals):
    assert {g.person for g in goals("bring coffee to barker")} == {"p", "m"}  # parker, marker
    agent = DialogAgent(parser, Grounder(building))
    agent.start()
    reply = agent.hear("bring coffee to barker")
    assert reply.text.startswith("Which do you mean:") and {"p", "m"} <= set(agent.options)


@pytest.mark.parametrize("said, words", [
    ("go to the officeof bob", ["office", "of", "bob"]),
    ("go to drsmalt's office", ["dr_smalt", "'s", "office"]),
    ("go to robertbrowns office", ["robert_brown", "'s", "office"]),
    ("go to the conferenceroom", ["conference_room"]),
    ("bring coffee tobob", ["to", "bob"]),
])
def test_words_run_together_are_split_into_known_words(parser, said, words):
    reading = parser.read(said)
    assert reading.tokens[-len(words):] == words and reading.unknown == [] and reading.parses


def test_words_outside_the_building_stay_unknown(parser, goals):
    for said, unknown in [("bring coffee to zorblax", ["zorblax"]), ("go to the gymnasium", ["gymnasium"]),
                          ("bring coffee to Dr. Heidi Hughes", ["dr", "heidi", "hughes"]),
                          ("go to the cafeteria", ["cafeteria"])]:
        reading = parser.read(said)
        assert reading.unknown == unknown and reading.mended == [], said
    assert goals("go to 3415") == [] and parser.read("go to 3415").unknown == ["3415"]  # another room


@pytest.mark.parametrize("said, unknown", [
    ("to", []), ("bring coffee to tim", ["tim"]), ("bring coffee to tomm", ["tomm"]), ("bring coffee to bbo", ["bbo"]),
    ("talk to bob", ["talk"]), ("go to teh kitchen", ["teh"]), ("go then to bob", ["then"]),
])
def test_short_words_are_not_over_mended(parser, said, unknown):
    reading = parser.read(said)
    assert reading.unknown == unknown
    assert reading.mended == []  # "to" is never tom, "then" never the


@settings(max_examples=150, deadline=None)
@given(st.text(alphabet="abcdefghijklmnopqrstuvwxyz", min_size=1, max_size=12))
def test_a_word_is_mended_only_into_a_word_of_the_building_within_the_edits_its_length_allows(parser, word):
    speller = parser.lexicon.speller
    for way in speller.mend(word):
        assert not speller.knows(word)
        assert all(speller.knows(w) for w in way.words)
        if way.how == MISSPELT:
            (into,) = way.words
            assert 0 < OSA.distance(word, into) <= max_edits(len(word)) and len(word) >= 5
            assert 0 < way.confidence < 1


def test_a_word_of_english_is_never_split_into_names(goals):
    assert goals("go forward") == []  # not "go for ward": Walter Ward's office
