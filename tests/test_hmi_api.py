"""The HMI's JSON API through real HTTP requests to a running `python -m hmi` server: fk and
state against the generated numpy functions, the ik round trip and the Cartesian jog,
simulation in chunks, and every kind of bad request answered by a one-line 4xx."""

from __future__ import annotations

import http.client
import json
import socket
from collections.abc import Iterator
from typing import Any
from urllib.parse import urlsplit

import numpy as np
import pytest

from generated.python import puma560_numpy as puma
from generated.python import stanford_numpy as stanford
from hmi.branches import classify
from tests.conftest import GENERATED
from tests.hmi_server import running_server

Q = [0.3, 0.5, -1.1, 0.4, 0.8, -0.6]
QS = [0.2, -0.4, 0.6, 0.3, 0.9, -0.5]


@pytest.fixture(scope="module")
def server() -> Iterator[tuple[str, Any]]:
    with running_server("puma560") as (url, process):
        yield url, process


def request(
    url: str,
    method: str,
    path: str,
    body: bytes | None = None,
    headers: dict[str, str] | None = None,
) -> tuple[int, bytes]:
    """One request on a fresh connection: (status, body)."""
    parts = urlsplit(url)
    connection = http.client.HTTPConnection(parts.hostname, parts.port, timeout=60)
    try:
        connection.request(method, path, body=body, headers=headers or {})
        response = connection.getresponse()
        return response.status, response.read()
    finally:
        connection.close()


def post(url: str, path: str, payload: Any) -> tuple[int, Any]:
    """POST a JSON payload; the decoded JSON answer."""
    status, data = request(
        url, "POST", path, json.dumps(payload).encode(), {"Content-Type": "application/json"}
    )
    return status, json.loads(data)


def assert_error(status: int, payload: Any, expected: int = 400, words: str = "") -> None:
    """A one-line error message with the expected status."""
    assert status == expected, payload
    message = payload["error"]
    assert message and "\n" not in message and len(message) <= 300
    assert words.lower() in message.lower(), message


def test_fk_matches_the_generated_numpy(server: tuple[str, Any]) -> None:
    url, _ = server
    status, payload = post(url, "/api/fk", {"q": Q})
    assert status == 200
    np.testing.assert_allclose(payload["T"], puma.fk(np.array(Q)), rtol=0, atol=1e-15)
    status, payload = post(url, "/api/fk", {"robot": "stanford", "q": QS})
    assert status == 200
    np.testing.assert_allclose(payload["T"], stanford.fk(np.array(QS)), rtol=0, atol=1e-15)


def test_state_readouts(server: tuple[str, Any]) -> None:
    url, _ = server
    q = np.array(Q)
    status, s = post(url, "/api/state", {"q": Q})
    assert status == 200
    np.testing.assert_allclose(s["T"], puma.fk(q), atol=1e-15)
    np.testing.assert_allclose(s["position"] + s["rpy"], puma.fk_pose(q), atol=1e-15)
    np.testing.assert_allclose(s["manipulability"], puma.manipulability(q)[0], rtol=1e-15)
    np.testing.assert_allclose(s["singularity_factors"], puma.singularity_factors(q), atol=1e-15)
    np.testing.assert_allclose(s["gravity"], puma.gravity(q), atol=1e-12)
    np.testing.assert_allclose(s["cond_A"], np.linalg.cond(puma.mass_matrix(q)), rtol=1e-12)
    frames = np.array(s["frames"])
    assert frames.shape == (8, 4, 4)
    np.testing.assert_allclose(frames[1:7], puma.link_frames(q), atol=1e-15)
    np.testing.assert_allclose(frames[7], puma.fk(q), atol=1e-15)
    status, s = post(url, "/api/state", {"robot": "stanford", "q": QS})
    assert status == 200 and s["singularity_factors"] is None
    np.testing.assert_allclose(s["gravity"], stanford.gravity(np.array(QS)), atol=1e-12)
    # a 4-joint SCARA has no manipulability (it needs 6 joints): none, not an error
    status, s = post(url, "/api/state", {"robot": "scara", "q": [0.1, 0.2, 0.05, 0.3]})
    assert status == 200 and s["manipulability"] is None


