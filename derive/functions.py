"""The registry of generated functions: every group of functions derived together, the
stage it belongs to and, per function, the verify module that checks it. The pipeline, the
CLI's --only, the manifest order and the harness' coverage test all read this one table.

Adding a function: its builder and its entry in its group's table (one module), a check in
the verify module it names, a line in docs/functions.md."""

from __future__ import annotations

from derive.dynamics import control_cycle, derivative_functions, discrete_step, task_space
from derive.dynamics import functions as dynamics
from derive.inverse import functions as inverse
from derive.kinematics import functions as kinematics
from derive.kinematics import jacobian_rates
from derive.model.robot import Robot
from derive.spec import Declared, Group

GROUPS: tuple[Group, ...] = (
    kinematics.GROUP,
    jacobian_rates.GROUP,
    inverse.GROUP,
    *dynamics.GROUPS,
    *derivative_functions.GROUPS,
    task_space.GROUP,
    discrete_step.GROUP,
    control_cycle.GROUP,
)
# the stages in the order the generated files list their functions
STAGES: tuple[str, ...] = tuple(dict.fromkeys(g.stage for g in GROUPS))
# every function, by stage, in the order the generated files list them
FUNCTIONS: tuple[Declared, ...] = (
    *kinematics.GROUP.functions,
    *jacobian_rates.GROUP.functions,
    *inverse.GROUP.functions,
    *dynamics.FUNCTIONS,
    *(f for g in derivative_functions.GROUPS for f in g.functions),
    *task_space.GROUP.functions,
    *discrete_step.GROUP.functions,
    *control_cycle.GROUP.functions,
)
FUNCTION_NAMES: tuple[str, ...] = tuple(f.name for f in FUNCTIONS)
GROUP_OF: dict[str, Group] = {name: g for g in GROUPS for name in g.names}


def skipped(robot: Robot) -> list[str]:
    """Functions not generated for this robot, with the reason (printed, not an error)."""
    return inverse.skipped(robot) + task_space.skipped(robot)
