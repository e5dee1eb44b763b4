"""Skills: the py_trees behaviours that trees are made of. Importing this registers them all."""

from skills import asking, basic, elevators, errands, learning, motion, navigation, patrol, people, planning, shopping  # noqa: F401
from skills.base import Skill, skill_types
from skills.context import Context

__all__ = ["Skill", "skill_types", "Context"]
