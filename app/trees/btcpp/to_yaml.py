"""Write the trees of a BT.CPP XML file as YAML tree files, one per `<BehaviorTree>` the main tree uses.

The reader's tree data is already in the YAML shape; what is left is to give each attribute's text
the type its port or argument has (so `distance: 2.5`, not `'2.5'`) and to point each subtree at
the YAML file its tree becomes (`ID.yaml`, beside the main one).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from app.trees.btcpp.reader import XmlTrees
from app.trees.nodes import CONTROL_NODES, SUBTREE_TAG
from app.trees.values import KEY_REF, KINDS, PARAM_REF, PARAM_TYPES
from skills.base import skill_types
from skills.ports import TextLiteral, coerce_literal


def _typed(value: Any, data_type: Any) -> Any:
    if isinstance(value, str) and (KEY_REF.fullmatch(value) or PARAM_REF.fullmatch(value)):
        return str(value)  # a key or a parameter, whatever the port's type
    if isinstance(value, TextLiteral):
        ok, converted = coerce_literal(value, data_type)
        return converted if ok else str(value)
    if isinstance(value, dict):
        return {str(k): _typed(v, object) for k, v in value.items()}
    if isinstance(value, list):
        return [_typed(v, object) for v in value]
    return value


def _param_type(word: str) -> Any:
    if word in PARAM_TYPES:
        return PARAM_TYPES[word]
    return list if word == "places" else str if word in KINDS else object


class _Exporter:
    def __init__(self, doc: XmlTrees):
        self.doc = doc
        self.skills = skill_types()
        self.wanted: list[str] = []
        self.data: dict[str, dict[str, Any]] = {}  # each tree's data, read once

    def tree_data(self, tree_id: str) -> dict[str, Any]:
        if tree_id not in self.data:
            self.data[tree_id] = self.doc.tree_data(tree_id)[0]
        return self.data[tree_id]

    def tree(self, tree_id: str) -> dict[str, Any]:
        data = self.tree_data(tree_id)
        out: dict[str, Any] = {"tree": tree_id}
        if data.get("doc"):
            out["doc"] = data["doc"]
        params = {}
        for name, spec in data["params"].items():
            entry = {"type": spec["type"]}
            if "default" in spec:
                entry["default"] = _typed(spec["default"], _param_type(spec["type"]))
            if spec.get("doc"):
                entry["doc"] = spec["doc"]
            params[name] = entry
        if params:
            out["params"] = params
        out["root"] = self.node(data["root"])
        return out

    def node(self, value: dict[str, Any]) -> dict[str, Any]:
        (kind,) = value.keys()
        body = value[kind]
        if kind == SUBTREE_TAG:
            called = str(body["file"]).partition("#")[2]
            if called not in self.wanted:
                self.wanted.append(called)
            types = {n: _param_type(s["type"]) for n, s in self.tree_data(called)["params"].items()}
            out: dict[str, Any] = {k: str(v) for k, v in body.items() if k == "name"}
            out["file"] = f"{called}.yaml"
            if body.get("params"):
                out["params"] = {k: _typed(v, types.get(k, object)) for k, v in body["params"].items()}
            return {kind: out}
        if kind in CONTROL_NODES:
            types = {a.name: a.type for a in CONTROL_NODES[kind].args}
            out = {}
            for key, item in body.items():
                if key == "children":
                    out[key] = [self.node(child) for child in item]
                elif key == "child":
                    out[key] = self.node(item)
                else:
                    out[key] = _typed(item, types.get(key, object))
            return {kind: out}
        cls = self.skills[kind]
        ports = {**cls.input_ports(), **cls.output_ports()}
        return {kind: {k: _typed(v, ports[k].data_type if k in ports else object) for k, v in body.items()}}


def xml_to_yaml(path: str | Path) -> dict[str, str]:
    """The main tree of the XML file and every tree it uses, as YAML text by file name
    (`ID.yaml`, the main tree first). The file is checked first: raise LoadError."""
    from app.trees.loader import load_tree

    load_tree(path, placeholders=True)
    doc = XmlTrees(Path(path))
    assert doc.main is not None
    exporter = _Exporter(doc)
    exporter.wanted.append(doc.main)
    files: dict[str, str] = {}
    for tree_id in exporter.wanted:  # grows as subtrees are met
        text = yaml.safe_dump(exporter.tree(tree_id), sort_keys=False, allow_unicode=True, width=110)
        files[f"{tree_id}.yaml"] = text
    return files
