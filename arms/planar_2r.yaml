name: Planar 2R arm
source: >-
  The textbook two-link planar arm (e.g. Spong, Hutchinson & Vidyasagar, Robot Modeling and
  Control, 2006, section 7.4.1; Craig, Introduction to Robotics, example 6.6) with illustrative
  values, not a product: links of 0.5 m and 0.4 m, uniform aluminium tubes of 2.0 kg and 1.5 kg
  with the centre of mass at mid-link, I_zz = m l^2/12 about it (and a small I_xx, the tube's
  own axis). Both axes are parallel to the base z axis, so the arm moves in the base x-y
  plane; gravity is along -y, making it a vertical-plane arm. Frame i sits at the distal end of
  link i, so the centre of mass is at x = -l_i/2 in frame i.
gravity: [0, -9.81, 0]
joints:
  - {type: R, theta: 0, d: 0, a: 0.5, alpha: 0, limits: [-180deg, 180deg], mass: 2.0,
     com: [-0.25, 0, 0], inertia: {xx: 0.001, yy: 0.041667, zz: 0.041667}}
  - {type: R, theta: 0, d: 0, a: 0.4, alpha: 0, limits: [-150deg, 150deg], mass: 1.5,
     com: [-0.2, 0, 0], inertia: {xx: 0.0008, yy: 0.02, zz: 0.02}}
# the first two poses are the explorer's default motion: stretched → elbow moves both joints
# (stretched → up turns the stretched arm about joint 1 alone: no centripetal, no Coriolis)
poses:
  stretched: [0, 0]
  elbow: [30deg, 90deg]
  up: [90deg, 0]
