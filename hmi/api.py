"""The JSON API behind the page, as pure functions: (method, path, query, body) -> (status, JSON).

Every request names its robot by `robot` (in the body, or the query string of a GET), which
must be one of hmi.robots.available_robots(); the server's robot is the default. Bad input
gives status 400 and {"error": "<one line>"}; nothing here reads a file a request names.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from hmi import kinematics, references, simulation
from hmi.robots import RobotModel, UnknownRobotError, available_robots, check_name, load
from hmi.validation import (
    RequestError,
    choice,
    integer,
    known_keys,
    matrix,
    number,
    parse_body,
    rigid_transform,
    vector,
)

MAX_WORKSPACE = 20000
LIMIT_SLACK = 1e-9  # rad (or m) a pose may stray past a joint limit (the page's rounding)
Response = tuple[int, dict[str, Any]]


def error(status: int, message: str) -> Response:
    """An error response with a one-line message."""
    return status, {"error": " ".join(message.split())[:300]}


def _robot(body: dict[str, Any], query: dict[str, list[str]], default: str) -> RobotModel:
    """The request's robot: every `robot` given (body or query) must be an available one."""
    names = [*query.get("robot", [])]
    if "robot" in body:
        names.append(body["robot"])
    for name in names:
        check_name(name)
    return load(names[-1] if names else default)


def _q(model: RobotModel, body: dict[str, Any], key: str = "q") -> np.ndarray:
    """The joint vector `key` of the body, nq finite numbers."""
    if key not in body:
        raise RequestError(f"missing field {key!r} (a list of {model.nq} numbers)")
    return vector(body[key], model.nq, key)


def _pose(model: RobotModel, body: dict[str, Any], key: str) -> np.ndarray:
    """A joint vector that must lie within the joint limits (1e-9 slack, then clipped)."""
    q = _q(model, body, key)
    outside = (q < model.lower - LIMIT_SLACK) | (q > model.upper + LIMIT_SLACK)
    if outside.any():
        j = int(np.flatnonzero(outside)[0])
        raise RequestError(
            f"{key}[{j}] = {q[j]:.6g} is outside joint {j + 1}'s limits "
            f"[{model.lower[j]:.6g}, {model.upper[j]:.6g}]"
        )
    return np.clip(q, model.lower, model.upper)


def _branch(model: RobotModel, body: dict[str, Any]) -> int | None:
    """'nearest' (default) or a branch index of the generated ik."""
    if not model.has_ik:
        raise RequestError(f"{model.name} has no closed-form ik")
    value = body.get("branch", "nearest")
    if value == "nearest":
        return None
    return integer(value, 0, len(model.branches) - 1, "branch ('nearest' or an index)")


def config(model: RobotModel, default: str) -> dict[str, Any]:
    """What the page needs to build its controls for a robot."""
    joints = [
        {
            "name": f"q{j + 1}",
            "type": "prismatic" if model.prismatic[j] else "revolute",
            "lower": float(model.lower[j]),
            "upper": float(model.upper[j]),
        }
        for j in range(model.nq)
    ]
    return {
        "robot": model.name,
        "default": default,
        "robots": list(available_robots()),
        "description": model.description,
        "nq": model.nq,
        "joints": joints,
        "home": references.ready(model).tolist(),
        "sim_start": references.home(model).tolist(),
        "convention": "modified" if model.modified else "standard",
        # the link each link hangs from (-1 the base; i - 1 in a chain): the page draws a
        # tree's links from their parents' frames
        "parents": model.parents.tolist(),
        "has_ik": model.has_ik,
        "branches": list(model.branches),
        "has_singularity_factors": "singularity_factors" in model.functions,
        "torque_limit": None if model.torque_limit is None else model.torque_limit.tolist(),
        "references": references.KINDS,
        "controllers": simulation.CONTROLLERS,
        "max_duration": simulation.MAX_DURATION,
        "rpy_convention": "R = Rz(yaw) Ry(pitch) Rx(roll)",
    }


def post_fk(model: RobotModel, body: dict[str, Any]) -> dict[str, Any]:
    """{"q"} -> {"T"}: the generated fk."""
    known_keys(body, {"robot", "q"})
    return {"T": kinematics.as_list(model.module.fk(_q(model, body)))}


def post_state(model: RobotModel, body: dict[str, Any]) -> dict[str, Any]:
    """{"q"} -> pose, frames, manipulability, singularity factors, gravity, cond(A)."""
    known_keys(body, {"robot", "q"})
    return kinematics.state(model, _q(model, body))


