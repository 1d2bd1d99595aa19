"""Identify the PUMA 560's base inertial parameters from simulated noisy torques, using the
generated numpy regressor and inverse dynamics (sim/identification.py).

1. Base parameters: the regressor at 400 random states within the joint limits, its numerical
   rank and the identifiable combinations (pivoted QR, K by least squares).
2. Exciting trajectory: the best of 30 random 5-harmonic Fourier series (0.1 Hz base, within
   the limits, |qd| <= 2.5 rad/s) by the condition number of the base regressor.
3. Measurements: 10 periods (100 s) at 100 Hz of inverse_dynamics at the nominal parameters
   (friction included) plus Gaussian noise of NOISE_LEVEL times each joint's RMS torque.
4. Weighted least squares for beta, compared with the true beta = p_ind + K p_dep.

Base parameters whose true value is below ZERO_THRESHOLD (exact zeros of the robot file, e.g.
its friction) get an absolute error instead of a relative one. The estimation error scales
with the noise: the last lines repeat the fit at larger noise levels and give the level at
which every significant parameter's 3-sigma bound is 1%. Fixed seeds: the output is
reproducible. Run from the repository root: .venv/bin/python -m examples.python.identify_puma
"""

from __future__ import annotations

import time

import numpy as np

from generated.python import puma560_numpy as puma
from sim.identification import (
    ZERO_THRESHOLD,
    base_parameters,
    exciting_trajectory,
    identify,
)

NOISE_LEVEL = 1e-4  # torque noise std as a fraction of each joint's RMS torque (0.01%)
SWEEP = (1e-3, 1e-2)  # further noise levels, summarised
SEED = 7


def main() -> None:
    start = time.perf_counter()
    base = base_parameters(puma.regressor, puma.NQ, puma.LOWER, puma.UPPER, seed=SEED)
    print(
        f"base parameters: rank {base.rank} of {base.n_parameters} standard parameters"
        f" (K reconstructs the dependent columns to {base.reconstruction_error:.1e})"
    )
    trajectory = exciting_trajectory(puma.regressor, base, puma.LOWER, puma.UPPER, seed=SEED)
    params = puma.nominal_parameters()
    result = identify(
        puma.regressor,
        puma.inverse_dynamics,
        params,
        base,
        trajectory,
        noise_level=NOISE_LEVEL,
        seed=SEED,
    )
    print(
        f"trajectory: {result.n_samples} samples, condition number {result.condition_number:.1f}"
        f" (column-normalised {result.condition_number_normalised:.1f}),"
        f" peak |tau| / torque limit {np.max(result.peak_torque / puma.TORQUE_LIMIT):.2f}"
    )
    print(
        f"noise level: {100 * NOISE_LEVEL:g}% of each joint's RMS torque, std (N m) "
        + " ".join(f"{s:.2e}" for s in result.noise_std)
    )
    print(f"{'base parameter':<72} {'true':>11} {'estimate':>11} {'error':>10} {'sigma':>9}")
    for name, true, est, err, sig, significant in zip(
        result.names,
        result.true,
        result.estimate,
        result.error,
        result.sigma,
        result.significant,
        strict=True,
    ):
        error = f"{100 * err:9.4f}%" if significant else f"{err:8.1e} a"
        print(f"{name:<72} {true:11.4e} {est:11.4e} {error:>10} {sig:9.2e}")
    n_significant = int(result.significant.sum())
    worst = int(np.argmax(np.where(result.significant, result.error, -1.0)))
    print(
        f"({base.rank - n_significant} base parameters with |true| < {ZERO_THRESHOLD:g}:"
        " absolute error, marked a)"
    )
    print(
        f"worst relative error: {100 * result.worst_relative_error:.4f}% ({result.names[worst]})"
        f" over {n_significant} significant base parameters;"
        f" worst absolute error of the zero ones {result.worst_absolute_error:.1e}"
    )
    relative_sigma = np.max(
        result.sigma[result.significant] / np.abs(result.true)[result.significant]
    )
    print(
        f"3-sigma bound of 1% for every significant parameter at noise level"
        f" <= {NOISE_LEVEL * 0.01 / (3 * relative_sigma):.1e} of the RMS torque"
    )
    for level in SWEEP:
        other = identify(
            puma.regressor,
            puma.inverse_dynamics,
            params,
            base,
            trajectory,
            noise_level=level,
            seed=SEED,
        )
        within = int(np.sum(other.error[other.significant] < 0.01))
        print(
            f"at noise level {100 * level:g}%: worst relative error"
            f" {100 * other.worst_relative_error:.2f}%, {within} of {n_significant} within 1%"
        )
    print(f"time: {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
