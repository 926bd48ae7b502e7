"""Significance of each term of the force equations along a motion (paper, §3–5), by its
physical weight. The definitions are in docs/significance.md; in short:

* a term's **share** is its peak |value| along the samples over its joint's **reference**
  R_i: the joint's actuator rating (``torque_limit`` in the arm file) when given, else the
  joint's **peak load** max_t Σ_k |term_k(t)|, the force the joint would need if no term
  cancelled another (≥ peak |F_i|, so shares are at most 100 %);
* the **threshold** criterion of a simplified model compares a term's peak with peak |F_i|
  (``of_peak_F``: the error that dropping the term alone leaves, relative to the force); a
  model at ε keeps the terms with ``of_peak_F`` ≥ ε;
* a **kind**'s share in F_i is the RMS of the kind's summed contribution over the sum of the
  kinds' RMS; the arm's ``totals`` weigh the joints by their load:
  Σ_i RMS_kind,i / Σ_i Σ_kinds RMS_kind,i (a joint carrying 3e-6 N·m weighs nothing);
* ``speed_sweep`` gives per kind and joint the RMS contribution (N·m, or N for a prismatic
  joint) and the ratios of the velocity terms to gravity and to inertia: under time scaling
  (q̇ ∝ s, q̈ ∝ s²) velocity and inertia terms both scale as s², so only gravity against the
  rest changes with speed — the paper's §5.

Data flows one way, terms → significance → simplify → codegen: this module knows nothing of
simplification; ``report.significance_report`` adds the simplified model to the ranking.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.analysis.motion import Samples
from app.analysis.terms import KINDS, Term, all_force_terms
from app.dynamics.actuators import FAMILIES, FAMILY_BY_KIND, coefficients, sign
from app.dynamics.arm import Arm
from app.dynamics.evaluate import evaluator, output_keys
from app.dynamics.model import DerivedModel, PerModel

DEFAULT_THRESHOLD = 0.01


@dataclass(frozen=True)
class TermValues:
    """Contributions of every nonzero term of every F_i along N samples."""

    terms: list[list[Term]]  # per joint
    values: list[np.ndarray]  # per joint, (N, number of terms)
    F: np.ndarray  # (N, n)
    samples: Samples
    layout: TermLayout | None = None  # the model's (term_values): its kinds' one-hot, once
    every: np.ndarray | None = None  # (N, all terms): ``values`` are views of its columns


@dataclass(frozen=True)
class TermLayout:
    """Where each term's function and rate sit in flat arrays (built once per model)."""

    terms: list[list[Term]]
    function_index: list[np.ndarray]  # per joint, into [D_ij (n²) | D_ijk (n³) | D_i (n) |
    #                                    J_a (n) | b (n) | f (n)]
    rate_index: list[np.ndarray]  # per joint, into [q̈ (n) | q̇_j q̇_k, j ≤ k | 1 | q̇ (n) |
    #                                sign(q̇) (n)]
    multiplicity: list[np.ndarray]  # per joint, 1 or 2
    kinds: list[np.ndarray]  # per joint, index into KINDS
    output_index: list[np.ndarray]  # per joint, into [the compiled outputs as computed
    #                                 (Evaluator.outputs: distinct D_ij, D_ijk, then D_i) |
    #                                 J_a (n) | b (n) | f (n)]: function_index without the
    #                                 full D_ij, D_ijk arrays
    one_hot: list[np.ndarray]  # per joint, (terms, KINDS): 1 where the term is of the kind
    bounds: list[tuple[int, int]]  # per joint, its terms' columns in the arrays of all terms
    all_output_index: np.ndarray  # output_index of every joint, one after another
    all_rate_index: np.ndarray
    all_multiplicity: np.ndarray
    pairs: tuple[np.ndarray, np.ndarray]  # j, k of the q̇_j q̇_k rates (np.triu_indices(n))
    words: list[list[tuple[str, str, str]]]  # per joint, each term's (label, name, kind)
    absent: list[str]  # the kinds no F_i has a term of (absent_kinds)


