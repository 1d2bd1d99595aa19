"""The float C on a Cortex-M4F (bench/cortex_m4.py): it builds with the strict flags for the
hard-float ABI, every function has a flash and a stack figure, and the check program run in
QEMU (mps2-an386) matches the generated numpy functions computed in double on the host."""

from __future__ import annotations

from typing import Any

import pytest

from bench import cortex_m4 as m4
from bench import cortex_m4_timing as timing
from tests.conftest import GENERATED, require


@pytest.mark.parametrize("poly_sincos", [False, True], ids=["libm", "poly_sincos"])
def test_check_program_under_qemu_matches_the_host(
    manifest: dict[str, Any], poly_sincos: bool
) -> None:
    """With libm's sinf and cosf, and with examples/c/poly_sincos.c on the SINCOS hook: the
    same float tolerances."""
    for tool in (m4.GCC, m4.NM, m4.QEMU):
        require(tool)
    functions = manifest["puma560"]["functions"]
    result = m4.run_check(GENERATED, "puma560", functions, poly_sincos=poly_sincos)
    assert len(result.errors) >= len(m4.CHECKED)
    bad = {k: v for k, v in result.errors.items() if v > result.tolerances[k]}
    assert not bad, bad


def test_every_function_has_flash_and_stack_figures(manifest: dict[str, Any]) -> None:
    require(m4.GCC)
    functions = manifest["puma560"]["functions"]
    for optimisation in ("-O2", "-Os"):
        figures = m4.footprint(GENERATED / "c", "puma560", optimisation)
        for name in functions:
            assert figures.flash.get(f"puma560_{name}", 0) > 0
            assert 0 <= figures.stack[f"puma560_{name}"] <= 8192
        assert figures.total_flash >= sum(figures.flash.values())


def test_instructions_per_call_under_qemu_icount(manifest: dict[str, Any]) -> None:
    """Every function of the check program has a count (QEMU -icount through SysTick, the
    calibration loop giving 40 instructions a tick); each computes sines and cosines, and
    poly_sincosf on the hook, one range reduction per pair, takes fewer than newlib's sinf
    and cosf. Deterministic: -icount ties the virtual clock to the instructions executed."""
    for tool in (m4.GCC, m4.QEMU):
        require(tool)
    counts = timing.results(GENERATED, "puma560", manifest["puma560"]["functions"])
    assert set(counts["libm"]) == set(counts["poly_sincos"]) == set(m4.CHECKED)
    for name in m4.CHECKED:
        assert 0 < counts["poly_sincos"][name] < counts["libm"][name], name
