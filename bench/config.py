"""Settings of a benchmark run: repetitions, loop lengths and pool sizes, full or --quick."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from bench.build import O2, O3_NATIVE, Flags
from bench.callgrind import Lengths

REPO = Path(__file__).resolve().parent.parent
# a libm-free sine and cosine for the SINCOS hook (docs/firmware.md), measured beside libm's
POLY_SINCOS = REPO / "examples" / "c" / "poly_sincos.c"

# the optimisation settings timed for our C (and Pinocchio); the first is also counted
FLAG_SETS: tuple[tuple[str, Flags], ...] = (("O2", O2), ("O3-native", O3_NATIVE))


@dataclass(frozen=True)
class Settings:
    """How much to measure: pool of random inputs, timed repetitions and their length."""

    pool: int  # random in-limit input samples per function
    reps: int  # timed repetitions per function (the median is reported)
    target_ns: float  # length of one timed repetition
    numpy_reps: int
    numpy_target_s: float
    numpy_batch: int
    callgrind: Lengths
    check_samples: int  # samples on which Pinocchio and CasADi are checked against us


# Short repetitions, many of them: on a shared machine fewer of them are interrupted.
FULL = Settings(
    pool=2048,
    reps=51,
    target_ns=1e6,
    numpy_reps=5,
    numpy_target_s=0.04,
    numpy_batch=1000,
    callgrind=Lengths(short=500, long=1500, pool=250),
    check_samples=8,
)
QUICK = Settings(
    pool=1000,
    reps=7,
    target_ns=0.5e6,
    numpy_reps=3,
    numpy_target_s=0.005,
    numpy_batch=1000,
    callgrind=Lengths(short=100, long=300, pool=50),
    check_samples=3,
)
