# Unimation PUMA 560, standard Denavit-Hartenberg (thesis Table 2.1).
# d3 = 0.15005 m and the joint limits are the consensus values of Corke and
# Armstrong-Helouvry (1994) as in Corke's Robotics Toolbox (the thesis rounds d3 to
# 0.1500 and its printed limits are garbled). Inertial parameters: Armstrong, Khatib
# and Burdick (1986), as collected by Corke; COM and inertia (about the COM) in link
# frames. Motor inertias reflected to the joint side: thesis Table 4.1 (Im1..Im6).
# Actuator torque limits (joint side, N m): the peak torques attributed to Armstrong, Khatib
# and Burdick (1986) and quoted throughout the PUMA literature (97.6, 186.4, 89.4, 24.2, 20.1,
# 21.3); not re-checked against a scan of the original paper.
name: puma560
description: Unimation PUMA 560 (6R, spherical wrist)
source: >-
  Thesis Table 2.1 (DH); P. Corke and B. Armstrong-Helouvry, "A search for consensus among
  model parameters reported for the PUMA 560 robot", ICRA 1994 (d3, limits); B. Armstrong,
  O. Khatib, J. Burdick, "The explicit dynamic model and inertial parameters of the PUMA 560
  arm", ICRA 1986 (masses, COMs, inertias); thesis Table 4.1 (motor inertias).
convention: standard
gravity: [0, 0, -9.81]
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
    unphysical_inertia: >-
      massless link 1 with only the yy moment about joint 1's axis, as published; the other
      moments never enter the dynamics (the link turns about y1 alone)
    motor_inertia: 1.14
    torque_limit: 97.6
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
    torque_limit: 186.4
  - joint: revolute
    alpha: -pi/2
    a: 0.0203
    d: 0.15005
    theta: 0
    limits: [-225deg, 45deg]
    mass: 4.8
    com: [-0.0203, -0.0141, 0.070]
    inertia: [0.066, 0.086, 0.0125, 0, 0, 0]
    unphysical_inertia: >-
      Armstrong, Khatib and Burdick (1986) as collected by Corke: yy = 0.086 exceeds
      xx + zz = 0.0785; kept as published, the flagship data every PUMA model compares with
    motor_inertia: 0.827
    torque_limit: 89.4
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
    torque_limit: 24.2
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
    torque_limit: 20.1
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
    torque_limit: 21.3
