"""Robot files: safe YAML loading and validation into a frozen `Robot` with exact numbers.

Every error names the file, the field path (e.g. `links[2].alpha`) and what was expected.
"""

from __future__ import annotations

import dataclasses
import hashlib
import keyword
import re
from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import sympy as sp
import yaml

from derive.errors import ExpressionError, RobotFileError
from derive.model import snapping
from derive.model.expr_parser import exact_from_yaml, parse_expression

MAX_FILE_BYTES = 1 << 20
MAX_LINKS = 32
Convention = Literal["standard", "modified"]
JointType = Literal["revolute", "prismatic"]

_C_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,31}", re.ASCII)
C_KEYWORDS = frozenset(
    [
        "auto",
        "break",
        "case",
        "char",
        "const",
        "continue",
        "default",
        "do",
        "double",
        "else",
        "enum",
        "extern",
        "float",
        "for",
        "goto",
        "if",
        "inline",
        "int",
        "long",
        "register",
        "restrict",
        "return",
        "short",
        "signed",
        "sizeof",
        "static",
        "struct",
        "switch",
        "typedef",
        "union",
        "unsigned",
        "void",
        "volatile",
        "while",
        "_Bool",
        "_Complex",
        "_Imaginary",
    ]
)
_TOP_KEYS = {
    "name": True,
    "convention": True,
    "gravity": True,
    "links": True,
    "base": False,
    "tool": False,
    "frames": False,
    "description": False,
    "source": False,
}
_LINK_KEYS = {
    "joint": True,
    "parent": False,  # Khalil-Kleinfinger trees: the link it hangs from (default the one before)
    "gamma": False,
    "b": False,
    "a": True,
    "alpha": True,
    "d": True,
    "theta": True,
    "limits": False,  # required unless continuous
    "continuous": False,
    "mass": True,
    "com": True,
    "inertia": True,
    "motor_inertia": True,
    "viscous": False,
    "coulomb": False,
    "torque_limit": False,
    "unphysical_inertia": False,
}
_TRANSFORM_KEYS = {"xyz": False, "rpy": False}
_FRAME_KEYS = {"link": True, "xyz": False, "rpy": False}


@dataclass(frozen=True)
class PruningRequest:
    """What to prune to: the fraction of each joint's torque limit that the dropped terms may
    reach, and the workspace's speed and acceleration bounds (rad/s, rad/s^2 or m/s, m/s^2)."""

    fraction: float
    velocity: float
    acceleration: float


@dataclass(frozen=True)
class URDFSelection:
    """How a URDF tree became this model: the tip link (fk's) and the frozen joints' values
    of a chain, or the whole tree."""

    tip: str
    frozen: tuple[tuple[str, float], ...] = ()
    bodies: tuple[str, ...] = ()  # the URDF link whose body each DH link carries
    frames: tuple[tuple[str, str], ...] = ()  # each named frame's name and its URDF link
    # joints of the chain with a <mimic> (joint, master, multiplier, offset): modelled free
    mimics: tuple[tuple[str, str, float, float], ...] = ()
    # the whole tree modelled (every moving joint, Khalil-Kleinfinger parents), not a chain
    tree: bool = False
    # how the file was read where it is not literal (a revolute without a range: continuous)
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class Placement:
    """A fixed transform: translation `xyz` (m), then rotation Rz(yaw) Ry(pitch) Rx(roll)."""

    xyz: tuple[sp.Expr, sp.Expr, sp.Expr]
    rpy: tuple[sp.Expr, sp.Expr, sp.Expr]

    @property
    def is_identity(self) -> bool:
        return all(v == 0 for v in self.xyz + self.rpy)


IDENTITY = Placement((sp.Integer(0),) * 3, (sp.Integer(0),) * 3)


@dataclass(frozen=True)
class NamedFrame:
    """A frame fixed to a link (a flange, a TCP, a camera): its placement in link frame
    `link` (1..n, the DH frame link_frames returns for it). It gets fk_<name>, jacobian0_<name>
    and jacobianN_<name>."""

    name: str
    link: int
    placement: Placement


