"""Pinocchio models built from the same DH table and inertias: the independent oracle.

Joint i of the Pinocchio model sits at DH frame i-1 and turns about (R) or slides along (P)
its z axis. The rest of A_i, Tz(d)Tx(a)Rx(alpha) for R and Rz(theta)Tx(a)Rx(alpha) with the
d offset for P, is a fixed placement: joint i+1 is placed at it, and link i's inertia (given
in frame i) is moved through it into joint i's frame.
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


def pinocchio_model(arm: Arm, *, move_inertia: bool = True) -> pin.Model:
    """A Pinocchio model of ``arm`` with the arm's gravity.

    ``move_inertia=False`` builds the classic wrong model (link i's inertia left in frame i
    instead of moved into joint i's frame): the negative control of the oracle tests.
    """
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for index, joint in enumerate(arm.joints, start=1):
        if joint.type == "R":
            joint_model = pin.JointModelRZ()
            # A = Rz(q + theta) * [Tz(d) Tx(a) Rx(alpha)]; the offset theta is a fixed Rz
            placement = placement * pin.SE3(_rot_z(joint.theta), np.zeros(3))
            rest = pin.SE3(_rot_x(joint.alpha), np.array([joint.a, 0.0, joint.d]))
        else:
            joint_model = pin.JointModelPZ()
            placement = placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, joint.d]))
            rest = pin.SE3(_rot_z(joint.theta) @ _rot_x(joint.alpha),
                           _rot_z(joint.theta) @ np.array([joint.a, 0.0, 0.0]))
        joint_id = model.addJoint(parent, joint_model, placement, f"joint{index}")
        inertia = pin.Inertia(joint.mass, np.array(joint.com), joint.inertia.matrix())
        model.appendBodyToJoint(joint_id, rest.act(inertia) if move_inertia else inertia,
                                pin.SE3.Identity())
        parent, placement = joint_id, rest
    model.gravity = pin.Motion(np.array(arm.gravity), np.zeros(3))
    return model


def oracle_terms(arm: Arm, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, *,
                 move_inertia: bool = True) -> dict[str, np.ndarray]:
    """Mass matrix (N,n,n), C(q,q̇)q̇ (N,n), gravity (N,n) and inverse dynamics (N,n)."""
    model = pinocchio_model(arm, move_inertia=move_inertia)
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
