"""Property-based hardening of the robot file loader: random mutations of the PUMA 560 file
(wrong types, missing and extra keys, huge, tiny, NaN and infinite numbers, empty and long
lists, unicode, hostile angle expressions, YAML tags and alias bombs) either load into a Robot
or fail with one RobotFileError line that names the file and the field; nothing else escapes
and nothing is executed. The work is bounded by size (the loader's own limits, texts of at
most 20,000 characters), not by a deadline: a busy machine must not fail these tests."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from derive.errors import RobotFileError
from derive.model.robot import load_robot, parse_robot
from tests.conftest import ROOT

PUMA = ROOT / "robots" / "puma560.yaml"
BASE: dict[str, Any] = yaml.safe_load(PUMA.read_text(encoding="utf-8"))
# the optional keys too: friction, torque limit and a tree's parent, gamma and b
LINK_KEYS = [
    *sorted(BASE["links"][0]),
    *("viscous", "coulomb", "torque_limit", "parent", "gamma", "b"),
]
TOP_KEYS = [*sorted(BASE), "base", "tool"]

HOSTILE_STRINGS = [
    "",
    "x",
    "pi/0",
    "__import__('os').system('echo hi')",
    "().__class__.__bases__[0]",
    "9**9**9",
    "1e999",
    "-1e999",
    "nan",
    "inf",
    "(" * 200 + "1" + ")" * 200,
    "pi" * 500,
    "1" * 5000,
    "90deg" * 3,
    "\u00e9\u4e2d\U0001f600",
    "\x00",
    "1/3deg",
    "2*pi - 0.5",
]
values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**400), max_value=10**400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([1e-320, -1e-320, 1e308, -1e308, 0.0, -0.0]),
    st.sampled_from(HOSTILE_STRINGS),
    st.text(max_size=40),
    st.lists(st.floats(allow_nan=True), max_size=8),
    st.lists(st.integers(min_value=-3, max_value=3), min_size=0, max_size=7),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
)


@st.composite
def mutated(draw: st.DrawFn) -> dict[str, Any]:
    """The PUMA file with one to four random edits."""
    data = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(min_value=1, max_value=4))):
        where = draw(st.sampled_from(["top", "link", "links", "vector", "placement"]))
        if where == "top":
            key = draw(st.sampled_from([*TOP_KEYS, "extra", "\u00fcnicode"]))
            if draw(st.booleans()) and key in data:
                del data[key]
            else:
                data[key] = draw(values)
        elif where == "links":
            count = draw(st.sampled_from([0, 1, 7, 33, 100]))
            data["links"] = [copy.deepcopy(BASE["links"][i % 6]) for i in range(count)]
        elif where == "placement":
            data[draw(st.sampled_from(["base", "tool"]))] = {
                draw(st.sampled_from(["xyz", "rpy", "quat"])): draw(values)
            }
        elif isinstance(data.get("links"), list) and data["links"]:
            links = data["links"]
            link = links[draw(st.integers(min_value=0, max_value=len(links) - 1))]
            if not isinstance(link, dict):
                continue
            key = draw(st.sampled_from([*LINK_KEYS, "colour"]))
            if where == "vector" and isinstance(link.get(key), list) and link[key]:
                vector = link[key]
                vector[draw(st.integers(min_value=0, max_value=len(vector) - 1))] = draw(values)
            elif draw(st.booleans()) and key in link:
                del link[key]
            else:
                link[key] = draw(values)
    return data


def _check(outcome: object, path: str) -> None:
    if isinstance(outcome, RobotFileError):
        message = str(outcome)
        assert "\n" not in message and message.startswith(f"{path}: "), message
        assert outcome.field and "expected" in message, message


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_files_load_or_fail_with_one_clear_line(data: dict[str, Any]) -> None:
    try:
        parse_robot(data, "robots/mutated.yaml")
    except RobotFileError as error:
        _check(error, "robots/mutated.yaml")


# raw YAML texts that the structured mutations cannot produce: tags, anchors, bombs, nesting
_BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n"
    for p, c in zip("abcdefgh", "bcdefghi", strict=True)
)
RAW_TEXTS = st.one_of(
    st.sampled_from(
        [
            _BOMB,
            "name: !!python/object/apply:os.system ['echo hi']\n",
            "!!python/name:os.system\n",
            "name: &n puma\nalias: *n\n",
            "[" * 10000 + "]" * 10000,
            "{" * 10000 + "}" * 10000,
            "- " * 5000 + "1\n",
            "name: puma\n" * 1000,
            "\ufeffname: puma\n",
            "%YAML 1.2\n---\nname: x\n...\n---\nname: y\n",
        ]
    ),
    st.text(max_size=300),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(RAW_TEXTS)
def test_raw_yaml_texts_never_escape_the_loader(tmp_path_factory: Any, text: str) -> None:
    path = Path(tmp_path_factory.mktemp("raw")) / "robot.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        load_robot(path)
    except RobotFileError as error:
        _check(error, str(path))


TREE = yaml.safe_load((ROOT / "tests" / "data" / "robots" / "tree5.yaml").read_text("utf-8"))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(
            st.integers(min_value=0, max_value=4),
            st.sampled_from(["parent", "gamma", "b"]),
            st.one_of(st.integers(min_value=-2, max_value=6), values),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_mutated_trees_load_or_fail_with_one_clear_line(edits: list[Any]) -> None:
    """A tree's parent, gamma and b set to anything: it loads, with each link after its
    parent, or fails in one line naming the field."""
    data = copy.deepcopy(TREE)
    for link, key, value in edits:
        data["links"][link][key] = value
    try:
        robot = parse_robot(data, "robots/tree.yaml")
    except RobotFileError as error:
        _check(error, "robots/tree.yaml")
        return
    assert all(-1 <= p < i for i, p in enumerate(robot.parents))
