"""Safe parser for the numeric expressions allowed in robot files (`pi/2`, `-90deg`, `0.4318`).

A small recursive-descent parser over + - * / ( ), decimal numbers, `pi` and a `deg` suffix.
It never calls eval or sympify on the text; results are exact sympy numbers (0.4318 -> 4318/10000).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import sympy as sp

from derive.errors import ExpressionError

MAX_LENGTH = 200
MAX_DEPTH = 16
MAX_EXPONENT = 300

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[A-Za-z_]+)|(?P<op>[-+*/()]))",
    re.ASCII,
)


@dataclass(frozen=True)
class Parsed:
    """An exact value and whether the text used a degree suffix."""

    value: sp.Expr
    uses_degrees: bool


def parse_expression(text: str) -> Parsed:
    """Parse `text` into an exact sympy number; raise ExpressionError on anything else."""
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression longer than {MAX_LENGTH} characters")
    tokens = _tokenize(text)
    parser = _Parser(tokens)
    value = parser.expression(depth=0)
    if parser.pos != len(tokens):
        raise ExpressionError(f"unexpected {tokens[parser.pos][1]!r}")
    return Parsed(value, parser.uses_degrees)


def _tokenize(text: str) -> list[tuple[str, str]]:
    tokens: list[tuple[str, str]] = []
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        match = _TOKEN.match(text, pos)
        if match is None:
            raise ExpressionError(f"unexpected character {text[pos:].lstrip()[:1]!r}")
        kind = match.lastgroup
        assert kind is not None
        tokens.append((kind, match.group(kind)))
        pos = match.end()
    if not tokens:
        raise ExpressionError("empty expression")
    return tokens


class _Parser:
    def __init__(self, tokens: list[tuple[str, str]]) -> None:
        self.tokens = tokens
        self.pos = 0
        self.uses_degrees = False

    def _peek(self) -> tuple[str, str] | None:
        return self.tokens[self.pos] if self.pos < len(self.tokens) else None

    def _take(self) -> tuple[str, str]:
        token = self._peek()
        if token is None:
            raise ExpressionError("expression ends too early")
        self.pos += 1
        return token

    def expression(self, depth: int) -> sp.Expr:
        if depth > MAX_DEPTH:
            raise ExpressionError(f"nesting deeper than {MAX_DEPTH}")
        value = self.term(depth)
        while (token := self._peek()) is not None and token[1] in "+-" and token[0] == "op":
            self.pos += 1
            rhs = self.term(depth)
            value = value + rhs if token[1] == "+" else value - rhs
        return value

    def term(self, depth: int) -> sp.Expr:
        value = self.unary(depth)
        while (token := self._peek()) is not None and token[1] in "*/" and token[0] == "op":
            self.pos += 1
            rhs = self.unary(depth)
            if token[1] == "*":
                value = value * rhs
            elif rhs == 0:
                raise ExpressionError("division by zero")
            else:
                value = value / rhs
        return value

    def unary(self, depth: int) -> sp.Expr:
        token = self._peek()
        if token is not None and token == ("op", "-"):
            self.pos += 1
            return -self.unary(depth + 1)
        if token is not None and token == ("op", "+"):
            self.pos += 1
            return self.unary(depth + 1)
        return self.atom(depth)

    def atom(self, depth: int) -> sp.Expr:
        kind, text = self._take()
        value: sp.Expr
        if kind == "num":
            value = _exact_number(text)
        elif kind == "name" and text == "pi":
            value = sp.pi
        elif kind == "op" and text == "(":
            value = self.expression(depth + 1)
            if self._take() != ("op", ")"):
                raise ExpressionError("missing ')'")
        else:
            raise ExpressionError(f"unexpected {text!r} (allowed: numbers, pi, deg, + - * / ( ))")
        suffix = self._peek()
        if suffix == ("name", "deg"):
            self.pos += 1
            self.uses_degrees = True
            value = value * sp.pi / 180
        return value


def _exact_number(text: str) -> sp.Expr:
    mantissa, _, exponent = text.lower().partition("e")
    if exponent and abs(int(exponent)) > MAX_EXPONENT:
        raise ExpressionError(f"exponent beyond ±{MAX_EXPONENT}")
    return sp.Rational(mantissa) * sp.Integer(10) ** int(exponent or 0)


def exact_from_yaml(value: object) -> sp.Expr:
    """Convert a YAML scalar (int, float or expression string) to an exact sympy number."""
    if isinstance(value, bool):
        raise ExpressionError("a boolean is not a number")
    if isinstance(value, int):
        return sp.Integer(value)
    if isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise ExpressionError("not a finite number")
        # the decimal as written in the file (YAML floats round-trip through repr)
        return sp.Rational(repr(value))
    if isinstance(value, str):
        return parse_expression(value).value
    raise ExpressionError(f"a {type(value).__name__} is not a number")
