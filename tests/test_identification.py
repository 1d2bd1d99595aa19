"""sim/identification.py: base parameters of the generated regressors and the least-squares
identification of the PUMA 560's (issue 7, item 3)."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

from generated.python import puma560_numpy as puma
from generated.python import stanford_numpy as stanford
from sim import identification as ident
from tests.conftest import ROOT

NOISE_LEVEL = 1e-4  # the example's: 0.01% of each joint's RMS torque


@pytest.fixture(scope="module")
def base() -> ident.BaseParameters:
    return ident.base_parameters(puma.regressor, puma.NQ, puma.LOWER, puma.UPPER, seed=7)


@pytest.fixture(scope="module")
def trajectory(base: ident.BaseParameters) -> ident.FourierTrajectory:
    return ident.exciting_trajectory(puma.regressor, base, puma.LOWER, puma.UPPER, seed=7)


def states(seed: int, samples: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return ident.random_states(puma.NQ, puma.LOWER, puma.UPPER, samples, rng)


def test_parameter_names_follow_the_generated_order() -> None:
    names = ident.parameter_names(6)
    assert len(names) == 78 and names[:3] == ["XX1", "XY1", "XZ1"] and names[-1] == "Fc6"
    assert names[13 + 9] == "M2"


def test_base_regressor_reproduces_the_full_one(base: ident.BaseParameters) -> None:
    """Y p == Y_b beta at fresh random states (not those base_parameters used), for the
    nominal and for random parameter vectors."""
    Y = puma.regressor(*states(123))
    rng = np.random.default_rng(1)
    for p in (puma.nominal_parameters(), rng.normal(size=78)):
        full = Y @ p
        reduced = ident.reduced_regressor(Y, base) @ ident.base_values(p, base)
        assert np.abs(reduced - full).max() <= 1e-9 * np.abs(full).max()
    assert ident.relative_reconstruction_error(Y, base, base.K) < 1e-12


def test_rank_and_base_set_do_not_depend_on_the_samples(base: ident.BaseParameters) -> None:
    other = ident.base_parameters(puma.regressor, puma.NQ, puma.LOWER, puma.UPPER, seed=99)
    assert base.rank == other.rank == 52
    np.testing.assert_array_equal(base.independent, other.independent)
    np.testing.assert_allclose(base.K, other.K, atol=1e-9)
    assert base.names == other.names
    # a clear gap in the singular values at the rank
    assert base.singular_values[base.rank - 1] > 1e-3 > 1e-12 > base.singular_values[base.rank]


def test_largest_residual_pivoting_finds_the_same_rank(base: ident.BaseParameters) -> None:
    other = ident.base_parameters(
        puma.regressor, puma.NQ, puma.LOWER, puma.UPPER, seed=3, pivoting="largest"
    )
    assert other.rank == base.rank
    Y = puma.regressor(*states(5))
    p = puma.nominal_parameters()
    assert np.allclose(ident.reduced_regressor(Y, other) @ ident.base_values(p, other), Y @ p)


def test_known_groupings(base: ident.BaseParameters) -> None:
    """Structural facts of the PUMA: Im1 only acts with the link-1 inertia about joint 1's
    axis (YY1 in the DH frame 1), XX1 is invisible, Im2 is grouped with ZZ2 and the motor
    inertias of joints 3-6 stay identifiable on their own."""
    names = ident.parameter_names(6)
    kept = {names[i] for i in base.independent}
    assert "XX1" not in kept and "Im1" not in kept and "Im2" not in kept
    assert {"Im3", "Im4", "Im5", "Im6"} <= kept
    assert any(n.startswith("YY1 + Im1 ") for n in base.names)
    # Im2 is not independent of the other columns: with "first" pivoting it joins ZZ2
    assert any(n.startswith("ZZ2 ") and " + Im2 " in n for n in base.names)


def test_a_wrong_K_breaks_the_reconstruction(base: ident.BaseParameters) -> None:
    Y = puma.regressor(*states(11))
    rng = np.random.default_rng(2)
    nonzero = np.argwhere(base.K != 0)
    i, j = nonzero[rng.integers(len(nonzero))]
    K = base.K.copy()
    K[i, j] *= 1.001
    assert ident.relative_reconstruction_error(Y, base, K) > 1e-7
    K = base.K + 1e-6 * rng.normal(size=base.K.shape)
    assert ident.relative_reconstruction_error(Y, base, K) > 1e-8
    # and so does dropping a dependency: beta would no longer carry that parameter
    p = puma.nominal_parameters()
    wrong = p[base.independent] + (K * 0) @ p[base.dependent]
    assert not np.allclose(ident.reduced_regressor(Y, base) @ wrong, Y @ p)


def test_stanford_arm_has_a_consistent_base() -> None:
    """Any robot: the prismatic Stanford arm's regressor gives a base that reproduces Y p."""
    b = ident.base_parameters(stanford.regressor, stanford.NQ, stanford.LOWER, stanford.UPPER)
    rng = np.random.default_rng(4)
    Y = stanford.regressor(*ident.random_states(6, stanford.LOWER, stanford.UPPER, 100, rng))
    p = rng.normal(size=78)
    full = Y @ p
    reduced = ident.reduced_regressor(Y, b) @ ident.base_values(p, b)
    assert 0 < b.rank < 78 and np.abs(reduced - full).max() <= 1e-9 * np.abs(full).max()


