"""examples/c/ilqr/puma560_ilqr.c on the Cortex-M4F under QEMU (float, -O2, mps2-an386):
its result lines and the instructions per iLQR iteration, counted with QEMU -icount through
SysTick as bench/cortex_m4_timing.py counts the generated functions."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from bench import cortex_m4 as m4
from bench import cortex_m4_timing as timing

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "c" / "ilqr" / "puma560_ilqr.c"


@dataclass(frozen=True)
class IlqrRun:
    """What the example printed on the M4F, and its cost in instructions."""

    printed: str
    iterations: int
    instructions_per_iteration: float

    @property
    def reached(self) -> bool:
        return "target reached within the torque limits" in self.printed


def run(generated: Path) -> IlqrRun:
    """Build the example with ILQR_SYSTICK for the M4F, run it and read its figures."""
    source = "#define ILQR_SYSTICK 1\n" + EXAMPLE.read_text(encoding="utf-8")
    printed = m4.run_program(source, generated, "puma560", qemu_options=timing.ICOUNT)
    calibration = re.search(r"^calibration (\d+) (\d+)$", printed, re.M)
    iterations = re.search(r"^iterations (\d+)$", printed, re.M)
    ticks = re.search(r"^iteration ticks (\d+)$", printed, re.M)
    if calibration is None or iterations is None or ticks is None:
        raise RuntimeError(f"the M4F iLQR run printed no figures:\n{printed[-2000:]}")
    per_tick = int(calibration.group(1)) / int(calibration.group(2))
    count = int(iterations.group(1))
    return IlqrRun(printed, count, int(ticks.group(1)) * per_tick / max(count, 1))
