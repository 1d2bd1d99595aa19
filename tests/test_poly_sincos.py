"""examples/c/poly_sincos.c, a libm-free sine and cosine for the SINCOS hook: its error
against libm, and the PUMA's functions built with it against the default build."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import GENERATED, ROOT, SANITIZE, STRICT_C_FLAGS, compilers, require

EXAMPLE = ROOT / "examples" / "c"


def _build_and_run(
    cc: str, sources: list[Path], flags: list[str], binary: Path, optimisation: str = "-O2"
) -> str:
    command = [
        cc,
        *STRICT_C_FLAGS,
        optimisation,
        *flags,
        f"-I{EXAMPLE}",
        f"-I{GENERATED / 'c'}",
        *map(str, sources),
        "-o",
        str(binary),
        "-lm",
    ]
    built = subprocess.run(command, capture_output=True, text=True)
    assert built.returncode == 0, built.stderr
    ran = subprocess.run([str(binary)], capture_output=True, text=True, timeout=120)
    assert ran.returncode == 0, ran.stderr
    return ran.stdout


@pytest.mark.parametrize("cc", compilers())
def test_poly_sincos_is_within_units_in_the_last_place_of_libm(cc: str, tmp_path: Path) -> None:
    """At most 1 ulp of libm in double and 3 ulps of the correctly rounded float (Taylor
    terms below 1e-18, resp. 2e-9, so the error is the rounding of the last few operations),
    on 2e6 angles in |x| <= 100, near multiples of pi/2 and up to 1e5; the special values
    as libm gives them (the sign of a zero kept, NaN for infinities and NaN), under ASan and
    UBSan."""
    require(cc)
    program = ROOT / "tests" / "data" / "poly_sincos_accuracy.c"
    out = _build_and_run(
        cc, [program, EXAMPLE / "poly_sincos.c"], list(SANITIZE), tmp_path / "accuracy"
    )
    lines = out.splitlines()
    worst, worst_float = map(float, lines[0].split()[1:])
    assert worst <= 1.0 and worst_float <= 3.0, lines[0]
    for line in lines[1:]:
        kind, *values = line.split()
        x, s, c = map(float, values)
        if math.isnan(x) or math.isinf(x):
            assert math.isnan(s) and math.isnan(c), line
        elif x == 0.0:
            assert s == 0.0 and math.copysign(1.0, s) == math.copysign(1.0, x) and c == 1.0
        elif kind == "double" or abs(x) <= 2000.0:
            # (double past the fast range: libm's own values)
            tolerance = 2e-16 if kind == "double" else 3e-7
            assert abs(s - math.sin(x)) <= tolerance and abs(c - math.cos(x)) <= tolerance, line
        else:  # float beyond the fast range: sinf, cosf of the float argument
            assert abs(s) <= 1.0 and abs(c) <= 1.0 and abs(s * s + c * c - 1.0) < 1e-6, line


@pytest.mark.parametrize(
    ("real", "routine", "tolerance"),
    # double: the sines and cosines differ by at most 1 ulp (1.9e-15 relative to max(1, |v|)
    # measured over these outputs); float: each build is within about 1e-6 of the exact
    # values at this scale (3e-6 apart measured)
    [("double", "poly_sincos", 1e-13), ("float", "poly_sincosf", 3e-5)],
)
def test_the_puma_through_the_hook_matches_the_default_build(
    real: str, routine: str, tolerance: float, tmp_path: Path
) -> None:
    """model, inverse_dynamics and forward_dynamics at 200 states, built with libm's sine
    and cosine and with -DPUMA560_SINCOS=poly_sincos[f] (that build under ASan and UBSan)."""
    require("gcc")
    program = ROOT / "tests" / "data" / "poly_sincos_hook.c"
    puma = GENERATED / "c" / "puma560.c"
    real_flag = f"-DPUMA560_REAL={real}"
    # -O0: under ISO C (no contraction, no fast math) the values are -O2's, and the 12,000
    # lines of puma560.c build several times faster, the sanitized build most
    default = _build_and_run("gcc", [program, puma], [real_flag], tmp_path / "default", "-O0")
    hooked = _build_and_run(
        "gcc",
        [program, puma, EXAMPLE / "poly_sincos.c"],
        [real_flag, f"-DPUMA560_SINCOS={routine}", *SANITIZE],
        tmp_path / "hooked",
        "-O0",
    )
    a = np.array(default.split(), dtype=float)
    b = np.array(hooked.split(), dtype=float)
    assert a.shape == b.shape == (200 * 113,)
    assert np.all(np.isfinite(a))
    worst = float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(a))))
    assert worst <= tolerance
