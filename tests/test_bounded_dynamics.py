"""Dynamics on general geometry: the substituted forms that are always there (composite rigid
bodies for A, Newton-Euler substituted on the fly for G, the velocity matrices and the
regressor) agree with verify's independent reference or with the tree forms they stand in
for, and the expression-size budget leaves the tree forms out where they would explode."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp
import yaml
from sympy.simplify.cse_main import tree_cse

from derive.dynamics import elementary as el
from derive.dynamics import functions as dc
from derive.dynamics import newton_euler as dyn
from derive.model import load_robot_file
from derive.optimise.node_count import TREE_BUDGET, affordable, tree_size
from derive.optimise.substitution import Namer
from derive.spec import flat, joint_input
from verify import reference_dynamics as rd
from verify.robot_data import read_robot

REPO = Path(__file__).resolve().parents[1]
# relative to the largest entry: both sides are exact models evaluated in double
AGREEMENT = 1e-11


def _general_chain(tmp_path: Path, convention: str, joints: str) -> Path:
    """A chain with every twist, length and offset non-special (random, fixed seed)."""
    rng = np.random.default_rng(7)
    links = []
    for kind in joints:
        prismatic = kind == "P"
        links.append(
            {
                "joint": "prismatic" if prismatic else "revolute",
                "alpha": round(float(rng.uniform(-3, 3)), 3),
                "a": round(float(rng.uniform(0.02, 0.4)), 3),
                "d": 0 if prismatic else round(float(rng.uniform(0.02, 0.4)), 3),
                "theta": round(float(rng.uniform(-3, 3)), 3) if prismatic else 0,
                "limits": [0, 0.5] if prismatic else [-3, 3],
                "mass": round(float(rng.uniform(0.5, 5)), 3),
                "com": [round(float(c), 3) for c in rng.uniform(-0.2, 0.2, 3)],
                "inertia": [0.05, 0.06, 0.07, 0.001, -0.002, 0.003],
                "motor_inertia": 0.1,
            }
        )
    data = {
        "name": "general",
        "convention": convention,
        "gravity": [0, 0, -9.81],
        "links": links,
    }
    path = tmp_path / "general.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _constant_values(constants: tuple[tuple[sp.Symbol, sp.Expr], ...]) -> list[float]:
    """The bound constants in double, shared subtrees evaluated once (the grouped parameters
    are DAGs of exact numbers whose trees sympy's N would walk in full, for minutes)."""
    function = sp.lambdify([], [v for _, v in constants], modules="math", cse=True)
    return [float(v) for v in function()]


def _evaluate(
    exprs: list[sp.Expr],
    definitions: tuple[tuple[sp.Symbol, sp.Expr], ...],
    constants: tuple[tuple[sp.Symbol, sp.Expr], ...],
    values: dict[sp.Symbol, float],
) -> np.ndarray:
    """Numbers of expressions that use named definitions (evaluated in order), in double."""
    names = [*values, *(s for s, _ in constants)]

    def shared(wrapped: list[sp.Expr]) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[sp.Expr]]:
        replacements, reduced = tree_cse(list(wrapped), sp.numbered_symbols("_e"), {}, "none", ())
        return [*definitions, *replacements], reduced

    function = sp.lambdify(names, list(exprs), modules="math", cse=shared)
    numbers = [*values.values(), *_constant_values(constants)]
    return np.array(function(*numbers), dtype=float)


@pytest.mark.parametrize(
    ("convention", "joints"),
    # RRP: a prismatic last link, whose frame the grouping turns and moves along its axis
    [("standard", "RPRR"), ("modified", "RRPR"), ("standard", "RRRRR"), ("modified", "RRP")],
)
@pytest.mark.parametrize("grouped", [False, True])
def test_composite_mass_matrix_is_the_reference_one(
    tmp_path: Path, convention: str, joints: str, grouped: bool
) -> None:
    path = _general_chain(tmp_path, convention, joints)
    robot, reference = load_robot_file(path), read_robot(path)
    q = joint_input(robot)
    model = dc.baked_model(robot, q, grouped=grouped)
    name = Namer("_t")
    A = el.composite_mass_matrix(model.frames, name)
    rng = np.random.default_rng(3)
    n = robot.n
    for _ in range(3):
        qv = rng.uniform(-2, 2, n)
        got = _evaluate(
            flat(A), tuple(name.definitions), model.constants, dict(zip(q.symbols, qv, strict=True))
        ).reshape(n, n)
        want = rd.mass_matrix(reference, qv)
        assert np.abs(got - want).max() <= AGREEMENT * np.abs(want).max()


