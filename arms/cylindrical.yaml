name: Cylindrical arm (R P P)
source: >-
  The cylindrical manipulator of Spong, Hutchinson & Vidyasagar, Robot Modeling and Control
  (2006), example 3.2, standard DH: joint 1 turns the column about the vertical base z axis,
  joint 2 lifts the carriage along it (d2 = q2), joint 3 extends the horizontal boom (d3 = q3;
  alpha_2 = -90 deg turns z_2 horizontal). Values are illustrative, not a product: column
  height d1 = 0.5 m, lift 0.1 to 0.8 m, boom stroke 0.2 to 0.6 m; masses (column 10 kg,
  carriage 4 kg, boom 2 kg) and inertias are estimates for uniform cylinders and bars.
gravity: [0, 0, -9.81]
joints:
  - {type: R, theta: 0, d: 0.5, a: 0, alpha: 0, limits: [-170deg, 170deg], mass: 10.0,
     com: [0, 0, -0.25], inertia: {xx: 0.25, yy: 0.25, zz: 0.05}, symmetry: [com_on_z, Ixx=Iyy]}
  - {type: P, theta: 0, d: 0, a: 0, alpha: -90deg, limits: [0.1, 0.8], mass: 4.0,
     com: [0, 0, 0.05], inertia: {xx: 0.02, yy: 0.03, zz: 0.02}}
  - {type: P, theta: 0, d: 0, a: 0, alpha: 0, limits: [0.2, 0.6], mass: 2.0,
     com: [0, 0, -0.3], inertia: {xx: 0.06, yy: 0.06, zz: 0.001}, symmetry: [com_on_z, Ixx=Iyy]}
poses:
  home: [0, 0.4, 0.3]
  reach: [90deg, 0.7, 0.6]
