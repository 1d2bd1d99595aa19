"""The C99 printer: precision macros for literals and calls."""

from __future__ import annotations

from derive.targets.printer import Printer, python_float


class CPrinter(Printer):
    """C99 with the robot's precision macros: PREFIX_K(1.5) literals, PREFIX_SIN(x) calls."""

    def __init__(self, prefix: str) -> None:
        self.prefix = prefix

    def literal(self, value: float) -> str:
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
