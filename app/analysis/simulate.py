"""Closed-loop simulation: what a simplified model costs in tracking (the paper's "for control").

The plant is the exact model (``app/dynamics/forward.py``: M(q) q̈ = τ − h(q, q̇), the drive's
J_a on M's diagonal, its friction in h). The controller uses a *controller model* F̂(q, q̇, q̈)
— the exact one, one simplified at a threshold ε (``simplify.simplify_at_threshold``), the
fewest-operation one within an error (``choose.choose_by_error``), or the exact one of an arm
whose inertial and drive parameters are perturbed by up to P % (seeded) — in one of three laws,
with e = q_d − q:

* ``computed-torque``: τ = F̂(q, q̇, q̈_d + K_d ė + K_p e), K_p = ω_n², K_d = 2 ζ ω_n: with the
  exact model the error obeys ë + K_d ė + K_p e = 0 on every joint, decoupled;
* ``pd-gravity``: τ = K_p' e + K_d' ė + ĝ(q), ĝ(q) = F̂(q, 0, 0) (sign(0) = 0: no friction);
* ``pd``: τ = K_p' e + K_d' ė,

where the independent-joint gains are K_p,i' = ω_n² m̂_i, K_d,i' = 2 ζ ω_n m̂_i with m̂_i the
controller model's M_ii (J_a included) at the start pose: each joint, taken alone with its
inertia at the start, is then a second-order loop of natural frequency ω_n and damping ζ.

Defaults (:data:`OMEGA`, :data:`ZETA`, :data:`STEP`): ω_n = 20 rad/s and ζ = 1. Critical damping
is the fastest error decay without overshoot (no joint overshoots towards a limit, and the
tracking error of a model is not hidden in an oscillation); 20 rad/s (3.2 Hz) is above the
content of a motion of a second or two (a 2 s quintic's is below 1 Hz) and below the first
structural resonances of arms of the PUMA's class (the rule of thumb keeps ω_n under half of
them, ~8 Hz and more for the PUMA), and it is 1/50 of the 1 kHz rate, so the loop is far from
the integrator's limit (RK4 is stable for |λ| h ≤ 2.78; here |λ| h = 0.02).

The integrator is the classical fixed-step fourth-order Runge–Kutta (RK4) at 1 kHz by default,
with the controller evaluated at every stage (a continuous-time controller: the desired motion
is sampled at the half steps, ``sample_motion`` at 2 × steps + 1 points). The closed loop is
smooth apart from torque clipping and Coulomb friction, so a fourth-order method is accurate
at that step (its error is far below any simplified model's: the exact model in computed
torque tracks the PUMA's 2 s quintic to ~1e-9 rad), and a fixed step keeps runs comparable
across models: every controller is evaluated at the same instants, the same number of times,
and an adaptive step would shrink on each friction sign change by an amount that depends on
the model. Torques beyond the limits (the arm's ``torque_limit``, or given) are clipped and
counted.

Speed: one RK4 step is four evaluations of the plant's M and h (one call to the compiled D
functions, ``StateDynamics``) and of the controller model (the simplified polynomials compiled
once by LLVM, or, for the exact model, the plant's own M and h at the same state, computed once
per stage), about 30 µs a stage on the PUMA (benchmarks/bench_simulate.py).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import symengine as se

from app.analysis.choose import choose_by_error
from app.analysis.codegen import build_program, exact_force_counts, force_polynomials
from app.analysis.error_bound import Box, workspace_box
from app.analysis.motion import (
    Samples,
    Trajectory,
    parse_motion,
    sample_motion,
    workspace_samples,
)
from app.analysis.significance import kept_terms, term_values
from app.analysis.simplify import SimplifiedForces, simplify_at_threshold, simplify_forces
from app.analysis.terms import all_force_terms
from app.dynamics.actuators import sign_symbols
from app.dynamics.arm import Arm
from app.dynamics.errors import FieldError
from app.dynamics.forward import StateDynamics
from app.dynamics.model import DerivedModel, derive, rate_symbols

Law = Literal["computed-torque", "pd-gravity", "pd"]
Progress = Callable[[float, str], None]
"""progress(fraction done, stage): what a job of the web's pool reports."""
LAWS: tuple[Law, ...] = ("computed-torque", "pd-gravity", "pd")
OMEGA = 20.0
"""Default natural frequency ω_n of the error dynamics, rad/s (module docstring)."""
ZETA = 1.0
"""Default damping ratio ζ: critical damping."""
STEP = 1e-3
"""Default integrator step, s (1 kHz)."""
MAX_STEPS = 1_000_000
"""Steps a simulation may take (1000 s at 1 kHz)."""
MAX_PERTURB = 90.0
"""The largest perturbation, percent: a factor 1 − P/100 must stay positive."""


class SimulationError(FieldError):
    """Bad simulation input at its field: ``("controller",)``, ``("step",)``, ..."""


# --------------------------------------------------------------------------- controller models


@dataclass
class ControllerModel:
    """The model the controller computes with, and what it costs.

    ``forces`` is F̂(q, q̇, q̈) at one state (1-D arrays); None means the plant's own exact
    model, whose M and h the simulation computes once per stage for both."""

    kind: Literal["exact", "threshold", "error", "perturbed"]
    forces: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray] | None
    ops: dict[str, int]
    details: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, **self.ops, **self.details}


LLVM_OPT_LEVEL = 1
"""LLVM's optimisation level for the controller models: a sweep's stacked models (the iiwa 7's
nine with M̂'s diagonal kept) compile in 0.46 s at 1 against 1.53 s at symengine's default 3,
for the same ~9 µs a call (0: 0.15 s, but 16 µs a call)."""


