"""The worst error of a simplified model over a stated box, found by a global search (§3–5).

The paper simplifies "without making any assumption on the motion" and keeps "about 95 percent
accuracy" (§4): a claim about every state the arm can be in, not about the samples a model was
chosen on. Here that set is a **box**: q within the joint limits, |q̇_k| ≤ v_k, |q̈_k| ≤ a_k
(the workspace spec of ``motion/workspace.py``). For each joint i

    error_i = max_box |F_i − F̂_i|  /  max_box |F_i|,       worst = max_i error_i,

F_i the exact force of Eq. 1, F̂_i the simplified one. Both maxima, of |F_i| and of
|F_i − F̂_i| for every joint, are found by one global search (:func:`box_maxima`): multi-start
local optimisation in three stages, each vectorised over all its starts.

1. Candidates: 4000 seeds drawn from the box (half uniform, half with q̇, q̈ on the box's
   vertices) and the samples the model was chosen on; and, at the q of 512 seeds, the rates
   that would maximise each output if it is affine in q̈ and quadratic in q̇ plus odd terms
   such as sign(q̇), as Eq. 1's F is (and so F − F̂): g at 1 + 3n + n(n−1)/2 rates fixes it
   on all 2^n vertices of the q̇ box (:func:`_best_rates`).
2. Climbs: from the best 64 candidates per output (where its worst may lie) whose q lie a
   tenth of the q box's diagonal apart (so that they climb different hills), coordinate
   ascent (:func:`_climb`): each q_k in turn jumps to the largest |g| along its line (g at 5
   nodes fits a degree-2 trigonometric function of a revolute angle or a degree-4 polynomial
   of a prismatic length, both exact for Eq. 1; the fit is maximised on a grid), then the
   rates to their fitted best. A line search reaches the best hill along its line, where a
   gradient search climbs the hill it starts on. Each start is climbed twice: with the rates
   fixed along each line, and with them moving along it (each q̈_k on its best vertex, at most
   one q̇_k reversed: :func:`_joint_trial`), which reaches hills whose rates differ from the
   start's. After two sweeps the best 24 climbs of each kind per output go on for one more,
   and the best 8 to their end.
3. Polish: scipy's L-BFGS-B within the box maximises g² from the best 2 climbs per output,
   its gradient by central differences.

Every point is evaluated before it counts: the fits choose where to look, never a value
reported, and the maxima are attained at the points reported (``at``). So the error is a
lower estimate of the true worst, which the search makes tight in practice; it is not a proof.
``python -m benchmarks.run box_search`` checks it against an independent search (L-BFGS-B from
2,000 uniform random starts per joint and maximum, Pinocchio's forces) on the PUMA 560, the
Stanford arm and a dense 6R arm at ε = 0.05, 0.01 and 0.001 (goal: it finds at most 1 % more).
One search (every joint's max |F_i|, or every joint's max |F_i − F̂_i|) asks for some 0.5
million forces on a 6-joint arm, mostly many rates at one q: :func:`model_forces` evaluates
Eq. 1's functions of q once per distinct q of a call.
Values within ``TIE`` (1e-9, relative) of one another are ties, decided by the order the
candidates were found in, so that the search gives the same answer and point for the same
inputs even where the model rounds otherwise (another process's decoded model). Past
``VERTEX_JOINTS`` (10) joints no climbs run: L-BFGS-B from the best seeds. Where the error is a
polynomial whose monomials are known (codegen's models: F − F̂ is the dropped terms and
sub-terms), :func:`monomial_bound` gives a proven upper bound beside it (``bound``): the
triangle inequality over the monomials, each at its largest over the box, divided by the
searched peak (attained, so at most the true peak). Elsewhere ``bound`` is None.

Along a motion there is no box: the error is taken over the motion's samples.

This module knows nothing of terms or programs: a model is a function (q, q̇, q̈) → F (N, n),
so codegen, simplify and significance all use the same search.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from app.analysis.motion.spec import per_joint
from app.analysis.motion.workspace import parse_workspace, workspace_ranges
from app.analysis.results import ModelError
from app.dynamics.actuators import actuator_forces
from app.dynamics.arm import Arm
from app.dynamics.evaluate import check_samples, evaluator
from app.dynamics.model import DerivedModel

Forces = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
"""A model: (q, q̇, q̈), each (N, n), to the forces F (N, n)."""

SEARCH_SAMPLES = 4000
"""Seed samples drawn from the box (half uniform, half with q̇, q̈ on the vertices)."""
STARTS = 64
"""Climbs per output (joint) and maximum, started from the best candidates lying apart
(:func:`box_maxima`)."""


@dataclass(frozen=True)
class Box:
    """The states searched: q ∈ [low, high], |q̇| ≤ velocity, |q̈| ≤ acceleration (per joint)."""

    low: np.ndarray
    high: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    @property
    def n(self) -> int:
        return len(self.low)

    def bounds(self) -> list[tuple[float, float]]:
        """L-BFGS-B bounds of x = (q, q̇, q̈)."""
        return ([(float(a), float(b)) for a, b in zip(self.low, self.high)]
                + [(-float(v), float(v)) for v in self.velocity]
                + [(-float(a), float(a)) for a in self.acceleration])

    def sample(self, count: int, rng: np.random.Generator) -> np.ndarray:
        """``count`` points x (count, 3n): half uniform, half with q̇, q̈ on the vertices."""
        n = self.n
        q = rng.uniform(self.low, self.high, size=(count, n))
        qd = rng.uniform(-self.velocity, self.velocity, size=(count, n))
        qdd = rng.uniform(-self.acceleration, self.acceleration, size=(count, n))
        half = count // 2
        qd[half:] = self.velocity * rng.choice([-1.0, 1.0], size=(count - half, n))
        qdd[half:] = self.acceleration * rng.choice([-1.0, 1.0], size=(count - half, n))
        return np.concatenate([q, qd, qdd], axis=1)

    def as_dict(self) -> dict[str, Any]:
        """{"q": [[low, high]] per joint, "velocity": [...], "acceleration": [...]}."""
        return {"q": [[float(a), float(b)] for a, b in zip(self.low, self.high)],
                "velocity": [float(v) for v in self.velocity],
                "acceleration": [float(a) for a in self.acceleration]}


def workspace_box(arm: Arm, spec: Any = None) -> Box:
    """The box of a workspace spec (docs/motions.md): joint limits × ±velocity × ±acceleration."""
    spec = parse_workspace(spec)
    low, high, _ = workspace_ranges(arm, spec)
    return Box(low, high, per_joint(arm, spec.velocity, ("workspace", "velocity")),
               per_joint(arm, spec.acceleration, ("workspace", "acceleration")))


@dataclass(frozen=True)
class Maximum:
    """max |g| of one joint's force (or error) and the point x = (q, q̇, q̈) attaining it."""

    value: float
    x: np.ndarray


