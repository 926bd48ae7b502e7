"""Parameter symbols: the paper's "zero/non-zero parametric symbols" (§3).

In **symbolic** mode every nonzero constant of the arm becomes a named symbol and every zero
stays an exact zero; declared symmetries make equal quantities share one symbol. In
**numeric** mode the same slots hold the numbers. The derivation (``lagrange.py``) is written
once against this table and never asks which mode it is in.

Inertial parameters enter through the pseudo-inertia matrix J_p (paper, after Eq. 4), whose
entries are the link's second moments about its frame origin (Jxx = ∫x² dm, Jxy = ∫xy dm, ...),
its first moments (mx = m x̄, ...) and its mass. Those entries are the symbols: the dynamics are
linear in them, which keeps the derived functions short. ``definitions`` says how each one
follows from the file's mass, centre of mass and inertia.

The geometry of joint i is the factors of ``frames.joint_geometry`` (any convention or form).
Fixed angles that are multiples of 90° are structure (cos and sin exactly 0 or ±1); any other
gets a pair of symbols, e.g. ca_i = cos alpha_i, sa_i = sin alpha_i with ca_i² + sa_i² = 1
(likewise cth_i, sth_i for the constant theta of a prismatic joint, cyaw_i, syaw_i for an
origin's yaw, cpsi_i, spsi_i for an axis's inclination); a nonzero length is a symbol (a_i,
d_i, px_i, ...). Gravity is in frame 0 (re-expressed from the world when the arm has a base);
a tool is lumped into the last link (``mass.effective_links``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import symengine as se

from app.dynamics.arm import Arm, Joint
from app.dynamics.frames import arm_geometry, gravity_in_base
from app.dynamics.mass import effective_links
from app.dynamics.vocabulary import Mode

Expr = se.Basic


@dataclass(frozen=True)
class JointVariable:
    """The canonical variables of joint i: S_i, C_i (sin, cos of theta_i = q_i + theta offset)
    for a revolute joint, or d_i = q_i + d offset for a prismatic joint."""

    index: int  # 1-based
    type: Literal["R", "P"]
    sin: se.Symbol | None
    cos: se.Symbol | None
    length: se.Symbol | None
    offset: float  # theta offset (R) or d offset (P)

    @property
    def symbols(self) -> tuple[se.Symbol, ...]:
        """The symbols this joint contributes to a canonical polynomial."""
        return (self.sin, self.cos) if self.type == "R" else (self.length,)


SymbolicFactor = tuple[str, Expr, Expr]
"""An elementary factor with symengine values: (kind, cos, sin) for a rotation (the sign of an
inverse rotation applied to sin), (kind, length, 0) for a translation (``frames.Factor``)."""


@dataclass
class ArmParameters:
    """The constants of an arm as symengine values (symbols or numbers), by joint."""

    mode: Mode
    variables: list[JointVariable]
    before: list[list[SymbolicFactor]]  # F_i: fixed factors before the motion (frames.py)
    after: list[list[SymbolicFactor]]  # P_i: fixed factors after it
    J: list[se.DenseMatrix]  # pseudo-inertia matrices, 4x4
    gravity: list[Expr]  # (gx, gy, gz)
    values: dict[se.Symbol, float] = field(default_factory=dict)
    definitions: dict[str, str] = field(default_factory=dict)
    unit_pairs: list[tuple[se.Symbol, se.Symbol]] = field(default_factory=list)
    """(cos, sin) symbol pairs with cos² + sin² = 1: joint variables and symbolic angles."""
    armature: list[Expr] = field(default_factory=list)
    """J_a,i = G_i² J_m,i of each joint's rotor (0 without one): the term J_a,i q̈_i."""
    viscous: list[Expr] = field(default_factory=list)
    """b_i, each joint's viscous friction (0 without): the term b_i q̇_i."""
    coulomb: list[Expr] = field(default_factory=list)
    """f_i, each joint's Coulomb friction (0 without): the term f_i sign(q̇_i)."""
    operators: dict[int, se.DenseMatrix] = field(default_factory=dict, repr=False,
                                                 compare=False)
    """Cache of the derivative operators Q_j (``kinematics.derivative_operator``)."""

    @property
    def n(self) -> int:
        return len(self.variables)

    @property
    def symbols(self) -> list[se.Symbol]:
        """The parameter symbols (not the joint variables), in a stable order."""
        return list(self.values)


def exact_trig(angle: float) -> tuple[int, int] | None:
    """(cos, sin) exactly when ``angle`` is a multiple of 90 degrees, else None."""
    quarter = angle / (math.pi / 2)
    if abs(quarter - round(quarter)) > 1e-12:
        return None
    return [(1, 0), (0, 1), (-1, 0), (0, -1)][round(quarter) % 4]


