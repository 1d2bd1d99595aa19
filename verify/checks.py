"""The checks: every backend against the reference, Jacobians against central finite
differences of fk, and the status of functions that can fail. Tolerances set here."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from verify import reference as ref
from verify.backends import Backend, Signature
from verify.robot_data import NumericRobot

# Double: the generated code and the reference evaluate the same exact model in different
# orders; rounding differences stay near 1e-15 of the largest entry, 1e-12 leaves margin.
TOL_DOUBLE = 1e-12
# Float: 24-bit mantissa (6e-8) times the growth through ~100 dependent operations.
TOL_FLOAT = 1e-5
# Central differences with step h: truncation h^2/6 |f'''| ~ 2e-13, rounding eps/h ~ 2e-10.
FD_STEP = 1e-6
TOL_FD = 1e-8
# Analytic (roll-pitch-yaw) Jacobian: derivatives grow like 1/cos(pitch)^2, so it is compared
# only where cos(pitch)^2 > 1e-2 (elsewhere the float rounding and the FD truncation grow too).
RPY_WELL_CONDITIONED = 1e-2


@dataclass(frozen=True)
class Row:
    """One line of the harness table."""

    function: str
    backend: str
    check: str
    error: float
    tolerance: float
    where: str

    @property
    def passed(self) -> bool:
        return bool(self.error <= self.tolerance)


def worst_row(function: str, backend: Backend, check: str, errors: np.ndarray, tol: float) -> Row:
    """A table row for per-sample errors: the largest, and the sample where it occurs."""
    k = int(np.argmax(errors)) if errors.size else 0
    worst = float(errors.max()) if errors.size else 0.0
    return Row(function, backend.name, check, worst, tol, f"sample {k}")


def relative_error(
    actual: np.ndarray, expected: np.ndarray, angles: slice | None = None
) -> np.ndarray:
    """Per-sample max |actual - expected| over max(1, max |expected|); angle entries wrapped."""
    N = expected.shape[0]
    diff = (
        (actual - expected).reshape(N, -1)
        if angles is None
        else _angle_diff(actual, expected, angles)
    )
    scale = np.maximum(1.0, np.abs(expected.reshape(N, -1)).max(axis=1))
    return np.abs(diff).max(axis=1) / scale


def _pose_of(x: np.ndarray) -> np.ndarray:
    """(N, 12): position and the rotation Rz(yaw) Ry(pitch) Rx(roll) of pose vectors x."""
    roll, pitch, yaw = x[:, 3], x[:, 4], x[:, 5]
    cr, sr, cp, sp, cy, sy = (
        np.cos(roll),
        np.sin(roll),
        np.cos(pitch),
        np.sin(pitch),
        np.cos(yaw),
        np.sin(yaw),
    )
    R = np.stack(
        [
            cy * cp,
            cy * sp * sr - sy * cr,
            cy * sp * cr + sy * sr,
            sy * cp,
            sy * sp * sr + cy * cr,
            sy * sp * cr - cy * sr,
            -sp,
            cp * sr,
            cp * cr,
        ],
        axis=1,
    )
    return np.concatenate([x[:, :3], R], axis=1)


def _angle_diff(actual: np.ndarray, expected: np.ndarray, angles: slice) -> np.ndarray:
    diff = actual - expected
    diff[:, angles] = (diff[:, angles] + np.pi) % (2 * np.pi) - np.pi
    return diff.reshape(actual.shape[0], -1)


def reference_outputs(robot: NumericRobot, q: np.ndarray) -> dict[str, dict[str, np.ndarray]]:
    """What each generated function must return, from the independent reference (for a
    URDF, the DH frames of link_frames and link_transforms are the conversion's: see
    urdf_frames)."""
    dh_frames = {}
    if robot.joints is None:
        A = ref.dh_matrices(robot, q)
        dh_frames = {
            "link_transforms": {"T": A, "Tinv": np.linalg.inv(A)},
            "link_frames": {"F": ref.frames(robot, q)[:, 1 : robot.n + 1]},
        }
    return {
        "fk": {"T": ref.fk(robot, q)},
        **dh_frames,
        "jacobian0": {"J": ref.jacobian0(robot, q)},
        "jacobianN": {"J": ref.jacobianN(robot, q)},
        "fk_pose": {"x": ref.fk_pose(robot, q)},
        "fk_pose_jacobian": {"Ja": ref.fk_pose_jacobian(robot, q)},
    }


def frame_outputs(
    robot: NumericRobot, frame: str, q: np.ndarray
) -> dict[str, dict[str, np.ndarray]]:
    """What a named frame's fk and Jacobians must return: those of the chain up to its link
    with the frame as the tool, the Jacobians' later columns zero."""
    head = robot.framed(frame)
    padding = np.zeros((len(q), 6, robot.n - head.n))
    part = q[:, : head.n]
    return {
        f"fk_{frame}": {"T": ref.fk(head, part)},
        f"jacobian0_{frame}": {"J": np.concatenate([ref.jacobian0(head, part), padding], axis=2)},
        f"jacobianN_{frame}": {"J": np.concatenate([ref.jacobianN(head, part), padding], axis=2)},
    }


