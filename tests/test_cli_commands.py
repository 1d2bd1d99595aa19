"""`dhgen generate | verify | info | new | view`: the subcommands, on a tiny 2-link arm written
by `dhgen new` (full derivations of the PUMA are left to test_drift and test_cli_errors)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from derive.functions import FUNCTION_NAMES
from derive.model.robot import load_robot
from tests.conftest import ROOT, require

CONTROL = {"c/tiny_control.h", "c/tiny_control.c"}


def dhgen(*args: str | Path, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1", "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "derive", *map(str, args)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


def _files(folder: Path) -> set[str]:
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}


def _one_error_line(result: subprocess.CompletedProcess[str], prefix: str) -> str:
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(prefix)
    return lines[0]


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with robots/tiny.yaml from `dhgen new` (paths in it are relative to it)."""
    folder = tmp_path_factory.mktemp("cli")
    result = dhgen("new", "tiny", cwd=folder)
    assert result.returncode == 0, result.stderr
    return folder


@pytest.fixture(scope="module")
def full(work: Path) -> Path:
    """Every function of the tiny arm, by the old form (no command word)."""
    result = dhgen("robots/tiny.yaml", "--out", "full", "--quiet", cwd=work)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "" and result.stderr == ""
    return work / "full"


def test_help_names_every_command() -> None:
    result = dhgen("--help")
    assert result.returncode == 0
    for command in ("generate", "verify", "info", "new", "view"):
        assert command in result.stdout
    assert "example" in result.stdout or "session" in result.stdout
    for command in ("generate", "verify", "info", "new"):
        sub = dhgen(command, "--help")
        assert sub.returncode == 0, command
        assert "examples:" in sub.stdout, command


def test_no_arguments_shows_help_and_fails() -> None:
    result = dhgen()
    assert result.returncode == 2
    assert "COMMAND" in result.stdout


def test_old_form_writes_every_function(full: Path) -> None:
    manifest = json.loads((full / "manifest.json").read_text(encoding="utf-8"))
    assert set(manifest) == {"tiny"}
    assert "only" not in manifest["tiny"]
    names = set(manifest["tiny"]["functions"])
    assert {"fk", "jacobian0", "mass_matrix", "inverse_dynamics", "regressor"} <= names
    assert names <= set(FUNCTION_NAMES)
    assert _files(full) >= CONTROL


def test_old_and_new_forms_write_the_same(work: Path, full: Path) -> None:
    result = dhgen("generate", "robots/tiny.yaml", "--out", "again", "-q", cwd=work)
    assert result.returncode == 0, result.stderr
    again = work / "again"
    assert _files(again) == _files(full)
    for relative in _files(full):
        assert (again / relative).read_bytes() == (full / relative).read_bytes(), relative


def test_only_writes_just_those_functions(work: Path) -> None:
    result = dhgen(
        "generate", "robots/tiny.yaml", "--only", "fk,jacobian0", "--out", "sub", cwd=work
    )
    assert result.returncode == 0, result.stderr
    out = work / "sub"
    assert _files(out) == {
        "manifest.json",
        "c/CMakeLists.txt",
        "c/tiny.h",
        "c/tiny.c",
        "c/tiny_ik_solve.h",  # ik_solve calls just fk and jacobian0
        "c/tiny_ik_solve.c",
        "python/tiny_casadi.py",
        "python/tiny_numpy.py",
    }
    entry = json.loads((out / "manifest.json").read_text(encoding="utf-8"))["tiny"]
    assert set(entry["functions"]) == {"fk", "jacobian0"}
    assert entry["only"] == ["fk", "jacobian0"]
    assert entry["controller_steps"] == {}
    assert set(entry["solvers"]) == {"ik_solve"}
    header = (out / "c" / "tiny.h").read_text(encoding="utf-8")
    assert "tiny_fk(" in header and "tiny_jacobian0(" in header
    assert "tiny_jacobianN(" not in header and "tiny_fk_pose(" not in header
    numpy_module = (out / "python" / "tiny_numpy.py").read_text(encoding="utf-8")
    assert "def fk(" in numpy_module and "def link_frames(" not in numpy_module
    # the op table printed lists only these
    rows = [line.split()[0] for line in result.stdout.splitlines()[2:] if line.strip()]
    assert rows[:2] == ["fk", "jacobian0"]
    # the subset's CMakeLists builds without the controller file it does not have
    build = work / "sub-build"
    for command in (
        ["cmake", "-S", str(out / "c"), "-B", str(build)],
        ["cmake", "--build", str(build)],
    ):
        built = subprocess.run(command, capture_output=True, text=True)
        assert built.returncode == 0, built.stdout + built.stderr
    assert (build / "libdhgen_tiny.a").exists()