def _term_layout(model: DerivedModel) -> TermLayout:
    n = model.n
    pairs = [(j, k) for j in range(1, n + 1) for k in range(j, n + 1)]
    pair_index = {pair: n + c for c, pair in enumerate(pairs)}
    one = n + len(pairs)
    keys_ij, keys_ijk = output_keys(n)
    at_ij = {key: c for c, key in enumerate(keys_ij)}
    at_ijk = {key: len(keys_ij) + c for c, key in enumerate(keys_ijk)}
    at_i = len(keys_ij) + len(keys_ijk)  # D_1 in the outputs; the drive's numbers follow D_n
    terms = all_force_terms(model)
    function_index, rate_index, multiplicity, kinds, output_index = [], [], [], [], []
    for joint_terms in terms:
        f, o, r, m, k = [], [], [], [], []
        for term in joint_terms:
            idx = [i - 1 for i in term.function]
            if term.actuator:
                family = FAMILIES.index(FAMILY_BY_KIND[term.kind])
                f.append(n * n + n**3 + n + family * n + idx[0])
                o.append(at_i + n + family * n + idx[0])
            elif len(idx) == 2:
                f.append(idx[0] * n + idx[1])
                o.append(at_ij[(min(term.function), max(term.function))])
            elif len(idx) == 3:
                f.append(n * n + (idx[0] * n + idx[1]) * n + idx[2])
                i, j, kk = term.function
                o.append(at_ijk[(i, min(j, kk), max(j, kk))])
            else:
                f.append(n * n + n**3 + idx[0])
                o.append(at_i + idx[0])
            if term.rate is None:
                r.append(one)
            elif term.rate[0] == "qdd":
                r.append(term.rate[1] - 1)
            elif term.rate[0] == "rate":
                r.append(one + term.rate[1])
            elif term.rate[0] == "sign":
                r.append(one + n + term.rate[1])
            else:
                r.append(pair_index[(term.rate[1], term.rate[2])])
            m.append(term.multiplicity)
            k.append(KINDS.index(term.kind))
        function_index.append(np.array(f, dtype=int))
        output_index.append(np.array(o, dtype=int))
        rate_index.append(np.array(r, dtype=int))
        multiplicity.append(np.array(m, dtype=float))
        kinds.append(np.array(k, dtype=int))
    one_hot = [_one_hot(codes) for codes in kinds]
    ends = np.cumsum([len(t) for t in terms]).tolist()
    bounds = list(zip([0, *ends[:-1]], ends))
    return TermLayout(terms, function_index, rate_index, multiplicity, kinds, output_index,
                      one_hot, bounds, _joined(output_index, int), _joined(rate_index, int),
                      _joined(multiplicity, float), np.triu_indices(n),
                      [[(t.label, t.name, t.kind) for t in joint] for joint in terms],
                      _absent(terms))


def _joined(arrays: list[np.ndarray], dtype: type) -> np.ndarray:
    return np.concatenate(arrays).astype(dtype) if arrays else np.zeros(0, dtype=dtype)


_layouts: PerModel[TermLayout] = PerModel(_term_layout)


def term_layout(model: DerivedModel) -> TermLayout:
    """The layout of the nonzero terms of ``model``, kept while the model lives."""
    return _layouts(model)


def term_values(model: DerivedModel, samples: Samples,
                values: dict | None = None) -> TermValues:
    """Evaluate every term D·rate of every F_i along the samples (one compiled call), the
    drive's terms (J_a,i q̈_i, b_i q̇_i, f_i sign(q̇_i)) included: Eq. 1,
    F_i = Σ_j D_ij q̈_j + Σ_j Σ_k D_ijk q̇_j q̇_k + D_i, term by term.

    Each term is read from the compiled outputs as computed (``Evaluator.outputs``): the
    full, symmetric D_ij and D_ijk arrays are not built (the same numbers, bit for bit)."""
    outputs = evaluator(model).outputs(samples.q, values)
    N, n = len(outputs), model.n
    qd, qdd = np.asarray(samples.qd, float), np.asarray(samples.qdd, float)
    layout = term_layout(model)
    j, k = layout.pairs
    rates = np.concatenate([qdd, qd[:, j] * qd[:, k], np.ones((N, 1)), qd, sign(qd)], axis=1)
    drive = np.broadcast_to(coefficients(model.params, values).reshape(1, -1), (N, 3 * n))
    functions = np.concatenate([outputs, drive], axis=1)
    # every term at once, (N, terms); each joint's terms a view of its columns
    every = functions[:, layout.all_output_index] * rates[:, layout.all_rate_index] \
        * layout.all_multiplicity
    per_joint = [every[:, a:b] for a, b in layout.bounds]
    F = np.stack([v.sum(axis=1) for v in per_joint], axis=1) if per_joint else \
        np.zeros((N, 0))
    return TermValues(layout.terms, per_joint, F, samples, layout, every)


