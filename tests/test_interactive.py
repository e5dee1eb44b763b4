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