def test_config_lists_every_robot_and_joint_types(server: tuple[str, Any]) -> None:
    url, _ = server
    status, data = request(url, "GET", "/api/config?robot=stanford")
    config = json.loads(data)
    generated = sorted(json.loads((GENERATED / "manifest.json").read_text(encoding="utf-8")))
    assert status == 200 and config["robots"] == generated
    assert [j["type"] for j in config["joints"]] == ["revolute"] * 2 + ["prismatic"] + [
        "revolute"
    ] * 3
    assert config["convention"] == "modified"
    assert config["parents"] == [-1, 0, 1, 2, 3, 4]  # a chain: the page draws from these
    status, data = request(url, "GET", "/api/config")
    config = json.loads(data)
    assert config["robot"] == "puma560" and len(config["branches"]) == 8


def test_ik_round_trip_on_every_branch(server: tuple[str, Any]) -> None:
    url, _ = server
    T = puma.fk(np.array(Q)).tolist()
    status, r = post(url, "/api/ik", {"T": T, "q_ref": Q})
    assert status == 200 and r["ok"] and r["status"] == "OK"
    np.testing.assert_allclose(r["q"], Q, atol=1e-9)
    valid = [s for s in r["solutions"] if s["status"] == "OK"]
    assert len(valid) >= 2
    for solution in valid:
        status, b = post(url, "/api/ik", {"T": T, "q_ref": Q, "branch": solution["branch"]})
        assert status == 200 and b["ok"]
        np.testing.assert_allclose(puma.fk(np.array(b["q"])), T, atol=1e-9)
    far = np.array(T)
    far[:3, 3] = [3.0, 0.0, 0.0]
    status, r = post(url, "/api/ik", {"T": far.tolist(), "q_ref": Q})
    assert status == 200 and not r["ok"] and r["status"] == "E_UNREACHABLE"
    assert r["q"] == Q  # the arm stays


def test_branch_names_match_the_geometry() -> None:
    """Shoulder and wrist labels hold on every valid solution, the elbow's on most."""
    for info in classify(puma, np.zeros(6, bool), modified=False):
        assert info.valid > 100
        assert info.right in (0.0, 1.0) and info.flip in (0.0, 1.0)
        assert info.up is not None and (info.up > 0.9 or info.up < 0.1), info
    names = [i.name for i in classify(puma, np.zeros(6, bool), modified=False)]
    assert len(set(names)) == 8
    assert names[0].startswith("right") and names[4].startswith("left")


def test_cartesian_jog_moves_along_the_axis(server: tuple[str, Any]) -> None:
    url, _ = server
    status, r = post(url, "/api/jog", {"q": Q, "axis": "z", "step": 0.01})
    assert status == 200 and r["ok"]
    before, after = puma.fk_pose(np.array(Q)), puma.fk_pose(np.array(r["q"]))
    np.testing.assert_allclose(after - before, [0, 0, 0.01, 0, 0, 0], atol=1e-9)
    status, r = post(url, "/api/jog", {"q": Q, "axis": "yaw", "step": 0.1, "branch": 3})
    assert status == 200
    status, r = post(url, "/api/jog", {"q": Q, "axis": "x", "step": 1.0})
    assert status == 200 and not r["ok"] and r["status"] == "E_UNREACHABLE" and r["q"] == Q


def test_simulation_in_chunks_equals_one_run(server: tuple[str, Any]) -> None:
    url, _ = server
    run = {"reference": "ellipse", "controller": "computed_torque", "duration": 0.6}
    status, whole = post(url, "/api/simulate", run)
    assert status == 200 and whole["done"] and whole["stop_reason"] is None
    assert len(whole["t"]) == 61 and whole["t"][-1] == pytest.approx(0.6)
    assert np.abs(np.array(whole["error"])).max() < 1e-4  # computed torque tracks the ellipse
    status, first = post(url, "/api/simulate", {**run, "end": 0.3})
    status, second = post(url, "/api/simulate", {**run, "start": 0.3, "state": first["state"]})
    assert status == 200 and second["done"]
    np.testing.assert_allclose(first["q"][:-1] + second["q"], whole["q"], rtol=1e-8, atol=1e-12)
    status, other = post(
        url,
        "/api/simulate",
        {"robot": "stanford", "reference": "ellipse", "controller": "pid_gravity", "duration": 0.3},
    )
    assert status == 200 and len(other["frames"][0]) == 8