def _peak(x: np.ndarray, axis: int = 0) -> np.ndarray:
    return np.abs(x).max(axis=axis) if len(x) else np.zeros(x.shape[1:])


def _rms(x: np.ndarray, axis: int = 0) -> np.ndarray:
    return np.sqrt(np.mean(np.square(x), axis=axis)) if len(x) else np.zeros(x.shape[1:])


def term_shares(tv: TermValues) -> list[np.ndarray]:
    """Per joint, each term's peak |value| over peak |F_i| (0 when F_i vanishes throughout):
    the threshold criterion (``of_peak_F``), above 1 where terms cancel."""
    shares = []
    for i, values in enumerate(tv.values):
        peak_F = float(_peak(tv.F[:, i]))
        peaks = _peak(values)
        shares.append(peaks / peak_F if peak_F > 0 else np.zeros_like(peaks))
    return shares


REFERENCE_KINDS = ("torque_limit", "peak_load")
"""What a joint's reference is: its actuator rating, or its peak load along the samples."""


def peak_loads(tv: TermValues) -> np.ndarray:
    """Per joint, max_t Σ_k |term_k(t)|: the force if no term cancelled another (n,)."""
    return np.array([float(_peak(np.abs(v).sum(axis=1))) if v.size else 0.0
                     for v in tv.values])


def references(tv: TermValues, arm: Arm | None = None) -> tuple[np.ndarray, list[str]]:
    """Per joint, the reference R_i of its shares and what it is (REFERENCE_KINDS)."""
    return _references(peak_loads(tv), arm)


def _references(loads: np.ndarray, arm: Arm | None) -> tuple[np.ndarray, list[str]]:
    """references() from the joints' peak loads."""
    limits = [j.torque_limit for j in arm.joints] if arm is not None else [None] * len(loads)
    if len(limits) != len(loads):  # a caller's bug: the arm is not the model's
        raise ValueError("arm: not the arm of these term values")
    values = [limit if limit is not None else load for limit, load in zip(limits, loads)]
    kinds = ["torque_limit" if limit is not None else "peak_load" for limit in limits]
    return np.array(values, dtype=float), kinds


def weighted_shares(tv: TermValues, arm: Arm | None = None) -> list[np.ndarray]:
    """Per joint, each term's peak |value| over the joint's reference (``share``)."""
    reference, _ = references(tv, arm)
    return [_peak(values) / reference[i] if reference[i] > 0 else np.zeros(values.shape[1])
            for i, values in enumerate(tv.values)]


def unit(arm: Arm | None, joint: int) -> str:
    """The unit of F_joint (1-based): N·m for a revolute joint, N for a prismatic one."""
    return "N" if arm is not None and arm.joints[joint - 1].type == "P" else "N·m"


KIND_CODES = {kind: code for code, kind in enumerate(KINDS)}


def kind_series(terms: list[Term], values: np.ndarray) -> dict[str, np.ndarray]:
    """The summed contribution of each kind along the samples, {kind: (N,)}."""
    return dict(zip(KINDS, kind_rows(terms, values)))


def kind_rows(terms: list[Term], values: np.ndarray) -> np.ndarray:
    """(kinds, N): row c the summed contribution of KINDS[c] along the samples, each row
    contiguous (so a row's RMS sums in the order a lone series' does: the same bits)."""
    codes = np.array([KIND_CODES[t.kind] for t in terms], dtype=int)
    return _kind_rows(_one_hot(codes), values)


def _one_hot(codes: np.ndarray) -> np.ndarray:
    """(terms, KINDS): 1 at each term's kind."""
    one_hot = np.zeros((len(codes), len(KINDS)))
    one_hot[np.arange(len(codes)), codes] = 1.0
    return one_hot


