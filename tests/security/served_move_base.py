"""The robot side's move_base inputs under fuzz (part of tests/security/fuzz_ros.py's surface): a
simulated robot in the contract's lab served by `bwi sim serve`'s move_base (hal.serve.move_base),
under `<ns>/served`, stepped in lockstep with the surface's ticks (one simulated step each, at the
drivers' /clock), and what an attacker sends it: `move_base_simple/goal` (geometry_msgs/PoseStamped)
and `move_base/make_plan` (nav_msgs/GetPlan) requests, valid, broken in one field, or hostile.

make_plan is answered on the serving step (hal.serve.move_base hands it there), so `call` asks in a
thread of its own and steps until the answer comes. An answer that is a refusal saying why (a bad
request, hal.ros.checks' drop) is fine; an answer that says the planner broke, or none within
START_LIMIT, is a crash.
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any, Callable

from hypothesis import strategies as st

from hal.ros.launch import START_LIMIT
from tests.security.ros_robot import DT, LAB, START

TOPICS = ("move_base_simple/goal", "move_base/make_plan")
BROKE = "move_base could not answer"  # hal.serve.move_base's answer when the planner raised
_f64 = st.floats() | st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 1e6, 0.0, -0.0])
_frame = st.sampled_from(["map", "/map", "", "odom", "base_link", "nowhere", "a b", "\x00", "f" * 300])
_place = st.tuples(st.floats(0.5, 19.5), st.floats(0.5, 11.5))  # inside the lab's floor, walls or not


class ServedMoveBase:
    """A served robot's move_base, its simulation stepped by `step`."""

    def __init__(self, ns: str):
        import rospy
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.srv import GetPlan

        from hal.serve.move_base import MoveBaseServer
        from hal.sim import SimBackend
        from world.loader import load_building

        self.ns = ns
        self.backend = SimBackend(load_building(LAB), [("served", START)], 0, lambda event: None)
        self.move_base = MoveBaseServer(self.backend.robots[0], ns)
        self.goals = rospy.Publisher(f"{ns}/move_base_simple/goal", PoseStamped, queue_size=1000)
        rospy.wait_for_service(f"{ns}/move_base/make_plan", timeout=START_LIMIT)
        self.plan = rospy.ServiceProxy(f"{ns}/move_base/make_plan", GetPlan)

    def step(self) -> None:
        now = self.backend.world.now
        self.move_base.before_step(now)
        self.backend.step(DT)
        self.move_base.after_step(self.backend.world.now)

    def call(self, request: Any, tick: Callable[[], bool]) -> str | None:
        """Ask make_plan, ticking until it answers: what went wrong (None: an answer or a refusal)."""
        import rospy

        answered: list[BaseException | None] = []

        def ask() -> None:
            try:
                self.plan(request)
                answered.append(None)
            except BaseException as exc:  # noqa: BLE001 - the caller judges what the service said
                answered.append(exc)

        asker = threading.Thread(target=ask, daemon=True)
        asker.start()
        limit = time.monotonic() + START_LIMIT
        while not answered and time.monotonic() < limit:
            tick()
            asker.join(0.001)
        if not answered:
            return f"make_plan did not answer within {START_LIMIT:g} s"
        error = answered[0]
        if error is None or (isinstance(error, rospy.ServiceException) and BROKE not in str(error)):
            return None
        return f"make_plan: {type(error).__name__}: {error}"

    def goal_taken(self, x: float, y: float) -> bool:
        """Whether the goal under way is the one at (x, y) (the sentinel simple goal)."""
        goal = self.move_base._goal
        if goal is None:
            return False
        p = goal.handle.get_goal().target_pose.pose.position
        return (p.x, p.y) == (x, y)

    def close(self) -> None:
        self.move_base.close()
        self.goals.unregister()
        self.plan.close()
        self.backend.close()


def _pose(pose: Any, data: st.DataObject, hostile: bool) -> None:
    if hostile:
        p, q = pose.position, pose.orientation
        p.x, p.y, p.z, q.x, q.y, q.z, q.w = (data.draw(_f64) for _ in range(7))
        return
    pose.position.x, pose.position.y = data.draw(_place)
    yaw = data.draw(st.floats(-math.pi, math.pi))
    pose.orientation.z, pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)


def stamped(data: st.DataObject, how: str) -> Any:
    """A PoseStamped: in map, in the lab (`valid`), one field broken, or hostile throughout."""
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.frame_id = data.draw(_frame) if how != "valid" else "map"
    _pose(msg.pose, data, how == "hostile")
    if how == "broken":
        field = data.draw(st.sampled_from(["position.x", "position.y", "orientation.w", "orientation.x"]))
        part, name = field.split(".")
        setattr(getattr(msg.pose, part), name, data.draw(_f64))
    return msg


def simple_goal(data: st.DataObject) -> Any:
    return stamped(data, data.draw(st.sampled_from(["valid", "broken", "hostile"])))


def plan_request(data: st.DataObject) -> Any:
    """A GetPlan request: start from the robot (no frame) or a pose, a goal, a tolerance."""
    from nav_msgs.srv import GetPlanRequest

    request = GetPlanRequest()
    how = data.draw(st.sampled_from(["valid", "broken", "hostile"]))
    request.goal = stamped(data, how)
    if data.draw(st.booleans()):
        request.start = stamped(data, data.draw(st.sampled_from(["valid", how])))
    request.tolerance = data.draw(st.sampled_from([0.0, 0.5]) | st.floats(width=32))  # a float32 on the wire
    return request


def message(drawn: tuple[str, st.DataObject]) -> tuple[str, Any]:
    """What to send on `topic` (move_base_simple/goal or move_base/make_plan)."""
    topic, data = drawn
    return topic, (simple_goal if topic == "move_base_simple/goal" else plan_request)(data)


def sentinel(at: tuple[float, float] = (3.0, 5.5)) -> Any:
    """A valid simple goal in the lab's corridor."""
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.frame_id = "map"
    msg.pose.position.x, msg.pose.position.y = at
    msg.pose.orientation.w = 1.0
    return msg
