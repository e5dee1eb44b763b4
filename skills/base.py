"""The base class of every skill, and the registry that finds skills by their YAML name.

A skill is a py_trees behaviour with typed ports (py_trees 2.6 `PortsMixin`). It declares
`INPUT_PORTS` / `OUTPUT_PORTS` and a docstring, and is registered under the tag given at
class definition: `class Wait(Skill, tag="wait")` makes `wait:` usable in trees.

Literal port values from YAML are held by the node itself rather than written to the
blackboard, so reading them costs nothing and the blackboard holds only real data flow.
"""

from __future__ import annotations

import inspect
from collections.abc import Generator
from importlib.metadata import entry_points
from typing import Any

import py_trees
from py_trees.common import Status
from py_trees.ports import PortsMixin, get_ports_registry

from hal.request import DONE, PENDING, Request
from skills.context import Context


class Skill(PortsMixin, py_trees.behaviour.Behaviour):
    """A leaf of the tree vocabulary. Subclasses implement `update()` (and usually `initialise`)."""

    def __init_subclass__(cls, *, tag: str | None = None, **kwargs: Any) -> None:
        concrete = hasattr(cls, "INPUT_PORTS") and hasattr(cls, "OUTPUT_PORTS")
        if concrete and tag is None:
            raise TypeError(f"skill {cls.__name__} needs a tag: class {cls.__name__}(Skill, tag='...')")
        super().__init_subclass__(tag=tag, **kwargs)
        if concrete:
            cls.TAG = tag  # type: ignore[attr-defined]

    TAG: str = ""
    CONDITION = False  # a test that answers at once and changes nothing (a BT.CPP Condition, not an Action)

    def __init__(self, name: str, context: Context):
        super().__init__(name=name, behaviour_class_name=self.TAG)
        self.context = context
        self._literals: dict[str, Any] = {}

    def wire(self, remappings: dict[str, str], literals: dict[str, Any], namespace: str) -> None:
        """Connect ports: `remappings` to blackboard keys, `literals` to fixed values."""
        self.setup_ports(port_remappings=remappings, subtree_namespace=namespace)
        self._literals = dict(literals)

    def get_input(self, port_name: str, default: Any = None) -> Any:
        if port_name in self._literals:
            return self._literals[port_name]
        return super().get_input(port_name, default)

    def awaiting(self, request: Request | str) -> Status | None:
        """RUNNING while a HAL request is pending, FAILURE (with the reason in the trace) when it failed
        or is a reason not to start at all, None when it is done."""
        if isinstance(request, str) or request.status not in (DONE, PENDING):
            why = request if isinstance(request, str) else request.reason
            self.feedback_message = why
            self.emit("failed", reason=why)
            return Status.FAILURE
        return Status.RUNNING if request.pending else None

    def emit(self, kind: str, **fields: Any) -> None:
        """Put an event into the trace, tagged with this skill's tag."""
        self.context.emit({"kind": kind, "skill": self.TAG, **fields})

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        """Load-time checks of literal port values beyond their type: {port: problem}.

        Override to reject values the type allows but the skill does not (an unknown word, a
        negative duration). Ports wired to blackboard keys are checked when read instead.
        """
        return {}

    @classmethod
    def summary(cls) -> str:
        """The first line of the docstring."""
        doc = inspect.getdoc(cls) or ""
        return doc.splitlines()[0] if doc else ""


PLUGINS = "bwibots.skills"  # entry-point group: each entry names a module whose import registers skills
_plugins_loaded = False


class PluginError(ImportError):
    """A package's skills (entry point or a mission's modules:) could not be imported."""


def load_plugins() -> None:
    """Import the skill modules that installed packages declare in the `bwibots.skills` group, once."""
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    for point in entry_points(group=PLUGINS):
        try:
            point.load()
        except Exception as error:  # a broken plugin is named, not a traceback from deep inside
            raise PluginError(f"the skills of '{point.name}' ({point.value}, entry point {PLUGINS}) failed to "
                              f"import: {type(error).__name__}: {error}") from error


def skill_types() -> dict[str, type[Skill]]:
    """Every registered skill by tag: the built-in ones, then those of installed packages."""
    import skills  # noqa: F401  (registers the built-in skills)

    load_plugins()
    found = {tag: cls for tag, cls in get_ports_registry().items() if isinstance(cls, type) and issubclass(cls, Skill)}
    return dict(sorted(found.items()))


class Coroutine(Skill):
    """A skill written as a coroutine of HAL requests: `steps()` yields each request and is sent it
    back when it is done (or failed); what it returns is the status. RUNNING in between."""

    def steps(self) -> Generator[Request, Request, Status]:
        raise NotImplementedError

    def initialise(self) -> None:
        self._steps = self.steps()
        self._request: Request | None = None
        self._status = Status.RUNNING
        self._advance(None)

    def _advance(self, done: Request | None) -> None:
        try:
            self._request = self._steps.send(done) if done is not None else next(self._steps)
        except StopIteration as end:
            self._request, self._status = None, end.value

    def update(self) -> Status:
        while self._request is not None and not self._request.pending:
            self._advance(self._request)
        return self._status

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and getattr(self, "_request", None) is not None:
            self._request.cancel()

    def fail(self, reason: str) -> Status:
        self.feedback_message = reason
        self.emit("failed", reason=reason)
        return Status.FAILURE