def test_substituted_velocity_matrices_and_regressor_match_the_tree_forms(
    tmp_path: Path,
) -> None:
    """The fallbacks against the tree forms, which the harness checks on every robot."""
    path = _general_chain(tmp_path, "standard", "RPR")
    robot = load_robot_file(path)
    q = joint_input(robot)
    n = robot.n
    qd = sp.symbols(f"qd:{n}")
    qdd = sp.symbols(f"qdd:{n}")
    model = dc.baked_model(robot, q)
    rng = np.random.default_rng(5)
    values = dict(zip([*q.symbols, *qd, *qdd], rng.uniform(-2, 2, 3 * n), strict=True))
    pairs = [
        (dyn.armstrong_c(model.frames), lambda name: dyn.armstrong_c(model.frames, name)),
        (
            dyn.armstrong_b(model.frames, qd),
            lambda name: dyn.armstrong_b_substituted(model.frames, name),
        ),
        (
            dyn.christoffel_matrix(model.frames, qd),
            lambda name: dyn.christoffel_matrix_substituted(model.frames, qd, name),
        ),
        (
            dyn.regressor(model.frames, qd, qdd, model.gravity),
            lambda name: dyn.regressor(model.frames, qd, qdd, model.gravity, name=name),
        ),
    ]
    for tree, substituted in pairs:
        name = Namer("_t")
        fallback = substituted(name)
        want = _evaluate(flat(tree), (), model.constants, values)
        got = _evaluate(flat(fallback), tuple(name.definitions), model.constants, values)
        assert np.abs(got - want).max() <= AGREEMENT * max(np.abs(want).max(), 1.0)


def test_the_budget_leaves_exploding_tree_forms_out(tmp_path: Path) -> None:
    """On a general 7-joint chain the trees of inverse dynamics pass the budget by orders of
    magnitude: only the substituted forms are derived, and A is the composite-body one."""
    path = _general_chain(tmp_path, "standard", "RRPRRRR")
    robot = load_robot_file(path)
    q = joint_input(robot)
    model = dc.baked_model(robot, q, grouped=True)
    n = robot.n
    zero = [sp.Integer(0)] * n
    qd, qdd = sp.symbols(f"qd:{n}"), sp.symbols(f"qdd:{n}")
    tau = dyn.newton_euler(model.frames, qd, qdd, model.gravity, products=True)
    assert tree_size(tau) > 10 * TREE_BUDGET
    assert not affordable(tau)
    forms = dc._rigid_torques(model, qd, qdd)
    assert list(forms) == ["newton-euler, substituted", "newton-euler, elementary factors"]
    assert list(dc._mass_matrices(model, q)) == ["composite rigid bodies"]
    G = dyn.newton_euler(model.frames, zero, zero, model.gravity)
    assert affordable(G)  # gravity's tree stays small enough to be tried


@pytest.mark.parametrize(
    ("convention", "joints"),
    [("standard", "RPRR"), ("modified", "RRPR"), ("standard", "RRP"), ("modified", "RRP")],
)
def test_newton_euler_through_elementary_factors_is_the_reference_one(
    tmp_path: Path, convention: str, joints: str
) -> None:
    """Rigid-body torques (no motor inertia, no friction) against verify's RNEA, grouped."""
    path = _general_chain(tmp_path, convention, joints)
    robot, reference = load_robot_file(path), read_robot(path)
    q = joint_input(robot)
    n = robot.n
    qd, qdd = sp.symbols(f"qd:{n}"), sp.symbols(f"qdd:{n}")
    model = dc.baked_model(robot, q, grouped=True)
    name = Namer("_t")
    tau = el.newton_euler_elementary(model.frames, qd, qdd, model.gravity, name)
    rng = np.random.default_rng(11)
    for _ in range(3):
        qv, qdv, qddv = (rng.uniform(-2, 2, n) for _ in range(3))
        values = dict(zip([*q.symbols, *qd, *qdd], [*qv, *qdv, *qddv], strict=True))
        got = _evaluate(tau, tuple(name.definitions), model.constants, values)
        motors = np.array([float(link.motor_inertia) for link in robot.links]) * qddv
        want = rd.rnea(reference, qv, qdv, qddv, friction=False) - motors
        assert np.abs(got - want).max() <= AGREEMENT * np.abs(want).max()
