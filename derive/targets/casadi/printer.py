"""The CasADi printer: SX expressions of the casadi module."""

from __future__ import annotations

from derive.targets.printer import Printer, python_float


class CasadiPrinter(Printer):
    """CasADi SX expressions: inputs are SX column vectors, calls go to the casadi module."""

    def literal(self, value: float) -> str:
        return python_float(value)

    def input_ref(self, name: str, index: int) -> str:
        return f"{name}[{index}]"

    def call(self, fn: str) -> str:
        return f"ca.{fn}"

    def select(self, condition: str, a: str, b: str) -> str:
        return f"ca.if_else(({condition}) > 0, {a}, {b})"

    def finite(self, x: str) -> str:
        return f"ca.if_else(ca.fabs({x}) <= 1.7976931348623157e308, 1, 0)"
