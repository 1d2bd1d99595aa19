"""URDF import: the chain of a URDF tree from its root link to a tip link (fixed joints merged
into their parent body; the subtrees off the chain lumped into the link they hang from, their
moving joints frozen, a mimic joint following its master) converted to an equivalent
modified-DH robot (Craig), so that every generated function and the verification harness
apply unchanged. The joint variables are the URDF's (same zero, same sign); fk runs from the
root link to the tip.

The conversion runs in 50-digit arithmetic: each DH frame's z is a joint axis, its x the common
normal to the next axis (Craig, Introduction to Robotics, 3.4); the COMs and inertias are moved
from the URDF link frames into the DH frames. Results within 1e-25 of a short decimal or of a
multiple of 15 degrees are written exactly. The file's own numbers within a tolerance of an
exact value (rpy angles near a multiple of 15 degrees, tiny lengths, axis components and
products of inertia; derive/model/snapping.py) are taken as it first and recorded: URDF
writers print pi/2 as 1.57079632679.
"""

from __future__ import annotations

import dataclasses
import hashlib
import keyword
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.parsers import expat

import mpmath
import yaml

from derive.errors import RobotFileError
from derive.model import snapping
from derive.model.robot import (
    C_KEYWORDS,
    MAX_LINKS,
    Robot,
    URDFSelection,
    parse_robot,
    read_bounded,
)

DIGITS = 50
SNAP_RESULT = mpmath.mpf("1e-25")  # relative: a result this close to a short decimal is it
PARALLEL = mpmath.mpf("1e-20")  # |z_k x z_k+1| below this: parallel axes
MOVING = {"revolute", "continuous", "prismatic"}
# revolute limits beyond this (rad, both ways) are "none" (SDF writes +-1e16): a joint that
# turns freely, not one sampled over 1e16 rad, where sin and cos have no digits left
FREE_TURNS = 1e6
DEFAULT_GRAVITY = ("0", "0", "-9.81")

Matrix = Any  # mpmath.matrix (untyped)


@dataclass
class Element:
    """An XML element with the line it starts on (for error messages)."""

    tag: str
    attrs: dict[str, str]
    line: int
    children: list[Element] = field(default_factory=list)

    def all(self, tag: str) -> Iterator[Element]:
        return (child for child in self.children if child.tag == tag)

    def first(self, tag: str) -> Element | None:
        return next(self.all(tag), None)

    @property
    def where(self) -> str:
        name = self.attrs.get("name")
        return f"line {self.line} <{self.tag}" + (f' name="{name}">' if name else ">")


