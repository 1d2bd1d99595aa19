"""The status contract on bad arguments (docs/architecture.md, the generated code's
conventions): a function that reports a status returns E_INVALID_ARGUMENT, with zero
outputs, when any argument entry is NaN or infinite, and E_OVERFLOW, with zero outputs, when
finite arguments too large for the real type make a result non-finite. The CasADi functions
are symbolic graphs for optimisation and carry no such checks, so only the C and numpy
backends are held to it."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from verify.backends import Backend, Result, Signature
from verify.checks import Row
from verify.inverse_checks import status_of

E_INVALID_ARGUMENT = -9
E_OVERFLOW = -10
BAD_VALUES = (np.nan, np.inf, -np.inf)
# Joint rates whose squares overflow the real type (double max 1.8e308, float 3.4e38), while
# the rates themselves are representable.
HUGE_RATE = {"double": 1e200, "float": 1e30}
OVERFLOW_STATES = 8
OVERFLOWING = (
    *("forward_dynamics", "forward_dynamics_param", "forward_dynamics_derivatives"),
    *("step", "step_derivatives", "task_space_dynamics"),
)


def reports_status(signature: Signature) -> bool:
    """Whether the function's int result is a status (not a count such as ik's)."""
    return bool(signature["returns_status"]) or signature.get("returns") == "status"


def _valid_inputs(
    signature: Signature, count: int, rng: np.random.Generator, params: np.ndarray | None
) -> dict[str, np.ndarray]:
    """Finite arguments of moderate size; T is a rigid transform (the identity), params the
    nominal parameters (random ones would make A indefinite)."""
    inputs = {}
    for arg in signature["inputs"]:
        shape = tuple(arg["shape"])
        if arg["name"] == "params" and params is not None:
            inputs["params"] = np.broadcast_to(params, (count, *shape)).copy()
        elif shape == (4, 4):
            inputs[arg["name"]] = np.broadcast_to(np.eye(4), (count, 4, 4)).copy()
        else:
            inputs[arg["name"]] = rng.uniform(-1.0, 1.0, (count, *shape))
    return inputs


def _every_entry(
    result: Result, signature: Signature, test: Callable[[np.ndarray], np.ndarray]
) -> np.ndarray:
    """Per sample: `test` holds for every real output entry."""
    holds = np.ones(len(result.status), dtype=bool)
    for out in signature["outputs"]:
        if out.get("dtype") != "int":
            values = result.outputs[out["name"]].reshape(len(holds), -1)
            holds &= test(values).all(axis=1)
    return holds


def _zero_outputs(result: Result, signature: Signature) -> np.ndarray:
    """Per sample: every real output entry is exactly zero."""
    return _every_entry(result, signature, lambda values: values == 0)


def check_arguments(backend: Backend, manifest: dict[str, Signature]) -> list[Row]:
    """Each argument entry set to NaN, +inf and -inf in turn: E_INVALID_ARGUMENT, zero
    outputs; forward dynamics at joint rates that overflow: E_OVERFLOW, zero outputs (or OK
    and finite ones where no velocity term grows with them)."""
    if backend.name == "CasADi":
        return []
    rows = []
    rng = np.random.default_rng(5)
    params = None
    if "nominal_parameters" in manifest:
        nominal = backend.call("nominal_parameters", manifest["nominal_parameters"], {})
        params = nominal.outputs["params"].reshape(-1)
    for name in sorted(manifest):
        signature = manifest[name]
        if not reports_status(signature) or not signature["inputs"]:
            continue
        cases = []
        for arg in signature["inputs"]:
            entries = int(np.prod(arg["shape"]))
            for entry in (0, entries - 1):
                for value in BAD_VALUES:
                    cases.append((arg["name"], entry, value))
        inputs = _valid_inputs(signature, len(cases), rng, params)
        for k, (arg_name, entry, value) in enumerate(cases):
            inputs[arg_name][k].reshape(-1)[entry] = value
        result = backend.call(name, signature, inputs)
        missed = (status_of(result) != E_INVALID_ARGUMENT) | ~_zero_outputs(result, signature)
        rows.append(
            Row(
                name,
                backend.name,
                "NaN/inf argument: E_INVALID_ARGUMENT, zero",
                float(missed.sum()),
                0.0,
                f"{len(cases)} arguments",
            )
        )
        if name in OVERFLOWING:
            # states whose moderate call succeeds (a random q can be near-singular for a
            # function with a singular status), then the same with huge rates
            inputs = _valid_inputs(signature, OVERFLOW_STATES, rng, params)
            fine = status_of(backend.call(name, signature, inputs)) == 0
            inputs = {key: value[fine] for key, value in inputs.items()}
            inputs["qd"][:] = HUGE_RATE[backend.precision] * np.sign(inputs["qd"])
            result = backend.call(name, signature, inputs)
            overflowed = (status_of(result) == E_OVERFLOW) & _zero_outputs(result, signature)
            # an arm without velocity terms (rotors on a fixed base) has nothing to overflow:
            # OK and finite outputs are right there, and OK with inf or NaN never is
            finite = (status_of(result) == 0) & _every_entry(result, signature, np.isfinite)
            missed = ~(overflowed | finite)
            rows.append(
                Row(
                    name,
                    backend.name,
                    f"qd = {HUGE_RATE[backend.precision]:.0e}: E_OVERFLOW, zero (or OK, finite)",
                    float(missed.sum() + (int(fine.sum()) < OVERFLOW_STATES // 2)),
                    0.0,
                    f"{int(fine.sum())} of {OVERFLOW_STATES} states",
                )
            )
    return rows
