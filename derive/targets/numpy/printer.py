"""The numpy printer: vectorised over leading batch axes."""

from __future__ import annotations

from derive.targets.printer import Printer, python_float


class NumpyPrinter(Printer):
    """numpy, vectorised: inputs have the batch in the leading axes, entries in the last."""

    def literal(self, value: float) -> str:
        return python_float(value)

    def input_ref(self, name: str, index: int) -> str:
        return f"{name}[..., {index}]"

    def call(self, fn: str) -> str:
        return {"atan2": "np.arctan2", "fabs": "np.abs"}.get(fn, f"np.{fn}")

    def select(self, condition: str, a: str, b: str) -> str:
        return f"np.where(({condition}) > 0, {a}, {b})"

    def finite(self, x: str) -> str:
        return f"np.where(np.isfinite({x}), 1.0, 0.0)"
