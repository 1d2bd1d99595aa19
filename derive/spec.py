"""Function specifications: what a generated function computes, as data (no text)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import sympy as sp

if TYPE_CHECKING:
    from derive.model.robot import Robot
    from derive.optimise.cse import OptimizedFunction


@dataclass(frozen=True)
class Arg:
    """An input array: its name, shape and one sympy symbol per entry (row-major)."""

    name: str
    shape: tuple[int, ...]
    symbols: tuple[sp.Symbol, ...]
    doc: str


@dataclass(frozen=True)
class Output:
    """An output array: its name, shape and one expression per entry (row-major)."""

    name: str
    shape: tuple[int, ...]
    exprs: tuple[sp.Expr, ...]
    doc: str
    dtype: str = "real"  # "int": integral values written to an int array


@dataclass(frozen=True)
class Guard:
    """A precondition: the function fails with `status` when `expr` < the tolerance macro.

    The outputs are then set to zero; `expr` must be non-negative by construction.
    """

    expr: sp.Expr
    status: str
    tolerance: str
    meaning: str


@dataclass(frozen=True)
class FunctionSpec:
    """A generated function: name (without robot prefix), documentation, inputs, outputs."""

    name: str
    summary: str
    details: tuple[str, ...]
    inputs: tuple[Arg, ...]
    outputs: tuple[Output, ...]
    guards: tuple[Guard, ...] = field(default=())
    baseline_ops: dict[str, int] | None = None
    form: str = ""
    # placeholder symbols for numeric parameters and their values: CSE may run before they
    # are substituted, so that sympy does not distribute numbers over shared sums
    constants: tuple[tuple[sp.Symbol, sp.Expr], ...] = ()
    # named intermediate results (symbol, expression over inputs and earlier symbols), for
    # algorithms whose expression trees would otherwise nest exponentially (an LDL^T solve)
    definitions: tuple[tuple[sp.Symbol, sp.Expr], ...] = ()
    # an int computed like an output and returned by the C function (Python: extra output)
    returns: Output | None = None
    codes: tuple[str, ...] = ()  # status codes the function can produce besides its guards'
    # also try factoring sums by sin/cos before CSE (worth it for the small kinematic
    # functions; too slow on the large dynamics and ik trees)
    prefactor: bool = False
    # extra fields of the function's manifest entry (JSON values), e.g. a pruned model's
    # certified error bounds and workspace, which the harness checks
    record: tuple[tuple[str, Any], ...] = ()

    @property
    def returns_status(self) -> bool:
        return bool(self.guards)

    @property
    def returns_int(self) -> bool:
        """Whether the C function returns an int (a guard status or `returns`)."""
        return bool(self.guards) or self.returns is not None


def size(shape: tuple[int, ...]) -> int:
    """Number of entries of an array of this shape."""
    total = 1
    for extent in shape:
        total *= extent
    return total


def matrix_symbols(name: str, count: int) -> tuple[sp.Symbol, ...]:
    """Real symbols name_0 .. name_{count-1} for the entries of an input array."""
    return tuple(sp.Symbol(f"{name}_{i}", real=True) for i in range(count))


def joint_input(robot: Robot) -> Arg:
    """The joint vector q (rad for revolute joints, m for prismatic ones)."""
    return Arg("q", (robot.n,), matrix_symbols("q", robot.n), "joint positions (rad or m)")


def velocity_input(robot: Robot) -> Arg:
    """The joint velocities qd."""
    return Arg("qd", (robot.n,), matrix_symbols("qd", robot.n), "joint velocities (rad/s or m/s)")


def flat(matrix: sp.Matrix) -> tuple[sp.Expr, ...]:
    """Row-major entries of a matrix."""
    return tuple(matrix[i, j] for i in range(matrix.rows) for j in range(matrix.cols))


@dataclass(frozen=True)
class Declared:
    """A generated function as the registry knows it before deriving: its name and the
    verify module (verify/<check>.py) whose checks compare it with the numeric reference."""

    name: str
    check: str


# (robot, the functions of the groups it uses, the functions wanted or None for all) -> the
# group's functions (at least the wanted ones it can make for this robot)
GroupBuilder = Callable[
    ["Robot", Sequence["OptimizedFunction"], frozenset[str] | None], list["OptimizedFunction"]
]


@dataclass(frozen=True)
class Group:
    """Functions derived together in one job (they share their chains or models): the
    stage they belong to, what they are, how they are built and what they build on."""

    name: str
    stage: str
    functions: tuple[Declared, ...]
    build: GroupBuilder
    # functions of other groups it builds on: it starts when the groups making them are done
    uses: tuple[str, ...] = ()
    # start order among groups without `uses`: the longer derivations first, so that the
    # short ones fill the other processes at the end
    start: int = 0

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.functions)
