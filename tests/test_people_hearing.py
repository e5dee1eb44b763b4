"""What simulated people hear and know, and what the robot hears them say.

Sound follows the building (same room, or through an open door; a knock through a closed one);
people know where their office neighbours and colleagues usually are, and see who is in the
room with them; the robot's recognizer sometimes mishears, with scores from a spread.
"""

from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from hal.interfaces import Pose2D, Question
from hal.sim import SimBackend, SimConfig
from hal.sim.hearing import audible_from, hears, hears_knock, recognize, vocabulary
from hal.sim.people import PeopleConfig, Responder, SimPerson, acquaintances
from world.loader import load_building

CORRIDOR_BY_101 = Pose2D(3.5, 8.0, 0.0, "1")  # in l1_cor, 1 m from alice's door (d1_101 at y = 9)


@pytest.fixture(scope="module")
def building():
    return load_building("default")


def test_a_voice_carries_through_an_open_door_not_a_closed_one_nor_a_wall(building):
    open_doors = {name: True for name in building.doors}
    shut = dict(open_doors, d1_101=False)
    alice_desk = (3.5, 11.5)  # in l1_101, 3.5 m from the robot
    assert hears(building, open_doors, CORRIDOR_BY_101, "1", *alice_desk, within=4.0)
    assert not hears(building, shut, CORRIDOR_BY_101, "1", *alice_desk, within=4.0)
    assert not hears(building, open_doors, CORRIDOR_BY_101, "1", *alice_desk, within=3.0)  # out of range
    # Next door, 1.5 m away through the wall between l1_101 and l1_102: not heard.
    in_102 = Pose2D(8.0, 12.0, 0.0, "1")
    assert not hears(building, open_doors, in_102, "1", 6.5, 12.0, within=4.0)
    assert hears(building, open_doors, in_102, "1", 9.0, 13.0, within=4.0)  # same room
    assert not hears(building, open_doors, CORRIDOR_BY_101, "2", 3.5, 8.5, within=4.0)  # another floor
    assert audible_from(building, shut, "l1_cor") >= {"l1_cor", "l1_102", "l1_kitchen"}
    assert "l1_101" not in audible_from(building, shut, "l1_cor")


def test_a_knock_is_heard_on_either_side_of_the_door_within_reach(building):
    assert hears_knock(building, "d1_101", "1", 3.5, 11.5, reach=4.0)  # inside, 2.5 m off
    assert not hears_knock(building, "d1_101", "1", 3.5, 14.5, reach=4.0)  # the back of the office
    assert not hears_knock(building, "d1_101", "1", 8.0, 10.0, reach=4.0)  # next door, through the wall
    assert not hears_knock(building, "d1_101", "2", 3.5, 11.5, reach=4.0)


def test_people_know_their_office_neighbours_and_colleagues_not_everyone(building):
    known = acquaintances(building, PeopleConfig())
    assert known["alice"] == {"bob"} and known["bob"] == {"alice"}  # offices 9 m apart on floor 1
    assert known["carol"] == {"dan"} and known["eve"] == set()  # eve's lab is 21.5 m from carol's office
    more = acquaintances(building, PeopleConfig(colleagues={"eve": ["alice"]}))
    assert "alice" in more["eve"] and "eve" in more["alice"]


def test_what_a_person_says_is_where_someone_usually_is_or_where_they_see_them(building):
    responder = Responder(building, PeopleConfig(error_rate=0.0), np.random.default_rng(0))
    ask = Question("Where is bob?", "where_is", "bob")
    truth = {"alice": "l1_101", "bob": "l1_112", "eve": "l2_lab"}
    alice, eve = (SimPerson(building.people[n], building, 0) for n in ("alice", "eve"))
    assert responder.answer(alice, ask, truth) == "l1_110"  # bob's office: stale, he is in l1_112 today
    assert responder.answer(eve, ask, truth) == "I don't know"
    assert responder.answer(alice, ask, dict(truth, bob="l1_101")) == "l1_101"  # he is in the room with her