def _describe(q: np.ndarray, errors: np.ndarray, labels: list[str]) -> str:
    k = int(np.argmax(errors))
    return f"{labels[k]} q={np.array2string(q[k], precision=4, separator=',')}"


def against_reference(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    q: np.ndarray,
    labels: list[str],
) -> list[Row]:
    """Every function of the manifest against the reference on the samples q."""
    tolerance = TOL_FLOAT if backend.precision == "float" else TOL_DOUBLE
    expected_all = reference_outputs(robot, q)
    # a frame the reference does not know stays unchecked (the coverage row fails)
    for frame in {s["frame"] for s in manifest.values() if s.get("frame") in robot.frames}:
        expected_all.update(frame_outputs(robot, frame, q))
    cos2 = ref.cos_pitch_squared(robot, q)
    rows = []
    for function, signature in manifest.items():
        if function not in expected_all:
            continue  # not a kinematic function: checked elsewhere (coverage in __main__)
        result = backend.call(function, signature, {"q": q})
        mask = np.ones(len(q), dtype=bool)
        if function == "fk_pose_jacobian":
            mask = cos2 > RPY_WELL_CONDITIONED
        for name, expected in expected_all[function].items():
            actual = result.outputs[name]
            if function == "fk_pose":
                # at pitch = +-pi/2 only roll -+ yaw is defined: compare the pose the angles
                # describe, [p, Rz(yaw) Ry(pitch) Rx(roll)], with the reference pose
                actual, expected = _pose_of(actual), _pose_of(expected)
            errors = relative_error(actual, expected)
            errors = np.where(mask, errors, 0.0)
            rows.append(
                Row(
                    function,
                    backend.name,
                    f"{name} vs reference",
                    float(errors.max()),
                    tolerance,
                    _describe(q, errors, labels),
                )
            )
        if signature["returns_status"]:
            bad = (result.status != 0) & mask
            rows.append(
                Row(
                    function,
                    backend.name,
                    "status 0 where regular",
                    float(bad.sum()),
                    0.0,
                    _describe(q, bad.astype(float), labels),
                )
            )
    return rows


def singular_status(backend: Backend, manifest: dict[str, Signature], q: np.ndarray) -> list[Row]:
    """At exact roll-pitch-yaw singularities the pose Jacobian must fail, with zero output."""
    if "fk_pose_jacobian" not in manifest or len(q) == 0:
        return []
    result = backend.call("fk_pose_jacobian", manifest["fk_pose_jacobian"], {"q": q})
    missed = (result.status == 0) | np.isnan(result.outputs["Ja"]).any(axis=(1, 2))
    nonzero = np.abs(result.outputs["Ja"]).max()
    where = f"{len(q)} singular poses"
    return [
        Row(
            "fk_pose_jacobian",
            backend.name,
            "E_SINGULAR at pitch=+-pi/2",
            float(missed.sum()),
            0.0,
            where,
        ),
        Row(
            "fk_pose_jacobian",
            backend.name,
            "zero output when singular",
            float(nonzero),
            0.0,
            where,
        ),
    ]


def _fd(f: Callable[[np.ndarray], np.ndarray], q: np.ndarray, j: int) -> np.ndarray:
    step = np.zeros(q.shape[1])
    step[j] = FD_STEP
    return (f(q + step) - f(q - step)) / (2 * FD_STEP)


def frame_families(manifest: dict[str, Signature]) -> list[tuple[str, str, str]]:
    """(fk, jacobian0, jacobianN) of the tool and of every named frame with its fk in the
    manifest: the Jacobians each fk's central differences check."""
    families = [("fk", "jacobian0", "jacobianN")]
    for function, signature in manifest.items():
        if signature.get("frame_of") == "fk":
            frame = signature["frame"]
            families.append((function, f"jacobian0_{frame}", f"jacobianN_{frame}"))
    return [f for f in families if f[0] in manifest]