def test_simulation_starts_from_q0(server: tuple[str, Any]) -> None:
    url, _ = server
    lower, upper = puma.LOWER, puma.UPPER
    target = np.clip(2.0, lower + np.deg2rad(5), upper - np.deg2rad(5))  # the thesis step target
    for kind in ("step", "cubic"):
        run = {"reference": kind, "controller": "pid_gravity", "duration": 0.6, "q0": Q}
        status, r = post(url, "/api/simulate", run)
        assert status == 200 and r["done"], r
        assert r["q"][0] == Q and r["q_des"][0] == Q  # starts at the given pose, not at home
        assert "from the current pose" in r["reference"]
        np.testing.assert_allclose(r["q_des"][-1], target, rtol=0, atol=1e-8)  # to the target
    # without q0 the old runs: from home (zero)
    status, old = post(
        url, "/api/simulate", {"reference": "cubic", "controller": "pid", "duration": 0.5}
    )
    assert status == 200 and old["q"][0] == [0.0] * 6 and "current pose" not in old["reference"]
    # the ellipse: an approach from q0 to the path's first sample, then the path, delayed
    ellipse = {"reference": "ellipse", "controller": "computed_torque", "duration": 1.5}
    status, path = post(url, "/api/simulate", ellipse)
    assert status == 200
    q0 = np.round(np.add(path["q_des"][0], [0.5, -0.3, 0.2, -0.4, 0.3, 0.5]), 6).tolist()
    run = {**ellipse, "q0": q0}
    status, r = post(url, "/api/simulate", run)
    assert status == 200 and r["done"] and r["stop_reason"] is None, r
    assert r["q"][0] == q0 and r["q_des"][0] == q0
    assert r["reference"].startswith("approach from the current pose")
    assert "over [0, 0.8] s" in r["reference"]  # 1.5 x 0.5 rad at 1 rad/s, up to 0.1 s
    k_a = 80  # output samples are 10 ms apart
    np.testing.assert_allclose(r["q_des"][k_a:], path["q_des"][: 151 - k_a], rtol=0, atol=1e-12)
    assert np.abs(np.diff(np.array(r["q_des"]), axis=0)).max() < 0.05  # no jump onto the path
    # chunks of a run from q0 equal the whole run
    status, first = post(url, "/api/simulate", {**run, "end": 0.7})
    status, second = post(url, "/api/simulate", {**run, "start": 0.7, "state": first["state"]})
    assert status == 200 and second["done"]
    np.testing.assert_allclose(first["q"][:-1] + second["q"], r["q"], rtol=1e-8, atol=1e-12)
    # q0 at the ellipse's own start, at rest: the shortest approach, up to the path's speed
    status, same = post(url, "/api/simulate", {**run, "q0": path["q_des"][0], "duration": 0.6})
    assert status == 200 and "over [0, 0.5] s" in same["reference"]
    np.testing.assert_allclose(same["q_des"][50:], path["q_des"][:11], rtol=0, atol=1e-12)
    # a q0 on a joint limit is within the limits
    edge = [float(lower[0]), *Q[1:]]
    status, r = post(
        url, "/api/simulate", {**run, "reference": "step", "q0": edge, "duration": 0.2}
    )
    assert status == 200
    np.testing.assert_allclose(r["q"][0], edge, rtol=0, atol=1e-8)  # 9 significant digits


BAD_Q0: list[tuple[Any, str]] = [
    ([0.1] * 5, "6 entries"),
    ([0.1] * 7, "6 entries"),
    ([0.1, 0.2, "0.3", 0, 0, 0], "number"),
    ([None] * 6, "number"),
    ("home", "list"),
    ([0.0, 0.0, 0.0, 0.0, 0.0, 5.0], "outside joint 6's limits"),
    ([float(puma.LOWER[0]) - 1e-6, 0, 0, 0, 0, 0], "outside joint 1's limits"),
    ([0.0, 4.0, 0.0, 0.0, 0.0, 0.0], "outside joint 2's limits"),
]


