"""What a control node's arguments must be, checked as a tree loads: each argument's type, choices and
bounds; a parallel's selected children and success/failure counts against its children; a guard's
condition. Problems are reported through the loader's resolver, with the position they were written at."""

from __future__ import annotations

from typing import Any

from app.trees.nodes import REQUIRED, ControlNode
from app.trees.spec import KeyRef, NodeSpec
from app.trees.values import Resolver, Unbound, check_value
from world.diagnostics import nearest
from world.yaml_source import Pos, YMap


def control_args(ctrl: ControlNode, body: YMap, bpos: Pos, r: Resolver) -> dict[str, Any]:
    """The control node's arguments as written, checked, with the defaults of those left out."""
    args: dict[str, Any] = {}
    for arg in ctrl.args:
        if arg.name not in body:
            if arg.default is REQUIRED:
                r.problem(bpos, f"'{ctrl.tag}' needs '{arg.name}' ({arg.doc})")
            else:
                args[arg.name] = arg.default
            continue
        pos = body.where(arg.name)
        value = r.resolve(body[arg.name], pos)
        if arg.key:
            if isinstance(value, KeyRef):
                args[arg.name] = value
            else:
                r.problem(pos, f"'{arg.name}' of '{ctrl.tag}' is a blackboard entry: write it as '{{key}}'")
            continue
        if isinstance(value, KeyRef):
            r.problem(pos, f"'{arg.name}' of '{ctrl.tag}' is fixed when the tree loads: use a literal "
                      "or a parameter, not a blackboard key")
            continue
        ok, value = check_value(value, arg.type, f"'{arg.name}' of '{ctrl.tag}'", pos, r, arg.infinite)
        if not ok:
            continue
        if isinstance(value, Unbound):
            args[arg.name] = value
            continue
        if arg.choices and value not in arg.choices:
            r.problem(pos, f"'{arg.name}' must be one of {', '.join(map(str, arg.choices))}")
        elif arg.minimum is not None and value < arg.minimum:
            r.problem(pos, f"'{arg.name}' must be at least {arg.minimum}")
        else:
            args[arg.name] = value
    return args


def check_parallel(spec: NodeSpec, body: YMap, bpos: Pos, r: Resolver) -> None:
    """A parallel's `selected` names its children, and its counts fit how many it has."""
    _check_selected(spec, body, bpos, r)
    if spec.args.get("policy") == "count":
        _check_counts(spec, body, bpos, r)


def _check_counts(spec: NodeSpec, body: YMap, bpos: Pos, r: Resolver) -> None:
    from app.trees.decorators import threshold

    n = len(spec.children)
    for arg in ("success_count", "failure_count"):
        count = spec.args.get(arg)
        if isinstance(count, int) and not 1 <= threshold(count, n) <= n:
            r.problem(body.where(arg) if arg in body else bpos, f"{arg} {count} does not fit a parallel of {n} "
                      f"children (1 to {n}, or -1 for all, -2 for all but one, ...)")


def _check_selected(spec: NodeSpec, body: YMap, bpos: Pos, r: Resolver) -> None:
    selected = spec.args.get("selected", [])
    names = [c.name for c in spec.children]
    for item in selected:
        if item not in names:
            r.problem(body.where("selected"), f"selected child '{item}' is not a child of this parallel"
                      f"{nearest(str(item), names)}")
    if spec.args.get("policy") == "selected" and not selected:
        r.problem(bpos, "policy 'selected' needs 'selected: [child names]'")


def guard_condition(cond: dict[str, Any], pos: Pos, r: Resolver) -> dict[str, Any]:
    from skills.basic import COMPARISONS

    for key in cond:
        if key not in ("input", "op", "value"):
            r.problem(pos, f"condition has no key '{key}' (use input, op, value)")
    if not isinstance(cond.get("input"), KeyRef):
        r.problem(pos, "condition needs 'input:' wired to a blackboard key, like '{battery}'")
    op = cond.get("op", "==")
    if not isinstance(op, str) or op not in COMPARISONS:
        r.problem(pos, f"condition op must be one of {' '.join(COMPARISONS)}")
    if "value" not in cond:
        r.problem(pos, "condition needs 'value:'")
    return {"input": cond.get("input"), "op": op, "value": cond.get("value")}
