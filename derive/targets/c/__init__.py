"""The C99 target: <robot>.h/.c, the controller steps <robot>_control.h/.c, the numerical
inverse kinematics <robot>_ik_solve.h/.c and a CMakeLists.txt.
The real type is a template variable (`precision`), overridable with -D<P>_REAL=float|double."""

from __future__ import annotations

from pathlib import Path

from derive.targets.c.printer import CPrinter
from derive.targets.config import Rendered, TargetConfig

# the controller steps of control.c.jinja (their names, without the robot prefix), and the
# model functions they call
CONTROL_STEPS = ("pid_reset", "pid_step", "pid_gravity_step", "computed_torque_step")
CONTROL_NEEDS = ("gravity", "inverse_dynamics")
# the numerical inverse kinematics of ik_solve.c.jinja, and the functions it calls
IK_SOLVE = "ik_solve"
IK_SOLVE_NEEDS = ("fk", "jacobian0")

CONFIG = TargetConfig(
    "c",
    lambda robot: CPrinter(robot.prefix, f"{robot.name}_real"),
    Path(__file__).resolve().parent / "templates",
    (
        Rendered("robot.h.jinja", "c/{name}.h"),
        Rendered("robot.c.jinja", "c/{name}.c"),
        Rendered("control.h.jinja", "c/{name}_control.h", CONTROL_NEEDS),
        Rendered("control.c.jinja", "c/{name}_control.c", CONTROL_NEEDS),
        Rendered("ik_solve.h.jinja", "c/{name}_ik_solve.h", IK_SOLVE_NEEDS),
        Rendered("ik_solve.c.jinja", "c/{name}_ik_solve.c", IK_SOLVE_NEEDS),
        Rendered("CMakeLists.txt.jinja", "c/CMakeLists.txt"),
    ),
)
