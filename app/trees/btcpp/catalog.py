"""Which BehaviorTree.CPP node is which of ours: the one table the reader and the writer share.

BT.CPP node (ports)                      ours
Sequence                                 sequence (memory: true)
ReactiveSequence                         sequence (memory: false)
SequenceWithMemory                       sequence (memory: true, restart_on_failure: false)
Fallback / ReactiveFallback              selector (memory: true / false)
Parallel (success_count, failure_count)  parallel: policy all (-1, 1), one (1, 1), else count
Inverter, ForceSuccess, ForceFailure     inverter, force_success, force_failure
RetryUntilSuccessful (num_attempts)      retry (times)
Repeat (num_cycles)                      repeat (times)
KeepRunningUntilFailure                  repeat (times: -1)
Timeout (msec), Delay (delay_msec)       timeout, delay (seconds = msec / 1000, on the mission clock)
AlwaysSuccess, AlwaysFailure             succeed, fail
Sleep (msec)                             wait (seconds)
SetBlackboard (value, output_key)        set (value, output)
SubTree (ports, _autoremap)              subtree (params)
_while="key OP value" on any node        guard (condition) around it
Guard, MissionTimeout, MissionDelay      guard, timeout, delay: ours, declared in the TreeNodesModel
                                         (a timeout or delay given by a tree parameter, in seconds)
GoToLocation, Say, ... (or go_to_location) the skill of that tag
RecoveryNode, PipelineSequence, RoundRobin, Nav2's controls: recovery_node, pipeline, round_robin,
RateController, ... (Nav2's, nav2_catalog)   rate_controller, ...; FollowPath, Spin, ...: skills/nav2

Nodes that need BT.CPP's scripting language or have no counterpart here are refused with why.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from app.trees.btcpp import nav2_catalog
from skills.base import Skill

# BT.CPP control IDs -> (our type, the arguments they fix)
COMPOSITES: dict[str, tuple[str, dict[str, object]]] = {
    "Sequence": ("sequence", {"memory": True}),
    "ReactiveSequence": ("sequence", {"memory": False}),
    "SequenceWithMemory": ("sequence", {"memory": True, "restart_on_failure": False}),
    "Fallback": ("selector", {"memory": True}),
    "ReactiveFallback": ("selector", {"memory": False}),
    **nav2_catalog.NAV2_COMPOSITES,
}


@dataclass(frozen=True)
class Port:
    """A port of a BT.CPP node that becomes one of our arguments: ours = theirs / `per` (msec -> seconds)."""

    ours: str
    per: int = 1
    optional: bool = False  # may be left out: our argument's default is then Nav2's


@dataclass(frozen=True)
class Decorator:
    kind: str
    ports: dict[str, Port] = field(default_factory=dict)
    fixed: dict[str, object] = field(default_factory=dict)


DECORATORS: dict[str, Decorator] = {
    "Inverter": Decorator("inverter"),
    "ForceSuccess": Decorator("force_success"),
    "ForceFailure": Decorator("force_failure"),
    "RetryUntilSuccessful": Decorator("retry", {"num_attempts": Port("times")}),
    "Repeat": Decorator("repeat", {"num_cycles": Port("times")}),
    "KeepRunningUntilFailure": Decorator("repeat", fixed={"times": -1}),
    "Timeout": Decorator("timeout", {"msec": Port("seconds", 1000)}),
    "Delay": Decorator("delay", {"delay_msec": Port("seconds", 1000)}),
    "MissionTimeout": Decorator("timeout", {"seconds": Port("seconds")}),
    "MissionDelay": Decorator("delay", {"seconds": Port("seconds")}),
    **nav2_catalog.nav2_decorators(Decorator, Port),
}

# BT.CPP actions that are skills of ours under another name: ID -> (tag, {their port: our port}, {port: per})
ACTIONS: dict[str, tuple[str, dict[str, str], dict[str, int]]] = {
    "AlwaysSuccess": ("succeed", {}, {}),
    "AlwaysFailure": ("fail", {}, {}),
    "Sleep": ("wait", {"msec": "seconds"}, {"msec": 1000}),
    "SetBlackboard": ("set", {"value": "value", "output_key": "output"}, {}),
}

GUARD_ID = "Guard"
GUARD_PORTS = ("input", "op", "value")
PARALLEL_ID = "Parallel"
SUBTREE_ID = "SubTree"
MAIN_SUFFIX = "_main"  # the main tree that runs a tree with parameters on its defaults (see writer)

_SCRIPTS = "it is written in BT.CPP's scripting language, which bwibots does not run"
REFUSED: dict[str, str] = {
    **{name: _SCRIPTS for name in ("Script", "ScriptCondition", "Precondition")},
    **{f"Switch{n}": _SCRIPTS for n in range(2, 7)},
    **{name: "it has no counterpart among our control nodes" for name in (
        "IfThenElse", "WhileDoElse", "TryCatch", "ManualSelector", "ParallelAll", "RunOnce", "LoopInt", "LoopDouble",
        "LoopString", "LoopBool", "UnsetBlackboard", "WasEntryUpdated", "SkipUnlessUpdated", "WaitValueUpdate",
        "ConsumeQueue", "PopFromQueue", "EntryUpdated")},
}
PRECONDITIONS_REFUSED = {
    "_skipIf": "it is checked only before the first tick, which none of our nodes does",
    "_failureIf": "it is checked only before the first tick, which none of our nodes does",
    "_successIf": "it is checked only before the first tick, which none of our nodes does",
    "_onSuccess": "post-conditions are scripts that write the blackboard",
    "_onFailure": "post-conditions are scripts that write the blackboard",
    "_onHalted": "post-conditions are scripts that write the blackboard",
    "_post": "post-conditions are scripts that write the blackboard",
}
IGNORED = ("_description", "_uid", "_fullpath")  # what editors write for themselves


def camel(tag: str) -> str:
    """A skill's BT.CPP ID: go_to_location -> GoToLocation."""
    return "".join(part[:1].upper() + part[1:] for part in tag.split("_"))


def skill_id(tag: str) -> str:
    for bt_id, (ours, _, _) in ACTIONS.items():
        if ours == tag and bt_id.startswith("Always"):
            return bt_id
    return camel(tag)


def skill_by_id(skills: dict[str, type[Skill]]) -> dict[str, type[Skill]]:
    """Skills by every ID a file may use for them: the BT.CPP spelling and our tag."""
    return {**{camel(tag): cls for tag, cls in skills.items()}, **skills}


def known_ids(skills: dict[str, type[Skill]]) -> list[str]:
    return sorted({*COMPOSITES, *DECORATORS, *ACTIONS, GUARD_ID, PARALLEL_ID, SUBTREE_ID, *map(camel, skills)})


CPP_TYPES = {"str": "std::string", "float": "double", "int": "int", "bool": "bool",
             "list[str]": "std::vector<std::string>", "list[float]": "std::vector<double>",
             "list[int]": "std::vector<int>", "list": "std::vector<std::string>"}
FROM_CPP = {"std::string": "str", "string": "str", "double": "float", "float": "float", "int": "int",
            "unsigned": "int", "unsigned int": "int", "long": "int", "int64_t": "int", "uint64_t": "int",
            "int32_t": "int", "uint32_t": "int", "bool": "bool", "std::vector<std::string>": "list",
            "std::vector<double>": "list", "std::vector<int>": "list"}