def finite_differences(
    robot: NumericRobot,
    backend: Backend,
    manifest: dict[str, Signature],
    q: np.ndarray,
    labels: list[str],
) -> list[Row]:
    """Jacobians of the backend (the tool's and each named frame's) against central
    differences of the backend's own fk of the same frame."""

    def call(function: str, name: str) -> Callable[[np.ndarray], np.ndarray]:
        return lambda x: backend.call(function, manifest[function], {"q": x}).outputs[name]

    rows = []
    for fk, jacobian0, jacobian_n in frame_families(manifest):
        T = call(fk, "T")(q)
        Rt = np.swapaxes(T[:, :3, :3], 1, 2)
        J0 = np.zeros((len(q), 6, robot.n))
        JN = np.zeros_like(J0)
        for j in range(robot.n):
            dT = _fd(call(fk, "T"), q, j)
            dp, dR = dT[:, :3, 3], dT[:, :3, :3]
            W = dR @ Rt  # skew(w) in the world frame
            w = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
            J0[:, :3, j], J0[:, 3:, j] = dp, w
            JN[:, :3, j] = np.einsum("nij,nj->ni", Rt, dp)
            JN[:, 3:, j] = np.einsum("nij,nj->ni", Rt, w)
        fds = [(jacobian0, "J", J0), (jacobian_n, "J", JN)]
        if fk == "fk" and {"fk_pose", "fk_pose_jacobian"} <= set(manifest):
            Jpose = np.zeros_like(J0)
            for j in range(robot.n):
                x_plus = call("fk_pose", "x")(q + FD_STEP * np.eye(robot.n)[j])
                x_minus = call("fk_pose", "x")(q - FD_STEP * np.eye(robot.n)[j])
                Jpose[:, :, j] = _angle_diff(x_plus, x_minus, slice(3, 6)) / (2 * FD_STEP)
            fds.append(("fk_pose_jacobian", "Ja", Jpose))
        for function, name, fd in fds:
            if function not in manifest:
                continue
            actual = call(function, name)(q)
            errors = relative_error(actual, fd)
            if function == "fk_pose_jacobian":
                well = ref.cos_pitch_squared(robot, q) > RPY_WELL_CONDITIONED
                errors = np.where(well, errors, 0.0)
            rows.append(
                Row(
                    function,
                    backend.name,
                    f"{name} vs central FD of {fk}",
                    float(errors.max()),
                    TOL_FD,
                    _describe(q, errors, labels),
                )
            )
    return rows


def urdf_frames(
    robot: NumericRobot, backend: Backend, manifest: dict[str, Signature], q: np.ndarray
) -> list[Row]:
    """A URDF's robot: each DH frame of link_frames must stay fixed in its URDF link (the
    same relative pose at every sample), and link_transforms must chain link_frames."""
    if robot.joints is None or "link_frames" not in manifest:
        return []
    tolerance = TOL_FLOAT if backend.precision == "float" else TOL_DOUBLE
    F = backend.call("link_frames", manifest["link_frames"], {"q": q}).outputs["F"]
    relative = np.linalg.inv(ref.frames(robot, q)[:, 1 : robot.n + 1]) @ F
    drift = np.abs(relative - relative[:1]).reshape(len(q), -1).max(axis=1)
    rows = [worst_row("link_frames", backend, "fixed in the URDF links", drift, tolerance)]
    if "link_transforms" not in manifest:
        return rows
    T = backend.call("link_transforms", manifest["link_transforms"], {"q": q}).outputs["T"]
    # frame i is its parent's frame times T(parent, i) (the frame before it in a chain);
    # a root's frame is the fixed base frame times T(0, i)
    parents = robot.parents
    inner = [i for i in range(robot.n) if parents[i] >= 0]
    roots = [i for i in range(robot.n) if parents[i] < 0]
    chained = F[:, parents[inner]] @ T[:, inner]
    base = F[:, roots] @ np.linalg.inv(T[:, roots])
    chain_error = np.maximum(
        relative_error(chained, F[:, inner]) if inner else np.zeros(len(q)),
        relative_error(base, np.broadcast_to(base[:1], base.shape)),
    )
    rows.append(worst_row("link_transforms", backend, "chain link_frames", chain_error, tolerance))
    return rows
