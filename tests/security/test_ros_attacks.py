"""Attacks on the ROS topics, against a real rosmaster: someone on the graph publishes malformed and
hostile messages on what a robot subscribes to. The mission side (the ROS backend ticking, with a
question in flight) and the served robot (`bwi sim serve`) each keep going: every bad message is
logged with its topic and the reason and dropped, and a good one afterwards is still taken."""

import dataclasses
import json
import logging
import math

import pytest

from tests.ros_support import process_master, ros_or_skip, serve, stop, wait_until

ros_or_skip()

from tests.security.ros_robot import BEAMS, LAB, Robot  # noqa: E402

CHECKS = "hal.ros.checks"  # the logger bad messages are reported on


@pytest.fixture(scope="class")
def robot():
    made = Robot()
    yield made
    made.close()


def drops(caplog, topic):
    """The reasons logged for messages dropped on `topic`."""
    return [r.args[1] for r in caplog.records if r.name == CHECKS and r.args and r.args[0] == topic]


BAD_ANSWERS = {
    "id_not_an_int": lambda n: {"v": 1, "id": "x", "status": "done", "result": [["no", 0.9]]},
    "id_1e999": lambda n: {"v": 1, "id": "1e999", "status": "done", "result": [["no", 0.9]]},
    "id_overflowing_to_inf": lambda n: '{"v": 1, "id": 1e999, "status": "done", "result": [["no", 0.9]]}',
    "score_NaN_as_text": lambda n: {"v": 1, "id": n, "status": "done", "result": [["no", "NaN"]]},
    "score_NaN_literal": lambda n: '{"v": 1, "id": %d, "status": "done", "result": [["no", NaN]]}' % n,
    "feedback_not_a_dict": lambda n: {"v": 1, "id": n, "status": "done", "result": [["no", 0.9]], "feedback": "x"},
    "ten_MB_text": lambda n: {"v": 1, "id": n, "status": "done", "result": [["n" * 10_000_000, 0.9]]},
    "wrong_version": lambda n: {"v": 2, "id": n, "status": "done", "result": [["no", 0.9]]},
    "not_json": lambda n: "{'v': 1, 'id': %d" % n,
    "result_not_a_list": lambda n: {"v": 1, "id": n, "status": "done", "result": 7},
    "screen_text_for_voice": lambda n: {"v": 1, "id": n, "status": "done", "result": "no"},
}


class TestMissionSide:
    """The ROS backend ticking against its drivers (tests/security/ros_robot.py), a question in flight."""

    @pytest.mark.parametrize("kind", BAD_ANSWERS)
    def test_a_malformed_answer_is_dropped_and_the_good_one_after_it_taken(self, robot, caplog, kind):
        from std_msgs.msg import String

        caplog.set_level(logging.WARNING, CHECKS)
        asked, number = robot.ask()
        bad = BAD_ANSWERS[kind](number)
        robot.answers.publish(String(bad if isinstance(bad, str) else json.dumps(bad)))
        robot.answers.publish(String(robot.answer(number, "yes")))  # after it, on the same connection
        robot.tick_until(lambda: not asked.pending, "the good answer to be taken")  # a tick that raises fails here
        assert asked.status == "done" and [h.text for h in asked.result] == ["yes"]
        (reason,) = drops(caplog, f"{robot.ns}/dialog/answer")
        assert reason

    def test_nan_odometry_is_dropped_and_the_pose_stays_what_the_driver_said(self, robot, caplog):
        from nav_msgs.msg import Odometry

        caplog.set_level(logging.WARNING, CHECKS)
        topic, latest = f"{robot.ns}/odom", robot.robot.base.odom
        for field in ("x", "y", "heading"):
            bad = Odometry()
            bad.header.frame_id = f"odom_{field}"  # which message the robot has (a driver's may come late)
            bad.pose.pose.orientation.w = 0.0 if field == "heading" else 1.0  # a quaternion of length 0: no heading
            if field != "heading":
                setattr(bad.pose.pose.position, field, math.nan)
            dropped = len(drops(caplog, topic))
            robot.odom.publish(bad)  # one at a time: a subscriber of the newest message keeps one of a burst
            marker = bad.header.frame_id
            wait_until(lambda: len(drops(caplog, topic)) > dropped or latest.message.header.frame_id == marker,
                       why="the odometry")
            pose = robot.robot.base.odometry().pose  # before the drivers' next message
            assert (pose.x, pose.y, pose.theta) == (9.0, 5.5, pytest.approx(math.pi))
            robot.tick()
        assert [r.split()[0] for r in drops(caplog, topic)] == ["pose.pose.position.x", "pose.pose.position.y",
                                                                "pose.pose.orientation"]

    def test_a_scan_whose_ranges_do_not_match_its_angles_is_dropped(self, robot, caplog):
        from sensor_msgs.msg import LaserScan

        caplog.set_level(logging.WARNING, CHECKS)
        topic = f"{robot.ns}/scan"
        bad = LaserScan()
        bad.header.frame_id = "short_laser"
        bad.angle_min, bad.angle_max, bad.angle_increment = -math.pi, math.pi, math.pi / 180
        bad.range_min, bad.range_max, bad.ranges = 0.05, 10.0, [1.0] * 10  # 361 angles, 10 ranges
        robot.scan.publish(bad)
        wait_until(lambda: drops(caplog, topic) or robot.robot.lidar.topic.message.header.frame_id == "short_laser",
                   why="the scan to come in")
        assert len(robot.robot.lidar.scan().ranges) == BEAMS  # before the drivers' next scan
        robot.tick()
        (reason,) = drops(caplog, topic)
        assert "10 ranges for about 361 angles" in reason

    def test_an_arm_result_that_is_not_of_the_protocol_is_dropped(self, robot, caplog):
        from std_msgs.msg import String

        caplog.set_level(logging.WARNING, CHECKS)
        look = robot.robot.arm.look()
        wait_until(lambda: robot.commands, why="the arm command to be heard")
        number = robot.commands[-1]["id"]
        robot.results.publish(String(json.dumps({"v": 1, "id": number, "status": "done", "forces": "x"})))
        robot.results.publish(String(json.dumps({"v": 1, "id": number, "status": "done", "forces": [0.0] * 6,
                                                 "joints": [0.1], "features": {"look/color": [1.0, 2.0]}})))
        robot.tick_until(lambda: not look.pending, "the good result to be taken")
        assert look.status == "done" and list(look.result.joints) == [0.1]
        (reason,) = drops(caplog, f"{robot.ns}/arm/result")
        assert reason.startswith("forces")

    def test_a_map_whose_data_is_shorter_than_width_times_height_is_refused_by_name(self):
        from hal.ros import messages as m
        from world.loader import load_building

        msg = m.grid_msg(load_building(LAB).floors["1"].grid, "map", 0.0, 0.0)
        msg.data = msg.data[:-1]
        with pytest.raises(m.BadMessage, match=f"cells of data for a map of {msg.info.width} x {msg.info.height}"):
            m.grid_of(msg)