def test_wrong_answers_name_another_room_of_the_same_floor(building):
    responder = Responder(building, PeopleConfig(error_rate=0.5), np.random.default_rng(1))
    alice = SimPerson(building.people["alice"], building, 0)
    said = Counter(responder.answer(alice, Question("?", "where_is", "bob"), {"alice": "l1_101"}) for _ in range(400))
    assert 150 < said["l1_110"] < 250  # half right
    assert all(building.locations[room].floor == "1" and building.locations[room].is_room for room in said)


def test_the_recognizer_mishears_at_its_rate_with_lower_scores(building):
    rng = np.random.default_rng(2)
    rooms = vocabulary(building, Question("?", "where_is", "bob"), "l1_110")
    assert "l1_110" in rooms and "l2_201" not in rooms and "l1_cor" not in rooms
    heard = [recognize("l1_110", rooms, 0.1, rng) for _ in range(4000)]
    wrong = [h for h in heard if h[0].text != "l1_110"]
    assert 300 < len(wrong) < 500  # 10 %
    assert all(h[1].text == "l1_110" for h in wrong)  # the right words second
    right_scores = [h[0].score for h in heard if h[0].text == "l1_110"]
    assert 0.78 < np.mean(right_scores) < 0.86 and 0.35 < np.mean([h[0].score for h in wrong]) < 0.65
    assert all(0 < h[0].score < 1 and sum(x.score for x in h) <= 1.0 + 1e-9 for h in heard)
    yes_no = vocabulary(building, Question("Are you bob?", "identity", "bob"), "yes")
    assert yes_no == ["yes", "no"]
    misheard = sum(recognize("yes", yes_no, 0.1, rng)[0].text == "no" for _ in range(4000))
    assert 40 < misheard < 130  # a fifth of the rate: 2 %
    assert vocabulary(building, Question("Anything else?", "free"), "nothing") == []


def test_in_the_simulation_a_spoken_answer_arrives_through_the_recognizer():
    events = []
    config = SimConfig(people=PeopleConfig(error_rate=0.0, misheard=0.0))
    b = SimBackend(load_building("default"), [("r", Pose2D(3.0, 11.0, 0.0, "1"))], 0, events.append, config)
    request = b.robots[0].voice.ask(Question("Where is bob?", "where_is", "bob"), 10.0)
    for _ in range(30):
        b.step(0.1)
    best = request.result[0]
    assert best.text == "l1_110" and 0.3 < best.score < 1.0
    (speech,) = [e for e in events if e["kind"] == "speech"]
    assert speech["heard"] == "l1_110" and speech["recognized"][0] == ["l1_110", best.score]
    b.close()


def test_nobody_behind_a_closed_door_answers():
    events = []
    config = SimConfig(doors={"d1_101": False}, people=PeopleConfig(error_rate=0.0, misheard=0.0))
    b = SimBackend(load_building("default"), [("r", CORRIDOR_BY_101)], 0, events.append, config)
    robot = b.robots[0]
    asked = robot.screen.ask(Question("Where is bob?", "where_is", "bob", to="alice"), 5.0)
    knock = robot.screen.ask(Question("Could you open d1_101?", "open_door", "d1_101"), 5.0)
    for _ in range(80):
        b.step(0.1)
    assert asked.status == "failed" and knock.result == "yes"
    assert b.world.door_open["d1_101"]  # alice heard the knock, walked over and opened it
    b.close()


def test_colleagues_and_the_recognizer_are_set_in_the_mission_and_checked(write):
    from app.run.mission import load_mission
    from world.diagnostics import LoadError

    head = f"tree: {Path(__file__).parents[1] / 'trees' / 'deliver.yaml'}\nparams: {{person: alice, item: tea}}\n"
    good = write("good.yaml", head + "world: {colleagues: {eve: [alice]}, misheard: 0.2}\n")
    assert load_mission(good).world == {"colleagues": {"eve": ["alice"]}, "misheard": 0.2}
    bad = write("bad.yaml", head + "world:\n  colleagues: {eve: [alise]}\n  misheard: 2\n")
    with pytest.raises(LoadError) as error:
        load_mission(bad)
    text = str(error.value)
    assert "bad.yaml:4:" in text and "no person 'alise'" in text and "alice" in text
    assert "bad.yaml:5:" in text and "world.misheard is a probability" in text
