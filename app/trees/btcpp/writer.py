"""Write a YAML tree file, with the subtrees it includes, as one BehaviorTree.CPP v4 XML document.

Each tree file becomes a `<BehaviorTree>`; its parameters become the ports of its `<SubTree>` model
(`${p}` written `{p}`), so a caller remaps them as BT.CPP does. BT.CPP applies a model's defaults
only to a tree called through `<SubTree>`, so the first tree, when it has parameters and each has a
value, is run by a main tree of its own, `ID_main`, that calls it with a mission's values or its
defaults (the reader reads the main tree that passes nothing as the tree it calls); a tree that needs
values it was not given is the main tree itself, to be called by others. BT.CPP takes `default=""` in a SubTree
model for no default at all, so a parameter whose default is '' is passed as '' by every call that
leaves it out. The `<TreeNodesModel>` declares every skill used (Action, or Condition for a test that
never runs), with input and output ports, their types and descriptions, and our own decorators (Guard,
MissionTimeout, MissionDelay) when used, so Groot2 shows and checks every node.

A mapping is written `json:{...}`, the way BT.CPP reads JSON (`{...}` would be a blackboard key).
A parameter inside a text ("I am taking the ${item}") is kept as written: BT.CPP has no way to
say it, and our reader substitutes it.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from app.trees.btcpp import catalog, nav2_catalog
from app.trees.nodes import BTCPP_NAMES, CONTROL_NODES, NAME_KEY, SUBTREE_TAG
from app.trees.spec import Param
from app.trees.values import KEY_REF, PARAM_REF, declare_params
from skills.base import Skill, skill_types
from skills.ports import JSON_PREFIX, text_value, type_name
from world.diagnostics import Diagnostics
from world.yaml_source import Pos, YList, YMap, load_yaml

GUARD_MODEL = (("input", "the value to test, a blackboard key"), ("op", "comparison: == != < <= > >="),
               ("value", "what to compare with"))
SECONDS_MODEL = {"MissionTimeout": "FAILURE when the child still runs after `seconds` of mission time",
                 "MissionDelay": "wait `seconds` of mission time, then tick the child"}


CONDITIONS_TAG = "conditions"
LEAF_IDS = {ours: bt_id for bt_id, (ours, _) in catalog.LEAVES.items()}  # script -> Script, ...


def text(value: Any, data_type: Any = object) -> str:
    """A YAML value as BT.CPP attribute text that our reader reads back as the same value."""
    if isinstance(value, str):
        whole = PARAM_REF.fullmatch(value)
        if whole:
            return "{" + whole.group(1) + "}"
        key = KEY_REF.fullmatch(value)
        if key and key.group(1).startswith("/") and "/" not in key.group(1)[1:]:
            return "{@" + key.group(1)[1:] + "}"
        if data_type in (object, dict) and not key and text_value(value) != value:
            return json.dumps(value)
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, list):
        plain = all(isinstance(v, (str, int, float)) and not isinstance(v, bool) and ";" not in str(v) and str(v)
                    for v in value)
        if plain and data_type not in (object,):
            return ";".join(text(v) for v in value)
        return json.dumps(value)
    if value is None:
        return ""
    return JSON_PREFIX + json.dumps(value)


class TreeWriter:
    """Collects the trees (one per file) and the node models of one XML document."""

    def __init__(self) -> None:
        self.skills = skill_types()
        self.diagnostics = Diagnostics()
        self.trees: list[ET.Element] = []
        self.ids: dict[Path, str] = {}
        self.params: dict[Path, dict[str, Param]] = {}  # each file's declared parameters
        self.models: dict[str, ET.Element] = {}

    def problem(self, file: str, pos: Pos, message: str) -> None:
        self.diagnostics.add(file, pos[0], pos[1], message)

    def add_file(self, path: Path) -> str:
        """Write the tree in `path` (once), returning its BehaviorTree ID."""
        path = path.resolve()
        if path in self.ids:
            return self.ids[path]
        data = load_yaml(path)
        file = str(path)
        tree_id = str(data.get("tree") or path.stem)
        taken = set(self.ids.values())
        base, n = tree_id, 2
        while tree_id in taken:
            tree_id, n = f"{base}_{n}", n + 1
        self.ids[path] = tree_id
        element = ET.Element("BehaviorTree", {"ID": tree_id})
        self.trees.append(element)
        params = self.params[path] = declare_params(data.get("params"), file, self.diagnostics)
        model = ET.Element("SubTree", {"ID": tree_id})
        for param in params.values():
            port = ET.SubElement(model, "input_port", {"name": param.name})
            cpp_type = catalog.CPP_TYPES.get(type_name(param.type))
            if param.kind or cpp_type:  # our kinds (person, goal, places, ...) say more than std::string
                port.set("type", param.kind or cpp_type)
            if not param.required:
                port.set("default", text(param.default, param.type))
            if param.doc:
                port.text = param.doc
        if isinstance(data.get("doc"), str) and data["doc"].strip():
            ET.SubElement(model, "description").text = " ".join(data["doc"].split())
        self.models[f"SubTree:{tree_id}"] = model
        root = self.node(data["root"], data.where("root"), path)
        if root is not None:
            element.append(root)
        return tree_id

    def node(self, value: Any, pos: Pos, path: Path) -> ET.Element | None:
        file = str(path)
        (kind,) = value.keys()
        body = value[kind]
        kpos = value.key_pos[kind]
        if kind in CONTROL_NODES and CONTROL_NODES[kind].category == "composite" and isinstance(body, YList):
            body = YMap(children=body)
        body = body if isinstance(body, YMap) else YMap()
        attrs = {NAME_KEY: text(body[NAME_KEY])} if NAME_KEY in body else {}
        if kind == SUBTREE_TAG:
            return self._subtree(body, attrs, path)
        if kind == CONDITIONS_TAG:  # BT.CPP's pre- and post-conditions are attributes of the node they guard
            element = self.node(body.get("child"), kpos, path)
            if element is not None:
                element.attrib.update({BTCPP_NAMES[c]: str(body[c]) for c in BTCPP_NAMES if body.get(c) is not None})
            return element
        if kind in CONTROL_NODES:
            element = self._control(kind, body, attrs, kpos, file)
            if element is None or CONTROL_NODES[kind].category == "leaf":
                return element
            children = body.get("children") if CONTROL_NODES[kind].category == "composite" else [body.get("child")]
            where = body.get("children") if isinstance(body.get("children"), YList) else None
            for i, child in enumerate(children or []):
                built = self.node(child, where.where(i) if where else kpos, path)
                if built is not None:
                    element.append(built)
            return element
        return self._skill(self.skills[kind], body, attrs)

    def _control(self, kind: str, body: YMap, attrs: dict[str, str], pos: Pos, file: str) -> ET.Element | None:
        args = {a.name: body.get(a.name, a.default) for a in CONTROL_NODES[kind].args}
        for name, value in args.items():
            if isinstance(value, str) and PARAM_REF.fullmatch(value) and kind not in ("retry", "repeat", "timeout",
                                                                                     "delay"):
                self.problem(file, body.where(name), f"'{name}' of '{kind}' given by a parameter cannot be written "
                             "for BT.CPP, whose node is chosen by it: write it as a value")
                return None
        if kind == "sequence" and args.get("asynchronous"):
            bt_id = "AsyncSequence"
        elif kind == "sequence":
            bt_id = "ReactiveSequence" if not args["memory"] else (
                "Sequence" if args["restart_on_failure"] else "SequenceWithMemory")
        elif kind == "selector" and args.get("asynchronous"):
            bt_id = "AsyncFallback"
        elif kind == "selector":
            bt_id = "Fallback" if args["memory"] else "ReactiveFallback"
        elif kind in ("if_then_else", "while_do_else", "try_catch"):
            bt_id = next(i for i, (ours, _) in catalog.COMPOSITES.items() if ours == kind)
            defaults = {a.name: a.default for a in CONTROL_NODES[kind].args}
            attrs |= {port: text(args[ours]) for port, ours in catalog.COMPOSITE_PORTS.get(bt_id, {}).items()
                      if args[ours] != defaults[ours]}
        elif kind in LEAF_IDS:  # Script, ScriptCondition, UnsetBlackboard: their one port
            bt_id = LEAF_IDS[kind]
            attrs[catalog.LEAVES[bt_id][1]] = text(args[catalog.LEAVES[bt_id][1]])
        elif kind == "switch":
            cases = list(args["cases"] or [])
            bt_id = f"Switch{len(cases)}"
            attrs |= {"variable": text(args["variable"]), **{f"case_{i}": text(c) for i, c in enumerate(cases, 1)}}
        elif kind == "parallel_all":
            bt_id = catalog.PARALLEL_ALL_ID
            attrs["max_failures"] = text(args["max_failures"])
        elif kind == "loop":
            queue = args["queue"]
            item = type(queue[0]) if isinstance(queue, list) and queue else str
            bt_id = next((i for i, t in catalog.LOOPS.items() if t is item), "LoopString")
            attrs |= {"queue": text(queue, list), "value": text(args["value"]),
                      "if_empty": str(args["if_empty"]).upper()}
        elif kind == "parallel":
            if args["policy"] == "selected" or (not args["synchronise"] and args["policy"] == "all"):
                self.problem(file, pos, "a parallel with policy 'selected' or synchronise: false has no BT.CPP "
                             "counterpart (BT.CPP's Parallel counts successes and does not re-tick finished children)")
                return None
            bt_id = catalog.PARALLEL_ID
            counts = {"all": (-1, 1), "one": (1, 1)}.get(args["policy"], (args["success_count"], args["failure_count"]))
            attrs |= {"success_count": text(counts[0]), "failure_count": text(counts[1])}
        elif kind == "guard":
            bt_id = catalog.GUARD_ID
            cond = args["condition"] if isinstance(args["condition"], dict) else {}
            attrs |= {"input": text(cond.get("input")), "op": text(cond.get("op", "==")),
                      "value": text(cond.get("value"), object)}
            self._model("Decorator", catalog.GUARD_ID, [("input_port", n, None, d, None) for n, d in GUARD_MODEL])
        elif kind in ("timeout", "delay"):
            seconds = args["seconds"]
            literal = isinstance(seconds, (int, float)) and float(seconds * 1000).is_integer()
            if literal:
                bt_id, port = ("Timeout", "msec") if kind == "timeout" else ("Delay", "delay_msec")
                attrs[port] = str(int(seconds * 1000))
            else:
                bt_id = "MissionTimeout" if kind == "timeout" else "MissionDelay"
                attrs["seconds"] = text(seconds)
                self._model("Decorator", bt_id, [("input_port", "seconds", "double", SECONDS_MODEL[bt_id], None)])
        elif kind in nav2_catalog.BY_KIND:  # Nav2's composites, with their ports
            bt_id = nav2_catalog.BY_KIND[kind]
            attrs |= {port: text(args[ours]) for port, ours in catalog.COMPOSITE_PORTS.get(bt_id, {}).items()}
        else:
            bt_id = next(i for i, d in catalog.DECORATORS.items() if d.kind == kind and not d.fixed)
            for port, spec in catalog.DECORATORS[bt_id].ports.items():
                value = args[spec.ours]
                if value is None:  # a blackboard entry Nav2's GoalUpdater is not given
                    continue
                attrs[port] = str(value).upper() if spec.raw == "status" else (
                    str(value) if spec.raw == "script" else text(value))
        return ET.Element(bt_id, attrs)

    def _skill(self, cls: type[Skill], body: YMap, attrs: dict[str, str]) -> ET.Element:
        inputs, outputs = cls.input_ports(), cls.output_ports()
        for port, value in body.items():
            if port != NAME_KEY:
                info = inputs.get(port) or outputs.get(port)
                attrs[port] = text(value, info.data_type if info is not None else object)
        bt_id = catalog.skill_id(cls.TAG)
        if bt_id not in catalog.ACTIONS:
            self._model("Condition" if cls.CONDITION else "Action", bt_id, skill_ports(cls), cls.summary())
        return ET.Element(bt_id, attrs)

    def _subtree(self, body: YMap, attrs: dict[str, str], path: Path) -> ET.Element:
        target = (path.parent / str(body["file"])).resolve()
        tree_id = self.add_file(target)
        inner = self.params[target]
        for name, value in (body.get("params") or {}).items():
            attrs[name] = text(value, inner[name].type if name in inner else object)
        return _call(tree_id, inner, attrs)

    def _model(self, category: str, bt_id: str, ports: list[Model], doc: str = "") -> None:
        if f"{category}:{bt_id}" in self.models:
            return
        model = ET.Element(category, {"ID": bt_id})
        for direction, name, cpp_type, description, default in ports:
            port = ET.SubElement(model, direction, {"name": name})
            if cpp_type:
                port.set("type", cpp_type)
            if default is not None:
                port.set("default", default)
            if description:
                port.text = description
        if doc:
            ET.SubElement(model, "description").text = doc
        self.models[f"{category}:{bt_id}"] = model

    def document(self, values: dict[str, Any] | None = None) -> str:
        """The XML; `values` are given to the first tree's parameters by the main tree that runs it."""
        self.diagnostics.raise_if_any()
        main = self.trees[0].get("ID", "")
        trees = list(self.trees)
        params = next(iter(self.params.values()))
        if params and all(not p.required or p.name in (values or {}) for p in params.values()):
            wrapper = ET.Element("BehaviorTree", {"ID": main + catalog.MAIN_SUFFIX})
            given = {k: text(v, params[k].type if k in params else object) for k, v in (values or {}).items()}
            wrapper.append(_call(main, params, given))
            main = wrapper.get("ID", "")
            trees.insert(0, wrapper)
        root = ET.Element("root", {"BTCPP_format": "4", "main_tree_to_execute": main})
        root.extend(trees)
        return self._serialise(root)

    def _serialise(self, root: ET.Element) -> str:
        models = ET.SubElement(root, "TreeNodesModel")
        models.extend(self.models[k] for k in sorted(self.models))
        ET.indent(root, space="  ")
        return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _call(tree_id: str, params: dict[str, Param], attrs: dict[str, str]) -> ET.Element:
    """A `<SubTree>` calling `tree_id`: '' passed for each parameter whose default is '' and not given."""
    empty = {name: "" for name, p in params.items()
             if not p.required and text(p.default, p.type) == "" and name not in attrs}
    return ET.Element(catalog.SUBTREE_ID, {"ID": tree_id, **attrs, **empty})