@dataclass(frozen=True)
class Link:
    """One DH row plus the link's inertial data (COM and inertia in the link frame)."""

    joint: JointType
    a: sp.Expr
    alpha: sp.Expr
    d: sp.Expr
    theta: sp.Expr
    limits: tuple[sp.Expr, sp.Expr]
    mass: sp.Expr
    com: tuple[sp.Expr, sp.Expr, sp.Expr]
    inertia: tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr, sp.Expr, sp.Expr]
    motor_inertia: sp.Expr
    viscous: sp.Expr
    coulomb: sp.Expr
    torque_limit: sp.Expr | None = None  # actuator limit, N m (N for prismatic); None: none given
    # a revolute joint that turns without end (a URDF's continuous joint): limits [-pi, pi]
    # for sampling and the closed forms' windows, and ik_solve wraps it instead of clamping
    continuous: bool = False
    # a tree (Khalil-Kleinfinger 1986, modified DH only): the index of the link this one hangs
    # from (-1 the base; None the link before it), and the turn gamma about and shift b along
    # that link's z axis that come before this row's Rx(alpha) Tx(a) Rz(theta) Tz(d)
    parent: int | None = None
    gamma: sp.Expr = sp.S.Zero
    b: sp.Expr = sp.S.Zero


@dataclass(frozen=True)
class Robot:
    """A validated serial robot; numbers are exact sympy values."""

    name: str
    convention: Convention
    gravity: tuple[sp.Expr, sp.Expr, sp.Expr]
    links: tuple[Link, ...]
    base: Placement
    tool: Placement
    description: str
    source_path: str
    source_sha256: str
    # `dhgen generate --prune`: also generate inverse_dynamics_pruned (not a robot-file field)
    pruning: PruningRequest | None = None
    # a URDF's chain: its tip and the joints off it frozen (None for a robot file)
    urdf: URDFSelection | None = None
    frames: tuple[NamedFrame, ...] = ()
    # the numbers taken as exact values and their effect (None: none snapped, or --no-snap)
    snapped: snapping.SnapReport | None = None
    # `dhgen generate --integrator`: the method of step and step_derivatives (not a file field)
    integrator: str = "euler"

    @property
    def n(self) -> int:
        return len(self.links)

    @property
    def parents(self) -> tuple[int, ...]:
        """The index of the link each link hangs from, -1 for the base (i - 1 in a chain)."""
        return tuple(i - 1 if k.parent is None else k.parent for i, k in enumerate(self.links))

    @property
    def is_tree(self) -> bool:
        """Whether some link hangs from another than the link before it."""
        return any(p != i - 1 for i, p in enumerate(self.parents))

    def path(self, link: int) -> tuple[int, ...]:
        """The links from the base out to `link` (0-based, itself included), in order."""
        parents = self.parents
        out = []
        while link >= 0:
            out.append(link)
            link = parents[link]
        return tuple(reversed(out))

    @property
    def prefix(self) -> str:
        return self.name.upper()


# an inertia's smallest eigenvalue may be this much below zero, relative to its largest entry:
# rounding in exported files (double precision leaves ~1e-16), not a body that cannot exist
PSD_ROUNDING = 1e-12


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that rejects duplicate keys instead of silently keeping the last one."""


def _construct_unique_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    mapping: dict[Any, Any] = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node)
        if not isinstance(key, Hashable):
            raise yaml.constructor.ConstructorError(
                None, None, "a list or mapping used as a key", key_node.start_mark
            )
        if key in mapping:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        mapping[key] = loader.construct_object(value_node)
    return mapping


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
    _construct_unique_mapping,
)


def read_bounded(path: str | Path) -> bytes:
    """A robot description's bytes: a readable file of at most MAX_FILE_BYTES."""
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise RobotFileError(str(path), "(file)", "a readable file", exc.strerror) from None
    if len(raw) > MAX_FILE_BYTES:
        raise RobotFileError(str(path), "(file)", f"at most {MAX_FILE_BYTES} bytes", len(raw))
    return raw


