name: KUKA LBR iiwa 7 R800
source: >-
  KUKA LBR iiwa 7 R800, seven revolute joints, standard DH. Geometry and joint limits from KUKA's
  LBR iiwa specification (base to shoulder 340 mm, shoulder to elbow 400 mm, elbow to wrist
  400 mm, wrist to flange 126 mm; A1, A3, A5 +-170 deg, A2, A4, A6 +-120 deg, A7 +-175 deg), in
  the DH table commonly used for it (d = 0.34, 0, 0.4, 0, 0.4, 0, 0.126 m; alpha = -90, 90, 90,
  -90, -90, 90, 0 deg), as in public Robotics-Toolbox-style LBR iiwa R800 models. Masses
  (3.4525, 3.4821, 4.05623, 3.4822, 2.1633, 2.3466, 3.129 kg) and inertia tensors are those of a
  public Robotics-Toolbox-style LBRiiwaR800 model on GitHub (author's source not stated), taken
  here as tensors about the centre of mass in the DH frame. That model gives no centres of
  mass: the ones here are estimates (a few cm to 0.2 m from each frame origin, on the link's
  body), so treat this arm's inertial values as plausible, not identified. KUKA publishes no
  inertial parameters; identified ones (e.g. Stuerz, Affolter & Smith, IFAC 2017, for the iiwa
  14) are in other frames. No tool or flange mass.
gravity: [0, 0, -9.81]
joints:
  - {type: R, d: 0.34, a: 0, alpha: -90deg, limits: [-170deg, 170deg], mass: 3.4525,
     com: [0, 0.03, -0.12],
     inertia: {xx: 0.02183, yy: 0.007703, zz: 0.02083, xy: 0, xz: 0, yz: -0.003887}}
  - {type: R, d: 0, a: 0, alpha: 90deg, limits: [-120deg, 120deg], mass: 3.4821,
     com: [0, 0.06, 0.03],
     inertia: {xx: 0.02076, yy: 0.02179, zz: 0.00779, xy: 0, xz: -0.003626, yz: 0}}
  - {type: R, d: 0.4, a: 0, alpha: 90deg, limits: [-170deg, 170deg], mass: 4.05623,
     com: [0, 0.03, -0.13],
     inertia: {xx: 0.03204, yy: 0.00972, zz: 0.03042, xy: 0, xz: 0, yz: 0.006227}}
  - {type: R, d: 0, a: 0, alpha: -90deg, limits: [-120deg, 120deg], mass: 3.4822,
     com: [0, -0.06, 0.03],
     inertia: {xx: 0.02178, yy: 0.02075, zz: 0.007785, xy: 0, xz: 0, yz: -0.003625}}
  - {type: R, d: 0.4, a: 0, alpha: -90deg, limits: [-170deg, 170deg], mass: 2.1633,
     com: [0, -0.03, -0.1],
     inertia: {xx: 0.01287, yy: 0.005708, zz: 0.01112, xy: 0, xz: 0, yz: -0.003946}}
  - {type: R, d: 0, a: 0, alpha: 90deg, limits: [-120deg, 120deg], mass: 2.3466,
     com: [0, 0.002, 0.001],
     inertia: {xx: 0.006509, yy: 0.006259, zz: 0.004527, xy: 0, xz: 0, yz: 0.00031891}}
  - {type: R, d: 0.126, a: 0, alpha: 0, limits: [-175deg, 175deg], mass: 3.129,
     com: [0, 0, -0.05],
     inertia: {xx: 0.01464, yy: 0.01465, zz: 0.002872, xy: 0.0005912, xz: 0, yz: 0}}
poses:
  zero: [0, 0, 0, 0, 0, 0, 0]
  ready: [0, -0.3, 0, -1.9, 0, 1.5, 0]
  bent: [30deg, 45deg, 0, -90deg, 0, 45deg, 0]
