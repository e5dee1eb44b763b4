"""Nav2's node library (navigation2's nav2_behavior_tree) on our HAL: its leaves as skills, so its
shipped trees run on our robot in simulation and over ROS. Its control nodes are in app/trees/nav2_controls.py.
How `{goal}` and `{path}` are held here: skills/nav2/paths.py."""

from skills.nav2 import behaviours, conditions, following, goals, planning, selectors  # noqa: F401