def load_robot(path: str | Path, snap: bool = True) -> Robot:
    """Read and validate a robot file; raise RobotFileError naming file, field and expectation.
    With `snap`, numbers within a tolerance of an exact value are taken as it."""
    path_text = str(path)
    raw = read_bounded(path)
    try:
        text = raw.decode("utf-8")
        data = yaml.load(text, Loader=_UniqueKeyLoader)
    except UnicodeDecodeError:
        raise RobotFileError(path_text, "(file)", "UTF-8 text") from None
    except RecursionError:
        raise RobotFileError(path_text, "(yaml)", "YAML nested less deeply", "too deep") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "(yaml)"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise RobotFileError(path_text, where, "valid YAML", problem) from None
    return parse_robot(data, path_text, hashlib.sha256(raw).hexdigest(), snap)


def parse_robot(data: object, path: str, sha256: str = "", snap: bool = True) -> Robot:
    """Validate already-loaded YAML data (a mapping) into a Robot; with `snap`, numbers
    within a tolerance of an exact value are taken as it (derive/model/snapping.py) and the
    robot records them."""
    fields = _Fields(path, snapping.SnapLog(snap))
    top = fields.mapping(data, "", _TOP_KEYS)
    name = top["name"]
    if not isinstance(name, str) or not _C_IDENTIFIER.fullmatch(name) or name in C_KEYWORDS:
        fields.fail("name", "a C identifier of at most 32 characters (letters, digits, _)", name)
    if keyword.iskeyword(name):
        fields.fail("name", "a name that is not a Python keyword", name)
    convention = top["convention"]
    if convention not in ("standard", "modified"):
        fields.fail("convention", "'standard' or 'modified'", convention)
    links_data = top["links"]
    if not isinstance(links_data, list) or not 1 <= len(links_data) <= MAX_LINKS:
        got = f"{len(links_data)} links" if isinstance(links_data, list) else None
        fields.fail("links", f"a list of 1 to {MAX_LINKS} links", got or _type_name(links_data))
    links = tuple(
        fields.link(item, f"links[{i}]", i, convention) for i, item in enumerate(links_data)
    )
    description = top.get("description", "")
    if not isinstance(description, str):
        fields.fail("description", "a string", description)
    if "source" in top and not isinstance(top["source"], str):
        fields.fail("source", "a string (citation of the data)", top["source"])
    frames = fields.frames(top.get("frames"), len(links))
    robot = Robot(
        name=name,
        convention=convention,
        gravity=fields.vector(top["gravity"], "gravity", 3, "length"),
        links=links,
        base=fields.placement(top.get("base"), "base"),
        tool=fields.placement(top.get("tool"), "tool"),
        description=description,
        source_path=path,
        source_sha256=sha256,
        frames=frames,
    )
    if not fields.snap.snaps:
        return robot
    try:
        written: Robot | None = parse_robot(data, path, sha256, snap=False)
    except RobotFileError:
        written = None  # the numbers as written do not make a valid robot (a point mass's)
    return dataclasses.replace(robot, snapped=snapping.report(robot, written, fields.snap.snaps))


def select_frames(robot: Robot, names: Sequence[str] | None, option: str) -> Robot:
    """The robot with only the named frames (all with None); RobotFileError naming `option`
    for a name the robot has not."""
    if names is None:
        return robot
    known = {f.name: f for f in robot.frames}
    for name in names:
        if name not in known:
            have = ", ".join(known) or "none"
            raise RobotFileError(
                robot.source_path, option, f"a frame of the robot file (it has: {have})", name
            )
    return dataclasses.replace(robot, frames=tuple(known[name] for name in dict.fromkeys(names)))


def _type_name(value: object) -> str:
    return "nothing" if value is None else f"a {type(value).__name__}"


# The largest number a robot file may hold: the float build's literals stop at FLT_MAX
# (3.4e38; a larger one does not compile) and its models multiply lengths and masses.
MAX_MAGNITUDE = 1e30