Model = tuple[str, str, "str | None", str, "str | None"]  # direction, name, C++ type, description, default


def skill_ports(cls: type[Skill]) -> list[Model]:
    """Each port of a skill as its model declares it."""
    out: list[Model] = []
    for direction, table in (("input_port", cls.input_ports()), ("output_port", cls.output_ports())):
        for name, info in table.items():
            default = text(info.default_value, info.data_type) if direction == "input_port" and info.has_default \
                and info.default_value is not None else None
            out.append((direction, name, catalog.CPP_TYPES.get(type_name(info.data_type)), info.description or "",
                        default))
    return out


def tree_to_xml(path: str | Path, values: dict[str, Any] | None = None) -> str:
    """The tree file `path` (checked first: raise LoadError) as a BT.CPP v4 XML document, its
    parameters given `values` (a mission's `params`) where BT.CPP runs it."""
    from app.trees.loader import load_tree

    load_tree(path, values, placeholders=True)
    writer = TreeWriter()
    writer.add_file(Path(path))
    return writer.document(values)


def skills_model() -> str:
    """Every skill's model, for Groot2's palette (`bwi skills --groot FILE.xml`)."""
    writer = TreeWriter()
    for tag, cls in writer.skills.items():
        bt_id = catalog.skill_id(tag)
        if bt_id not in catalog.ACTIONS:
            writer._model("Condition" if cls.CONDITION else "Action", bt_id, skill_ports(cls), cls.summary())
    writer._model("Decorator", catalog.GUARD_ID, [("input_port", n, None, d, None) for n, d in GUARD_MODEL])
    for bt_id, doc in SECONDS_MODEL.items():
        writer._model("Decorator", bt_id, [("input_port", "seconds", "double", doc, None)])
    return writer._serialise(ET.Element("root", {"BTCPP_format": "4"}))
