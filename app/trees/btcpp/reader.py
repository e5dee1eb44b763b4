"""Read a BehaviorTree.CPP v4 XML file into the tree data the YAML loader checks.

One `<BehaviorTree>` becomes what a YAML tree file holds (`tree`, `doc`, `params`, `root`), with
every position pointing into the XML, so the loader's checks (ports, types, parameters, names)
and error messages are the same for both. What only XML has is settled here:

- IDs: BT.CPP's nodes through `catalog`, skills by their BT.CPP ID (GoToLocation) or our tag;
- blackboards: a subtree's ports are its parameters. They are the ports its `<TreeNodesModel>`
  declares (with type, default and description), and every port a `<SubTree>` remaps or
  `_autoremap` links. A port no caller remaps and the model does not declare stays the subtree's
  own key, as in BT.CPP; one declared without a default must be remapped;
- attribute text is a `TextLiteral` that the loader reads as the port's type.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from app.trees.btcpp import catalog
from app.trees.btcpp.reader_nodes import convert_node
from app.trees.btcpp.xml_source import Element, Pos, load_xml
from app.trees.source import display_path, ymap
from app.trees.values import KINDS, PARAM_TYPES
from skills.base import skill_types
from skills.ports import TextLiteral, coerce_literal
from world.diagnostics import Diagnostics, LoadError, nearest
from world.yaml_source import YMap

WHOLE_KEY = re.compile(r"\{(@?)([A-Za-z_][A-Za-z0-9_]*)\}")
ANY_KEY = re.compile(r"\{@?([A-Za-z_][A-Za-z0-9_]*)\}")
SUBTREE_RESERVED = ("ID", "name", "_autoremap")


class XmlTrees:
    """The `<BehaviorTree>`s of one XML file and of the files it includes, by ID."""

    def __init__(self, path: Path, referenced_from: tuple[str, Pos] | None = None):
        self.path = path.resolve()
        self.diagnostics = Diagnostics()
        self.trees: dict[str, tuple[Element, str]] = {}  # ID -> (element, file it is in)
        self.models: dict[str, Element] = {}  # SubTree ID -> its <SubTree> in <TreeNodesModel>
        self.skills = skill_types()
        self.by_id = catalog.skill_by_id(self.skills)
        root = self._read(self.path, referenced_from, set())
        self.main = self._main(root) if root is not None else None
        self._params: dict[str, dict[str, Any]] | None = None

    def problem(self, file: str, pos: Pos, message: str) -> None:
        self.diagnostics.add(file, pos[0], pos[1], message)

    # -- files -------------------------------------------------------------------------

    def _read(self, path: Path, where: tuple[str, Pos] | None, seen: set[Path]) -> Element | None:
        seen.add(path)
        file = display_path(path)
        try:
            root = load_xml(path, where)
        except LoadError as error:
            self.diagnostics.items.extend(error.diagnostics)
            return None
        if root.tag != "root":
            self.problem(file, root.pos, f"a BT.CPP file has <root BTCPP_format=\"4\"> at the top, not <{root.tag}>")
            return None
        if root.attrs.get("BTCPP_format") != "4":
            self.problem(file, root.where("BTCPP_format"), "only BT.CPP v4 files are read: the root needs "
                         f"BTCPP_format=\"4\" (found {root.attrs.get('BTCPP_format', 'none')!r})")
        for child in root.children:
            if child.tag == "BehaviorTree":
                tree_id = child.attrs.get("ID", "")
                if not tree_id:
                    self.problem(file, child.pos, "<BehaviorTree> needs an ID")
                elif tree_id in self.trees:
                    self.problem(file, child.where("ID"), f"two trees have the ID '{tree_id}' "
                                 f"(the other in {self.trees[tree_id][1]})")
                else:
                    self.trees[tree_id] = (child, file)
            elif child.tag == "TreeNodesModel":
                for model in child.children:
                    if model.tag == "SubTree" and model.attrs.get("ID"):
                        self.models[model.attrs["ID"]] = model
            elif child.tag == "include":
                self._include(child, path, file, seen)
            else:
                self.problem(file, child.pos, f"unknown element <{child.tag}> in <root>"
                             f"{nearest(child.tag, ('BehaviorTree', 'TreeNodesModel', 'include'))}")
        return root

    def _include(self, element: Element, path: Path, file: str, seen: set[Path]) -> None:
        if "ros_pkg" in element.attrs:
            self.problem(file, element.where("ros_pkg"), "include by ROS package is not supported: give path= "
                         "relative to this file")
            return
        target = element.attrs.get("path", "")
        if not target:
            self.problem(file, element.pos, "<include> needs path=\"FILE.xml\"")
            return
        resolved = (path.parent / target).resolve()
        if resolved not in seen:
            self._read(resolved, (file, element.where("path")), seen)

    def _main(self, root: Element) -> str | None:
        file = display_path(self.path)
        main = root.attrs.get("main_tree_to_execute")
        if main is not None:
            if main not in self.trees:
                self.problem(file, root.where("main_tree_to_execute"), f"main_tree_to_execute names no tree: "
                             f"'{main}'{nearest(main, self.trees)}")
                return None
            return main
        own = [c.attrs["ID"] for c in root.children if c.tag == "BehaviorTree" and c.attrs.get("ID")]
        if len(own) == 1:
            return own[0]
        if own:
            self.problem(file, root.pos, f"the file has {len(own)} trees ({', '.join(own)}): say which one runs "
                         "with main_tree_to_execute=\"ID\"")
        else:
            self.problem(file, root.pos, "the file has no <BehaviorTree>")
        return None

    # -- parameters ----------------------------------------------------------------------

    def params(self, tree_id: str) -> dict[str, Any]:
        """The tree's parameters: name -> its declaration in the model (an Element), or None when
        only remapped (a parameter of any type whose default is the subtree's own key)."""
        if self._params is None:
            remapped: dict[str, set[str]] = {tid: set() for tid in self.trees}
            for element, _ in self.trees.values():
                for node in _walk(element):
                    called = self._subtree_id(node)
                    if called not in remapped:
                        continue
                    remapped[called] |= {a for a in node.attrs if a not in SUBTREE_RESERVED and not a.startswith("_")}
                    if _flag(node.attrs.get("_autoremap", "false")):
                        remapped[called] |= _keys_used(self.trees[called][0])
            self._params = {}
            for tid in self.trees:
                declared = {p.attrs["name"]: p for p in getattr(self.models.get(tid), "children", [])
                            if p.tag.endswith("_port") and p.attrs.get("name")}
                self._params[tid] = {**{name: None for name in sorted(remapped[tid])}, **declared}
        return self._params[tree_id]

    def _subtree_id(self, node: Element) -> str | None:
        return node.attrs.get("ID") if node.tag == catalog.SUBTREE_ID else None

    def _param_data(self, tree_id: str, file: str, pos: Pos) -> YMap:
        entries = []
        for name, model in self.params(tree_id).items():
            if model is None:
                entries.append((name, ymap(pos, [("type", "any", pos), ("default", "{" + name + "}", pos)]), pos))
                continue
            where = model.pos
            written = model.attrs.get("type", "")
            type_word = written if written in (*PARAM_TYPES, *KINDS) else catalog.FROM_CPP.get(written, "any")
            doc = model.text.strip() or model.attrs.get("description", "")
            spec = [("type", type_word, where), ("doc", doc, where)]
            default = model.attrs.get("default")
            if default is not None and WHOLE_KEY.fullmatch(default.strip()):  # a caller's key (reader_nodes)
                spec.append(("default", "{" + name + "}", model.where("default")))  # called from no SubTree: its own
            elif default is not None:
                spec.append(("default", TextLiteral(default), model.where("default")))
            entries.append((name, ymap(where, spec), where))
        return ymap(pos, entries)

    # -- trees -------------------------------------------------------------------------

    def tree_data(self, tree_id: str | None, where: tuple[str, Pos] | None = None) -> tuple[YMap, str]:
        """What the YAML loader reads for tree `tree_id` (the main tree when None), and its file.
        Raise LoadError with every problem found."""
        self.diagnostics.raise_if_any()  # the file's own: nothing in it can be read
        self.diagnostics = Diagnostics()  # this tree's, apart from those of the trees asked for before
        tree_id = tree_id or self.main
        if tree_id not in self.trees:
            at_file, at = where or (str(self.path), (1, 1))
            self.problem(at_file, at, f"{self.path.name} has no tree '{tree_id}'{nearest(str(tree_id), self.trees)}")
            self.diagnostics.raise_if_any()
        assert tree_id is not None
        element, file = self.trees[tree_id]
        params = self.params(tree_id)
        nodes = [c for c in element.children]
        root = None
        if len(nodes) != 1:
            self.problem(file, element.pos, f"<BehaviorTree ID=\"{tree_id}\"> holds one root node, found {len(nodes)}")
        else:
            root = self.node(nodes[0], file, params)
        self.diagnostics.raise_if_any()
        entries = [("tree", tree_id, element.where("ID")), ("params", self._param_data(tree_id, file, element.pos),
                                                            element.pos), ("root", root, nodes[0].pos)]
        described = [d for d in getattr(self.models.get(tree_id), "children", []) if d.tag == "description"]
        if described:
            entries.append(("doc", described[0].text.strip(), described[0].pos))
        return ymap(element.pos, entries), file

    def value(self, text: str, params: dict[str, Any]) -> Any:
        """An attribute's text: `{port}` of this tree -> its parameter, `{@key}` -> the top blackboard's
        key, `{key}` -> a key of this tree's own, anything else a literal."""
        whole = WHOLE_KEY.fullmatch(text.strip())
        if whole and whole.group(1):
            return "{/" + whole.group(2) + "}"
        if whole and whole.group(2) in params:
            return "${" + whole.group(2) + "}"
        return TextLiteral(text)

    def node(self, el: Element, file: str, params: dict[str, Any]) -> YMap | None:
        return convert_node(self, el, file, params)


def _walk(element: Element):
    for child in element.children:
        yield child
        yield from _walk(child)


def _keys_used(element: Element) -> set[str]:
    keys = set()
    for node in _walk(element):
        for attr, text in node.attrs.items():
            if attr not in ("ID", "name"):
                keys |= {m.group(1) for m in ANY_KEY.finditer(text) if not m.group(0).startswith("{@")}
    return keys


def _flag(text: str) -> bool:
    ok, value = coerce_literal(TextLiteral(text), bool)
    return bool(ok and value)
