"""A lab's own skills, from a mission's `modules:` (here) or an installed package's `bwibots.skills`
entry point (tests/test_install.py), are used in trees like the built-in ones."""

from app.cli import main
from app.run.mission import load_mission
from app.run.runner import Runner
from world.diagnostics import LoadError

SKILL = '''
from py_trees.common import Status
from skills.base import Skill
from skills.ports import PortInformation


class Wave(Skill, tag="test_wave"):
    """Wave `times` times (one a tick)."""

    INPUT_PORTS = {"times": PortInformation(int, default_value=2, description="how often")}
    OUTPUT_PORTS = {}

    def initialise(self):
        self.left = self.get_input("times")

    def update(self):
        self.left -= 1
        self.emit("waved", left=self.left)
        return Status.SUCCESS if self.left <= 0 else Status.RUNNING
'''


def test_a_mission_imports_its_own_skill_module(write):
    write("lab/wave.py", SKILL)
    write("lab/wave.yaml", "root:\n  test_wave: {times: 3}\n")
    mission = write("lab/m.yaml", "modules: [wave.py]\ntree: wave.yaml\n")
    runner = Runner(load_mission(mission))
    result = runner.run()
    assert result.outcome == "succeeded" and result.ticks == 3
    assert [e["left"] for _, e in result.trace.events("waved")] == [2, 1, 0]


def test_a_module_that_does_not_import_is_named_with_its_line(write, capsys):
    write("lab/broken.py", "raise RuntimeError('no arm attached')\n")
    mission = write("lab/m.yaml", "mission: m\nmodules: [broken.py, no_such_module_here]\ntree: t.yaml\n")
    write("lab/t.yaml", "root:\n  wait: {seconds: 1}\n")
    assert main(["run", str(mission)]) == 2
    err = capsys.readouterr().err
    assert "m.yaml:2:11: cannot import 'broken.py': RuntimeError: no arm attached" in err
    assert "m.yaml:2:22: cannot import 'no_such_module_here': ModuleNotFoundError" in err
    try:
        load_mission(write("lab/n.yaml", "modules: wave\ntree: t.yaml\n"))
    except LoadError as error:
        assert "modules must be a list" in str(error)
    else:
        raise AssertionError("modules: must be a list")
