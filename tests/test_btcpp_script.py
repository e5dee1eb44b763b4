"""BT.CPP's script language on our blackboard (skills/script_language.py): values, operators, assignments and
errors; each condition of the table is also checked against the real BT.CPP when its harness is built."""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

import pytest

from skills.script_language import ScriptRuntimeError, ScriptSyntaxError, parse
from tests.btcpp_ticks import document
from tests.real_btcpp import run_btcpp

SETUP = "a := 3; b := 2.5; s := 'hi'; t := true; z := 0"
HOLDS = {
    "a == 3": True, "a + b == 5.5": True, "a / 2 == 1.5": True, "s == 'hi'": True, "s .. a == 'hi3'": True,
    "s .. b == 'hi2.500000'": True, "a > 2 && b < 3": True, "a < 2 || b > 3 && true": False, "!(a == 3)": False,
    "!z": True, "(a == 3 ? 1 : 0) == 1": True, "1 < a < 5": True, "5 > a > 4": False, "-a == -3": True,
    "(a & 1) == 1": True, "(a | 4) == 7": True, "(a ^ 1) == 2": True, "0x10 == 16": True, "a += 1; a == 4": True,
    "a -= 1; a *= 2; a /= 4; a == 1": True, "t == 1": True, "'3' == a": True, "b == 2.5000001": True,
    "b == 2.51": False, "s < 'hj'": True, "x := a * 2; x == 6": True, "s += '!'; s == 'hi!'": True,
    "y := 'q'; y = 'r'; y == 'r'": True, "a = 2.0; a == 2": True, "'true' == 1": True, "z = 1; z": True,
    "1.5e1 == 15": True, "a + b * 2 == 8": True, "(a + b) * 2 == 11": True, "a - -1 == 4": True,
    "(~z) == -1": True, "s .. a .. b == 'hi32.500000'": True, "!a == b": False,
}


def run(code: str, storage: dict | None = None, enums: dict | None = None):
    storage = {} if storage is None else storage
    return parse(code).evaluate(storage, lambda name: "/" + name.lstrip("@"), enums), storage


@pytest.mark.parametrize("condition", list(HOLDS))
def test_conditions_hold_as_in_bt_cpp(condition):
    storage: dict = {}
    run(SETUP, storage)
    assert parse(condition).holds(storage, lambda name: "/" + name) is HOLDS[condition]


@pytest.mark.needs("btcpp")
def test_bt_cpp_agrees_on_every_condition(tmp_path):
    for condition, expected in HOLDS.items():
        body = f"<Sequence><Script code={quoteattr(SETUP)}/><ScriptCondition code={quoteattr(condition)}/></Sequence>"
        (tmp_path / "e.xml").write_text(document(body))
        run = run_btcpp(tmp_path / "e.xml", ticks=1)
        assert run.statuses == ["SUCCESS" if expected else "FAILURE"], (condition, run.refused or run.error)


def test_assignments_keep_an_entrys_type_and_create_only_with_colon_equals():
    value, storage = run("n := 1; n += 2; r := n / 2; f := 1 > 0")
    assert storage == {"/n": 3, "/r": 1.5, "/f": True} and value is True and isinstance(storage["/n"], int)
    with pytest.raises(ScriptRuntimeError, match=r"entry \[m\] doesn't exist, yet: use :="):
        run("m = 1")
    with pytest.raises(ScriptRuntimeError, match="would truncate"):
        run("n := 1; n = 2.5")
    with pytest.raises(ScriptRuntimeError, match="variable not found: nope"):
        run("nope == 1")
    with pytest.raises(ScriptRuntimeError, match="can't mix different types"):
        run("l == 1", {"/l": [1]})


def test_enums_and_the_root_blackboard():
    assert run("color := BLUE; color == 2", enums={"BLUE": 2})[0] is True
    assert run("@top := 'x'")[1] == {"/top": "x"}
    # a string compared with a number is read as one, an enum name as its number (BT.CPP's StringToDouble)
    assert run("c := 'BLUE'; c == BLUE", enums={"BLUE": 2})[0] is True
    with pytest.raises(ScriptRuntimeError, match="'RED' is not a number"):
        run("c := 'RED'; c == 2", enums={"BLUE": 2})


@pytest.mark.parametrize("code, column", [("", 1), ("x +", 4), ("1 := 2", 1), ("x = = 1", 5), ("(a", 3),
                                          ("a b", 3), ("!a + 1 == 0", 4), ("a + b .. 'c'", 7), ("a ? b", 6)])
def test_what_bt_cpp_refuses_to_parse_is_refused_with_the_column(code, column):
    with pytest.raises(ScriptSyntaxError) as err:
        parse(code)
    assert err.value.column == column
