"""`bwi run --interactive` in a real pseudo-terminal, as a person uses it: the robot's words are
shown, each question gets a prompt on a line of its own (no status line drawn over it), and the
typed answer is taken."""

import re
import sys

import pytest

pexpect = pytest.importorskip("pexpect")

ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]|\r")
CODES = r"(?:\x1b\[[0-9;]*m)*"  # colour and bold between words


def test_interactive_delivery_through_a_terminal(repo):
    child = pexpect.spawn(sys.executable, ["-m", "app", "run", "missions/delivery.yaml", "--interactive"],
                          cwd=str(repo), encoding="utf-8", dimensions=(30, 120), timeout=120)
    try:
        child.expect(f"bwibot says:{CODES} I am taking the coffee to alice.")
        child.expect(r"\[alice is asked\] Hello alice, I have your coffee\. Please take it and say yes\.")
        child.expect("> ")
        prompt_line = ANSI.sub("", child.before).rsplit("\n", 1)[-1]
        assert prompt_line == "", f"the prompt shares its line with {prompt_line!r}"
        child.sendline("no")  # she will not take it: the robot says why and tries again
        child.expect(f"deliver\\(alice,coffee\\) failed:{CODES} alice did not take the coffee")
        child.expect(r"\[alice is asked\]")
        child.expect("> ")
        assert ANSI.sub("", child.before).rsplit("\n", 1)[-1] == ""
        child.sendline("yes")
        child.expect(f"bwibot says:{CODES} I gave the coffee to alice.")
        child.expect("mission delivery succeeded")
        child.expect(pexpect.EOF)
        text = " ".join(ANSI.sub("", child.before).split())  # the summary wraps to the terminal's width
        assert '-> alice: "no"' in text and '-> alice: "yes"' in text
        assert "failed: deliver(alice,coffee): alice did not take the coffee" in text
    finally:
        child.close()
    assert child.exitstatus == 0


def spawn(repo, *args):
    return pexpect.spawn(sys.executable, ["-m", "app", "run", *args, "--interactive"], cwd=str(repo),
                         encoding="utf-8", dimensions=(30, 160), timeout=180)


def test_the_door_question_comes_to_the_terminal_and_the_status_line_says_who_is_asked(repo):
    """carol's door (d2_201) is closed: the robot asks whoever is near to open it, and the user, as
    carol, opens it; then hands her the coffee. Her answers are taken as typed ("Yes" too)."""
    child = spawn(repo, "missions/delivery.yaml", "--set", "person=carol")
    try:
        child.expect(r"asking whoever is near \(near: carol\)")  # the status line's last word before the question
        child.expect(r"\[whoever is near is asked\] Could you please open the door to office 201 for me\? \[yes/no\]")
        child.expect("Near the robot: carol. You answer as carol")
        child.expect("\n> ")
        child.sendline("yes")
        child.expect(r"asking carol \(near: carol\)")
        child.expect(r"\[carol is asked\] Hello carol, I have your coffee\. Please take it and say yes\.")
        child.expect("\n> ")
        child.sendline("Yes")
        child.expect(f"bwibot says:{CODES} I gave the coffee to carol.")
        child.expect("mission delivery succeeded")
        child.expect(pexpect.EOF)
        text = " ".join(ANSI.sub("", child.before).split())
        assert "opendoor(d2_201), gothrough(d2_201)" in text  # the door carol agreed to open was opened
        assert '"Could you please open the door to office 201 for me?" -> carol: "yes"' in text
        assert '-> carol: "Yes"' in text and "did you say" not in text
    finally:
        child.close()
    assert child.exitstatus == 0


def test_a_typed_answer_never_goes_through_the_simulated_recognizer(repo, write):
    """With the simulated recognizer mishearing every answer among three words, the typed one is
    still taken as it is: no "Sorry, did you say ...?"."""
    tree = write("colour.yaml",
                 "tree: colour\nroot:\n  ask: {question: \"Which colour?\", choices: [red, green, blue]}\n")
    mission = write("colour_mission.yaml", f"""mission: colour
building: default
robots:
  - {{name: bwibot, start: {{x: 3.5, y: 12.0, theta: 0.0, floor: "1"}}}}
world: {{misheard: 1.0}}
tree: {tree}
seed: 0
limits: {{seconds: 60}}
""")
    child = spawn(repo, str(mission))
    try:
        child.expect(r"\[whoever is near is asked\] Which colour\? \[red/green/blue\]")
        child.expect("\n> ")
        child.sendline("red")
        child.expect("mission colour succeeded")
        child.expect(pexpect.EOF)
        text = " ".join(ANSI.sub("", child.before).split())
        assert '"Which colour?" -> alice: "red"' in text and "did you say" not in text
    finally:
        child.close()
    assert child.exitstatus == 0
