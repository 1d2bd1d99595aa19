"""The HMI page in Debian's headless Chromium, driven by tests/hmi_browser.mjs (playwright-core):
slider -> displayed pose = the generated fk, Cartesian jog steps, an unreachable target refused
with the arm kept, a 1 s simulation whose plots fill in and that starts from the jogged pose,
stop, the Stanford arm, and screenshots in results/hmi/ that must not be blank. Node, chromium
and node_modules are required: a missing one fails the test (make test installs them)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path
from typing import Any

import matplotlib.image
import numpy as np
import pytest

from generated.python import puma560_numpy as puma
from generated.python import stanford_numpy as stanford
from tests.conftest import ROOT
from tests.hmi_server import running_server

OUT = ROOT / "results" / "hmi"
T_TOL = 5.1e-5  # the page shows T with 4 decimals
MM_TOL = 5.1e-3  # positions in mm with 2 decimals
DEG_TOL = 5.1e-3  # roll-pitch-yaw in degrees with 2 decimals


def require_tools() -> str:
    """The node binary; fails (not skips) when node, chromium or playwright-core is missing."""
    node = shutil.which("node")
    if node is None:
        pytest.fail("node not found: run `bash scripts/install-system-deps.sh` (make test does)")
    if not Path("/usr/bin/chromium").exists():
        pytest.fail("/usr/bin/chromium not found: run `bash scripts/install-system-deps.sh`")
    if not (ROOT / "node_modules" / "playwright-core").exists():
        pytest.fail("node_modules/playwright-core missing: run `npm ci` (make test does)")
    return node


@pytest.fixture(scope="module")
def report() -> dict[str, Any]:
    node = require_tools()
    OUT.mkdir(parents=True, exist_ok=True)
    for old in OUT.glob("*.png"):
        old.unlink()
    with running_server("puma560") as (url, _):
        result = subprocess.run(
            [node, str(ROOT / "tests" / "hmi_browser.mjs"), url + "/", str(OUT)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=170,
        )
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1])


def check_pose(step: dict[str, Any], fk: Any, fk_pose: Any) -> None:
    """The displayed T, position and roll-pitch-yaw are the generated fk of the page's q."""
    q = np.array(step["q"])
    np.testing.assert_allclose(step["T"], fk(q), rtol=0, atol=T_TOL)
    pose = fk_pose(q)
    np.testing.assert_allclose(step["position_mm"], 1000 * pose[:3], rtol=0, atol=MM_TOL)
    np.testing.assert_allclose(step["rpy_deg"], np.rad2deg(pose[3:]), rtol=0, atol=DEG_TOL)


def test_page_loads_without_errors(report: dict[str, Any]) -> None:
    assert report["console_errors"] == []
    assert report["robot"] == "puma560"
    check_pose(report["steps"]["home"], puma.fk, puma.fk_pose)


def test_slider_moves_the_arm_to_fk(report: dict[str, Any]) -> None:
    home, moved = report["steps"]["home"], report["steps"]["slider"]
    # 10 and 20 key presses of 0.1 deg on the sliders of q1 and q2
    np.testing.assert_allclose(
        np.subtract(moved["slider"], home["slider"]), [1, 2, 0, 0, 0, 0], atol=1e-9
    )
    np.testing.assert_allclose(np.rad2deg(moved["q"][:2]), moved["slider"][:2], atol=1e-9)
    assert moved["q"][2:] == home["q"][2:]
    np.testing.assert_allclose(moved["field"], np.rad2deg(moved["q"]), atol=0.006)
    check_pose(moved, puma.fk, puma.fk_pose)
    q = np.array(moved["q"])
    np.testing.assert_allclose(moved["gravity"], puma.gravity(q), atol=5.1e-4)
    np.testing.assert_allclose(moved["cond_A"], np.linalg.cond(puma.mass_matrix(q)), atol=5.1e-3)
    np.testing.assert_allclose(
        [float(v) for v in moved["singularity_factors"]], puma.singularity_factors(q), atol=5.1e-5
    )
    assert moved["manipulability"] == pytest.approx(puma.manipulability(q)[0], rel=1e-4)


