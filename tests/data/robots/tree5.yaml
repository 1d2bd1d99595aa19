# A five-joint tree in Khalil and Kleinfinger's notation (modified DH with a parent per link):
# a turning torso (link 1) carries two arms, a shoulder and a prismatic forearm (links 2, 3)
# and a shoulder and a wrist (links 4, 5). Link 4 hangs from link 1 beside link 2, so its row
# starts with a turn gamma and a shift b about and along the torso's z axis. Twists and
# offsets are general; each inertia is a solid box's turned slightly off the link axes.
name: tree5
description: five-joint two-arm tree (Khalil-Kleinfinger parents, gamma and b)
convention: modified
gravity: [0, 0, -9.81]
tool:
  xyz: [0, 0, 0.08]
frames:
  left_tip:
    link: 3
    xyz: [0.02, 0, 0.05]
links:
  - joint: revolute
    alpha: 0
    a: 0
    d: 0.3
    theta: 0
    limits: [-170deg, 170deg]
    mass: 4.2
    com: [0.01, -0.02, -0.1]
    inertia: [0.05, 0.048, 0.02, 0.001, -0.0005, 0.0008]
    motor_inertia: 0.2
    viscous: 0.3
  - joint: revolute
    alpha: pi/2
    a: 0.12
    d: 0.15
    theta: 0.2
    limits: [-120deg, 120deg]
    mass: 2.1
    com: [0.15, 0.01, 0.02]
    inertia: [0.004, 0.02, 0.019, 0.0003, 0.0002, -0.0001]
    motor_inertia: 0.1
  - joint: prismatic
    alpha: -1.1
    a: 0.3
    d: 0
    theta: 0.4
    limits: [0, 0.25]
    mass: 0.9
    com: [0.0, 0.02, -0.05]
    inertia: [0.003, 0.0028, 0.0006, 0.0001, 0, -0.0002]
    motor_inertia: 0.05
  - joint: revolute
    parent: 1
    gamma: 2.3
    b: -0.12
    alpha: -pi/2
    a: 0.1
    d: 0.18
    theta: 0
    limits: [-120deg, 120deg]
    mass: 1.8
    com: [0.12, -0.01, 0.03]
    inertia: [0.003, 0.015, 0.014, -0.0002, 0.0003, 0.0001]
    motor_inertia: 0.1
    coulomb: 0.2
  - joint: revolute
    alpha: 0.6
    a: 0.25
    d: -0.04
    theta: 0
    limits: [-150deg, 150deg]
    mass: 0.7
    com: [0.05, 0.01, 0.02]
    inertia: [0.0009, 0.0011, 0.0008, 0.00005, -0.00004, 0.00006]
    motor_inertia: 0.03
