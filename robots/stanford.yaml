# Stanford (Scheinman) arm, RRPRRR, in modified DH (Craig / Khalil-Kleinfinger).
# Kinematics: Corke's Robotics Toolbox models mdl_stanford (standard DH, from Stanford
# AIM-177, Fig. 2.3) rewritten in modified DH: row i takes alpha, a of standard row i-1
# and theta, d of standard row i (standard a6 = alpha6 = 0, so no tool transform is needed).
# Joint limits from the IJCAI paper as quoted by Corke; the rack travel 12..50 in.
# Dynamics: Paul (1981) Tables 6.5-6.6 as transcribed by Corke; his COM values are read
# here as centimetres (a 6.4 m COM offset on a 0.97 m rack is not physical) and the COMs
# and inertias are rotated from the standard link frames into the modified ones
# (frame_std_i = frame_mod_i * Rx(alpha_std_i), a_std_i = 0 throughout).
name: stanford
description: Stanford arm (RRPRRR, spherical wrist, prismatic joint 3)
source: >-
  P. Corke, Robotics Toolbox for MATLAB, models/mdl_stanford.m and mdl_stanford_mdh.m;
  R. Paul, Robot Manipulators: Mathematics, Programming and Control, MIT Press 1981,
  Tables 6.5 and 6.6.
convention: modified
gravity: [0, 0, -9.81]
links:
  - joint: revolute
    alpha: 0
    a: 0
    d: 0.412
    theta: 0
    limits: [-170deg, 170deg]
    mass: 9.29
    com: [0, -0.001105, -0.000175]
    inertia: [0.276, 0.071, 0.255, 0, 0, 0]
    motor_inertia: 0.953
  - joint: revolute
    alpha: -pi/2
    a: 0
    d: 0.154
    theta: 0
    limits: [-170deg, 170deg]
    mass: 5.01
    com: [0, 0, -0.01054]
    inertia: [0.108, 0.100, 0.018, 0, 0, 0]
    motor_inertia: 2.193
  - joint: prismatic
    alpha: pi/2
    a: 0
    d: 0
    theta: -pi/2
    limits: [0.3048, 1.27]
    mass: 4.25
    com: [0, 0, -0.06447]
    inertia: [2.51, 2.51, 0.006, 0, 0, 0]
    motor_inertia: 0.782
  - joint: revolute
    alpha: 0
    a: 0
    d: 0
    theta: 0
    limits: [-170deg, 170deg]
    mass: 1.08
    com: [0, -0.00054, -0.00092]
    inertia: [0.002, 0.001, 0.001, 0, 0, 0]
    motor_inertia: 0.106
  - joint: revolute
    alpha: -pi/2
    a: 0
    d: 0
    theta: 0
    limits: [-90deg, 90deg]
    mass: 0.630
    com: [0, -0.00003, 0.00566]
    inertia: [0.003, 0, 0.0004, 0, 0, 0]
    unphysical_inertia: >-
      Paul (1981) Table 6.6 as transcribed by Corke: xx = 0.003 exceeds yy + zz = 0.0004;
      kept as published
    motor_inertia: 0.097
  - joint: revolute
    alpha: pi/2
    a: 0
    d: 0.263
    theta: 0
    limits: [-170deg, 170deg]
    mass: 0.51
    com: [0, 0, 0.01554]
    inertia: [0.013, 0.013, 0.0003, 0, 0, 0]
    motor_inertia: 0.020
