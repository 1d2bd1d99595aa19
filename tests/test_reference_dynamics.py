"""The numpy dynamics reference (verify/reference_dynamics.py) against itself (RNEA vs CRBA,
energies, finite differences, energy balance) and against textbook closed forms."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from tests.conftest import ROOT
from verify import reference_dynamics as rd
from verify.robot_data import NumericRobot, placement_matrix, read_robot, rpy_matrix

ROBOT_PATHS = [
    ROOT / "robots" / "puma560.yaml",
    ROOT / "robots" / "stanford.yaml",
    *sorted((ROOT / "tests" / "data" / "robots").glob("*.yaml")),
]
N = 200
G0 = 9.81

# Identities between two exact computations (RNEA vs CRBA, 1/2 qd^T A qd vs the velocity
# propagation): rounding only, ~1e-14 of torques up to ~100 N m.
TOL_IDENTITY = 1e-10
# Central differences of U and A in q with step 1e-5: truncation h^2/6 |f'''| ~ 2e-11 * 200,
# rounding ~eps |f| / h ~ 2e-16 * 200 / 1e-5 = 4e-9; measured <= 4e-9 on these robots.
FD_STEP_Q = 1e-5
TOL_FD_Q = 1e-7
# Energy balance: dE/dt by a central difference of E over t -> +-h along the second-order
# Taylor trajectory (q +- h qd + h^2/2 qdd, qd +- h qdd); its error is O(h^2) with a large
# constant (q''' terms, up to ~5e3 here), so h = 1e-6: truncation ~5e-9, rounding
# ~eps |E| / h ~ 2e-16 * 200 J / 1e-6 = 4e-8 (measured <= 3e-8 W). A wrong Coriolis term
# would be off by O(1) W at these speeds.
FD_STEP_T = 1e-6
TOL_POWER = 1e-6


def assert_close(name: str, actual: np.ndarray, expected: np.ndarray, tol: float) -> None:
    """Absolute error over max(1, max |expected|), with the worst sample and entry named."""
    diff = np.abs(np.asarray(actual) - np.asarray(expected))
    scale = max(1.0, float(np.abs(expected).max()))
    worst = np.unravel_index(int(np.argmax(diff)), diff.shape)
    assert diff.max() <= tol * scale, (
        f"{name}: error {diff.max():.3e} > {tol:.1e} * {scale:.3g} at index {worst}: "
        f"{np.asarray(actual)[worst]!r} vs {np.asarray(expected)[worst]!r}"
    )


def states(robot: NumericRobot, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q = robot.lower + (robot.upper - robot.lower) * rng.random((N, robot.n))
    return q, rng.normal(size=(N, robot.n)), rng.normal(size=(N, robot.n))


def with_friction(robot: NumericRobot, seed: int = 3) -> NumericRobot:
    rng = np.random.default_rng(seed)
    return dataclasses.replace(
        robot, viscous=rng.uniform(0.1, 2.0, robot.n), coulomb=rng.uniform(0.1, 1.0, robot.n)
    )


def energy(robot: NumericRobot, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    return rd.kinetic_energy(robot, q, qd) + rd.potential_energy(robot, q)


def write_robot(tmp_path: Path, data: dict[str, Any]) -> NumericRobot:
    path = tmp_path / f"{data['name']}.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return read_robot(path)


@pytest.fixture(params=ROBOT_PATHS, ids=[p.stem for p in ROBOT_PATHS], scope="module")
def robot(request: pytest.FixtureRequest) -> NumericRobot:
    return read_robot(request.param)


# --- identities on every robot --------------------------------------------------------------


def test_rnea_equals_mass_matrix_bias_gravity_friction(robot: NumericRobot) -> None:
    robot = with_friction(robot)
    q, qd, qdd = states(robot)
    qd[::7, 0] = 0.0  # sign(0) = 0
    expected = (
        np.einsum("nij,nj->ni", rd.mass_matrix(robot, q), qdd)
        + rd.bias(robot, q, qd)
        + rd.gravity_torque(robot, q)
        + robot.viscous * qd
        + robot.coulomb * np.sign(qd)
    )
    assert_close("rnea", rd.rnea(robot, q, qd, qdd), expected, TOL_IDENTITY)


def test_mass_matrix_symmetric_positive_definite(robot: NumericRobot) -> None:
    q, _, _ = states(robot)
    A = rd.mass_matrix(robot, q)
    assert_close("A - A^T", A, np.swapaxes(A, 1, 2), 1e-14)
    assert np.linalg.eigvalsh(A).min() > 0
    np.linalg.cholesky(A)


def test_kinetic_energy_is_the_mass_matrix_quadratic_form(robot: NumericRobot) -> None:
    """For a symmetric A, qd^T A qd over many qd pins down all of A: this checks the CRBA
    against the link velocities of the forward propagation."""
    q, qd, _ = states(robot)
    quadratic = 0.5 * np.einsum("ni,nij,nj->n", qd, rd.mass_matrix(robot, q), qd)
    assert_close("kinetic energy", rd.kinetic_energy(robot, q, qd), quadratic, TOL_IDENTITY)


def _dq(f: Any, q: np.ndarray, n: int) -> np.ndarray:
    """Central differences of f along each q_k, stacked on a new last axis."""
    h = FD_STEP_Q
    return np.stack([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(n)], axis=-1)


def test_gravity_torque_is_gradient_of_potential_energy(robot: NumericRobot) -> None:
    q, _, _ = states(robot)
    fd = _dq(lambda x: rd.potential_energy(robot, x), q, robot.n)
    assert_close("dU/dq", rd.gravity_torque(robot, q), fd, TOL_FD_Q)


def test_bias_from_christoffel_symbols_of_the_mass_matrix(robot: NumericRobot) -> None:
    """b_i = sum_jk (dA_ij/dq_k - 1/2 dA_jk/dq_i) qd_j qd_k (Lagrange's equations)."""
    q, qd, _ = states(robot)
    dA = _dq(lambda x: rd.mass_matrix(robot, x), q, robot.n)  # dA[:, i, j, k] = dA_ij/dq_k
    christoffel = np.einsum("nijk,nj,nk->ni", dA, qd, qd) - 0.5 * np.einsum(
        "njki,nj,nk->ni", dA, qd, qd
    )
    assert_close("bias", rd.bias(robot, q, qd), christoffel, TOL_FD_Q)


@pytest.mark.parametrize("torque", ["zero", "random"])
def test_energy_balance_along_forward_dynamics(robot: NumericRobot, torque: str) -> None:
    """Frictionless: dE/dt = qd . tau (0 for zero torque), qdd = A^-1 (tau - b - G)."""
    q, qd, _ = states(robot)
    rng = np.random.default_rng(5)
    tau = np.zeros_like(q) if torque == "zero" else 10 * rng.normal(size=q.shape)
    rhs = tau - rd.bias(robot, q, qd) - rd.gravity_torque(robot, q)
    qdd = np.linalg.solve(rd.mass_matrix(robot, q), rhs[..., None])[..., 0]
    assert_close(
        "rnea(forward dynamics)", rd.rnea(robot, q, qd, qdd, friction=False), tau, TOL_IDENTITY
    )
    h = FD_STEP_T
    later = energy(robot, q + h * qd + h * h / 2 * qdd, qd + h * qdd)
    earlier = energy(robot, q - h * qd + h * h / 2 * qdd, qd - h * qdd)
    power = np.einsum("ni,ni->n", qd, tau)
    diff = np.abs((later - earlier) / (2 * h) - power)
    assert diff.max() <= TOL_POWER, f"dE/dt - qd.tau = {diff.max():.3e}"


def test_energy_dissipated_by_friction(robot: NumericRobot) -> None:
    """With friction, dE/dt = qd . (tau - viscous qd - coulomb sign(qd))."""
    robot = with_friction(robot)
    q, qd, _ = states(robot)
    tau = 10 * np.random.default_rng(6).normal(size=q.shape)
    rhs = tau - rd.rnea(robot, q, qd, np.zeros_like(q))
    qdd = np.linalg.solve(rd.mass_matrix(robot, q), rhs[..., None])[..., 0]
    h = FD_STEP_T
    later = energy(robot, q + h * qd + h * h / 2 * qdd, qd + h * qdd)
    earlier = energy(robot, q - h * qd + h * h / 2 * qdd, qd - h * qdd)
    friction = robot.viscous * qd + robot.coulomb * np.sign(qd)
    power = np.einsum("ni,ni->n", qd, tau - friction)
    diff = np.abs((later - earlier) / (2 * h) - power)
    assert diff.max() <= TOL_POWER, f"dE/dt - qd.(tau - friction) = {diff.max():.3e}"


def test_gravity_is_in_the_world_frame_and_the_tool_is_massless(robot: NumericRobot) -> None:
    """Turning the base and gravity by the same rotation changes no torque; nor does the tool."""
    R = np.eye(4)
    R[:3, :3] = rpy_matrix(0.4, -1.1, 2.0)
    turned = dataclasses.replace(
        robot,
        base=R @ robot.base,
        gravity=R[:3, :3] @ robot.gravity,
        tool=placement_matrix({"xyz": [0.3, -0.2, 0.5], "rpy": [1, 2, 3]}),
    )
    q, qd, qdd = states(robot)
    assert_close(
        "turned rnea", rd.rnea(turned, q, qd, qdd), rd.rnea(robot, q, qd, qdd), TOL_IDENTITY
    )
    assert_close("turned A", rd.mass_matrix(turned, q), rd.mass_matrix(robot, q), TOL_IDENTITY)
    assert_close(
        "turned U",
        rd.potential_energy(turned, q) - rd.potential_energy(turned, q[:1]),
        rd.potential_energy(robot, q) - rd.potential_energy(robot, q[:1]),
        TOL_IDENTITY,
    )


def test_single_sample_shapes(robot: NumericRobot) -> None:
    q, qd, qdd = (x[0] for x in states(robot))
    assert rd.rnea(robot, q, qd, qdd).shape == (1, robot.n)
    assert rd.mass_matrix(robot, q).shape == (1, robot.n, robot.n)
    assert rd.gravity_torque(robot, q).shape == (1, robot.n)
    assert rd.bias(robot, q, qd).shape == (1, robot.n)
    assert rd.kinetic_energy(robot, q, qd).shape == (1,)
    assert rd.potential_energy(robot, q).shape == (1,)
    with pytest.raises(ValueError, match="expected shape"):
        rd.mass_matrix(robot, np.zeros((3, robot.n + 1)))


# --- robot data -----------------------------------------------------------------------------


def test_read_robot_inertial_data(tmp_path: Path) -> None:
    robot = write_robot(
        tmp_path,
        {
            "name": "data",
            "convention": "standard",
            "gravity": [0, "1/2", -9.81],
            "links": [
                _link(mass="3/2", com=[0.1, "1/5", -0.3], inertia=[1, 2, 3, 0.1, 0.2, 0.3]),
                _link(motor_inertia=0.25, viscous=0.5, coulomb="3/4"),
            ],
        },
    )
    np.testing.assert_array_equal(robot.gravity, [0, 0.5, -9.81])
    np.testing.assert_array_equal(robot.mass, [1.5, 1.0])
    np.testing.assert_array_equal(robot.com, [[0.1, 0.2, -0.3], [0, 0, 0]])
    np.testing.assert_array_equal(robot.inertia[0], [[1, 0.1, 0.2], [0.1, 2, 0.3], [0.2, 0.3, 3]])
    np.testing.assert_array_equal(robot.motor_inertia, [0, 0.25])
    np.testing.assert_array_equal(robot.viscous, [0, 0.5])  # absent -> 0
    np.testing.assert_array_equal(robot.coulomb, [0, 0.75])


def test_puma_link1_massless_with_iyy_only() -> None:
    """PUMA link 1 has m = 0 and Iyy = 0.35; frame 1's y axis is joint 1's axis (alpha1 = pi/2),
    so it adds exactly 0.35 to A[0, 0] at every q (a body attached to frame 0 would add 0)."""
    puma = read_robot(ROOT / "robots" / "puma560.yaml")
    assert puma.mass[0] == 0 and puma.inertia[0, 1, 1] == 0.35
    bare = dataclasses.replace(
        puma, inertia=np.concatenate([np.zeros((1, 3, 3)), puma.inertia[1:]])
    )
    q, _, _ = states(puma)
    difference = rd.mass_matrix(puma, q) - rd.mass_matrix(bare, q)
    expected = np.zeros_like(difference)
    expected[:, 0, 0] = 0.35
    assert_close("A - A(no link 1)", difference, expected, 1e-13)


def test_puma_gravity_matches_corke_toolbox() -> None:
    """Same PUMA parameters as Corke's mdl_puma560; its documented gravload values (4 decimals)
    at qz = 0 and qn = (0, 45deg, 180deg, 0, 45deg, 0)."""
    puma = read_robot(ROOT / "robots" / "puma560.yaml")
    qn = np.array([0, np.pi / 4, np.pi, 0, np.pi / 4, 0])
    G = rd.gravity_torque(puma, np.stack([np.zeros(6), qn]))
    np.testing.assert_allclose(G[0], [0, 37.4837, 0.2489, 0, 0, 0], atol=5e-5)
    np.testing.assert_allclose(G[1], [0, 31.6399, 6.0351, 0, 0.0283, 0], atol=5e-5)


# --- closed forms ---------------------------------------------------------------------------


def _link(**fields: Any) -> dict[str, Any]:
    link: dict[str, Any] = {
        "joint": "revolute",
        "alpha": 0,
        "a": 0,
        "d": 0,
        "theta": 0,
        "limits": [-3, 3],
        "mass": 1,
        "com": [0, 0, 0],
        "inertia": [0, 0, 0, 0, 0, 0],
        "motor_inertia": 0,
    }
    link.update(fields)
    return link


def test_single_pendulum(tmp_path: Path) -> None:
    """One revolute link, COM at distance l from a horizontal axis, q = 0 hanging down:
    tau = m g l sin q + (Izz + m l^2 + Im) qdd. The base is turned (roll 90deg: z0 = -y_world)
    and theta = -pi/2, so the COM is at (l sin q, 0, -l cos q); products of inertia that do not
    involve the axis must not matter."""
    m, length, Izz, Im = 2.5, 0.7, 0.03, 0.4
    pendulum = write_robot(
        tmp_path,
        {
            "name": "pendulum",
            "convention": "standard",
            "gravity": [0, 0, -G0],
            "base": {"rpy": ["90deg", 0, 0]},
            "tool": {"xyz": [0.5, 0, 0]},
            "links": [
                _link(
                    theta="-pi/2",
                    a=0.2,
                    mass=m,
                    com=[length - 0.2, 0, 0],
                    inertia=[0.01, 0.02, Izz, 0.004, 0.003, 0.002],
                    motor_inertia=Im,
                )
            ],
        },
    )
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-3, 3, (N, 1)) for _ in range(3))
    expected = m * G0 * length * np.sin(q) + (Izz + m * length**2 + Im) * qdd
    assert_close("pendulum rnea", rd.rnea(pendulum, q, qd, qdd), expected, TOL_IDENTITY)
    assert_close(
        "pendulum A", rd.mass_matrix(pendulum, q)[:, :, 0], Izz + m * length**2 + Im + 0 * q, 1e-13
    )
    assert_close("pendulum b", rd.bias(pendulum, q, qd), 0 * q, 1e-13)
    assert_close(
        "pendulum U", rd.potential_energy(pendulum, q), -m * G0 * length * np.cos(q[:, 0]), 1e-13
    )
    T = 0.5 * (Izz + m * length**2 + Im) * qd[:, 0] ** 2
    assert_close("pendulum T", rd.kinetic_energy(pendulum, q, qd), T, 1e-13)


