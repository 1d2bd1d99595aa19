"""Architecture rules of docs/architecture.md that a refactoring could silently break: the
layering of derive/, verify's independence, standalone generated Python, no import cycles."""

from __future__ import annotations

import ast
import dis
from collections.abc import Iterator
from pathlib import Path

from tests.conftest import ROOT

DERIVE = ROOT / "derive"


def _import_nodes(tree: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    """Every import statement, function-local ones included, except under `if TYPE_CHECKING:`
    (annotations only, never executed)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            node.body = []  # before ast.walk queues its children
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node


def _imports(path: Path) -> set[str]:
    names = set()
    for node in _import_nodes(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif node.module:
            names.add(node.module.split(".")[0])
    return names


def _compiled_imports(path: Path) -> set[str]:
    """The top-level packages of the imports a module's code can execute, function-local
    ones included, read from its bytecode: a generated module is megabytes of expressions,
    which ast.parse would build into objects several times slower."""
    text = path.read_text(encoding="utf-8")
    stack = [compile(text, str(path), "exec", dont_inherit=True)]
    opcode = bytes([dis.opmap["IMPORT_NAME"]])
    names: set[str] = set()
    while stack:
        code = stack.pop()
        stack += [c for c in code.co_consts if hasattr(c, "co_code")]
        if opcode in code.co_code[::2]:  # the opcodes are the even bytes
            names |= {
                str(i.argval).split(".")[0]
                for i in dis.get_instructions(code)
                if i.opname == "IMPORT_NAME"
            }
    return names


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _derive_graph() -> dict[str, set[str]]:
    """derive's modules and the derive modules each imports (`from derive.x import y` is an
    edge to derive.x.y when that is a module, else to derive.x)."""
    modules = {_module_name(p): p for p in DERIVE.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        edges = set()
        for node in _import_nodes(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif node.module and node.level == 0:
                targets = [f"{node.module}.{a.name}" for a in node.names]
                targets = [t if t in modules else node.module for t in targets]
            else:
                continue
            edges |= {t for t in targets if t in modules and t != name}
        graph[name] = edges
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import cycles of a graph, each as the path that closes it (depth-first search)."""
    found: list[list[str]] = []
    state: dict[str, int] = {}  # 1 on the current path, 2 done

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                found.append([*path[path.index(nxt) :], nxt])
            elif nxt not in state:
                visit(nxt, [*path, nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return found


def test_cycle_finder_finds_a_cycle() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c", "a"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_derive_has_no_import_cycles() -> None:
    """No module of derive/ imports, even from inside a function, one that imports it back."""
    graph = _derive_graph()
    assert len(graph) > 30, "the module graph was not found"
    assert "derive.kinematics.chain" in graph["derive.kinematics.functions"]
    assert not cycles(graph), cycles(graph)


def test_verify_never_imports_the_derivation() -> None:
    for path in (ROOT / "verify").glob("*.py"):
        assert not {"derive", "sympy"} & _imports(path), path.name


def test_derive_math_never_prints_text() -> None:
    """The model, the maths and the optimiser return data; only derive/targets renders text."""
    for package in ("model", "kinematics", "inverse", "dynamics", "optimise"):
        for path in (DERIVE / package).rglob("*.py"):
            assert not {"jinja2"} & _imports(path), path
    for name in ("spec", "functions", "pipeline"):
        assert not {"jinja2"} & _imports(DERIVE / f"{name}.py"), name


def test_math_never_imports_the_targets_or_the_cli() -> None:
    """Data flows one way: model -> maths -> optimise -> targets -> output; the CLI on top."""
    graph = _derive_graph()
    lower = ("derive.model", "derive.kinematics", "derive.inverse", "derive.dynamics")
    lower += ("derive.optimise",)
    for module, edges in graph.items():
        if module.startswith(lower):
            upward = {e for e in edges if e.startswith(("derive.targets", "derive.cli"))}
            assert not upward, (module, upward)
        if module.startswith("derive.model"):
            assert all(e.startswith(("derive.model", "derive.errors")) for e in edges), module


def test_generated_python_is_standalone() -> None:
    for path in (ROOT / "generated" / "python").glob("*.py"):
        allowed = {"casadi"} if path.stem.endswith("_casadi") else {"numpy"}
        assert _compiled_imports(path) <= allowed, path.name