@pytest.mark.parametrize(("q0", "words"), BAD_Q0)
def test_bad_q0_gets_a_400(server: tuple[str, Any], q0: Any, words: str) -> None:
    url, _ = server
    for kind in ("step", "ellipse"):
        run = {"reference": kind, "controller": "pid", "duration": 1, "q0": q0}
        status, answer = post(url, "/api/simulate", run)
        assert_error(status, answer, 400, words)


@pytest.mark.parametrize("value", [b"NaN", b"Infinity", b"-Infinity"])
def test_non_finite_q0_gets_a_400(server: tuple[str, Any], value: bytes) -> None:
    url, _ = server
    body = b'{"reference": "cubic", "controller": "pid", "duration": 1, "q0": [0, 0, %s, 0, 0, 0]}'
    status, data = request(
        url, "POST", "/api/simulate", body % value, {"Content-Type": "application/json"}
    )
    assert_error(status, json.loads(data), 400, value.decode().lstrip("-"))


BAD_BODIES: list[tuple[str, Any, str]] = [
    ("/api/fk", {"q": [0.1] * 5}, "6 entries"),
    ("/api/fk", {"q": [0.1] * 7}, "6 entries"),
    ("/api/fk", {"q": ["0.1"] * 6}, "number"),
    ("/api/fk", {"q": [True] * 6}, "number"),
    ("/api/fk", {"q": [None] * 6}, "number"),
    ("/api/fk", {"q": [1e6] * 6}, "too large"),
    ("/api/fk", {"q": [10**400] * 6}, "too large"),
    ("/api/fk", {"q": 3}, "list"),
    ("/api/fk", {}, "missing"),
    ("/api/fk", {"q": [0] * 6, "extra": 1}, "unknown field"),
    ("/api/fk", [0] * 6, "object"),
    ("/api/fk", {"robot": "../../etc/passwd", "q": [0] * 6}, "unknown robot"),
    ("/api/fk", {"robot": "kuka", "q": [0] * 6}, "unknown robot"),
    ("/api/fk", {"robot": ["puma560"], "q": [0] * 6}, "unknown robot"),
    ("/api/ik", {"T": [[1, 0, 0], [0, 1, 0]], "q_ref": [0] * 6}, "4x4"),
    ("/api/ik", {"T": np.eye(4).tolist(), "q_ref": [0] * 6, "branch": 8}, "branch"),
    ("/api/ik", {"T": (2 * np.eye(4)).tolist(), "q_ref": [0] * 6}, "last row"),
    ("/api/ik", {"T": np.diag([2.0, 1, 1, 1]).tolist(), "q_ref": [0] * 6}, "orthonormal"),
    ("/api/jog", {"q": [0] * 6, "axis": "w", "step": 0.01}, "axis"),
    ("/api/jog", {"q": [0] * 6, "axis": "x", "step": 5}, "step"),
    ("/api/simulate", {"reference": "step", "controller": "pid", "duration": 100}, "duration"),
    ("/api/simulate", {"reference": "step", "controller": "pid", "duration": -1}, "duration"),
    ("/api/simulate", {"reference": "sine", "controller": "pid", "duration": 1}, "reference"),
    ("/api/simulate", {"reference": "step", "controller": "lqr", "duration": 1}, "controller"),
    (
        "/api/simulate",
        {"reference": "step", "controller": "pid", "duration": 1, "start": 0.5},
        "state",
    ),
    ("/api/workspace", {"count": 10**7}, "count"),
]


@pytest.mark.parametrize(("path", "payload", "words"), BAD_BODIES)
def test_bad_requests_get_a_one_line_400(
    server: tuple[str, Any], path: str, payload: Any, words: str
) -> None:
    url, _ = server
    status, answer = post(url, path, payload)
    assert_error(status, answer, 400, words)


