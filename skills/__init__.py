"""Skills: the py_trees behaviours that trees are made of. Importing this registers them all."""

from skills import (  # noqa: F401
    activity,
    asking,
    basic,
    elevators,
    errands,
    guiding,
    ispy,
    language,
    learning,
    manipulation,
    motion,
    nav2,
    navigation,
    patrol,
    people,
    planning,
    shopping,
)
from skills.base import Skill, skill_types
from skills.context import Context

__all__ = ["Skill", "skill_types", "Context"]
