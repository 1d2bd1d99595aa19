"""Instructions per call of the float C on the Cortex-M4F, counted under QEMU with -icount
(one virtual nanosecond per instruction): SysTick, on the 25 MHz processor clock of the
mps2-an386, ticks every 40 instructions, which a calibration loop of known length measures.
Deterministic, like callgrind on the host; a proxy for cycles (most M4F instructions take
one, loads two, divisions and square roots 14)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from bench.cortex_m4 import (
    CHECK_SAMPLES,
    CHECK_SEED,
    CHECKED,
    c_array,
    call,
    check_inputs,
    run_program,
)
from bench.manifest import load_module

ICOUNT = ("-icount", "shift=0")
CALIBRATION = 100_000  # iterations of a two-instruction loop
CALLS = (100, 300)  # loop lengths per function: their difference excludes the set-up


def timing_program(robot: str, manifest: dict[str, Any], inputs: dict[str, Any]) -> str:
    """C source that prints the SysTick ticks of a calibration loop and, per CHECKED
    function, of CALLS[0] and CALLS[1] calls cycling over the input rows."""
    count = len(inputs["q"])
    lines = [
        "/* written by bench/cortex_m4_timing.py: SysTick ticks of the generated functions */",
        "#include <stdio.h>",
        f'#include "{robot}.h"',
        "#define SYST_CSR (*(volatile unsigned long *)0xE000E010UL)",
        "#define SYST_RVR (*(volatile unsigned long *)0xE000E014UL)",
        "#define SYST_CVR (*(volatile unsigned long *)0xE000E018UL)",
        "/* SysTick counts down, 24 bits */",
        "static unsigned long since(unsigned long start)",
        "{",
        "    return (start - SYST_CVR) & 0xFFFFFFUL;",
        "}",
        *(c_array(name.upper(), values) for name, values in inputs.items()),
        "int main(void)",
        "{",
        "    SYST_RVR = 0xFFFFFFUL;",
        "    SYST_CVR = 0UL;",
        "    SYST_CSR = 5UL; /* processor clock, enabled, no interrupt */",
        f"    unsigned long iterations = {CALIBRATION}UL;",
        "    unsigned long start = SYST_CVR;",
        '    __asm volatile("1:\\n\\tsubs %0, %0, #1\\n\\tbne 1b" : "+r"(iterations) : : "cc");',
        f'    printf("calibration {2 * CALIBRATION} %lu\\n", since(start));',
    ]
    for function in CHECKED:
        outputs, statement = call(robot, function, manifest[function], f"k % {count}")
        lines += [f"    static float {name}[{size}];" for name, size in outputs]
        for calls in CALLS:
            lines += [
                "    start = SYST_CVR;",
                f"    for (int k = 0; k < {calls}; ++k) {{",
                f"        {statement}",
                "    }",
                f'    printf("{function} {calls} %lu\\n", since(start));',
            ]
    lines += ['    printf("done\\n");', "    return 0;", "}", ""]
    return "\n".join(lines)


def instructions_per_call(
    generated: Path, robot: str, manifest: dict[str, Any], poly_sincos: bool = False
) -> dict[str, float]:
    """CHECKED function -> instructions per call on the M4F (QEMU -icount), the loop's own
    few instructions included (as in callgrind's figures on the host)."""
    module = load_module(generated / "python" / f"{robot}_numpy.py")
    program = timing_program(robot, manifest, check_inputs(module, CHECK_SAMPLES, CHECK_SEED))
    stdout = run_program(program, generated, robot, poly_sincos, ICOUNT)
    ticks: dict[str, dict[int, int]] = {}
    per_tick = 0.0
    for line in stdout.splitlines():
        parts = line.split()
        if parts[0] == "calibration":
            per_tick = int(parts[1]) / int(parts[2])
        elif len(parts) == 3:
            ticks.setdefault(parts[0], {})[int(parts[1])] = int(parts[2])
    short, long = CALLS
    return {name: (t[long] - t[short]) * per_tick / (long - short) for name, t in ticks.items()}


def results(generated: Path, robot: str, manifest: dict[str, Any]) -> dict[str, Any]:
    """bench.json's cortex_m4 "instructions" entry: per CHECKED function, with libm's sinf
    and cosf and with examples/c/poly_sincos.c on the SINCOS hook."""
    return {
        "libm": instructions_per_call(generated, robot, manifest),
        "poly_sincos": instructions_per_call(generated, robot, manifest, poly_sincos=True),
    }
