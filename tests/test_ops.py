"""Op counts: the manifest counts exactly what the C prints, and the kinematics are no
more expensive than the plain chain product with CSE."""

from __future__ import annotations

import re
from typing import Any

import pytest

from tests.conftest import GENERATED

_FUNCTION = re.compile(r"^(?:void|int) (\w+)\([^\n]*\)\n\{\n(.*?)^\}", re.S | re.M)
_LITERAL = re.compile(r"\b[A-Z0-9_]+_K\([^)]*\)")
_CALL = re.compile(r"\b[A-Z0-9_]+_(SIN|COS|ATAN2|SQRT)\(")
_SINCOS = re.compile(r"^[A-Z0-9_]+_SINCOS\((.*), &\w+, &\w+\);$")


def count_c_text(body: str) -> dict[str, int]:
    """Count the arithmetic in a generated C body from its text, independently of derive.ir:
    right-hand sides of temporaries and outputs, and guard conditions."""
    counts = {"mul": 0, "add": 0, "div": 0, "trig": 0, "sqrt": 0}
    expressions = []
    for line in body.splitlines():
        line = line.strip()
        if "_all_finite(" in line:
            continue  # the argument and result checks compare, they do no arithmetic
        sincos = _SINCOS.match(line)
        if sincos:  # the sine and the cosine of one angle
            counts["trig"] += 2
            expressions.append(sincos.group(1))
        elif line.startswith("if (!("):
            expressions.append(line[len("if (!(") : line.rindex(" >= ")])
        elif line.startswith("return (int)("):
            expressions.append(line[len("return (int)(") : -2])
        elif "=" in line and not line.startswith(("for", "return")) and "[i]" not in line:
            expressions.append(line.split(" = ", 1)[1].rstrip(";"))
    for text in expressions:
        for call in _CALL.findall(text):
            counts["sqrt" if call == "SQRT" else "trig"] += 1
        text = _LITERAL.sub("k", text).replace("(-k)", "k")  # a negative literal is no op
        counts["mul"] += text.count("*")
        counts["div"] += text.count("/")
        counts["add"] += text.count("+") + text.count("-")
    return counts


def _bodies(robot: str) -> dict[str, str]:
    source = (GENERATED / "c" / f"{robot}.c").read_text()
    return {name.removeprefix(f"{robot}_"): body for name, body in _FUNCTION.findall(source)}


def test_manifest_counts_match_the_printed_c(manifest: dict[str, Any]) -> None:
    for robot, entry in manifest.items():
        bodies = _bodies(robot)
        assert set(bodies) == set(entry["functions"])
        for function, info in entry["functions"].items():
            expected = {k: v for k, v in info["ops"].items() if k != "total"}
            assert count_c_text(bodies[function]) == expected, f"{robot}_{function}"
            assert info["ops"]["total"] == sum(expected.values())


def test_op_counts_are_in_the_c_comments(manifest: dict[str, Any]) -> None:
    for robot, entry in manifest.items():
        header = (GENERATED / "c" / f"{robot}.h").read_text()
        for info in entry["functions"].values():
            ops = info["ops"]
            assert (
                f"Cost: {ops['mul']} mul, {ops['add']} add, {ops['div']} div, {ops['trig']} trig, "
                f"{ops['sqrt']} sqrt ({ops['total']} total)"
            ) in header


@pytest.mark.parametrize("function", ["fk", "jacobian0"])
def test_no_more_than_the_plain_chain_product(manifest: dict[str, Any], function: str) -> None:
    for robot, entry in manifest.items():
        info = entry["functions"][function]
        assert info["ops"]["total"] <= info["baseline_plain_chain_ops"]["total"], robot


def test_puma_beats_the_plain_chain_product(manifest: dict[str, Any]) -> None:
    """Parallel-axis merging (q2+q3) must actually pay off on the PUMA 560."""
    for function in ("fk", "jacobian0"):
        info = manifest["puma560"]["functions"][function]
        assert info["ops"]["mul"] < info["baseline_plain_chain_ops"]["mul"]
        assert info["ops"]["trig"] == (
            12 if function == "fk" else 10
        )  # sin+cos once per joint used


def test_performance_op_table_matches_the_manifest(manifest: dict[str, Any]) -> None:
    """docs/performance.md's PUMA 560 op table is copied from the manifest; keep it current."""
    readme = (GENERATED.parent / "docs" / "performance.md").read_text()
    functions = manifest["puma560"]["functions"]
    for name, info in functions.items():
        ops = info["ops"]
        row = (
            f"| {name} | {ops['mul']} | {ops['add']} | {ops['div']} | {ops['trig']} | "
            f"{ops['sqrt']} | {ops['total']} |"
        )
        assert row in readme, f"docs/performance.md op table is stale for {name}: expected {row}"