def test_prismatic_lift(tmp_path: Path) -> None:
    """A vertical prismatic joint (modified DH: along z1 = z0 = up): tau = (m + Im) qdd + m g."""
    m, Im = 3.0, 0.5
    lift = write_robot(
        tmp_path,
        {
            "name": "lift",
            "convention": "modified",
            "gravity": [0, 0, -G0],
            "links": [
                _link(
                    joint="prismatic",
                    d=0.1,
                    limits=[0, 1],
                    mass=m,
                    com=[0.2, 0.1, 0.3],
                    inertia=[0.1, 0.2, 0.3, 0, 0, 0],
                    motor_inertia=Im,
                )
            ],
        },
    )
    rng = np.random.default_rng(2)
    q, qd, qdd = (rng.uniform(0, 1, (N, 1)) for _ in range(3))
    assert_close("lift rnea", rd.rnea(lift, q, qd, qdd), (m + Im) * qdd + m * G0, TOL_IDENTITY)
    assert_close("lift U", rd.potential_energy(lift, q), m * G0 * (q[:, 0] + 0.1 + 0.3), 1e-13)


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_two_link_planar_arm(tmp_path: Path, convention: str) -> None:
    """Spong, Hutchinson and Vidyasagar, "Robot Modeling and Control" (2006), Sec. 7.4.2:
    planar elbow arm, link lengths l1, l2, COMs at lc1, lc2 along the links, inertias I1, I2
    about the COMs (axis z), q from the x axis, gravity along -y. Motor inertias on A's
    diagonal. In standard DH frame i sits at the distal end of link i (com x = lc - l); in
    modified DH at its joint (com x = lc; link 2's frame is a = l1 along x1)."""
    m1, m2, l1, l2, lc1, lc2, I1, I2, Im1, Im2 = 3.0, 2.0, 0.5, 0.4, 0.2, 0.15, 0.05, 0.02, 0.3, 0.1
    if convention == "standard":
        rows = [{"a": l1, "com": [lc1 - l1, 0, 0]}, {"a": l2, "com": [lc2 - l2, 0, 0]}]
    else:
        rows = [{"a": 0, "com": [lc1, 0, 0]}, {"a": l1, "com": [lc2, 0, 0]}]
    arm = write_robot(
        tmp_path,
        {
            "name": f"planar_{convention}",
            "convention": convention,
            "gravity": [0, -G0, 0],
            "links": [
                _link(mass=m1, inertia=[0.01, 0.02, I1, 0, 0, 0], motor_inertia=Im1, **rows[0]),
                _link(mass=m2, inertia=[0.03, 0.01, I2, 0, 0, 0], motor_inertia=Im2, **rows[1]),
            ],
        },
    )
    rng = np.random.default_rng(4)
    q, qd, qdd = (rng.uniform(-3, 3, (N, 2)) for _ in range(3))
    c2 = np.cos(q[:, 1])
    d11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2 + Im1
    d12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    d22 = m2 * lc2**2 + I2 + Im2 + 0 * c2
    D = np.stack([np.stack([d11, d12], -1), np.stack([d12, d22], -1)], -2)
    h = -m2 * l1 * lc2 * np.sin(q[:, 1])
    b = np.stack([2 * h * qd[:, 0] * qd[:, 1] + h * qd[:, 1] ** 2, -h * qd[:, 0] ** 2], -1)
    phi2 = m2 * lc2 * G0 * np.cos(q[:, 0] + q[:, 1])
    phi = np.stack([(m1 * lc1 + m2 * l1) * G0 * np.cos(q[:, 0]) + phi2, phi2], -1)
    assert_close("planar A", rd.mass_matrix(arm, q), D, 1e-13)
    assert_close("planar b", rd.bias(arm, q, qd), b, 1e-13)
    assert_close("planar G", rd.gravity_torque(arm, q), phi, 1e-13)
    tau = np.einsum("nij,nj->ni", D, qdd) + b + phi
    assert_close("planar rnea", rd.rnea(arm, q, qd, qdd), tau, TOL_IDENTITY)


