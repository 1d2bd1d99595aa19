"""URDF import (derive/urdf.py): the PUMA and UR5 URDFs of robots/urdf/ give the same model as
their DH robot files (to rounding, 1e-12), pass the harness against the numeric reference
reading the URDF directly (verify/urdf_data.py), and bad URDFs give one error line naming the
element and its line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from derive.errors import RobotFileError
from derive.model.robot import load_robot
from derive.model.urdf import load_urdf, urdf_to_yaml
from tests.conftest import GENERATED, ROOT, VERIFY
from verify import reference as ref
from verify import reference_dynamics as rd
from verify.backends import load_module
from verify.robot_data import read_robot
from verify.urdf_data import read_urdf

URDFS = {"puma560": ROOT / "robots/urdf/puma560.urdf", "ur5": ROOT / "robots/urdf/ur5.urdf"}
HARNESS_SAMPLES = ("--samples", "300", "--fd-samples", "60")
AGREEMENT = 1e-12  # relative to the largest entry: both are exact models, rounded in double
# What the URDF tests compare and verify: the model read from the file is the subject here,
# and every function built on it is derived by the same code as from a robot file, where the
# harness checks all of them (tests/test_harness.py, puma560_modified for modified DH). ik
# without ik_nearest also covers a harness run on a subset.
URDF_FUNCTIONS = (
    "fk,link_frames,jacobian0,jacobianN,fk_pose,ik,jacobian_inverse,manipulability,gravity,"
    "mass_matrix,coriolis_matrix,inverse_dynamics,forward_dynamics"
)


def _close(actual: np.ndarray, expected: np.ndarray) -> None:
    scale = max(1.0, float(np.abs(expected).max()))
    assert float(np.abs(actual - expected).max()) <= AGREEMENT * scale


@pytest.fixture(scope="module", params=sorted(URDFS))
def generated_from_urdf(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    name = request.param
    out = tmp_path_factory.mktemp(f"urdf_{name}") / "generated"
    relative = URDFS[name].relative_to(ROOT).as_posix()
    subprocess.run(
        [
            sys.executable,
            "-m",
            "derive",
            relative,
            "--out",
            str(out),
            "-q",
            "--only",
            URDF_FUNCTIONS,
        ],
        cwd=ROOT,
        check=True,
    )
    return name, out


def test_urdf_model_equals_the_dh_file(generated_from_urdf) -> None:  # type: ignore[no-untyped-def]
    """Every frame-independent function of the URDF's code equals the DH file's; the URDF
    carries no motor inertias, so those are added back to A and the torques."""
    name, out = generated_from_urdf
    from_urdf = load_module(out / "python" / f"{name}_numpy.py")
    from_dh = load_module(GENERATED / "python" / f"{name}_numpy.py")
    robot = read_robot(ROOT / "robots" / f"{name}.yaml")
    rng = np.random.default_rng(4)
    q = rng.uniform(robot.lower, robot.upper, (300, robot.n))
    qd, qdd = rng.normal(size=q.shape), rng.normal(size=q.shape)
    motor = robot.motor_inertia
    for function in ("fk", "jacobian0", "jacobianN", "fk_pose", "gravity", "manipulability"):
        _close(getattr(from_urdf, function)(q), getattr(from_dh, function)(q))
    _close(from_urdf.mass_matrix(q) + np.diag(motor), from_dh.mass_matrix(q))
    _close(
        from_urdf.inverse_dynamics(q, qd, qdd) + motor * qdd, from_dh.inverse_dynamics(q, qd, qdd)
    )
    _close(from_urdf.coriolis_matrix(q, qd), from_dh.coriolis_matrix(q, qd))
    assert hasattr(from_urdf, "ik") == hasattr(from_dh, "ik")


def test_harness_passes_on_the_urdf(generated_from_urdf) -> None:  # type: ignore[no-untyped-def]
    _, out = generated_from_urdf
    result = subprocess.run(
        [*VERIFY, "--generated", str(out), *HARNESS_SAMPLES],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr
    assert "FAIL" not in result.stdout


@pytest.mark.parametrize("name", sorted(URDFS))
def test_direct_urdf_reference_equals_the_dh_reference(name: str) -> None:
    """The harness's two references agree: the URDF read directly and the DH file."""
    urdf, dh = read_urdf(URDFS[name]), read_robot(ROOT / "robots" / f"{name}.yaml")
    q = np.random.default_rng(2).uniform(dh.lower, dh.upper, (100, dh.n))
    _close(ref.fk(urdf, q), ref.fk(dh, q))
    _close(ref.jacobian0(urdf, q), ref.jacobian0(dh, q))
    _close(rd.mass_matrix(urdf, q) + np.diag(dh.motor_inertia), rd.mass_matrix(dh, q))


