"""URDF trees: the chain to a tip link is modelled, the subtrees off it (fixed frames, a
camera, gripper fingers) lumped into the link they hang from with their moving joints frozen
(--freeze, default 0; a mimic joint follows its master). The converted DH model is checked
against verify's own reading of the same tree (verify/urdf_data.py, written apart), and on
real arms from the example-robot-data package as their vendors ship them."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from derive.errors import RobotFileError
from derive.model import snapping
from derive.model.urdf import load_urdf, urdf_to_yaml
from tests.conftest import example_robot_data
from verify import reference as ref
from verify import reference_dynamics as rd
from verify.exact_numbers import Rounding
from verify.robot_data import read_robot
from verify.urdf_data import read_urdf

AGREEMENT = 1e-12  # relative to the largest entry: both models are exact, rounded in double


def _inertial(mass: float, x: float = 0.0) -> str:
    return (
        f'<inertial><origin xyz="{x} 0.01 0.02"/><mass value="{mass}"/>'
        '<inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0.001"/></inertial>'
    )


def _joint(name: str, kind: str, parent: str, child: str, xyz: str, extra: str = "") -> str:
    limit = '<limit lower="-2" upper="2"/>' if kind == "revolute" else ""
    limit = '<limit lower="0" upper="0.04"/>' if kind == "prismatic" else limit
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="0 0.3 0"/><axis xyz="0 1 0"/>{limit}{extra}</joint>'
    )


# a two-joint arm with a camera beside its base, a flange, a hand with two fingers (the
# second a mimic of the first) and a tool-centre frame
GRIPPER_ARM = "\n".join(
    [
        '<?xml version="1.0"?>',
        '<robot name="gripper_arm">',
        *(
            f'<link name="{n}">{_inertial(m, x)}</link>'
            for n, m, x in (
                ("base", 5, 0),
                ("camera", 0.3, 0.05),
                ("l1", 2, 0.1),
                ("l2", 1.5, 0.2),
                ("flange", 0.2, 0),
                ("hand", 0.6, 0.01),
                ("left", 0.1, 0.0),
                ("right", 0.1, 0.0),
            )
        ),
        '<link name="tcp"/>',
        _joint("camera_joint", "fixed", "base", "camera", "0.1 0 0.2"),
        _joint("j1", "revolute", "base", "l1", "0 0 0.3"),
        _joint("j2", "revolute", "l1", "l2", "0.4 0 0"),
        _joint("flange_joint", "fixed", "l2", "flange", "0.3 0 0"),
        _joint("hand_joint", "fixed", "flange", "hand", "0 0 0.05"),
        _joint("finger1", "prismatic", "hand", "left", "0 0.02 0.05"),
        _joint(
            "finger2",
            "prismatic",
            "hand",
            "right",
            "0 -0.02 0.05",
            '<mimic joint="finger1" multiplier="-1" offset="0.04"/>',
        ),
        _joint("tcp_joint", "fixed", "hand", "tcp", "0 0 0.1"),
        "</robot>",
    ]
)


@pytest.fixture
def gripper_arm(tmp_path: Path) -> Path:
    path = tmp_path / "gripper_arm.urdf"
    path.write_text(GRIPPER_ARM + "\n")
    return path


def _close(actual: np.ndarray, expected: np.ndarray) -> None:
    scale = max(1.0, float(np.abs(expected).max()))
    assert float(np.abs(actual - expected).max()) <= AGREEMENT * scale


def _agree(
    path: Path,
    tip: str | None,
    freeze: dict[str, float],
    tmp_path: Path,
    frames: list[str] | None = None,
) -> None:
    """The converted DH model (as `dhgen import` writes it) equals verify's reading of the
    tree: fk, the Jacobian, A and G at random configurations, and each named frame's fk
    and Jacobian."""
    robot = load_urdf(path, tip, freeze, frames)
    dh_file = tmp_path / f"{robot.name}.yaml"
    dh_file.write_text(urdf_to_yaml(path, tip, freeze, frames))
    assert robot.urdf is not None
    dh = read_robot(dh_file)
    named = dict(robot.urdf.frames)
    # the file's numbers taken as exact values by verify's own reading of the rule
    rule = Rounding(snapping.ANGLE, snapping.LENGTH, snapping.INERTIA_PRODUCT, snapping.GYRATION)
    direct = read_urdf(
        path, robot.urdf.tip, dict(robot.urdf.frozen), named, rule, tree=robot.urdf.tree
    )
    q = np.random.default_rng(3).uniform(dh.lower, dh.upper, (50, dh.n))
    _close(ref.fk(dh, q), ref.fk(direct, q))
    _close(ref.jacobian0(dh, q), ref.jacobian0(direct, q))
    _close(rd.mass_matrix(dh, q), rd.mass_matrix(direct, q))
    _close(rd.gravity_torque(dh, q), rd.gravity_torque(direct, q))
    assert sorted(dh.frames) == sorted(direct.frames) == sorted(named)
    for name in named:
        ours, theirs = dh.framed(name), direct.framed(name)
        assert ours.n == theirs.n
        part = q[:, : ours.n]
        _close(ref.fk(ours, part), ref.fk(theirs, part))
        _close(ref.jacobian0(ours, part), ref.jacobian0(theirs, part))


def test_moving_branches_are_modelled_as_a_tree(gripper_arm: Path, tmp_path: Path) -> None:
    """Without --tip, both fingers are joints of their own, each hanging from link 2 (the
    hand is fixed to it), the second beside the first (Khalil-Kleinfinger's gamma and b);
    fk is the last finger's and the fixed leaves (the tcp) are named frames."""
    robot = load_urdf(gripper_arm)
    assert robot.urdf is not None and robot.urdf.tree and robot.urdf.frozen == ()
    assert robot.n == 4 and robot.parents == (-1, 0, 1, 1) and robot.is_tree
    assert robot.urdf.tip == "right"
    assert [f.name for f in robot.frames] == ["tcp"]
    assert robot.urdf.mimics == (("finger2", "finger1", -1.0, 0.04),)
    data = yaml.safe_load(urdf_to_yaml(gripper_arm))
    assert data["links"][3]["parent"] == 2 and "parent" not in data["links"][2]
    _agree(gripper_arm, None, {}, tmp_path)


def test_a_freeze_without_a_tip_still_needs_one_chain(gripper_arm: Path) -> None:
    with pytest.raises(RobotFileError) as error:
        load_urdf(gripper_arm, None, {"finger1": 0.01})
    message = str(error.value)
    assert "several end at left, right" in message and "--tip LINK" in message, message
    assert "\n" not in message


def test_the_chain_to_the_tip_lumps_and_freezes_the_rest(gripper_arm: Path, tmp_path: Path) -> None:
    robot = load_urdf(gripper_arm, "tcp")
    assert robot.n == 2 and robot.urdf is not None
    assert robot.urdf.tip == "tcp"
    # finger2 = -1 * finger1 + 0.04: closed and open are the ends of its range
    assert robot.urdf.frozen == (("finger1", 0.0), ("finger2", 0.04))
    # every body after the first joint ends up in link 2, except l1's own
    assert float(robot.links[1].mass) == pytest.approx(1.5 + 0.2 + 0.6 + 0.1 + 0.1, abs=1e-15)
    assert float(robot.links[0].mass) == pytest.approx(2.0, abs=1e-15)
    _agree(gripper_arm, "tcp", {}, tmp_path)
    _agree(gripper_arm, "tcp", {"finger1": 0.03}, tmp_path)
    assert load_urdf(gripper_arm, "tcp", {"finger1": 0.03}).urdf.frozen == (  # type: ignore[union-attr]
        ("finger1", 0.03),
        ("finger2", pytest.approx(0.01)),
    )


def test_named_frames_are_fixed_to_the_link_that_moves_them(
    gripper_arm: Path, tmp_path: Path
) -> None:
    """--frames: the flange and the hand ride on link 2, a frozen finger too (at its frozen
    value); by default only fixed leaves on moving links are named (the camera on the base
    is not, and the tcp is the tip)."""
    assert load_urdf(gripper_arm, "tcp").frames == ()
    robot = load_urdf(gripper_arm, "tcp", {"finger1": 0.02}, ["flange", "hand", "left"])
    assert [(f.name, f.link) for f in robot.frames] == [("flange", 2), ("hand", 2), ("left", 2)]
    _agree(gripper_arm, "tcp", {"finger1": 0.02}, tmp_path, ["flange", "hand", "left"])
    fixed_hand = tmp_path / "fixed_hand.urdf"
    fixed_hand.write_text(GRIPPER_ARM.replace('type="prismatic"', 'type="fixed"'))
    by_default = load_urdf(fixed_hand)
    assert sorted(f.name for f in by_default.frames) == ["left", "right", "tcp"]
    _agree(fixed_hand, None, {}, tmp_path)


@pytest.mark.parametrize(
    ("frames", "expected"),
    [
        (["nowhere"], "the name of a <link>"),
        (["tcp"], "a link other than the tip"),
        (["camera"], "fixed to the base"),
    ],
)
def test_bad_frames_are_one_clear_line(gripper_arm: Path, frames: list[str], expected: str) -> None:
    with pytest.raises(RobotFileError) as error:
        load_urdf(gripper_arm, "tcp", None, frames)
    message = str(error.value)
    assert expected in message and "--frames" in message and "\n" not in message, message


@pytest.mark.parametrize(
    ("tip", "freeze", "expected"),
    [
        ("nowhere", {}, "the name of a <link>"),
        ("tcp", {"j2": 0.1}, "a moving joint off the chain"),
        ("tcp", {"wrist": 0.1}, "a moving joint off the chain"),
        ("tcp", {"finger1": 0.05}, "within its limits"),
    ],
)
def test_bad_selections_are_one_clear_line(
    gripper_arm: Path, tip: str, freeze: dict[str, float], expected: str
) -> None:
    with pytest.raises(RobotFileError) as error:
        load_urdf(gripper_arm, tip, freeze)
    assert expected in str(error.value) and "\n" not in str(error.value), str(error.value)


def test_fixed_leaves_after_the_last_joint_end_the_chain_there(tmp_path: Path) -> None:
    """A UR arm's tool0 and ee_link both hang from wrist_3_link: fk ends at that moving link
    and no --tip is needed. Here the fingers and the tcp are fixed leaves after j2: the
    chain ends at l2, and their bodies are lumped into it."""
    text = GRIPPER_ARM.replace(
        _joint("finger1", "prismatic", "hand", "left", "0 0.02 0.05"),
        _joint("finger1", "fixed", "hand", "left", "0 0.02 0.05"),
    ).replace('<mimic joint="finger1" multiplier="-1" offset="0.04"/>', "")
    text = text.replace('type="prismatic"', 'type="fixed"')
    path = tmp_path / "fixed_hand.urdf"
    path.write_text(text)
    robot = load_urdf(path)
    assert robot.n == 2 and robot.urdf is not None
    assert robot.urdf.tip == "l2" and robot.urdf.frozen == ()
    assert float(robot.links[1].mass) == pytest.approx(1.5 + 0.2 + 0.6 + 0.1 + 0.1, abs=1e-15)
    _agree(path, None, {}, tmp_path)


@pytest.mark.parametrize(
    ("relative", "tip", "joints"),
    [
        ("ur_description/urdf/ur5_robot.urdf", None, 6),
        ("ur_description/urdf/ur5_gripper.urdf", None, 6),
        ("panda_description/urdf/panda.urdf", "panda_hand_tcp", 7),
        ("xarm_description/urdf/xarm7.urdf", None, 7),
    ],
)
def test_real_arms_load_as_shipped(
    relative: str, tip: str | None, joints: int, tmp_path: Path
) -> None:
    path = example_robot_data(relative)
    robot = load_urdf(path, tip)
    assert robot.n == joints
    data = yaml.safe_load(urdf_to_yaml(path, tip))
    assert len(data["links"]) == joints
    _agree(path, tip, {}, tmp_path)


@pytest.mark.parametrize(
    ("arguments", "expected"),
    [
        (["robots/scara.yaml", "--tip", "tcp"], "no URDF is given"),
        (["{urdf}", "--tip", "tcp", "--freeze", "finger1"], "expected JOINT=VALUE"),
        (["{urdf}", "--tip", "tcp", "--freeze", "finger1=nan"], "a finite number"),
        (["{urdf}", "--freeze", "finger1=0.01"], "choose one with --tip LINK"),
    ],
)
def test_generate_refuses_bad_selections_in_one_line(
    gripper_arm: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    arguments: list[str],
    expected: str,
) -> None:
    from derive.cli.main import main

    argv = ["generate", *(a.format(urdf=gripper_arm) for a in arguments), "--out", str(tmp_path)]
    assert main(argv) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and expected in error, error
    assert not (tmp_path / "manifest.json").exists()


def test_a_urdf_without_inertials_gets_kinematics_and_a_warning(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Every dynamics function would be 0 and forward dynamics always fail: left out, with a
    warning that names the links; --only still makes them."""
    from derive import pipeline

    text = re.sub(r"<inertial>.*?</inertial>", "", GRIPPER_ARM)
    assert "<inertial>" not in text
    path = tmp_path / "bare.urdf"
    path.write_text(text)
    robot = load_urdf(path, "tcp")
    made = pipeline.generate(robot, targets=["numpy"])
    warning = capsys.readouterr().err
    assert "no inertial data" in warning and "any link: l1, l2" in warning, warning
    functions = made.manifest[robot.name]["functions"]
    assert "fk" in functions and "mass_matrix" not in functions and "model" not in functions
    forced = pipeline.generate(robot, ["gravity"], targets=["numpy"])
    assert list(forced.manifest[robot.name]["functions"]) == ["gravity"]


def test_a_urdf_link_without_inertial_is_named(
    gripper_arm: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Among links with bodies, one whose <inertial> is missing is named (a robot file's
    explicit `mass: 0` is not: the SCARA's massless link generates without a warning)."""
    from derive import pipeline

    path = tmp_path / "no_l1.urdf"
    path.write_text(
        GRIPPER_ARM.replace(f'<link name="l1">{_inertial(2, 0.1)}</link>', '<link name="l1"/>')
    )
    robot = load_urdf(path, "tcp")
    pipeline.generate(robot, ["fk"], targets=["numpy"])
    assert capsys.readouterr().err == ""  # --only: the user chose the functions
    with pytest.raises(ValueError, match="stop here"):
        progress = _Stop()
        pipeline.generate(robot, targets=["numpy"], progress=progress)
    assert progress.warnings == [
        "gripper_arm: no inertial data (mass, inertia or motor inertia) for links: l1; their "
        "bodies are zero"
    ]


def test_a_mimic_joint_on_the_chain_follows_its_frozen_master(
    gripper_arm: Path, tmp_path: Path
) -> None:
    """With the tip on the mimicking finger, finger1 (its master) is frozen, so finger2 is
    frozen too, at -1 * finger1 + 0.04: the chain keeps j1 and j2, and no warning."""
    from derive import pipeline

    robot = load_urdf(gripper_arm, "right", {"finger1": 0.01})
    assert robot.n == 2 and robot.urdf is not None
    assert robot.urdf.mimics == ()
    assert robot.urdf.frozen == (("finger1", 0.01), ("finger2", pytest.approx(0.03)))
    _agree(gripper_arm, "right", {"finger1": 0.01}, tmp_path)
    with pytest.raises(ValueError, match="stop here"):
        progress = _Stop()
        pipeline.generate(robot, targets=["numpy"], progress=progress)
    assert progress.warnings == []
    beyond = gripper_arm.with_name("beyond.urdf")  # finger2 = 0.05 - finger1
    beyond.write_text(gripper_arm.read_text().replace('offset="0.04"', 'offset="0.05"'))
    with pytest.raises(RobotFileError, match="followed value: expected a value within its"):
        load_urdf(beyond, "right", {"finger1": 0.0})


def test_a_mimic_joint_whose_master_is_on_the_chain_is_a_joint_of_its_own(
    gripper_arm: Path,
) -> None:
    """A finger that mimics j2 (on the chain): the coupling is not modelled, so the finger
    gets its own q, and generate says so before deriving anything."""
    from derive import pipeline

    coupled = gripper_arm.with_name("coupled.urdf")
    coupled.write_text(
        gripper_arm.read_text()
        .replace('multiplier="-1" offset="0.04"/>', 'multiplier="0.01" offset="0.02"/>')
        .replace('<mimic joint="finger1"', '<mimic joint="j2"')
    )
    robot = load_urdf(coupled, "right")
    assert robot.n == 3 and robot.urdf is not None
    assert robot.urdf.mimics == (("finger2", "j2", 0.01, 0.02),)
    with pytest.raises(ValueError, match="stop here"):
        progress = _Stop()
        pipeline.generate(robot, targets=["numpy"], progress=progress)
    assert progress.warnings == [
        f"{robot.source_path}: joint finger2 mimics j2 (finger2 = 0.01 * j2 + 0.02); "
        "its master is on the chain too, so it is modelled as a joint of its own: give it "
        "that value in q (a mimic follows its master when the master is frozen)"
    ]
    assert load_urdf(gripper_arm, "tcp").urdf.mimics == ()  # type: ignore[union-attr]


class _Stop:
    """A progress listener that records warnings and stops the generation at its first
    stage (the warning comes before any derivation)."""

    def __init__(self) -> None:
        self.warnings: list[str] = []

    def warning(self, text: str) -> None:
        self.warnings.append(text)

    def stage(self, text: str) -> None:
        raise ValueError("stop here")

    def detail(self, text: str) -> None:
        pass


def test_info_shows_the_tree(gripper_arm: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`dhgen info` on a URDF: every link under its joint, the chain, the tip, the frozen
    joints and the named frames marked."""
    from derive.cli.main import main

    assert main(["info", str(gripper_arm), "--tip", "tcp", "--freeze", "finger1=0.01"]) == 0
    text = capsys.readouterr().out
    tree = text[text.index("URDF tree") :].splitlines()
    assert tree[0] == "URDF tree (9 links; * the modelled chain):"
    assert "  *           tcp  (fixed tcp_joint)  [tip: fk]" in tree, tree
    assert any("left  (prismatic finger1)  [frozen at 0.01]" in line for line in tree), tree
    assert any(line.startswith("  *   l1  (revolute j1)") for line in tree), tree


def test_a_frozen_joint_whose_range_excludes_zero_takes_the_limit_nearest_it(
    gripper_arm: Path,
) -> None:
    """A leg's knee with limits [-2.6, -0.6] (a quadruped carrying an arm) needs no --freeze:
    it is frozen at -0.6, the value within its limits nearest 0."""
    path = gripper_arm.with_name("offset_finger.urdf")
    path.write_text(GRIPPER_ARM.replace('lower="0" upper="0.04"', 'lower="0.01" upper="0.04"'))
    robot = load_urdf(path, "tcp")
    assert robot.urdf is not None
    assert robot.urdf.frozen == (("finger1", 0.01), ("finger2", pytest.approx(0.03)))


@pytest.mark.parametrize(
    ("written", "name"),
    [("2dof_planar", "r_2dof_planar"), ("my-arm.v2", "my_arm_v2"), ("int", "int_")],
)
def test_a_urdf_robot_name_becomes_a_c_identifier(
    gripper_arm: Path, written: str, name: str
) -> None:
    path = gripper_arm.with_name("named.urdf")
    path.write_text(GRIPPER_ARM.replace('<robot name="gripper_arm">', f'<robot name="{written}">'))
    assert load_urdf(path, "tcp").name == name


def test_a_urdf_without_links_is_one_clear_line(tmp_path: Path) -> None:
    path = tmp_path / "empty.urdf"
    path.write_text('<?xml version="1.0"?><robot name="empty"></robot>\n')
    with pytest.raises(RobotFileError, match="expected at least one <link>"):
        load_urdf(path)


def test_the_tree_passes_the_harness(gripper_arm: Path, tmp_path: Path) -> None:
    """Every function of the whole tree (the fingers modelled) against verify's own reading
    of the URDF tree, on every backend."""
    import subprocess
    import sys

    root = Path(__file__).resolve().parent.parent
    out = tmp_path / "generated"
    subprocess.run(
        [sys.executable, "-m", "derive", str(gripper_arm), "--out", str(out), "--quiet"],
        cwd=root,
        check=True,
    )
    options = ["--samples", "200", "--fd-samples", "50", "--c-optimisation=-O0"]
    result = subprocess.run(
        [sys.executable, "-m", "verify", "--generated", str(out), *options],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr
    assert "FAIL" not in result.stdout and "link_transforms" in result.stdout


def test_verify_takes_a_point_mass_as_the_generator_does() -> None:
    """verify's own snapping rule (written apart from derive/model/snapping.py): iCub's point
    mass, every entry below m (1 um)^2, is 0 with the manifest's tolerances and kept as
    written without them; a real moment of 1e-4 beside it stays."""
    rule = Rounding(snapping.ANGLE, snapping.LENGTH, snapping.INERTIA_PRODUCT, snapping.GYRATION)
    point = [-5.42101e-20, 4.07592e-18, 0.0, 0.0, 0.0, -2.71051e-20]
    assert rule.inertia_of(point, 0.526) == [0.0] * 6
    assert Rounding().inertia_of(point, 0.526) == point
    assert (
        rule.inertia_of([1e-4, 1e-4, 2e-5, 1e-13, 0.0, 0.0], 0.5) == [1e-4, 1e-4, 2e-5] + [0.0] * 3
    )