def test_cartesian_jog_steps(report: dict[str, Any]) -> None:
    before, z, yaw = (report["steps"][k] for k in ("slider", "jog_z", "jog_yaw"))
    assert "OK" in z["message"] and "ok" in z["message_class"]
    check_pose(z, puma.fk, puma.fk_pose)
    dz = puma.fk_pose(np.array(z["q"])) - puma.fk_pose(np.array(before["q"]))
    np.testing.assert_allclose(dz, [0, 0, 0.010, 0, 0, 0], atol=1e-9)
    dyaw = puma.fk_pose(np.array(yaw["q"])) - puma.fk_pose(np.array(z["q"]))
    np.testing.assert_allclose(dyaw, [0, 0, 0, 0, 0, np.deg2rad(5)], atol=1e-9)
    check_pose(yaw, puma.fk, puma.fk_pose)


def test_unreachable_target_keeps_the_arm(report: dict[str, Any]) -> None:
    refused = report["steps"].get("refused")
    assert refused, "no x + 100 mm jog was refused within 20 clicks"
    after = refused["after"]
    assert "E_UNREACHABLE" in after["message"] or "E_JOINT_LIMIT" in after["message"]
    assert "refused, arm kept" in after["message"] and "error" in after["message_class"]
    assert after["q"] == refused["before"]["q"]
    assert after["T"] == refused["before"]["T"]


def test_simulation_runs_and_plots_fill(report: dict[str, Any]) -> None:
    sim = report["steps"]["simulation"]
    assert sim["status"].startswith("done: 1.000 s simulated"), sim["status"]
    assert sim["samples"] == 101 and sim["last_run"]["shown"] == 101
    for ink in sim["ink"]:  # actual (blue) and error (red) curves drawn on every joint's plot
        assert ink["blue"] > 150 and ink["red"] > 150, ink
    stop = report["steps"]["stop"]
    assert stop["status"].startswith("stopped by the user"), stop["status"]
    assert 0 < stop["last_run"]["t"] < 5 and stop["shown_later"] == stop["last_run"]["shown"]


def test_runs_start_from_the_jogged_pose(report: dict[str, Any]) -> None:
    """The first plotted sample (actual and desired) of a run is the arm's pose before it."""
    sim, home = report["steps"]["simulation"], report["steps"]["home"]
    jogged = np.array(sim["jogged_q"])
    assert np.abs(jogged - home["q"]).max() > 0.01  # the slider and Cartesian jogs moved it
    np.testing.assert_allclose(jogged, report["steps"]["refused"]["after"]["q"], atol=0)
    np.testing.assert_allclose(sim["first"]["q"], jogged, rtol=0, atol=1e-8)  # 9 digits
    np.testing.assert_allclose(sim["first"]["q_des"], jogged, rtol=0, atol=1e-8)
    assert "from the current pose" in sim["notes"], sim["notes"]
    # the ellipse starts where the cubic run left the arm and approaches the path first
    stop = report["steps"]["stop"]
    np.testing.assert_allclose(stop["first"]["q"], stop["start_q"], rtol=0, atol=1e-8)
    np.testing.assert_allclose(stop["start_q"], report["steps"]["after_simulation"]["q"], atol=0)
    assert stop["notes"].startswith("approach from the current pose"), stop["notes"]
    assert "first moves to the start of the ellipse" in stop["notes"], stop["notes"]


def test_stanford_prismatic_joint(report: dict[str, Any]) -> None:
    s = report["steps"]["stanford"]
    assert s["units"] == ["°", "°", "m", "°", "°", "°"]
    check_pose(s, stanford.fk, stanford.fk_pose)
    assert s["singularity_factors"] == ["n/a"] * 3
    jog = report["steps"]["stanford_jog"]
    check_pose(jog, stanford.fk, stanford.fk_pose)


def distinct_colours(path: Path) -> int:
    """Number of distinct RGB colours of a PNG."""
    rgb = (np.asarray(matplotlib.image.imread(path))[..., :3] * 255).astype(np.uint32)
    return len(np.unique((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]))


def test_screenshots_are_not_blank(report: dict[str, Any]) -> None:
    names = [
        "01_home",
        "02_slider",
        "03_unreachable",
        "04_simulation",
        "05_workspace",
        "06_stanford",
    ]
    for name in names:
        page, scene = OUT / f"{name}.png", OUT / f"{name}_scene.png"
        assert page.exists() and scene.exists(), name
        assert distinct_colours(page) > 500, name
        image = np.asarray(matplotlib.image.imread(scene))[..., :3]
        background = np.array([0xF7, 0xF9, 0xFB]) / 255
        drawn = np.abs(image - background).max(-1) > 0.08
        assert drawn.mean() > 0.01, f"{name}: 3D view nearly empty"
        assert distinct_colours(scene) > 100, name
