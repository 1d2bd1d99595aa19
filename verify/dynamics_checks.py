"""Dynamics checks: every backend against the independent Newton-Euler / composite-rigid-body
reference, finite-difference identities (Adot - 2C skew, G = dU/dq), the Armstrong form,
forward(inverse dynamics), the parametric model and regressor, and energy conservation."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from verify import reference_dynamics as rd
from verify.backends import Backend, Signature
from verify.checks import TOL_DOUBLE, TOL_FLOAT, Row, relative_error, worst_row
from verify.robot_data import NumericRobot

# Forward dynamics solves with A: rounding is amplified by cond(A) (up to ~1e3 on the shipped
# robots), so its tolerance is the base one times 1e3.
CONDITION_ALLOWANCE = 1e3
# Central differences of A and U in q with step h: truncation h^2/6 |f'''| ~ 1e-10 with
# |f'''| ~ 1e2, rounding eps |f| / h ~ 1e-10; 1e-7 relative leaves margin.
FD_STEP = 1e-5
TOL_FD = 1e-7
# RK4 with a 0.5 ms step over 1 s: local error O(h^5). Robots without motor inertias have
# light, fast wrists that make RK4's own error dominate (with 1 ms over 2 s it reached 4e-6 for
# the iiwa, 6.6e-8 for the UR5); the step is small enough for those, and a wrong model's drift
# does not shrink with the step.
SIM_STEP = 5e-4
SIM_HALVINGS = 3  # the fall's step may be halved this often (energy_conservation)
SIM_TIME = 1.0
TOL_ENERGY = {"double": 1e-6, "float": 1e-4}
# Checks that add up many float outputs (Y p sums 13 n products whose terms are larger than
# the result) lose about one more digit than a single output.
TOL_FLOAT_SUMMED = 1e-4


def standard_parameters(robot: NumericRobot) -> np.ndarray:
    """The robot file's data as the 13 standard parameters per link (XX XY XZ YY YZ ZZ MX MY
    MZ M Im Fv Fc), inertia about the link frame origin by the parallel-axis theorem."""
    rows = []
    for i in range(robot.n):
        m, c = robot.mass[i], robot.com[i]
        J = robot.inertia[i] + m * (c @ c * np.eye(3) - np.outer(c, c))
        rows.append(
            [
                J[0, 0],
                J[0, 1],
                J[0, 2],
                J[1, 1],
                J[1, 2],
                J[2, 2],
                *(m * c),
                m,
                robot.motor_inertia[i],
                robot.viscous[i],
                robot.coulomb[i],
            ]
        )
    return np.array(rows).ravel()


def dynamic_states(robot: NumericRobot, count: int, seed: int = 7) -> dict[str, np.ndarray]:
    """Random (q, qd, qdd) with q within the limits, |qd| <= 2, |qdd| <= 5."""
    rng = np.random.default_rng(seed)
    q = robot.lower + (robot.upper - robot.lower) * rng.random((count, robot.n))
    return {
        "q": q,
        "qd": rng.uniform(-2, 2, (count, robot.n)),
        "qdd": rng.uniform(-5, 5, (count, robot.n)),
    }


class _Caller:
    """Calls one backend's functions with the manifest's signatures; batch inputs by name."""

    def __init__(self, backend: Backend, manifest: dict[str, Signature]) -> None:
        self.backend = backend
        self.manifest = manifest

    def have(self, *functions: str) -> bool:
        """Whether every one of `functions` is generated."""
        return all(f in self.manifest for f in functions)

    def __call__(self, function: str, **inputs: np.ndarray) -> dict[str, np.ndarray]:
        result = self.backend.call(function, self.manifest[function], inputs)
        outputs = dict(result.outputs)
        outputs["status"] = result.status
        return outputs


def against_reference(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    states: dict[str, np.ndarray],
) -> list[Row]:
    """A, G, tau, B, C (Armstrong), Christoffel C qd, energies, forward dynamics, parametric
    variants and regressor against the reference and against each other: each check whose
    functions are generated (`generate --only` may leave some out)."""
    call = _Caller(backend, manifest)
    have = call.have
    tol = TOL_FLOAT if backend.precision == "float" else TOL_DOUBLE
    q, qd, qdd = states["q"], states["qd"], states["qdd"]
    N, n = q.shape
    tau_ref = rd.rnea(robot, q, qd, qdd)
    rows = []
    if have("mass_matrix"):
        A = call("mass_matrix", q=q)["A"]
        error = relative_error(A, rd.mass_matrix(robot, q))
        rows.append(worst_row("mass_matrix", backend, "A vs CRBA", error, tol))
    if have("gravity"):
        G = call("gravity", q=q)["G"]
        error = relative_error(G, rd.gravity_torque(robot, q))
        rows.append(worst_row("gravity", backend, "G vs RNEA", error, tol))
    if have("inverse_dynamics"):
        tau = call("inverse_dynamics", q=q, qd=qd, qdd=qdd)["tau"]
        rows.append(
            worst_row("inverse_dynamics", backend, "tau vs RNEA", relative_error(tau, tau_ref), tol)
        )
    # Armstrong form: C column j is the bias at qd = e_j; B column (j,k) by polarisation.
    eye = np.eye(n)
    pairs = [(j, k) for j in range(n) for k in range(j + 1, n)]
    if have("coriolis_b") or have("centrifugal_c"):
        single = np.stack([rd.bias(robot, q, np.tile(eye[j], (N, 1))) for j in range(n)], axis=2)
    if have("coriolis_b"):
        B_ref = np.stack(
            [
                rd.bias(robot, q, np.tile(eye[j] + eye[k], (N, 1)))
                - single[:, :, j]
                - single[:, :, k]
                for j, k in pairs
            ],
            axis=2,
        )
        B = call("coriolis_b", q=q)["B"]
        error = relative_error(B, B_ref)
        rows.append(worst_row("coriolis_b", backend, "B vs RNEA polarisation", error, tol))
    if have("centrifugal_c"):
        C = call("centrifugal_c", q=q)["C"]
        error = relative_error(C, single)
        rows.append(worst_row("centrifugal_c", backend, "C vs RNEA unit velocities", error, tol))
    if have("mass_matrix", "coriolis_b", "centrifugal_c", "gravity", "inverse_dynamics"):
        qdqd = np.stack([qd[:, j] * qd[:, k] for j, k in pairs], axis=1)
        friction = robot.viscous * qd + robot.coulomb * np.sign(qd)
        armstrong = (
            np.einsum("nij,nj->ni", A, qdd)
            + np.einsum("nij,nj->ni", B, qdqd)
            + np.einsum("nij,nj->ni", C, qd**2)
            + G
            + friction
        )
        error = relative_error(armstrong, tau)
        rows.append(
            worst_row("inverse_dynamics", backend, "A qdd+B[qdqd]+C[qd2]+G+F = tau", error, tol)
        )
    if have("coriolis_matrix"):
        Cm = call("coriolis_matrix", q=q, qd=qd)["C"]
        error = relative_error(np.einsum("nij,nj->ni", Cm, qd), rd.bias(robot, q, qd))
        rows.append(worst_row("coriolis_matrix", backend, "C(q,qd) qd vs RNEA bias", error, tol))
    if have("kinetic_energy"):
        K = call("kinetic_energy", q=q, qd=qd)["K"][:, 0]
        error = relative_error(K[:, None], rd.kinetic_energy(robot, q, qd)[:, None])
        rows.append(worst_row("kinetic_energy", backend, "K vs link velocities", error, tol))
        if have("mass_matrix"):
            half = 0.5 * np.einsum("ni,nij,nj->n", qd, A, qd)
            error = relative_error(K[:, None], half[:, None])
            rows.append(worst_row("kinetic_energy", backend, "K = 1/2 qd^T A qd", error, tol))
    if have("potential_energy"):
        U = call("potential_energy", q=q)["U"][:, 0]
        U_ref = rd.potential_energy(robot, q)
        # U sums terms m g z of either sign: its rounding is that of the terms, as large as
        # U gets anywhere, not of the sum at each sample (near 0 where they cancel: a UR10
        # in float, 1.6e-5 of the sample's own U)
        error = np.abs(U - U_ref) / max(1.0, float(np.abs(U_ref).max()))
        rows.append(worst_row("potential_energy", backend, "U vs reference", error, tol))
    if have("forward_dynamics"):
        forward = call("forward_dynamics", q=q, qd=qd, tau=tau_ref)
        rows.append(
            worst_row(
                "forward_dynamics",
                backend,
                "fd(q, qd, RNEA(q,qd,qdd)) = qdd",
                relative_error(forward["qdd"], qdd),
                tol * CONDITION_ALLOWANCE,
            )
        )
        refused = (forward["status"] != 0).astype(float)
        rows.append(
            worst_row("forward_dynamics", backend, "status 0 for the robot's A", refused, 0.0)
        )
    if have("nominal_parameters"):
        rows += _parametric(robot, backend, call, states, tol)
    return rows


def _parametric(
    robot: NumericRobot, backend: Backend, call: _Caller, states: dict[str, np.ndarray], tol: float
) -> list[Row]:
    q, qd, qdd = states["q"], states["qd"], states["qdd"]
    N = len(q)
    nominal = call("nominal_parameters")["params"][0]
    expected = standard_parameters(robot)
    compared = np.ones(len(expected), dtype=bool)
    if robot.joints is not None:
        # a URDF's link frames are not the DH frames of the parameters: only the entries
        # that do not depend on the frame (M Im Fv Fc) are compared here, the others through
        # Y(q) params = RNEA below, with the generated nominal parameters
        compared = np.tile([False] * 9 + [True] * 4, robot.n)
        expected = np.where(compared, expected, nominal)
    rows = [
        worst_row(
            "nominal_parameters",
            backend,
            "params vs robot file" if robot.joints is None else "M Im Fv Fc vs the URDF",
            relative_error(nominal[None, compared], expected[None, compared]),
            tol,
        )
    ]
    P = np.tile(expected, (N, 1))
    pairs = (
        ("mass_matrix", "mass_matrix_param", {"q": q}, "A"),
        ("gravity", "gravity_param", {"q": q}, "G"),
        ("coriolis_matrix", "coriolis_matrix_param", {"q": q, "qd": qd}, "C"),
        ("inverse_dynamics", "inverse_dynamics_param", {"q": q, "qd": qd, "qdd": qdd}, "tau"),
    )
    for name, parametric, inputs, output in pairs:
        if not call.have(name, parametric):
            continue
        baked = call(name, **inputs)[output]
        param = call(parametric, **inputs, params=P)[output]
        rows.append(
            worst_row(
                parametric,
                backend,
                f"{output} at nominal = {name}",
                relative_error(param, baked),
                tol,
            )
        )
    tau_ref = rd.rnea(robot, q, qd, qdd)
    if call.have("forward_dynamics_param"):
        forward = call("forward_dynamics_param", q=q, qd=qd, tau=tau_ref, params=P)
        rows.append(
            worst_row(
                "forward_dynamics_param",
                backend,
                "at nominal: fd(RNEA) = qdd",
                relative_error(forward["qdd"], qdd),
                tol * CONDITION_ALLOWANCE,
            )
        )
        bad = call("forward_dynamics_param", q=q[:8], qd=qd[:8], tau=tau_ref[:8], params=-P[:8])
        missed = (bad["status"] != -2) | (np.abs(bad["qdd"]).max(axis=1) != 0)
        rows.append(
            worst_row(
                "forward_dynamics_param",
                backend,
                "E_NOT_POSITIVE_DEFINITE, zero qdd",
                missed.astype(float),
                0.0,
            )
        )
    if not call.have("regressor"):
        return rows
    Y = call("regressor", q=q, qd=qd, qdd=qdd)["Y"]
    summed = TOL_FLOAT_SUMMED if backend.precision == "float" else tol
    rows.append(
        worst_row(
            "regressor",
            backend,
            "Y params = RNEA",
            relative_error(np.einsum("nij,nj->ni", Y, P), tau_ref),
            summed,
        )
    )
    if call.have("inverse_dynamics_param"):
        other = P * np.random.default_rng(11).uniform(0.5, 1.5, P.shape)
        rows.append(
            worst_row(
                "regressor",
                backend,
                "Y p = inverse_dynamics_param(p)",
                relative_error(
                    np.einsum("nij,nj->ni", Y, other),
                    call("inverse_dynamics_param", q=q, qd=qd, qdd=qdd, params=other)["tau"],
                ),
                summed,
            )
        )
    if {"base_regressor", "base_parameters"} <= set(call.manifest):
        rows += _base_parameters(call, backend, states, P, Y, tau_ref, summed)
    return rows


def _base_parameters(
    call: _Caller,
    backend: Backend,
    states: dict[str, np.ndarray],
    P: np.ndarray,
    Y: np.ndarray,
    tau_ref: np.ndarray,
    tol: float,
) -> list[Row]:
    """tau = Yb beta(p) for any standard parameters p (random ones: the identity holds for
    all), and at the nominal ones against the reference RNEA."""
    q, qd, qdd = states["q"], states["qd"], states["qdd"]
    Yb = call("base_regressor", q=q, qd=qd, qdd=qdd)["Yb"]
    anything = np.random.default_rng(13).normal(size=P.shape)
    rows = []
    for label, params, expected in (
        ("Yb beta(p) = Y p, random p", anything, np.einsum("nij,nj->ni", Y, anything)),
        ("Yb beta(nominal) = RNEA", P, tau_ref),
    ):
        beta = call("base_parameters", params=params)["beta"]
        actual = np.einsum("nij,nj->ni", Yb, beta)
        rows.append(
            worst_row("base_regressor", backend, label, relative_error(actual, expected), tol)
        )
    beta_rank = np.linalg.matrix_rank(Yb.reshape(-1, Yb.shape[2]))
    rows.append(
        Row(
            "base_parameters",
            backend.name,
            "Yb has full column rank",
            float(Yb.shape[2] - beta_rank),
            0.0,
            f"{Yb.shape[2]} columns",
        )
    )
    return rows


def finite_difference_identities(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    states: dict[str, np.ndarray],
) -> list[Row]:
    """Adot - 2C skew-symmetric with Adot = dA/dq qd by central differences, and G = dU/dq."""
    call = _Caller(backend, manifest)
    q, qd = states["q"], states["qd"]
    h = FD_STEP
    rows = []
    if call.have("mass_matrix", "coriolis_matrix"):
        rows.append(_skew(call, backend, q, qd))
    if not call.have("gravity", "potential_energy"):
        return rows
    dU = np.zeros_like(q)
    for j in range(robot.n):
        step = np.zeros(robot.n)
        step[j] = h
        dU[:, j] = (
            call("potential_energy", q=q + step)["U"][:, 0]
            - call("potential_energy", q=q - step)["U"][:, 0]
        ) / (2 * h)
    G = call("gravity", q=q)["G"]
    rows.append(
        worst_row("gravity", backend, "G = dU/dq (central FD)", relative_error(G, dU), TOL_FD)
    )
    return rows


def _skew(call: _Caller, backend: Backend, q: np.ndarray, qd: np.ndarray) -> Row:
    """Adot - 2C skew-symmetric, Adot = dA/dq qd by central differences of mass_matrix."""
    h = FD_STEP
    Adot = (call("mass_matrix", q=q + h * qd)["A"] - call("mass_matrix", q=q - h * qd)["A"]) / (
        2 * h
    )
    Nmat = Adot - 2 * call("coriolis_matrix", q=q, qd=qd)["C"]
    skew = relative_error(Nmat + np.swapaxes(Nmat, 1, 2), np.zeros_like(Nmat)) / np.maximum(
        1.0, np.abs(Adot).reshape(len(q), -1).max(axis=1)
    )
    return worst_row("coriolis_matrix", backend, "Adot - 2C skew (FD of A)", skew, TOL_FD)


def energy_conservation(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], q0: np.ndarray
) -> list[Row]:
    """The arm released at rest from q0 falls under gravity for SIM_TIME with RK4 on the
    generated forward dynamics and zero torque; without friction K + U must stay constant."""
    call = _Caller(backend, manifest)
    if np.any(robot.viscous) or np.any(robot.coulomb):
        return []
    if not call.have("forward_dynamics", "kinetic_energy", "potential_energy"):
        return []
    n = robot.n
    zero = np.zeros((1, n))

    def accel(x: np.ndarray, v: np.ndarray) -> np.ndarray:
        return call("forward_dynamics", q=x[None], qd=v[None], tau=zero)["qdd"][0]

    def energy(x: np.ndarray, v: np.ndarray) -> tuple[float, float]:
        K = float(call("kinetic_energy", q=x[None], qd=v[None])["K"][0, 0])
        return K, K + float(call("potential_energy", q=x[None])["U"][0, 0])

    def fall(h: float) -> tuple[float, float]:
        """The largest |E - E0| over max K, and max K, of the fall with RK4 steps of h."""
        x, v = q0.astype(float).copy(), np.zeros(n)
        _, E0 = energy(x, v)
        drift, K_max = 0.0, 0.0
        rk4 = _rk4(accel, h)
        for _ in range(round(SIM_TIME / h)):
            x, v = rk4(x, v)
            K, E = energy(x, v)
            drift, K_max = max(drift, abs(E - E0)), max(K_max, K)
        return drift / max(K_max, 1e-12), K_max

    # RK4's own drift shrinks like h^4 on a conservative model, a wrong model's does not:
    # an arm with light, fast links (a real URDF's wrist) gets smaller steps, at most
    # SIM_HALVINGS times halved
    tol, h = TOL_ENERGY[backend.precision], SIM_STEP
    relative, K_max = fall(h)
    for _ in range(SIM_HALVINGS):
        if relative <= tol:
            break
        h /= 2
        relative, K_max = fall(h)
    return [
        Row(
            "forward_dynamics",
            backend.name,
            f"energy drift, {SIM_TIME:g} s fall (RK4 {h * 1e3:g} ms)",
            relative,
            tol,
            f"|dE|/max K, K max {K_max:.3g} J",
        )
    ]


def _rk4(
    accel: Callable[[np.ndarray, np.ndarray], np.ndarray], h: float
) -> Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    def step(x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k1x, k1v = v, accel(x, v)
        k2x, k2v = v + h / 2 * k1v, accel(x + h / 2 * k1x, v + h / 2 * k1v)
        k3x, k3v = v + h / 2 * k2v, accel(x + h / 2 * k2x, v + h / 2 * k2v)
        k4x, k4v = v + h * k3v, accel(x + h * k3x, v + h * k3v)
        return x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x), v + h / 6 * (
            k1v + 2 * k2v + 2 * k3v + k4v
        )

    return step