def _kind_rows(one_hot: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray((values @ one_hot).T)  # (kinds, N)


def _rows_rms(rows: np.ndarray) -> list[float]:
    """The RMS of each row (one reduction for all kinds, not one per kind)."""
    if not rows.shape[1]:
        return [0.0] * len(rows)
    # np.mean's own sum and division (the same bits), without its Python-level checks
    return np.sqrt(np.add.reduce(np.square(rows), axis=1) / rows.shape[1]).tolist()


def _rows_peak(rows: np.ndarray) -> list[float]:
    if not rows.shape[1]:
        return [0.0] * len(rows)
    return np.abs(rows).max(axis=1).tolist()


def kind_rms(tv: TermValues) -> list[dict[str, float]]:
    """Per joint {kind: RMS of the kind's summed contribution} (N·m, or N)."""
    return [dict(zip(KINDS, _rows_rms(kind_rows(terms, values))))
            for terms, values in zip(tv.terms, tv.values)]


def kind_shares(tv: TermValues) -> tuple[list[dict[str, float]], dict[str, float]]:
    """Per joint {kind: share} (RMS-based, summing to 1) and the arm's totals weighted by
    load: Σ_i RMS_kind,i / Σ_i Σ_kinds RMS_kind,i."""
    return _shares_of(kind_rms(tv))


def _shares_of(rms: list[dict[str, float]]
               ) -> tuple[list[dict[str, float]], dict[str, float]]:
    """kind_shares from the joints' kind RMS (``kind_rms``)."""
    per_joint = []
    for joint in rms:
        total = sum(joint.values())
        per_joint.append({k: (v / total if total > 0 else 0.0) for k, v in joint.items()})
    grand = sum(sum(joint.values()) for joint in rms)
    totals = {kind: (sum(joint[kind] for joint in rms) / grand if grand > 0 else 0.0)
              for kind in KINDS}
    return per_joint, totals


def absent_kinds(tv: TermValues) -> list[str]:
    """The kinds no F_i of the arm has a term of (the layout holds the nonzero terms only):
    e.g. the drive's kinds for an arm file without rotors or friction, gravity for an arm
    moving in a horizontal plane. Their totals are 0 by construction, not by the motion."""
    return list(tv.layout.absent) if tv.layout is not None else _absent(tv.terms)


def _absent(terms: list[list[Term]]) -> list[str]:
    present = {term.kind for joint in terms for term in joint}
    return [kind for kind in KINDS if kind not in present]


def kept_terms(tv: TermValues, threshold: float) -> list[list[Term]]:
    """The terms of each F_i whose share is at least ``threshold``."""
    return [[t for t, s in zip(terms, shares) if s >= threshold]
            for terms, shares in zip(tv.terms, term_shares(tv))]


def simplified_forces_along(tv: TermValues, kept: list[list[Term]]) -> np.ndarray:
    """F̂_i along the samples, (N, n): Eq. 1 with only the ``kept`` terms of each F_i."""
    columns = []
    for i, (terms, values) in enumerate(zip(tv.terms, tv.values)):
        keep = set(kept[i])
        mask = np.array([t in keep for t in terms], dtype=bool)
        columns.append(values[:, mask].sum(axis=1) if mask.any() else np.zeros(len(values)))
    return np.stack(columns, axis=1) if columns else np.zeros_like(tv.F)


def simplified_series(tv: TermValues, kept: list[list[Term]],
                      series: Series | None = None) -> list[Any]:
    """F̂_i along the samples per joint, as the report's other force series (for plots)."""
    series = series or _round
    rows = np.ascontiguousarray(simplified_forces_along(tv, kept).T)  # (n, N)
    return list(series(rows)) if len(rows) else []


def accuracy(tv: TermValues, kept: list[list[Term]]) -> dict[str, dict[str, float]]:
    """Max and RMS error of each simplified F_i relative to its peak: {"F1": {"max", "rms"}}."""
    result = {}
    simplified_all = simplified_forces_along(tv, kept)
    for i in range(tv.F.shape[1]):
        error = tv.F[:, i] - simplified_all[:, i]
        peak = float(_peak(tv.F[:, i]))
        result[f"F{i + 1}"] = {
            "max": float(_peak(error)) / peak if peak > 0 else 0.0,
            "rms": float(_rms(error)) / peak if peak > 0 else 0.0,
        }
    return result


@dataclass(frozen=True)
class _States:
    """Bare states (q, q̇, q̈), a Samples for term_values."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def kept_forces(model: DerivedModel, kept: list[list[Term]], values: dict | None = None
                ) -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """The simplified F̂ keeping only the ``kept`` terms, as a function (q, q̇, q̈) → (N, n)
    (the model error_bound searches)."""
    layout = term_layout(model)
    masks = [np.array([t in set(keep) for t in terms], dtype=bool)
             for terms, keep in zip(layout.terms, kept)]

    def forces(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        tv = term_values(model, _States(np.zeros(len(q)), q, qd, qdd), values)
        return np.stack([v[:, m].sum(axis=1) for v, m in zip(tv.values, masks)], axis=1)

    return forces


def _round(values: np.ndarray) -> list:
    return np.round(values, 10).tolist()


Series = Callable[[np.ndarray], Any]
"""How a report holds a force series (F_i, each kind's, F̂_i): by default a list of floats
rounded to 10 decimals; the web API passes ``app.web.compute.plot_series`` (float32 arrays,
encoded by orjson: docs/api-contract.md, "Encoding of the web answers"). Called with one
series (1-D) or with several as the rows of a 2-D array: then it gives a list, one item per
row, each as that row alone would give (one call per joint, not per series).

For ``t`` and ``q`` (``positions`` of :func:`significance_summary`): given the 10-decimal
rounded arrays, how they are held (by default lists)."""


def _tolist(values: np.ndarray) -> list:
    return values.tolist()


def _mean_square_root(x: np.ndarray) -> np.ndarray:
    """_rms over axis 0 of a non-empty x: np.mean's own sum and division (the same bits),
    without its Python-level checks (once per joint per answer)."""
    return np.sqrt(np.add.reduce(np.square(x), axis=0) / x.shape[0])


def significance_summary(tv: TermValues, threshold: float | None = None,
                         arm: Arm | None = None, series: Series | None = None,
                         positions: Series | None = None) -> dict[str, Any]:
    """Every term's contribution to every F_i along the samples of ``tv``, ranked by share
    (relative to the joint's reference: ``arm``'s torque_limit, else the peak load), and
    each function's significance at ``threshold`` (DEFAULT_THRESHOLD when None; the
    threshold criterion ``of_peak_F``); ``"simplified"`` is left None
    (``report.significance_report`` fills it). ``series``: how the force series are held
    (:data:`Series`); ``positions``: how t and q, rounded to 10 decimals, are held (by
    default lists). Paper §3–5: a term's weight is its peak |D·rate| along the motion."""
    series_of = series or _round
    positions_of = positions or _tolist
    trajectory = tv.samples
    N = len(tv.F)
    # each statistic once (peaks, loads, the kinds' series), reused by every field below
    if tv.every is not None and tv.layout is not None and N:  # one reduction for all terms
        every = np.abs(tv.every)  # |term_k(t)|: peaks and loads
        magnitudes = [every[:, a:b] for a, b in tv.layout.bounds]
        peaks_all = every.max(axis=0)
        rms_all = _mean_square_root(tv.every).tolist()
        peaks_of = [peaks_all[a:b] for a, b in tv.layout.bounds]
        rms_of = [rms_all[a:b] for a, b in tv.layout.bounds]
    else:
        magnitudes = [np.abs(vals) for vals in tv.values]
        peaks_of = [x.max(axis=0) if N else np.zeros(x.shape[1]) for x in magnitudes]
        rms_of = [_mean_square_root(vals).tolist() if N else [0.0] * vals.shape[1]
                  for vals in tv.values]
    loads = np.array([float(x.sum(axis=1).max()) if x.size else 0.0 for x in magnitudes])
    F_rows = np.ascontiguousarray(tv.F.T)  # (n, N): each F_i contiguous
    peak_F = [float(_peak(row)) for row in F_rows]
    rms_F = _rows_rms(F_rows)  # each row alone, as _rms of it: the same bits
    reference, reference_kinds = _references(loads, arm)
    one_hot = tv.layout.one_hot if tv.layout is not None else [
        _one_hot(np.array([KIND_CODES[t.kind] for t in terms], dtype=int)) for terms in tv.terms]
    rows_of = [_kind_rows(hot, vals) for hot, vals in zip(one_hot, tv.values)]
    rms_by_kind = [dict(zip(KINDS, _rows_rms(rows))) for rows in rows_of]
    per_joint_kinds, totals = _shares_of(rms_by_kind)
    F_series = series_of(F_rows) if len(F_rows) else []
    forces, ranking = [], []
    function_share: dict[str, float] = {}
    for i, (terms, vals) in enumerate(zip(tv.terms, tv.values)):
        peaks = peaks_of[i]
        share = peaks / reference[i] if reference[i] > 0 else np.zeros(vals.shape[1])
        of_peak = peaks / peak_F[i] if peak_F[i] > 0 else np.zeros_like(peaks)
        order = np.argsort(-share, kind="stable").tolist()
        # Python floats once per array (tolist), not a numpy scalar per term and field
        peak_list = peaks.tolist()
        rms_list = rms_of[i]
        share_list, of_peak_list = share.tolist(), of_peak.tolist()
        words = tv.layout.words[i] if tv.layout is not None else [
            (t.label, t.name, t.kind) for t in terms]
        entries = []
        for c in order:  # in ranking order (also the order of function_significance's keys)
            label, name, kind = words[c]
            value = of_peak_list[c]
            entries.append({"label": label, "function": name, "kind": kind,
                            "peak": peak_list[c], "rms": rms_list[c], "share": share_list[c],
                            "of_peak_F": value})
            function_share[name] = max(function_share.get(name, 0.0), value)
        ranking += [{"joint": i + 1, **entry} for entry in entries]
        rows = rows_of[i]
        forces.append({
            "joint": i + 1, "F": F_series[i], "peak": peak_F[i],
            "rms": rms_F[i], "unit": unit(arm, i + 1),
            "reference": float(reference[i]), "reference_kind": reference_kinds[i],
            "kind_shares": per_joint_kinds[i], "kind_rms": rms_by_kind[i],
            "kind_peak": dict(zip(KINDS, _rows_peak(rows))),
            "by_kind": dict(zip(KINDS, series_of(rows))),
            "terms": entries,
        })
    ranking.sort(key=lambda e: -e["share"])
    cut = DEFAULT_THRESHOLD if threshold is None else threshold
    return {
        "n": tv.F.shape[1], "t": positions_of(np.round(np.asarray(trajectory.t, float), 10)),
        "q": positions_of(np.round(np.asarray(trajectory.q, float), 10)),
        "forces": forces, "totals": totals, "absent_kinds": absent_kinds(tv),
        "ranking": ranking, "threshold": threshold,
        "significance_threshold": cut,
        "function_significance": {name: {"share": s, "significant": s >= cut}
                                  for name, s in function_share.items()},
        "simplified": None,
        "warnings": list(getattr(trajectory, "warnings", []) or []),
    }


VELOCITY_KINDS = ("centripetal", "coriolis")
INERTIA_KINDS = ("effective_inertia", "coupling_inertia", "actuator_inertia")
"""The q̈ terms (the rotor's among them: it scales with q̈ as the links' inertia does); the
friction kinds are in neither ratio."""


def _ratio(numerator: float, denominator: float) -> float | None:
    """numerator / denominator, None when the denominator vanishes (no gravity at a joint)."""
    return numerator / denominator if denominator > 1e-12 * max(numerator, 1e-300) else None


def _ratios(rms: dict[str, float]) -> dict[str, float | None]:
    velocity = sum(rms[k] for k in VELOCITY_KINDS)
    return {"velocity_to_gravity": _ratio(velocity, rms["gravity"]),
            "velocity_to_inertia": _ratio(velocity, sum(rms[k] for k in INERTIA_KINDS))}


def speed_sweep(model: DerivedModel, trajectories: dict[float, Samples],
                values: dict | None = None) -> dict[str, Any]:
    """The same path at several speed factors (``trajectories``: speed → motion sampled at
    that speed): per speed the arm's kind shares (weighted by load), and per joint each
    kind's RMS contribution (N·m, or N) and the ratios velocity/gravity and
    velocity/inertia, per joint and for the arm (sums of RMS over joints)."""
    speeds = sorted(trajectories)
    n = model.n
    kinds: dict[str, list[float]] = {kind: [] for kind in KINDS}
    joints = [{"joint": i + 1, "unit": unit(model.arm, i + 1),
               "rms": {kind: [] for kind in KINDS},
               "velocity_to_gravity": [], "velocity_to_inertia": []} for i in range(n)]
    arm_ratios: dict[str, list[float | None]] = {"velocity_to_gravity": [],
                                                 "velocity_to_inertia": []}
    for speed in speeds:
        tv = term_values(model, trajectories[speed], values)
        rms = kind_rms(tv)
        _, totals = _shares_of(rms)
        for kind in KINDS:
            kinds[kind].append(totals[kind])
        for i, joint_rms in enumerate(rms):
            for kind in KINDS:
                joints[i]["rms"][kind].append(joint_rms[kind])
            for name, ratio in _ratios(joint_rms).items():
                joints[i][name].append(ratio)
        summed = {kind: sum(joint[kind] for joint in rms) for kind in KINDS}
        for name, ratio in _ratios(summed).items():
            arm_ratios[name].append(ratio)
    return {"speeds": speeds, "kinds": kinds, "joints": joints, "ratios": arm_ratios}
