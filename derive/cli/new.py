"""`dhgen new NAME`: write a commented template robot file (a planar arm) to edit."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from derive.errors import RobotFileError
from derive.model.robot import parse_robot

DESCRIPTION = """\
Write a template robot file to start from: a planar arm of N revolute joints (0.3 m links,
1 kg each, in a vertical plane) with every field explained in comments: units, the DH
convention, joint offsets, limits, inertias. It is a valid robot: `dhgen generate` accepts
it as it is. Edit the numbers, then generate. An existing file is never overwritten.
"""

EPILOG = """\
examples:
  dhgen new my_arm                        writes robots/my_arm.yaml (2 joints)
  dhgen new scara --joints 3 --out scara.yaml
  dhgen generate robots/my_arm.yaml --only fk,jacobian0   then try it
"""

MAX_JOINTS = 6
LINK_LENGTH = "0.3"

HEADER = """\
# {name}.yaml: a robot description for dhgen (written by `dhgen new`; edit it).
#
# Units: lengths in metres, masses in kg, inertias in kg m^2, torques in N m (N for a
# prismatic joint). Angles are radians unless written with deg: 0.5, pi/2, -90deg, 2*pi/3.
# Numbers are exact (0.3 is 3/10, pi/2 is pi/2): expressions may use + - * / ( ) pi deg.
# Generate:  dhgen generate robots/{name}.yaml      describe:  dhgen info robots/{name}.yaml

# A C identifier (letters, digits, _; at most 32 characters): every generated symbol starts
# with it ({name}_fk, {prefix}_NQ, ...) and the files are named after it.
name: {name_yaml}
description: a {n}-joint planar arm (template)   # optional, free text
source: dhgen new template                       # optional: where the numbers come from

# Denavit-Hartenberg convention of the table below:
#   standard (Craig's "distal", Paul):  link i = Rz(theta) Tz(d) Tx(a) Rx(alpha)
#   modified (Craig's "proximal"):      link i = Rx(alpha) Tx(a) Rz(theta) Tz(d)
convention: standard

# Gravitational acceleration in the base frame (m/s^2). The joint axes of this arm are the
# base z axis, so with gravity along -y the arm moves in a vertical plane (along -z it would
# be a horizontal, SCARA-like arm with no gravity torques).
gravity: [0, -9.81, 0]

# Optional fixed transforms: base (world -> frame 0) and tool (last frame -> tool point),
# a translation xyz (m) then a rotation Rz(yaw) Ry(pitch) Rx(roll) with rpy = [roll, pitch, yaw].
base: {{xyz: [0, 0, 0], rpy: [0, 0, 0]}}
tool: {{xyz: [0, 0, 0]}}

# One entry per joint, from the base to the tool.
links:
"""

FIRST_LINK = """\
  - joint: revolute        # revolute: theta = q + theta below; prismatic: d = q + d below
    a: {a}                 # link length along x (m)
    alpha: 0               # link twist about x (rad or deg); 0: parallel joint axes
    d: 0                   # link offset along z (m)
    theta: 0               # joint angle offset (rad or deg), added to q
    limits: [-170deg, 170deg]   # [lower, upper] of q: rad or deg (m for prismatic)
    mass: 1                # kg
    com: [{com}, 0, 0]     # centre of mass in this link's frame (m); in standard DH the frame
                           # sits at the far end of the link, so half-way back is -a/2
    # inertia about the centre of mass, in the link frame axes: [xx, yy, zz, xy, xz, yz]
    # (kg m^2); positive semi-definite, each principal moment at most the sum of the other
    # two. Here a thin rod along x: yy = zz = m a^2 / 12.
    inertia: [{ixx}, {iyy}, {iyy}, 0, 0, 0]
    motor_inertia: 0.01    # rotor inertia reflected to the joint (kg m^2); 0 for none
    viscous: 0.1           # optional viscous friction (N m s/rad), default 0
    coulomb: 0             # optional Coulomb friction (N m), default 0
    torque_limit: 20       # optional actuator limit (N m); {prefix}_TORQUE_LIMIT when all have one
"""

OTHER_LINK = """\
  - joint: revolute        # joint {index}: same fields as above
    a: {a}
    alpha: 0
    d: 0
    theta: 0
    limits: [-170deg, 170deg]
    mass: 1
    com: [{com}, 0, 0]
    inertia: [{ixx}, {iyy}, {iyy}, 0, 0, 0]
    motor_inertia: 0.01
    viscous: 0.1
    torque_limit: 20
"""


def template(name: str, joints: int) -> str:
    """The text of a commented planar-arm robot file with `joints` revolute joints."""
    # a name YAML reads as something else (yes, null, ...) is quoted
    plain = yaml.safe_load(f"name: {name}") == {"name": name}
    values = {
        "name": name,
        "name_yaml": name if plain else f'"{name}"',
        "prefix": name.upper(),
        "n": joints,
        "a": LINK_LENGTH,
        "com": f"-{float(LINK_LENGTH) / 2:g}",
        "ixx": "0.0001",
        "iyy": f"{float(LINK_LENGTH) ** 2 / 12:g}",
    }
    text = HEADER.format(**values) + FIRST_LINK.format(**values)
    for index in range(2, joints + 1):
        text += OTHER_LINK.format(index=index, **values)
    return text


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("name", metavar="NAME", help="the robot's name, a C identifier")
    parser.add_argument(
        "--out", type=Path, metavar="FILE", help="where to write it (default: robots/NAME.yaml)"
    )
    parser.add_argument(
        "--joints",
        type=int,
        default=2,
        metavar="N",
        help=f"number of revolute joints, 1 to {MAX_JOINTS} (default: 2)",
    )


def _fail(message: str) -> int:
    print(f"dhgen new: error: {message}", file=sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    """Write the template; exit status 2 on a bad name or joint count or an existing file."""
    if not 1 <= args.joints <= MAX_JOINTS:
        return _fail(f"--joints: expected 1 to {MAX_JOINTS}, got {args.joints}")
    out: Path = args.out or Path("robots") / f"{args.name}.yaml"
    data = yaml.safe_load(template("x", args.joints))
    try:  # the robot loader's own checks: a C identifier, not a C or Python keyword
        parse_robot({**data, "name": args.name}, "NAME")
    except RobotFileError as exc:
        return _fail(f"NAME {args.name!r}: expected {exc.expected}")
    text = template(args.name, args.joints)
    if out.exists():
        return _fail(f"{out} already exists; not overwritten (choose another --out)")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        with out.open("x", encoding="utf-8") as handle:
            handle.write(text)
    except OSError as exc:
        return _fail(f"cannot write {out}: {exc.strerror}")
    print(f"wrote {out}: a {args.joints}-joint planar arm; edit it, then `dhgen generate {out}`")
    return 0
