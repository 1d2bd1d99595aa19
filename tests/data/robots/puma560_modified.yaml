# The PUMA 560 in modified DH as tabulated by Craig (Introduction to Robotics, 3rd ed.,
# fig. 3.21), with d3 = 0.15005 m, the PUMA's joint limits, a rotated base, a joint offset on
# joint 2 and a tool offset along and across z6: the geometric IK solver in the modified
# convention. Inertial data are synthetic test values (valid, not the PUMA's).
name: puma560_modified
convention: modified
gravity: [0, 0, -9.81]
base: {xyz: [0.1, -0.2, 0.6], rpy: [0, 0, 30deg]}
tool: {xyz: [0.02, 0, 0.1]}
links:
  - {joint: revolute, alpha: 0, a: 0, d: 0, theta: 0, limits: [-160deg, 160deg],
     mass: 0, com: [0, 0, 0], inertia: [0, 0, 0.35, 0, 0, 0], motor_inertia: 1.14,
     unphysical_inertia: the PUMA's published link 1 (robots/puma560.yaml)}
  - {joint: revolute, alpha: -pi/2, a: 0, d: 0, theta: 10deg, limits: [-55deg, 215deg],
     mass: 17.4, com: [0.068, 0.006, -0.016], inertia: [0.13, 0.524, 0.539, 0, 0, 0],
     motor_inertia: 4.71}
  - {joint: revolute, alpha: 0, a: 0.4318, d: 0.15005, theta: 0, limits: [-225deg, 45deg],
     mass: 4.8, com: [0, -0.070, 0.014], inertia: [0.066, 0.0125, 0.086, 0, 0, 0],
     motor_inertia: 0.827, unphysical_inertia: the PUMA's published link 3 (robots/puma560.yaml)}
  - {joint: revolute, alpha: -pi/2, a: 0.0203, d: 0.4318, theta: 0, limits: [-110deg, 170deg],
     mass: 0.82, com: [0, 0, -0.019], inertia: [1.8e-3, 1.8e-3, 1.3e-3, 0, 0, 0],
     motor_inertia: 0.2}
  - {joint: revolute, alpha: pi/2, a: 0, d: 0, theta: 0, limits: [-100deg, 100deg],
     mass: 0.34, com: [0, 0, 0], inertia: [0.3e-3, 0.3e-3, 0.4e-3, 0, 0, 0],
     motor_inertia: 0.179}
  - {joint: revolute, alpha: -pi/2, a: 0, d: 0, theta: 0, limits: [-266deg, 266deg],
     mass: 0.09, com: [0, 0, 0.032], inertia: [0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0],
     motor_inertia: 0.193}
