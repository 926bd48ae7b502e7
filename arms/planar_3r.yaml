name: Planar 3R arm
source: >-
  A three-link planar arm (the 3R arm of Craig, Introduction to Robotics, example 3.3, and of
  Spong et al. 2006, chapter 3) with illustrative values, not a product: links of 0.5, 0.4 and
  0.2 m, uniform tubes of 2.0, 1.5 and 0.6 kg, centre of mass at mid-link (x = -l_i/2 in frame
  i, which sits at the distal end of link i), I_zz = I_yy = m l^2/12 about it and a small I_xx.
  All three axes are parallel to the base z axis; gravity along -y makes it a vertical-plane arm.
gravity: [0, -9.81, 0]
joints:
  - {type: R, theta: 0, d: 0, a: 0.5, alpha: 0, limits: [-180deg, 180deg], mass: 2.0,
     com: [-0.25, 0, 0], inertia: {xx: 0.001, yy: 0.041667, zz: 0.041667}}
  - {type: R, theta: 0, d: 0, a: 0.4, alpha: 0, limits: [-150deg, 150deg], mass: 1.5,
     com: [-0.2, 0, 0], inertia: {xx: 0.0008, yy: 0.02, zz: 0.02}}
  - {type: R, theta: 0, d: 0, a: 0.2, alpha: 0, limits: [-150deg, 150deg], mass: 0.6,
     com: [-0.1, 0, 0], inertia: {xx: 0.0002, yy: 0.002, zz: 0.002}}
# the first two poses are the explorer's default motion: stretched → folded moves every joint
# (stretched → up turns the stretched arm about joint 1 alone: no centripetal, no Coriolis)
poses:
  stretched: [0, 0, 0]
  folded: [30deg, 90deg, -60deg]
  up: [90deg, 0, 0]
