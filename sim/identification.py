"""Base inertial parameters and least-squares identification on the generated regressor.

The generated `regressor(q, qd, qdd)` is linear in the 13 standard parameters per link
(docs/identification.md): tau = Y(q, qd, qdd) @ p. Not every parameter can be seen in the
torques: some columns of Y are identically zero (XX1 of a first joint about a fixed vertical
axis) and others are linear combinations of the rest (the mass of a link acts like inertia of
the link before it, the motor inertia Im1 like ZZ1). Only r independent combinations, the base
parameters beta, can be identified, with

    Y @ p = Y[:, independent] @ beta,   beta = p[independent] + K @ p[dependent].

`base_parameters` finds them numerically, for any robot, from the regressor alone: it stacks Y at
random states inside the joint limits (generic states, so that every combination that holds
there holds everywhere), takes the rank from the singular values of the column-normalised
stack, picks the independent columns by greedy pivoting of a Householder QR, and solves for K by
least squares. `identify` then simulates noisy torque measurements along an exciting finite
Fourier trajectory and recovers beta by weighted least squares, with a covariance estimate.

numpy only: scipy is not a dependency of the project, so the pivoted QR is written here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

PARAMETERS_PER_LINK = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M", "Im", "Fv", "Fc")

# Relative tolerance on singular values (of the column-normalised stacked regressor, relative
# to the largest) below which a direction counts as unidentifiable. For the PUMA 560 the
# smallest kept singular value is ~1e-2 and the largest dropped one ~1e-16: any tolerance in
# between gives the same rank.
RANK_RTOL = 1e-8
# K entries below this (in the units of the parameters they relate) are rounding noise of exact
# structural zeros and are set to 0, so that the readable names stay short.
K_CLEAN_TOL = 1e-10
# A base parameter whose true value is below this in magnitude is "zero" (e.g. the products of
# inertia of a symmetric link, or friction the robot file leaves at 0): a relative error is
# meaningless for it, so its absolute error is reported instead.
ZERO_THRESHOLD = 1e-9

Regressor = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
InverseDynamics = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def parameter_names(n_joints: int) -> list[str]:
    """The standard parameters' names in the generated order: XX1, XY1, ..., Fc<n>."""
    return [f"{field}{j + 1}" for j in range(n_joints) for field in PARAMETERS_PER_LINK]


@dataclass(frozen=True)
class BaseParameters:
    """The identifiable combinations of the standard parameters.

    independent: indices of the kept columns of Y (ascending), one per base parameter.
    dependent: indices of the other columns (zero columns included, with zero columns of K).
    K: (rank, n_parameters - rank) with Y[:, dependent] = Y[:, independent] @ K, so that
        beta = p[independent] + K @ p[dependent].
    names: each base parameter as a readable combination, e.g. "ZZ2 + 0.1865 M3 + ...".
    singular_values: of the column-normalised stacked regressor, relative to the largest.
    reconstruction_error: max |Y_dep - Y_ind K| / max |Y| over the stacked samples.
    """

    independent: np.ndarray
    dependent: np.ndarray
    K: np.ndarray
    rank: int
    n_parameters: int
    names: tuple[str, ...]
    singular_values: np.ndarray
    reconstruction_error: float


