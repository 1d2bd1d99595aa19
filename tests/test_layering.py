"""Architecture rules of DESIGN.md that a refactoring could silently break."""

from __future__ import annotations

import ast

from tests.conftest import ROOT


def _imports(path: object) -> set[str]:
    tree = ast.parse(open(path).read())  # noqa: SIM115
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_verify_never_imports_the_derivation() -> None:
    for path in (ROOT / "verify").glob("*.py"):
        assert not {"derive", "sympy"} & _imports(path), path.name


def test_derive_math_modules_never_print_text() -> None:
    """derive's math modules return expressions; only emit/printers produce source text."""
    for name in ("kinematics", "catalogue", "optimize", "ir", "spec"):
        assert not {"jinja2"} & _imports(ROOT / "derive" / f"{name}.py"), name


def test_generated_python_is_standalone() -> None:
    for path in (ROOT / "generated" / "python").glob("*.py"):
        allowed = {"casadi"} if path.stem.endswith("_casadi") else {"numpy"}
        assert _imports(path) <= allowed, path.name
