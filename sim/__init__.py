"""Closed-loop simulation of a robot arm on its generated numpy model (thesis chapter 5).

Modules: robot (the generated model found by name, limits, torque limits; the PUMA 560 by
default), integrator (RK4 with a zero-order-hold controller), controllers (PID, PID + gravity,
computed torque), references (joint and Cartesian), plots (matplotlib figures), experiments
(every controller on every reference). Run from the repository root:
`.venv/bin/python -m sim [--out DIR] [--quick] [--robot NAME]`.
"""