@dataclass(frozen=True)
class ErrorBound:
    """The worst relative error of a model and where it occurs (see the module docstring)."""

    worst: float
    joint: int  # 1-based, the joint of the worst error
    at: dict[str, list[float]] | None  # {"q", "qd", "qdd"} of the worst error
    box: Box | None  # None: along a motion's samples
    errors: list[float]  # per joint: max |F_i − F̂_i|
    peaks: list[float]  # per joint: max |F_i|
    samples: int = 0  # seed samples (box) or the motion's samples
    starts: int = 0  # climbs started per output and maximum
    bound: float | None = None  # a proven upper bound, where one is known (monomial_bound)
    error_points: list[dict[str, list[float]] | None] = field(default_factory=list)
    peak_points: list[dict[str, list[float]] | None] = field(default_factory=list)

    def as_dict(self) -> ModelError:
        """The ``error`` object of docs/api-contract.md (app/analysis/results.py)."""
        box: dict[str, Any]
        if self.box is None:
            box = {"velocity": None, "acceleration": None, "along": "motion",
                   "samples": self.samples}
        else:
            box = {**self.box.as_dict(), "along": "box", "samples": self.samples,
                   "starts": self.starts}
        return {"worst": self.worst, "joint": self.joint, "at": self.at, "box": box,
                "bound": self.bound,
                "per_joint": [{"joint": i + 1, "max_error": e, "peak": p,
                               "relative": e / p if p > 0 else 0.0,
                               "error_at": self._point(self.error_points, i),
                               "peak_at": self._point(self.peak_points, i)}
                              for i, (e, p) in enumerate(zip(self.errors, self.peaks))]}

    @staticmethod
    def _point(points: list, index: int) -> dict[str, list[float]] | None:
        return points[index] if index < len(points) else None


def largest_trig(kind: str, low: float, high: float) -> float:
    """max |sin| or |cos| over the angles [low, high] (exact: the ends, or 1 at a peak)."""
    function, phase = (np.sin, np.pi / 2) if kind == "sin" else (np.cos, 0.0)
    if high - low >= np.pi:
        return 1.0
    first_peak = np.ceil((low - phase) / np.pi) * np.pi + phase  # a peak of |f| at or after low
    if first_peak <= high:
        return 1.0
    return float(max(abs(function(low)), abs(function(high))))


def monomial_bound(monomials: list[dict[tuple[int, ...], float]], largest: list[float],
                   peaks: list[float]) -> float | None:
    """A proven upper bound of max_i max_box |ΔF_i| / max_box |F_i|: ``monomials`` per output
    {exponents: coefficient} of ΔF_i, ``largest`` the largest |value| of each variable over
    the box, ``peaks`` attained values of |F_i| (lower bounds of the true peaks). Σ |c| Π
    largest^p bounds |ΔF_i| (triangle inequality); a relative margin of 1e-9 covers rounding.
    None if an output with error has no positive peak."""
    ratios = []
    for terms, peak in zip(monomials, peaks):
        total = sum(abs(float(c)) * float(np.prod([largest[k] ** p for k, p in enumerate(e)
                                                   if p]))
                    for e, c in terms.items())
        if total == 0:
            ratios.append(0.0)
        elif peak > 0:
            ratios.append(total * (1 + 1e-9) / peak)
        else:
            return None
    return max(ratios, default=0.0)


