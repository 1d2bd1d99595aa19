"""Errors that the CLI reports as one line and exit status 2."""

from __future__ import annotations


class RobotFileError(Exception):
    """A robot file is invalid: names the file, the field path and what was expected."""

    def __init__(self, path: str, field: str, expected: str, got: object = None) -> None:
        self.path = path
        self.field = field
        self.expected = expected
        self.got = got
        detail = f"{path}: {field}: expected {expected}"
        if got is not None:
            detail += f", got {_short_repr(got)}"
        super().__init__(detail)


class ExpressionError(ValueError):
    """An angle or number expression in a robot file does not parse."""


def _short_repr(value: object, limit: int = 60) -> str:
    """The value as found; a long one shortened, except a list of names (joints, links),
    which the message is about and names in full."""
    text = repr(value)
    if isinstance(value, list | tuple) and len(value) <= 100:
        names = all(isinstance(v, str) and v.isprintable() and len(v) <= 100 for v in value)
        return text if names or len(text) <= limit else text[: limit - 3] + "..."
    return text if len(text) <= limit else text[: limit - 3] + "..."