def test_friction_terms_exactly_as_specified(tmp_path: Path) -> None:
    """viscous * qd + coulomb * sign(qd), sign(0) = 0, only when friction=True; A, b, G and the
    energies do not see friction."""
    base = read_robot(ROOT / "tests" / "data" / "robots" / "oddball.yaml")
    data = yaml.safe_load((ROOT / "tests" / "data" / "robots" / "oddball.yaml").read_text())
    data["name"] = "oddball_friction"
    viscous, coulomb = [0.5, 1.5, 0, 2.0, 0.25], [0.3, 0, 0.7, 1.1, 0.05]
    for link, v, c in zip(data["links"], viscous, coulomb, strict=True):
        link["viscous"], link["coulomb"] = v, c
    robot = write_robot(tmp_path, data)
    np.testing.assert_array_equal(robot.viscous, viscous)
    np.testing.assert_array_equal(robot.coulomb, coulomb)
    q, qd, qdd = states(robot)
    qd[: N // 2 : 3] = 0.0  # whole rows at rest
    qd[1::5, 2] = 0.0
    qd[2::5, 3] = -0.0
    with_f = rd.rnea(robot, q, qd, qdd)
    without = rd.rnea(robot, q, qd, qdd, friction=False)
    expected = np.asarray(viscous) * qd + np.asarray(coulomb) * np.sign(qd)
    assert_close("friction", with_f - without, expected, 1e-14)
    assert np.all((with_f - without)[qd == 0] == 0)
    rigid = rd.rnea(base, q, qd, qdd, friction=False)  # oddball.yaml has friction of its own
    assert_close("no friction", without, rigid, 0.0)
    assert_close("friction default on", with_f, rigid + expected, 1e-14)
    assert_close("A", rd.mass_matrix(robot, q), rd.mass_matrix(base, q), 0.0)
    assert_close("b", rd.bias(robot, q, qd), rd.bias(base, q, qd), 0.0)
    assert_close("G", rd.gravity_torque(robot, q), rd.gravity_torque(base, q), 0.0)
    assert_close("T", rd.kinetic_energy(robot, q, qd), rd.kinetic_energy(base, q, qd), 0.0)
    assert_close("U", rd.potential_energy(robot, q), rd.potential_energy(base, q), 0.0)
