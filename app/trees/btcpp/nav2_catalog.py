"""Nav2's node IDs (navigation2's nav2_behavior_tree) in the reader's tables: its controls as our
Nav2 control nodes (app/trees/nav2_nodes.py) with their ports as arguments. Nav2's leaves are skills
(skills/nav2) under the tag whose BT.CPP spelling is their ID (follow_path: FollowPath), but for
`Wait`, which our own `wait` skill spells so too: a Wait given `seconds` is ours, any other Nav2's.
catalog.py takes the decorators in, giving its own Decorator and Port (neither module imports the other)."""

from __future__ import annotations

from typing import Any

# ID -> (our kind, the arguments they fix)
NAV2_COMPOSITES: dict[str, tuple[str, dict[str, object]]] = {
    "RecoveryNode": ("recovery_node", {}),
    "PipelineSequence": ("pipeline", {}),
    "RoundRobin": ("round_robin", {}),
}
BY_KIND = {kind: node_id for node_id, (kind, _) in NAV2_COMPOSITES.items()}  # for the writer
COMPOSITE_PORTS: dict[str, dict[str, str]] = {  # ID -> {port: our argument}, each optional (Nav2's default)
    "RecoveryNode": {"number_of_retries": "number_of_retries"},
    "RoundRobin": {"wrap_around": "wrap_around"},
}
CHILDREN = {"RecoveryNode": 2}  # composites that take exactly this many children


def nav2_decorators(Decorator: Any, Port: Any) -> dict[str, Any]:  # noqa: N803 (the classes themselves)
    def optional(*ports: str) -> dict[str, Any]:
        return {p: Port(p, optional=True) for p in ports}

    return {
        "RateController": Decorator("rate_controller", optional("hz")),
        "DistanceController": Decorator("distance_controller", optional("distance", "global_frame",
                                                                        "robot_base_frame")),
        "SpeedController": Decorator("speed_controller", optional("min_rate", "max_rate", "min_speed", "max_speed")),
        "GoalUpdatedController": Decorator("goal_updated_controller"),
        "GoalUpdater": Decorator("goal_updater", optional("input_goal", "input_goals", "output_goal", "output_goals")),
        "PathLongerOnApproach": Decorator("path_longer_on_approach", {"path": Port("path"),
                                                                      **optional("prox_len", "length_factor")}),
    }


def nav2_id(node_id: str, attrs: dict[str, str]) -> str:
    """The ID to read a node as: Nav2's Wait is our nav2_wait (ours is written with `seconds`)."""
    return "nav2_wait" if node_id == "Wait" and "seconds" not in attrs else node_id
