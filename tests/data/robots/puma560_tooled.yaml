# Test robot: the PUMA 560 on a raised, rotated base with a tool offset along and across z6
# and a rotated tool frame: the classic places for IK bugs.
name: puma560_tooled
description: Unimation PUMA 560 (6R, spherical wrist)
source: >-
  Thesis Table 2.1 (DH); P. Corke and B. Armstrong-Helouvry, "A search for consensus among
  model parameters reported for the PUMA 560 robot", ICRA 1994 (d3, limits); B. Armstrong,
  O. Khatib, J. Burdick, "The explicit dynamic model and inertial parameters of the PUMA 560
  arm", ICRA 1986 (masses, COMs, inertias); thesis Table 4.1 (motor inertias).
convention: standard
gravity: [0, 0, -9.81]
base: {xyz: [0.2, -0.1, 0.67], rpy: [0, 0, 30deg]}
tool: {xyz: [0.01, -0.02, 0.12], rpy: [0, -90deg, 15deg]}
links:
  - joint: revolute
    alpha: pi/2
    a: 0
    d: 0
    theta: 0
    limits: [-160deg, 160deg]
    mass: 0
    com: [0, 0, 0]
    inertia: [0, 0.35, 0, 0, 0, 0]
    unphysical_inertia: as published (robots/puma560.yaml)
    motor_inertia: 1.14
  - joint: revolute
    alpha: 0
    a: 0.4318
    d: 0
    theta: 0
    limits: [-45deg, 225deg]
    mass: 17.4
    com: [-0.3638, 0.006, 0.2275]
    inertia: [0.13, 0.524, 0.539, 0, 0, 0]
    motor_inertia: 4.71
  - joint: revolute
    alpha: -pi/2
    a: 0.0203
    d: 0.15005
    theta: 0
    limits: [-225deg, 45deg]
    mass: 4.8
    com: [-0.0203, -0.0141, 0.070]
    inertia: [0.066, 0.086, 0.0125, 0, 0, 0]
    unphysical_inertia: as published (robots/puma560.yaml)
    motor_inertia: 0.827
  - joint: revolute
    alpha: pi/2
    a: 0
    d: 0.4318
    theta: 0
    limits: [-110deg, 170deg]
    mass: 0.82
    com: [0, 0.019, 0]
    inertia: [1.8e-3, 1.3e-3, 1.8e-3, 0, 0, 0]
    motor_inertia: 0.2
  - joint: revolute
    alpha: -pi/2
    a: 0
    d: 0
    theta: 0
    limits: [-100deg, 100deg]
    mass: 0.34
    com: [0, 0, 0]
    inertia: [0.3e-3, 0.4e-3, 0.3e-3, 0, 0, 0]
    motor_inertia: 0.179
  - joint: revolute
    alpha: 0
    a: 0
    d: 0
    theta: 0
    limits: [-266deg, 266deg]
    mass: 0.09
    com: [0, 0, 0.032]
    inertia: [0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0]
    motor_inertia: 0.193
