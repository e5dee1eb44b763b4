"""BehaviorTree.CPP 4's script language (the code of `Script`, `ScriptCondition`, `Precondition` and the
`_skipIf` / `_onSuccess` ... conditions), parsed here and evaluated on our blackboard.

The grammar is BT.CPP 4.8's (include/behaviortree_cpp/scripting/operators.hpp): statements separated by
`;`; assignment `:=` (creates the entry) `=` (the entry must exist) `+=` `-=` `*=` `/=`; the ternary
`c ? a : b`; `||` and `&&` (one precedence, left to right, both sides evaluated); chained comparisons
`== != < > <= >=`; `..` (string concatenation); `+ - * /`; `& | ^ ~` on integers; `!` and unary `-`;
literals: integers (also hex), reals, 'single' or "double" quoted strings, true / false; names
(`@name`: the root blackboard's). A script's value is its last statement's.

Kept from BT.CPP: arithmetic gives reals (an integer entry stays an integer when assigned a whole
number), equality of reals within float epsilon, a string compared with a number is read as a number
(true / false / an enum name / digits), mixing other types is an error, reading an entry that does
not exist is an error. Differences, for our blackboard: comparisons, `!`, `&&` and `||` give Python
bools and `true` / `false` are bools (BT.CPP stores 1.0 / 0.0; both compare equal to 1 and 0 here);
enum names are those given to `evaluate` (BT.CPP's registered scripting enums). As in BT.CPP's grammar,
the operators of one comparison's sides are all arithmetic (`+ - * /`, unary `-`), all bit operations
(`& | ^ ~ !`) or all concatenations (`..`): mixing them needs parentheses.
Names are turned into blackboard keys by the caller (`Script.names()` lists them), so a subtree's
parameter can stand for its caller's key.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, MutableMapping
from dataclasses import dataclass
from typing import Any

from skills.script_values import ScriptRuntimeError, arith, compare, is_number, stored_like, truth


class ScriptSyntaxError(ValueError):
    """A script that does not parse; `column` is 1-based within the script."""

    def __init__(self, message: str, column: int):
        super().__init__(f"{message} (column {column})")
        self.column = column


TOKEN = re.compile(r"""
    (?P<space>[ \t\r]+|\\\n)
  | (?P<sep>[;\n])
  | (?P<number>0[xX][0-9a-fA-F]+|(?:\d+\.\d+|\d+)(?:[eE][+-]?\d+)?)
  | (?P<string>'[^']*'|"[^"]*")
  | (?P<name>@?[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>:=|\+=|-=|\*=|/=|==|!=|<=|>=|&&|\|\||\.\.|[-+*/<>=!~&|^?:()])
""", re.VERBOSE)
ASSIGN = (":=", "=", "+=", "-=", "*=", "/=")
COMPARE = ("==", "!=", "<", ">", "<=", ">=")

Env = tuple[MutableMapping[str, Any], Callable[[str], str], Mapping[str, int]]  # storage, name -> key, enums
Expr = Callable[[Env], Any]


@dataclass(frozen=True)
class Token:
    kind: str
    text: str
    column: int


def tokens(text: str) -> list[Token]:
    out, i = [], 0
    while i < len(text):
        m = TOKEN.match(text, i)
        if m is None:
            raise ScriptSyntaxError(f"unexpected character {text[i]!r}", i + 1)
        if m.lastgroup != "space":
            out.append(Token(m.lastgroup or "", m.group(), i + 1))
        i = m.end()
    out.append(Token("end", "", len(text) + 1))
    return out


@dataclass
class Script:
    """A parsed script: `evaluate` runs it on a blackboard and returns the last statement's value."""

    text: str
    statements: list[Expr]
    used: tuple[str, ...]  # every name written in it, in order, as written (`@x` included)

    def names(self) -> tuple[str, ...]:
        return self.used

    def evaluate(self, storage: MutableMapping[str, Any], key: Callable[[str], str],
                 enums: Mapping[str, int] | None = None) -> Any:
        env: Env = (storage, key, enums or {})
        value = None
        try:
            for statement in self.statements:
                value = statement(env)
        except ScriptRuntimeError as exc:
            raise ScriptRuntimeError(f"error in script [{self.text}]: {exc}") from None
        return value

    def holds(self, storage: MutableMapping[str, Any], key: Callable[[str], str],
              enums: Mapping[str, int] | None = None) -> bool:
        """The script's value as a condition (BT.CPP casts it to bool: a number not 0, a string 'true')."""
        return truth(self.evaluate(storage, key, enums))


def parse(text: str) -> Script:
    """Parse a script; raise ScriptSyntaxError (with the column) when it is not one."""
    parser = _Parser(tokens(text))
    statements = parser.statements()
    if not statements:
        raise ScriptSyntaxError("empty script", 1)
    return Script(text, statements, tuple(dict.fromkeys(parser.used)))


class _Parser:
    def __init__(self, toks: list[Token]):
        self.toks, self.i = toks, 0
        self.used: list[str] = []

    @property
    def tok(self) -> Token:
        return self.toks[self.i]

    def take(self, *texts: str) -> Token | None:
        t = self.tok
        if t.kind == "op" and t.text in texts:
            self.i += 1
            return t
        return None

    def fail(self, what: str) -> ScriptSyntaxError:
        t = self.tok
        return ScriptSyntaxError(f"{what}, found {t.text!r}" if t.text else f"{what} at the end", t.column)

    def statements(self) -> list[Expr]:
        out: list[Expr] = []
        while self.tok.kind != "end":
            if self.tok.kind == "sep":
                self.i += 1
                continue
            out.append(self.assignment())
            if self.tok.kind not in ("sep", "end"):
                raise self.fail("expected an operator or ';'")
        return out

    def assignment(self) -> Expr:
        start = self.i
        left = self.conditional()
        op = self.take(*ASSIGN)
        if op is None:
            return left
        target = self.toks[start]
        if self.i - 1 != start + 1 or target.kind != "name" or target.text in ("true", "false"):
            raise ScriptSyntaxError("the left side of an assignment must be a blackboard entry", target.column)
        right = self.conditional()
        return _assign(target.text, op.text, right)

    def conditional(self) -> Expr:
        cond = self.logical()
        if self.take("?") is None:
            return cond
        then = self.assignment()
        if self.take(":") is None:
            raise self.fail("expected ':' of the ternary")
        other = self.logical()

        def pick(env: Env) -> Any:
            c = cond(env)
            chosen = len(c) > 0 if isinstance(c, str) else truth(c)
            return then(env) if chosen else other(env)
        return pick

    def logical(self) -> Expr:
        left = self.comparison()
        while op := self.take("&&", "||"):
            left = _binary(op.text, left, self.comparison())
        return left

    def comparison(self) -> Expr:
        first, group = self.operand()
        operands, ops = [first], []
        while op := self.take(*COMPARE):
            ops.append(op.text)
            operand, kind = self.operand()
            group = self.same(group, kind, op)
            operands.append(operand)
        if not ops:
            return operands[0]

        def chain(env: Env) -> bool:
            left = operands[0](env)
            for op, right_expr in zip(ops, operands[1:]):
                right = right_expr(env)
                if not compare(op, left, right, env[2]):
                    return False
                left = right
            return True
        return chain

    def same(self, group: str, kind: str, op: Token) -> str:
        """BT.CPP's grammar keeps sums, bit operations and concatenations apart (one group per comparison)."""
        if group and kind and group != kind:
            raise ScriptSyntaxError(f"operator {op.text} cannot be mixed with previous operators: "
                                    "use parentheses", op.column)
        return group or kind

    def operand(self) -> tuple[Expr, str]:
        """One side of a comparison: a sum, bit operations or a concatenation ('' for a lone atom)."""
        left, group = self.bit_or()
        while op := self.take(".."):
            right, kind = self.bit_or()
            group = self.same(self.same(group, "concat", op), kind, op)
            left = _binary("..", left, right)
        return left, group

    def bit_or(self) -> tuple[Expr, str]:
        left, group = self.bit_and()
        while op := self.take("|", "^"):
            right, kind = self.bit_and()
            group = self.same(self.same(group, "bit", op), kind, op)
            left = _binary(op.text, left, right)
        return left, group

    def bit_and(self) -> tuple[Expr, str]:
        left, group = self.sum()
        while op := self.take("&"):
            right, kind = self.sum()
            group = self.same(self.same(group, "bit", op), kind, op)
            left = _binary("&", left, right)
        return left, group

    def sum(self) -> tuple[Expr, str]:
        left, group = self.product()
        while op := self.take("+", "-"):
            right, kind = self.product()
            group = self.same(self.same(group, "math", op), kind, op)
            left = _binary(op.text, left, right)
        return left, group

    def product(self) -> tuple[Expr, str]:
        left, group = self.prefix()
        while op := self.take("*", "/"):
            right, kind = self.prefix()
            group = self.same(self.same(group, "math", op), kind, op)
            left = _binary(op.text, left, right)
        return left, group

    def prefix(self) -> tuple[Expr, str]:
        op = self.take("-", "!", "~")
        if op is None:
            return self.atom(), ""
        group = "math" if op.text == "-" else "bit"
        if op.text == "-" and self.tok.kind == "number":  # a signed literal, as BT.CPP reads `-1`: an integer
            value = _number(self.tok.text)
            self.i += 1
            return (lambda env: -value), group
        inner, kind = self.prefix()
        self.same(group, kind, op)
        return _unary(op.text, inner), group

    def atom(self) -> Expr:
        t = self.tok
        if self.take("("):
            inner = self.assignment()
            if self.take(")") is None:
                raise self.fail("expected ')'")
            return inner
        self.i += 1
        if t.kind == "number":
            value = _number(t.text)
            return lambda env: value
        if t.kind == "string":
            text = t.text[1:-1]
            return lambda env: text
        if t.kind == "name" and t.text in ("true", "false"):
            flag = t.text == "true"
            return lambda env: flag
        if t.kind == "name":
            self.used.append(t.text)
            return _reader(t.text)
        self.i -= 1
        raise self.fail("expected an operand")


def _number(text: str) -> int | float:
    if text[:2] in ("0x", "0X"):
        return int(text, 16)
    return float(text) if any(c in text for c in ".eE") else int(text)


def _reader(name: str) -> Expr:
    def read(env: Env) -> Any:
        storage, key, enums = env
        if name in enums:
            return enums[name]
        k = key(name)
        if k not in storage:
            raise ScriptRuntimeError(f"variable not found: {name}")
        return storage[k]
    return read


def _unary(op: str, inner: Expr) -> Expr:
    def apply(env: Env) -> Any:
        v = inner(env)
        if not is_number(v):
            raise ScriptRuntimeError(f"invalid operator {op} for {type(v).__name__}")
        if op == "-":
            return -float(v)
        if op == "!":
            return not v
        if not float(v).is_integer():
            raise ScriptRuntimeError("~ needs an integer")
        return float(~int(v))
    return apply


def _binary(op: str, left: Expr, right: Expr) -> Expr:
    def apply(env: Env) -> Any:
        lv, rv = left(env), right(env)
        if lv is None or rv is None:
            raise ScriptRuntimeError(f"an operand of [{op}] is not initialized")
        return arith(op, lv, rv)
    return apply


def _assign(name: str, op: str, right: Expr) -> Expr:
    def apply(env: Env) -> Any:
        storage, key, enums = env
        k = key(name)
        exists = k in storage
        if not exists and op != ":=":
            raise ScriptRuntimeError(f"the blackboard entry [{name}] doesn't exist, yet: use := to create it")
        value = right(env)
        if value is None:
            raise ScriptRuntimeError(f"the right operand of [{op}] is not initialized")
        if op in (":=", "="):
            stored = stored_like(storage[k], value, name, enums) if exists and storage[k] is not None else value
        else:
            old = storage[k]
            if is_number(value):
                if not is_number(old):
                    raise ScriptRuntimeError(f"{op} can't be used with the non-numeric entry [{name}]")
                stored = stored_like(old, arith(op[0], old, value), name, enums)
            elif isinstance(value, str) and op == "+=" and isinstance(old, str):
                stored = old + value
            else:
                raise ScriptRuntimeError(f"operator {op} not supported for {type(value).__name__}")
        storage[k] = stored
        return stored
    return apply
