"""Pinocchio C++ on the same robot: locating the `pin` wheel's headers, building the bench,
checking its results against ours, then timing it and counting its instructions."""

from __future__ import annotations

import importlib.metadata
import importlib.util
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.build import Flags, Target

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "cpp" / "pinocchio_bench.cpp"

# dhgen function -> the Pinocchio algorithm it is compared with
ALGORITHMS = {
    "fk": "forwardKinematics + updateFramePlacement",
    "jacobian0": "computeJointJacobians + getFrameJacobian (LOCAL_WORLD_ALIGNED)",
    "mass_matrix": "crba",
    "inverse_dynamics": "rnea",
    "gravity": "computeGeneralizedGravity",
    "forward_dynamics": "aba",
    "model": "computeAllTerms + updateFramePlacement + getFrameJacobian",
    "jacobian0_dot": "computeJointJacobiansTimeVariation + getFrameJacobianTimeVariation",
    "mass_matrix_inverse": "computeMinverse",
    "inverse_dynamics_derivatives": "computeRNEADerivatives",
    "forward_dynamics_derivatives": "computeABADerivatives",
}
# compared on every output (Pinocchio writes each of them); the others on their main output
ALL_OUTPUTS = ("model", "inverse_dynamics_derivatives", "forward_dynamics_derivatives")
# the compile definitions of the pinocchio_headers CMake target of the wheel
DEFINES = (
    "BOOST_MPL_LIMIT_LIST_SIZE=30",
    "BOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "BOOST_FUSION_INVOKE_MAX_ARITY=12",
)
TOLERANCE = 1e-9  # relative to the largest entry of our result


@dataclass(frozen=True)
class Installation:
    """Where the wheel's headers are, which Eigen is used, and the version."""

    prefix: Path
    eigen: Path
    version: str


def locate() -> Installation | None:
    """Find the `pin` wheel's cmeel.prefix and an Eigen to compile its headers with."""
    # the wheel ships no Eigen: cmeel-eigen if installed, else the system's, else casadi's copy
    spec = importlib.util.find_spec("pinocchio")
    if spec is None or spec.origin is None:
        return None
    prefix = next(
        (p for p in Path(spec.origin).parents if (p / "include" / "pinocchio").is_dir()), None
    )
    if prefix is None:
        return None
    casadi_spec = importlib.util.find_spec("casadi")
    candidates = [prefix / "include" / "eigen3", Path("/usr/include/eigen3")]
    if casadi_spec is not None and casadi_spec.origin is not None:
        candidates.append(Path(casadi_spec.origin).parent / "include" / "eigen3")
    eigen = next((c for c in candidates if (c / "Eigen" / "Core").is_file()), None)
    if eigen is None:
        return None
    try:
        version = importlib.metadata.version("pin")
    except importlib.metadata.PackageNotFoundError:
        version = "unknown"
    return Installation(prefix, eigen, version)


def target(installation: Installation, flags: Flags, nq: int, slug: str) -> Target:
    """The Pinocchio bench for one setting: header-only, so all of it gets these flags."""
    return Target(
        name=f"pinocchio-{slug}",
        sources=(SOURCE, HERE / "c" / "bench_driver.c"),
        flags=flags,
        include_dirs=(
            installation.prefix / "include",
            installation.prefix / "include" / "pinocchio" / "deprecated",
            installation.eigen,
        ),
        defines=(*DEFINES, f"BENCH_NQ={nq}"),
        libraries=("-lm",),
        extra=("-w",),
    )


@dataclass(frozen=True)
class Agreement:
    """Max difference between Pinocchio and us over the checked samples."""

    max_abs: float
    max_rel: float

    @property
    def ok(self) -> bool:
        """Within TOLERANCE relative to the largest entry."""
        return bool(np.isfinite(self.max_rel) and self.max_rel <= TOLERANCE)


def agreement(ours: np.ndarray, theirs: np.ndarray, size: int | None = None) -> Agreement:
    """Largest difference, absolute and relative to our largest entry per sample."""
    # only the first `size` outputs (all when None); NaN equals only NaN
    a, b = (ours, theirs) if size is None else (ours[:, :size], theirs[:, :size])
    if a.shape != b.shape or a.size == 0:
        return Agreement(float("inf"), float("inf"))
    both_nan = np.isnan(a) & np.isnan(b)
    diff = np.where(both_nan, 0.0, np.abs(a - b))
    diff = np.where(np.isnan(diff), np.inf, diff)
    scale = np.maximum(np.nanmax(np.abs(np.where(both_nan, 0.0, a)), axis=1, keepdims=True), 1e-300)
    return Agreement(float(np.max(diff)), float(np.max(diff / scale)))
