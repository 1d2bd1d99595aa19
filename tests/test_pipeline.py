"""The library API, derive.pipeline.generate(robot, ...) -> Generated and Generated.write:
what the CLI, the drift test and the benchmark run through."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from derive import pipeline
from derive.functions import FUNCTION_NAMES, FUNCTIONS, GROUPS
from tests.conftest import GENERATED, ROOT

SCARA = ROOT / "robots" / "scara.yaml"
JACO6 = ROOT / "robots" / "jaco6.yaml"  # no closed-form ik (its 60 deg wrist)


@pytest.fixture(scope="module")
def scara_fk() -> pipeline.Generated:
    robot = pipeline.load_robot_file(SCARA)
    return pipeline.generate(robot, functions=["fk", "jacobian0"], source="robots/scara.yaml")


def test_generate_makes_the_files_it_is_asked_for(scara_fk: pipeline.Generated) -> None:
    """Only the two functions and ik_solve, which calls them; no controller steps without
    gravity and inverse_dynamics (they are not rendered, and listed as stale for write to
    remove)."""
    assert sorted(scara_fk.files) == [
        "c/CMakeLists.txt",
        "c/scara.c",
        "c/scara.h",
        "c/scara_ik_solve.c",
        "c/scara_ik_solve.h",
        "python/scara_casadi.py",
        "python/scara_numpy.py",
    ]
    assert set(scara_fk.stale) == {"c/scara_control.c", "c/scara_control.h"}
    entry = scara_fk.manifest["scara"]
    assert sorted(entry["functions"]) == ["fk", "jacobian0"]
    assert entry["only"] == ["fk", "jacobian0"]
    # the same code as the full generation committed in generated/
    committed = json.loads((GENERATED / "manifest.json").read_text())["scara"]["functions"]
    assert entry["functions"]["fk"]["ops"] == committed["fk"]["ops"]


def test_precision_is_the_headers_default_real(scara_fk: pipeline.Generated) -> None:
    robot = pipeline.load_robot_file(SCARA)
    single = pipeline.generate(robot, ["fk"], targets=["c"], precision="float")
    assert sorted(single.files) == ["c/CMakeLists.txt", "c/scara.c", "c/scara.h"]
    assert "#define SCARA_REAL float\n" in single.files["c/scara.h"]
    assert "#define SCARA_REAL double\n" in scara_fk.files["c/scara.h"]


def test_generate_leaves_the_garbage_collector_as_it_found_it() -> None:
    """generate runs the collector rarely and freezes its results while rendering; a caller's
    thresholds and its own frozen objects are as they were afterwards, also when rendering
    fails."""
    import gc

    robot = pipeline.load_robot_file(SCARA)
    thresholds = gc.get_threshold()
    assert gc.get_freeze_count() == 0
    pipeline.generate(robot, ["fk"], targets=["numpy"])
    assert gc.get_threshold() == thresholds and gc.get_freeze_count() == 0
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(pipeline, "render", lambda *args: 1 / 0)
        with pytest.raises(ZeroDivisionError):
            pipeline.generate(robot, ["fk"], targets=["numpy"])
    assert gc.get_threshold() == thresholds and gc.get_freeze_count() == 0
    gc.freeze()  # the caller's own
    try:
        frozen = gc.get_freeze_count()
        pipeline.generate(robot, ["fk"], targets=["numpy"])
        assert gc.get_freeze_count() == frozen
    finally:
        gc.unfreeze()


def test_write_merges_into_a_folder(scara_fk: pipeline.Generated, tmp_path: Path) -> None:
    out = tmp_path / "gen"
    (out / "c").mkdir(parents=True)
    (out / "c" / "scara_control.c").write_text("stale")
    (out / "manifest.json").write_text(json.dumps({"other": {"nq": 1}}))
    scara_fk.write(out)
    manifest = json.loads((out / "manifest.json").read_text())
    assert sorted(manifest) == ["other", "scara"]
    assert not (out / "c" / "scara_control.c").exists()
    assert (out / "c" / "scara.c").read_text() == scara_fk.files["c/scara.c"]


def test_bad_requests_are_value_errors() -> None:
    robot = pipeline.load_robot_file(SCARA)
    with pytest.raises(ValueError, match="unknown function 'fkk'"):
        pipeline.generate(robot, ["fkk"])
    with pytest.raises(ValueError, match="unknown target 'rust'"):
        pipeline.generate(robot, ["fk"], targets=["rust"])
    with pytest.raises(ValueError, match="jaco6 has no function 'ik'"):
        pipeline.generate(pipeline.load_robot_file(JACO6), ["ik"])


def test_registry_lists_each_function_once_with_an_existing_check() -> None:
    """One registry: every function in exactly one group, and the verify module it names
    exists and mentions it (the harness' own coverage row catches a check that never runs)."""
    assert len(set(FUNCTION_NAMES)) == len(FUNCTION_NAMES)
    assert sorted(n for g in GROUPS for n in g.names) == sorted(FUNCTION_NAMES)
    for declared in FUNCTIONS:
        module = ROOT / "verify" / f"{declared.check}.py"
        assert module.exists(), declared
        assert f'"{declared.name}"' in module.read_text(), declared