class _Table:
    """Collects symbols and their values while the parameters are built."""

    def __init__(self, mode: Mode) -> None:
        self.mode = mode
        self.values: dict[se.Symbol, float] = {}
        self.definitions: dict[str, str] = {}
        self.unit_pairs: list[tuple[se.Symbol, se.Symbol]] = []

    def constant(self, name: str, value: float, definition: str) -> Expr:
        """A symbol for a nonzero value (symbolic mode), the number itself (numeric mode)."""
        if value == 0:
            return se.Integer(0)
        if self.mode == "numeric":
            return se.RealDouble(value)
        symbol = se.Symbol(name)
        self.values[symbol] = value
        self.definitions[name] = definition
        return symbol

    def angle(self, cos_name: str, sin_name: str, angle: float, what: str) -> tuple[Expr, Expr]:
        exact = exact_trig(angle)
        if exact is not None:
            return se.Integer(exact[0]), se.Integer(exact[1])
        if self.mode == "numeric":
            return se.RealDouble(math.cos(angle)), se.RealDouble(math.sin(angle))
        cos_sym, sin_sym = se.Symbol(cos_name), se.Symbol(sin_name)
        self.values[cos_sym], self.values[sin_sym] = math.cos(angle), math.sin(angle)
        self.definitions[cos_name], self.definitions[sin_name] = f"cos({what})", f"sin({what})"
        self.unit_pairs.append((cos_sym, sin_sym))
        return cos_sym, sin_sym


def joint_variable(index: int, joint: Joint, offset: float | None = None) -> JointVariable:
    """The canonical variables of joint ``index`` (1-based); ``offset`` (default the DH theta
    or d) is added to q_i."""
    if joint.type == "R":
        return JointVariable(index, "R", se.Symbol(f"S{index}"), se.Symbol(f"C{index}"), None,
                             joint.theta if offset is None else offset)
    return JointVariable(index, "P", None, None, se.Symbol(f"d{index}"),
                         joint.d if offset is None else offset)


def pseudo_inertia_entries(joint: Joint) -> dict[str, float]:
    """Entries of the pseudo-inertia matrix J (paper, Eq. 2–4) from mass, COM and inertia.

    J = ∫ r r^T dm over the link, r = (x, y, z, 1) in the link's frame:
    second moments about the frame origin Σ = ½ tr(I_o) 1 − I_o, with I_o = I_c + m(|c|²1 − c cᵀ)
    (parallel axes), first moments m c, and the mass.
    """
    import numpy as np

    m, c = joint.mass, np.array(joint.com)
    inertia_origin = joint.inertia.matrix() + m * (c @ c * np.eye(3) - np.outer(c, c))
    sigma = 0.5 * np.trace(inertia_origin) * np.eye(3) - inertia_origin
    return {
        "Jxx": sigma[0, 0], "Jyy": sigma[1, 1], "Jzz": sigma[2, 2],
        "Jxy": sigma[0, 1], "Jxz": sigma[0, 2], "Jyz": sigma[1, 2],
        "mx": m * c[0], "my": m * c[1], "mz": m * c[2], "m": m,
    }


def pseudo_inertia_structure(joint: Joint, index: int) -> dict[str, se.Basic]:
    """J's entries as expressions in the file's nonzero parameters, with declared symmetries.

    Tells which entries are structurally zero and which are structurally equal.
    """
    i = index
    sym = lambda name, value: se.Symbol(f"{name}_{i}") if value != 0 else se.Integer(0)
    x, y, z = (sym(n, v) for n, v in zip(("cx", "cy", "cz"), joint.com))
    inertia = joint.inertia
    Ixx, Iyy, Izz = sym("Ixx", inertia.xx), sym("Iyy", inertia.yy), sym("Izz", inertia.zz)
    Ixy, Ixz, Iyz = sym("Ixy", inertia.xy), sym("Ixz", inertia.xz), sym("Iyz", inertia.yz)
    if "com_on_z" in joint.symmetry:
        x = y = se.Integer(0)
    if "principal" in joint.symmetry:
        Ixy = Ixz = Iyz = se.Integer(0)
    if "Ixx=Iyy" in joint.symmetry:
        Iyy = Ixx
    if "Iyy=Izz" in joint.symmetry:
        Izz = Iyy
    if "Ixx=Izz" in joint.symmetry:
        Izz = Ixx
    m = se.Symbol(f"m_{i}")
    half = se.Rational(1, 2)
    return {
        "Jxx": se.expand(half * (-Ixx + Iyy + Izz) + m * x**2),
        "Jyy": se.expand(half * (Ixx - Iyy + Izz) + m * y**2),
        "Jzz": se.expand(half * (Ixx + Iyy - Izz) + m * z**2),
        "Jxy": se.expand(-Ixy + m * x * y),
        "Jxz": se.expand(-Ixz + m * x * z),
        "Jyz": se.expand(-Iyz + m * y * z),
        "mx": m * x, "my": m * y, "mz": m * z, "m": m,
    }


ENTRY_DEFINITIONS = {
    "Jxx": "(-Ixx+Iyy+Izz)/2 + m x̄²", "Jyy": "(Ixx-Iyy+Izz)/2 + m ȳ²",
    "Jzz": "(Ixx+Iyy-Izz)/2 + m z̄²", "Jxy": "-Ixy + m x̄ ȳ", "Jxz": "-Ixz + m x̄ z̄",
    "Jyz": "-Iyz + m ȳ z̄", "mx": "m x̄", "my": "m ȳ", "mz": "m z̄", "m": "mass",
}


