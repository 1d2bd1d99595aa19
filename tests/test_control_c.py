"""The generated C controller steps (generated/c/puma560_control.c) against the Python
controllers of sim/controllers.py on the same inputs, in double and float, and their refusal
of invalid arguments (zero torque, state untouched)."""

from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from generated.python import puma560_numpy as puma
from sim import controllers as ctl
from tests.conftest import GENERATED, STRICT_C_FLAGS, require

N = puma.NQ
E_INVALID_ARGUMENT = puma.STATUS["E_INVALID_ARGUMENT"]
E_OVERFLOW = puma.STATUS["E_OVERFLOW"]
KINDS = ("pid", "pid_gravity", "computed_torque")
# Relative to the largest torque (about 200 N m). double: PID and PID + gravity do the same
# operations in the same order as Python; computed torque calls inverse_dynamics(q, qd, v)
# once where Python sums A v + n(q, qd), so ~500 operations round differently (~1e-15 each).
# float: inputs, gains and the models' arithmetic rounded to 24 bits (6e-8 relative each,
# over sums of a few terms of up to ~10x the result): measured 4.6e-7, tolerance 10x that.
TOL = {"double": 1e-12, "float": 5e-6}


@pytest.fixture(scope="module", params=["double", "float"])
def library(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Any:
    real = request.param
    require("gcc")
    path = Path(tmp_path_factory.mktemp("control")) / f"libcontrol_{real}.so"
    command = [
        "gcc",
        *STRICT_C_FLAGS,
        "-O2",
        "-fPIC",
        "-shared",
        f"-DPUMA560_REAL={real}",
        f"-I{GENERATED / 'c'}",
        str(GENERATED / "c" / "puma560.c"),
        str(GENERATED / "c" / "puma560_control.c"),
        "-o",
        str(path),
        "-lm",
    ]
    build = subprocess.run(command, capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    return real, ctypes.CDLL(str(path))


class Steps:
    """ctypes calls of the three steps, one sample at a time, in one precision."""

    def __init__(self, real: str, lib: ctypes.CDLL) -> None:
        self.scalar = ctypes.c_double if real == "double" else ctypes.c_float
        self.vec = self.scalar * N
        self.lib = lib
        names = ("kp", "kd", "ki", "integral_limit", "tau_max")
        self.Gains = type(
            "Gains", (ctypes.Structure,), {"_fields_": [(k, self.vec) for k in names]}
        )
        self.State = type("State", (ctypes.Structure,), {"_fields_": [("integral", self.vec)]})

    def gains(self, g: ctl.Gains) -> Any:
        assert g.tau_max is not None
        return self.Gains(*[self.vec(*v) for v in (g.kp, g.kd, g.ki, g.integral_limit, g.tau_max)])

    def call(
        self, kind: str, gains: Any, x: dict[str, np.ndarray], dt: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        fn = getattr(self.lib, f"puma560_{kind}_step")
        taus, integrals, statuses = [], [], []
        for i in range(len(x["q"])):
            state = self.State(self.vec(*x["integral"][i]))
            tau = self.vec()
            args = [self.vec(*x[k][i]) for k in ("q", "qd", "q_des", "qd_des")]
            if kind == "computed_torque":
                args.append(self.vec(*x["qdd_des"][i]))
            statuses.append(
                fn(ctypes.byref(gains), ctypes.byref(state), *args, self.scalar(dt), tau)
            )
            taus.append(list(tau))
            integrals.append(list(state.integral))
        return np.array(taus), np.array(integrals), np.array(statuses)


def inputs(count: int, seed: int = 4) -> dict[str, np.ndarray]:
    """Random states and references, with errors large enough that some integrals reach their
    clamp and some torques saturate."""
    rng = np.random.default_rng(seed)
    shape = (count, N)
    return {
        "q": rng.uniform(-2, 2, shape),
        "qd": rng.uniform(-3, 3, shape),
        "q_des": rng.uniform(-2, 2, shape),
        "qd_des": rng.uniform(-3, 3, shape),
        "qdd_des": rng.uniform(-10, 10, shape),
        "integral": rng.uniform(-0.12, 0.12, shape),
    }


def gains_for(kind: str) -> ctl.Gains:
    if kind == "computed_torque":
        return ctl.computed_torque_gains()
    return ctl.pid_gains(np.diag(puma.mass_matrix(np.zeros(N))))


def python_step(
    kind: str, gains: ctl.Gains, x: dict[str, np.ndarray], dt: float
) -> tuple[np.ndarray, np.ndarray]:
    state = ctl.ControllerState(x["integral"])
    args = (gains, state, x["q"], x["qd"], x["q_des"], x["qd_des"])
    if kind == "computed_torque":
        tau, new = ctl.computed_torque_step(*args, x["qdd_des"], dt)
    elif kind == "pid_gravity":
        tau, new = ctl.pid_gravity_step(*args, dt)
    else:
        tau, new = ctl.pid_step(*args, dt)
    return tau, new.integral


@pytest.mark.parametrize("kind", KINDS)
def test_c_steps_match_the_python_controllers(library: Any, kind: str) -> None:
    real, lib = library
    steps = Steps(real, lib)
    gains = gains_for(kind)
    x = inputs(300)
    dt = 1e-3 if kind != "pid" else 0.5  # a long period drives integrals into the clamp
    tau_c, integral_c, status = steps.call(kind, steps.gains(gains), x, dt)
    tau_py, integral_py = python_step(kind, gains, x, dt)
    assert (status == 0).all()
    assert gains.tau_max is not None
    scale = gains.tau_max.max()
    assert np.abs(tau_c - tau_py).max() <= TOL[real] * scale
    assert np.abs(integral_c - integral_py).max() <= TOL[real] * np.abs(integral_py).max()
    # the inputs exercise both limits: some torques saturated, some integrals clamped
    assert (np.abs(tau_py) == gains.tau_max).any() and (np.abs(tau_py) < gains.tau_max).any()
    if kind == "pid":
        assert (np.abs(integral_py) == gains.integral_limit).any()


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize(
    "bad",
    ["dt=0", "dt=-1e-3", "dt=nan", "q=nan", "qd=inf", "kp<0", "tau_max<0", "integral=nan"],
)
def test_invalid_arguments_are_refused(library: Any, kind: str, bad: str) -> None:
    real, lib = library
    steps = Steps(real, lib)
    gains = gains_for(kind)
    x = inputs(1, seed=7)
    dt = 1e-3
    field, _, value = bad.partition("=") if "=" in bad else (bad, "", "")
    if field == "dt":
        dt = float(value)
    elif field in x:
        x[field][0, 2] = float(value)
    else:
        name = field.removesuffix("<0")
        broken = {k: getattr(gains, k).copy() for k in ("kp", "kd", "ki", "integral_limit")}
        tau_max = np.asarray(gains.tau_max).copy()
        (tau_max if name == "tau_max" else broken[name])[1] = -1.0
        gains = ctl.Gains(**broken, tau_max=tau_max)
    tau, integral, status = steps.call(kind, steps.gains(gains), x, dt)
    assert status[0] == E_INVALID_ARGUMENT
    assert (tau == 0).all()
    # the state is untouched (NaN stays NaN)
    expected = x["integral"].astype(np.float32 if real == "float" else np.float64)
    np.testing.assert_array_equal(integral, expected)


def test_computed_torque_qdd_des_must_be_finite(library: Any) -> None:
    real, lib = library
    steps = Steps(real, lib)
    x = inputs(1, seed=8)
    x["qdd_des"][0, 0] = np.nan
    tau, _, status = steps.call(
        "computed_torque", steps.gains(gains_for("computed_torque")), x, 1e-3
    )
    assert status[0] == E_INVALID_ARGUMENT and (tau == 0).all()


@pytest.mark.parametrize("kind", KINDS)
def test_overflowing_inputs_are_reported(library: Any, kind: str) -> None:
    """Finite rates whose products overflow the real type: E_OVERFLOW, zero tau, the state
    untouched (saturation alone would pass a NaN torque through)."""
    real, lib = library
    steps = Steps(real, lib)
    x = inputs(1, seed=9)
    huge = 3e38 if real == "float" else 1.7e308  # finite; qd_des - qd is not
    x["qd"][0] = huge
    x["qd_des"][0] = -huge
    tau, integral, status = steps.call(kind, steps.gains(gains_for(kind)), x, 1e-3)
    assert status[0] == E_OVERFLOW
    assert (tau == 0).all()
    expected = x["integral"].astype(np.float32 if real == "float" else np.float64)
    np.testing.assert_array_equal(integral, expected)
