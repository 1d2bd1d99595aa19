"""Simulated runs of the manipulator for the page: a reference, a controller, RK4 of the
generated forward dynamics, in chunks the page can stop between.

References (sampled at the 1 kHz control instants, hmi.references) and gains follow
sim/experiments.py: PID-type gains on diag A(q_des(0)), computed torque on unit inertia, torques
saturated at the robot file's torque_limit when it gives one. The controllers and the
integration are sim's, on the robot's own generated module (hmi.thesis): sim.controllers' steps,
and sim.integrator.simulate for a batch of one, its RK4 step, a zero-order hold over each 1 ms
control period, limit crossings only observed, a stop at the first non-zero forward_dynamics
status or non-finite state.
A chunk [start, end] restarts from the state the previous chunk returned, so a run in chunks
gives the same samples as one run.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hmi import kinematics, thesis
from hmi.references import Reference, reference
from hmi.robots import RobotModel

CONTROL_PERIOD = 1e-3  # s, 1 kHz as in the thesis experiments (RK4 step = control period)
CONTROLLERS = thesis.CONTROLLERS
MAX_DURATION = 20.0  # s
OUTPUT_EVERY = 10  # samples: the page gets 100 Hz


@dataclass(frozen=True)
class RunState:
    """Where a chunk ends and the next starts: the plant state and the controller's integral."""

    q: np.ndarray
    qd: np.ndarray
    integral: np.ndarray


def gains_for(model: RobotModel, controller: str, ref: Reference) -> thesis.Gains:
    """The thesis gain rules (sim.controllers.design_gains) at the reference's start."""
    return thesis.gains_for(model, controller, ref.q[0])


class Controller:
    """PID, PID + G(q) or computed torque on a reference, from sample k0 of the run on.

    Keeps the integral, and the integral before the latest update: the chunk's last update
    is repeated as the next chunk's first, which must start from that earlier integral."""

    def __init__(
        self,
        model: RobotModel,
        controller: str,
        gains: thesis.Gains,
        ref: Reference,
        k0: int,
        integral: np.ndarray,
    ) -> None:
        self.model = model
        self.controller = controller
        self.gains = gains
        self.ref = ref
        self.k0 = k0
        self.integral = integral
        self.before_last = integral

    def __call__(self, k: int, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """The torque at chunk sample k (run sample k0 + k), by sim's controller step."""
        ref, i = self.ref, self.k0 + k
        self.before_last = self.integral
        tau, self.integral = thesis.controller_step(
            self.model,
            self.controller,
            self.gains,
            self.integral,
            q,
            qd,
            (ref.q[i], ref.qd[i], ref.qdd[i]),
            CONTROL_PERIOD,
        )
        return tau


def initial_state(model: RobotModel, ref: Reference) -> RunState:
    """The run starts on the reference, at rest where it is at rest, with a zero integral."""
    return RunState(ref.q[0].copy(), ref.qd[0].copy(), np.zeros(model.nq))


def run_chunk(
    model: RobotModel,
    kind: str,
    controller: str,
    duration: float,
    start: float,
    end: float,
    begin: RunState | None,
    q0: np.ndarray | None = None,
) -> dict[str, Any]:
    """Simulate [start, end] of a run (begin None: from the reference's start) for the page.

    q0 is the arm's pose the run starts from (None: the thesis' start, hmi.references)."""
    ref = reference(model, kind, duration, None if q0 is None else tuple(float(v) for v in q0))
    k0 = round(start / CONTROL_PERIOD)
    k1 = min(round(end / CONTROL_PERIOD), len(ref.t) - 1)
    state0 = initial_state(model, ref) if begin is None or k0 == 0 else begin
    control = Controller(
        model, controller, gains_for(model, controller, ref), ref, k0, state0.integral
    )
    result = thesis.simulate(model, control, state0.q, state0.qd, k1 - k0, CONTROL_PERIOD)
    q = result.q
    index = np.arange(0, k1 - k0 + 1, OUTPUT_EVERY)
    if index[-1] != k1 - k0:
        index = np.append(index, k1 - k0)
    stopped = result.stop_reason
    q_des = ref.q[k0 : k1 + 1]
    return {
        "t": _rounded(ref.t[k0 + index]),
        "q": _rounded(q[index]),
        "q_des": _rounded(q_des[index]),
        "error": _rounded(q_des[index] - q[index]),
        "tau": _rounded(result.tau[index]),
        "frames": _frames(model, q[index]),
        "state": None
        if stopped
        else {
            "q": q[-1].tolist(),
            "qd": result.qd[-1].tolist(),
            "integral": control.before_last.tolist(),
        },
        "done": stopped is not None or k1 >= len(ref.t) - 1,
        "stop_reason": stopped,
        "limit_crossings": [
            None if np.isnan(v) else float(v) + k0 * CONTROL_PERIOD for v in result.first_crossing
        ],
        "reference": ref.title,
        "notes": ref.notes,
    }


def _frames(model: RobotModel, q: np.ndarray) -> list[Any]:
    """Every frame (base, links, tool) at each output sample, mm precision; None after a stop."""
    ok = np.isfinite(q).all(-1)
    values = np.round(kinematics.frames(model, np.where(ok[:, None], q, 0.0)), 5).tolist()
    return [v if good else None for v, good in zip(values, ok, strict=True)]


def _rounded(array: np.ndarray) -> list[Any]:
    """An array as nested lists, 9 significant digits, NaN (after a stop) as None."""
    out = np.asarray(array, dtype=float)
    if out.ndim > 1:
        return [_rounded(row) for row in out]
    return [float(f"{v:.9g}") if np.isfinite(v) else None for v in out]
