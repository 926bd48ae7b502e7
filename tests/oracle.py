"""Pinocchio models built from the same DH table and inertias: the independent oracle.

Written from the arm file's fields and the conventions as published, independently of
``app/dynamics/frames.py``:

* standard DH (Paul): joint i sits at DH frame i-1 and turns about (R) or slides along (P) its
  z axis. The rest of A_i, Tz(d)Tx(a)Rx(alpha) for R and Rz(theta)Tx(a)Rx(alpha) with the d
  offset for P, is a fixed placement: joint i+1 is placed at it, and link i's inertia (given
  in frame i) is moved through it into joint i's frame.
* modified DH (Craig): joint i is placed at Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) (and
  Tz(d_i) for R, whose body frame is Tz(d_i) from the joint), turning about its z axis.
* origin + axis (URDF): joint i is placed at T(xyz) R(rpy) (R = Rz(yaw) Ry(pitch) Rx(roll),
  built with ``pin.rpy.rpyToMatrix``) and turns about / slides along the axis
  (``JointModelRevoluteUnaligned``, ``JointModelPrismaticUnaligned``); the link's frame is the
  joint's frame.
* a base placement is joint 1's parent placement, gravity stays in world axes; a tool is a
  second body appended to the last joint at the last link's frame; a rotor's G² J_m is the
  joint's ``model.armature`` (Pinocchio's crba adds it to M's diagonal, its rnea armature · q̈).
* friction: Pinocchio's ``model.damping`` and ``model.friction`` are not applied by its rnea,
  so the oracle's ``tau`` adds the direct formula b_i q̇_i + f_i sign(q̇_i) (sign(0) = 0),
  computed here from the arm file's ``friction`` fields (``friction_torques``), not by
  termscope's code.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from app.dynamics.arm import Arm


def _rot_z(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _rot_x(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _placement(xyz, rpy) -> pin.SE3:
    return pin.SE3(pin.rpy.rpyToMatrix(np.array(rpy, float)), np.array(xyz, float))


def pinocchio_model(arm: Arm, *, move_inertia: bool = True) -> pin.Model:
    """A Pinocchio model of ``arm`` with the arm's gravity.

    ``move_inertia=False`` builds the classic wrong model (link i's inertia left in frame i
    instead of moved into joint i's frame): the negative control of the oracle tests.
    """
    model = pin.Model()
    parent = 0
    placement = pin.SE3.Identity() if arm.base is None else _placement(arm.base.xyz,
                                                                       arm.base.rpy)
    body = pin.SE3.Identity()
    for index, joint in enumerate(arm.joints, start=1):
        body = pin.SE3.Identity()  # link i's frame in joint i's frame
        if joint.origin is not None or joint.axis is not None:
            origin = joint.origin
            placement = placement * _placement(origin.xyz if origin else (0, 0, 0),
                                               origin.rpy if origin else (0, 0, 0))
            axis = np.array(joint.axis if joint.axis is not None else (0, 0, 1), float)
            joint_model = (pin.JointModelRevoluteUnaligned(axis) if joint.type == "R"
                           else pin.JointModelPrismaticUnaligned(axis))
            rest = pin.SE3.Identity()
        elif arm.convention == "modified":
            fixed = pin.SE3(_rot_x(joint.alpha), np.array([joint.a, 0.0, 0.0]))
            if joint.type == "R":
                joint_model = pin.JointModelRZ()
                placement = placement * fixed * pin.SE3(_rot_z(joint.theta), np.zeros(3))
                body = pin.SE3(np.eye(3), np.array([0.0, 0.0, joint.d]))
            else:
                joint_model = pin.JointModelPZ()
                placement = (placement * fixed * pin.SE3(_rot_z(joint.theta), np.zeros(3))
                             * pin.SE3(np.eye(3), np.array([0.0, 0.0, joint.d])))
            rest = body
        elif joint.type == "R":
            joint_model = pin.JointModelRZ()
            # A = Rz(q + theta) * [Tz(d) Tx(a) Rx(alpha)]; the offset theta is a fixed Rz
            placement = placement * pin.SE3(_rot_z(joint.theta), np.zeros(3))
            rest = pin.SE3(_rot_x(joint.alpha), np.array([joint.a, 0.0, joint.d]))
        else:
            joint_model = pin.JointModelPZ()
            placement = placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, joint.d]))
            rest = pin.SE3(_rot_z(joint.theta) @ _rot_x(joint.alpha),
                           _rot_z(joint.theta) @ np.array([joint.a, 0.0, 0.0]))
        body = rest
        joint_id = model.addJoint(parent, joint_model, placement, f"joint{index}")
        inertia = pin.Inertia(joint.mass, np.array(joint.com), joint.inertia.matrix())
        model.appendBodyToJoint(joint_id, rest.act(inertia) if move_inertia else inertia,
                                pin.SE3.Identity())
        parent, placement = joint_id, rest
    if arm.tool is not None:
        tool = pin.Inertia(arm.tool.mass, np.array(arm.tool.com), arm.tool.inertia.matrix())
        model.appendBodyToJoint(parent, body.act(tool), pin.SE3.Identity())
    model.gravity = pin.Motion(np.array(arm.gravity), np.zeros(3))
    # a rotor's reflected inertia G² J_m is Pinocchio's armature of the joint
    model.armature = np.array([joint.rotor.gear_ratio ** 2 * joint.rotor.inertia
                               if joint.rotor else 0.0 for joint in arm.joints])
    return model


def oracle_terms(arm: Arm, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, *,
                 move_inertia: bool = True) -> dict[str, np.ndarray]:
    """Mass matrix (N,n,n), C(q,q̇)q̇ (N,n), gravity (N,n) and inverse dynamics (N,n), the
    last with the joints' friction (:func:`friction_torques`; also under ``"friction"``)."""
    terms = model_terms(pinocchio_model(arm, move_inertia=move_inertia), q, qd, qdd)
    terms["friction"] = friction_torques(arm, qd)
    terms["tau"] = terms["tau"] + terms["friction"]
    return terms


def friction_torques(arm: Arm, qd: np.ndarray) -> np.ndarray:
    """b_i q̇_i + f_i sign(q̇_i) per joint (N, n), from the arm's ``friction`` fields."""
    qd = np.asarray(qd, dtype=float).reshape(-1, arm.n)
    out = np.zeros_like(qd)
    for i, joint in enumerate(arm.joints):
        if joint.friction is not None:
            rate = qd[:, i]
            direction = np.where(rate > 0, 1.0, np.where(rate < 0, -1.0, 0.0))
            out[:, i] = joint.friction.viscous * rate + joint.friction.coulomb * direction
    return out


def pinocchio_pd_run(arm: Arm, desired, step: float, steps: int, kp: np.ndarray,
                     kd: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """The closed loop of an independent simulator: PD on the desired motion (its samples at
    every half step, as ``simulate.desired_motion`` gives them), τ clipped to ``limits``, the
    plant Pinocchio's ``aba`` with the arm's friction taken off τ, RK4 at ``step`` for
    ``steps`` steps. The joint positions at every step, (steps + 1, n)."""
    model = pinocchio_model(arm)
    data = model.createData()
    viscous = np.array([j.friction.viscous if j.friction else 0.0 for j in arm.joints])
    coulomb = np.array([j.friction.coulomb if j.friction else 0.0 for j in arm.joints])

    def accel(i: int, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        tau = np.clip(kp * (desired.q[i] - q) + kd * (desired.qd[i] - v), -limits, limits)
        return pin.aba(model, data, q, v, tau - viscous * v - coulomb * np.sign(v)).copy()

    q, v = desired.q[0].copy(), desired.qd[0].copy()
    states = [q]
    for k in range(steps):
        a1 = accel(2 * k, q, v)
        v2 = v + step / 2 * a1
        a2 = accel(2 * k + 1, q + step / 2 * v, v2)
        v3 = v + step / 2 * a2
        a3 = accel(2 * k + 1, q + step / 2 * v2, v3)
        v4 = v + step * a3
        a4 = accel(2 * k + 2, q + step * v3, v4)
        q = q + step / 6 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + step / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        states.append(q)
    return np.array(states)


def model_terms(model: pin.Model, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
                ) -> dict[str, np.ndarray]:
    """:func:`oracle_terms` of any Pinocchio model (e.g. ``buildModelFromUrdf``'s)."""
    data = model.createData()
    out = {"M": [], "Cqd": [], "g": [], "tau": []}
    for qi, vi, ai in zip(q, qd, qdd):
        M = pin.crba(model, data, qi)
        out["M"].append(np.triu(M) + np.triu(M, 1).T)
        C = pin.computeCoriolisMatrix(model, data, qi, vi)
        out["Cqd"].append(C @ vi)
        out["g"].append(pin.computeGeneralizedGravity(model, data, qi).copy())
        out["tau"].append(pin.rnea(model, data, qi, vi, ai).copy())
    return {key: np.array(value) for key, value in out.items()}
