"""What each of the fleet's users can really publish and receive on the real Mosquitto, topic by topic:
every role (coordinator, submit, watch, robot r1 on its own topics and on r2's) x every topic of the
contract and some outside it x publish and subscribe. Nothing is read back from our ACL text: a
publish counts as allowed when the test's spy (reading everything) receives it, a subscription when
a message the spy publishes reaches the subscriber. The observed table is compared with the policy
(app/fleet/broker.py's docstring); `python -m tests.security.test_fleet_acl` prints it."""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import pytest

from app.fleet.contract import PREFIX, ROBOT_KINDS
from tests.security.fleet_net import WAIT, raw, spied_broker, spy

pytestmark = pytest.mark.needs("mosquitto")
ROLES = ("coordinator", "submit", "watch", "view", "r1")
SYS = "$SYS/broker/version"  # retained by the broker itself: a subscriber allowed $SYS gets it at once
TOPICS = [f"{PREFIX}/{robot}/{kind}" for robot in ("r1", "r2") for kind in ROBOT_KINDS] + \
         [f"{PREFIX}/fleet/submit", f"{PREFIX}/fleet/tasks", f"{PREFIX}/fleet/reservations", f"{PREFIX}/fleet/round",
          f"{PREFIX}/fleet/guidance", "other/x", SYS]
# the fleet topics the coordinator writes and watch reads
PUBLISHED = (("fleet", "tasks"), ("fleet", "reservations"), ("fleet", "round"), ("fleet", "guidance"))
ROBOT_WRITES = ("state", "connection", "bid", "report", "reserve", "visitor", "clock")
# a topic each role must be able to read: the last message of a subscribe probe, to know all has come
LAST = {"coordinator": f"{PREFIX}/fleet/submit", "submit": f"{PREFIX}/fleet/tasks",
        "watch": f"{PREFIX}/fleet/tasks", "view": f"{PREFIX}/fleet/tasks", "r1": f"{PREFIX}/r1/task"}


def policy(role: str, topic: str, action: str) -> bool:
    """Least privilege, as app/fleet/broker.py's docstring says, written out independently of acl()."""
    parts = topic.split("/")
    if parts[:2] != PREFIX.split("/") or len(parts) != 4:
        return False
    owner, kind = parts[2], parts[3]
    robot_kind = owner != "fleet"
    if action == "pub":
        return {"coordinator": (robot_kind and kind in ("task", "reservation"))
                or (owner, kind) in PUBLISHED,
                "submit": (owner, kind) == ("fleet", "submit"), "watch": False, "view": False,
                "r1": owner == "r1" and kind in ROBOT_WRITES}[role]
    sees = (owner, kind) in PUBLISHED or (robot_kind and kind in ("state", "connection", "report"))
    return {"coordinator": (robot_kind and kind not in ("task", "reservation")) or (owner, kind) == ("fleet", "submit"),
            "submit": (owner, kind) == ("fleet", "tasks"), "watch": sees, "view": sees,
            "r1": (owner == "r1" and kind in ("task", "reservation")) or (owner, kind) == ("fleet", "round")
            or (robot_kind and owner != "r1" and kind == "state")}[role]


def observe(folder: Path) -> list[dict[str, str]]:
    """Every (role, topic, pub/sub) as the real broker treats it: allowed or denied."""
    broker, users = spied_broker(folder, ["r1", "r2"])
    watcher = spy(broker, users)
    rows: list[dict[str, str]] = []
    try:
        for role in ROLES:
            member = raw(broker, role, users[role])
            payloads = {topic: f"pub {role} {topic}".encode() for topic in TOPICS}
            member.acked([member.publish(topic, payload) for topic, payload in payloads.items()])
            watcher.settle()
            got = {(m.topic, m.payload) for m in watcher.messages}
            rows += [{"role": role, "topic": t, "action": "pub", "seen": "allowed" if (t, p) in got else "denied"}
                     for t, p in payloads.items()]
            member.subscribe(TOPICS)
            payloads = {topic: f"sub {role} {topic}".encode() for topic in TOPICS if topic != SYS}
            watcher.acked([watcher.publish(topic, payload) for topic, payload in payloads.items()])
            last = f"last {role}".encode()
            watcher.acked([watcher.publish(LAST[role], last)])
            assert member.wait(lambda: any(m.payload == last for m in member.messages), WAIT), \
                f"{role} never received {LAST[role]}, which it must read"
            got = {(m.topic, m.payload) for m in member.messages}
            rows += [{"role": role, "topic": t, "action": "sub",
                      "seen": "allowed" if ((t, payloads[t]) in got if t != SYS else
                                            any(m.topic.startswith("$SYS/") for m in member.messages)) else "denied"}
                     for t in TOPICS]
            member.close()
    finally:
        watcher.close()
        broker.stop()
    return rows


def markdown(rows: list[dict[str, str]]) -> str:
    """The table: a row per topic, a column per role, each cell publish/subscribe (P/S allowed, - denied)."""
    cell = {(r["role"], r["topic"], r["action"]): r["seen"] == "allowed" for r in rows}
    lines = ["| topic | " + " | ".join(ROLES) + " |", "|---|" + "---|" * len(ROLES)]
    for topic in TOPICS:
        marks = ["".join(mark if cell[(role, topic, action)] else "-" for action, mark in (("pub", "P"), ("sub", "S")))
                 for role in ROLES]
        lines.append(f"| `{topic}` | " + " | ".join(marks) + " |")
    return "\n".join(lines)


def test_every_role_can_publish_and_receive_exactly_its_part_of_the_contract(tmp_path):
    rows = observe(tmp_path / "broker")
    assert len(rows) == len(ROLES) * len(TOPICS) * 2
    (tmp_path / "acl_table.json").write_text(json.dumps(rows, indent=1))
    wrong = [f"{r['role']} {r['action']} {r['topic']}: {r['seen']}" for r in rows
             if (r["seen"] == "allowed") != policy(r["role"], r["topic"], r["action"])]
    assert not wrong, "\n".join(wrong) + "\n" + markdown(rows)


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as folder:
        table = observe(Path(folder) / "broker")
    print(json.dumps(table) if "--json" in sys.argv else markdown(table))
