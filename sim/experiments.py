"""Every controller on every reference in one batched simulation; figures and summary tables.

The robot starts on its reference (q_des(0), qd_des(0)) with a zero integral. PID-type gains are
designed on the mass-matrix diagonal at that start configuration. All experiments share one time
grid and advance together as one batch of the integrator. Deterministic: the only random draw
(the workspace cloud) is seeded.

The robot is any generated one (sim.robot), the PUMA 560 by default. The joint references (the
step, handled and raw, and the cubic) suit every robot; the thesis' Cartesian references were
placed in the PUMA's workspace and are run for the PUMA only.
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sim import plots
from sim.controllers import (
    CONTROLLERS,
    CT_OMEGA,
    INTEGRAL_ERROR,
    PID_OMEGA,
    ControllerState,
    Gains,
    controller_step,
    design_gains,
)
from sim.integrator import Control, SimConfig, SimResult, simulate
from sim.references import (
    CARTESIAN_OFFSET,
    EXP_TIME_SCALE,
    Reference,
    cartesian_reference,
    clamp_target,
    cubic_reference,
    home,
    limit_margins,
    limit_report,
    shifted_ellipse,
    slow_exponential,
    step_reference,
    thesis_ellipse,
    thesis_exponential,
    workspace_report,
)
from sim.robot import DEFAULT_ROBOT, SimRobot, max_reach, resolve

THESIS_ROBOT = DEFAULT_ROBOT  # the robot whose workspace the thesis' Cartesian paths are in
SEED = 560
WORKSPACE_POINTS = 20000
QUICK_DURATION = 3.0  # s


@dataclass(frozen=True)
class Experiment:
    """One controller on one reference."""

    controller: str
    reference: Reference

    @property
    def label(self) -> str:
        """File-name stem: reference and controller."""
        return f"{self.reference.name}_{self.controller}"


@dataclass
class Row:
    """Summary of one experiment."""

    controller: str
    reference: str
    rms_joint: float  # rad, over every joint and sample
    max_joint: float  # rad
    worst_joint: int  # 1-based joint of max_joint
    final_joint: float  # rad, largest |e| over the joints at the last sample
    rms_cartesian: float | None  # m, tool position error norm
    max_cartesian: float | None  # m
    saturated: float  # share of control samples with at least one joint at its torque limit
    crossings: str
    stop: str


@dataclass
class Outcome:
    """What a run produced."""

    rows: list[Row]
    reports: list[str]
    figures: list[Path] = field(default_factory=list)
    seconds: float = 0.0


def title_of(robot: SimRobot) -> str:
    """The robot's name in headings: the thesis' "PUMA 560", else the robot file's description."""
    return "PUMA 560" if robot.name == THESIS_ROBOT else robot.description


def build_references(
    t: np.ndarray, robot: SimRobot | None = None
) -> tuple[list[Reference], list[str]]:
    """The simulated references (handled variants first, raw step last) and the reports."""
    model = resolve(robot)
    lower, upper, prismatic = model.lower, model.upper, model.prismatic
    start, margin = home(model), limit_margins(model)
    raw_target = np.full(len(lower), 2.0)
    reports = [f"thesis step: {line}" for line in limit_report(raw_target, lower, upper, prismatic)]
    step = step_reference(t, lower, upper, start=start, margin=margin, prismatic=prismatic)
    target = clamp_target(raw_target, lower, upper, margin)
    cubic = cubic_reference(t, start, target, 0.5, 0.5 * t[-1])
    raw = step_reference(t, lower, upper, clamp=False, start=start, prismatic=prismatic)
    if model.name != THESIS_ROBOT:
        return [step, cubic, raw], reports + step.notes
    cartesian, cartesian_reports = thesis_cartesian_references(t, model)
    reports += cartesian_reports
    for ref in (step, *cartesian):
        reports += ref.notes
    return [step, cubic, *cartesian, raw], reports


def thesis_cartesian_references(
    t: np.ndarray, robot: SimRobot
) -> tuple[list[Reference], list[str]]:
    """The thesis' ellipse and exponential, shifted into the PUMA's workspace, and the reports
    on their printed and simulated forms."""
    reach = max_reach(robot)
    reports = workspace_report("thesis ellipse as printed", t, thesis_ellipse(t)[0], robot, reach)
    reports += workspace_report(
        "thesis exponential as printed", t, thesis_exponential(t)[0], robot, reach
    )
    start = home(robot)
    ellipse = cartesian_reference(
        "ellipse",
        f"thesis ellipse shifted by {CARTESIAN_OFFSET.tolist()} m, tool z along +x",
        t,
        shifted_ellipse,
        start,
        robot,
    )
    exponential = cartesian_reference(
        "exponential",
        f"thesis exponential at {EXP_TIME_SCALE:g} x speed, "
        f"shifted by {CARTESIAN_OFFSET.tolist()} m",
        t,
        slow_exponential,
        start,
        robot,
    )
    for ref in (ellipse, exponential):
        reports += workspace_report(f"{ref.name} (simulated)", t, ref.position, robot, reach)  # type: ignore[arg-type]
    return [ellipse, exponential], reports


