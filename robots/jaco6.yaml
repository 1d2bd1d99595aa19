# A Kinova Jaco 2 class 6R arm with a 60 degree curved wrist (j2n6s300 geometry), standard
# Denavit-Hartenberg: the general-geometry robot of robots/, whose twists pi/3 are neither
# 0 nor +-90 deg, so no factor of its chain is a signed permutation.
# Kinematics: Kinova's published classic DH of the 6-DOF curved-wrist Jaco 2
# (Kinova, "Jaco 2 6 DOF advanced specification guide", DH table): D1 = 0.2755, D2 = 0.41,
# D3 = 0.2073, D4 = D5 = 0.0743, D6 = 0.1687, e2 = 0.0098 m, wrist angle aa = 30 deg, with
# d4b = D3 + D4 sin(aa)/sin(2aa), d5b = (D4 + D5) sin(aa)/sin(2aa), d6b = D5 sin(aa)/sin(2aa)
# + D6 (sin(aa)/sin(2aa) = 1/sqrt(3)), rounded below to the micrometre.
# Masses: the link masses of Kinova's j2n6s300 URDF (kinova-ros), the hand with its three
# fingers lumped. Centres of mass, inertias, joint ranges and torque limits are plausible
# values for an arm of this size, not vendor data: each inertia is that of a solid box of the
# link's mass about its COM (so it meets the triangle inequality), turned a little off the
# link frame's axes so that no product of inertia is zero by accident.
name: jaco6
description: Kinova Jaco 2 class 6R arm with a 60 deg curved wrist (general twists)
source: >-
  Kinova Jaco 2 6-DOF advanced specification guide (DH table, curved wrist aa = 30 deg);
  kinova-ros j2n6s300 URDF (link masses); COMs, inertias and limits plausible, not vendor data.
convention: standard
gravity: [0, 0, -9.81]
links:
  - joint: revolute
    alpha: pi/2
    a: 0
    d: 0.2755
    theta: 0
    limits: [-360deg, 360deg]
    mass: 0.7477
    com: [0.0, -0.0021, -0.0605]
    inertia: [0.00152, 0.00152, 0.00059, 0.000012, -0.000008, 0.000021]
    motor_inertia: 0
    torque_limit: 40
  - joint: revolute
    alpha: pi
    a: 0.41
    d: 0
    theta: 0
    limits: [-130deg, 130deg]
    mass: 0.99
    com: [-0.2065, 0.0, -0.0289]
    inertia: [0.00047, 0.01463, 0.01458, 0.000041, -0.000095, 0.000006]
    motor_inertia: 0
    torque_limit: 80
  - joint: revolute
    alpha: pi/2
    a: 0
    d: -0.0098
    theta: 0
    limits: [-160deg, 160deg]
    mass: 0.6763
    com: [0.0, 0.0806, -0.0102]
    inertia: [0.00386, 0.00031, 0.00383, 0.000007, 0.000052, -0.000011]
    motor_inertia: 0
    torque_limit: 40
  - joint: revolute
    alpha: pi/3
    a: 0
    d: -0.250197
    theta: 0
    limits: [-360deg, 360deg]
    mass: 0.426367
    com: [0.0, -0.0354, -0.0213]
    inertia: [0.00021, 0.00014, 0.00018, 0.000006, -0.000004, 0.000009]
    motor_inertia: 0
    torque_limit: 20
  - joint: revolute
    alpha: pi/3
    a: 0
    d: -0.085794
    theta: 0
    limits: [-360deg, 360deg]
    mass: 0.426367
    com: [0.0, -0.0354, -0.0213]
    inertia: [0.00021, 0.00014, 0.00018, -0.000005, 0.000004, 0.000008]
    motor_inertia: 0
    torque_limit: 20
  - joint: revolute
    alpha: pi
    a: 0
    d: -0.211597
    theta: 0
    limits: [-360deg, 360deg]
    mass: 0.99
    com: [0.0, 0.0, 0.0632]
    inertia: [0.00345, 0.00339, 0.00058, 0.000004, -0.000003, 0.000002]
    motor_inertia: 0
    torque_limit: 20
