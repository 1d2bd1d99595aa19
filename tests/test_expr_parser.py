"""The safe expression parser: exact results, and rejection of everything outside the grammar."""

from __future__ import annotations

from fractions import Fraction

import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from derive.errors import ExpressionError
from derive.model.expr_parser import MAX_LENGTH, exact_from_yaml, parse_expression

pi = sp.pi


@pytest.mark.parametrize(
    ("text", "expected", "uses_degrees"),
    [
        ("pi/2", pi / 2, False),
        ("-90deg", -pi / 2, True),
        ("160deg", 8 * pi / 9, True),
        ("0.4318", sp.Rational(4318, 10000), False),
        ("1e-3", sp.Rational(1, 1000), False),
        ("1E3", sp.Integer(1000), False),
        ("2.5e+2", sp.Integer(250), False),
        (".5", sp.Rational(1, 2), False),
        ("1.", sp.Integer(1), False),
        ("2*(pi-1)/3", 2 * (pi - 1) / 3, False),
        ("((1+2))*3", sp.Integer(9), False),
        ("1+2*3", sp.Integer(7), False),
        ("(1+2)*3", sp.Integer(9), False),
        ("8/4/2", sp.Integer(1), False),
        ("1-2-3", sp.Integer(-4), False),
        ("-pi", -pi, False),
        ("--1", sp.Integer(1), False),
        ("+1", sp.Integer(1), False),
        ("-(pi/2)", -pi / 2, False),
        ("2*-3", sp.Integer(-6), False),
        ("  pi  /  4 ", pi / 4, False),
        ("\tpi/3\n", pi / 3, False),
        ("90 deg", pi / 2, True),
        ("(45+45)deg", pi / 2, True),
        ("pi deg", pi**2 / 180, True),
        ("0", sp.Integer(0), False),
        ("-0.0", sp.Integer(0), False),
        ("0.1+0.2", sp.Rational(3, 10), False),
        ("1e300", sp.Integer(10) ** 300, False),
        ("1e-300", sp.Rational(1, 10**300), False),
    ],
)
def test_exact_values(text: str, expected: sp.Expr, uses_degrees: bool) -> None:
    parsed = parse_expression(text)
    assert sp.simplify(parsed.value - expected) == 0
    assert parsed.value == expected
    assert parsed.uses_degrees is uses_degrees
    assert not parsed.value.has(sp.Float)


def test_decimal_is_an_exact_rational() -> None:
    value = parse_expression("0.4318").value
    assert isinstance(value, sp.Rational)
    assert value == sp.Rational(4318, 10000)
    assert value != sp.Float(0.4318)  # not the binary float


def test_cos_of_half_pi_is_exactly_zero() -> None:
    half_pi = parse_expression("pi/2").value
    assert sp.cos(half_pi) is sp.S.Zero
    assert sp.sin(half_pi) is sp.S.One
    assert sp.cos(parse_expression("-90deg").value) is sp.S.Zero
    assert sp.sin(parse_expression("180deg").value) is sp.S.Zero


@pytest.mark.parametrize(
    "text",
    [
        '__import__("os")',
        "__import__('os').system('echo hi')",
        "pi**2",
        "2**10",
        "1/0",
        "1/(1-1)",
        "1/(pi-pi)",
        "x",
        "e",
        "E",
        "sin(1)",
        "cos(pi)",
        "pi.real",
        "(1).real",
        "",
        "   ",
        "\n",
        "(1",
        "1)",
        "()",
        "1e999",
        "1e-999",
        "1" * 300,
        "1+" * 150 + "1",
        "(" * 20 + "1" + ")" * 20,
        "lambda: 1",
        "1 2",
        "pi pi",
        "1+",
        "*1",
        "deg",
        "90degdeg",
        "90 deg deg",
        "pideg",
        "1_000",
        "0x10",
        "1,5",
        "1;2",
        "[1]",
        "1 % 2",
        "1 // 2",
        "Pi",
        "PI",
        "inf",
        "nan",
        "1e",
        "1.2.3",
        "True",
        "None",
        "²",
    ],
)
def test_rejected_expressions(text: str) -> None:
    with pytest.raises(ExpressionError):
        parse_expression(text)