def _compile(inputs: list[se.Symbol], outputs: list[se.Basic]):
    try:
        return se.Lambdify(inputs, outputs, cse=True, backend="llvm", opt_level=LLVM_OPT_LEVEL)
    except (RuntimeError, ValueError, TypeError):  # a symengine build without LLVM
        return se.Lambdify(inputs, outputs, cse=True)


class PolynomialForces:
    """Simplified F̂_1..F̂_n (polynomials in a basis, q̇, q̈, sign(q̇)) at one state, compiled
    once, when first called (a sweep never calls it: :class:`StackedForces` compiles its
    models together); the basis variables (sin/cos of sums of joint angles, lengths) from q
    by one matrix product."""

    def __init__(self, model: DerivedModel, simplified: SimplifiedForces) -> None:
        n = self.n = model.n
        basis = simplified.basis
        qd, qdd = rate_symbols(n)
        self._function: Any = None
        variables = basis.variables
        self._sums = np.zeros((len(variables), n))
        for row, variable in enumerate(variables):
            self._sums[row, [j - 1 for j in variable.joints]] = 1.0
        self._offsets = np.array([v.offset for v in variables], dtype=float)
        kinds = np.array([v.kind for v in variables])
        self._sin = np.flatnonzero(kinds == "sin")
        self._cos = np.flatnonzero(kinds == "cos")
        self._length = np.flatnonzero(kinds == "length")
        self._m = len(variables)
        self._inputs = np.empty((1, self._m + 3 * n))
        self.symbols = basis.symbols + qd + qdd + sign_symbols(n)
        self.polynomials = list(simplified.polynomials)

    def __call__(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        if self._function is None:
            self._function = _compile(self.symbols, self.polynomials)
        m, n, row = self._m, self.n, self._inputs[0]
        arguments = self._sums @ q + self._offsets
        row[self._sin] = np.sin(arguments[self._sin])
        row[self._cos] = np.cos(arguments[self._cos])
        row[self._length] = arguments[self._length]
        row[m: m + n] = qd
        row[m + n: m + 2 * n] = qdd
        row[m + 2 * n:] = np.sign(qd)
        return np.asarray(self._function(self._inputs)).reshape(-1)


class StackedForces:
    """Several :class:`PolynomialForces`, each at its own state, in one compiled routine (the
    symbols of model k renamed ``<name>_m<k>``): a sweep of models simulated in lockstep
    evaluates all its simplified controllers in one call a stage."""

    def __init__(self, parts: Sequence[PolynomialForces]) -> None:
        n = self.n = parts[0].n
        self.count = len(parts)
        inputs: list[se.Symbol] = []
        outputs: list[se.Basic] = []
        for k, part in enumerate(parts):
            renamed = {symbol: se.Symbol(f"{symbol}_m{k}") for symbol in part.symbols}
            inputs += [renamed[symbol] for symbol in part.symbols]
            outputs += [p.xreplace(renamed) for p in part.polynomials]
        self._function = _compile(inputs, outputs)
        arguments = sum(part._m for part in parts)
        self._sums = np.zeros((arguments, self.count * n))
        self._offsets = np.concatenate([part._offsets for part in parts])
        where = {"sin": ([], []), "cos": ([], []), "length": ([], [])}  # (row, argument)
        rates = np.empty((3, self.count, n), dtype=int)  # row positions of q̇, q̈, sign(q̇)
        row = argument = 0
        for k, part in enumerate(parts):
            self._sums[argument: argument + part._m, k * n: (k + 1) * n] = part._sums
            for kind, indices in (("sin", part._sin), ("cos", part._cos),
                                  ("length", part._length)):
                where[kind][0].extend(row + indices)
                where[kind][1].extend(argument + indices)
            for r in range(3):
                rates[r, k] = row + part._m + r * n + np.arange(n)
            row += part._m + 3 * n
            argument += part._m
        self._where = {kind: (np.array(rows, dtype=int), np.array(args, dtype=int))
                       for kind, (rows, args) in where.items()}
        self._rates = rates
        self._inputs = np.empty((1, row))

    def __call__(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """F̂ of model k at (q[k], q̇[k], q̈[k]), each (K, n) → (K, n)."""
        row = self._inputs[0]
        arguments = self._sums @ q.reshape(-1) + self._offsets
        rows, args = self._where["sin"]
        row[rows] = np.sin(arguments[args])
        rows, args = self._where["cos"]
        row[rows] = np.cos(arguments[args])
        rows, args = self._where["length"]
        row[rows] = arguments[args]
        row[self._rates[0]] = qd
        row[self._rates[1]] = qdd
        row[self._rates[2]] = np.sign(qd)
        return np.asarray(self._function(self._inputs)).reshape(self.count, self.n)


def _ops(program) -> dict[str, int]:
    return program.ops.as_dict()


def _names(n: int) -> list[str]:
    return [f"F{i}" for i in range(1, n + 1)]


def exact_controller(model: DerivedModel, *, counts: bool = True) -> ControllerModel:
    """The plant's own model (its M and h shared with the plant at each stage)."""
    details: dict[str, Any] = {}
    ops: dict[str, int] = {}
    if counts:
        exact = exact_force_counts(model)
        ops, details["form"] = exact["exact"], exact["exact_form"]
    return ControllerModel("exact", None, ops, details)


SWEEP_SEARCH = 0
"""Random Horner orders a sweep's models are counted with (``build_program``'s ``search``):
none, only codegen's fixed orders, whose program ``simplify_forces`` has already built to
choose the basis. `termscope codegen --threshold` also tries 8–40 random orders: 0–4.3 % fewer
operations on the library arms, and ~3/5 of a 10-model sweep's time on the iiwa 7
(docs/simulation.md, "Speed")."""


def _reduced_controller(model: DerivedModel, reduced: SimplifiedForces, kind: str,
                        details: dict[str, Any], counts: bool, search: int | None = None
                        ) -> ControllerModel:
    """``search``: random Horner orders for the counts (None: codegen's default; 0: the
    fixed orders only, :data:`SWEEP_SEARCH`)."""
    ops = {}
    if counts:
        program = reduced.program if search == 0 and reduced.program is not None else (
            build_program(model, reduced.polynomials, _names(model.n), basis=reduced.basis,
                          search=search))
        ops = _ops(program)
    details = {**details, "form": "lagrange", "monomials": {
        "kept": reduced.monomials_kept, "of": reduced.monomials_exact}}
    return ControllerModel(kind, PolynomialForces(model, reduced), ops, details)


def _dense(model: DerivedModel, kind: str, details: dict[str, Any], counts: bool
           ) -> ControllerModel:
    """A dense arm (factored representation) has no terms to drop: the exact model."""
    exact = exact_controller(model, counts=counts)
    note = (f"no simplified model: {model.representation_reason}; the exact model is used "
            "(error 0)")
    return ControllerModel(kind, None, exact.ops, {**exact.details, **details, "note": note})


KeepInertia = Literal["diagonal", "all"]
KEEP_INERTIA: tuple[KeepInertia, ...] = ("diagonal", "all")
_KEPT_KINDS: dict[str, tuple[str, ...]] = {
    "diagonal": ("effective_inertia", "actuator_inertia"),
    "all": ("effective_inertia", "actuator_inertia", "coupling_inertia")}
"""The inertia terms each ``keep_inertia`` keeps whole: M̂'s diagonal (D_ii q̈_i and the
rotor's J_a,i q̈_i), or the whole of M̂ (the coupling D_ij q̈_j too)."""


def keep_inertia_simplified(model: DerivedModel, samples: Samples, threshold: float,
                            keep: KeepInertia) -> SimplifiedForces:
    """The model simplified at ε with the inertia terms of ``keep`` kept whole, every one
    of their sub-terms too, whatever their share.

    Why: computed torque multiplies its feedback by M̂ and the PD laws' gains are ω_n² m̂_i,
    so a q̈_i term that is insignificant in F_i (the Stanford wrist's 0.0022 q̈_4 beside its
    gravity load) can be the whole of a joint's loop gain (docs/simulation.md). The rest of
    F is simplified as :func:`simplify_at_threshold` does; the kept inertia is added whole,
    in the basis the rest was written in."""
    kinds = _KEPT_KINDS[keep]
    kept = kept_terms(term_values(model, samples), threshold)
    inertia = [[t for t in terms if t.kind in kinds] for terms in all_force_terms(model)]
    rest = [[t for t in terms if t.kind not in kinds] for terms in kept]
    reduced = simplify_forces(model, samples, threshold, force_polynomials(model, rest))
    whole = [reduced.basis.convert(f) for f in force_polynomials(model, inertia)]
    polynomials = [se.expand(a + b) for a, b in zip(reduced.polynomials, whole)]
    added = sum(len(se.Add.make_args(f)) for f in whole if f != 0)
    return SimplifiedForces(polynomials, reduced.basis, reduced.monomials_exact,
                            reduced.monomials_kept + added, threshold)


def threshold_controller(model: DerivedModel, samples: Samples, threshold: float, *,
                         counts: bool = True, keep_inertia: KeepInertia | None = None,
                         search: int | None = None) -> ControllerModel:
    """The model simplified at ε = ``threshold`` on ``samples`` (terms, then sub-terms, of
    share ≥ ε: what `termscope codegen --threshold` generates); with ``keep_inertia`` its
    inertia terms kept whole (:func:`keep_inertia_simplified`); ``search``: the counts'
    random Horner orders (:func:`_reduced_controller`)."""
    if not (isinstance(threshold, float | int) and math.isfinite(threshold)
            and 0 <= threshold < 1):
        raise SimulationError(("threshold",), "give a threshold in [0, 1), e.g. 0.01")
    if keep_inertia is not None and keep_inertia not in KEEP_INERTIA:
        raise SimulationError(("keep_inertia",), f"one of {', '.join(KEEP_INERTIA)}")
    details: dict[str, Any] = {"threshold": threshold}
    if keep_inertia is not None:
        details["keep_inertia"] = keep_inertia
    if model.representation == "factored":
        return _dense(model, "threshold", details, counts)
    reduced = (simplify_at_threshold(model, samples, threshold) if keep_inertia is None
               else keep_inertia_simplified(model, samples, threshold, keep_inertia))
    return _reduced_controller(model, reduced, "threshold", details, counts, search)


def error_controller(model: DerivedModel, samples: Samples, target: float,
                     box: Box | None = None, *, counts: bool = True) -> ControllerModel:
    """The fewest-operation threshold model whose worst error (over ``box``, or along
    ``samples`` without one) is ≤ ``target`` (``choose.choose_by_error``)."""
    choice = choose_by_error(model, samples, box, target)
    chosen = choice.chosen
    details: dict[str, Any] = {"target": target, "threshold": chosen.threshold,
                               "worst": chosen.error.worst if chosen.error else 0.0}
    if chosen.reduced is None:
        if model.representation == "factored":
            return _dense(model, "error", details, counts)
        return ControllerModel("error", None, exact_controller(model, counts=counts).ops,
                               details)
    return _reduced_controller(model, chosen.reduced, "error", details, counts)


def perturbed_arm(arm: Arm, percent: float, seed: int = 0) -> Arm:
    """``arm`` with every link's mass, centre-of-mass vector, inertia tensor, rotor inertia
    and friction coefficients each scaled by its own factor 1 + δ, δ uniform in
    [−percent, +percent] % (seeded). A vector or tensor is scaled as a whole, so it stays
    physical and keeps its declared symmetries; the kinematics (DH or origins) and gravity
    are not perturbed: the model's error is in the inertial parameters, as identified ones'."""
    if not (math.isfinite(percent) and 0 <= percent <= MAX_PERTURB):
        raise SimulationError(("perturb",), f"give a percentage from 0 to {MAX_PERTURB:g}")
    rng = np.random.default_rng(seed)

    def factor() -> float:
        return float(1.0 + rng.uniform(-percent, percent) / 100.0)

    def body(item, update: dict[str, Any] | None = None):
        inertia = item.inertia
        s = factor()
        scaled = inertia.model_copy(update={k: getattr(inertia, k) * s
                                            for k in ("xx", "yy", "zz", "xy", "xz", "yz")})
        c = factor()
        return item.model_copy(update={"mass": item.mass * factor(),
                                       "com": tuple(x * c for x in item.com),
                                       "inertia": scaled, **(update or {})})

    joints = []
    for joint in arm.joints:
        update: dict[str, Any] = {}
        if joint.rotor is not None:
            update["rotor"] = joint.rotor.model_copy(
                update={"inertia": joint.rotor.inertia * factor()})
        if joint.friction is not None:
            update["friction"] = joint.friction.model_copy(
                update={"viscous": joint.friction.viscous * factor(),
                        "coulomb": joint.friction.coulomb * factor()})
        joints.append(body(joint, update))
    tool = body(arm.tool) if arm.tool is not None else None
    return arm.model_copy(update={"joints": tuple(joints) if isinstance(arm.joints, tuple)
                                  else joints, "tool": tool})


class _ExactForces:
    """The exact model of another arm (a perturbed one) at one state: M q̈ + h."""

    def __init__(self, model: DerivedModel) -> None:
        self._dynamics = StateDynamics(model)

    def __call__(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return self._dynamics.forces(q, qd, qdd)


def perturbed_controller(arm: Arm, percent: float, seed: int = 0, *, counts: bool = True
                         ) -> ControllerModel:
    """The exact model of :func:`perturbed_arm` (the structure is the arm's)."""
    model = derive(perturbed_arm(arm, percent, seed), "numeric")
    exact = exact_controller(model, counts=counts)
    return ControllerModel("perturbed", _ExactForces(model), exact.ops,
                           {**exact.details, "perturb": percent, "seed": seed})


# --------------------------------------------------------------------------- the integrator


Torque = Callable[[int, np.ndarray, np.ndarray, tuple], np.ndarray]
"""τ(half-step index, q, q̇, the plant's (M, h, gravity) at that state) → (n,)."""


@dataclass(frozen=True)
class Run:
    """An integration: states and applied torques at every step (steps + 1 rows), and the
    clipping counts (per joint, over every controller evaluation: 4 per step)."""

    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    clipped: np.ndarray
    peak_demand: np.ndarray
    evaluations: int


def _rk4(stage: Callable[[int, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
         q: np.ndarray, qd: np.ndarray, step: float, steps: int, out_q: np.ndarray,
         out_qd: np.ndarray, out_tau: np.ndarray,
         progress: Callable[[float], None] | None = None) -> None:
    """Classical RK4 of q̈ = stage(index, q, q̇) (and the torque applied) over ``steps``
    steps from (q, q̇), into ``out_*`` (steps + 1 rows). ``index`` counts half steps, so the
    controller reads the desired motion at t_k, t_k + h/2, t_k + h. One run or a batch alike
    (the arrays' leading axes); ``progress(k / steps)`` every twentieth of the steps."""
    half = step / 2
    every = max(1, steps // 20) if progress is not None else steps + 1
    with np.errstate(over="ignore", invalid="ignore"):  # a diverging run: checked after
        for k in range(steps):
            if k and k % every == 0:
                progress(k / steps)
            out_q[k], out_qd[k] = q, qd
            a1, out_tau[k] = stage(2 * k, q, qd)
            v2 = qd + half * a1
            a2, _ = stage(2 * k + 1, q + half * qd, v2)
            v3 = qd + half * a2
            a3, _ = stage(2 * k + 1, q + half * v2, v3)
            v4 = qd + step * a3
            a4, _ = stage(2 * k + 2, q + step * v3, v4)
            q = q + (step / 6) * (qd + 2 * v2 + 2 * v3 + v4)
            qd = qd + (step / 6) * (a1 + 2 * a2 + 2 * a3 + a4)
        out_q[steps], out_qd[steps] = q, qd
        _, out_tau[steps] = stage(2 * steps, q, qd)


def integrate(plant: StateDynamics, torque: Torque, q0: np.ndarray, qd0: np.ndarray,
              step: float, steps: int, limits: np.ndarray | None = None) -> Run:
    """RK4 of q̈ = M⁻¹ (τ − h) from (q0, q̇0) over ``steps`` steps of ``step`` s, the torque
    evaluated at every stage (half-step indices 2k, 2k+1, 2k+1, 2k+2) and clipped to ±limits
    (inf: none)."""
    n = plant.n
    q, qd = np.array(q0, dtype=float), np.array(qd0, dtype=float)
    out_q, out_qd, out_tau = (np.empty((steps + 1, n)) for _ in range(3))
    clipped = np.zeros(n, dtype=int)
    peak = np.zeros(n)
    bound = np.full(n, np.inf) if limits is None else np.asarray(limits, float)
    clipping = bool(np.isfinite(bound).any())
    solve = np.linalg.solve

    def stage(index: int, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nonlocal peak
        terms = plant.terms(q, qd)
        tau = torque(index, q, qd, terms)
        if clipping:
            over = np.abs(tau) > bound
            if over.any():
                clipped[over] += 1
                peak = np.maximum(peak, np.abs(tau))
                tau = np.clip(tau, -bound, bound)
        return solve(terms[0], tau - terms[1]), tau

    _rk4(stage, q, qd, step, steps, out_q, out_qd, out_tau)
    if not np.isfinite(out_q).all():
        raise SimulationError(("step",), "the simulation diverged (states not finite): a "
                                         "smaller --step, or lower gains")
    return Run(out_q, out_qd, out_tau, clipped, peak, 4 * steps + 1)


# --------------------------------------------------------------------------- control laws


def _diagonal_inertia(plant: StateDynamics, controller: ControllerModel, q0: np.ndarray
                      ) -> np.ndarray:
    """m̂_i: the controller model's M_ii at q0 (J_a included)."""
    zero = np.zeros(plant.n)
    if controller.forces is None:
        return np.diag(plant.terms(q0, zero)[0]).copy()
    rest = controller.forces(q0, zero, zero)
    return np.array([controller.forces(q0, zero, unit)[i] - rest[i]
                     for i, unit in enumerate(np.eye(plant.n))])


def control_law(law: Law, controller: ControllerModel, desired: Trajectory, omega: float,
                zeta: float, inertia: np.ndarray) -> tuple[Torque, dict[str, Any]]:
    """The torque function of ``law`` with the desired motion at the half steps, and its
    gains as data."""
    qd_, vd_, ad_ = desired.q, desired.qd, desired.qdd
    forces = controller.forces
    if law == "computed-torque":
        kp, kd = omega**2, 2 * zeta * omega

        def torque(i: int, q, qd, terms) -> np.ndarray:
            v = ad_[i] + kd * (vd_[i] - qd) + kp * (qd_[i] - q)
            if forces is None:
                return terms[0] @ v + terms[1]
            return forces(q, qd, v)

        return torque, {"kp": kp, "kd": kd, "units": "per unit inertia (1/s², 1/s)"}
    kp_i, kd_i = omega**2 * inertia, 2 * zeta * omega * inertia
    gains = {"kp": kp_i.tolist(), "kd": kd_i.tolist(),
             "units": "N·m/rad, N·m·s/rad (N/m, N·s/m for prismatic joints)",
             "inertia": inertia.tolist()}
    if law == "pd":
        def torque(i: int, q, qd, terms) -> np.ndarray:
            return kp_i * (qd_[i] - q) + kd_i * (vd_[i] - qd)

        return torque, gains
    zero = np.zeros(len(inertia))

    def torque(i: int, q, qd, terms) -> np.ndarray:
        gravity = terms[2] if forces is None else forces(q, zero, zero)
        return kp_i * (qd_[i] - q) + kd_i * (vd_[i] - qd) + gravity

    return torque, gains


# --------------------------------------------------------------------------- the simulation


def desired_motion(arm: Arm, motion: Any, step: float) -> tuple[Trajectory, float, int]:
    """The motion sampled at the integrator's half steps (2 × steps + 1 points over its
    duration), the step actually taken (duration / steps) and the number of steps."""
    if not (isinstance(step, float | int) and math.isfinite(step) and step > 0):
        raise SimulationError(("step",), "give a step > 0 in seconds, e.g. 0.001")
    spec = parse_motion(motion)
    first = sample_motion(arm, spec)
    duration = float(first.t[-1] - first.t[0])
    steps = max(1, math.ceil(duration / step - 1e-9))
    if steps > MAX_STEPS:
        raise SimulationError(("step",), f"{steps} steps: at most {MAX_STEPS} (a larger step "
                                         "or a shorter motion)")
    fine = sample_motion(arm, spec.model_copy(update={"samples": 2 * steps + 1}))
    return fine, duration / steps, steps


def check_limits(n: int, limits: Sequence[float] | None) -> np.ndarray:
    """Torque limits (n,) > 0 (inf: none), or a SimulationError at ``torque_limit``."""
    if limits is None:
        return np.full(n, np.inf)
    values = np.asarray(limits, dtype=float).reshape(-1)
    if len(values) != n:
        raise SimulationError(("torque_limit",), f"give {n} limits, one per joint, got "
                                                 f"{len(values)}")
    if np.isnan(values).any() or (values <= 0).any():
        raise SimulationError(("torque_limit",), "limits must be > 0 (inf: no limit)")
    return values


def arm_torque_limits(arm: Arm) -> np.ndarray:
    """The arm's ``torque_limit`` per joint (inf where a joint has none)."""
    return np.array([j.torque_limit if j.torque_limit is not None else np.inf
                     for j in arm.joints], dtype=float)


def _errors(e: np.ndarray) -> dict[str, list[float]]:
    return {"max": np.abs(e).max(axis=0).tolist(),
            "rms": np.sqrt(np.mean(e**2, axis=0)).tolist()}


@dataclass(frozen=True)
class Simulation:
    """A closed-loop run and what it was run with."""

    t: np.ndarray
    q: np.ndarray
    q_desired: np.ndarray
    tau: np.ndarray
    law: Law
    controller: ControllerModel
    gains: dict[str, Any]
    step: float
    steps: int
    limits: np.ndarray
    run: Run
    warnings: tuple[str, ...] = ()

    @property
    def error(self) -> np.ndarray:
        return self.q_desired - self.q

    def tracking_error(self) -> dict[str, list[float]]:
        """Per joint, max and RMS of |q_d − q| over the step points (rad, or m)."""
        return _errors(self.error)

    def as_dict(self, *, series: bool = True) -> dict[str, Any]:
        limited = np.isfinite(self.limits)
        result: dict[str, Any] = {
            "tracking_error": self.tracking_error(),
            "model": self.controller.as_dict(),
            "controller": {"law": self.law, **self.gains},
            "integrator": {"method": "rk4", "step": self.step, "steps": self.steps,
                           "evaluations": self.run.evaluations},
            "torque_limit": {
                "limits": [float(x) if ok else None for x, ok in zip(self.limits, limited)],
                "clipped": self.run.clipped.tolist(),
                "peak_demand": [float(x) if c else None
                                for x, c in zip(self.run.peak_demand, self.run.clipped)],
                "of": self.run.evaluations},
        }
        if self.warnings:
            result["warnings"] = list(self.warnings)
        if series:
            result = {"t": self.t.tolist(), "q": self.q.tolist(),
                      "q_desired": self.q_desired.tolist(), "tau": self.tau.tolist(),
                      **result}
        return result


def feedback_warnings(law: Law, inertia: np.ndarray) -> tuple[str, ...]:
    """A joint whose controller model has no inertia m̂_i at the start pose gets no feedback
    there: computed torque multiplies K_p e + K_d ė by M̂, the PD laws' gains are ω_n² m̂_i.
    A simplified model drops a q̈_i term that is small beside F_i's peak (a wrist's inertia
    beside its gravity load), or that the samples never excite (a joint the motion holds
    still)."""
    scale = float(np.abs(inertia).max()) if len(inertia) else 0.0
    return tuple(
        f"joint {i + 1}: the controller's model has no inertia at the start pose (M_ii = "
        f"{value:.3g}: its qdd_{i + 1} terms there were dropped as insignificant in "
        f"F_{i + 1}), so {law} gives the joint no feedback there"
        for i, value in enumerate(inertia) if value <= 1e-9 * scale)


RK4_LIMIT = 2.78
"""RK4's stability limit on the negative real axis, |λ| h (2.83 on the imaginary axis)."""


def step_warnings(omega: float, zeta: float, step: float) -> tuple[str, ...]:
    """The error dynamics' fastest pole, ω_n (ζ + √(ζ² − 1)) (ω_n for ζ < 1), times the step
    beyond RK4's stability: the run says more about the integrator than about the model."""
    fastest = omega * (zeta + math.sqrt(max(zeta * zeta - 1.0, 0.0)))
    if fastest * step <= RK4_LIMIT:
        return ()
    return (f"the error dynamics' fastest pole times the step, {fastest * step:.3g}, exceeds "
            f"RK4's stability limit {RK4_LIMIT}: a smaller --step or a lower --omega",)


def check_gains(omega: float, zeta: float) -> None:
    """ω_n and ζ are numbers > 0, or a SimulationError at ``omega`` / ``zeta``."""
    for name, value in (("omega", omega), ("zeta", zeta)):
        if not (isinstance(value, float | int) and math.isfinite(value) and value > 0):
            raise SimulationError((name,), "must be a number > 0")


def simulate(model: DerivedModel, desired: Trajectory, step: float, steps: int, *,
             law: Law = "computed-torque", controller: ControllerModel | None = None,
             omega: float = OMEGA, zeta: float = ZETA, limits: np.ndarray | None = None,
             plant: StateDynamics | None = None) -> Simulation:
    """Track ``desired`` (sampled at the half steps: :func:`desired_motion`) with ``law`` and
    ``controller`` (default: the exact model) on the exact plant of ``model``, from the
    desired start (on the motion: q_d(0), q̇_d(0))."""
    if law not in LAWS:
        raise SimulationError(("controller",), f"one of {', '.join(LAWS)}")
    check_gains(omega, zeta)
    controller = controller or exact_controller(model, counts=False)
    plant = plant or StateDynamics(model)
    limits = check_limits(model.n, None if limits is None else limits)
    q0, v0 = desired.q[0], desired.qd[0]
    inertia = _diagonal_inertia(plant, controller, q0)
    torque, gains = control_law(law, controller, desired, omega, zeta, inertia)
    run = integrate(plant, torque, q0, v0, step, steps, limits)
    points = slice(0, 2 * steps + 1, 2)
    return Simulation(desired.t[points], run.q, desired.q[points], run.tau, law, controller,
                      {"omega": omega, "zeta": zeta, **gains}, step, steps, limits, run,
                      feedback_warnings(law, inertia) + step_warnings(omega, zeta, step))


# --------------------------------------------------------------------------- models in lockstep


ManyTorque = Callable[[int, np.ndarray, np.ndarray, tuple], np.ndarray]
"""τ of K runs (half-step index, q (K, n), q̇ (K, n), the plant's batched terms) → (K, n)."""


def integrate_many(plant: StateDynamics, torque: ManyTorque, q0: np.ndarray, qd0: np.ndarray,
                   step: float, steps: int, limits: np.ndarray,
                   progress: Callable[[float], None] | None = None) -> list[Run]:
    """:func:`integrate` of K runs in lockstep (q0, q̇0 (K, n)): the plant's M and h of all K
    states in one call a stage (``StateDynamics.terms_many``), one batched solve;
    ``progress(fraction of the steps)`` about twenty times (a sweep's job shows it)."""
    count, n = q0.shape
    q, qd = np.array(q0, dtype=float), np.array(qd0, dtype=float)
    out_q, out_qd, out_tau = (np.empty((steps + 1, count, n)) for _ in range(3))
    clipped = np.zeros((count, n), dtype=int)
    peak = np.zeros((count, n))
    bound = np.asarray(limits, float)
    clipping = bool(np.isfinite(bound).any())

    def stage(index: int, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nonlocal peak
        terms = plant.terms_many(q, qd)
        tau = torque(index, q, qd, terms)
        if clipping:
            over = np.abs(tau) > bound
            if over.any():
                clipped[over] += 1
                peak = np.maximum(peak, np.where(over, np.abs(tau), 0.0))
                tau = np.clip(tau, -bound, bound)
        return np.linalg.solve(terms[0], (tau - terms[1])[..., None])[..., 0], tau

    _rk4(stage, q, qd, step, steps, out_q, out_qd, out_tau, progress)
    return [Run(out_q[:, r], out_qd[:, r], out_tau[:, r], clipped[r], peak[r], 4 * steps + 1)
            for r in range(count)]


class _ManyForces:
    """F̂ of K controller models at K states: the plant's own (shared rows), the simplified
    ones stacked in one routine, any other one by one."""

    def __init__(self, controllers: Sequence[ControllerModel]) -> None:
        self.count = len(controllers)
        self.shared = [k for k, c in enumerate(controllers) if c.forces is None]
        self.stacked_rows = [k for k, c in enumerate(controllers)
                             if isinstance(c.forces, PolynomialForces)]
        self.stacked = (StackedForces([controllers[k].forces for k in self.stacked_rows])
                        if self.stacked_rows else None)
        self.others = [(k, c.forces) for k, c in enumerate(controllers)
                       if c.forces is not None and k not in self.stacked_rows]

    def __call__(self, q, qd, qdd, terms, *, gravity: bool = False) -> np.ndarray:
        """F̂_k(q_k, q̇_k, q̈_k), or F̂_k(q_k, 0, 0) with ``gravity``."""
        out = np.empty_like(q)
        if gravity:
            qd = qdd = np.zeros_like(q)
        if self.shared:
            rows = self.shared
            M, h, g = terms
            out[rows] = g[rows] if gravity else (
                np.einsum("kij,kj->ki", M[rows], qdd[rows]) + h[rows])
        if self.stacked is not None:
            rows = self.stacked_rows
            out[rows] = self.stacked(q[rows], qd[rows], qdd[rows])
        for k, forces in self.others:
            out[k] = forces(q[k], qd[k], qdd[k])
        return out

    def diagonal_inertia(self, plant: StateDynamics, q0: np.ndarray) -> np.ndarray:
        """m̂_i of every model at ``q0`` (K, n), as :func:`_diagonal_inertia` computes it
        for one, by n + 1 calls of the stacked routine: the models are compiled once, together,
        not each alone as well."""
        n = len(q0)
        states = np.repeat(np.asarray(q0, float)[None], self.count, axis=0)
        zero = np.zeros_like(states)
        terms = plant.terms_many(states, zero)
        rest = self(states, zero, zero, terms)
        inertia = np.empty_like(states)
        for i in range(n):
            unit = zero.copy()
            unit[:, i] = 1.0
            inertia[:, i] = self(states, zero, unit, terms)[:, i] - rest[:, i]
        if self.shared:  # the plant's own M_ii, exactly
            inertia[self.shared] = np.diagonal(terms[0][self.shared], axis1=1, axis2=2)
        return inertia


def simulate_many(model: DerivedModel, desired: Trajectory, step: float, steps: int,
                  controllers: Sequence[ControllerModel], *, law: Law = "computed-torque",
                  omega: float = OMEGA, zeta: float = ZETA, limits: np.ndarray | None = None,
                  plant: StateDynamics | None = None,
                  progress: Callable[[float], None] | None = None) -> list[Simulation]:
    """:func:`simulate` of several controller models on the same plant and motion, run in
    lockstep (the same result as one by one, in a fraction of the time); ``progress``
    (the fraction of steps done) as :func:`integrate_many`."""
    if law not in LAWS:
        raise SimulationError(("controller",), f"one of {', '.join(LAWS)}")
    check_gains(omega, zeta)
    plant = plant or StateDynamics(model)
    limits = check_limits(model.n, None if limits is None else limits)
    count = len(controllers)
    q0, v0 = desired.q[0], desired.qd[0]
    forces = _ManyForces(controllers)
    inertia = forces.diagonal_inertia(plant, q0)
    qd_, vd_, ad_ = desired.q, desired.qd, desired.qdd
    kp, kd = omega**2, 2 * zeta * omega
    kp_i, kd_i = kp * inertia, kd * inertia
    if law == "computed-torque":
        def torque(i: int, q, qd, terms) -> np.ndarray:
            return forces(q, qd, ad_[i] + kd * (vd_[i] - qd) + kp * (qd_[i] - q), terms)
    elif law == "pd":
        def torque(i: int, q, qd, terms) -> np.ndarray:
            return kp_i * (qd_[i] - q) + kd_i * (vd_[i] - qd)
    else:
        def torque(i: int, q, qd, terms) -> np.ndarray:
            return (kp_i * (qd_[i] - q) + kd_i * (vd_[i] - qd)
                    + forces(q, qd, qd, terms, gravity=True))
    runs = integrate_many(plant, torque, np.repeat(q0[None], count, axis=0),
                          np.repeat(v0[None], count, axis=0), step, steps, limits,
                          progress=progress)
    points = slice(0, 2 * steps + 1, 2)
    simulations = []
    for k, (controller, run) in enumerate(zip(controllers, runs)):
        # a run that diverged keeps its non-finite states (its errors are inf or nan); the
        # others are not stopped for it
        _, gains = control_law(law, controller, desired, omega, zeta, inertia[k])
        simulations.append(Simulation(desired.t[points], run.q, desired.q[points], run.tau,
                                      law, controller, {"omega": omega, "zeta": zeta, **gains},
                                      step, steps, limits, run,
                                      feedback_warnings(law, inertia[k])
                                      + step_warnings(omega, zeta, step)))
    return simulations


# --------------------------------------------------------------------------- orchestration


def controller_for(arm: Arm, model: DerivedModel, samples: Samples, *,
                   threshold: float | None = None, error: float | None = None,
                   perturb: float | None = None, seed: int = 0, box: Box | None = None,
                   counts: bool = True, keep_inertia: KeepInertia | None = None
                   ) -> ControllerModel:
    """The controller model asked for: at most one of ``threshold`` (ε), ``error`` (a
    target, over ``box`` or along ``samples``) and ``perturb`` (percent, ``seed``); none:
    the exact model. Simplified models are chosen on ``samples``; ``keep_inertia`` keeps a
    threshold model's inertia terms whole (with a threshold only)."""
    given = [name for name, value in (("threshold", threshold), ("error", error),
                                      ("perturb", perturb)) if value is not None]
    if len(given) > 1:
        raise SimulationError((given[1],), f"give one of --threshold, --error and --perturb "
                                           f"(got {given[0]} and {given[1]})")
    if keep_inertia is not None and threshold is None:
        raise SimulationError(("keep_inertia",), "keeps a threshold model's inertia terms: "
                                                 "give it with --threshold")
    if threshold is not None:
        return threshold_controller(model, samples, threshold, counts=counts,
                                    keep_inertia=keep_inertia)
    if error is not None:
        return error_controller(model, samples, error, box, counts=counts)
    if perturb is not None:
        return perturbed_controller(arm, perturb, seed, counts=counts)
    return exact_controller(model, counts=counts)


def run_simulation(arm: Arm, motion: Any, *, law: Law = "computed-torque",
                   threshold: float | None = None, error: float | None = None,
                   perturb: float | None = None, seed: int = 0, workspace: Any = None,
                   step: float = STEP, omega: float = OMEGA, zeta: float = ZETA,
                   limits: Sequence[float] | None = None, series: bool = True,
                   keep_inertia: KeepInertia | None = None,
                   model: DerivedModel | None = None) -> dict[str, Any]:
    """`termscope simulate`: ``motion`` (a motion document) tracked on ``arm``'s exact plant;
    simplified models chosen along the motion's own samples, or on the workspace's samples
    (and their box for ``error``) when ``workspace`` is given ({} for the defaults);
    ``limits`` replace the arm's ``torque_limit``; ``model``: the arm's numeric model when
    at hand (the web's cache)."""
    if law not in LAWS:
        raise SimulationError(("controller",), f"one of {', '.join(LAWS)}")
    check_gains(omega, zeta)
    bound = check_limits(arm.n, limits) if limits is not None else arm_torque_limits(arm)
    desired, taken, steps = desired_motion(arm, motion, step)
    model = model or derive(arm, "numeric")
    if workspace is not None:
        samples, box = workspace_samples(arm, workspace), workspace_box(arm, workspace)
    else:
        samples, box = sample_motion(arm, motion), None
    controller = controller_for(arm, model, samples, threshold=threshold, error=error,
                                perturb=perturb, seed=seed, box=box,
                                keep_inertia=keep_inertia)
    result = simulate(model, desired, taken, steps, law=law, controller=controller,
                      omega=omega, zeta=zeta, limits=bound).as_dict(series=series)
    result["model"]["chosen_on"] = ("workspace" if workspace is not None
                                    else f"the motion ({len(samples.t)} samples)")
    warnings = list(desired.warnings) + result.get("warnings", [])
    if warnings:
        result["warnings"] = warnings
    return result


def tradeoff(arm: Arm, motion: Any, thresholds: Sequence[float], *,
             law: Law = "computed-torque", step: float = STEP, omega: float = OMEGA,
             zeta: float = ZETA, keep_inertia: KeepInertia | None = None,
             model: DerivedModel | None = None, progress: Progress | None = None,
             simulations: list[Simulation] | None = None) -> list[dict[str, Any]]:
    """Tracking error against the controller model's operations: the exact model (its
    cheaper generated form), then the model simplified at each ε of ``thresholds`` along
    the motion, each tracking ``motion`` on the exact plant with the arm's torque limits.
    One row per model: ε (None: exact), mul, add, trig (a simplified model's from codegen's
    fixed Horner orders, :data:`SWEEP_SEARCH`), max and RMS tracking error (the
    largest over the joints; inf: diverged), clipped stages, joints without feedback at the
    start (:func:`feedback_warnings`). ``keep_inertia`` keeps the simplified models' inertia
    terms whole; ``model``: the arm's numeric model when at hand; ``progress(fraction,
    stage)``: told after each model is built and as the lockstep run advances (the models
    take about half the time); ``simulations``: a list that receives the runs."""
    report = progress or (lambda fraction, stage: None)
    desired, taken, steps = desired_motion(arm, motion, step)
    model = model or derive(arm, "numeric")
    samples = sample_motion(arm, motion)
    plant = StateDynamics(model)
    limits = arm_torque_limits(arm)
    rows = []
    report(0.0, "the exact model's operation counts")
    models = [exact_controller(model)]
    for k, eps in enumerate(thresholds):
        report(0.5 * (k + 1) / (len(thresholds) + 1), f"the model simplified at {eps:g}")
        models.append(threshold_controller(model, samples, eps, keep_inertia=keep_inertia,
                                           search=SWEEP_SEARCH))
    report(0.5, f"simulating {len(models)} models in lockstep")
    runs = simulate_many(model, desired, taken, steps, models, law=law, omega=omega,
                         zeta=zeta, limits=limits, plant=plant,
                         progress=lambda fraction: report(
                             0.5 + 0.5 * fraction, f"simulating {len(models)} models in "
                                                   f"lockstep: {fraction:.0%}"))
    if simulations is not None:
        simulations.extend(runs)
    for controller, sim in zip(models, runs):
        errors = sim.tracking_error()
        finite = np.isfinite(sim.q).all()
        rows.append({"threshold": controller.details.get("threshold"), **controller.ops,
                     "form": controller.details.get("form"),
                     "max": max(errors["max"]) if finite else math.inf,
                     "rms": max(errors["rms"]) if finite else math.inf,
                     "clipped": int(sim.run.clipped.sum()),
                     "no_feedback": len(sim.warnings)})
    return rows
