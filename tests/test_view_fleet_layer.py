"""The data a fleet's page gets of the coordinator (app.view.fleet_layer): the coordinator's own
retained reservation table and guidance, made by a real Coordinator from robots' messages, read back
through the contract, and placed on the default building's map; and the page's feed sending it once
per change."""

import json

from app.fleet import contract as c
from app.fleet.board import Board
from app.fleet.coordinator import Coordinator
from app.run.trace import TraceRecorder
from app.view.fleet_layer import FleetLayer, resource_places
from app.view.live import LiveFeed, Watched
from world.loader import load_building


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def said(coordinator, kind: str, name: str | None = None, **fields) -> list:
    """What the coordinator answers `name`'s message (a fleet topic's without a name)."""
    return coordinator.heard(c.read(c.topic(kind, name), c.write(kind, **({"robot": name} if name else {}),
                                                                  **fields)))


def retained(outs: list, kind: str) -> dict:
    """The last `kind` message among the coordinator's answers, read back as a subscriber gets it."""
    (out,) = [o for o in outs if o.topic == c.topic(kind)][-1:]
    assert out.retain
    return c.read(out.topic, out.payload).body


def test_the_page_gets_each_reservation_and_visitor_placed_on_the_map(tmp_path):
    building = load_building("default")
    clock = Clock()
    coordinator = Coordinator(Board(tmp_path / "board.sqlite"), clock, building=building)
    for name, room in (("r1", "l1_101"), ("r2", "l1_110")):
        x, y = building.locations[room].centre
        said(coordinator, "connection", name, state="online")
        said(coordinator, "state", name, time=0.0, busy=False,
             pose={"x": x, "y": y, "theta": 0.0, "floor": "1"})
    clock.t = 10.0
    said(coordinator, "reserve", "r1", op="ask", resource="elev_east", start=2.0, end=30.0)
    outs = said(coordinator, "reserve", "r2", op="ask", resource="elev_east", start=0.0, end=10.0)
    table = retained(outs, "reservations")
    outs = said(coordinator, "reserve", "r2", op="ask", resource="d1_103_lab", start=0.0, end=5.0)
    table = retained(outs, "reservations")
    outs = said(coordinator, "submit", mission="guide", task="ask1", params={"to": "l1_lab", "visitor": "ann"})
    guidance = retained(outs, "guidance")

    layer = FleetLayer(building)
    layer.heard("reservations", table)
    layer.heard("guidance", guidance)
    page = json.loads(json.dumps(layer.message()))  # what goes over the websocket
    assert page["type"] == "fleet" and page["reservations_time"] == 10.0
    lift = [(r["robot"], r["starts_in"], r["ends_in"]) for r in page["reservations"] if r["resource"] == "elev_east"]
    assert lift == [("r1", 2.0, 30.0), ("r2", 30.0, 40.0)]  # r2 waits its turn after r1
    elevator = next(r for r in page["reservations"] if r["resource"] == "elev_east")
    assert elevator["kind"] == "elevator" and elevator["places"] == [
        {"floor": "1", "at": [round(v, 2) for v in building.locations["l1_elev_east"].centre]},
        {"floor": "2", "at": [round(v, 2) for v in building.locations["l2_elev_east"].centre]}]
    door = next(r for r in page["reservations"] if r["resource"] == "d1_103_lab")
    assert door["kind"] == "door" and door["robot"] == "r2"
    assert door["places"] == [{"floor": "1", "at": [round(v, 2) for v in building.doors["d1_103_lab"].centre]}]

    (ann,) = page["visitors"]
    assert (ann["visitor"], ann["status"], ann["goal"], ann["at"]) == ("ann", "guided", "l1_lab", "l1_elev_east")
    assert ann["place"]["floor"] == "1" and ann["goal_place"]["at"] == [
        round(v, 2) for v in building.locations["l1_lab"].centre]
    assert [p["at"] for p in ann["way_places"]] == [
        [round(v, 2) for v in building.locations[name].centre] for name in ann["way"]]
    helpers = ann["stands"] or [ann["escort"]]
    assert helpers and all(r in ("r1", "r2") for r in [s["robot"] for s in ann["stands"]] + [ann["escort"]] if r)
    for stand in ann["stands"]:
        assert stand["place"]["at"] == [round(v, 2) for v in building.locations[stand["at"]].centre]


def test_names_the_building_lacks_are_listed_without_a_place_and_other_kinds_refused():
    building = load_building("default")
    assert resource_places(building, "no_such_lane") == ("unknown", [])
    assert resource_places(building, "l1_cor")[0] == "corridor"
    layer = FleetLayer(building)
    try:
        layer.heard("tasks", {})
    except ValueError as exc:
        assert "not tasks" in str(exc)
    else:
        raise AssertionError("a board message was taken for the page")


def test_the_feed_sends_the_fleet_message_once_per_change():
    building = load_building("default")
    recorder = TraceRecorder([], keep=False, storage={})
    recorder.header([], mission="fleet", seed=0, rate=10.0, hal="sim", building=building.name, robots=["r1"],
                    doors_from="world", robot_trees=True)
    feed = LiveFeed(Watched(recorder, building, [], None, lambda: 0, lambda: ("stopped", "")))
    seen: dict = {}
    assert not [m for m in feed.since(seen) if '"fleet"' in m]
    body = {"v": 1, "time": 3.0, "reservations": [{"resource": "elev_east", "robot": "r1", "start": 4.0,
                                                   "end": 9.0}]}
    feed.fleet_heard("reservations", body)
    sent = [json.loads(m) for m in feed.since(seen) if m.startswith('{"type":"fleet"')]
    assert [(r["robot"], r["starts_in"]) for r in sent[0]["reservations"]] == [("r1", 1.0)]
    assert sent[0]["visitors"] == [] and not [m for m in feed.since(seen) if '"fleet"' in m]  # once
    feed.fleet_heard("reservations", {**body, "reservations": []})
    again = [json.loads(m) for m in feed.since(seen) if m.startswith('{"type":"fleet"')]
    assert again[0]["reservations"] == []