def parse_xml(path: str, raw: bytes) -> Element:
    """The element tree of an XML document; DOCTYPE (and so entity expansion) is refused."""
    parser = expat.ParserCreate()
    stack: list[Element] = []
    roots: list[Element] = []

    def start(tag: str, attrs: dict[str, str]) -> None:
        element = Element(tag, attrs, parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(element)
        stack.append(element)

    def doctype(*_: object) -> None:
        raise RobotFileError(path, f"line {parser.CurrentLineNumber}", "no DOCTYPE", "DOCTYPE")

    parser.StartElementHandler = start
    parser.EndElementHandler = lambda _: stack.pop()
    parser.StartDoctypeDeclHandler = doctype
    try:
        parser.Parse(raw, True)
    except expat.ExpatError as exc:
        raise RobotFileError(path, f"line {exc.lineno}", "well-formed XML", str(exc)) from None
    if not roots or roots[0].tag != "robot":
        raise RobotFileError(
            path, "(top level)", "a <robot> element", roots[0].tag if roots else None
        )
    return roots[0]


@dataclass
class Body:
    """Mass, COM and inertia about the COM, in one frame (the moving link frame)."""

    mass: Any
    com: Matrix  # 3x1
    inertia: Matrix  # 3x3

    @staticmethod
    def empty() -> Body:
        return Body(mpmath.mpf(0), mpmath.zeros(3, 1), mpmath.zeros(3, 3))

    def plus(self, other: Body) -> Body:
        """The union of two bodies (parallel-axis theorem about the common COM)."""
        mass = self.mass + other.mass
        if mass == 0:
            return Body.empty()
        com = (self.com * self.mass + other.com * other.mass) / mass
        inertia = self.inertia + other.inertia
        for body in (self, other):
            r = body.com - com
            inertia += body.mass * ((r.T * r)[0] * mpmath.eye(3) - r * r.T)
        return Body(mass, com, inertia)

    def moved(self, T: Matrix) -> Body:
        """The body expressed in the frame F, given T = F^-1 * (its current frame)."""
        R = _rotation(T)
        return Body(self.mass, R * self.com + _translation(T), R * self.inertia * R.T)


@dataclass
class Joint:
    """A moving joint: placement in the previous moving frame at q = 0, unit axis, limits."""

    element: Element
    kind: str
    placement: Matrix
    axis: Matrix
    limits: tuple[str, str]
    damping: Any
    friction: Any
    effort: Any | None
    body: Body = field(default_factory=Body.empty)
    body_element: Element | None = None
    unphysical: str | None = None  # the reason given to keep an unphysical inertia
    parent: int = -2  # a tree's: the index of the moving joint it hangs from, -1 the root


class _Reader:
    """Field-by-field reading of URDF elements with errors naming element and line."""

    def __init__(self, path: str, snap: snapping.SnapLog | None = None) -> None:
        self.path = path
        self.snap = snap or snapping.SnapLog(False)
        self.notes: list[str] = []  # readings that are not literal, for generate's warnings

    def fail(self, element: Element, what: str, expected: str, got: object = None) -> Any:
        field_name = element.where + (f" {what}" if what else "")
        raise RobotFileError(self.path, field_name, expected, got)

    def _written(self, element: Element, attr: str, i: int) -> str:
        return str(element.attrs.get(attr, "").split()[i]) if attr in element.attrs else "0"

    def angles(self, element: Element, attr: str) -> list[Any]:
        """Three angles (rpy), each a multiple of 15 degrees when within snapping.ANGLE."""
        out = []
        for i, value in enumerate(self.numbers(element, attr, 3, "0 0 0")):
            k = snapping.nearest_step(float(value))
            exact = k * mpmath.pi / 12
            where, written = f"{element.where} {attr}[{i}]", self._written(element, attr, i)
            snapped = self.snap.angle_step(k, float(value - exact), where, written)
            out.append(exact if snapped else value)
        return out

    def zeroed(self, element: Element, attr: str, values: list[Any], limit: Any) -> list[Any]:
        """The values, those below `limit` in magnitude taken as 0."""
        out = []
        for i, value in enumerate(values):
            where, written = f"{element.where} {attr}", self._written(element, attr, i)
            if len(values) > 1:
                where += f"[{i}]"
            zero = self.snap.zero(float(value), float(limit), where, written)
            out.append(mpmath.mpf(0) if zero else value)
        return out

    def numbers(self, element: Element, attr: str, count: int, default: str | None) -> list[Any]:
        text = element.attrs.get(attr, default)
        if text is None:
            self.fail(element, attr, f"{count} numbers", None)
        assert text is not None
        parts = text.split()
        try:
            values = [mpmath.mpf(part) for part in parts]
        except (ValueError, TypeError):
            values = []
        if len(parts) != count or len(values) != count or not all(map(mpmath.isfinite, values)):
            self.fail(element, attr, f"{count} finite numbers", text)
        return values

    def number(self, element: Element, attr: str, default: str | None = None) -> Any:
        return self.numbers(element, attr, 1, default)[0]

    def origin(self, parent: Element) -> Matrix:
        """The <origin xyz rpy> of an element as a 4x4 transform (identity if absent)."""
        origin = parent.first("origin")
        if origin is None:
            return mpmath.eye(4)
        xyz = self.zeroed(origin, "xyz", self.numbers(origin, "xyz", 3, "0 0 0"), snapping.LENGTH)
        rpy = self.angles(origin, "rpy")
        T = mpmath.eye(4)
        T[:3, :3] = _rpy_matrix(*rpy)
        for i in range(3):
            T[i, 3] = xyz[i]
        return T

    def body(self, link: Element) -> Body:
        """The link's <inertial> in the link frame, or an empty body."""
        inertial = link.first("inertial")
        if inertial is None:
            return Body.empty()
        mass_element = inertial.first("mass")
        if mass_element is None:
            self.fail(inertial, "<mass>", "a <mass value=...> element")
        assert mass_element is not None
        mass = self.number(mass_element, "value")
        if mass < 0:
            self.fail(mass_element, "value", "a mass >= 0 (kg)", mass_element.attrs["value"])
        inertia_element = inertial.first("inertia")
        names = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
        if inertia_element is None:
            values = [mpmath.mpf(0)] * 6
        else:
            values = [self.number(inertia_element, name, "0") for name in names]
            point = mass * snapping.GYRATION**2  # below it, a point mass's rounding
            values[:3] = [
                self.zeroed(inertia_element, name, [value], point)[0]
                for name, value in zip(names[:3], values[:3], strict=True)
            ]
            scale = max(max(abs(v) for v in values[:3]) * snapping.INERTIA_PRODUCT, point)
            values[3:] = [
                self.zeroed(inertia_element, name, [value], scale)[0]
                for name, value in zip(names[3:], values[3:], strict=True)
            ]
        xx, yy, zz, xy, xz, yz = values
        about_com = mpmath.matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        frame = self.origin(inertial)
        return Body(mass, mpmath.zeros(3, 1), about_com).moved(frame)

    def unphysical(self, link: Element) -> str | None:
        """The reason of a <dhgen unphysical_inertia="..."/> child (the robot file's opt-out
        of the triangle-inequality check; other URDF readers ignore unknown elements)."""
        marker = link.first("dhgen")
        if marker is None:
            return None
        reason = marker.attrs.get("unphysical_inertia", "")
        if not reason.strip() or set(marker.attrs) != {"unphysical_inertia"}:
            self.fail(marker, "unphysical_inertia", "one non-empty reason attribute", marker.attrs)
        return reason

    def bounds(self, element: Element, required: bool = True) -> tuple[Any, Any] | None:
        """A moving joint's (lower, upper), or None when it turns freely: continuous, or a
        revolute whose <limit> gives no range, lower and upper absent or both 0 (urdfdom's
        defaults, written for wheels and unlimited joints; Pinocchio reads them as [0, 0]),
        or both beyond FREE_TURNS rad (SDF's +-1e16 for none). Limits that are not given fail
        when `required` (a joint of the model), else are None (a joint frozen off it)."""
        kind, limit = element.attrs["type"], element.first("limit")
        if kind == "continuous":
            return None
        given = limit is not None and {"lower", "upper"} <= set(limit.attrs)
        if limit is not None:
            lower = self.number(limit, "lower", "0")
            upper = self.number(limit, "upper", "0")
            if kind == "revolute" and (
                (lower == 0 and upper == 0) or (lower <= -FREE_TURNS and upper >= FREE_TURNS)
            ):
                return None
            if given:
                return lower, upper
        if required:
            self.fail(element, "<limit>", "lower and upper limits for a " + kind, None)
        return None

    def joint(self, element: Element, kind: str, placement: Matrix) -> Joint:
        axis_element = element.first("axis")
        axis = mpmath.matrix(
            self.numbers(axis_element, "xyz", 3, "1 0 0") if axis_element else [1, 0, 0]
        )
        norm = mpmath.norm(axis)
        if norm < mpmath.mpf("1e-9"):
            self.fail(axis_element or element, "<axis xyz>", "a non-zero axis", "0 0 0")
        # a component below snapping.ANGLE of the norm tilts the axis by that angle: 0
        direction = [v / norm for v in axis]
        if axis_element is not None:
            direction = self.zeroed(axis_element, "xyz", direction, snapping.ANGLE)
        axis = mpmath.matrix(direction)
        axis = axis / mpmath.norm(axis)
        limit = element.first("limit")
        bounds = self.bounds(element)
        if bounds is None:
            if kind == "revolute":
                kind = "continuous"
                self.notes.append(
                    f"{element.where}: its <limit> gives no range (lower and upper absent, "
                    f"both 0 or beyond +-{FREE_TURNS:g} rad); modelled as continuous, a joint "
                    "that turns freely"
                )
            limits = ("-pi", "pi")
        else:
            lower, upper = bounds
            if not lower < upper:
                self.fail(
                    limit if limit is not None else element,
                    "lower/upper",
                    "lower < upper",
                    f"{lower} {upper}",
                )
            limits = (_exact_length(lower), _exact_length(upper))
        effort = None
        if limit is not None and "effort" in limit.attrs:
            effort = self.number(limit, "effort")
            effort = effort if effort > 0 else None
        dynamics = element.first("dynamics")
        damping = self.number(dynamics, "damping", "0") if dynamics else mpmath.mpf(0)
        friction = self.number(dynamics, "friction", "0") if dynamics else mpmath.mpf(0)
        for value, name in ((damping, "damping"), (friction, "friction")):
            if value < 0:
                self.fail(dynamics or element, name, "a value >= 0", value)
        return Joint(element, kind, placement, axis, limits, damping, friction, effort)


@dataclass(frozen=True)
class Chain:
    """The moving joints from the root, each with its body, and the last link's placement in
    the last moving frame."""

    name: str
    joints: list[Joint]
    leaf: Matrix
    root: Element
    tip: str = ""  # the link the chain ends at (fk's frame, with the tool placement)
    frozen: tuple[tuple[str, Any], ...] = ()  # the moving joints off the chain and their values
    # named frames: (URDF link, the moving link k = 1..n it is fixed to, its world pose at q = 0)
    frames: tuple[tuple[str, int, Matrix], ...] = ()
    # the chain's joints with a <mimic>: (joint, its master, multiplier, offset)
    mimics: tuple[tuple[str, str, float, float], ...] = ()
    notes: tuple[str, ...] = ()  # how the file was read where it is not literal (_Reader)


def read_chain(
    path: str,
    robot: Element,
    tip: str | None = None,
    freeze: Mapping[str, Any] | None = None,
    frames: Sequence[str] | None = None,
    snap: snapping.SnapLog | None = None,
) -> Chain:
    """The chain of a URDF tree from the root link to `tip` (default: see _default_tip); the
    subtrees off it are lumped into the link they hang from, their moving joints frozen at
    `freeze`'s values (default 0; a mimic joint follows its master). `frames` are the links
    that get functions of their own (default: the fixed leaves of the chain's links)."""
    reader = _Reader(path, snap)
    tree = _Tree(reader, robot)
    if tip is None and not freeze and tree.branches_move():
        return _whole_tree(reader, tree, robot, frames)
    if tip is None:
        tip = tree.default_tip()
    elif tip not in tree.links:
        reader.fail(robot, "--tip", "the name of a <link>", tip)
    on_path = tree.path_to(tip)
    frozen = tree.frozen_values(on_path, freeze or {})
    # a mimic joint of the chain whose master is frozen follows it: frozen too
    frozen |= tree.followers(on_path, frozen)
    joints: list[Joint] = []
    offset = mpmath.eye(4)  # current URDF link in the current moving frame
    current = tree.root
    body = tree.lumped(current, on_path, frozen)
    for element in on_path:
        child = element.first("child")
        assert child is not None
        current = child.attrs["link"]
        placement = offset * reader.origin(element)
        kind = element.attrs["type"]
        if kind == "fixed" or element.attrs.get("name", "") in frozen:
            offset = placement * tree.motion(element, frozen)
            body = body.plus(tree.lumped(current, on_path, frozen).moved(offset))
            if joints:
                joints[-1].body = body
            continue
        joints.append(reader.joint(element, kind, placement))
        joints[-1].body_element = tree.links[current]
        joints[-1].unphysical = reader.unphysical(tree.links[current])
        offset = mpmath.eye(4)
        body = tree.lumped(current, on_path, frozen)
        joints[-1].body = body
    if not joints:
        reader.fail(robot, "", "at least one revolute, continuous or prismatic joint", None)
    if len(joints) > MAX_LINKS:
        reader.fail(
            robot,
            "--tip",
            f"a chain of at most {MAX_LINKS} moving joints",
            f"{len(joints)} moving joints from {tree.root} to {tip}",
        )
    name = c_name(robot.attrs.get("name", ""))
    moving = [j for j in on_path if j.attrs.get("name", "") not in frozen]
    named = tree.named_frames(moving, frozen, tip, frames)
    frozen_values = tuple(sorted(frozen.items()))
    mimics = _mimics(reader, moving)
    notes = tuple(reader.notes)
    return Chain(name, joints, offset, robot, tip, frozen_values, named, mimics, notes)


def _whole_tree(
    reader: _Reader, tree: _Tree, robot: Element, frames: Sequence[str] | None
) -> Chain:
    """Every moving joint of the tree, in the file's depth-first order, each with the index
    of the moving joint it hangs from and its body with the fixed links after it lumped in;
    the tool is the last one's link, the named frames (default: the fixed leaves) on the
    links that carry them."""
    joints: list[Joint] = []
    owner: dict[str, tuple[int, Matrix]] = {}  # URDF link: (moving joint, world pose at q = 0)

    def visit(link: str, index: int, offset: Matrix, world: Matrix) -> None:
        owner[link] = (index, world)
        if index >= 0:
            joints[index].body = joints[index].body.plus(
                reader.body(tree.links[link]).moved(offset)
            )
        for element in tree.children.get(link, []):
            child = element.first("child")
            assert child is not None
            origin = reader.origin(element)
            placement = offset * origin
            if element.attrs["type"] == "fixed":
                visit(child.attrs["link"], index, placement, world * origin)
                continue
            joint = reader.joint(element, element.attrs["type"], placement)
            joint.parent = index
            joint.body_element = tree.links[child.attrs["link"]]
            joint.unphysical = reader.unphysical(tree.links[child.attrs["link"]])
            joints.append(joint)
            visit(child.attrs["link"], len(joints) - 1, mpmath.eye(4), world * origin)

    visit(tree.root, -1, mpmath.eye(4), mpmath.eye(4))
    if len(joints) > MAX_LINKS:
        reader.fail(
            robot,
            "",
            f"at most {MAX_LINKS} moving joints in one model: choose a chain with --tip LINK "
            "(the joints off it are frozen, --freeze JOINT=VALUE)",
            f"{len(joints)} moving joints in the tree",
        )
    last = joints[-1].element.first("child")
    assert last is not None
    tip = last.attrs["link"]
    if names := frames:
        chosen = list(dict.fromkeys(names))
    else:
        chosen = [
            link
            for link in tree.links
            if link not in tree.children
            and link != tree.root
            and tree.parent_joint[link].attrs["type"] == "fixed"
            and owner[link][0] >= 0
        ]
    named = []
    taken: dict[str, str] = {}
    for link in chosen:
        tree.check_frame(link, tip, taken)
        index, pose = owner[link]
        if index < 0:
            reader.fail(
                tree.links[link],
                "--frames",
                "a link that the joints move (this one is fixed to the base)",
                link,
            )
        named.append((link, index + 1, pose))
    on_path = [j.element for j in joints]
    name = c_name(robot.attrs.get("name", ""))
    mimics = _mimics(reader, on_path)
    notes = tuple(reader.notes)
    return Chain(name, joints, mpmath.eye(4), robot, tip, (), tuple(named), mimics, notes)


def _mimics(reader: _Reader, on_path: list[Element]) -> tuple[tuple[str, str, float, float], ...]:
    """The moving joints of the chain that carry a <mimic>, with what it says."""
    found = []
    for element in on_path:
        mimic = element.first("mimic")
        if element.attrs["type"] == "fixed" or mimic is None:
            continue
        multiplier = float(reader.number(mimic, "multiplier", "1"))
        offset = float(reader.number(mimic, "offset", "0"))
        found.append((element.attrs["name"], mimic.attrs.get("joint", ""), multiplier, offset))
    return tuple(found)


class _Tree:
    """The links and joints of a URDF as a tree (one root, each link moved by one joint)."""

    def __init__(self, reader: _Reader, robot: Element) -> None:
        self.reader = reader
        self.robot = robot
        self.links: dict[str, Element] = {}
        for link in robot.all("link"):
            name = link.attrs.get("name", "")
            if not name:
                reader.fail(link, "name", "a link name", None)
            if name in self.links:
                reader.fail(link, "name", "a unique link name", name)
            self.links[name] = link
        self.children: dict[str, list[Element]] = {}
        self.parent_joint: dict[str, Element] = {}
        self.joints: dict[str, Element] = {}
        for joint in robot.all("joint"):
            kind = joint.attrs.get("type")
            if kind not in MOVING | {"fixed"}:
                reader.fail(joint, "type", "revolute, continuous, prismatic or fixed", kind)
            for end in ("parent", "child"):
                element = joint.first(end)
                if element is None or element.attrs.get("link") not in self.links:
                    reader.fail(
                        joint, f"<{end} link>", "the name of a <link>", element and element.attrs
                    )
            parent, child = joint.first("parent"), joint.first("child")
            assert parent is not None and child is not None
            if child.attrs["link"] in self.parent_joint:
                reader.fail(joint, "<child link>", "a link that no other joint moves", child.attrs)
            self.parent_joint[child.attrs["link"]] = joint
            self.children.setdefault(parent.attrs["link"], []).append(joint)
            self.joints[joint.attrs.get("name", "")] = joint
        if not self.links:
            reader.fail(robot, "", "at least one <link>", "none")
        roots = [name for name in self.links if name not in self.parent_joint]
        if len(roots) != 1:
            reader.fail(robot, "", "exactly one root link (a tree)", roots)
        self.root = roots[0]

    def path_to(self, tip: str) -> list[Element]:
        """The joints from the root to `tip`, in order."""
        path: list[Element] = []
        current = tip
        while current != self.root:
            joint = self.parent_joint.get(current)
            if joint is None or len(path) > len(self.links):
                self.reader.fail(self.robot, "", "a tree without loops", current)
            assert joint is not None
            path.append(joint)
            parent = joint.first("parent")
            assert parent is not None
            current = parent.attrs["link"]
        return path[::-1]

    def branches_move(self) -> bool:
        """Whether some moving joint is on another branch than another one (a gripper's
        fingers, a second arm): then no chain holds them all."""
        moving = [j for j in self.joints.values() if j.attrs["type"] in MOVING]
        leaves = [name for name in self.links if name not in self.children]
        return not any(
            len([j for j in self.path_to(leaf) if j.attrs["type"] in MOVING]) == len(moving)
            for leaf in leaves
        )

    def default_tip(self) -> str:
        """The end of the chain with the most moving joints: the leaf link when one leaf ends
        it, the last moving joint's link when several fixed leaves hang after it (tool0 and
        ee_link of a UR arm); several such chains (a gripper's fingers) must be chosen."""
        leaves = [name for name in self.links if name not in self.children]
        chains = {}
        for leaf in leaves:
            moving = [j for j in self.path_to(leaf) if j.attrs["type"] in MOVING]
            chains[leaf] = (len(moving), moving[-1] if moving else None)
        most = max(count for count, _ in chains.values())
        if most == 0:
            self.reader.fail(
                self.robot, "", "at least one revolute, continuous or prismatic joint", None
            )
        ends = [leaf for leaf, (count, _) in chains.items() if count == most]
        last = {id(chains[leaf][1]): chains[leaf][1] for leaf in ends}
        if len(last) > 1:
            self.reader.fail(
                self.robot,
                "",
                f"one chain with the most moving joints ({most}); several end at "
                f"{', '.join(ends)}: choose one with --tip LINK (the joints off it are frozen, "
                "--freeze JOINT=VALUE)",
                None,
            )
        if len(ends) == 1:
            return ends[0]
        (joint,) = last.values()
        assert joint is not None
        child = joint.first("child")
        assert child is not None
        return child.attrs["link"]

    def frozen_values(self, on_path: list[Element], freeze: Mapping[str, Any]) -> dict[str, Any]:
        """The value of every moving joint off the chain: `freeze`'s, else its mimic's, else
        the value within its limits nearest 0 (a leg's knee whose range excludes 0 needs no
        --freeze); each within its limits."""
        on = {id(j) for j in on_path}
        off = {
            name: j
            for name, j in self.joints.items()
            if j.attrs["type"] in MOVING and id(j) not in on
        }
        for name in freeze:
            if name not in off:
                where = "on the chain" if name in self.joints else "not a joint of the file"
                self.reader.fail(
                    self.robot, "--freeze", "a moving joint off the chain", f"{name}: {where}"
                )
        values: dict[str, Any] = {}

        def value(name: str, depth: int = 0) -> Any:
            if name in values:
                return values[name]
            joint = off[name]
            mimic = joint.first("mimic")
            if name in freeze:
                result = mpmath.mpf(freeze[name])
            elif mimic is not None and depth < len(self.joints):
                master = mimic.attrs.get("joint", "")
                if master not in off:
                    self.reader.fail(
                        mimic, "joint", "a moving joint off the chain (it is frozen too)", master
                    )
                multiplier = self.reader.number(mimic, "multiplier", "1")
                result = multiplier * value(master, depth + 1) + self.reader.number(
                    mimic, "offset", "0"
                )
            else:
                result = None  # the value within the limits nearest 0
            bounds = self.reader.bounds(joint, required=False)
            if bounds is not None:
                lower, upper = bounds
                if result is None:
                    result = min(max(mpmath.mpf(0), lower), upper)
                if not lower <= result <= upper:
                    self.reader.fail(
                        joint,
                        "frozen value",
                        f"a value within its limits [{lower}, {upper}] (--freeze {name}=VALUE)",
                        float(result),
                    )
            if result is None:
                result = mpmath.mpf(0)
            values[name] = result
            return result

        for name in off:
            value(name)
        return values

    def lumped(self, link: str, on_path: list[Element], frozen: Mapping[str, Any]) -> Body:
        """The link's body and every subtree off the chain hanging from it, in its frame."""
        on = {id(j) for j in on_path}
        body = self.reader.body(self.links[link])
        for joint in self.children.get(link, []):
            if id(joint) in on:
                continue
            child = joint.first("child")
            assert child is not None
            T = self.reader.origin(joint) * self.motion(joint, frozen)
            body = body.plus(self.lumped(child.attrs["link"], on_path, frozen).moved(T))
        return body

    def named_frames(
        self,
        on_path: list[Element],
        frozen: Mapping[str, Any],
        tip: str,
        names: Sequence[str] | None,
    ) -> tuple[tuple[str, int, Matrix], ...]:
        """Each named link (default: every leaf hanging from a moving link of the chain by
        fixed joints alone, a flange or TCP) with the number of the chain's moving joints
        that move it and its world pose at q = 0 (the frozen joints at their values)."""
        on = {id(j) for j in on_path}
        chosen = names is not None
        if names is None:
            names = [
                link
                for link in self.links
                if link not in self.children
                and link != tip
                and link != self.root
                and self.parent_joint[link].attrs["type"] == "fixed"
                and all(id(j) in on or j.attrs["type"] == "fixed" for j in self.path_to(link))
            ]
        out = []
        taken: dict[str, str] = {}
        for link in dict.fromkeys(names):
            self.check_frame(link, tip, taken)
            pose, moved = mpmath.eye(4), 0
            for joint in self.path_to(link):
                if id(joint) in on and joint.attrs["type"] in MOVING:
                    moved += 1
                    pose = pose * self.reader.origin(joint)
                else:
                    pose = pose * self.reader.origin(joint) * self.motion(joint, frozen)
            if moved == 0:
                if chosen:
                    self.reader.fail(
                        self.links[link],
                        "--frames",
                        "a link that the chain's joints move (this one is fixed to the base)",
                        link,
                    )
                continue
            out.append((link, moved, pose))
        return tuple(out)

    def check_frame(self, link: str, tip: str, taken: dict[str, str]) -> None:
        """A named frame's link must be a link of the file other than the tip, and its name
        as an identifier must be one no other frame takes (`taken` records them)."""
        if taken.setdefault(frame_name(link), link) != link:
            self.reader.fail(
                self.links.get(link, self.robot),
                "--frames",
                f"frame names distinct once written as identifiers ({link} and "
                f"{taken[frame_name(link)]} are both {frame_name(link)})",
                link,
            )
        if link not in self.links:
            self.reader.fail(self.robot, "--frames", "the name of a <link>", link)
        if link == tip:
            self.reader.fail(
                self.robot, "--frames", "a link other than the tip (fk is its pose)", link
            )

    def followers(self, on_path: list[Element], frozen: Mapping[str, Any]) -> dict[str, Any]:
        """The chain's mimic joints whose master is frozen, at the value they follow
        (multiplier * master + offset), each within its limits."""
        values = {}
        for joint in on_path:
            mimic = joint.first("mimic")
            if joint.attrs["type"] not in MOVING or mimic is None:
                continue
            master = mimic.attrs.get("joint", "")
            if master not in frozen:
                continue  # its master is on the chain too: a joint of its own (warned)
            multiplier = self.reader.number(mimic, "multiplier", "1")
            value = multiplier * frozen[master] + self.reader.number(mimic, "offset", "0")
            bounds = self.reader.bounds(joint, required=False)
            if bounds is not None:
                lower, upper = bounds
                if not lower <= value <= upper:
                    self.reader.fail(
                        joint,
                        "followed value",
                        f"a value within its limits [{lower}, {upper}] (it mimics {master}, "
                        f"frozen at {float(frozen[master]):g}; --freeze {master}=VALUE)",
                        float(value),
                    )
            values[joint.attrs.get("name", "")] = value
        return values

    def motion(self, joint: Element, frozen: Mapping[str, Any]) -> Matrix:
        """The frozen joint's motion about or along its axis (identity for a fixed one)."""
        kind = joint.attrs["type"]
        if kind == "fixed":
            return mpmath.eye(4)
        axis_element = joint.first("axis")
        axis = mpmath.matrix(
            self.reader.numbers(axis_element, "xyz", 3, "1 0 0") if axis_element else [1, 0, 0]
        )
        axis = axis / mpmath.norm(axis)
        value = frozen[joint.attrs.get("name", "")]
        T = mpmath.eye(4)
        if kind == "prismatic":
            for i in range(3):
                T[i, 3] = axis[i] * value
        else:
            T[:3, :3] = _axis_rotation(axis, value)
        return T


def _axis_rotation(axis: Matrix, angle: Any) -> Matrix:
    """Rodrigues' rotation by `angle` about the unit `axis`."""
    x, y, z = axis[0], axis[1], axis[2]
    K = mpmath.matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return mpmath.eye(3) + mpmath.sin(angle) * K + (1 - mpmath.cos(angle)) * (K * K)


def robot_data(path: str, chain: Chain) -> dict[str, Any]:
    """The robot-file mapping (derive/model/robot.py's format, modified DH) of a URDF chain."""
    if any(joint.parent != -2 for joint in chain.joints):
        return _tree_data(path, chain)
    n = len(chain.joints)
    # world frames of the joints at q = 0, and their axis lines (point o, direction z)
    W = []
    frame = mpmath.eye(4)
    for joint in chain.joints:
        frame = frame * joint.placement
        W.append(frame)
    o = [_translation(T) for T in W]
    z = [_rotation(T) * j.axis for T, j in zip(W, chain.joints, strict=True)]
    leaf = W[-1] * chain.leaf
    # frame 0: the root frame when axis 1 lies along its z axis, else frame 1 at q = 0
    root_z = mpmath.matrix([0, 0, 1])
    on_root_z = _norm(_cross(root_z, z[0])) < PARALLEL and _norm(_cross(root_z, o[0])) < PARALLEL
    arrival = mpmath.zeros(3, 1) if on_root_z else o[0]
    x_prev = mpmath.matrix([1, 0, 0]) if on_root_z else None
    z_prev = root_z if on_root_z else z[0]
    origin_prev = mpmath.zeros(3, 1) if on_root_z else o[0]
    base = mpmath.eye(4)
    frames: list[Matrix] = []
    rows: list[dict[str, Any]] = []
    for k in range(n):
        # departure point on axis k and x_k: the common normal to axis k+1 (or, for the last
        # axis, none: x_n = x_{n-1} and the frame at the arrival point)
        if k + 1 < n:
            departure, x_k, next_arrival = _common_normal(arrival, z[k], o[k + 1], z[k + 1])
        else:
            departure, x_k, next_arrival = arrival, None, None
        if x_k is None:
            x_k = x_prev if x_prev is not None else _perpendicular(z[k])
        elif k + 1 < n and _norm(next_arrival - departure) < PARALLEL and x_prev is not None:
            # intersecting axes leave the normal's sign free: alternate the twists' signs, as
            # textbook tables do (a PUMA's wrist -90, 90, -90), which the closed-form IK expects
            twist, next_twist = _angle(z_prev, z[k], x_prev), _angle(z[k], z[k + 1], x_k)
            if twist * next_twist > 0:
                x_k = -x_k
        if x_prev is None:  # frame 0 = frame 1 at q = 0, moved back to joint 1's origin
            x_prev = x_k
            base = _frame(arrival, x_k, z[k])
            origin_prev = arrival
        alpha = _angle(z_prev, z[k], x_prev)
        a = _dot(arrival - origin_prev, x_prev)
        theta = _angle(x_prev, x_k, z[k])
        d = _dot(departure - arrival, z[k])
        frames.append(_frame(departure, x_k, z[k]))
        rows.append({"alpha": alpha, "a": a, "theta": theta, "d": d})
        x_prev, z_prev, origin_prev = x_k, z[k], departure
        if next_arrival is not None:
            arrival = next_arrival
    return _file_data(path, chain, frames, W, rows, base, leaf)


def _tree_data(path: str, chain: Chain) -> dict[str, Any]:
    """The robot-file mapping of a URDF tree in Khalil and Kleinfinger's notation (1986):
    each link's z its joint axis, its x the common normal to the axis of its first child
    (as in a chain); a link that hangs from a parent beside that first child starts from the
    parent's frame turned by gamma about and moved by b along the parent's z, onto the
    common normal to its own axis, then alpha, a, theta, d as usual."""
    joints = chain.joints
    W: list[Matrix] = []
    for joint in joints:
        W.append((W[joint.parent] if joint.parent >= 0 else mpmath.eye(4)) * joint.placement)
    o = [_translation(T) for T in W]
    z = [_rotation(T) * j.axis for T, j in zip(W, joints, strict=True)]
    first_child = {}
    for k, joint in reversed(list(enumerate(joints))):
        first_child[joint.parent] = k
    # frame 0 is the root link's frame (no base transform): each link hanging from the root
    # reaches its axis by the common normal from the root's z axis, with gamma and b
    origin0, x0, z0 = mpmath.zeros(3, 1), mpmath.matrix([1, 0, 0]), mpmath.matrix([0, 0, 1])
    frames: list[Matrix] = []
    rows: list[dict[str, Any]] = []
    arrivals: dict[int, Matrix] = {}  # a first child's arrival point on its axis
    for k, joint in enumerate(joints):
        p = joint.parent
        O_p, x_p, z_p = (
            (origin0, x0, z0)
            if p < 0
            else (
                _translation(frames[p]),
                _column(frames[p], 0),
                _column(frames[p], 2),
            )
        )
        if k in arrivals:  # the first child: along the parent's own x
            departure, u = O_p, x_p
            arrival = arrivals[k]
        else:
            departure, u_found, arrival = _common_normal(O_p, z_p, o[k], z[k])
            u = x_p if u_found is None else u_found
        child = first_child.get(k)
        if child is not None:
            leaving, x_k, next_arrival = _common_normal(arrival, z[k], o[child], z[child])
            if x_k is None:
                x_k = u
            arrivals[child] = next_arrival
        else:
            leaving, x_k = arrival, u
        rows.append(
            {
                "gamma": _angle(x_p, u, z_p),
                "b": _dot(departure - O_p, z_p),
                "alpha": _angle(z_p, z[k], u),
                "a": _dot(arrival - departure, u),
                "theta": _angle(u, x_k, z[k]),
                "d": _dot(leaving - arrival, z[k]),
            }
        )
        frames.append(_frame(leaving, x_k, z[k]))
    data = _file_data(path, chain, frames, W, rows, mpmath.eye(4), W[-1] * chain.leaf)
    for k, (link, joint) in enumerate(zip(data["links"], joints, strict=True)):
        extra: dict[str, Any] = {}
        if joint.parent != k - 1:
            extra["parent"] = joint.parent + 1
        for key in ("gamma", "b"):
            value = (_exact_angle if key == "gamma" else _exact_length)(rows[k][key])
            if value != "0":
                extra[key] = value
        data["links"][k] = {
            "joint": link["joint"],
            **extra,
            **{key: value for key, value in link.items() if key != "joint"},
        }
    return data


def _column(T: Matrix, j: int) -> Matrix:
    return mpmath.matrix([T[0, j], T[1, j], T[2, j]])


def _file_data(
    path: str,
    chain: Chain,
    frames: list[Matrix],
    W: list[Matrix],
    rows: list[dict[str, Any]],
    base: Matrix,
    leaf: Matrix,
) -> dict[str, Any]:
    """The robot-file mapping of the converted rows: the bodies moved into the DH frames,
    limits and friction, the base, the tool and the named frames."""
    links = []
    for k, joint in enumerate(chain.joints):
        inverse = _inverse(frames[k])
        body = joint.body.moved(inverse * W[k])
        row = rows[k]
        link: dict[str, Any] = {
            "joint": "prismatic" if joint.kind == "prismatic" else "revolute",
            "alpha": _exact_angle(row["alpha"]),
            "a": _exact_length(row["a"]),
            "d": _exact_length(row["d"]),
            "theta": _exact_angle(row["theta"]),
            "mass": _exact_length(body.mass),
            "com": [_exact_length(body.com[i]) for i in range(3)],
            "inertia": [
                _exact_length(body.inertia[i, j])
                for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
            ],
            "motor_inertia": 0,
        }
        if joint.kind == "continuous":
            link["continuous"] = True
        else:
            link["limits"] = list(joint.limits)
        if joint.damping:
            link["viscous"] = _exact_length(joint.damping)
        if joint.friction:
            link["coulomb"] = _exact_length(joint.friction)
        if joint.effort is not None:
            link["torque_limit"] = _exact_length(joint.effort)
        if joint.unphysical is not None:
            link["unphysical_inertia"] = joint.unphysical
        links.append(link)
    data: dict[str, Any] = {
        "name": chain.name,
        "description": f"imported from {Path(path).name}",
        "source": f"URDF {Path(path).name}, converted to modified DH by derive/model/urdf.py",
        "convention": "modified",
        "gravity": list(DEFAULT_GRAVITY),
        "links": links,
    }
    for key, T in (("base", base), ("tool", _inverse(frames[-1]) * leaf)):
        placement = _placement(T)
        if placement is not None:
            data[key] = placement
    if chain.frames:
        data["frames"] = {
            frame_name(link): {"link": k, **(_placement(_inverse(frames[k - 1]) * pose) or {})}
            for link, k, pose in chain.frames
        }
    return data


def c_name(name: str) -> str:
    """A URDF robot name as a robot name (a C identifier of at most 32 characters, the
    prefix of every generated symbol): other characters become _, a leading digit gets
    r_ before it."""
    text = re.sub(r"[^A-Za-z0-9_]", "_", name) or "robot"
    text = ("r_" + text if text[0].isdigit() else text)[:32]
    return text + "_" if keyword.iskeyword(text) or text in C_KEYWORDS else text


def frame_name(link: str) -> str:
    """A URDF link's name as a frame name (fk_<name>): characters other than letters, digits
    and _ become _."""
    return re.sub(r"[^A-Za-z0-9_]", "_", link)


def _converted(
    path: str | Path,
    tip: str | None = None,
    freeze: Mapping[str, float] | None = None,
    frames: Sequence[str] | None = None,
    snap: bool = True,
) -> tuple[Chain, dict[str, Any], Robot]:
    """The URDF's chain (to `tip`, the joints off it frozen at `freeze`, `frames` named), its
    robot-file mapping and the validated robot, its numbers snapped unless not `snap`; errors
    name the element and its line."""
    path_text = str(path)
    raw = read_bounded(path)
    log = snapping.SnapLog(snap)
    with mpmath.workdps(DIGITS):
        chain = read_chain(path_text, parse_xml(path_text, raw), tip, freeze, frames, log)
        data = robot_data(path_text, chain)
    try:
        # snapped on input (the file's own numbers), not again on the converted table
        robot = parse_robot(data, path_text, hashlib.sha256(raw).hexdigest(), snap=False)
    except RobotFileError as exc:
        raise _located(exc, chain) from None
    bodies = tuple(
        j.body_element.attrs.get("name", "") if j.body_element else "" for j in chain.joints
    )
    selection = URDFSelection(
        chain.tip,
        tuple((k, float(v)) for k, v in chain.frozen),
        bodies,
        tuple((frame_name(link), link) for link, _, _ in chain.frames),
        chain.mimics,
        any(joint.parent != -2 for joint in chain.joints),
        chain.notes,
    )
    robot = dataclasses.replace(robot, urdf=selection)
    if log.snaps:
        try:
            written: Robot | None = _converted(path, tip, freeze, frames, snap=False)[2]
        except RobotFileError:
            written = None  # the numbers as written do not make a valid robot
        robot = dataclasses.replace(robot, snapped=snapping.report(robot, written, log.snaps))
    return chain, data, robot


def load_urdf(
    path: str | Path,
    tip: str | None = None,
    freeze: Mapping[str, float] | None = None,
    frames: Sequence[str] | None = None,
    snap: bool = True,
) -> Robot:
    """Read a URDF and validate the converted robot; errors name the element and its line."""
    return _converted(path, tip, freeze, frames, snap)[2]


def urdf_to_yaml(
    path: str | Path,
    tip: str | None = None,
    freeze: Mapping[str, float] | None = None,
    frames: Sequence[str] | None = None,
    snap: bool = True,
) -> str:
    """The robot file (YAML text) equivalent to a URDF, for `dhgen import`."""
    data = _converted(path, tip, freeze, frames, snap)[1]
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)


