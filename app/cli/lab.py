"""`bwi examples` (the missions bwibots ships) and `bwi new DIR`: a lab's own package on top of bwibots,
ready to install and test.

    mylab/
      pyproject.toml        the package; its skills module is an entry point in `bwibots.skills`
      README.md
      mylab/skills.py       one skill (greet), a py_trees behaviour with typed ports
      trees/hello.yaml      a tree that uses it next to built-in skills
      missions/hello.yaml   a mission on the default building
      tests/test_hello.py   a tick-by-tick trace test of the mission

Once `pip install -e mylab` has run, `greet` is a skill like any other (bwi skills lists it) and
`bwi run missions/hello.yaml` runs from inside mylab/.
"""

from __future__ import annotations

import argparse
import keyword
import re
import shutil
from pathlib import Path

from world.diagnostics import Diagnostic, LoadError

PYPROJECT = '''[build-system]
requires = ["setuptools>=68"]
build-backend = "setuptools.build_meta"

[project]
name = "{name}"
version = "0.1.0"
description = "{name}: skills, trees and missions for bwibots robots."
requires-python = ">=3.11"
dependencies = ["bwibots"]

[project.optional-dependencies]
test = ["pytest>=8"]

# bwibots imports this module when it looks up skills, so its skills are usable in any tree.
[project.entry-points."bwibots.skills"]
{name} = "{name}.skills"

[tool.setuptools.packages.find]
include = ["{name}*"]

[tool.pytest.ini_options]
testpaths = ["tests"]
'''

README = '''# {name}

Skills, trees and missions of {name}, on [bwibots](https://pypi.org/project/bwibots/).

```bash
pip install -e '.[test]'         # makes the skills in {name}/skills.py known to bwi
bwi run missions/hello.yaml      # the robot greets the lab in simulation
python -m pytest                 # the tick-by-tick trace test of that mission
```

- `{name}/skills.py`: skills are py_trees behaviours with typed ports (`bwi skills` lists them all).
  Add a class there and it can be used in any tree by its tag.
- `trees/hello.yaml`: a tree mixing this package's `greet` with bwibots' own `wait` and `say`.
- `missions/hello.yaml`: which building, which tree, which parameters (`--set who=alice`).
- `tests/test_hello.py`: runs the mission headless and checks the trace tick by tick.

`bwi examples` lists the missions that ship with bwibots; their trees are a good place to start.
'''

SKILLS = '''"""{name}'s skills. bwibots imports this module through the `bwibots.skills` entry point (see
pyproject.toml), which registers every skill class below by its tag."""

from py_trees.common import Status

from skills.base import Skill
from skills.ports import PortInformation


class Greet(Skill, tag="greet"):
    """Say hello to someone, and put what was said on the blackboard."""

    INPUT_PORTS = {{"who": PortInformation(str, default_value="everyone", description="whom to greet")}}
    OUTPUT_PORTS = {{"greeting": PortInformation(str, default_value="", description="what the robot said")}}

    def update(self) -> Status:
        robot = self.context.require_robot(self.TAG)
        text = f"Hello, {{self.get_input('who')}}!"
        robot.voice.say(text)
        self._set_output("greeting", text)
        return Status.SUCCESS
'''

TREE = '''tree: hello
doc: Greet someone, wait a moment, and say goodbye.
params:
  who: {type: str, default: everyone, doc: whom to greet}
root:
  sequence:
    children:
      - greet: {who: "${who}", greeting: "{greeting}"}
      - wait: {seconds: 2.0}
      - say: {text: "Goodbye, ${who}."}
'''

MISSION = '''mission: hello
doc: The robot greets the lab, waits two seconds and says goodbye (in simulation, on the default building).
building: default
tree: ../trees/hello.yaml
params:
  who: lab
seed: 0
limits: {seconds: 60}
'''

