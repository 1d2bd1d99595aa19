"""The C99 printer: precision macros for literals and calls."""

from __future__ import annotations

from derive.targets.printer import Printer, python_float

# float's smallest normal number (FLT_MIN): below it a literal with the f suffix is refused
# by gcc and clang once it rounds to zero
FLOAT_MIN = 1.1754943508222875e-38


class CPrinter(Printer):
    """C99 with the robot's precision macros: PREFIX_K(1.5) literals, PREFIX_SIN(x) calls."""

    def __init__(self, prefix: str, real: str) -> None:
        self.prefix = prefix
        self.real = real  # the real type's name, e.g. puma560_real

    def literal(self, value: float) -> str:
        if 0 < abs(value) < FLOAT_MIN:
            # a double constant cast to the real type: in range, so the float build rounds
            # it to a subnormal or to 0 (C99 6.3.1.5) where PREFIX_K's f would not compile
            return f"(({self.real}){python_float(value)})"
        return f"{self.prefix}_K({python_float(value)})"

    def input_ref(self, name: str, index: int) -> str:
        return f"{name}[{index}]"

    def call(self, fn: str) -> str:
        return f"{self.prefix}_{fn.upper()}"

    def select(self, condition: str, a: str, b: str) -> str:
        return f"(({condition}) > {self.prefix}_K(0.0) ? ({a}) : ({b}))"

    def finite(self, x: str) -> str:
        one, zero = f"{self.prefix}_K(1.0)", f"{self.prefix}_K(0.0)"
        return f"({self.prefix}_FABS({x}) <= {self.prefix}_REAL_MAX ? {one} : {zero})"

    def macro(self, name: str) -> str:
        return f"{self.prefix}_{name}"
