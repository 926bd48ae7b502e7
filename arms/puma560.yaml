name: PUMA 560
source: >-
  Unimation PUMA 560 as in the Robotics Toolbox for Python (Puma560.py; parameters after Corke &
  Armstrong-Helouvry, ICRA 1994; limits after Wang & Chen 1991), standard DH. Changes: link 1 has
  m = 0 there with only Iyy = 0.35 (a rotor-like inertia about joint 1's axis, which is y of
  frame 1); a rigid body needs m > 0 and the triangle inequality, so m1 = 1 kg with its centre of
  mass at the frame origin, on axis 1, where it loads no joint, and Ixx = Izz = 0.175 (a disc
  about y: only Iyy acts, since link 1 only turns about axis 1). Drives (issue 13): rotor
  inertia J_m and gear ratio G per joint (rotor: {inertia, gear_ratio}) are Armstrong, Khatib &
  Burdick's (ICRA 1986) as the Robotics Toolbox for MATLAB carries them in mdl_puma560akb.m
  (J_m = 291, 409, 299, 35, 35, 35 e-6 kg m^2; G = -62.6111, 107.815, -53.7063, 76.0364,
  71.923, 76.686), so the reflected J_a = G^2 J_m is 1.141, 4.754, 0.862, 0.202, 0.181, 0.206
  kg m^2; the toolbox's mdl_puma560.m and Puma560.py have the same G but J_m = 200e-6 (joints
  1-3) and 33e-6 (4-6), the consensus of Corke & Armstrong-Helouvry (ICRA 1994). Friction
  (friction: {viscous, coulomb}, referred to the joint) is that of mdl_puma560.m / Puma560.py
  (Corke & Armstrong-Helouvry 1994; AKB 1986 give none), published at the motor as B and
  Tc = [Tc+, Tc-]: viscous G^2 B, Coulomb |G| (|Tc+| + |Tc-|) / 2 (termscope's Coulomb
  friction is symmetric: the mean of the two directions), rounded to 4 digits. Link 3's published moments (0.066, 0.086,
  0.0125) violate the triangle inequality Ixx + Izz >= Iyy, which every rigid body satisfies;
  Izz is raised to 0.020, the least value that satisfies it. torque_limit: the maximum joint
  torques 97.6, 186.4, 89.4, 24.2, 20.1, 21.3 N m of Armstrong, Khatib & Burdick, "The explicit
  dynamic model and inertial parameters of the PUMA 560 arm", ICRA 1986 (its table of maximum
  torques), as quoted in the time-optimal trajectory literature; not checked here against a
  copy of the paper or a Unimation document.
gravity: [0, 0, -9.81]
joints:
  - {type: R, d: 0.67183, a: 0, alpha: 90deg, limits: [-160deg, 160deg], mass: 1.0,
     com: [0, 0, 0], inertia: {xx: 0.175, yy: 0.35, zz: 0.175},
     torque_limit: 97.6,
     rotor: {inertia: 2.91e-4, gear_ratio: -62.6111}, friction: {viscous: 5.802, coulomb: 25.98}}
  - {type: R, d: 0, a: 0.4318, alpha: 0, limits: [-45deg, 225deg], mass: 17.4,
     com: [-0.3638, 0.006, 0.2275], inertia: {xx: 0.13, yy: 0.524, zz: 0.539},
     torque_limit: 186.4,
     rotor: {inertia: 4.09e-4, gear_ratio: 107.815}, friction: {viscous: 9.497, coulomb: 10.62}}
  - {type: R, d: 0.15005, a: 0.0203, alpha: -90deg, limits: [-225deg, 45deg], mass: 4.8,
     com: [-0.0203, -0.0141, 0.070], inertia: {xx: 0.066, yy: 0.086, zz: 0.020},
     torque_limit: 89.4,
     rotor: {inertia: 2.99e-4, gear_ratio: -53.7063}, friction: {viscous: 3.980, coulomb: 6.364}}
  - {type: R, d: 0.4318, a: 0, alpha: 90deg, limits: [-110deg, 170deg], mass: 0.82,
     com: [0, 0.019, 0], inertia: {xx: 1.8e-3, yy: 1.3e-3, zz: 1.8e-3},
     torque_limit: 24.2,
     rotor: {inertia: 3.5e-5, gear_ratio: 76.0364}, friction: {viscous: 0.4116, coulomb: 1.068}}
  - {type: R, d: 0, a: 0, alpha: -90deg, limits: [-100deg, 100deg], mass: 0.34,
     com: [0, 0, 0], inertia: {xx: 0.3e-3, yy: 0.4e-3, zz: 0.3e-3},
     torque_limit: 20.1,
     rotor: {inertia: 3.5e-5, gear_ratio: 71.923}, friction: {viscous: 0.4273, coulomb: 0.8544}}
  - {type: R, d: 0, a: 0, alpha: 0, limits: [-266deg, 266deg], mass: 0.09,
     com: [0, 0, 0.032], inertia: {xx: 0.15e-3, yy: 0.15e-3, zz: 0.04e-3},
     torque_limit: 21.3,
     rotor: {inertia: 3.5e-5, gear_ratio: 76.686}, friction: {viscous: 0.2158, coulomb: 0.5544}}
poses:
  zero: [0, 0, 0, 0, 0, 0]
  qr: [0, 90deg, -90deg, 0, 0, 0]
  qn: [0, 45deg, -180deg, 0, 45deg, 0]   # the toolbox writes 180deg, outside joint 3 limits; same pose