def build_experiments(refs: list[Reference]) -> list[Experiment]:
    """Every controller on every reference but the raw step, which runs once, with PID."""
    experiments = [Experiment(c, r) for r in refs if r.name != "step_raw" for c in CONTROLLERS]
    experiments += [Experiment("pid", r) for r in refs if r.name == "step_raw"]
    return experiments


def batch_controller(
    experiments: list[Experiment], dt: float, robot: SimRobot | None = None
) -> Control:
    """A Control callback running each experiment's controller on its reference sample k."""
    model = resolve(robot)
    q_des = np.stack([e.reference.q for e in experiments], 1)
    qd_des = np.stack([e.reference.qd for e in experiments], 1)
    qdd_des = np.stack([e.reference.qdd for e in experiments], 1)
    groups = {}
    for kind in CONTROLLERS:
        index = np.array([i for i, e in enumerate(experiments) if e.controller == kind], int)
        if len(index):
            parts = [design_gains(kind, experiments[i].reference.q[0], model) for i in index]
            gains = Gains(
                np.stack([g.kp for g in parts]),
                np.stack([g.kd for g in parts]),
                np.stack([g.ki for g in parts]),
                np.stack([g.integral_limit for g in parts]),
                model.tau_max,
            )
            groups[kind] = (index, gains)
    states = {kind: ControllerState.zeros((len(ix), model.nq)) for kind, (ix, _) in groups.items()}

    def control(k: int, _t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Each controller group's step on its rows; the states persist between calls."""
        tau = np.zeros_like(q)
        for kind, (ix, gains) in groups.items():
            tau[ix], states[kind] = controller_step(
                kind,
                gains,
                states[kind],
                q[ix],
                qd[ix],
                q_des[k, ix],
                qd_des[k, ix],
                qdd_des[k, ix],
                dt,
                model,
            )
        return tau

    return control


def summarise(
    experiment: Experiment, result: SimResult, b: int, robot: SimRobot | None = None
) -> Row:
    """RMS and max errors, saturation share, limit crossings and stop reason of element b."""
    model = resolve(robot)
    ref = experiment.reference
    q = result.q[:, b]
    e = ref.q - q
    rms = float(np.sqrt(np.nanmean(e**2)))
    worst = np.nanmax(np.abs(e), axis=0)
    rms_c = max_c = None
    if ref.position is not None:
        dp = np.linalg.norm(model.tool_position(q) - ref.position, axis=-1)
        rms_c, max_c = float(np.sqrt(np.nanmean(dp**2))), float(np.nanmax(dp))
    tau_max = np.inf if model.tau_max is None else model.tau_max
    at_limit = np.abs(result.tau[:, b]) >= tau_max
    crossings = [
        f"q{j + 1} at {result.first_crossing[b, j]:.3f} s "
        f"(up to {_excursion(result.worst_excursion[b, j], model.prismatic[j])} beyond)"
        for j in range(q.shape[1])
        if np.isfinite(result.first_crossing[b, j])
    ]
    return Row(
        CONTROLLERS[experiment.controller],
        ref.name,
        rms,
        float(worst.max()),
        int(np.argmax(worst)) + 1,
        float(np.abs(e[-1]).max()),
        rms_c,
        max_c,
        float(at_limit.any(-1).mean()),
        "; ".join(crossings) or "none",
        result.stop_reason[b] or "ran to the end",
    )


def _excursion(value: float, prismatic: bool) -> str:
    """A distance beyond a joint limit: mm for a prismatic joint, deg otherwise."""
    return f"{1e3 * value:.1f} mm" if prismatic else f"{np.rad2deg(value):.1f} deg"


def _fmt(value: float | None, scale: float = 1.0) -> str:
    """Three significant digits, '-' for a missing value."""
    return "-" if value is None else f"{scale * value:.3g}"


HEADER = [
    "controller",
    "reference",
    "rms joint err (rad)",
    "max joint err (rad)",
    "worst joint",
    "final max err (rad)",
    "rms cart err (mm)",
    "max cart err (mm)",
    "saturated share",
    "limit crossings",
    "stop",
]


def table_rows(rows: list[Row]) -> list[list[str]]:
    """Rows as text cells in HEADER order."""
    return [
        [
            r.controller,
            r.reference,
            _fmt(r.rms_joint),
            _fmt(r.max_joint),
            str(r.worst_joint),
            _fmt(r.final_joint),
            _fmt(r.rms_cartesian, 1e3),
            _fmt(r.max_cartesian, 1e3),
            f"{r.saturated:.3f}",
            r.crossings,
            r.stop,
        ]
        for r in rows
    ]


def markdown(outcome: Outcome, config: SimConfig, robot: SimRobot | None = None) -> str:
    """The summary as a Markdown document: settings, table, reports."""
    model = resolve(robot)
    limits = (
        "no torque limits"
        if model.tau_max is None
        else f"torque limits {model.tau_max.tolist()} N m"
    )
    lines = [
        f"# {title_of(model)} control experiments",
        "",
        f"RK4 step {config.step * 1e3:g} ms, controller {1 / config.control_period:g} Hz "
        f"(zero-order hold), {config.duration:g} s. Gains: PID and PID + gravity "
        f"Kp = a_jj w^2, Kd = 2 a_jj w, Ki = Kp w / 10 with w = {PID_OMEGA:g} rad/s on "
        f"diag A(q_des(0)); computed torque Kp = w^2, Kd = 2 w, Ki = w^3 / 10 with "
        f"w = {CT_OMEGA:g} rad/s; integral clamp Ki ilim = {INTEGRAL_ERROR:g} rad x Kp; "
        f"{limits}.",
        "",
        "| " + " | ".join(HEADER) + " |",
        "|" + "---|" * len(HEADER),
    ]
    lines += ["| " + " | ".join(cells) + " |" for cells in table_rows(outcome.rows)]
    lines += ["", "## Reports", ""] + [f"- {line}" for line in outcome.reports]
    return "\n".join(lines) + "\n"


def write_tables(
    outcome: Outcome, config: SimConfig, out: Path, robot: SimRobot | None = None
) -> None:
    """summary.csv and summary.md in out."""
    with (out / "summary.csv").open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(HEADER)
        writer.writerows(table_rows(outcome.rows))
    (out / "summary.md").write_text(markdown(outcome, config, robot), encoding="utf-8")


def write_figures(
    experiments: list[Experiment],
    result: SimResult,
    out: Path,
    points: int,
    robot: SimRobot | None = None,
) -> list[Path]:
    """Joint, Cartesian and 3D figures of every experiment and the workspace cloud."""
    model = resolve(robot)
    figures = []
    for b, exp in enumerate(experiments):
        ref, q = exp.reference, result.q[:, b]
        title = f"{CONTROLLERS[exp.controller]}: {ref.title}"
        figures.append(
            plots.joint_tracking(ref.t, ref.q, q, title, out / f"joints_{exp.label}.png")
        )
        if ref.position is not None:
            p = model.tool_position(q)
            figures.append(
                plots.cartesian_tracking(
                    ref.t, ref.position, p, title, out / f"cartesian_{exp.label}.png"
                )
            )
            figures.append(plots.path_3d(ref.position, p, title, out / f"path3d_{exp.label}.png"))
    rng = np.random.default_rng(SEED)
    cloud = model.tool_position(rng.uniform(model.lower, model.upper, (points, model.nq)))
    t = np.linspace(0.0, 10.0, 400)
    exp_t = np.linspace(0.0, 0.8, 200)
    paths = {}
    if model.name == THESIS_ROBOT:
        paths = {
            "thesis ellipse (printed)": thesis_ellipse(t)[0],
            "thesis exponential (printed, first 0.8 s)": thesis_exponential(exp_t)[0],
            "ellipse (simulated)": shifted_ellipse(t)[0],
            "exponential (simulated)": slow_exponential(t)[0],
        }
    title = f"{title_of(model)} workspace: fk of {points} random in-limit q (seed {SEED})"
    figures.append(plots.workspace(cloud, paths, title, out / "workspace.png"))
    return figures


def run(out: Path, quick: bool = False, robot: SimRobot | None = None) -> Outcome:
    """Build, simulate, summarise and plot everything for the robot (the PUMA 560 by default);
    writes into out."""
    start = time.perf_counter()
    model = resolve(robot)
    out.mkdir(parents=True, exist_ok=True)
    config = SimConfig(duration=QUICK_DURATION if quick else 10.0)
    t = np.arange(config.updates() + 1) * config.control_period
    refs, reports = build_references(t, model)
    experiments = build_experiments(refs)
    q0 = np.stack([e.reference.q[0] for e in experiments])
    qd0 = np.stack([e.reference.qd[0] for e in experiments])
    control = batch_controller(experiments, config.control_period, model)
    result = simulate(q0, qd0, control, config, model.lower, model.upper, robot=model)
    rows = [summarise(e, result, b, model) for b, e in enumerate(experiments)]
    outcome = Outcome(rows, reports)
    points = WORKSPACE_POINTS // 10 if quick else WORKSPACE_POINTS
    outcome.figures = write_figures(experiments, result, out, points, model)
    write_tables(outcome, config, out, model)
    outcome.seconds = time.perf_counter() - start
    return outcome