def test_trajectory_is_analytic_and_within_the_limits(
    trajectory: ident.FourierTrajectory,
) -> None:
    t = np.linspace(0.0, trajectory.period, 4001)
    q, qd, qdd = trajectory.evaluate(t)
    assert np.all(q >= puma.LOWER) and np.all(q <= puma.UPPER)
    assert np.abs(qd).max() <= 2.5 + 1e-9
    h = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(q, h, axis=0)[1:-1], qd[1:-1], atol=1e-4)
    np.testing.assert_allclose(np.gradient(qd, h, axis=0)[1:-1], qdd[1:-1], atol=1e-3)
    np.testing.assert_allclose(q[0], q[-1], atol=1e-12)  # periodic


def test_noise_free_identification_is_exact(
    base: ident.BaseParameters, trajectory: ident.FourierTrajectory
) -> None:
    result = ident.identify(
        puma.regressor,
        puma.inverse_dynamics,
        puma.nominal_parameters(),
        base,
        trajectory,
        noise_level=0.0,
        periods=2,
    )
    assert result.worst_relative_error < 1e-6 and result.worst_absolute_error < 1e-9


def test_noisy_identification_within_one_percent(
    base: ident.BaseParameters, trajectory: ident.FourierTrajectory
) -> None:
    """At the stated noise level every significant base parameter is within 1%, for several
    noise realisations, and the covariance's sigma matches the observed spread."""
    for seed in (0, 1, 2):
        result = ident.identify(
            puma.regressor,
            puma.inverse_dynamics,
            puma.nominal_parameters(),
            base,
            trajectory,
            noise_level=NOISE_LEVEL,
            seed=seed,
        )
        assert result.significant.sum() == 24
        assert result.worst_relative_error < 0.01
        z = (result.estimate - result.true) / result.sigma
        assert np.abs(z).max() < 5.0 and 0.5 < np.sqrt(np.mean(z**2)) < 1.5


def test_friction_is_identified_when_present(
    base: ident.BaseParameters, trajectory: ident.FourierTrajectory
) -> None:
    """The robot file's friction is zero; with viscous and Coulomb friction added (through the
    regressor, the generated inverse_dynamics has the file's values), Fv and Fc come back."""
    p = puma.nominal_parameters().copy()
    names = ident.parameter_names(6)
    for j in range(6):
        p[names.index(f"Fv{j + 1}")] = 0.5 + j
        p[names.index(f"Fc{j + 1}")] = 0.2 * (j + 1)

    def inverse_dynamics(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return puma.regressor(q, qd, qdd) @ p

    result = ident.identify(
        puma.regressor, inverse_dynamics, p, base, trajectory, noise_level=NOISE_LEVEL
    )
    friction = [i for i, n in enumerate(result.names) if n[:2] in ("Fv", "Fc")]
    assert len(friction) == 12 and result.significant[friction].all()
    assert result.error[friction].max() < 0.01


def test_identify_puma_example_reports_within_one_percent() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "examples.python.identify_puma"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert "rank 52 of 78" in result.stdout
    assert "noise level: 0.01% of each joint's RMS torque" in result.stdout
    worst = re.search(r"worst relative error: (\S+)%", result.stdout)
    assert worst is not None and float(worst.group(1)) < 1.0
    rows = [line for line in result.stdout.splitlines() if re.search(r"\d%\s+\S+$", line)]
    assert len(rows) == 24


def test_numeric_base_parameters_equal_the_generated_exact_ones(base: ident.BaseParameters) -> None:
    """Two methods, one answer: the double-precision rank method of sim/identification.py and
    the generated base_parameters (exact, derive/dynamics/base_parameters.py) keep the same columns
    and give the same beta for the nominal and for arbitrary standard parameters."""
    params = puma.nominal_parameters()
    assert base.rank == puma.base_parameters(params).shape[-1]
    other = np.random.default_rng(3).normal(size=params.shape)
    for p in (params, other):
        numeric = p[base.independent] + base.K @ p[base.dependent]
        np.testing.assert_allclose(puma.base_parameters(p), numeric, rtol=1e-9, atol=1e-9)