def test_only_over_a_full_generation_drops_the_rest(work: Path, full: Path) -> None:
    """Regenerating a robot with --only replaces its entry and removes its stale controller
    steps, which would call functions that are no longer there."""
    out = work / "over"
    subprocess.run(["cp", "-r", str(full), str(out)], check=True)
    result = dhgen("generate", "robots/tiny.yaml", "--only", "fk", "--out", "over", "-q", cwd=work)
    assert result.returncode == 0, result.stderr
    entry = json.loads((out / "manifest.json").read_text(encoding="utf-8"))["tiny"]
    assert list(entry["functions"]) == ["fk"]
    assert not CONTROL & _files(out)


def test_only_with_the_controller_functions_keeps_the_controller(work: Path) -> None:
    only = "gravity,inverse_dynamics"
    result = dhgen("generate", "robots/tiny.yaml", "--only", only, "--out", "ctl", "-q", cwd=work)
    assert result.returncode == 0, result.stderr
    assert _files(work / "ctl") >= CONTROL
    entry = json.loads((work / "ctl" / "manifest.json").read_text(encoding="utf-8"))["tiny"]
    assert set(entry["functions"]) == {"gravity", "inverse_dynamics"}
    assert set(entry["controller_steps"]) == {
        "pid_reset",
        "pid_step",
        "pid_gravity_step",
        "computed_torque_step",
    }


@pytest.mark.parametrize(
    ("only", "fragment"),
    [
        ("fk,jacobain0", "unknown function 'jacobain0'; valid names: fk, "),
        (",", "no function names"),
        ("ik", "tiny has no function 'ik' (ik, ik_nearest skipped"),
    ],
)
def test_bad_only_is_one_line_and_writes_nothing(work: Path, only: str, fragment: str) -> None:
    result = dhgen("generate", "robots/tiny.yaml", "--only", only, "--out", "bad", cwd=work)
    line = _one_error_line(result, "dhgen: error: --only: ")
    assert fragment in line
    assert not (work / "bad").exists()


def test_precision_float_changes_only_the_default_real(work: Path, tmp_path: Path) -> None:
    gcc = require("gcc")
    for precision in ("double", "float"):
        result = dhgen(
            "generate",
            "robots/tiny.yaml",
            "--only",
            "fk",
            "--precision",
            precision,
            "--out",
            f"p_{precision}",
            "-q",
            cwd=work,
        )
        assert result.returncode == 0, result.stderr
    double, single = work / "p_double", work / "p_float"
    assert _files(double) == _files(single)
    for relative in _files(double) - {"c/tiny.h"}:
        assert (double / relative).read_bytes() == (single / relative).read_bytes(), relative
    old = (double / "c" / "tiny.h").read_text(encoding="utf-8").splitlines()
    new = (single / "c" / "tiny.h").read_text(encoding="utf-8").splitlines()
    changed = [(a, b) for a, b in zip(old, new, strict=True) if a != b]
    assert changed == [("#define TINY_REAL double", "#define TINY_REAL float")]
    program = tmp_path / "size.c"
    program.write_text(
        '#include <stdio.h>\n#include "tiny.h"\n'
        "int main(void) {\n"
        "    tiny_real q[TINY_NQ] = {0.1, 0.2}, T[16];\n"
        "    tiny_fk(q, T);\n"
        '    printf("%d %d\\n", (int)sizeof(tiny_real), TINY_REAL_IS_FLOAT);\n'
        "    return T[15] == 1 ? 0 : 1;\n"
        "}\n"
    )
    for folder, expected in ((single, "4 1"), (double, "8 0")):
        exe = tmp_path / f"size_{expected[0]}"
        subprocess.run(
            [
                gcc,
                "-std=c99",
                "-I",
                str(folder / "c"),
                str(program),
                str(folder / "c" / "tiny.c"),
                "-lm",
                "-o",
                str(exe),
            ],
            check=True,
        )
        run = subprocess.run([str(exe)], capture_output=True, text=True, check=True)
        assert run.stdout.strip() == expected