def post_ik(model: RobotModel, body: dict[str, Any]) -> dict[str, Any]:
    """{"T", "q_ref", "branch"?} -> {"q", "status", "ok", "message", "solutions"}."""
    known_keys(body, {"robot", "T", "q_ref", "branch"})
    branch = _branch(model, body)
    if "T" not in body:
        raise RequestError("missing field 'T' (a 4x4 list of lists)")
    T = rigid_transform(matrix(body["T"], 4, 4, "T"), "T")
    q_ref = _q(model, body, "q_ref")
    answer = kinematics.solve(model, T, q_ref, branch)
    solutions, status = model.module.ik(T)[:2]
    return {
        "q": answer.q.tolist(),
        "status": answer.status,
        "ok": answer.ok,
        "message": answer.message,
        "solutions": [
            {"branch": k, "name": name, "status": model.status_name(int(code)), "q": s.tolist()}
            for k, (name, code, s) in enumerate(zip(model.branches, status, solutions, strict=True))
        ],
    }


def post_jog(model: RobotModel, body: dict[str, Any]) -> dict[str, Any]:
    """{"q", "axis", "step", "branch"?} -> the jogged q (or q unchanged) and the ik status."""
    known_keys(body, {"robot", "q", "axis", "step", "branch"})
    branch = _branch(model, body)
    q = _q(model, body)
    axis = choice(body.get("axis"), kinematics.AXES, "axis")
    step = number(body.get("step"), "step")
    if abs(step) > (1.0 if axis in "xyz" else np.pi):
        raise RequestError("step must be at most 1 m (x, y, z) or pi rad (roll, pitch, yaw)")
    target, answer = kinematics.jog(model, q, axis, step, branch)
    return {
        "q": answer.q.tolist(),
        "ok": answer.ok,
        "status": answer.status,
        "message": answer.message,
        "target": target.tolist(),
    }


def post_workspace(model: RobotModel, body: dict[str, Any]) -> dict[str, Any]:
    """{"count"?} -> {"points"}: tool positions of fk over random in-limit q."""
    known_keys(body, {"robot", "count"})
    count = integer(body.get("count", 5000), 1, MAX_WORKSPACE, "count")
    points = np.round(kinematics.workspace(model, count), 4)
    return {"points": points.tolist()}


def post_simulate(model: RobotModel, body: dict[str, Any]) -> dict[str, Any]:
    """A run or a chunk of one: reference, controller, duration, start?, end?, state?, q0?

    q0 (the arm's current pose, within the limits) is where the run starts: the step and the
    cubic go from q0 to their target, the ellipse begins with an approach from q0 to its start.
    Every chunk of a run must send the same q0. Without it, the thesis' start (hmi.references)."""
    known_keys(
        body, {"robot", "reference", "controller", "duration", "start", "end", "state", "q0"}
    )
    kind = choice(body.get("reference"), references.KINDS, "reference")
    controller = choice(body.get("controller"), simulation.CONTROLLERS, "controller")
    duration = number(body.get("duration"), "duration")
    if not 0 < duration <= simulation.MAX_DURATION:
        raise RequestError(f"duration must be in (0, {simulation.MAX_DURATION:g}] s")
    start = number(body.get("start", 0.0), "start")
    end = number(body.get("end", duration), "end")
    if not 0 <= start < end <= duration + 1e-9:
        raise RequestError("need 0 <= start < end <= duration")
    q0 = _pose(model, body, "q0") if "q0" in body else None
    begin = None
    if start > 0:
        state = body.get("state")
        if not isinstance(state, dict):
            raise RequestError("a chunk with start > 0 needs 'state' {q, qd, integral}")
        known_keys(state, {"q", "qd", "integral"})
        begin = simulation.RunState(
            _q(model, state, "q"), _q(model, state, "qd"), _q(model, state, "integral")
        )
    try:
        return simulation.run_chunk(model, kind, controller, duration, start, end, begin, q0)
    except ValueError as failure:  # a reference this robot cannot follow
        raise RequestError(str(failure)) from None


POST: dict[str, Callable[[RobotModel, dict[str, Any]], dict[str, Any]]] = {
    "/api/fk": post_fk,
    "/api/state": post_state,
    "/api/ik": post_ik,
    "/api/jog": post_jog,
    "/api/workspace": post_workspace,
    "/api/simulate": post_simulate,
}
GET = ("/api/robots", "/api/config")


def handle(
    method: str, path: str, query: dict[str, list[str]], raw: bytes, default: str
) -> Response:
    """Dispatch one API request; any failure is an error response, never an exception."""
    try:
        if method == "GET" and path in GET:
            model = _robot({}, query, default)
            if path == "/api/robots":
                return 200, {"default": default, "robots": list(available_robots())}
            return 200, config(model, default)
        if path in POST:
            if method != "POST":
                return error(405, f"{path} takes POST")
            body = parse_body(raw)
            model = _robot(body, query, default)
            return 200, POST[path](model, body)
        if path in GET:
            return error(405, f"{path} takes GET")
        return error(404, f"no such endpoint: {path[:80]}")
    except (RequestError, UnknownRobotError) as failure:
        return error(400, str(failure))
    except Exception as failure:  # a bug must not take the server down
        return error(500, f"internal error: {type(failure).__name__}: {failure}")
