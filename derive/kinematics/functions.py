"""The kinematic functions of a robot as function specs, each in its cheapest exact form."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Sequence

import sympy as sp

from derive.kinematics import chain as kin
from derive.model.robot import Robot
from derive.optimise.cse import OptimizedFunction, cheapest, optimize
from derive.optimise.node_count import affordable, inlined_size
from derive.optimise.substitution import Namer
from derive.spec import Arg, Declared, FunctionSpec, Group, Guard, Output, flat, joint_input


def kinematic_functions(
    robot: Robot, wanted: frozenset[str] | None = None
) -> list[OptimizedFunction]:
    """fk, link_transforms, link_frames, jacobian0, jacobianN, fk_pose, fk_pose_jacobian (those
    in `wanted` when it is given).

    Each is derived in several exact forms and the cheapest after CSE is kept (its `form` is
    recorded in the manifest): "merged" walks the chain with rotations about parallel axes
    combined (cos/sin of q2+q3 from those of q2 and q3), "summed" likewise but with cos and
    sin of the summed angle itself, "walked" applies each elementary factor in turn,
    "plain" multiplies full 4x4 DH matrices (the baseline), "backward" computes the tool-frame
    Jacobian from the tool back to the base.
    """
    k = _Kinematics(robot)
    made = [
        cheapest(functools.partial(build, k), tuple(v for v in variants if v not in k.skipped))
        for name, (build, variants) in _BUILDERS.items()
        if wanted is None or name in wanted
    ]
    forms = {f.spec.name: f.spec.form for f in made}
    return made + frame_functions(robot, wanted, forms)


# the functions every named frame gets (fk_<frame>, ...), made when the function itself is
FRAME_FUNCTIONS = ("fk", "jacobian0", "jacobianN")


def frame_functions(
    robot: Robot, wanted: frozenset[str] | None, forms: dict[str, str] | None = None
) -> list[OptimizedFunction]:
    """fk, jacobian0 and jacobianN of each named frame (those whose function is in `wanted`):
    the functions of the chain up to the frame's link with the frame as its tool, taking the
    whole q (the Jacobians' columns of the joints after the link are zero). Each is tried in
    the form its function won in (`forms`), when that form applies to the shorter chain; in
    every form otherwise."""
    made = []
    q = joint_input(robot)
    for frame in robot.frames:
        head = dataclasses.replace(
            robot, links=robot.links[: frame.link], tool=frame.placement, frames=(), urdf=None
        )
        k = _Kinematics(head)
        k.ops_of = _baseline_ops(q, False)  # the plain-chain baseline is the tool's alone
        for base in FRAME_FUNCTIONS:
            if wanted is not None and base not in wanted:
                continue
            build, variants = _BUILDERS[base]
            framed = functools.partial(_framed, build, k, q, frame.name)
            tried = tuple(v for v in variants if v not in k.skipped)
            won = (forms or {}).get(base)
            made.append(cheapest(framed, (won,) if won in tried else tried))
    return made


def _columns(numbers: Sequence[int]) -> str:
    """1-based column numbers as ranges: [3, 4, 5, 7] -> '3..5, 7'."""
    runs: list[list[int]] = []
    for k in numbers:
        if runs and k == runs[-1][-1] + 1:
            runs[-1].append(k)
        else:
            runs.append([k])
    return ", ".join(f"{r[0]}..{r[-1]}" if len(r) > 1 else str(r[0]) for r in runs)


_FRAME_SUMMARIES = {
    "fk": "pose of frame {frame} in the world frame",
    "jacobian0": "geometric Jacobian of frame {frame} in the world frame",
    "jacobianN": "geometric Jacobian of frame {frame} in its own axes",
}


def _framed(
    build: Callable[[_Kinematics, str], FunctionSpec],
    k: _Kinematics,
    q: Arg,
    frame: str,
    variant: str,
) -> FunctionSpec:
    """A function of the chain up to a frame's link as that frame's function of the whole q."""
    spec = build(k, variant)
    n, m = len(q.symbols), k.n
    still = _still_joints(k.robot, n)
    outputs = []
    for out in spec.outputs:
        if out.shape == (6, m):  # a Jacobian: zero columns for the joints after the link
            rows = [out.exprs[r * m : (r + 1) * m] + (sp.Integer(0),) * (n - m) for r in range(6)]
            out = dataclasses.replace(
                out, shape=(6, n), exprs=sum(rows, ()), doc=f"6x{n} row-major"
            )
        outputs.append(out)
    return dataclasses.replace(
        spec,
        name=f"{spec.name}_{frame}",
        summary=_FRAME_SUMMARIES[spec.name].format(frame=frame),
        details=(
            f"As {spec.name}, for the named frame {frame} (fixed to link {m}) in place of the "
            "tool.",
            *(
                (f"Columns {_columns(still)} are zero: those joints do not move the frame.",)
                if still and spec.name != "fk"
                else ()
            ),
        ),
        inputs=(q,),
        outputs=tuple(outputs),
        baseline_ops=None,
        record=(("frame", frame), ("frame_of", spec.name)),
    )


def kinematic_specs(robot: Robot, names: Sequence[str], variant: str) -> dict[str, FunctionSpec]:
    """Kinematic functions in one form, as `cheapest` optimises them (the control cycle's
    model pairs fk and jacobian0 of one chain); the chains are walked once for all."""
    k = _Kinematics(robot)
    return {
        name: dataclasses.replace(_BUILDERS[name][0](k, variant), form=variant, prefactor=True)
        for name in names
    }


class _Kinematics:
    """The chains every kinematic form walks, derived once per robot, and the baselines' op
    counter."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.q = joint_input(robot)
        self.n = robot.n
        self.namer = Namer("_kc")
        substituted = kin.walk_chain(robot, self.q.symbols, merge_parallel=False, name=self.namer)
        # the chains on trees only where they may be within the budget: their size known from
        # the substituted chain's (building them alone runs away on long general chains)
        trees = inlined_size(_chain_entries(substituted), self.namer.definitions) <= TREE_BUDGET
        self.plain = _plain_chain(robot, self.q.symbols) if trees else None
        self.chains = {}
        if self.plain is not None:
            self.chains = {
                "merged": kin.walk_chain(robot, self.q.symbols, merge_parallel=True),
                "summed": kin.walk_chain(
                    robot, self.q.symbols, merge_parallel=True, direct_sums=True
                ),
                "walked": kin.walk_chain(robot, self.q.symbols, merge_parallel=False),
                "plain": self.plain.chain,
            }
        self.chains["substituted"] = substituted
        # not tried: a chain with the same expressions as an earlier one (merged, summed and
        # walked coincide when no two consecutive axes are parallel), which would only repeat
        # its CSE, and a chain on sympy trees over the expression-size budget
        chains = list(self.chains.items())
        over = {
            name
            for name in ("merged", "summed", "walked", "plain")
            if name not in self.chains
            or not affordable(_chain_entries(self.chains[name]), TREE_BUDGET)
        }
        if "plain" in over:
            over.add("backward")  # the tool-frame recursion on trees grows alike
        repeated = {
            name for i, (name, chain) in enumerate(chains) if any(chain == c for _, c in chains[:i])
        }
        self.skipped = frozenset(over | repeated)
        self.ops_of = _baseline_ops(self.q, "plain" not in over)

    def definitions(self, variant: str) -> tuple[tuple[sp.Symbol, sp.Expr], ...]:
        """The named entries a variant's expressions use (the substituted chain's)."""
        return tuple(self.namer.definitions) if variant == "substituted" else ()


# The chains on sympy trees are tried only when their frames, written out as trees, have at
# most this many nodes: textbook tables stay far below, general twists far above, where the
# substituted chain wins and the trees' CSE only costs time.
TREE_BUDGET = 50_000


def _chain_entries(chain: kin.Chain) -> list[sp.Expr]:
    return [e for R, p in (*chain.frames, chain.tool) for e in (*R, *p)]


def _fk(k: _Kinematics, merge: str) -> FunctionSpec:
    R, p = k.chains[merge].tool
    return FunctionSpec(
        "fk",
        "forward kinematics: pose of the tool in the world frame",
        (f"T = base * {_branch(k.robot)} * tool, a 4x4 homogeneous transform.",),
        (k.q,),
        (Output("T", (4, 4), flat(kin.homogeneous(R, p)), "tool pose, 4x4 row-major"),),
        definitions=k.definitions(merge),
        baseline_ops=k.ops_of("fk", (flat(k.plain.tool_T),)) if k.plain else None,
    )


def _still_joints(robot: Robot, n: int) -> list[int]:
    """The joints 1..n that do not move the robot's last link: those after it (a named
    frame's chain, cut at its link) and those on other branches of a tree."""
    moving = set(robot.path(robot.n - 1))
    return [j + 1 for j in range(n) if j not in moving]


def _still(robot: Robot) -> tuple[str, ...]:
    """A tree's note on the Jacobian columns of the joints on other branches than the tool's."""
    still = _still_joints(robot, robot.n)
    if not still:
        return ()
    return (
        f"Columns {_columns(still)} are zero: those joints, on other branches, do not move it.",
    )


def _branch(robot: Robot) -> str:
    """The product of link transforms that places the last link: all of a chain's, one
    branch's of a tree."""
    if not robot.is_tree:
        return "T(0,1)(q1) * ... * T(n-1,n)(qn)"
    links = [j + 1 for j in robot.path(robot.n - 1)]  # each hangs from the one before it
    return " * ".join(f"T({a},{b})(q{b})" for a, b in zip([0, *links[:-1]], links, strict=True))


def _link_frames(k: _Kinematics, merge: str) -> FunctionSpec:
    exprs = sum((flat(kin.homogeneous(R, p)) for R, p in k.chains[merge].frames), ())
    return FunctionSpec(
        "link_frames",
        "every link frame in the world frame",
        (
            "F[16*i .. 16*i+15] is base * T(0,1) * ... * T(i,i+1), frame i+1 (tool excluded)"
            + (", the product along link i+1's branch of the tree." if k.robot.is_tree else "."),
        ),
        (k.q,),
        (Output("F", (k.n, 4, 4), exprs, f"{k.n} 4x4 row-major frames"),),
        definitions=k.definitions(merge),
    )


def _jacobian0(k: _Kinematics, merge: str) -> FunctionSpec:
    J = kin.jacobian_world(k.chains[merge])
    return FunctionSpec(
        "jacobian0",
        "geometric Jacobian in the world (base) frame, 0Jn",
        (
            "Rows [v; w]: v the linear velocity of the tool origin, w the angular velocity,",
            "both in the world frame: [v; w] = J qd.",
            *_still(k.robot),
        ),
        (k.q,),
        (Output("J", (6, k.n), flat(J), f"6x{k.n} row-major"),),
        definitions=k.definitions(merge),
        baseline_ops=(
            k.ops_of("jacobian0", (flat(kin.jacobian_world(k.plain.chain)),)) if k.plain else None
        ),
    )


def _jacobian_n(k: _Kinematics, variant: str) -> FunctionSpec:
    if variant == "backward":
        J = kin.jacobian_tool_backward(k.robot, k.q.symbols)
    else:
        J = kin.jacobian_tool_rotated(k.chains[variant])
    return FunctionSpec(
        "jacobianN",
        "geometric Jacobian in the tool frame, nJn",
        (
            "Rows [v; w]: the tool origin's linear and angular velocity in the tool frame.",
            *_still(k.robot),
        ),
        (k.q,),
        (Output("J", (6, k.n), flat(J), f"6x{k.n} row-major"),),
        definitions=k.definitions(variant),
    )


def _fk_pose(k: _Kinematics, merge: str) -> FunctionSpec:
    R, p = k.chains[merge].tool
    return FunctionSpec(
        "fk_pose",
        "tool position and roll-pitch-yaw angles",
        (
            "x = (x, y, z, roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll),",
            "pitch in [-pi/2, pi/2]; at pitch = +-pi/2 yaw is 0 and roll takes the rest.",
        ),
        (k.q,),
        (Output("x", (6,), (*p, *kin.rpy_angles(R)), "position (m) then angles (rad)"),),
        definitions=k.definitions(merge),
    )


def _fk_pose_jacobian(k: _Kinematics, merge: str) -> FunctionSpec:
    chain = k.chains[merge]
    R = chain.tool[0]
    Ja = kin.analytic_jacobian(R, kin.jacobian_world(chain))
    guard = Guard(
        kin.rpy_cos_pitch_squared(R),
        "E_SINGULAR",
        "SINGULAR_TOL",
        "cos(pitch)^2 below tolerance: roll-pitch-yaw singularity (pitch = +-pi/2)",
    )
    return FunctionSpec(
        "fk_pose_jacobian",
        "analytic Jacobian d(x, y, z, roll, pitch, yaw)/dq (thesis eq. 3.4)",
        (
            "Rows as in fk_pose. Singular where cos(pitch) = 0: the status is then",
            "E_SINGULAR and Ja is zero.",
            *_still(k.robot),
        ),
        (k.q,),
        (Output("Ja", (6, k.n), flat(Ja), f"6x{k.n} row-major"),),
        guards=(guard,),
        definitions=k.definitions(merge),
    )


def _link_transforms(k: _Kinematics, _: str) -> FunctionSpec:
    T: tuple[sp.Expr, ...] = ()
    Tinv: tuple[sp.Expr, ...] = ()
    for i in range(k.n):
        T += flat(kin.homogeneous(*kin.link_transform(k.robot, k.q.symbols, i)))
        Tinv += flat(kin.homogeneous(*kin.link_transform_inverse(k.robot, k.q.symbols, i)))
    return FunctionSpec(
        "link_transforms",
        "the elementary DH transforms T(i-1,i) and their inverses",
        (
            f"T[16*i ..] is T(i,i+1) of the {k.robot.convention} DH convention; Tinv its inverse."
            if not k.robot.is_tree
            else "T[16*i ..] is T(parent, i+1), Khalil-Kleinfinger's modified DH from the frame "
            "of the link that link i+1 hangs from; Tinv its inverse.",
        ),
        (k.q,),
        (
            Output("T", (k.n, 4, 4), T, f"{k.n} 4x4 row-major transforms"),
            Output("Tinv", (k.n, 4, 4), Tinv, f"{k.n} 4x4 row-major inverses"),
        ),
    )


# each function's builder and the forms it is tried in (the chains of _Kinematics, and for
# jacobianN also the backward recursion)
_SOURCES = ("merged", "summed", "walked", "plain", "substituted")
_BUILDERS: dict[str, tuple[Callable[[_Kinematics, str], FunctionSpec], tuple[str, ...]]] = {
    "fk": (_fk, _SOURCES),
    "link_transforms": (_link_transforms, ("elementary",)),
    "link_frames": (_link_frames, _SOURCES),
    "jacobian0": (_jacobian0, _SOURCES),
    "jacobianN": (_jacobian_n, (*_SOURCES, "backward")),
    "fk_pose": (_fk_pose, _SOURCES),
    "fk_pose_jacobian": (_fk_pose_jacobian, _SOURCES),
}


class _PlainChain:
    """The plain chain product with full 4x4 DH matrices: the baseline for op counts."""

    def __init__(self, tool_T: sp.Matrix, chain: kin.Chain) -> None:
        self.tool_T = tool_T
        self.chain = chain


def _plain_chain(robot: Robot, q: Sequence[sp.Symbol]) -> _PlainChain:
    def matrix_of(ops: list[kin.ElementaryOp]) -> sp.Matrix:
        M = sp.eye(4)
        for op in ops:
            E = sp.eye(4)
            if op.kind in ("tx", "ty", "tz"):
                E[{"tx": 0, "ty": 1, "tz": 2}[op.kind], 3] = op.value
            else:
                E[:3, :3] = kin.rotation(op.kind, sp.cos(op.value), sp.sin(op.value))
            M = M * E
        return M

    base = matrix_of(kin.placement_ops(robot.base))
    frames, axes = [], []
    world: list[sp.Matrix] = []
    for ops, parent in zip(kin.link_ops(robot, q), robot.parents, strict=True):
        before = base if parent < 0 else world[parent]
        T = before * matrix_of(ops)
        frame = before if robot.convention == "standard" else T
        revolute = any(op.joint is not None and op.kind == "rz" for op in ops)
        axes.append(kin.Axis(frame[:3, 2], frame[:3, 3], revolute))
        frames.append((T[:3, :3], T[:3, 3]))
        world.append(T)
    tool = world[-1] * matrix_of(kin.placement_ops(robot.tool))
    chain = kin.Chain(
        tuple(frames), (tool[:3, :3], tool[:3, 3]), tuple(axes), robot.path(robot.n - 1)
    )
    return _PlainChain(tool, chain)


def _baseline_ops(
    q: Arg, enabled: bool
) -> Callable[[str, tuple[tuple[sp.Expr, ...], ...]], dict[str, int] | None]:
    """The op counter of the baselines: each function's is counted once, not once per form;
    none when the plain chain is over the expression-size budget."""
    counted: dict[str, dict[str, int]] = {}

    def ops_of(name: str, outputs: tuple[tuple[sp.Expr, ...], ...]) -> dict[str, int] | None:
        if not enabled:
            return None
        if name not in counted:
            spec = FunctionSpec(
                name,
                "",
                (),
                (q,),
                tuple(Output(f"o{i}", (len(o),), o, "") for i, o in enumerate(outputs)),
            )
            counted[name] = optimize(spec).ops
        return counted[name]

    return ops_of


def _build(
    robot: Robot, made: Sequence[OptimizedFunction], wanted: frozenset[str] | None
) -> list[OptimizedFunction]:
    return kinematic_functions(robot, wanted)


GROUP = Group(
    "kinematics",
    "kinematics",
    tuple(Declared(name, "checks") for name in _BUILDERS),
    _build,
)