def random_states(
    n_joints: int,
    lower: np.ndarray,
    upper: np.ndarray,
    samples: int,
    rng: np.random.Generator,
    velocity: float = 2.0,
    acceleration: float = 10.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Uniform q within [lower, upper], qd within +-velocity, qdd within +-acceleration.

    qd is never exactly 0 (probability 0), so the Coulomb columns sign(qd) are generic too.
    """
    q = rng.uniform(lower, upper, (samples, n_joints))
    qd = rng.uniform(-velocity, velocity, (samples, n_joints))
    qdd = rng.uniform(-acceleration, acceleration, (samples, n_joints))
    return q, qd, qdd


def stack(Y: np.ndarray) -> np.ndarray:
    """Regressors of shape batch + (n, p) stacked into one (batch * n, p) observation matrix."""
    return Y.reshape(-1, Y.shape[-1])


def pivoted_qr_order(
    W: np.ndarray, rank: int, pivoting: Literal["first", "largest"] = "first"
) -> np.ndarray:
    """Column order of a Householder QR with greedy column pivoting; its first `rank` columns
    are independent.

    W should have normalised columns (zero columns stay zero). At each step every remaining
    column's residual norm (its part orthogonal to the columns already chosen) is known;
    "largest" takes the column with the largest residual (Businger-Golub), "first" the
    lowest-index column whose residual exceeds RANK_RTOL, which keeps, among equivalent
    choices, the parameters that come first in the standard order (the independent set then
    does not depend on the random samples). The QR runs on the triangular factor of W, which has
    the same column residuals as W and only p rows.
    """
    R = np.linalg.qr(W, mode="r")
    A = np.array(R, dtype=float)
    p = A.shape[1]
    order = np.arange(p)
    for k in range(rank):
        residual = np.linalg.norm(A[k:, k:], axis=0)
        if pivoting == "largest":
            j = k + int(np.argmax(residual))
        else:
            candidates = np.flatnonzero(residual > RANK_RTOL)
            if candidates.size == 0:
                raise RuntimeError(f"only {k} independent columns found, expected {rank}")
            j = k + int(candidates[0])
        A[:, [k, j]] = A[:, [j, k]]
        order[[k, j]] = order[[j, k]]
        x = A[k:, k].copy()
        alpha = -np.copysign(np.linalg.norm(x), x[0])
        v = x
        v[0] -= alpha
        vnorm = np.linalg.norm(v)
        if vnorm > 0.0:
            v /= vnorm
            A[k:, k:] -= 2.0 * np.outer(v, v @ A[k:, k:])
    return order


def _combination_name(head: str, coefficients: np.ndarray, names: list[str]) -> str:
    terms = [head]
    for c, name in zip(coefficients, names, strict=True):
        if c == 0.0:
            continue
        sign = "-" if c < 0 else "+"
        magnitude = abs(c)
        factor = "" if abs(magnitude - 1.0) < 1e-9 else f"{magnitude:.4g} "
        terms.append(f"{sign} {factor}{name}")
    return " ".join(terms)


def base_parameters(
    regressor: Regressor,
    n_joints: int,
    lower: np.ndarray,
    upper: np.ndarray,
    samples: int = 400,
    seed: int = 0,
    pivoting: Literal["first", "largest"] = "first",
) -> BaseParameters:
    """Base parameters of a robot from its regressor, by a numerical rank method.

    Evaluates the regressor at `samples` random states within the joint limits (seeded), stacks
    them into W (samples * n_joints rows), normalises W's columns (so that the units of the
    parameters do not matter), takes the rank r as the number of singular values above
    RANK_RTOL times the largest, picks r independent columns by pivoted QR (pivoted_qr_order)
    and solves W_ind K = W_dep by least squares. Raises if K does not reconstruct the dependent
    columns to 1e-8 of max |W| (it does to ~1e-13 when the rank is right).
    """
    rng = np.random.default_rng(seed)
    q, qd, qdd = random_states(n_joints, np.asarray(lower), np.asarray(upper), samples, rng)
    W = stack(np.asarray(regressor(q, qd, qdd)))
    p = W.shape[1]
    norms = np.linalg.norm(W, axis=0)
    scale = np.where(norms > RANK_RTOL * norms.max(), norms, np.inf)
    Wn = W / scale
    singular = np.linalg.svd(Wn, compute_uv=False)
    singular = singular / singular[0]
    rank = int(np.sum(singular > RANK_RTOL))
    order = pivoted_qr_order(Wn, rank, pivoting)
    independent = np.sort(order[:rank])
    dependent = np.setdiff1d(np.arange(p), independent)
    K = np.linalg.lstsq(W[:, independent], W[:, dependent], rcond=None)[0]
    K[np.abs(K) < K_CLEAN_TOL] = 0.0
    error = float(
        np.abs(W[:, dependent] - W[:, independent] @ K).max(initial=0.0) / np.abs(W).max()
    )
    if error > 1e-8:
        raise RuntimeError(f"K reconstructs the dependent columns only to {error:.1e}")
    names = parameter_names(n_joints)
    dependent_names = [names[i] for i in dependent]
    readable = tuple(
        _combination_name(names[i], K[row], dependent_names) for row, i in enumerate(independent)
    )
    return BaseParameters(independent, dependent, K, rank, p, readable, singular, error)


def reduced_regressor(Y: np.ndarray, base: BaseParameters) -> np.ndarray:
    """The base regressor: Y's independent columns, shape batch + (n, rank); Y p = Y_b beta."""
    return np.asarray(Y)[..., base.independent]


def base_values(params: np.ndarray, base: BaseParameters) -> np.ndarray:
    """beta = p[independent] + K p[dependent] from standard parameters of shape batch + (p,)."""
    params = np.asarray(params, dtype=float)
    return params[..., base.independent] + params[..., base.dependent] @ base.K.T


def relative_reconstruction_error(Y: np.ndarray, base: BaseParameters, K: np.ndarray) -> float:
    """max |Y_dep - Y_ind K| / max |Y| for regressors Y of shape batch + (n, p) and a given K
    (base.K or a perturbed one): ~1e-15 for the right K."""
    W = stack(np.asarray(Y))
    residual = W[:, base.dependent] - W[:, base.independent] @ K
    return float(np.abs(residual).max(initial=0.0) / np.abs(W).max())