def _split(x: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x = np.atleast_2d(x)
    return x[:, :n], x[:, n:2 * n], x[:, 2 * n:]


def _point(x: np.ndarray, n: int) -> dict[str, list[float]]:
    q, qd, qdd = _split(x, n)
    return {"q": q[0].tolist(), "qd": qd[0].tolist(), "qdd": qdd[0].tolist()}


TIE = 1e-9
"""Values closer than this (relative) are a tie, and ties go to the candidate found first,
never to the values' last bits. The same model evaluated elsewhere rounds otherwise (the RQ
worker decodes it from a node table, whose sums symengine orders otherwise), and an error
often has several maxima equal up to rounding (symmetric ones, e.g. at (q̇, q̈) and (−q̇, −q̈)
where F − F̂ has no odd terms, or a plateau along a joint it does not depend on): ranked by
their last bits, the point reported would move from one to another between two processes."""


def _better(new: Any, old: Any) -> Any:
    """``new`` beats ``old`` (both |g| ≥ 0) by more than a tie."""
    return new > old * (1 + TIE)


def _order(values: np.ndarray) -> np.ndarray:
    """The indices of ``values`` (1-D; −inf: not a candidate), largest first, ties in index
    order: values are ranked by their multiple of TIE × the largest."""
    top = float(np.max(values, initial=0.0, where=np.isfinite(values)))
    keys = np.round(values / (top * TIE)) if top > 0 else values
    return np.argsort(-keys, kind="stable")


def _argmax(values: np.ndarray, axis: int = -1) -> np.ndarray:
    """np.argmax along ``axis``, ties (TIE × the largest |value| there) to the first."""
    scale = np.max(np.abs(values), axis=axis, keepdims=True) * TIE
    return np.argmax(np.round(values / np.where(scale > 0, scale, 1.0)), axis=axis)


def _local_max(g: Callable[[np.ndarray], np.ndarray], x0: np.ndarray, box: Box,
               joint: int) -> Maximum:
    """Maximise |g(x)[joint]| from x0 within the box: L-BFGS-B on −g², the gradient by central
    differences evaluated in one vectorised call (2·3n points). Where it finds no more than a
    tie, x0 is kept."""
    bounds = np.array(box.bounds())
    width = bounds[:, 1] - bounds[:, 0]
    step = 1e-6 * np.where(width > 0, width, 1.0)
    m = len(x0)
    start = float(abs(g(x0[None])[0, joint]))
    scale = max(start, 1e-300)

    def objective(x: np.ndarray) -> tuple[float, np.ndarray]:
        points = np.concatenate([x[None], x + np.diag(step), x - np.diag(step)])
        values = g(points)[:, joint] / scale
        value = values[0]
        slope = (values[1:m + 1] - values[m + 1:]) / (2 * step)
        return -value * value, -2 * value * slope

    result = minimize(objective, x0, jac=True, method="L-BFGS-B", bounds=bounds,
                      options={"maxiter": 100})
    x = np.clip(result.x, bounds[:, 0], bounds[:, 1])
    value = float(abs(g(x[None])[0, joint]))
    if not (np.isfinite(value) and _better(value, start)):  # a huge box: keep the seed
        return Maximum(start, x0)
    return Maximum(value, x)


def box_maxima(g: Callable[[np.ndarray], np.ndarray], box: Box, seeds: np.ndarray,
               starts: int = STARTS) -> list[Maximum]:
    """Per output i, max |g(x)_i| over the box (module docstring): the best of the seeds and
    of the vertex rates fitted at their q (:func:`_best_rates`); from the best ``starts`` of
    those lying apart, coordinate climbs of that output, twice: the rates fixed along each
    line, and moving with it (:func:`_climb`), each kind narrowed to its best climbs
    (:func:`_climbs`); then L-BFGS-B from the best ``POLISH`` of all. ``starts`` = 0: the
    seeds alone."""
    # one BLAS (and OpenMP) thread: the searches make thousands of tiny calls, which a
    # multi-threaded OpenBLAS slows three-fold on two cores (threads woken for 37 points);
    # a huge box overflows a force: that point loses, nothing is raised
    with threadpool_limits(limits=1), np.errstate(over="ignore", invalid="ignore"):
        return _box_maxima(g, box, seeds, starts)


def _pairs(n: int) -> list[tuple[int, int]]:
    """The pairs (j, k), j < k, of n joints, in the order of :func:`_rate_design`'s rows."""
    return [(j, k) for j in range(n) for k in range(j + 1, n)]


def _rate_design(box: Box) -> np.ndarray:
    """The rates (q̇, q̈) (P, 2n) at which g is evaluated at one q to fit its dependence on
    the rates: 0; q̈ = a_k e_k; q̇ = +v_k e_k; q̇ = −v_k e_k; q̇ = v_j e_j + v_k e_k (j < k)."""
    n = box.n
    unit = np.eye(n)
    rows = [np.zeros(2 * n)]
    rows += [np.concatenate([np.zeros(n), box.acceleration[k] * unit[k]]) for k in range(n)]
    rows += [np.concatenate([s * box.velocity[k] * unit[k], np.zeros(n)])
             for s in (1.0, -1.0) for k in range(n)]
    rows += [np.concatenate([box.velocity * (unit[j] + unit[k]), np.zeros(n)])
             for j, k in _pairs(n)]
    return np.array(rows)


def _best_rates(g: Callable[[np.ndarray], np.ndarray], box: Box, q: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """At each q of ``q`` (S, n) and for each output i, the rates that maximise |g_i| if g is
    affine in q̈ and quadratic in q̇ plus odd terms such as sign(q̇) (Eq. 1's F, and so
    F − F̂): g at the P rates of :func:`_rate_design` (1 + 3n + n(n−1)/2 evaluations per q)
    fixes g on every vertex of the q̇ box (2^n) and the best q̈ vertex (the signs of the q̈
    slopes) without evaluating them; from the best q̇ vertex, each q̇_k then moves to the best
    of its fitted quadratic (inside its range where g is concave along it), twice round.
    Returns the points (S, outputs, 3n) and |g_i| as so predicted (S, outputs). Where g has
    another form the prediction is wrong, never a value reported: every point is evaluated
    before it counts. Rounding does not decide: a slope within TIE of g's size is 0 (q̈_k =
    +a_k), and ties between vertices go to the first."""
    n, count = box.n, len(q)
    design = _rate_design(box)
    rows = len(design)
    x = np.concatenate([np.repeat(q, rows, axis=0), np.tile(design, (count, 1))], axis=1)
    G = g(x).reshape(count, rows, -1)  # (S, P, outputs)
    size = np.abs(G).max(axis=1) * TIE  # (S, outputs): differences below it are rounding
    base = G[:, 0]
    slope = G[:, 1:n + 1] - base[:, None]  # q̈ slopes × a_k
    slope = np.where(np.abs(slope) > size[:, None], slope, 0.0)
    plus, minus = G[:, n + 1:2 * n + 1], G[:, 2 * n + 1:3 * n + 1]
    odd, even = (plus - minus) / 2, (plus + minus) / 2 - base[:, None]
    pairs = _pairs(n)
    cross = (np.stack([G[:, 3 * n + 1 + p] - base - odd[:, j] - odd[:, k] - even[:, j]
                       - even[:, k] for p, (j, k) in enumerate(pairs)], axis=1) if pairs
             else np.zeros((count, 0, G.shape[2])))
    signs = np.array(np.meshgrid(*[[-1.0, 1.0]] * n, indexing="ij")).reshape(n, -1).T
    products = (np.stack([signs[:, j] * signs[:, k] for j, k in pairs], axis=1) if pairs
                else np.zeros((len(signs), 0)))
    # g on each q̇ vertex at q̈ = 0, less the terms common to all vertices: (S, outputs, 2^n)
    vertex = (np.einsum("sko,vk->sov", odd, signs)
              + np.einsum("spo,vp->sov", cross, products))
    constant = base + even.sum(axis=1)
    reach = np.abs(slope).sum(axis=1)
    high = constant + reach + vertex.max(axis=2)
    low = constant - reach + vertex.min(axis=2)
    upward = high >= -low - size
    direction = np.where(upward, 1.0, -1.0)
    u = signs[np.where(upward, _argmax(vertex, axis=2), _argmax(-vertex, axis=2))]  # q̇ / v
    odd, even = np.moveaxis(odd, 1, 2), np.moveaxis(even, 1, 2)  # (S, outputs, n)
    coupling = np.zeros((*odd.shape, n))
    for p, (j, k) in enumerate(pairs):
        coupling[..., j, k] = coupling[..., k, j] = cross[:, p]
    for _ in range(2):
        for k in range(n):
            b = odd[..., k] + np.einsum("soj,soj->so", coupling[..., k, :], u)
            c = even[..., k]
            with np.errstate(divide="ignore", invalid="ignore"):
                inside = np.clip(np.where(c != 0, -b / (2 * c), 1.0), -1.0, 1.0)
            options = np.stack([-np.ones_like(b), np.ones_like(b), inside], axis=-1)
            gain = direction[..., None] * (b[..., None] * options + c[..., None] * options ** 2)
            u[..., k] = np.take_along_axis(options, _argmax(gain)[..., None], -1)[..., 0]
    value = (base + np.einsum("sok,sok->so", odd, u) + np.einsum("sok,sok->so", even, u * u)
             + 0.5 * np.einsum("sok,sokj,soj->so", u, coupling, u))
    qd = u * box.velocity
    qdd = (direction[..., None] * np.where(np.moveaxis(slope, 1, 2) >= 0, 1.0, -1.0)
           * box.acceleration)
    points = np.concatenate([np.broadcast_to(q[:, None], qd.shape), qd, qdd], axis=2)
    return points, direction * value + reach


_NODES = 5
"""Evaluations per coordinate of a line search: they fix a degree-2 trigonometric function of
the coordinate, or a degree-4 polynomial."""
_GRID = 513
"""Points of a fitted line on which its largest |value| is looked for."""
_COARSE = 4
"""The joint line search looks at every 4th grid point, then at the grid around the best."""


def _trig(t: np.ndarray) -> np.ndarray:
    return np.stack([np.ones_like(t), np.cos(t), np.sin(t), np.cos(2 * t), np.sin(2 * t)],
                    axis=-1)


def _line(low: float, high: float) -> tuple[np.ndarray, np.ndarray, list[Callable]]:
    """One coordinate's line search on [low, high]: its nodes, its grid and, per model of the
    line (trigonometric, polynomial), t → (values at the nodes → the model's value at t)."""
    nodes = low + (np.arange(_NODES) + 0.5) * (high - low) / _NODES
    middle, half = (low + high) / 2, (high - low) / 2

    def poly(t: np.ndarray) -> np.ndarray:
        return np.vander(np.ravel((t - middle) / half), _NODES, increasing=True).reshape(
            *np.shape(t), _NODES)

    models = []
    for basis in (_trig, poly):
        inverse = np.linalg.pinv(basis(nodes), rcond=1e-10)
        models.append(lambda t, basis=basis, inverse=inverse: basis(t) @ inverse)
    return nodes, np.linspace(low, high, _GRID), models


def _line_trial(g: Callable[[np.ndarray], np.ndarray], x: np.ndarray, output: np.ndarray,
                value: np.ndarray, k: int, line: tuple) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_climb`'s line search along q_k, rates fixed: g at the 5 nodes (one evaluation
    each), the fit of the line closer to g at the current point, its largest |value| on the
    grid. Returns the points at the grid's best, at the best node, and g at the best node."""
    nodes, grid, models = line
    rows = np.arange(len(x))
    probes = np.repeat(x, _NODES, axis=0)
    probes[:, k] = np.tile(nodes, len(x))
    at_nodes = g(probes).reshape(len(x), _NODES, -1)[rows, :, output]
    misfit = [np.abs(np.einsum("kj,kj->k", model(x[:, k]), at_nodes) - value)
              for model in models]
    trig = misfit[0] <= misfit[1] + TIE * np.abs(value)
    fitted = np.where(trig[:, None], at_nodes @ models[0](grid).T, at_nodes @ models[1](grid).T)
    on_grid = x.copy()
    on_grid[:, k] = grid[_argmax(np.abs(fitted), axis=1)]
    node = _argmax(np.abs(at_nodes), axis=1)
    at_node = x.copy()
    at_node[:, k] = nodes[node]
    return on_grid, at_node, at_nodes[rows, node]


def _joint_trial(g: Callable[[np.ndarray], np.ndarray], box: Box, x: np.ndarray,
                 output: np.ndarray, value: np.ndarray, k: int, line: tuple) -> np.ndarray:
    """The line search along q_k where the rates move with q_k: g at the 5 nodes at 1 + 2n
    rates — the current q̇ with q̈ = 0, with q̈ = a_j e_j (g is affine in q̈: its slopes), and
    with q̇_j's sign flipped — each fitted along the line as :func:`_line_trial` does; on the
    grid, every q̈_j on its best vertex and at most one q̇_j flipped, the largest |g| is the
    trial. A hill whose rates differ from the current ones is so reached in one move, which
    the line search (rates fixed) and the rates' step (q fixed) would each refuse half of.
    Costs 5 (1 + 2n) evaluations at 5 distinct q (:func:`model_forces` evaluates the
    functions of q once per distinct q)."""
    n, count = box.n, len(x)
    nodes, grid, models = line
    rows = np.arange(count)
    base = x.copy()
    base[:, 2 * n:] = 0.0
    designs = np.repeat(base[:, None], 1 + 2 * n, axis=1)  # (K, 1 + 2n, 3n)
    designs[:, 1 + np.arange(n), 2 * n + np.arange(n)] = box.acceleration
    designs[:, 1 + n + np.arange(n), n + np.arange(n)] *= -1
    probes = np.repeat(designs[:, :, None], _NODES, axis=2)  # (K, 1 + 2n, nodes, 3n)
    probes[..., k] = nodes
    at = g(probes.reshape(-1, 3 * n)).reshape(count, 1 + 2 * n, _NODES, -1)[rows, ..., output]
    slopes = at[:, 1:n + 1] - at[:, :1]
    steps = x[:, 2 * n:] / np.where(box.acceleration > 0, box.acceleration, 1.0)  # q̈ / a
    misfit = []
    for model in models:  # the fit closer to g at the current point
        weights = model(x[:, k])  # (K, nodes)
        now = (np.einsum("kj,kj->k", weights, at[:, 0])
               + np.einsum("kdj,kj,kd->k", slopes, weights, steps))
        misfit.append(np.abs(now - value))
    trig = misfit[0] <= misfit[1] + TIE * np.abs(value)

    def reach(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """At q_k = t (K, T): per option (no flip, flip j) the largest |g| over the q̈
        vertices (K, 1 + n, T), g with q̈ = 0 and the q̈ slopes."""
        fitted = np.where(trig[:, None, None, None], models[0](t)[:, None],
                          models[1](t)[:, None]) @ at[:, :, :, None]  # (K, 1 + 2n, T, 1)
        fitted = fitted[..., 0]
        slope = fitted[:, 1:n + 1] - fitted[:, :1]
        options = np.concatenate([fitted[:, :1], fitted[:, n + 1:]], axis=1)
        return np.abs(options) + np.abs(slope).sum(axis=1)[:, None], options, slope

    # the grid's every _COARSE-th point first, then the grid around the best of those
    coarse = np.broadcast_to(grid[::_COARSE], (count, len(grid[::_COARSE])))
    best = _argmax(reach(coarse)[0].reshape(count, -1), axis=1) % coarse.shape[1]
    near = np.clip(best[:, None] * _COARSE + np.arange(-_COARSE, _COARSE + 1), 0, len(grid) - 1)
    values, options, slope = reach(grid[near])
    option, at_grid = np.divmod(_argmax(values.reshape(count, -1), axis=1), near.shape[1])
    trial = x.copy()
    trial[:, k] = grid[near[rows, at_grid]]
    flipped = option > 0
    trial[rows[flipped], n + option[flipped] - 1] *= -1
    up = np.where(options[rows, option, at_grid] >= 0, 1.0, -1.0)
    trial[:, 2 * n:] = (up[:, None] * np.where(slope[rows, :, at_grid] >= 0, 1.0, -1.0)
                        * box.acceleration)
    return trial


def _climb(g: Callable[[np.ndarray], np.ndarray], box: Box, x: np.ndarray,
           output: np.ndarray, sweeps: int, joint: bool = False
           ) -> tuple[np.ndarray, np.ndarray]:
    """Coordinate ascent of |g_output| from each point of ``x`` (K, 3n) at once (``output``
    (K,): the output each climbs), at most ``sweeps`` sweeps. Per sweep, each q_k moves to
    the largest |g| along its line: g at 5 nodes of the line fits a degree-2 trigonometric
    function of q_k (exact for a revolute joint's angle in Eq. 1's F, and so in F − F̂) and a
    degree-4 polynomial (exact for a prismatic joint's length); the fit closer to g at the
    current point is maximised on a grid, and g evaluated there (and at the best node), the
    rates fixed (:func:`_line_trial`) or, ``joint``, moving with q_k (:func:`_joint_trial`).
    Then the rates move to their best vertex (:func:`_best_rates`). A move is kept only where
    its evaluated |g| is larger by more than a tie; a climb stops when a sweep gains no more.
    A line search jumps to the best hill along its line, where a gradient search climbs the
    hill it is on. Returns the points and |g| there."""
    n = box.n
    x = x.copy()
    value = g(x)[np.arange(len(x)), output]
    active = np.ones(len(x), bool)
    lines = {k: _line(float(box.low[k]), float(box.high[k]))
             for k in range(n) if box.high[k] > box.low[k]}

    def keep(live: np.ndarray, trial: np.ndarray, at_trial: np.ndarray) -> None:
        better = _better(np.abs(at_trial), np.abs(value[live]))
        x[live[better]] = trial[better]
        value[live[better]] = at_trial[better]

    for _ in range(sweeps):
        before = np.abs(value)
        for k, line in lines.items():
            live = np.flatnonzero(active)
            rows = np.arange(len(live))
            if joint:
                trial = _joint_trial(g, box, x[live], output[live], value[live], k, line)
                keep(live, trial, g(trial)[rows, output[live]])
            else:
                trial, at_node, at_nodes = _line_trial(g, x[live], output[live], value[live],
                                                       k, line)
                keep(live, trial, g(trial)[rows, output[live]])
                keep(live, at_node, at_nodes)
        live = np.flatnonzero(active)
        rows = np.arange(len(live))
        points, _ = _best_rates(g, box, x[live, :n])
        trial = points[rows, output[live]]
        keep(live, trial, g(trial)[rows, output[live]])
        active &= _better(np.abs(value), before)
        if not active.any():
            break
    return x, np.abs(value)


FITS = 512
"""Seeds at whose q the best vertex rates are fitted (:func:`_best_rates`)."""
FIRST_SWEEPS = 2
"""Sweeps of every climb before the climbs are narrowed: two sweeps rank the climbs nearly as
their ends do."""
NARROW = ((24, 1), (8, 8))
"""Then in turn (climbs per output that go on, sweeps at most): the best lying apart."""
POLISH = 2
"""L-BFGS-B searches per output, from its best climbs lying apart."""
VERTEX_JOINTS = 10
"""Joints up to which the vertex rates are fitted and climbs run (2^n vertices of the q̇
box); past it, L-BFGS-B from the best seeds."""
SPREAD = 0.1
"""Starts of one output lie this fraction of the q box's diagonal apart (different hills)."""


def _spread(points: np.ndarray, order: np.ndarray, width: np.ndarray, count: int) -> list[int]:
    """The first ``count`` of ``order`` whose q (the first len(width) columns, scaled by
    width) lie ``SPREAD`` of the q box's diagonal apart."""
    scaled = points[:, :len(width)] / width
    radius = SPREAD * np.sqrt(len(width))
    chosen: list[int] = []
    for index in order:
        if len(chosen) == count:
            break
        if not chosen or np.min(np.linalg.norm(scaled[chosen] - scaled[index], axis=1)) > radius:
            chosen.append(int(index))
    return chosen


def _climbs(g: Callable[[np.ndarray], np.ndarray], box: Box, x: np.ndarray, owner: np.ndarray,
            joint: bool, width: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Climbs from ``x`` (``owner``: each one's output): ``FIRST_SWEEPS`` sweeps of all, then
    per output the best lying apart go on by the stages of ``NARROW``. Returns the points,
    their outputs and |g| there."""
    x, climbed = _climb(g, box, x, owner, FIRST_SWEEPS, joint)
    for count, sweeps in NARROW:
        kept = []
        for i in np.unique(owner):
            mine = np.flatnonzero(owner == i)
            kept += _spread(x, mine[_order(climbed[mine])], width, count)
        x, owner = x[kept], owner[kept]
        x, climbed = _climb(g, box, x, owner, sweeps, joint)
    return x, owner, climbed


def _box_maxima(g: Callable[[np.ndarray], np.ndarray], box: Box, seeds: np.ndarray,
                starts: int) -> list[Maximum]:
    values = np.abs(g(seeds))  # (N, outputs)
    values = np.where(np.isfinite(values), values, -np.inf)
    outputs = values.shape[1]
    firsts = [int(_order(values[:, i])[0]) for i in range(outputs)]
    maxima = [Maximum(max(float(values[f, i]), 0.0), seeds[f]) for i, f in enumerate(firsts)]
    if starts <= 0:
        return maxima
    n = box.n
    width = np.where(box.high > box.low, box.high - box.low, 1.0)
    vertex = n <= VERTEX_JOINTS
    # the candidates: the seeds (their values), and per output the rates fitted at the
    # seeds' q (their predicted values, that output only)
    pool, pool_values = [seeds], [values]
    if vertex:
        points, predicted = _best_rates(g, box, seeds[:FITS, :n])
        predicted = np.where(np.isfinite(predicted), predicted, -np.inf)
        for i in range(outputs):
            own = np.full((len(points), outputs), -np.inf)
            own[:, i] = predicted[:, i]
            pool.append(points[:, i])
            pool_values.append(own)
    candidates, candidate_values = np.concatenate(pool), np.concatenate(pool_values)
    chosen, owners = [], []
    for i in range(outputs):
        if maxima[i].value > 0:
            picked = _spread(candidates, _order(candidate_values[:, i]), width, starts)
            chosen += picked
            owners += [i] * len(picked)
    if not chosen:
        return maxima
    x, owner = candidates[chosen], np.array(owners)
    if vertex:  # the same starts climbed twice: rates fixed along the lines, then moving
        climbs = [_climbs(g, box, x, owner, joint, width) for joint in (False, True)]
        x, owner, climbed = (np.concatenate(parts) for parts in zip(*climbs))
    else:
        climbed = np.abs(g(x))[np.arange(len(x)), owner]
    climbed = np.where(np.isfinite(climbed), climbed, -np.inf)
    for i in range(outputs):
        mine = np.flatnonzero(owner == i)
        if not len(mine):
            continue
        order = mine[_order(climbed[mine])]
        best = maxima[i]
        if _better(climbed[order[0]], best.value):
            best = Maximum(float(climbed[order[0]]), x[order[0]])
        for index in _spread(x, order, width, POLISH):
            found = _local_max(g, x[index], box, i)
            if _better(found.value, best.value):
                best = found
        maxima[i] = best
    return maxima


def _as_x(samples: Any | None) -> np.ndarray | None:
    if samples is None:
        return None
    return np.concatenate([np.asarray(samples.q, float), np.asarray(samples.qd, float),
                           np.asarray(samples.qdd, float)], axis=1)


def _seeds(box: Box, samples: Any | None, count: int, seed: int) -> np.ndarray:
    drawn = box.sample(count, np.random.default_rng(seed))
    given = _as_x(samples)
    if given is None:
        return drawn
    bounds = np.array(box.bounds())
    return np.concatenate([drawn, np.clip(given, bounds[:, 0], bounds[:, 1])])


def _function(forces: Forces, n: int) -> Callable[[np.ndarray], np.ndarray]:
    """x (N, 3n) → the model's outputs (N, outputs): F_1..F_n, or a single D function."""
    return lambda x: np.asarray(forces(*_split(x, n)), float).reshape(len(np.atleast_2d(x)), -1)


def _distinct(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct rows of q and, per row, the index of its distinct row (as np.unique, but
    sorting by one float key: a row's dot product with fixed weights; equal rows are adjacent
    then, and a rare unequal row with the same key only splits a group)."""
    key = q @ np.linspace(1.0, 2.0, q.shape[1]) if q.shape[1] else np.zeros(len(q))
    order = np.argsort(key, kind="stable")
    ordered = q[order]
    first = np.ones(len(q), bool)
    first[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    inverse = np.empty(len(q), int)
    inverse[order] = np.cumsum(first) - 1
    return ordered[first], inverse


_CHUNK = 4096
"""Rows of F computed at once from the functions' values (bounds the memory of D_ijk)."""


def model_forces(model: DerivedModel, values: dict | None = None) -> Forces:
    """The exact F of Eq. 1 of ``model`` (with parameter ``values`` for a symbolic model).

    Its functions of q (D_ij, D_ijk, D_i: nearly all of F's cost) are evaluated once per
    distinct q of a call, and F then from them at each row's rates: the search asks for many
    rates at one q (the vertex fit, the joint line search, the rates' differences)."""
    run = evaluator(model)
    n = model.n

    def forces(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        q, qd, qdd = check_samples(n, q, qd, qdd)
        distinct, inverse = _distinct(q)
        D_ij, D_ijk, D_i = run.functions(distinct, values)
        F = np.empty_like(qd)
        for start in range(0, len(q), _CHUNK):
            rows = slice(start, start + _CHUNK)
            at, rate = inverse[rows], qd[rows]
            square = (rate[:, :, None] * rate[:, None, :]).reshape(len(at), n * n)
            F[rows] = (np.einsum("mij,mj->mi", D_ij[at], qdd[rows])
                       + np.einsum("mik,mk->mi", D_ijk[at].reshape(len(at), n, n * n), square)
                       + D_i[at])
        return F + actuator_forces(model.params, qd, qdd, values)

    return forces


def peaks_over_box(exact: Forces, box: Box, samples: Any | None = None, *,
                   count: int = SEARCH_SAMPLES, starts: int = STARTS, seed: int = 0
                   ) -> list[Maximum]:
    """Per joint, max |F_i| over the box (the denominators of the error; computed once per
    model and box when several simplified models are compared)."""
    return box_maxima(_function(exact, box.n), box, _seeds(box, samples, count, seed), starts)


def error_over_box(exact: Forces, approximate: Forces, box: Box, samples: Any | None = None,
                   *, peaks: list[Maximum] | None = None, count: int = SEARCH_SAMPLES,
                   starts: int = STARTS, seed: int = 0) -> ErrorBound:
    """The worst relative error of ``approximate`` over ``box`` (module docstring): ``count``
    seed samples, ``starts`` climbs per output and maximum (:func:`box_maxima`); ``samples``
    (those the model was chosen on) seed the search too; ``peaks``: :func:`peaks_over_box`,
    if known."""
    n = box.n
    seeds = _seeds(box, samples, count, seed)
    exact_x, approximate_x = _function(exact, n), _function(approximate, n)
    if peaks is None:
        peaks = box_maxima(exact_x, box, seeds, starts)
    errors = box_maxima(lambda x: exact_x(x) - approximate_x(x), box, seeds, starts)
    return _result([e.value for e in errors], [p.value for p in peaks],
                   [e.x for e in errors], [p.x for p in peaks], n, box, len(seeds), starts)


def error_along(exact: Forces, approximate: Forces, samples: Any) -> ErrorBound:
    """The worst relative error of ``approximate`` over a motion's samples (no box)."""
    x = _as_x(samples)
    n = x.shape[1] // 3
    F = _function(exact, n)(x)
    error = np.abs(F - _function(approximate, n)(x))
    outputs = F.shape[1]
    where = np.argmax(error, axis=0) if len(x) else np.zeros(outputs, dtype=int)
    highest = np.argmax(np.abs(F), axis=0) if len(x) else np.zeros(outputs, dtype=int)
    errors = [float(error[where[i], i]) if len(x) else 0.0 for i in range(outputs)]
    peaks = [float(np.abs(F[:, i]).max()) if len(x) else 0.0 for i in range(outputs)]
    return _result(errors, peaks, [x[where[i]] if len(x) else None for i in range(outputs)],
                   [x[highest[i]] if len(x) else None for i in range(outputs)],
                   n, None, len(x), 0)


def _result(errors: list[float], peaks: list[float], points: list, peak_points: list, n: int,
            box: Box | None, samples: int, starts: int) -> ErrorBound:
    relative = [e / p if p > 0 else 0.0 for e, p in zip(errors, peaks)]
    joint = int(_order(np.array(relative))[0]) if relative else 0  # ties: the first joint
    as_points = lambda xs: [_point(x, n) if x is not None else None for x in xs]
    error_points = as_points(points)
    return ErrorBound(float(relative[joint]) if relative else 0.0, joint + 1,
                      error_points[joint] if error_points else None, box, errors, peaks,
                      samples, starts, None, error_points, as_points(peak_points))
