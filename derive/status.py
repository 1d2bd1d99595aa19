"""Status codes shared by every generated target (stable numbers: users rely on them)."""

from __future__ import annotations

STATUS_CODES: dict[str, tuple[int, str]] = {
    "OK": (0, "success"),
    "E_SINGULAR": (-1, "the configuration is singular (a determinant or norm below tolerance)"),
    "E_NOT_POSITIVE_DEFINITE": (-2, "the mass matrix is not positive definite (bad parameters)"),
    "IK_WRIST_SINGULAR": (1, "ik branch valid at the wrist singularity (q4 given, q6 the rest)"),
    "E_UNREACHABLE": (-3, "ik branch: the pose is out of reach"),
    "E_JOINT_LIMIT": (-4, "ik branch: the solution is outside the joint limits (still returned)"),
    "E_NO_SOLUTION": (-8, "ik_nearest: no valid solution within the joint limits"),
    "E_SHOULDER_SINGULAR": (-5, "shoulder singularity: the wrist centre is on the axis of joint 1"),
    "E_ELBOW_SINGULAR": (-6, "elbow singularity: the arm is fully stretched or folded"),
    "E_WRIST_SINGULAR": (-7, "wrist singularity: axes 4 and 6 are aligned (q5 = 0)"),
    "E_INVALID_ARGUMENT": (-9, "a NaN or infinite argument (or, to a controller, a gain < 0)"),
    "E_OVERFLOW": (-10, "a result is not finite: an argument is too large for the real type"),
    "E_NOT_CONVERGED": (-11, "ik_solve: the iteration budget ran out (the best q is returned)"),
}

TOLERANCES: dict[str, tuple[str, str, str]] = {
    # name: (double value, float value, meaning)
    "SINGULAR_TOL": ("1e-12", "1e-6", "threshold below which a squared norm counts as zero"),
    "IK_REACH_TOL": ("1e-9", "1e-5", "ik: square-root arguments above -tol are clamped to 0"),
    "IK_WRIST_TOL": ("1e-12", "1e-8", "ik: sin^2 of the middle wrist angle below this is singular"),
    "IK_LIMIT_TOL": ("1e-9", "1e-4", "ik: slack at the joint limits (rad or m)"),
    "PD_TOL": ("1e-12", "1e-6", "smallest LDL^T pivot of the mass matrix accepted (kg m^2)"),
    "TASK_TOL": (
        "1e-9",
        "1e-4",
        "smallest LDL^T pivot of M = J A^-1 J^T accepted, over its block's trace",
    ),
}