@dataclass(frozen=True)
class FourierTrajectory:
    """Finite Fourier series per joint (Swevers et al. 1997), periodic with 1/base_frequency:

    qd_j(t) = sum_l a_jl cos(l w t) + b_jl sin(l w t),  w = 2 pi base_frequency,
    q_j(t) = offset_j + sum_l (a_jl sin(l w t) - b_jl cos(l w t)) / (l w),

    so q, qd and qdd are analytic and the motion starts and ends in the same state.
    """

    base_frequency: float
    offset: np.ndarray
    a: np.ndarray
    b: np.ndarray

    @property
    def period(self) -> float:
        return 1.0 / self.base_frequency

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, qd, qdd at times t (s), each of shape (len(t), n_joints)."""
        t = np.asarray(t, dtype=float)[:, None, None]
        harmonics = np.arange(1, self.a.shape[1] + 1)
        w = 2.0 * np.pi * self.base_frequency * harmonics
        s, c = np.sin(w * t), np.cos(w * t)
        q = self.offset + np.sum((self.a * s - self.b * c) / w, axis=-1)
        qd = np.sum(self.a * c + self.b * s, axis=-1)
        qdd = np.sum(w * (self.b * c - self.a * s), axis=-1)
        return q, qd, qdd


def fourier_trajectory(
    lower: np.ndarray,
    upper: np.ndarray,
    rng: np.random.Generator,
    harmonics: int = 5,
    base_frequency: float = 0.1,
    max_velocity: float = 2.5,
    margin: float = 0.1,
) -> FourierTrajectory:
    """A random Fourier trajectory inside the joint limits.

    Coefficients are normal, decaying as 1/l with the harmonic l, then each joint's series is
    scaled so that q stays centred in [lower + margin, upper - margin] (margin as a fraction of
    the range) and |qd| <= max_velocity (rad/s or m/s) over a whole period.
    """
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    n = lower.size
    decay = 1.0 / np.arange(1, harmonics + 1)
    a = rng.normal(size=(n, harmonics)) * decay
    b = rng.normal(size=(n, harmonics)) * decay
    offset = 0.5 * (lower + upper)
    grid = np.linspace(0.0, 1.0 / base_frequency, 2001)
    q, qd, _ = FourierTrajectory(base_frequency, np.zeros(n), a, b).evaluate(grid)
    half_range = 0.5 * (upper - lower) * (1.0 - 2.0 * margin)
    # a shift keeps the motion centred: q's mean over a period is -sum b / (l w), not 0
    centre = 0.5 * (q.max(axis=0) + q.min(axis=0))
    excursion = 0.5 * (q.max(axis=0) - q.min(axis=0))
    factor = np.minimum(half_range / excursion, max_velocity / np.abs(qd).max(axis=0))
    return FourierTrajectory(
        base_frequency, offset - factor * centre, a * factor[:, None], b * factor[:, None]
    )


def condition_number(W: np.ndarray, normalise: bool = False) -> float:
    """2-norm condition number of a stacked regressor; with normalise, of its column-normalised
    version (independent of the parameters' units).

    From the eigenvalues of the Gram matrix W^T W (cond(W) = sqrt(cond(W^T W))): a tall QR or
    SVD costs about a second for 60 000 rows in this numpy, the Gram matrix milliseconds, and
    the squared condition number of an identification regressor (< 1e8) loses nothing that
    matters in double.
    """
    W = np.asarray(W, dtype=float)
    if normalise:
        W = W / np.linalg.norm(W, axis=0)
    eigenvalues = np.linalg.eigvalsh(W.T @ W)
    return float(np.sqrt(eigenvalues[-1] / max(eigenvalues[0], np.finfo(float).tiny)))


def least_squares(W: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """min |W x - y| and (W^T W)^-1, for a tall full-rank W.

    Column-scaled normal equations by Cholesky plus one step of iterative refinement (the
    corrected semi-normal equations), which recovers the accuracy of a QR solve for condition
    numbers well below 1e8 at a fraction of its cost here (see condition_number).
    """
    scale = np.linalg.norm(W, axis=0)
    Ws = W / scale
    L = np.linalg.cholesky(Ws.T @ Ws)

    def solve(b: np.ndarray) -> np.ndarray:
        return np.linalg.solve(L.T, np.linalg.solve(L, b))

    x = solve(Ws.T @ y)
    x = x + solve(Ws.T @ (y - Ws @ x))
    Linv = np.linalg.inv(L)
    covariance = (Linv.T @ Linv) / np.outer(scale, scale)
    return x / scale, covariance


def exciting_trajectory(
    regressor: Regressor,
    base: BaseParameters,
    lower: np.ndarray,
    upper: np.ndarray,
    seed: int = 0,
    candidates: int = 30,
    rate: float = 20.0,
    **kwargs: float,
) -> FourierTrajectory:
    """The best of `candidates` random Fourier trajectories: the lowest condition number of the
    column-normalised base regressor stacked at `rate` Hz over one period (a random search, the
    simplest form of optimal excitation). kwargs go to fourier_trajectory."""
    rng = np.random.default_rng(seed)
    best, best_cond = None, np.inf
    for _ in range(candidates):
        trajectory = fourier_trajectory(lower, upper, rng, **kwargs)  # type: ignore[arg-type]
        t = np.arange(0.0, trajectory.period, 1.0 / rate)
        Yb = reduced_regressor(np.asarray(regressor(*trajectory.evaluate(t))), base)
        cond = condition_number(stack(Yb), normalise=True)
        if cond < best_cond:
            best, best_cond = trajectory, cond
    assert best is not None
    return best


@dataclass(frozen=True)
class Identification:
    """Result of `identify`, one entry per base parameter.

    significant: |true| >= ZERO_THRESHOLD; error is |estimate - true| / |true| there and
    |estimate - true| (absolute, in the parameter's units) elsewhere.
    sigma: standard deviation of the estimate from the least-squares covariance
    (W_w^T W_w)^-1 of the noise-weighted base regressor W_w (the errors of a significant
    parameter are within 1% with ~3-sigma confidence when sigma / |true| < 0.33%).
    noise_std: the Gaussian noise's standard deviation per joint (N m or N).
    """

    names: tuple[str, ...]
    true: np.ndarray
    estimate: np.ndarray
    sigma: np.ndarray
    significant: np.ndarray
    error: np.ndarray
    noise_std: np.ndarray
    rms_torque: np.ndarray
    peak_torque: np.ndarray
    condition_number: float
    condition_number_normalised: float
    n_samples: int

    @property
    def worst_relative_error(self) -> float:
        """Largest relative error among the significant base parameters."""
        return float(self.error[self.significant].max(initial=0.0))

    @property
    def worst_absolute_error(self) -> float:
        """Largest absolute error among the base parameters that are zero."""
        return float(self.error[~self.significant].max(initial=0.0))


def identify(
    regressor: Regressor,
    inverse_dynamics: InverseDynamics,
    true_params: np.ndarray,
    base: BaseParameters,
    trajectory: FourierTrajectory,
    periods: int = 10,
    rate: float = 100.0,
    noise_level: float = 0.01,
    seed: int = 0,
    weighted: bool = True,
) -> Identification:
    """Simulate torque measurements along `trajectory` and estimate the base parameters.

    "Measured" torques are inverse_dynamics(q, qd, qdd) (the true model, friction included)
    plus Gaussian noise of standard deviation noise_level times each joint's RMS torque over
    the trajectory, sampled at `rate` Hz for `periods` periods; q, qd, qdd are the exact
    trajectory values (noise on the torques only). beta is the least-squares solution of
    W beta = tau with W the stacked base regressor, each joint's rows divided by its noise
    standard deviation when `weighted` (the maximum-likelihood estimate for this noise).
    """
    t = np.arange(0.0, periods * trajectory.period, 1.0 / rate)
    q, qd, qdd = trajectory.evaluate(t)
    tau_true = np.asarray(inverse_dynamics(q, qd, qdd))
    rms = np.sqrt(np.mean(tau_true**2, axis=0))
    noise_std = noise_level * rms
    rng = np.random.default_rng(seed)
    tau = tau_true + rng.normal(size=tau_true.shape) * noise_std
    Yb = reduced_regressor(np.asarray(regressor(q, qd, qdd)), base)
    weights = 1.0 / np.where(noise_std > 0, noise_std, 1.0) if weighted else np.ones_like(rms)
    W = stack(Yb * weights[:, None])
    y = (tau * weights).ravel()
    estimate, covariance = least_squares(W, y)
    # with weighting by the true noise std the weighted residuals have unit variance;
    # unweighted, scale by the residual variance instead
    dof = W.shape[0] - W.shape[1]
    s2 = 1.0 if weighted else float(np.sum((y - W @ estimate) ** 2) / dof)
    sigma = np.sqrt(s2 * np.diag(covariance))
    if weighted and noise_level == 0.0:
        sigma = np.zeros_like(sigma)
    true = base_values(true_params, base)
    significant = np.abs(true) >= ZERO_THRESHOLD
    absolute = np.abs(estimate - true)
    error = np.where(significant, absolute / np.where(significant, np.abs(true), 1.0), absolute)
    return Identification(
        names=base.names,
        true=true,
        estimate=estimate,
        sigma=sigma,
        significant=significant,
        error=error,
        noise_std=noise_std,
        rms_torque=rms,
        peak_torque=np.abs(tau_true).max(axis=0),
        condition_number=condition_number(stack(Yb)),
        condition_number_normalised=condition_number(stack(Yb), normalise=True),
        n_samples=len(t),
    )