def _pseudo_inertia(table: _Table, joint: Joint, index: int) -> se.DenseMatrix:
    """The 4x4 pseudo-inertia matrix J_p of link ``index`` in its own frame."""
    values = pseudo_inertia_entries(joint)
    structure = pseudo_inertia_structure(joint, index)
    shared: dict[se.Basic, Expr] = {}
    entry: dict[str, Expr] = {}
    for name, expression in structure.items():
        if expression == 0:
            entry[name] = se.Integer(0)
        elif expression in shared:  # structurally equal to an earlier entry: one symbol
            entry[name] = shared[expression]
        else:
            entry[name] = table.constant(f"{name}{index}", values[name],
                                         f"link {index}: {ENTRY_DEFINITIONS[name]}")
            if entry[name] == 0:  # numerically zero in numeric mode
                continue
            shared[expression] = entry[name]
    e = entry
    return se.DenseMatrix(4, 4, [
        e["Jxx"], e["Jxy"], e["Jxz"], e["mx"],
        e["Jxy"], e["Jyy"], e["Jyz"], e["my"],
        e["Jxz"], e["Jyz"], e["Jzz"], e["mz"],
        e["mx"], e["my"], e["mz"], e["m"],
    ])


_WHAT = {"a": "DH length a", "d": "DH offset d", "px": "origin x", "py": "origin y",
         "pz": "origin z"}


def _symbolic_factors(table: _Table, factors, index: int) -> list[SymbolicFactor]:
    """frames.Factor → (kind, cos, sin) or (kind, length, 0): symbols or numbers."""
    out: list[SymbolicFactor] = []
    for factor in factors:
        if factor.rotation:
            stem = factor.name
            base = stem.rstrip("0123456789")
            what = {"a": "alpha", "th": "theta"}.get(base, base) + stem[len(base):]
            c, s = table.angle(f"c{stem}", f"s{stem}", factor.value, what)
            out.append((factor.kind, c, s if factor.sign > 0 else -s))
        else:
            what = _WHAT.get(factor.name.rstrip("0123456789"), factor.name)
            out.append((factor.kind, table.constant(factor.name, factor.value,
                                                    f"joint {index}: {what}"), se.Integer(0)))
    return out


def arm_parameters(arm: Arm, mode: Mode = "numeric") -> ArmParameters:
    """The arm's constants as symbols (``symbolic``) or numbers (``numeric``)."""
    table = _Table(mode)
    variables, before, after, J = [], [], [], []
    armature, viscous, coulomb = [], [], []
    links = effective_links(arm)
    for index, (geometry, link) in enumerate(zip(arm_geometry(arm), links), start=1):
        variable = joint_variable(index, link, geometry.offset)
        variables.append(variable)
        if variable.type == "R":
            table.unit_pairs.append((variable.cos, variable.sin))
        if link.form == "dh":  # symbols in the order they always had: d or theta, alpha, a
            rank = {"Tz": 0, "Rz": 0, "Rx": 1, "Tx": 2}
            _symbolic_factors(table, sorted(geometry.before + geometry.after,
                                            key=lambda f: rank[f.kind]), index)
        # the same symbol may come twice (an axis's angles before and after the motion)
        before.append(_symbolic_factors(table, geometry.before, index))
        after.append(_symbolic_factors(table, geometry.after, index))
        J.append(_pseudo_inertia(table, link, index))
        armature.append(table.constant(f"Ja{index}", link.rotor.reflected if link.rotor else 0.0,
                                       f"joint {index}: actuator inertia G² J_m"))
        friction = link.friction
        viscous.append(table.constant(f"Bv{index}", friction.viscous if friction else 0.0,
                                      f"joint {index}: viscous friction"))
        coulomb.append(table.constant(f"Fc{index}", friction.coulomb if friction else 0.0,
                                      f"joint {index}: Coulomb friction"))
    gravity = [table.constant(f"g{axis}", value, f"gravity, {axis} component (frame 0)")
               for axis, value in zip("xyz", gravity_in_base(arm))]
    pairs = list(dict.fromkeys(table.unit_pairs))
    return ArmParameters(mode, variables, before, after, J, gravity, table.values,
                         table.definitions, pairs, armature, viscous, coulomb)


def structure_key(arm: Arm) -> str:
    """A key that two arms share exactly when their symbolic derivations are the same.

    It is the symbolic parameter table itself (joint types and factors — convention and form
    —, which parameters are zero, exact angles, declared symmetries, gravity's zero pattern in
    frame 0) written out: a numeric edit that keeps every zero a zero keeps the key, so the
    cached derivation is reused.
    """
    params = arm_parameters(arm, "symbolic")
    parts = [
        "".join(v.type for v in params.variables),
        params.before, params.after, [list(J) for J in params.J], params.gravity,
        params.armature, params.viscous, params.coulomb,
    ]
    return repr(parts)


def parameter_values(arm: Arm) -> dict[se.Symbol, float]:
    """The values of the symbolic parameters of ``arm`` (the inputs of a symbolic evaluator)."""
    return arm_parameters(arm, "symbolic").values
