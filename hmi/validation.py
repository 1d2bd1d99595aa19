"""Checks of request bodies: every failure is a RequestError with a one-line message (HTTP 400).

JSON is parsed strictly (no NaN or Infinity), numbers must be finite with |x| < 1e6 and not
booleans, vectors and matrices must have the exact length and shape.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

MAX_BODY = 64 * 1024  # bytes
MAX_ABS = 1e6


class RequestError(ValueError):
    """A bad request; str(error) is the one-line message sent back with status 400."""


def _reject_constant(name: str) -> Any:
    """json.loads hook: NaN, Infinity and -Infinity are not JSON numbers."""
    raise RequestError(f"{name} is not allowed")


def parse_body(raw: bytes) -> dict[str, Any]:
    """The request body as a JSON object."""
    if len(raw) > MAX_BODY:
        raise RequestError(f"request body larger than {MAX_BODY} bytes")
    try:
        value = json.loads(raw.decode("utf-8"), parse_constant=_reject_constant)
    except RequestError:
        raise
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as error:
        raise RequestError(f"body is not valid JSON: {_one_line(error)}") from None
    if not isinstance(value, dict):
        raise RequestError("body must be a JSON object")
    return value


def _one_line(error: BaseException) -> str:
    """An exception's message on one line, at most 120 characters."""
    return " ".join(str(error).split())[:120] or type(error).__name__


def number(value: Any, name: str) -> float:
    """A finite JSON number with |x| < 1e6."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise RequestError(f"{name} must be a number, got {type(value).__name__}")
    try:
        x = float(value)
    except OverflowError:
        raise RequestError(f"{name} is too large (|x| must be below {MAX_ABS:g})") from None
    if not math.isfinite(x):
        raise RequestError(f"{name} must be finite")
    if abs(x) >= MAX_ABS:
        raise RequestError(f"{name} is too large (|x| must be below {MAX_ABS:g})")
    return x


def vector(value: Any, length: int, name: str) -> np.ndarray:
    """A list of exactly `length` numbers."""
    if not isinstance(value, list):
        raise RequestError(f"{name} must be a list of {length} numbers")
    if len(value) != length:
        raise RequestError(f"{name} must have {length} entries, got {len(value)}")
    return np.array([number(v, f"{name}[{i}]") for i, v in enumerate(value)])


def matrix(value: Any, rows: int, cols: int, name: str) -> np.ndarray:
    """A list of `rows` lists of `cols` numbers."""
    if not isinstance(value, list) or len(value) != rows:
        raise RequestError(f"{name} must be a {rows}x{cols} list of lists")
    return np.array([vector(row, cols, f"{name}[{i}]") for i, row in enumerate(value)])


def choice(value: Any, options: dict[str, str] | tuple[str, ...], name: str) -> str:
    """One of a fixed set of strings."""
    if not isinstance(value, str) or value not in options:
        raise RequestError(f"{name} must be one of {', '.join(options)}")
    return value


def integer(value: Any, low: int, high: int, name: str) -> int:
    """An integer in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise RequestError(f"{name} must be an integer in [{low}, {high}]")
    return value


def known_keys(body: dict[str, Any], allowed: set[str]) -> None:
    """Reject fields the endpoint does not know (a typo would otherwise be ignored)."""
    unknown = sorted(set(body) - allowed)
    if unknown:
        shown = ", ".join(repr(k)[:30] for k in unknown[:3])
        raise RequestError(f"unknown field(s) {shown}; allowed: {', '.join(sorted(allowed))}")


def rigid_transform(T: np.ndarray, name: str) -> np.ndarray:
    """A 4x4 homogeneous transform: last row 0 0 0 1 and an orthonormal rotation (1e-6)."""
    if not np.allclose(T[3], [0.0, 0.0, 0.0, 1.0], atol=1e-9):
        raise RequestError(f"{name}: last row must be [0, 0, 0, 1]")
    R = T[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise RequestError(f"{name}: rotation part must be orthonormal with determinant +1")
    return T