def served_log(home):
    """What `bwi sim serve` logged (rospy sends a node's Python logging to ROS_HOME/log/<node>_<pid>...)."""
    return "".join(p.read_text(errors="replace") for p in (home / "log").glob("bwi_sim*.log"))


class TestServedSide:
    """`bwi sim serve` (one robot at the root namespace) with garbage on every topic it takes in."""

    def test_the_served_robot_survives_garbage_on_its_input_topics(self, tmp_path):
        import actionlib
        import rospy
        from geometry_msgs.msg import PoseWithCovarianceStamped, Twist
        from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
        from std_msgs.msg import String

        from hal.ros.config import RosConfig
        from hal.ros.node import node, wait_connected

        home = tmp_path  # the served robot's own ROS_HOME: its log is read below
        master = process_master()
        node(RosConfig())
        logging_home = dataclasses.replace(master, env={**master.env, "ROS_HOME": str(home)})
        server = serve(logging_home, "--building", str(LAB), "--robot", "srv@9.0,5.5,3.14159,1", "--seed", "3",
                       "--rate", "4")
        answers: list[dict] = []
        heard = rospy.Subscriber("/dialog/answer", String, lambda m: answers.append(json.loads(m.data)))
        publishers = {t: rospy.Publisher(t, kind, queue_size=100) for t, kind in (
            ("/dialog/ask", String), ("/dialog/say", String), ("/arm/command", String), ("/cmd_vel", Twist),
            ("/initialpose", PoseWithCovarianceStamped))}
        try:
            for publisher in publishers.values():
                assert wait_connected(publisher, 30)
            garbage = {
                "/dialog/ask": ['{"v": 1, "id": "x", "channel": "voice", "timeout": 5}', "not json",
                                json.dumps({"v": 1, "id": 3, "channel": "voice", "timeout": "NaN"}),
                                json.dumps({"v": 1, "id": 4, "channel": "voice", "question": {"txt": 1}})],
                "/dialog/say": [json.dumps({"v": 1, "text": ["a list"]}), json.dumps({"v": 9, "text": "hi"})],
                "/arm/command": [json.dumps({"v": 1, "id": "7", "action": "look"})],
            }
            for topic, bodies in garbage.items():
                for body in bodies:
                    publishers[topic].publish(String(body))
            fast = Twist()
            fast.linear.x = math.nan
            publishers["/cmd_vel"].publish(fast)
            lost = PoseWithCovarianceStamped()
            lost.header.frame_id = "map"
            lost.pose.pose.position.x, lost.pose.pose.orientation.w = math.inf, 1.0
            publishers["/initialpose"].publish(lost)
            client = actionlib.SimpleActionClient("/move_base", MoveBaseAction)
            assert client.wait_for_server(rospy.Duration(30))
            goal = MoveBaseGoal()
            goal.target_pose.header.frame_id = "map"
            goal.target_pose.pose.position.x = math.nan
            goal.target_pose.pose.orientation.w = 1.0
            client.send_goal(goal)
            # a good question after the garbage, on the same connection: answered, so the world stepped on
            publishers["/dialog/ask"].publish(String(json.dumps({"v": 1, "id": 99, "channel": "listen",
                                                                 "timeout": 0.5})))
            wait_until(lambda: any(a["id"] == 99 for a in answers) or server.poll() is not None,
                       why="the served robot to answer after the garbage")
            assert server.poll() is None, served_log(home)
            wait_until(lambda: client.get_state() not in (0, 1), why="the goal to be refused")  # PENDING, ACTIVE
            assert client.get_state() == 5 and "target_pose.pose.position.x is nan" in client.get_goal_status_text()
            expected = {"/dialog/ask": 4, "/dialog/say": 2, "/arm/command": 1, "/cmd_vel": 1, "/initialpose": 1,
                        "/move_base/goal": 1}
            wait_until(lambda: all(served_log(home).count(f"dropped a message on {t}: ") >= n
                                   for t, n in expected.items()), why="every drop in the served robot's log")
        finally:
            heard.unregister()
            for publisher in publishers.values():
                publisher.unregister()
            stop(server)
            rospy.delete_param("/use_sim_time")  # the served robot set it; the next robot in this process says its own
