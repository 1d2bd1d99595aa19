"""Robot files: the shipped robots load exactly; bad files give a RobotFileError that names
the file, the field path and what was expected."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
from pathlib import Path
from typing import Any

import pytest
import sympy as sp
import yaml

from derive.errors import RobotFileError
from derive.model.robot import MAX_FILE_BYTES, MAX_LINKS, load_robot

ROOT = Path(__file__).resolve().parent.parent
PUMA = ROOT / "robots" / "puma560.yaml"
STANFORD = ROOT / "robots" / "stanford.yaml"
pi = sp.pi

_LINK_FIELDS = ("a", "alpha", "d", "theta", "mass", "motor_inertia", "viscous", "coulomb")


def _all_numbers(robot: Any) -> list[sp.Expr]:
    numbers = list(robot.gravity) + list(robot.base.xyz + robot.base.rpy)
    numbers += list(robot.tool.xyz + robot.tool.rpy)
    for link in robot.links:
        numbers += [getattr(link, f) for f in _LINK_FIELDS]
        numbers += list(link.limits + link.com + link.inertia)
    return numbers


# ---------------------------------------------------------------- shipped robots


def test_puma560_loads_exactly() -> None:
    robot = load_robot(PUMA)
    assert robot.name == "puma560"
    assert robot.prefix == "PUMA560"
    assert robot.n == 6
    assert robot.convention == "standard"
    assert all(link.joint == "revolute" for link in robot.links)
    assert robot.gravity == (0, 0, sp.Rational(-981, 100))
    assert robot.links[2].d == sp.Rational("0.15005")
    assert robot.links[2].d == sp.Rational(15005, 100000)
    assert robot.links[1].a == sp.Rational(4318, 10000)
    assert robot.links[3].d == sp.Rational(4318, 10000)
    assert robot.links[1].limits == (-pi / 4, 5 * pi / 4)
    assert robot.links[0].limits == (-8 * pi / 9, 8 * pi / 9)
    assert [link.alpha for link in robot.links] == [pi / 2, 0, -pi / 2, pi / 2, -pi / 2, 0]
    assert robot.links[3].inertia[0] == sp.Rational(18, 10000)
    assert robot.links[1].mass == sp.Rational(174, 10)
    assert [link.torque_limit for link in robot.links][:2] == [
        sp.Rational(976, 10),
        sp.Rational(1864, 10),
    ]
    assert robot.base.is_identity and robot.tool.is_identity
    assert robot.source_path == str(PUMA)
    assert robot.source_sha256 == hashlib.sha256(PUMA.read_bytes()).hexdigest()
    assert robot.description.startswith("Unimation PUMA 560")
    assert not any(x.has(sp.Float) for x in _all_numbers(robot))


def test_stanford_loads_exactly() -> None:
    robot = load_robot(STANFORD)
    assert robot.name == "stanford"
    assert robot.n == 6
    assert robot.convention == "modified"
    assert [link.joint for link in robot.links] == ["revolute"] * 2 + ["prismatic"] + [
        "revolute"
    ] * 3
    prismatic = robot.links[2]
    assert prismatic.limits == (sp.Rational("0.3048"), sp.Rational("1.27"))
    assert prismatic.theta == -pi / 2
    assert prismatic.alpha == pi / 2
    assert robot.links[0].d == sp.Rational(412, 1000)
    assert robot.links[4].limits == (-pi / 2, pi / 2)
    assert not any(x.has(sp.Float) for x in _all_numbers(robot))


def test_load_robot_accepts_str_path() -> None:
    assert load_robot(str(PUMA)).name == "puma560"


def test_robot_is_frozen() -> None:
    robot = load_robot(PUMA)
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.name = "other"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.links[0].a = sp.Integer(1)  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.base.xyz = (1, 2, 3)  # type: ignore[misc]
    assert isinstance(robot.links, tuple)
    assert isinstance(robot.gravity, tuple)
    assert isinstance(robot.links[0].limits, tuple)
    assert isinstance(robot.links[0].inertia, tuple)


# ---------------------------------------------------------------- helpers for bad files


def _puma_data() -> dict[str, Any]:
    data = yaml.safe_load(PUMA.read_text(encoding="utf-8"))
    assert isinstance(data, dict)
    return copy.deepcopy(data)


def _write(tmp_path: Path, data: object, name: str = "robot.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _expect_error(path: Path, field: str, *expected: str, snap: bool = True) -> RobotFileError:
    with pytest.raises(RobotFileError) as info:
        load_robot(path, snap=snap)
    error = info.value
    message = str(error)
    assert "\n" not in message
    assert message.startswith(f"{path}: ")
    assert error.path == str(path)
    assert error.field == field, message
    assert f"{path}: {field}: expected " in message
    for fragment in expected:
        assert fragment in error.expected, message
        assert fragment in message
    return error


def _navigate(data: Any, keys: tuple[Any, ...]) -> Any:
    for key in keys:
        data = data[key]
    return data


_DELETE = object()

# (id, key path into the PUMA data, new value or _DELETE, field path, expectation fragment)
_BAD_FIELDS: list[tuple[str, tuple[Any, ...], Any, str, str]] = [
    ("missing mass", ("links", 1, "mass"), _DELETE, "links[1].mass", "this required field"),
    ("missing name", ("name",), _DELETE, "name", "this required field"),
    ("missing links", ("links",), _DELETE, "links", "this required field"),
    ("missing limits", ("links", 4, "limits"), _DELETE, "links[4].limits", "required"),
    ("a not a number", ("links", 0, "a"), "abc", "links[0].a", "a number"),
    ("a is a list", ("links", 0, "a"), [1], "links[0].a", "a number"),
    ("a is null", ("links", 0, "a"), None, "links[0].a", "a number"),
    ("a is a bool", ("links", 0, "a"), True, "links[0].a", "a number"),
    ("unknown link key", ("links", 2, "colour"), "red", "links[2].colour", "a known key"),
    ("unknown top key", ("colour",), "red", "colour", "a known key"),
    ("alpha divides by 0", ("links", 0, "alpha"), "pi/0", "links[0].alpha", "division by zero"),
    ("alpha import", ("links", 0, "alpha"), "__import__('os')", "links[0].alpha", "an angle"),
    ("alpha power", ("links", 0, "alpha"), "pi**2", "links[0].alpha", "an angle"),
    ("alpha nan", ("links", 0, "alpha"), float("nan"), "links[0].alpha", "finite"),
    ("theta inf", ("links", 3, "theta"), float("inf"), "links[3].theta", "finite"),
    # beyond the float build's literals (FLT_MAX 3.4e38), and far beyond any robot
    ("a huge", ("links", 1, "a"), 1e299, "links[1].a", "of magnitude at most 1e30"),
    ("mass huge", ("links", 2, "mass"), "-1e20*1e20", "links[2].mass", "at most 1e30"),
    ("torque huge", ("links", 0, "torque_limit"), 10**31, "links[0].torque_limit", "1e30"),
    ("d in degrees", ("links", 0, "d"), "90deg", "links[0].d", "without 'deg'"),
    ("a in degrees", ("links", 1, "a"), "(1)deg", "links[1].a", "without 'deg'"),
    ("mass in degrees", ("links", 1, "mass"), "1deg", "links[1].mass", "without 'deg'"),
    ("com in degrees", ("links", 1, "com", 2), "1deg", "links[1].com[2]", "without 'deg'"),
    ("name with dash", ("name",), "puma-560", "name", "a C identifier"),
    ("name starts digit", ("name",), "1robot", "name", "a C identifier"),
    ("name C keyword", ("name",), "int", "name", "a C identifier"),
    ("name C keyword 2", ("name",), "while", "name", "a C identifier"),
    ("name too long", ("name",), "r" * 33, "name", "at most 32 characters"),
    ("name empty", ("name",), "", "name", "a C identifier"),
    ("name number", ("name",), 560, "name", "a C identifier"),
    ("name Python keyword", ("name",), "lambda", "name", "not a Python keyword"),
    ("name space", ("name",), "puma 560", "name", "a C identifier"),
    ("limits reversed", ("links", 0, "limits"), ["160deg", "-160deg"], "links[0].limits", "<"),
    ("limits equal", ("links", 1, "limits"), [0, 0], "links[1].limits", "lower < upper"),
    ("limits 1 entry", ("links", 0, "limits"), ["0deg"], "links[0].limits", "a list of 2"),
    ("limits 3 entries", ("links", 0, "limits"), [0, 1, 2], "links[0].limits", "a list of 2"),
    ("limits scalar", ("links", 0, "limits"), 1, "links[0].limits", "a list of 2"),
    ("missing limits", ("links", 1, "limits"), _DELETE, "links[1].limits", "this required field"),
    ("continuous with limits", ("links", 0, "continuous"), True, "links[0].limits", "no limits"),
    ("continuous text", ("links", 0, "continuous"), "yes", "links[0].continuous", "true or false"),
    ("limit expression", ("links", 5, "limits", 1), "x", "links[5].limits[1]", "an angle"),
    ("negative mass", ("links", 1, "mass"), -17.4, "links[1].mass", ">= 0"),
    ("negative motor", ("links", 1, "motor_inertia"), "-1/2", "links[1].motor_inertia", ">= 0"),
    ("negative viscous", ("links", 1, "viscous"), -1, "links[1].viscous", ">= 0"),
    ("zero torque limit", ("links", 1, "torque_limit"), 0, "links[1].torque_limit", "> 0"),
    ("torque limit text", ("links", 2, "torque_limit"), "big", "links[2].torque_limit", "number"),
    ("torque limit inf", ("links", 0, "torque_limit"), float("inf"), "links[0].torque_limit", ""),
    (
        "non-PSD inertia",
        ("links", 1, "inertia"),
        [1, 1, 1, 2, 0, 0],
        "links[1].inertia",
        "positive semi-definite",
    ),
    (
        "non-PSD inertia det",
        ("links", 2, "inertia"),
        [1, 1, 1, 0.9, 0.9, -0.9],
        "links[2].inertia",
        "positive semi-definite",
    ),
    (
        "negative inertia",
        ("links", 1, "inertia"),
        [-0.13, 0.524, 0.539, 0, 0, 0],
        "links[1].inertia",
        "positive semi-definite",
    ),
    (
        "triangle inequality",
        ("links", 1, "inertia"),
        [0.1, 0.1, 0.3, 0, 0, 0],
        "links[1].inertia",
        "at most the sum of the other two",
    ),
    (
        "triangle inequality rotated",  # the same principal moments with products of inertia
        ("links", 4, "inertia"),
        [0.2, 0.2, 0.1, 0.1, 0, 0],
        "links[4].inertia",
        "the triangle inequality",
    ),
    ("empty reason", ("links", 2, "unphysical_inertia"), " ", "links[2].unphysical_inertia", ""),
    ("reason number", ("links", 0, "unphysical_inertia"), 1, "links[0].unphysical_inertia", ""),
    ("inertia 3 entries", ("links", 1, "inertia"), [1, 1, 1], "links[1].inertia", "a list of 6"),
    ("com 2 entries", ("links", 1, "com"), [0, 0], "links[1].com", "a list of 3"),
    ("empty links", ("links",), [], "links", "a list of 1 to"),
    ("links mapping", ("links",), {"a": 1}, "links", "a list of 1 to"),
    ("link not mapping", ("links", 3), [1, 2], "links[3]", "a mapping"),
    ("bad joint", ("links", 0, "joint"), "spherical", "links[0].joint", "'revolute' or"),
    ("convention dh", ("convention",), "dh", "convention", "'standard' or 'modified'"),
    ("gravity 2 entries", ("gravity",), [0, -9.81], "gravity", "a list of 3 numbers"),
    ("gravity scalar", ("gravity",), -9.81, "gravity", "a list of 3 numbers"),
    ("gravity entry", ("gravity", 2), "g", "gravity[2]", "a number"),
    ("description list", ("description",), ["x"], "description", "a string"),
    ("source number", ("source",), 1994, "source", "a string"),
    ("base not mapping", ("base",), [0, 0, 0], "base", "a mapping"),
    ("tool unknown key", ("tool",), {"xyz": [0, 0, 0.1], "quat": [1]}, "tool.quat", "known key"),
    ("tool xyz short", ("tool",), {"xyz": [0, 0]}, "tool.xyz", "a list of 3"),
    ("tool xyz deg", ("tool",), {"xyz": ["1deg", 0, 0]}, "tool.xyz[0]", "without 'deg'"),
    ("base rpy bad", ("base",), {"rpy": [0, 0, "pi^2"]}, "base.rpy[2]", "an angle"),
]


@pytest.mark.parametrize(
    ("keys", "value", "field", "expected"),
    [pytest.param(*case[1:], id=case[0]) for case in _BAD_FIELDS],
)
def test_bad_field(
    tmp_path: Path, keys: tuple[Any, ...], value: Any, field: str, expected: str
) -> None:
    data = _puma_data()
    parent = _navigate(data, keys[:-1])
    if value is _DELETE:
        del parent[keys[-1]]
    else:
        parent[keys[-1]] = value
    _expect_error(_write(tmp_path, data), field, expected)


def test_unphysical_inertia_is_accepted_with_a_reason(tmp_path: Path) -> None:
    """The published PUMA link 3 breaks the triangle inequality: refused without the link's
    stated reason, loaded with it, and the reason changes no number of the model."""
    data = _puma_data()
    reason = data["links"][2].pop("unphysical_inertia")
    _expect_error(_write(tmp_path, data), "links[2].inertia", "triangle inequality")
    data["links"][2]["unphysical_inertia"] = reason
    robot = load_robot(_write(tmp_path, data))
    assert robot.links[2].inertia == load_robot(PUMA).links[2].inertia


def test_too_many_links(tmp_path: Path) -> None:
    data = _puma_data()
    data["links"] = [data["links"][0]] * (MAX_LINKS + 1)
    _expect_error(_write(tmp_path, data), "links", f"a list of 1 to {MAX_LINKS} links")
    data["links"] = [data["links"][0]] * MAX_LINKS
    assert load_robot(_write(tmp_path, data)).n == MAX_LINKS


def test_error_reports_the_value_that_was_found(tmp_path: Path) -> None:
    data = _puma_data()
    data["convention"] = "dh"
    error = _expect_error(_write(tmp_path, data), "convention", "'standard' or 'modified'")
    assert error.got == "dh"
    assert str(error).endswith("got 'dh'")


def test_long_values_are_shortened_in_the_message(tmp_path: Path) -> None:
    data = _puma_data()
    data["name"] = "x-" * 500
    error = _expect_error(_write(tmp_path, data), "name", "a C identifier")
    assert len(str(error)) < len(str(tmp_path)) + 200


def test_a_list_of_names_is_given_in_full(tmp_path: Path) -> None:
    """A message names what it is about in full (it used to cut a URDF's child joints at 60
    characters); other long values stay shortened."""
    names = ["panda_hand_tcp_joint", "panda_finger_joint1", "panda_finger_joint2"]
    error = RobotFileError("panda.urdf", "<link panda_hand>", "one child joint", names)
    assert str(error).endswith(f"got {names!r}")


def test_an_inertia_psd_to_rounding_is_accepted_as_written(tmp_path: Path) -> None:
    """Exported files carry eigenvalues such as -1e-33 beside 0.35: accepted, kept exactly
    with --no-snap, taken as 0 (a moment below m (1 um)^2) and reported otherwise; -1e-9
    relative is a body that cannot exist."""
    data = _puma_data()
    data["links"][3]["inertia"] = [0.35, 0.35, -1e-33, 0, 0, 0]
    robot = load_robot(_write(tmp_path, data), snap=False)
    assert robot.links[3].inertia[2] == sp.Rational(-1, 10**33)
    robot = load_robot(_write(tmp_path, data))
    assert robot.links[3].inertia[2] == 0
    assert robot.snapped is not None
    assert [s.field for s in robot.snapped.snaps] == ["links[3].inertia[2]"]
    data["links"][3]["inertia"] = [0.35, 0.35, 0, 1e-17, 0, 0]
    load_robot(_write(tmp_path, data))
    data["links"][3]["inertia"] = [0.35, 0.35, -0.35e-9, 0, 0, 0]
    _expect_error(_write(tmp_path, data), "links[3].inertia", "positive semi-definite")


def test_a_point_mass_exported_with_rounding_is_a_point_mass(tmp_path: Path) -> None:
    """A point mass written as ixx = -5.4e-20, iyy = 4.1e-18, iyz = -2.7e-20 (iCub's URDF):
    no body has it (an eigenvalue below 0 beside the largest), but every entry is below
    m (1 um)^2, so each is taken as 0 and reported, not refused."""
    data = _puma_data()
    data["links"][3]["inertia"] = [-5.42101e-20, 4.07592e-18, 0, 0, 0, -2.71051e-20]
    _expect_error(_write(tmp_path, data), "links[3].inertia", "positive semi-definite", snap=False)
    robot = load_robot(_write(tmp_path, data))
    assert robot.links[3].inertia == (0,) * 6
    assert robot.snapped is not None
    assert {s.field for s in robot.snapped.snaps} == {
        "links[3].inertia[0]",
        "links[3].inertia[1]",
        "links[3].inertia[5]",
    }


def test_optional_fields_may_be_given(tmp_path: Path) -> None:
    data = _puma_data()
    data["links"][0]["viscous"] = "1/2"
    data["links"][0]["coulomb"] = 0.25
    robot = load_robot(_write(tmp_path, data))
    assert robot.links[0].viscous == sp.Rational(1, 2)
    assert robot.links[0].coulomb == sp.Rational(1, 4)
    assert robot.links[1].viscous == 0 and robot.links[1].coulomb == 0


def test_prismatic_limits_are_lengths(tmp_path: Path) -> None:
    data = yaml.safe_load(STANFORD.read_text(encoding="utf-8"))
    data["links"][2]["limits"] = ["10deg", 1]
    _expect_error(_write(tmp_path, data), "links[2].limits[0]", "without 'deg'")


def test_a_continuous_joint_turns_over_one_turn(tmp_path: Path) -> None:
    """`continuous: true` on a revolute joint: no limits in the file, [-pi, pi] in the model;
    a prismatic joint cannot be continuous."""
    data = yaml.safe_load(STANFORD.read_text(encoding="utf-8"))
    del data["links"][0]["limits"]
    data["links"][0]["continuous"] = True
    robot = load_robot(_write(tmp_path, data))
    assert robot.links[0].continuous and robot.links[0].limits == (-pi, pi)
    assert not robot.links[1].continuous
    del data["links"][2]["limits"]
    data["links"][2]["continuous"] = True
    _expect_error(_write(tmp_path, data), "links[2].continuous", "only for a revolute joint")


# ---------------------------------------------------------------- base / tool placements


def test_base_and_tool_with_xyz_and_rpy_are_accepted(tmp_path: Path) -> None:
    data = _puma_data()
    data["base"] = {"xyz": [0, 0, 0.5], "rpy": [0, 0, "pi/2"]}
    data["tool"] = {"xyz": [0, 0, "0.1/2"], "rpy": ["90deg", 0, 0]}
    robot = load_robot(_write(tmp_path, data))
    assert robot.base.xyz == (0, 0, sp.Rational(1, 2))
    assert robot.base.rpy == (0, 0, pi / 2)
    assert robot.tool.xyz == (0, 0, sp.Rational(1, 20))
    assert robot.tool.rpy == (pi / 2, 0, 0)
    assert not robot.base.is_identity and not robot.tool.is_identity


def test_placement_with_only_one_part_defaults_the_other(tmp_path: Path) -> None:
    data = _puma_data()
    data["base"] = {"rpy": [0, 0, "pi"]}
    data["tool"] = {"xyz": [0, 0, 0.1]}
    robot = load_robot(_write(tmp_path, data))
    assert robot.base.xyz == (0, 0, 0)
    assert robot.base.rpy == (0, 0, pi)
    assert robot.tool.rpy == (0, 0, 0)
    assert robot.tool.xyz == (0, 0, sp.Rational(1, 10))


def test_empty_placement_is_identity(tmp_path: Path) -> None:
    data = _puma_data()
    data["tool"] = {}
    data["base"] = None
    robot = load_robot(_write(tmp_path, data))
    assert robot.tool.is_identity and robot.base.is_identity


# ---------------------------------------------------------------- bad files (raw text/bytes)


def test_invalid_yaml_syntax_names_the_line(tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text("name: x\nconvention: standard\n  bad: indent\n", encoding="utf-8")
    error = _expect_error(path, "line 3", "valid YAML")
    assert "mapping values are not allowed" in str(error)


def test_unclosed_flow_sequence_names_a_line(tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text("name: x\nlinks: [1, 2\ngravity: 3\n", encoding="utf-8")
    _expect_error(path, "line 3", "valid YAML")


def test_duplicate_key_is_rejected(tmp_path: Path) -> None:
    text = PUMA.read_text(encoding="utf-8")
    line = text.splitlines().index("convention: standard") + 1
    text = text.replace("convention: standard\n", "convention: standard\nname: other\n")
    path = tmp_path / "robot.yaml"
    path.write_text(text, encoding="utf-8")
    error = _expect_error(path, f"line {line + 1}", "valid YAML")
    assert "duplicate key 'name'" in str(error)


def test_duplicate_key_inside_a_link_is_rejected(tmp_path: Path) -> None:
    text = PUMA.read_text(encoding="utf-8")
    duplicate_line = text.splitlines().index("    a: 0.4318") + 2
    text = text.replace("    a: 0.4318\n", "    a: 0.4318\n    a: 0.5\n", 1)
    path = tmp_path / "robot.yaml"
    path.write_text(text, encoding="utf-8")
    error = _expect_error(path, f"line {duplicate_line}", "valid YAML")
    assert "duplicate key 'a'" in str(error)


@pytest.mark.parametrize(
    "template",
    [
        'name: !!python/object/apply:os.system ["touch {marker}"]\n',
        '!!python/object/apply:os.system ["touch {marker}"]\n',
        "name: !!python/object/apply:subprocess.call [[touch, {marker}]]\n",
        "name: !!python/name:os.system\n",
        "name: !!python/object/new:os.system [touch {marker}]\n",
    ],
)
def test_python_tags_are_rejected_without_running_anything(tmp_path: Path, template: str) -> None:
    marker = tmp_path / "executed"
    path = tmp_path / "robot.yaml"
    path.write_text(template.format(marker=marker), encoding="utf-8")
    error = _expect_error(path, "line 1", "valid YAML")
    assert "constructor" in str(error)
    assert not marker.exists()


def test_python_tag_echo_hi_is_not_executed(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    text = PUMA.read_text(encoding="utf-8").replace(
        "name: puma560", 'name: !!python/object/apply:os.system ["echo hi"]'
    )
    path = tmp_path / "robot.yaml"
    path.write_text(text, encoding="utf-8")
    line = 1 + text.splitlines().index('name: !!python/object/apply:os.system ["echo hi"]')
    _expect_error(path, f"line {line}", "valid YAML")
    captured = capfd.readouterr()
    assert "hi" not in captured.out


def test_non_utf8_file(tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_bytes(PUMA.read_bytes().replace(b"Unimation", b"Unimation \xe9\xff"))
    _expect_error(path, "(file)", "UTF-8 text")


def test_file_bigger_than_one_mib(tmp_path: Path) -> None:
    raw = PUMA.read_bytes()
    path = tmp_path / "robot.yaml"
    path.write_bytes(raw + b"#" * (MAX_FILE_BYTES + 1 - len(raw)))
    assert path.stat().st_size == MAX_FILE_BYTES + 1 == (1 << 20) + 1
    error = _expect_error(path, "(file)", f"at most {MAX_FILE_BYTES} bytes")
    assert error.got == MAX_FILE_BYTES + 1


def test_file_of_exactly_one_mib_is_accepted(tmp_path: Path) -> None:
    raw = PUMA.read_bytes()
    path = tmp_path / "robot.yaml"
    path.write_bytes(raw + b"#" * (MAX_FILE_BYTES - len(raw)))
    assert path.stat().st_size == MAX_FILE_BYTES
    assert load_robot(path).name == "puma560"


@pytest.mark.parametrize(
    ("text", "got"),
    [("- name: puma560\n- convention: standard\n", "a list"), ("", "nothing"), ("42\n", "a int")],
)
def test_top_level_must_be_a_mapping(tmp_path: Path, text: str, got: str) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(text, encoding="utf-8")
    error = _expect_error(path, "(top level)", "a mapping")
    assert error.got == got


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "does-not-exist.yaml"
    error = _expect_error(path, "(file)", "a readable file")
    assert "No such file" in str(error)


def test_directory_instead_of_file(tmp_path: Path) -> None:
    _expect_error(tmp_path, "(file)", "a readable file")


def test_control_character_is_rejected(tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text("name: x\x01\n", encoding="utf-8")
    with pytest.raises(RobotFileError) as info:
        load_robot(path)
    assert info.value.expected == "valid YAML"
    assert str(path) in str(info.value)


# ---------------------------------------------------------------- regressions (bugs fixed)


@pytest.mark.parametrize("key", ["[1]", "{a: 1}"])
def test_unhashable_key_is_a_robot_file_error(tmp_path: Path, key: str) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(PUMA.read_text(encoding="utf-8") + f"{key}: 2\n", encoding="utf-8")
    with pytest.raises(RobotFileError):
        load_robot(path)


@pytest.mark.parametrize(
    "text", ["[" * 5000 + "]" * 5000, "x: " + "{a: " * 3000 + "1" + "}" * 3000]
)
def test_deeply_nested_yaml_is_a_robot_file_error(tmp_path: Path, text: str) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(text + "\n", encoding="utf-8")
    with pytest.raises(RobotFileError):
        load_robot(path)


def test_name_with_trailing_newline_is_rejected(tmp_path: Path) -> None:
    data = _puma_data()
    data["name"] = "puma560\n"
    _expect_error(_write(tmp_path, data), "name", "a C identifier")


def test_named_frames_are_read_exactly(tmp_path: Path) -> None:
    data = _puma_data()
    data["frames"] = {
        "flange": {"link": 6, "xyz": [0, 0, "0.1/2"]},
        "camera": {"link": 3, "xyz": [0.1, 0, 0], "rpy": ["90deg", 0, 0]},
    }
    robot = load_robot(_write(tmp_path, data))
    assert [(f.name, f.link) for f in robot.frames] == [("flange", 6), ("camera", 3)]
    assert robot.frames[0].placement.xyz == (0, 0, sp.Rational(1, 20))
    assert robot.frames[1].placement.rpy == (pi / 2, 0, 0)


@pytest.mark.parametrize(
    ("frames", "field", "expected"),
    [
        ({"flange": {"link": 7}}, "frames.flange.link", "1 to 6"),
        ({"flange": {"link": 0}}, "frames.flange.link", "does not move"),
        ({"flange": {"link": True}}, "frames.flange.link", "the number of the link"),
        ({"flange": {"xyz": [0, 0, 1]}}, "frames.flange.link", "this required field"),
        ({"flange": {"link": 2, "z": 1}}, "frames.flange.z", "a known key"),
        ({"my-tcp": {"link": 2}}, "frames.'my-tcp'", "letters, digits or _"),
        ({"flange": {"link": 2, "xyz": [0, 1]}}, "frames.flange.xyz", "a list of 3 numbers"),
        (["flange"], "frames", "a mapping of frame names"),
    ],
)
def test_bad_frames(tmp_path: Path, frames: object, field: str, expected: str) -> None:
    data = _puma_data()
    data["frames"] = frames
    _expect_error(_write(tmp_path, data), field, expected)


def test_frames_are_selected_by_name(tmp_path: Path) -> None:
    from derive.model import load_robot_file

    data = _puma_data()
    data["frames"] = {"a": {"link": 1}, "b": {"link": 2}}
    path = _write(tmp_path, data)
    assert [f.name for f in load_robot_file(path, frames=["b"]).frames] == ["b"]
    assert load_robot_file(path, frames=[]).frames == ()
    with pytest.raises(RobotFileError, match="a frame of the robot file") as error:
        load_robot_file(path, frames=["c"])
    assert error.value.field == "--frames" and "it has: a, b" in str(error.value)


def test_a_frame_named_like_a_generated_function_is_refused(tmp_path: Path) -> None:
    from derive import pipeline

    data = _puma_data()
    data["frames"] = {"pose": {"link": 6}}
    robot = load_robot(_write(tmp_path, data))
    with pytest.raises(ValueError, match=r"frames\.pose: .*fk_pose is one\); rename the frame"):
        pipeline.generate(robot, ["fk"], targets=["numpy"])