def test_verbose_shows_progress_and_quiet_nothing(work: Path) -> None:
    args = ("generate", "robots/tiny.yaml", "--only", "fk", "--out", "loud")
    loud = dhgen(*args, "--verbose", cwd=work)
    assert loud.returncode == 0, loud.stderr
    assert "tiny: deriving kinematics" in loud.stderr
    assert "fk [summed]" in loud.stderr and " ops " in loud.stderr
    assert "tiny: kinematics: 1 function in" in loud.stderr  # --only fk derives fk alone
    assert "generated in" in loud.stdout
    quiet = dhgen(*args, "--quiet", cwd=work)
    assert quiet.returncode == 0
    assert quiet.stdout == "" and quiet.stderr == ""
    both = dhgen(*args, "--quiet", "--verbose", cwd=work)
    assert both.returncode == 2 and "not allowed with" in both.stderr


def test_stages_name_every_function_of_the_puma(manifest: dict[str, object]) -> None:
    """Every stage function but the redundant-arm ones (n > 6) is generated for the PUMA, and
    every one for some shipped robot."""
    puma = manifest["puma560"]
    assert isinstance(puma, dict)
    redundant = {"jacobian_dls", "nullspace_projector", "arm_angle"}
    on_request = {"inverse_dynamics_pruned"}  # dhgen generate --prune (tests/test_pruning.py)
    assert sorted(set(FUNCTION_NAMES) - redundant - on_request) == sorted(puma["functions"])
    assert len(set(FUNCTION_NAMES)) == len(FUNCTION_NAMES)
    generated = {f for entry in manifest.values() for f in entry["functions"]}  # type: ignore[attr-defined]
    assert generated == set(FUNCTION_NAMES) - on_request


def test_info_of_a_generated_robot_by_name() -> None:
    result = dhgen("info", "puma560")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "6 joints, standard DH" in out
    assert "joint  type" in out and "alpha (deg)" in out and "torque limit" in out
    dh = [line.split() for line in out.splitlines() if line.startswith("2 ")]
    assert dh[0][:5] == ["2", "revolute", "0.4318", "0", "0"]
    assert "-45 .. 225" in out and "186.4" in out and "17.4" in out
    ops = json.loads((ROOT / "generated" / "manifest.json").read_text())["puma560"]["functions"]
    assert f"{len(ops)} generated functions" in out
    fk = next(line.split() for line in out.splitlines() if line.startswith("fk "))
    expected = ops["fk"]["ops"]
    assert fk[1:7] == [str(expected[k]) for k in ("mul", "add", "div", "trig", "sqrt", "total")]
    assert fk[7] == ops["fk"]["form"]
    assert fk[8] == f"{ops['fk']['stack_bytes']['double']}/{ops['fk']['stack_bytes']['float']}"


def test_info_of_a_robot_file() -> None:
    result = dhgen("info", "tests/data/robots/oddball.yaml")
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "5 joints, standard DH" in out
    assert "prismatic" in out and "q4 + 0.1" in out and "-0.1 .. 0.3  m" in out
    assert "q2 - 30" in out  # theta offset -pi/6 in degrees
    assert "base: xyz [0.1, -0.2, 0.5] m, rpy [10, -20, 30] deg" in out
    assert "not generated in generated/" in out
    assert "note: ik, ik_nearest skipped" in out


def test_info_of_a_file_with_its_generated_functions(work: Path, full: Path) -> None:
    result = dhgen("info", "robots/tiny.yaml", "--generated", "full", cwd=work)
    assert result.returncode == 0, result.stderr
    assert "2 joints" in result.stdout
    assert "mass_matrix" in result.stdout and "stack B (double/float)" in result.stdout


def test_info_of_an_unknown_robot() -> None:
    result = dhgen("info", "no_such_robot")
    line = _one_error_line(result, "dhgen info: error: ")
    assert "puma560" in line  # the robots that are there


def test_new_writes_a_loadable_commented_file(tmp_path: Path) -> None:
    result = dhgen("new", "arm3", "--joints", "3", "--out", tmp_path / "arm3.yaml")
    assert result.returncode == 0, result.stderr
    path = tmp_path / "arm3.yaml"
    robot = load_robot(path)
    assert robot.name == "arm3" and robot.n == 3
    text = path.read_text(encoding="utf-8")
    assert text.count("#") > 30  # explained
    for field in ("convention", "gravity", "limits", "com", "inertia", "motor_inertia"):
        assert f"{field}:" in text


