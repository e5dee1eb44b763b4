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
import sys
import unicodedata
from pathlib import Path
from typing import Any

from app.trees.btcpp import catalog
from app.trees.btcpp.reader_nodes import convert_node
from app.trees.btcpp.verify import CONTROL, DECORATOR, LEAF, verify
from app.trees.btcpp.xml_source import Element, Pos, load_xml
from app.trees.nodes import NAME_KEY
from app.trees.source import display_path, ymap
from app.trees.values import KINDS, PARAM_TYPES
from skills.base import skill_types
from skills.ports import TextLiteral, coerce_literal
from world.diagnostics import Diagnostic, Diagnostics, LoadError, nearest
from world.yaml_source import YMap

WHOLE_KEY = re.compile(r"\{(@?)([A-Za-z_][A-Za-z0-9_]*)\}")
ANY_KEY = re.compile(r"\{@?([A-Za-z_][A-Za-z0-9_]*)\}")
SUBTREE_RESERVED = ("ID", "name", "_autoremap")
_SAID: set[Diagnostic] = set()  # the warnings printed so far


class XmlTrees:
    """The `<BehaviorTree>`s of one XML file and of the files it includes, by ID."""

    def __init__(self, path: Path, referenced_from: tuple[str, Pos] | None = None):
        self.path = path.resolve()
        self.diagnostics = Diagnostics()
        self.trees: dict[str, tuple[Element, str]] = {}  # ID -> (element, file it is in)
        self.models: dict[str, Element] = {}  # SubTree ID -> its <SubTree> in <TreeNodesModel>
        self.node_models: dict[str, Element] = {}  # Action, Condition, ... ID -> its model
        self.order: list[str] = []  # the tree IDs as read
        self.warnings: list[Diagnostic] = []
        self._unnamed = 0  # trees without an ID so far: BehaviorTree_0, _1, ...
        self.skills = skill_types()
        self.by_id = catalog.skill_by_id(self.skills)
        root = self._read(self.path, referenced_from, set())
        self.root = root  # the file's <root>, None when it could not be read
        self.wrapper: str | None = None  # the main tree that only runs the tree read as main (see _unwrapped)
        self.main = self._unwrapped(self._main(root)) if root is not None else None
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
        known, declared = self._registered(root)
        verify(root, file, known, declared, self.problem)
        if root.tag != "root":
            return None
        written = root.attrs.get("BTCPP_format")
        if written is None:  # BT.CPP reads it, with this warning
            self.warn(file, root.pos, "the first tag of the XML (<root>) should have BTCPP_format=\"4\": read as "
                      "BT.CPP 4 reads it")
        elif written != "4":  # BT.CPP 4 reads any format as its own; convert_v3_to_v4.py converts version 3
            self.warn(file, root.where("BTCPP_format"), f"BTCPP_format=\"{written}\": read as version 4, as BT.CPP 4 "
                      "reads it (BT.CPP's convert_v3_to_v4.py converts a version 3 file)")
        for child in root.children:  # as BT.CPP: the files included first, then the models, then the trees
            if child.tag == "include":
                self._include(child, path, file, seen)
        for model in (m for c in root.children if c.tag == "TreeNodesModel" for m in c.children):
            if model.tag == "SubTree" and model.attrs.get("ID"):
                self.models[model.attrs["ID"]] = model
            elif model.attrs.get("ID"):
                self.node_models[model.attrs["ID"]] = model
        for child in (c for c in root.children if c.tag == "BehaviorTree"):
            tree_id = child.attrs.get("ID", "")
            if not tree_id:  # allowed alone in its file (verify); BT.CPP names it so
                tree_id = f"BehaviorTree_{self._unnamed}"
                self._unnamed += 1
            if tree_id in self.trees:  # BT.CPP keeps the last one read under that ID
                self.warn(file, child.where("ID"), f"a second tree with the ID '{tree_id}' (the other in "
                          f"{self.trees[tree_id][1]}): this one is used, as in BT.CPP")
                self.order.remove(tree_id)
            _path_names(child)
            self.trees[tree_id] = (child, file)
            self.order.append(tree_id)
        return root

    def _registered(self, root: Element) -> tuple[dict[str, str], set[str]]:
        """The nodes known besides BT.CPP's own, for its check: our skills and decorators, and what the file's
        models declare (the nodes an application would register); and the IDs of the latter."""
        known = {**{bt_id: LEAF for bt_id in self.by_id}, **dict.fromkeys(catalog.ACTIONS, LEAF),
                 **dict.fromkeys([*catalog.DECORATORS, catalog.GUARD_ID], DECORATOR)}
        declared: set[str] = set()
        kinds = {"Action": LEAF, "Condition": LEAF, "Control": CONTROL, "Decorator": DECORATOR}
        for model_root in (c for c in root.children if c.tag == "TreeNodesModel"):
            for model in model_root.children:
                if model.tag in kinds and model.attrs.get("ID"):
                    known.setdefault(model.attrs["ID"], kinds[model.tag])
                    declared.add(model.attrs["ID"])
        return known, declared

    def warn(self, file: str, pos: Pos, message: str) -> None:
        """What BT.CPP reads but says something about: on standard error, as BT.CPP prints it, once however
        often the file is read (a command may read it for each of its trees)."""
        warning = Diagnostic(file, pos[0], pos[1], f"warning: {message}")
        self.warnings.append(warning)
        if warning not in _SAID:
            _SAID.add(warning)
            print(warning, file=sys.stderr)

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
        """The tree that runs when none is picked, as BT.CPP chooses it: main_tree_to_execute, else the only
        tree read (with the files included); None when the caller must pick (`tree_data` says from what)."""
        main = root.attrs.get("main_tree_to_execute")
        if main is not None:
            if main not in self.trees:
                self.problem(display_path(self.path), root.where("main_tree_to_execute"), "main_tree_to_execute "
                             f"names no tree: '{main}'{nearest(main, self.trees)}")
            return main
        if not self.trees:
            self.problem(display_path(self.path), root.pos, "the file has no <BehaviorTree>")
        return self.order[0] if len(self.trees) == 1 else None

    def _unwrapped(self, main: str | None) -> str | None:
        """The tree a main tree runs when all it does is call it on its defaults (our writer's
        `ID_main`, needed because BT.CPP applies a model's defaults only through `<SubTree>`)."""
        if main not in self.trees:
            return main
        body = self.trees[main][0].children
        if len(body) != 1 or self._subtree_id(body[0]) not in self.trees:
            return main
        called = str(body[0].attrs["ID"])
        if main != called + catalog.MAIN_SUFFIX:
            return main
        passed = {k: v for k, v in body[0].attrs.items() if k != "ID"}
        defaults = {p.attrs["name"]: p.attrs.get("default") for p in getattr(self.models.get(called), "children", [])
                    if p.tag.endswith("_port") and p.attrs.get("name")}
        if not all(v == "" and defaults.get(k) == "" for k, v in passed.items()):
            return main
        self.wrapper = main
        return called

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
        if tree_id is None:
            at_file, at = where or (display_path(self.path), (1, 1))
            how = f"{self.path.name}#ID" + ("" if where else " or --tree ID")  # named in a file, or on the command line
            self.problem(at_file, at, f"{self.path.name} has {len(self.trees)} trees and no main_tree_to_execute: "
                         f"pick one with {how} ({', '.join(self.order)})")
            self.diagnostics.raise_if_any()
        if tree_id not in self.trees:
            at_file, at = where or (str(self.path), (1, 1))
            others = nearest(str(tree_id), self.trees) or f" (its trees: {', '.join(self.order)})"
            self.problem(at_file, at, f"{self.path.name} has no tree '{tree_id}'{others}")
            self.diagnostics.raise_if_any()
        assert tree_id is not None
        element, file = self.trees[tree_id]
        self._unique_subtree_names(element, file)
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
        elif element.attrs.get("_description", "").strip():  # what Groot2 writes on the tree itself
            entries.append(("doc", " ".join(element.attrs["_description"].split()), element.where("_description")))
        return ymap(element.pos, entries), file

    def _unique_subtree_names(self, element: Element, file: str) -> None:
        """BT.CPP refuses a tree in which two <SubTree>s have one name: their paths would be one."""
        named: dict[str, Element] = {}
        for node in _walk(element):
            if node.tag == catalog.SUBTREE_ID and node.written_name is not None:
                name = node.written_name
                if name in named:
                    self.problem(file, node.where(NAME_KEY), f"Duplicate SubTree path detected: '{name}' (also at "
                                 f"line {named[name].pos[0]}). Multiple SubTree nodes with the same 'name' attribute "
                                 "are not allowed: give each its own name or none")
                named.setdefault(name, node)

    def value(self, text: str, params: dict[str, Any]) -> Any:
        """An attribute's text: `{port}` of this tree -> its parameter, `{@key}` -> the top blackboard's
        key, `{key}` -> a key of this tree's own, anything else a literal."""
        whole = WHOLE_KEY.fullmatch(text.strip())
        if whole and whole.group(1):
            return "{/" + whole.group(2) + "}"
        if whole and whole.group(2) in params:
            return "${" + whole.group(2) + "}"
        return TextLiteral(text.strip() if whole else text)  # BT.CPP trims a key: "{k}  " is {k}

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