def test_the_puma_urdf_converts_to_craigs_modified_dh_table() -> None:
    """Exact conversion: the textbook modified-DH PUMA (Craig, Table 3.4), twists alternating."""
    robot = load_urdf(URDFS["puma560"])
    dh = load_robot(ROOT / "robots/puma560.yaml")
    rows = [(link.alpha, link.a, link.d, link.theta) for link in robot.links]
    half = dh.links[0].alpha  # pi/2, exactly
    assert rows == [
        (0, 0, 0, 0),
        (half, 0, 0, 0),
        (0, dh.links[1].a, dh.links[2].d, 0),
        (-half, dh.links[2].a, dh.links[3].d, 0),
        (half, 0, 0, 0),
        (-half, 0, 0, 0),
    ]
    assert "convention: modified" in urdf_to_yaml(URDFS["puma560"])


def _urdf(tmp_path: Path, body: str, prologue: str = "") -> Path:
    path = tmp_path / "bad.urdf"
    path.write_text(f'<?xml version="1.0"?>\n{prologue}<robot name="bad">\n{body}\n</robot>\n')
    return path


# line 3: link a; line 4: link b with its inertial; lines 5-6: the joint
GOOD_JOINT = """  <link name="a"/>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>"""
NO_LIMIT = GOOD_JOINT.replace('<limit lower="-1" upper="1"/>', "")


@pytest.mark.parametrize(
    ("body", "where", "expected"),
    [
        (GOOD_JOINT.replace('type="revolute"', 'type="ball"'), 'line 5 <joint name="j1">', "type"),
        (GOOD_JOINT.replace('xyz="0 0 1"', 'xyz="0 0"'), "line 6 <axis>", "3 finite numbers"),
        (GOOD_JOINT.replace('xyz="0 0 1"', 'xyz="0 0 0"'), "line 6 <axis>", "non-zero axis"),
        (GOOD_JOINT.replace('lower="-1"', 'lower="2"'), "line 6 <limit>", "lower < upper"),
        (NO_LIMIT, 'line 5 <joint name="j1">', "lower and upper limits"),
        (GOOD_JOINT.replace('<child link="b"/>', '<child link="c"/>'), "line 5 <joint", "<link>"),
        (GOOD_JOINT.replace('value="1"', 'value="-1"'), "line 4 <mass>", "mass >= 0"),
        (GOOD_JOINT.replace('ixx="1"', 'ixx="3"'), 'line 4 <link name="b">', "triangle"),
        (  # the URDF's opt-out is named as a URDF writes it
            GOOD_JOINT.replace('ixx="1"', 'ixx="3"'),
            'line 4 <link name="b">',
            '<dhgen unphysical_inertia="why the published data is kept"/>',
        ),
        (GOOD_JOINT + '\n  <link name="c"/>', 'line 2 <robot name="bad">', "one root link"),
        (  # a prismatic joint needs its range: none given is not a slider that runs freely
            GOOD_JOINT.replace('"revolute"', '"prismatic"').replace(
                'lower="-1" upper="1"', 'lower="0" upper="0"'
            ),
            "line 6 <limit>",
            "lower < upper",
        ),
        (  # only fixed joints, several leaves (a quadrotor's rotors): no chain to choose
            '<link name="a"/><link name="b"/><link name="c"/>'
            '<joint name="f1" type="fixed"><parent link="a"/><child link="b"/></joint>'
            '<joint name="f2" type="fixed"><parent link="a"/><child link="c"/></joint>',
            'line 2 <robot name="bad">',
            "at least one revolute, continuous or prismatic joint",
        ),
        ("<link>", "line", "well-formed XML"),
    ],
)
def test_bad_urdf_names_element_and_line(
    tmp_path: Path, body: str, where: str, expected: str
) -> None:
    path = _urdf(tmp_path, body)
    with pytest.raises(RobotFileError) as error:
        load_urdf(path)
    message = str(error.value)
    assert str(path) in message and where in message and expected in message, message


@pytest.mark.parametrize(
    "limit",
    [
        '<limit effort="35" velocity="20"/>',
        '<limit lower="0" upper="0" effort="1"/>',
        '<limit lower="-1e+16" upper="1e+16"/>',  # SDF's "no limit", iris.urdf's rotors
    ],
)
def test_a_revolute_joint_without_a_range_turns_freely(tmp_path: Path, limit: str) -> None:
    """A revolute <limit> without lower and upper, or with both 0 (urdfdom's defaults, as a
    wheel's or a knee's are written), or beyond +-1e6 rad, is a continuous joint, and generate
    says so; verify's own reading of the file agrees."""
    path = _urdf(tmp_path, GOOD_JOINT.replace('<limit lower="-1" upper="1"/>', limit))
    robot = load_urdf(path)
    assert robot.links[0].continuous and robot.urdf is not None
    (note,) = robot.urdf.notes
    assert note.startswith('line 5 <joint name="j1">') and "modelled as continuous" in note
    direct = read_urdf(path, robot.urdf.tip, {}, {})
    assert (direct.lower[0], direct.upper[0]) == (-np.pi, np.pi)
    assert load_urdf(_urdf(tmp_path, GOOD_JOINT)).urdf.notes == ()  # type: ignore[union-attr]
    bounded = read_urdf(_urdf(tmp_path, GOOD_JOINT), "b", {}, {})
    assert (bounded.lower[0], bounded.upper[0]) == (-1.0, 1.0)


