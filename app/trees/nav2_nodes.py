"""Nav2's control nodes in the tree language (their py_trees side: app/trees/nav2_controls.py), with
Nav2's ports and defaults (nav2_behavior_tree/nav2_tree_nodes.xml) as their arguments. app/trees/nodes.py
takes them into CONTROL_NODES, giving its own ControlNode and Arg (so neither module imports the other)."""

from __future__ import annotations

from typing import Any

NAV2_CONTROLS = ("recovery_node", "pipeline", "round_robin", "rate_controller", "distance_controller",
                 "speed_controller", "goal_updated_controller", "goal_updater", "path_longer_on_approach")


def nav2_control_nodes(ControlNode: Any, Arg: Any, REQUIRED: Any) -> dict[str, Any]:  # noqa: N803 (theirs)
    frames = (Arg("global_frame", str, "", "(Nav2's tf frame: the floor's map here)"),
              Arg("robot_base_frame", str, "", "(Nav2's tf frame)"))
    nodes = (
        ControlNode("recovery_node", "composite",
                    "Nav2's RecoveryNode: tick the first child; when it fails, the second (a recovery), then the "
                    "first again, up to number_of_retries times. Two children.",
                    (Arg("number_of_retries", int, 1, "recoveries allowed", minimum=0),)),
        ControlNode("pipeline", "composite",
                    "Nav2's PipelineSequence: each tick, tick the children from the first up to the furthest "
                    "RUNNING so far; SUCCESS when the last succeeds, FAILURE when any fails."),
        ControlNode("round_robin", "composite",
                    "Nav2's RoundRobin: one child per run, in turn, starting after the one that last succeeded.",
                    (Arg("wrap_around", bool, False, "go on from the first after the last"),)),
        ControlNode("rate_controller", "decorator",
                    "Nav2's RateController: tick the child at most hz times a second of mission time.",
                    (Arg("hz", float, 10.0, "ticks of the child a second", minimum=0.0),)),
        ControlNode("distance_controller", "decorator",
                    "Nav2's DistanceController: tick the child each time the robot has travelled `distance` m.",
                    (Arg("distance", float, 1.0, "metres between ticks of the child", minimum=0.0), *frames)),
        ControlNode("speed_controller", "decorator",
                    "Nav2's SpeedController: tick the child at a rate that follows the robot's speed.",
                    (Arg("min_rate", float, 0.1, "ticks a second at min_speed", minimum=0.0),
                     Arg("max_rate", float, 1.0, "ticks a second at max_speed", minimum=0.0),
                     Arg("min_speed", float, 0.0, "m/s"), Arg("max_speed", float, 0.5, "m/s"))),
        ControlNode("goal_updated_controller", "decorator",
                    "Nav2's GoalUpdatedController: tick the child when the blackboard's goal changed (or it runs)."),
        ControlNode("goal_updater", "decorator",
                    "Nav2's GoalUpdater: write output_goal (from input_goal: no goal topic here), tick the child.",
                    tuple(Arg(f"{way}_{what}", object, None, f"the {what}, a blackboard entry", output=True)
                          for way in ("input", "output") for what in ("goal", "goals"))),
        ControlNode("path_longer_on_approach", "decorator",
                    "Nav2's PathLongerOnApproach: tick the child when, near the goal, a new path is much longer.",
                    (Arg("path", object, REQUIRED, "the path, a blackboard entry", output=True),
                     Arg("prox_len", float, 3.0, "metres of path left that count as near the goal", minimum=0.0),
                     Arg("length_factor", float, 2.0, "how many times longer counts as much longer",
                         minimum=0.0))),
    )
    return {node.tag: node for node in nodes}