class _Fields:
    """Field-by-field validation with errors that carry the file and the field path."""

    def __init__(self, path: str, snap: snapping.SnapLog | None = None) -> None:
        self.path = path
        self.snap = snap or snapping.SnapLog(False)

    def geometry_angle(self, value: object, field: str) -> sp.Expr:
        """An angle of the geometry (a twist, an offset, an rpy), a multiple of 15 degrees
        when within snapping.ANGLE of one."""
        result = self.scalar(value, field, "angle")
        k = snapping.nearest_step(float(result))
        if self.snap.angle_step(k, float(result - k * sp.pi / 12), field, str(value)):
            return k * sp.pi / 12
        return result

    def geometry_length(self, value: object, field: str) -> sp.Expr:
        """A length of the geometry, 0 when below snapping.LENGTH."""
        result = self.scalar(value, field, "length")
        if self.snap.zero(float(result), snapping.LENGTH, field, str(value)):
            return sp.Integer(0)
        return result

    def fail(self, field: str, expected: str, got: object = None) -> Any:
        raise RobotFileError(self.path, field or "(top level)", expected, got)

    def mapping(self, data: object, field: str, keys: dict[str, bool]) -> dict[str, Any]:
        if not isinstance(data, dict):
            self.fail(field, "a mapping", _type_name(data))
        assert isinstance(data, dict)
        for key in data:
            if key not in keys:
                allowed = ", ".join(keys)
                self.fail(
                    _join(field, _key_text(key)), f"a known key (one of: {allowed})", "unknown key"
                )
        for key, required in keys.items():
            if required and key not in data:
                self.fail(_join(field, key), "this required field", "nothing")
        return data

    def scalar(self, value: object, field: str, kind: str) -> sp.Expr:
        """An exact number; `kind` is 'angle', 'length' or 'number' (degrees only for angles)."""
        what = {
            "angle": "an angle (radians, or an expression such as 'pi/2' or '-90deg')",
            "length": "a number (metres or SI units; expressions such as '0.1/2' allowed)",
            "number": "a number",
        }[kind]
        if isinstance(value, bool) or value is None:
            self.fail(field, what, _type_name(value))
        try:
            if isinstance(value, str) and kind != "angle" and parse_expression(value).uses_degrees:
                self.fail(field, what + " without 'deg'", value)
            result = exact_from_yaml(value)
        except ExpressionError as exc:
            self.fail(field, f"{what} ({exc})", value)
        if abs(result) > MAX_MAGNITUDE:
            self.fail(field, f"{what} of magnitude at most 1e30", value)
        return result

    def nonnegative(self, value: object, field: str) -> sp.Expr:
        result = self.scalar(value, field, "number")
        if result < 0:
            self.fail(field, "a number >= 0", value)
        return result

    def positive(self, value: object, field: str) -> sp.Expr:
        result = self.scalar(value, field, "number")
        if not result > 0:
            self.fail(field, "a number > 0", value)
        return result

    def vector(self, value: object, field: str, size: int, kind: str) -> tuple[sp.Expr, ...]:
        if not isinstance(value, list) or len(value) != size:
            self.fail(field, f"a list of {size} numbers", value)
        assert isinstance(value, list)
        return tuple(self.scalar(v, f"{field}[{i}]", kind) for i, v in enumerate(value))

    def placement(self, value: object, field: str) -> Placement:
        if value is None:
            return IDENTITY
        data = self.mapping(value, field, _TRANSFORM_KEYS)
        zero = [0, 0, 0]
        # shapes and values validated first, then each number snapped
        self.vector(data.get("xyz", zero), f"{field}.xyz", 3, "length")
        self.vector(data.get("rpy", zero), f"{field}.rpy", 3, "angle")
        xyz = tuple(
            self.geometry_length(v, f"{field}.xyz[{i}]")
            for i, v in enumerate(data.get("xyz", zero))
        )
        rpy = tuple(
            self.geometry_angle(v, f"{field}.rpy[{i}]") for i, v in enumerate(data.get("rpy", zero))
        )
        return Placement((xyz[0], xyz[1], xyz[2]), (rpy[0], rpy[1], rpy[2]))

    def frames(self, value: object, n: int) -> tuple[NamedFrame, ...]:
        """`frames: {name: {link: k, xyz: [...], rpy: [...]}}`: frames fixed to links 1..n."""
        if value is None:
            return ()
        if not isinstance(value, dict):
            self.fail("frames", "a mapping of frame names to {link, xyz, rpy}", _type_name(value))
        assert isinstance(value, dict)
        out = []
        for name, item in value.items():
            field = _join("frames", _key_text(name))
            if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_]{1,64}", name, re.ASCII):
                self.fail(field, "a frame name of at most 64 letters, digits or _", name)
            data = self.mapping(item, field, _FRAME_KEYS)
            link = data["link"]
            if isinstance(link, bool) or not isinstance(link, int) or not 1 <= link <= n:
                self.fail(
                    f"{field}.link",
                    f"the number of the link it is fixed to, 1 to {n} (a frame on the base "
                    "does not move)",
                    link,
                )
            placement = self.placement({k: v for k, v in data.items() if k != "link"}, field)
            out.append(NamedFrame(name, link, placement))
        return tuple(out)

    def link(self, value: object, field: str, index: int, convention: str) -> Link:
        data = self.mapping(value, field, _LINK_KEYS)
        parent = self._parent(data, field, index, convention)
        joint = data["joint"]
        if joint not in ("revolute", "prismatic"):
            self.fail(f"{field}.joint", "'revolute' or 'prismatic'", joint)
        continuous = data.get("continuous", False)
        if not isinstance(continuous, bool):
            self.fail(f"{field}.continuous", "true or false", _type_name(continuous))
        if continuous and joint != "revolute":
            self.fail(f"{field}.continuous", "true only for a revolute joint", joint)
        if continuous:
            if "limits" in data:
                self.fail(
                    f"{field}.limits",
                    "no limits for a continuous joint (it turns freely; [-pi, pi] is its range)",
                    data["limits"],
                )
            limits = (-sp.pi, sp.pi)
        else:
            if "limits" not in data:
                self.fail(f"{field}.limits", "this required field", "nothing")
            limit_kind = "angle" if joint == "revolute" else "length"
            limits = self.vector(data["limits"], f"{field}.limits", 2, limit_kind)
            if not limits[0] < limits[1]:
                self.fail(f"{field}.limits", "[lower, upper] with lower < upper", data["limits"])
        mass = self.nonnegative(data["mass"], f"{field}.mass")
        inertia = self._snapped_inertia(
            self.vector(data["inertia"], f"{field}.inertia", 6, "number"),
            data["inertia"],
            field,
            mass,
        )
        self._check_inertia(inertia, f"{field}.inertia")
        reason = data.get("unphysical_inertia")
        if reason is not None and not (isinstance(reason, str) and reason.strip()):
            self.fail(
                f"{field}.unphysical_inertia",
                "a non-empty string: why published inertia data that no rigid body has is kept",
                reason,
            )
        if reason is None:
            self._check_triangle_inequality(inertia, f"{field}.inertia")
        return Link(
            joint=joint,
            a=self.geometry_length(data["a"], f"{field}.a"),
            alpha=self.geometry_angle(data["alpha"], f"{field}.alpha"),
            d=self.geometry_length(data["d"], f"{field}.d"),
            theta=self.geometry_angle(data["theta"], f"{field}.theta"),
            limits=(limits[0], limits[1]),
            mass=mass,
            com=self._snapped_com(data["com"], f"{field}.com"),
            inertia=inertia,
            motor_inertia=self.nonnegative(data["motor_inertia"], f"{field}.motor_inertia"),
            viscous=self.nonnegative(data.get("viscous", 0), f"{field}.viscous"),
            coulomb=self.nonnegative(data.get("coulomb", 0), f"{field}.coulomb"),
            torque_limit=self.positive(data["torque_limit"], f"{field}.torque_limit")
            if "torque_limit" in data
            else None,
            continuous=continuous,
            parent=parent,
            gamma=self.geometry_angle(data.get("gamma", 0), f"{field}.gamma"),
            b=self.geometry_length(data.get("b", 0), f"{field}.b"),
        )

    def _parent(self, data: dict[str, Any], field: str, index: int, convention: str) -> int | None:
        """A tree's `parent` (0 the base, k link k, at most the link before this one) as an
        index (-1 the base), None for the link before; `parent`, `gamma` and `b` are
        Khalil-Kleinfinger's, so they need the modified convention."""
        tree_keys = [key for key in ("parent", "gamma", "b") if key in data]
        if tree_keys and convention != "modified":
            self.fail(
                f"{field}.{tree_keys[0]}",
                "convention: modified (a tree's parent, gamma and b are Khalil-Kleinfinger's "
                "modified DH)",
                data[tree_keys[0]],
            )
        if "parent" not in data:
            return None
        parent = data["parent"]
        if isinstance(parent, bool) or not isinstance(parent, int) or not 0 <= parent <= index:
            earlier = (
                f"the number of an earlier link it hangs from (1 to {index}) or 0 for the base"
            )
            self.fail(
                f"{field}.parent",
                earlier if index else "0, the base (the first link hangs from it)",
                parent,
            )
        return None if parent == index else parent - 1

    def _snapped_com(self, value: object, field: str) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
        self.vector(value, field, 3, "length")  # its shape and values validated first
        assert isinstance(value, list)
        x, y, z = (self.geometry_length(v, f"{field}[{i}]") for i, v in enumerate(value))
        return x, y, z

    def _snapped_inertia(
        self, inertia: tuple[sp.Expr, ...], written: object, field: str, mass: sp.Expr
    ) -> tuple[sp.Expr, ...]:
        """Moments and products below mass * snapping.GYRATION^2 (a point mass's rounding)
        are 0, and so are products below snapping.INERTIA_PRODUCT of the largest moment."""
        assert isinstance(written, list)
        out = list(inertia)
        point = float(mass) * snapping.GYRATION**2
        for i in (0, 1, 2):
            if self.snap.zero(float(inertia[i]), point, f"{field}.inertia[{i}]", str(written[i])):
                out[i] = sp.Integer(0)
        scale = float(max(abs(v) for v in out[:3]))
        for i in (3, 4, 5):
            limit = max(snapping.INERTIA_PRODUCT * scale, point)
            if self.snap.zero(float(inertia[i]), limit, f"{field}.inertia[{i}]", str(written[i])):
                out[i] = sp.Integer(0)
        return tuple(out)

    def _check_inertia(self, inertia: tuple[sp.Expr, ...], field: str) -> None:
        """Positive semi-definite, to rounding: exported files carry eigenvalues such as -1e-33
        beside 0.35, which are accepted (and kept as written)."""
        xx, yy, zz, xy, xz, yz = inertia
        matrix = sp.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        # Sylvester's criterion for positive semi-definiteness: all principal minors >= 0.
        minors = [xx, yy, zz, xx * yy - xy**2, xx * zz - xz**2, yy * zz - yz**2, matrix.det()]
        if all(m >= 0 for m in minors):
            return
        scale = max(abs(v) for v in inertia)
        # scaled exactly first, so that no magnitude overflows a float
        scaled = np.array([[float(v / scale) for v in row] for row in matrix.tolist()])
        if np.linalg.eigvalsh(scaled)[0] < -PSD_ROUNDING:
            self.fail(
                field, "a positive semi-definite inertia [xx, yy, zz, xy, xz, yz]", list(inertia)
            )

    def _check_triangle_inequality(self, inertia: tuple[sp.Expr, ...], field: str) -> None:
        """Every principal moment of a rigid body is at most the sum of the other two
        (I_zz = sum m (x^2 + y^2) <= I_xx + I_yy = sum m (x^2 + y^2 + 2 z^2), and cyclically)."""
        scale = max(abs(v) for v in inertia)
        if scale == 0:
            return
        # scaled exactly first, so that no magnitude overflows a float
        xx, yy, zz, xy, xz, yz = (float(v / scale) for v in inertia)
        moments = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
        slack = 1e-9 * float(np.abs(moments).max())  # equality (a lamina or a rod) is physical
        if moments[2] > moments[0] + moments[1] + slack:
            # the scale exactly, so that a huge one times a zero moment is not inf * 0
            principal = ", ".join(f"{float(sp.Float(m) * scale):.6g}" for m in moments)
            self.fail(
                field,
                "principal moments each at most the sum of the other two (the triangle "
                f"inequality of rigid bodies; principal moments here {principal}), or the link "
                "key unphysical_inertia: <why the published data is kept>",
                list(inertia),
            )


def _key_text(key: object) -> str:
    """A key as shown in a field path: plain when it is an identifier, else its repr (so a
    newline in a key cannot split the one-line error)."""
    text = str(key)
    return text if re.fullmatch(r"\w+", text, re.ASCII) else repr(key)


def _join(field: str, key: str) -> str:
    return f"{field}.{key}" if field else key