def test_generate_warns_and_records_a_free_revolute(tmp_path: Path) -> None:
    """`dhgen generate` warns naming the joint taken as continuous, and the manifest keeps
    the same line under "urdf"."""
    path = _urdf(tmp_path, GOOD_JOINT.replace('lower="-1" upper="1"', 'lower="0" upper="0"'))
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "derive", str(path), "--out", str(out), "--only", "fk"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    warning = f'{path} line 5 <joint name="j1">: its <limit> gives no range'
    assert warning in done.stderr
    entry = json.loads((out / "manifest.json").read_text())["bad"]
    (note,) = entry["urdf"]["notes"]
    assert note.startswith('line 5 <joint name="j1">: its <limit> gives no range')


def test_a_tree_of_more_joints_than_a_model_takes_names_the_count(tmp_path: Path) -> None:
    """A humanoid's 33 moving joints: one line with the count and how to choose a chain."""
    links = "".join(f'<link name="l{i}"/>' for i in range(34))
    joints = "".join(
        f'<joint name="j{i}" type="continuous"><parent link="l0"/><child link="l{i}"/></joint>'
        for i in range(1, 34)
    )
    with pytest.raises(RobotFileError) as error:
        load_urdf(_urdf(tmp_path, links + joints))
    message = str(error.value)
    assert "at most 32 moving joints" in message and "--tip LINK" in message, message
    assert "'33 moving joints in the tree'" in message, message


def test_a_point_mass_written_with_rounding_is_a_point_mass(tmp_path: Path) -> None:
    """iCub's URDF writes point masses as ixx = -5.4e-20, iyy = 4.1e-18, iyz = -2.7e-20: no
    body has that inertia, but each entry is below m (1 um)^2, so each is taken as 0 and
    reported (the --no-snap model as written is refused)."""
    point = '<inertia ixx="-5.42101e-20" iyy="4.07592e-18" izz="0" iyz="-2.71051e-20"/>'
    body = GOOD_JOINT.replace('<inertia ixx="1" iyy="1" izz="1"/>', point)
    robot = load_urdf(_urdf(tmp_path, body))
    assert robot.links[0].inertia == (0,) * 6
    assert robot.snapped is not None
    assert [s.written for s in robot.snapped.snaps] == [
        "-5.42101e-20",
        "4.07592e-18",
        "-2.71051e-20",
    ]
    with pytest.raises(RobotFileError, match="positive semi-definite"):
        load_urdf(_urdf(tmp_path, body), snap=False)


def test_good_urdf_loads_and_doctype_is_refused(tmp_path: Path) -> None:
    assert load_urdf(_urdf(tmp_path, GOOD_JOINT)).n == 1
    with pytest.raises(RobotFileError, match="no DOCTYPE"):
        load_urdf(_urdf(tmp_path, GOOD_JOINT, "<!DOCTYPE robot [<!ENTITY x 'y'>]>\n"))


ROD = (
    '<inertial><origin xyz="{x} 0 0"/><mass value="{m}"/>'
    '<inertia ixx="{ixx}" iyy="{i}" izz="{i}"/></inertial>'
)
JOINT = '<parent link="a"/><child link="b"/><axis xyz="0 1 0"/>'


def test_fixed_joints_merge_their_bodies(tmp_path: Path) -> None:
    """A 1.2 m, 2 kg rod (I = m L^2 / 12 = 0.24) equals its two 1 kg halves (0.03 each about
    their COMs, 0.3 m from the rod's) joined by a fixed joint: exactly, in the DH table."""
    whole = tmp_path / "whole.urdf"
    whole.write_text(
        '<robot name="rod"><link name="a"/><link name="b">'
        + ROD.format(x=0.6, m=2, ixx=0.02, i=0.24)
        + f'</link><joint name="j" type="continuous">{JOINT}</joint></robot>'
    )
    halves = tmp_path / "halves.urdf"
    halves.write_text(
        '<robot name="rod"><link name="a"/><link name="b">'
        + ROD.format(x=0.3, m=1, ixx=0.01, i=0.03)
        + f'</link><joint name="j" type="continuous">{JOINT}</joint><link name="c">'
        + ROD.format(x=0.3, m=1, ixx=0.01, i=0.03)
        + '</link><joint name="f" type="fixed"><parent link="b"/><child link="c"/>'
        '<origin xyz="0.6 0 0"/></joint></robot>'
    )
    a, b = load_urdf(whole).links[0], load_urdf(halves).links[0]
    assert (a.mass, a.com, a.inertia) == (b.mass, b.com, b.inertia)