def path_name(written: str) -> str:
    """A name BT.CPP takes (any text) as the name of a path step: letters, digits, _ and -. Accents are
    dropped, anything else becomes _; empty when nothing of it is left (the node is then named by its type)."""
    plain = unicodedata.normalize("NFKD", written)
    plain = "".join(c for c in plain if not unicodedata.combining(c))
    plain = re.sub(r"[^A-Za-z0-9_\-]+", "_", plain.strip()).lstrip("-")
    return plain if re.search(r"[A-Za-z0-9]", plain) else ""


def _path_names(tree: Element) -> None:
    """Give every node of the tree a name our paths take, unique among its siblings (BT.CPP allows two
    siblings of one name; a path must name one node): the second `go` becomes `go_2`. Names that are
    already such names, and unique, stay as written, so the traces of trees written for us stay the same."""
    for parent in [tree, *_walk(tree)]:
        taken: set[str] = set()
        for child in parent.children:
            if NAME_KEY not in child.attrs:
                continue
            written = child.attrs[NAME_KEY]
            child.written_name = written
            name = path_name(written)
            if not name:
                del child.attrs[NAME_KEY]
                continue
            unique, n = name, 2
            while unique in taken:
                unique, n = f"{name}_{n}", n + 1
            taken.add(unique)
            child.attrs[NAME_KEY] = unique