def test_length_limit_boundary() -> None:
    at_limit = "1+" * ((MAX_LENGTH - 1) // 2) + "1"
    at_limit = at_limit.ljust(MAX_LENGTH)
    assert len(at_limit) == MAX_LENGTH
    assert parse_expression(at_limit).value == (MAX_LENGTH - 1) // 2 + 1
    with pytest.raises(ExpressionError, match="longer"):
        parse_expression(at_limit + " ")


def test_nesting_limit() -> None:
    assert parse_expression("(" * 10 + "1" + ")" * 10).value == 1
    with pytest.raises(ExpressionError, match="nesting"):
        parse_expression("(" * 20 + "1" + ")" * 20)


def test_error_messages_say_what_is_wrong() -> None:
    with pytest.raises(ExpressionError, match="division by zero"):
        parse_expression("1/0")
    with pytest.raises(ExpressionError, match="empty"):
        parse_expression("")
    with pytest.raises(ExpressionError, match="exponent"):
        parse_expression("1e999")
    with pytest.raises(ExpressionError, match="'x'"):
        parse_expression("x")


def test_expression_error_is_a_value_error() -> None:
    assert issubclass(ExpressionError, ValueError)


# ---------------------------------------------------------------- exact_from_yaml


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (0, sp.Integer(0)),
        (-3, sp.Integer(-3)),
        (10**40, sp.Integer(10**40)),
        (0.4318, sp.Rational(4318, 10000)),
        (-9.81, sp.Rational(-981, 100)),
        (1.8e-3, sp.Rational(18, 10000)),
        (0.1, sp.Rational(1, 10)),
        (1e300, sp.Integer(10) ** 300),
        ("pi/2", pi / 2),
        ("-90deg", -pi / 2),
        ("0.15005", sp.Rational("0.15005")),
    ],
)
def test_exact_from_yaml_values(value: object, expected: sp.Expr) -> None:
    result = exact_from_yaml(value)
    assert result == expected
    assert not result.has(sp.Float)


@pytest.mark.parametrize(
    "value",
    [
        True,
        False,
        None,
        [1],
        [],
        {"a": 1},
        (1, 2),
        b"1",
        1j,
        float("nan"),
        float("inf"),
        float("-inf"),
        "nan",
        "inf",
        "pi**2",
        "",
    ],
    ids=repr,
)
def test_exact_from_yaml_rejections(value: object) -> None:
    with pytest.raises(ExpressionError):
        exact_from_yaml(value)


@pytest.mark.parametrize(
    "value",
    [1e-301, 5e-324, 2.2250738585072014e-308, 1e301, 1.7976931348623157e308, -1e-310],
)
def test_exact_from_yaml_extreme_finite_floats(value: float) -> None:
    assert float(exact_from_yaml(value)) == value


# Finite floats of any magnitude round-trip (see the extreme cases above).
_finite_floats = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=500, deadline=None)
@given(_finite_floats)
def test_floats_round_trip_exactly(x: float) -> None:
    value = exact_from_yaml(x)
    assert isinstance(value, sp.Rational)
    # converted with correct rounding: sympy's float() of a Rational rounds twice for
    # subnormals (282660604309847e-323 came back one ulp off)
    assert float(Fraction(int(value.p), int(value.q))) == x
    # The decimal written in the file is what is kept, not the binary approximation.
    assert value == sp.Rational(repr(x))


@settings(max_examples=300, deadline=None)
@given(st.integers(min_value=-(10**30), max_value=10**30))
def test_integers_are_exact(n: int) -> None:
    assert exact_from_yaml(n) == sp.Integer(n)
    assert parse_expression(str(n)).value == n


_GRAMMAR_PIECES = [
    *"0123456789",
    ".",
    "e",
    "E",
    "+",
    "-",
    "*",
    "/",
    "(",
    ")",
    " ",
    "\t",
    "pi",
    "deg",
    "1e300",
    "1e-300",
    "x",
    "_",
    "**",
    ".real",
    "__import__",
    "'",
    "٣",
    "\u2003",
]


@settings(max_examples=500, deadline=None)
@given(st.one_of(st.text(max_size=80), st.lists(st.sampled_from(_GRAMMAR_PIECES)).map("".join)))
def test_random_text_raises_only_expression_error(text: str) -> None:
    try:
        parsed = parse_expression(text)
    except ExpressionError:
        return
    value = parsed.value
    assert isinstance(value, sp.Expr)
    assert value.is_number
    assert value.free_symbols == set()
    assert not value.has(sp.Float)
    assert value.is_real
    assert value.is_finite


@settings(max_examples=200, deadline=None)
@given(
    st.one_of(
        st.none(),
        st.booleans(),
        st.floats(),
        st.lists(st.integers(), max_size=3),
        st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
        st.text(max_size=40),
    )
)
def test_exact_from_yaml_raises_only_expression_error(value: object) -> None:
    try:
        result = exact_from_yaml(value)
    except ExpressionError:
        return
    assert isinstance(result, sp.Expr)
    assert result.is_number