TEST = '''"""The hello mission, run headless in simulation from its YAML file and checked tick by tick."""

from pathlib import Path

from app.testing import run_mission

MISSION = Path(__file__).parents[1] / "missions" / "hello.yaml"


def test_hello_greets_then_waits_then_says_goodbye():
    result = run_mission(MISSION)
    trace = result.trace
    assert result.outcome == "succeeded"
    assert trace.status("hello/greet", 1) == "SUCCESS"
    assert trace.blackboard("/greeting", 1) == "Hello, lab!"
    assert trace.status("hello/wait", 1) == "RUNNING"
    said = [(tick, e["text"]) for tick, e in trace.events("hal") if e.get("command") == "say"]
    assert said[0] == (1, "Hello, lab!")
    waited = trace.first_tick(path="hello/wait", status="SUCCESS")
    assert waited == 21  # 2 s of mission time at 10 ticks a second, counted from tick 1
    assert said[1] == (waited, "Goodbye, lab.")
'''


def package_name(folder: Path) -> str:
    """The Python package name a folder gives (mylab, my-lab -> my_lab); LoadError if it gives none."""
    name = re.sub(r"[^0-9A-Za-z_]", "_", folder.resolve().name).lower()
    if not name or not name.isidentifier() or keyword.iskeyword(name) or name in ("skills", "app", "world", "hal",
                                                                                    "dialog", "trees", "missions"):
        shown = folder.resolve().name or folder
        raise LoadError([Diagnostic("<command line>", 1, 1, f"bwi new: '{shown}' cannot name a Python "
                                    "package (letters, digits and _, not starting with a digit, not one of "
                                    "bwibots' own); choose another folder name")])
    return name


def package_folder(text: str) -> Path:
    """`bwi new DIR`'s argument, checked before anything is written: a folder whose name gives a package.
    Raises ValueError saying what is wrong (argparse prints it with the usage, exit 2)."""
    if not text.strip():
        raise ValueError("the folder's name is empty: give the folder to create, e.g. bwi new mylab")
    try:
        package_name(Path(text))
    except LoadError as exc:
        raise ValueError(exc.diagnostics[0].message.removeprefix("bwi new: ")) from None
    return Path(text)


def scaffold(folder: Path) -> list[str]:
    """Write the package into `folder` (new or empty); return what to tell the user."""
    name = package_name(folder)
    if folder.exists() and any(folder.iterdir()):
        raise LoadError([Diagnostic("<command line>", 1, 1, f"bwi new: {folder} exists and is not empty; "
                                    "choose a new folder")])
    files = {
        "pyproject.toml": PYPROJECT.format(name=name),
        "README.md": README.format(name=name),
        f"{name}/__init__.py": f'"""{name}: skills, trees and missions for bwibots robots."""\n',
        f"{name}/skills.py": SKILLS.format(name=name),
        "trees/hello.yaml": TREE,
        "missions/hello.yaml": MISSION,
        "tests/test_hello.py": TEST,
        ".gitignore": "__pycache__/\n*.egg-info/\n.pytest_cache/\n*.jsonl\n",
    }
    for relative, text in files.items():
        path = folder / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return [f"created {folder}/ with package '{name}':", *(f"  {r}" for r in files),
            "next:", f"  pip install -e '{folder}[test]'", f"  cd {folder} && bwi run missions/hello.yaml",
            "  python -m pytest"]


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """examples, new."""
    sub.add_parser("examples", help="list the example missions that ship with bwibots (bwi run NAME runs one)")
    new = sub.add_parser("new", help="start a package of your own: skills, trees, missions and a trace test")
    new.add_argument("folder", metavar="DIR", type=new_folder,
                     help="folder to create; its name is the package's (e.g. mylab)")


def new_folder(text: str) -> Path:
    """`bwi new DIR`'s argument type: a usage error (exit 2) where the folder cannot name a package."""
    try:
        return package_folder(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def examples(args: argparse.Namespace) -> int:
    import textwrap

    from app.run.examples import describe, example_missions, missions_folder, trees_folder

    width = shutil.get_terminal_size((100, 24)).columns
    print(f"example missions ({missions_folder()}):")
    for name, path in example_missions().items():
        print("\n".join(textwrap.wrap(describe(path), width, initial_indent=f"  {name:16} ",
                                      subsequent_indent=" " * 19)))
    print(f"their trees: {trees_folder()}")
    print("run one by name (bwi run delivery --set person=carol); start your own with bwi new DIR")
    return 0


def new(args: argparse.Namespace) -> int:
    for line in scaffold(args.folder):
        print(line)
    return 0
