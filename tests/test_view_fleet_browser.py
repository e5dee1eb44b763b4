"""The fleet's page in a real browser (Playwright + Debian's Chromium, as tests/test_view_browser.py):
`bwi fleet sim --view` beside a real broker and `bwi fleet serve --guide-in default`. A robot off the
page's world reserves the elevator and a door over the contract, a visitor asks the way to the lab:
the page lists the coordinator's reservation table and the visitor (where they are, their goal, the
robots standing for them) and draws both on the map, from the retained topics it watches."""

import pytest

from app.fleet import contract as c
from app.fleet.agent import Agent
from app.fleet.broker import start_broker
from app.fleet.launch import start as start_fleet
from app.fleet.link import Link
from app.fleet.passage import Passage
from tests.test_view_browser import WAIT_MS, Bwi, browser, screenshot, watched  # noqa: F401 - the fixture

pytestmark = pytest.mark.needs("mosquitto")


def test_the_fleet_page_shows_the_reservations_and_the_visitor_being_guided(browser, repo, tmp_path):  # noqa: F811
    broker = start_broker(tmp_path / "fleet", ["r1", "r2", "r3"])
    credentials = str(broker.folder / "credentials.json")
    users = broker.credentials()["users"]
    coordinator = start_fleet("serve", "--credentials", credentials, "--guide-in", "default")
    bwi = Bwi(repo, "fleet", "sim", "--robots", "r1,r2", "--view", "--port", "0", "--pace", "10",
              "--credentials", credentials)
    links = []
    try:
        page, errors = watched(browser, bwi.url())
        # r3 lives in no world of the page's: it asks for its turns as every robot does (app.fleet.passage),
        # once it has heard r1 and r2 say where they are (so the coordinator has, before r3's asks)
        hears = Agent.listens("r3") + [c.topic("state", "r1"), c.topic("state", "r2")]
        r3 = Link(broker.address, "r3", users["r3"], hears, Agent.will("r3")).connect()
        links.append(r3)
        heard = set()
        while heard != {"r1", "r2"}:
            message = r3.take(WAIT_MS / 1000)
            assert message is not None, "the page's robots never said where they are"
            heard |= {message.robot} if message.kind == "state" else set()
        r3.publish(c.topic("connection", "r3"), c.write("connection", robot="r3", state="online"), retain=True)
        turns = Passage("r3", r3.publish, lambda: 0.0)
        turns.ask("elev_east", 0.0, 40.0, task="r3_errand")
        turns.ask("d1_103_lab", 50.0, 60.0)
        page.wait_for_function("() => window.bwiView.fleet && window.bwiView.fleet.reservations.length === 2",
                               timeout=WAIT_MS)
        submitter = Link(broker.address, "submit", users["submit"]).connect()
        links.append(submitter)
        submitter.publish(c.topic("submit"), c.write("submit", mission="guide", task="ask1",
                                                     params={"to": "l1_lab", "visitor": "ann", "escort": False}))
        page.wait_for_function("""() => {
            const fleet = window.bwiView.fleet;
            return fleet && fleet.reservations.length === 2 && fleet.visitors.length === 1
                && fleet.visitors[0].stands.length > 0;
        }""", timeout=WAIT_MS)
        rows = page.eval_on_selector_all("#reservations tbody tr", "rows => rows.map(r => r.innerText)")
        assert len(rows) == 2 and rows[0].startswith("elev_east (elevator)\tr3\tnow") and "r3_errand" in rows[0]
        assert rows[1].startswith("d1_103_lab (door)\tr3\tin ")
        (visitor,) = page.eval_on_selector_all("#visitors li", "items => items.map(i => i.textContent)")
        stands = page.evaluate("window.bwiView.fleet.visitors[0].stands")
        assert visitor.startswith("ann (guided) at l1_elev_east, to l1_lab: ")
        assert all(f"{s['robot']} at {s['at']} (shows {s['toward']})" in visitor for s in stands)
        assert {s["robot"] for s in stands} <= {"r1", "r2"}
        # drawn on floor 1's map: the elevator's cab and the door, the visitor at the entrance
        page.wait_for_function("() => window.bwiView.map.drawn.visitors.ann !== undefined", timeout=WAIT_MS)
        drawn = page.evaluate("window.bwiView.map.drawn")
        assert drawn["floor"] == "1"
        assert drawn["reservations"]["elev_east"]["robots"] == ["r3"]
        assert drawn["reservations"]["d1_103_lab"]["robots"] == ["r3"]
        assert drawn["visitors"]["ann"] != drawn["reservations"]["d1_103_lab"]["at"]
        assert not page.is_hidden("#fleet") and not errors
        screenshot(page, tmp_path, "view-fleet-guidance.png")
    finally:
        for link in links:
            link.close(linger=1.0)
        bwi.stop()
        coordinator.stop()
        broker.stop()
