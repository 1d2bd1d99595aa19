"""The generator's snapping rule, written apart from derive/model/snapping.py: a number
within the manifest's tolerance of an exact value is taken as it (an angle near a multiple
of 15 degrees, a tiny length or axis component, a product of inertia tiny beside the
moments, a point mass's rounding), so that the reference is the model that was generated;
the harness also measures how far that model is from the file's numbers as written and
compares the manifest's record."""

from __future__ import annotations

import math
from dataclasses import dataclass

STEP = math.pi / 12  # 15 degrees


@dataclass(frozen=True)
class Rounding:
    """The tolerances of the manifest's `snapped.tolerances` (all 0: numbers as written)."""

    angle: float = 0.0
    length: float = 0.0
    inertia_product: float = 0.0
    gyration: float = 0.0  # m: a moment or product below mass * gyration^2 is a point mass's

    @staticmethod
    def from_manifest(entry: dict[str, object]) -> Rounding:
        snapped = entry.get("snapped")
        if not isinstance(snapped, dict):
            return Rounding()
        t = snapped["tolerances"]
        return Rounding(
            float(t["angle_rad"]),
            float(t["length_m"]),
            float(t["inertia_product"]),
            float(t.get("gyration_m", 0.0)),
        )

    def inertia_of(self, values: list[float], mass: float) -> list[float]:
        """[xx, yy, zz, xy, xz, yz] with a point mass's rounding taken as 0: moments and
        products below mass * gyration^2, then products tiny beside the largest moment."""
        point = mass * self.gyration**2
        moments = [0.0 if abs(v) < point else v for v in values[:3]]
        largest = max(abs(v) for v in moments)
        products = [0.0 if abs(v) < point else self.product_of(v, largest) for v in values[3:]]
        return moments + products

    def angle_of(self, value: float) -> float:
        k = round(value / STEP)
        return k * STEP if abs(value - k * STEP) < self.angle else value

    def length_of(self, value: float) -> float:
        return 0.0 if abs(value) < self.length else value

    def direction_of(self, value: float) -> float:
        """A unit axis' component: 0 when it tilts the axis by less than the angle tolerance."""
        return 0.0 if abs(value) < self.angle else value

    def product_of(self, value: float, largest_moment: float) -> float:
        return 0.0 if abs(value) < self.inertia_product * largest_moment else value