@pytest.mark.parametrize(
    ("body", "words"),
    [
        (b'{"q": [NaN, 0, 0, 0, 0, 0]}', "NaN"),
        (b'{"q": [Infinity, 0, 0, 0, 0, 0]}', "Infinity"),
        (b'{"q": [0, 0, 0, 0, 0, 0', "JSON"),
        (b"\xff\xfe", "JSON"),
        (b"[" * 30000 + b"]" * 30000, "JSON"),
        (b"", "JSON"),
    ],
)
def test_malformed_json_gets_a_400(server: tuple[str, Any], body: bytes, words: str) -> None:
    url, _ = server
    status, data = request(url, "POST", "/api/fk", body, {"Content-Type": "application/json"})
    assert_error(status, json.loads(data), 400, words)


def test_oversized_and_unframed_bodies(server: tuple[str, Any]) -> None:
    url, _ = server
    big = json.dumps({"q": [0.0] * 6, "pad": "x" * 70000}).encode()
    status, data = request(url, "POST", "/api/fk", big)
    assert_error(status, json.loads(data), 413, "larger")
    parts = urlsplit(url)
    with socket.create_connection((parts.hostname, parts.port), timeout=10) as raw:
        raw.sendall(b"POST /api/fk HTTP/1.1\r\nHost: x\r\n\r\n")
        answer = raw.recv(4096).decode()
    assert answer.startswith("HTTP/1.0 411") or answer.startswith("HTTP/1.1 411"), answer


@pytest.mark.parametrize(
    "path",
    [
        "/static/../../robots/puma560.yaml",
        "/../robots/puma560.yaml",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/vendor/../../package.json",
        "/node_modules/three/package.json",
        "/hmi/server.py",
        "/api/config?robot=../../etc/passwd",
        "/api/config?robot=puma560.yaml",
        "/api/nothing",
    ],
)
def test_nothing_outside_the_page_is_served(server: tuple[str, Any], path: str) -> None:
    url, _ = server
    status, data = request(url, "GET", path)
    assert 400 <= status < 500
    assert b"name: puma560" not in data and b"root:" not in data and b"import" not in data


def test_query_robot_is_checked_on_post(server: tuple[str, Any]) -> None:
    url, _ = server
    status, data = request(
        url, "POST", "/api/fk?robot=../../etc/passwd", json.dumps({"q": [0] * 6}).encode()
    )
    assert_error(status, json.loads(data), 400, "unknown robot")


def test_page_and_vendored_three_are_served(server: tuple[str, Any]) -> None:
    url, _ = server
    status, page = request(url, "GET", "/")
    assert status == 200 and b'"three": "/vendor/three.module.js"' in page
    assert b"http://" not in page and b"https://" not in page  # no CDN: the page works offline
    for path in (
        "/app.js",
        "/scene.js",
        "/plots.js",
        "/style.css",
        "/vendor/three.module.js",
        "/vendor/three.core.js",
        "/vendor/OrbitControls.js",
    ):
        status, data = request(url, "GET", path)
        assert status == 200 and len(data) > 1000, path
    status, _ = request(url, "DELETE", "/api/fk")
    assert status == 405


def test_server_is_alive_after_the_abuse(server: tuple[str, Any]) -> None:
    url, process = server
    assert process.poll() is None
    status, payload = post(url, "/api/fk", {"q": Q})
    assert status == 200 and len(payload["T"]) == 4


def test_cli_rejects_an_unknown_robot() -> None:
    from hmi.cli import main

    assert main(["../etc/passwd"]) == 2


def test_an_arm_without_manipulability_gets_an_ellipse_or_one_clear_reason() -> None:
    """The SCARA has a closed-form ik but no generated manipulability: the ellipse's centre
    is ranked by J's singular values instead, and an ellipse it cannot follow is a
    ValueError naming the robot (the API's 4xx), not an AttributeError."""
    from hmi import references, robots

    scara = robots.load("scara")
    assert scara.has_ik and "manipulability" not in scara.functions
    with pytest.raises(ValueError, match="no continuous in-limit ellipse found for scara"):
        references.reference(scara, "ellipse", 4.0)