@dataclass(frozen=True)
class TreeLink:
    """One link of a URDF tree as `dhgen info` shows it: its depth, name and the joint that
    moves it (none for the root)."""

    depth: int
    link: str
    joint: str = ""
    kind: str = ""


def tree_outline(path: str | Path) -> list[TreeLink]:
    """A URDF's links in depth-first order from the root, each with the joint above it."""
    path_text = str(path)
    tree = _Tree(_Reader(path_text), parse_xml(path_text, read_bounded(path)))
    out: list[TreeLink] = []

    def visit(link: str, depth: int) -> None:
        joint = tree.parent_joint.get(link)
        if joint is None:
            out.append(TreeLink(depth, link))
        else:
            out.append(TreeLink(depth, link, joint.attrs.get("name", ""), joint.attrs["type"]))
        for child in tree.children.get(link, []):
            element = child.first("child")
            assert element is not None
            visit(element.attrs["link"], depth + 1)

    visit(tree.root, 0)
    return out


def _located(exc: RobotFileError, chain: Chain) -> RobotFileError:
    """A converted robot's validation error, pointed at the URDF element it came from."""
    field_name = exc.field
    if field_name.startswith("links["):
        index = int(field_name[6 : field_name.index("]")])
        joint = chain.joints[index]
        element = joint.body_element if ".inertia" in field_name or ".mass" in field_name else None
        where = (element or joint.element).where
        field_name = f"{where} ({field_name} of the converted DH table)"
    elif field_name == "name":
        field_name = f"{chain.root.where} name"
    # the robot file's opt-out is a link key; a URDF's is an element of the <link>
    expected = exc.expected.replace(
        "the link key unphysical_inertia: <why the published data is kept>",
        'a child <dhgen unphysical_inertia="why the published data is kept"/> of the <link>',
    )
    return RobotFileError(exc.path, field_name, expected, exc.got)


