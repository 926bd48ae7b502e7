name: SCARA (R R P R)
source: >-
  A SCARA arm with the geometry of the Adept Cobra s600 data sheet (inner link 325 mm, outer link
  275 mm, Z stroke 210 mm, joint limits +-105 deg, +-150 deg, +-360 deg), standard DH as in Spong,
  Hutchinson & Vidyasagar, Robot Modeling and Control (2006), example 3.3 (SCARA): alpha_2 = 180
  deg turns z_2 downwards, so joint 3 pushes the quill down. The column height d1 = 0.387 m and
  the tool offset d4 = 0.05 m are estimates. Masses and inertias are not published: they are
  estimates (inner arm 8 kg, outer arm with the quill drive 6 kg, quill 1 kg, tool flange 0.5 kg)
  treating links as uniform bars and cylinders, centres of mass mid-link.
gravity: [0, 0, -9.81]
joints:
  - {type: R, theta: 0, d: 0.387, a: 0.325, alpha: 0, limits: [-105deg, 105deg], mass: 8.0,
     com: [-0.1625, 0, 0], inertia: {xx: 0.01, yy: 0.075, zz: 0.075}}
  - {type: R, theta: 0, d: 0, a: 0.275, alpha: 180deg, limits: [-150deg, 150deg], mass: 6.0,
     com: [-0.12, 0, 0.03], inertia: {xx: 0.008, yy: 0.045, zz: 0.042}}
  - {type: P, theta: 0, d: 0, a: 0, alpha: 0, limits: [0.0, 0.21], mass: 1.0,
     com: [0, 0, -0.15], inertia: {xx: 0.0075, yy: 0.0075, zz: 0.0002},
     symmetry: [com_on_z, Ixx=Iyy]}
  - {type: R, theta: 0, d: 0.05, a: 0, alpha: 0, limits: [-360deg, 360deg], mass: 0.5,
     com: [0, 0, -0.02], inertia: {xx: 0.0004, yy: 0.0004, zz: 0.0003},
     symmetry: [com_on_z, Ixx=Iyy]}
poses:
  home: [0, 0, 0.1, 0]
  reach: [45deg, -90deg, 0.2, 30deg]