def test_new_refuses_to_overwrite(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text("my own robot\n")
    result = dhgen("new", "mine", "--out", path)
    line = _one_error_line(result, "dhgen new: error: ")
    assert str(path) in line and "exists" in line
    assert path.read_text() == "my own robot\n"


@pytest.mark.parametrize("name", ["2link", "my-arm", "for", "class", "x" * 33])
def test_new_rejects_a_bad_name(tmp_path: Path, name: str) -> None:
    result = dhgen("new", name, "--out", tmp_path / "bad.yaml")
    line = _one_error_line(result, "dhgen new: error: ")
    assert "NAME" in line
    assert not (tmp_path / "bad.yaml").exists()


def test_new_quotes_a_name_yaml_would_misread(tmp_path: Path) -> None:
    result = dhgen("new", "yes", "--out", tmp_path / "yes.yaml")
    assert result.returncode == 0, result.stderr
    assert load_robot(tmp_path / "yes.yaml").name == "yes"


def test_verify_a_generated_subset(work: Path) -> None:
    result = dhgen(
        "generate", "robots/tiny.yaml", "--only", "fk,jacobian0", "--out", "ver", "-q", cwd=work
    )
    assert result.returncode == 0, result.stderr
    check = dhgen("verify", "tiny", "--generated", "ver", "--samples", "20", cwd=work)
    assert check.returncode == 0, check.stdout + check.stderr
    assert "fk" in check.stdout and "jacobian0" in check.stdout
    assert "0 failed" in check.stdout


def test_verify_a_dynamics_subset(work: Path) -> None:
    """Each dynamics check runs when its own functions are there: a firmware subset of the
    dynamics is verified, not refused for want of the others."""
    only = "mass_matrix,gravity,inverse_dynamics,forward_dynamics,kinetic_energy"
    result = dhgen("generate", "robots/tiny.yaml", "--only", only, "--out", "dyn", "-q", cwd=work)
    assert result.returncode == 0, result.stderr
    check = dhgen("verify", "tiny", "--generated", "dyn", "--samples", "20", cwd=work)
    assert check.returncode == 0, check.stdout + check.stderr
    for row in ("A vs CRBA", "G vs RNEA", "tau vs RNEA", "fd(q, qd, RNEA(q,qd,qdd)) = qdd"):
        assert row in check.stdout, row
    assert "K = 1/2 qd^T A qd" in check.stdout
    assert "Adot - 2C" not in check.stdout  # coriolis_matrix is not there
    assert "0 failed" in check.stdout


def test_verify_unknown_robot_and_missing_folder(work: Path, full: Path) -> None:
    unknown = dhgen("verify", "nope", "--generated", "full", cwd=work)
    assert unknown.returncode == 2 and "nope" in unknown.stderr
    missing = dhgen("verify", "--generated", "nothing_here", cwd=work)
    assert _one_error_line(missing, "dhgen verify: error: ")


def test_view_still_dispatches(capsys: pytest.CaptureFixture[str]) -> None:
    from derive.cli.main import main

    assert main(["view", "no_such_robot"]) == 2
    assert "no_such_robot" in capsys.readouterr().err


def test_stack_use_is_measured_when_asked_and_kept_for_the_same_c(work: Path) -> None:
    """--stack-usage states each function's frame in the manifest; a later run without it
    keeps the figures while the C is unchanged, and a run into an empty folder without it
    states none. The C itself is the same either way (it depends on the robot alone)."""

    def generated(folder: str) -> tuple[dict[str, Any], str]:
        entry = json.loads((work / folder / "manifest.json").read_text("utf-8"))["tiny"]
        return entry, (work / folder / "c" / "tiny.c").read_text("utf-8")

    sources = []
    for options in (("--stack-usage",), ()):
        result = dhgen("generate", "robots/tiny.yaml", "--out", "stack", "-q", "--only", "fk",
                       *options, cwd=work)  # fmt: skip
        assert result.returncode == 0, result.stderr
        entry, source = generated("stack")
        sizes = entry["functions"]["fk"]["stack_bytes"]
        assert set(sizes) == {"double", "float"} and all(v >= 0 for v in sizes.values())
        assert entry["stack_measured_with"].startswith("gcc")
        sources.append(source)
    result = dhgen("generate", "robots/tiny.yaml", "--out", "plain", "-q", "--only", "fk", cwd=work)
    assert result.returncode == 0, result.stderr
    entry, source = generated("plain")
    assert "stack_bytes" not in entry["functions"]["fk"] and entry["stack_measured_with"] is None
    assert sources == [source, source]