# ---- 50-digit geometry -------------------------------------------------------------------


def _rotation(T: Matrix) -> Matrix:
    return T[:3, :3]


def _translation(T: Matrix) -> Matrix:
    return mpmath.matrix([T[0, 3], T[1, 3], T[2, 3]])


def _inverse(T: Matrix) -> Matrix:
    R = _rotation(T)
    out = mpmath.eye(4)
    out[:3, :3] = R.T
    p = -(R.T * _translation(T))
    for i in range(3):
        out[i, 3] = p[i]
    return out


def _frame(origin: Matrix, x: Matrix, z: Matrix) -> Matrix:
    y = _cross(z, x)
    T = mpmath.eye(4)
    for i in range(3):
        T[i, 0], T[i, 1], T[i, 2], T[i, 3] = x[i], y[i], z[i], origin[i]
    return T


def _dot(u: Matrix, v: Matrix) -> Any:
    return sum(u[i] * v[i] for i in range(3))


def _cross(u: Matrix, v: Matrix) -> Matrix:
    return mpmath.matrix(
        [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    )


def _norm(u: Matrix) -> Any:
    return mpmath.sqrt(_dot(u, u))


def _angle(u: Matrix, v: Matrix, about: Matrix) -> Any:
    """The angle that turns unit u into unit v about the unit axis (both perpendicular to it)."""
    return mpmath.atan2(_dot(_cross(u, v), about), _dot(u, v))


def _perpendicular(z: Matrix) -> Matrix:
    """A unit vector perpendicular to z (x of the world projected, else y)."""
    for e in (mpmath.matrix([1, 0, 0]), mpmath.matrix([0, 1, 0])):
        v = e - z * _dot(e, z)
        if _norm(v) > mpmath.mpf("0.1"):
            return v / _norm(v)
    raise AssertionError("unreachable: x or y is far from any unit z")


def _common_normal(
    arrival: Matrix, z: Matrix, o_next: Matrix, z_next: Matrix
) -> tuple[Matrix, Matrix | None, Matrix]:
    """Departure point on axis (arrival, z), the unit normal x (None when the axes coincide),
    and the arrival point on the next axis. Parallel axes: the normal through `arrival`."""
    c = _cross(z, z_next)
    w0 = arrival - o_next
    if _norm(c) < PARALLEL:
        t = mpmath.mpf(0)
        s = _dot(w0, z_next)
    else:
        # closest points arrival + t z and o_next + s z_next (unit directions)
        b = _dot(z, z_next)
        d, e = _dot(z, w0), _dot(z_next, w0)
        t = (b * e - d) / (1 - b * b)
        s = (e - b * d) / (1 - b * b)
    departure = arrival + z * t
    next_arrival = o_next + z_next * s
    w = next_arrival - departure
    if _norm(w) > PARALLEL:
        return departure, w / _norm(w), next_arrival
    if _norm(c) >= PARALLEL:
        return departure, c / _norm(c), next_arrival
    return departure, None, next_arrival


def _rpy_matrix(roll: Any, pitch: Any, yaw: Any) -> Matrix:
    """Rz(yaw) Ry(pitch) Rx(roll), the URDF convention."""
    cr, sr = mpmath.cos(roll), mpmath.sin(roll)
    cp, sp_ = mpmath.cos(pitch), mpmath.sin(pitch)
    cy, sy = mpmath.cos(yaw), mpmath.sin(yaw)
    return mpmath.matrix(
        [
            [cy * cp, cy * sp_ * sr - sy * cr, cy * sp_ * cr + sy * sr],
            [sy * cp, sy * sp_ * sr + cy * cr, sy * sp_ * cr - cy * sr],
            [-sp_, cp * sr, cp * cr],
        ]
    )


def _placement(T: Matrix) -> dict[str, list[str]] | None:
    """A robot file placement {xyz, rpy} for T, or None for the identity."""
    R = _rotation(T)
    pitch = mpmath.atan2(-R[2, 0], mpmath.sqrt(R[0, 0] ** 2 + R[1, 0] ** 2))
    if mpmath.cos(pitch) > PARALLEL:
        roll, yaw = mpmath.atan2(R[2, 1], R[2, 2]), mpmath.atan2(R[1, 0], R[0, 0])
    else:  # gimbal lock: roll 0
        roll, yaw = mpmath.mpf(0), mpmath.atan2(-R[0, 1], R[1, 1])
    xyz = [_exact_length(T[i, 3]) for i in range(3)]
    rpy = [_exact_angle(v) for v in (roll, pitch, yaw)]
    if all(v == "0" for v in xyz + rpy):
        return None
    return {"xyz": xyz, "rpy": rpy}


def _exact_angle(value: Any) -> str:
    """A multiple of 15 degrees as an exact expression, else the 25-digit decimal."""
    k = int(mpmath.nint(value / (mpmath.pi / 12)))
    if abs(value - k * mpmath.pi / 12) < SNAP_RESULT:
        if k == 0:
            return "0"
        return f"{k * 15}deg"
    return _exact_length(value)


def _exact_length(value: Any) -> str:
    """The shortest decimal within SNAP_RESULT (relative) of value, else 25 digits."""
    value = mpmath.mpf(value)
    if abs(value) < SNAP_RESULT:
        return "0"
    for digits in range(1, 26):
        text = mpmath.nstr(value, digits, min_fixed=-30, max_fixed=30)
        if abs(mpmath.mpf(text) - value) <= SNAP_RESULT * max(1, abs(value)):
            return text.rstrip("0").rstrip(".") if "." in text else text
    return mpmath.nstr(value, 25, min_fixed=-30, max_fixed=30)
