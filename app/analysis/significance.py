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
from app.analysis.results import SignificanceReport, SpeedSweep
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
    flat_words: np.ndarray  # (terms, 3) objects: ``words`` of every joint, one after another
    names_distinct: bool  # no two terms of the arm have the same function name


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
    words = [[(t.label, t.name, t.kind) for t in joint] for joint in terms]
    flat_words = _word_table([word for joint in words for word in joint])
    return TermLayout(terms, function_index, rate_index, multiplicity, kinds, output_index,
                      one_hot, bounds, _joined(output_index, int), _joined(rate_index, int),
                      _joined(multiplicity, float), np.triu_indices(n), words,
                      _absent(terms), flat_words,
                      len(set(flat_words[:, 1].tolist())) == len(flat_words))


def _word_table(words: list[tuple[str, str, str]]) -> np.ndarray:
    """(terms, 3) objects: each term's label, function name and kind (taken in any order at
    C speed)."""
    table = np.empty((len(words), 3), dtype=object)
    for row, word in enumerate(words):
        table[row] = word
    return table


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
    # every term at once, (terms, N): each term's function and rate a row (rows gathered, not
    # columns); (f · rate) · multiplicity
    every_rows = _function_rows(model, outputs, values)[layout.all_output_index]
    every_rows *= _rate_rows(qd, qdd, layout.pairs)[layout.all_rate_index]
    every_rows *= layout.all_multiplicity[:, None]
    every = every_rows.T  # (N, terms), each term's samples contiguous
    per_joint = [every[:, a:b] for a, b in layout.bounds]  # views of its columns
    F = np.empty((N, n))
    for i, values_i in enumerate(per_joint):
        F[:, i] = np.add.reduce(values_i, axis=1)  # Σ_k term_k, as values_i.sum(axis=1)
    return TermValues(layout.terms, per_joint, F, samples, layout, every)


def _function_rows(model: DerivedModel, outputs: np.ndarray, values: dict | None
                   ) -> np.ndarray:
    """(outputs + 3n, N): the compiled outputs, then J_a, b, f per joint, one row each."""
    N, count = outputs.shape
    drive = _drive(model) if not values else coefficients(model.params, values).reshape(-1)
    rows = np.empty((count + len(drive), N))
    rows[:count] = outputs.T
    rows[count:] = drive[:, None]
    return rows


def _model_drive(model: DerivedModel) -> np.ndarray:
    drive = coefficients(model.params).reshape(-1)
    drive.setflags(write=False)
    return drive


_drive: PerModel[np.ndarray] = PerModel(_model_drive)
"""J_a, b, f per joint of a model's own values, (3n,), once per model."""


def _rate_rows(qd: np.ndarray, qdd: np.ndarray, pairs: tuple[np.ndarray, np.ndarray]
               ) -> np.ndarray:
    """(rates, N): [q̈ (n) | q̇_j q̇_k, j ≤ k | 1 | q̇ (n) | sign(q̇) (n)], what each
    function of Eq. 1 (and of the drive) multiplies, one row each."""
    (N, n), (j, k) = qd.shape, pairs
    qd_rows = qd.T
    rows = np.empty((3 * n + len(j) + 1, N))
    rows[:n] = qdd.T
    np.multiply(qd_rows[j], qd_rows[k], out=rows[n: n + len(j)])
    rows[n + len(j)] = 1.0
    rows[n + len(j) + 1: 2 * n + len(j) + 1] = qd_rows
    rows[2 * n + len(j) + 1:] = sign(qd_rows)
    return rows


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


def simplified_series(tv: TermValues, kept: list[list[Term]]) -> list[np.ndarray]:
    """F̂_i along the samples per joint, as the report's other force series (for plots): one
    float64 row each (the edge decides how to write them: the CLI as lists of 10 decimals,
    the web API as float32, app/web/answers.py)."""
    rows = np.ascontiguousarray(simplified_forces_along(tv, kept).T)  # (n, N)
    return list(rows)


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


def _mean_square_root(x: np.ndarray) -> np.ndarray:
    """_rms over axis 0 of a non-empty x: np.mean's own sum and division (the same bits),
    without its Python-level checks (once per joint per answer)."""
    return np.sqrt(np.add.reduce(np.square(x), axis=0) / x.shape[0])


def significance_summary(tv: TermValues, threshold: float | None = None,
                         arm: Arm | None = None) -> SignificanceReport[np.ndarray, np.ndarray]:
    """Every term's contribution to every F_i along the samples of ``tv``, ranked by share
    (relative to the joint's reference: ``arm``'s torque_limit, else the peak load), and
    each function's significance at ``threshold`` (DEFAULT_THRESHOLD when None; the
    threshold criterion ``of_peak_F``); ``"simplified"`` is left None
    (``report.significance_report`` fills it). The force series (F_i, each kind's) are
    float64 rows, t and q float64 arrays rounded to 10 decimals: how they are written is the
    edge's (the CLI: lists; the web API: float32 or packed, app/web/answers.py). Paper §3–5:
    a term's weight is its peak |D·rate| along the motion.

    Each statistic is computed once for all terms (or all series) of the arm, in numpy, and
    made Python floats once per array; the dicts are then built from those lists."""
    trajectory = tv.samples
    n = tv.F.shape[1]
    stats = _term_statistics(tv)
    F_rows = np.ascontiguousarray(tv.F.T)  # (n, N): each F_i contiguous
    peak_F = _rows_peak(F_rows)
    rms_F = _rows_rms(F_rows)  # each row alone, as _rms of it: the same bits
    reference, reference_kinds = _references(stats.loads, arm)
    rows = _series_rows(tv, F_rows)  # F_1..F_n, then each joint's KINDS rows
    K = len(KINDS)
    kind_rms_all, kind_peak_all = _rows_rms(rows[n:]), _rows_peak(rows[n:])
    rms_by_kind = [dict(zip(KINDS, kind_rms_all[K * i: K * (i + 1)])) for i in range(n)]
    per_joint_kinds, totals = _shares_of(rms_by_kind)
    held = list(rows)  # every series of the answer: views of one buffer
    share, of_peak = _term_shares(stats, reference, np.array(peak_F, dtype=float))
    ranked = _ranked_terms(stats, share, of_peak)
    forces = []
    for i in range(n):
        forces.append({
            "joint": i + 1, "F": held[i], "peak": peak_F[i],
            "rms": rms_F[i], "unit": unit(arm, i + 1),
            "reference": float(reference[i]), "reference_kind": reference_kinds[i],
            "kind_shares": per_joint_kinds[i], "kind_rms": rms_by_kind[i],
            "kind_peak": dict(zip(KINDS, kind_peak_all[K * i: K * (i + 1)])),
            "by_kind": dict(zip(KINDS, held[n + K * i: n + K * (i + 1)])),
            "terms": ranked.entries[i],
        })
    cut = DEFAULT_THRESHOLD if threshold is None else threshold
    return {
        "n": n, "t": np.round(np.asarray(trajectory.t, float), 10),
        "q": np.round(np.asarray(trajectory.q, float), 10),
        "forces": forces, "totals": totals, "absent_kinds": absent_kinds(tv),
        "ranking": ranked.ranking, "threshold": threshold,
        "significance_threshold": cut,
        "function_significance": _function_significance(ranked, cut),
        "simplified": None,
        "warnings": list(getattr(trajectory, "warnings", []) or []),
    }


@dataclass(frozen=True)
class _TermStatistics:
    """Each term's peak |value| and RMS, all joints' terms one after another (the columns of
    ``TermValues.every``), each joint's peak load, and what the ranking names."""

    peaks: np.ndarray  # (terms,)
    rms: np.ndarray  # (terms,)
    loads: np.ndarray  # (n,): max_t Σ_k |term_k(t)|
    bounds: list[tuple[int, int]]  # per joint, its terms' positions in the arrays above
    words: np.ndarray  # (terms, 3) objects: each term's label, function name and kind
    names_distinct: bool  # no two terms of the arm have the same function name


def _term_statistics(tv: TermValues) -> _TermStatistics:
    """The peaks, RMS and loads of every term (one reduction over all terms when ``tv`` has
    them side by side, ``tv.every``; else per joint: the same numbers either way)."""
    N = len(tv.F)
    layout = tv.layout
    if tv.every is not None and layout is not None and N:
        every = np.abs(tv.every)  # |term_k(t)|: peaks and loads
        peaks = every.max(axis=0)
        loads = _loads([every[:, a:b] for a, b in layout.bounds])
        # then |term_k|², which is term_k² bit for bit, in the same buffer: the RMS
        rms = np.sqrt(np.add.reduce(np.square(every, out=every), axis=0) / N)
        bounds = layout.bounds
        words = layout.flat_words
        distinct = layout.names_distinct
    else:
        magnitudes = [np.abs(vals) for vals in tv.values]
        peaks = _joined([x.max(axis=0) if N else np.zeros(x.shape[1]) for x in magnitudes],
                        float)
        rms = _joined([_mean_square_root(vals) if N else np.zeros(vals.shape[1])
                       for vals in tv.values], float)
        ends = np.cumsum([vals.shape[1] for vals in tv.values]).tolist()
        bounds = list(zip([0, *ends[:-1]], ends))
        words = _word_table([(t.label, t.name, t.kind) for terms in tv.terms for t in terms])
        distinct = len(set(words[:, 1].tolist())) == len(words)
        loads = _loads(magnitudes)
    return _TermStatistics(peaks, rms, loads, bounds, words, distinct)


def _loads(magnitudes: list[np.ndarray]) -> np.ndarray:
    """Per joint, max_t Σ_k |term_k(t)| from its terms' magnitudes (N, terms)."""
    return np.array([float(x.sum(axis=1).max()) if x.size else 0.0 for x in magnitudes])


def _series_rows(tv: TermValues, F_rows: np.ndarray) -> np.ndarray:
    """(n + n·KINDS, N): the rows F_1..F_n, then per joint the summed contribution of each
    kind (``kind_rows``), each row contiguous (reduced alone: the same bits as a lone
    series)."""
    n, N = F_rows.shape[0], F_rows.shape[1]
    K = len(KINDS)
    rows = np.empty((n + n * K, N))
    rows[:n] = F_rows
    one_hot = tv.layout.one_hot if tv.layout is not None else [
        _one_hot(np.array([KIND_CODES[t.kind] for t in terms], dtype=int)) for terms in tv.terms]
    for i, (hot, vals) in enumerate(zip(one_hot, tv.values)):
        rows[n + K * i: n + K * (i + 1)] = (vals @ hot).T
    return rows


@dataclass(frozen=True)
class _Ranked:
    """The term entries per joint (each joint's in ranking order) and the arm's ranking."""

    entries: list[list[dict[str, Any]]]
    ranking: list[dict[str, Any]]
    names: list[str]  # every term's function name, joint by joint in ranking order
    of_peak_F: np.ndarray  # the terms' of_peak_F, in the order of ``names``
    names_distinct: bool


def _term_shares(stats: _TermStatistics, reference: np.ndarray, peak_F: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Each term's ``share`` (peak over its joint's reference R_i) and ``of_peak_F`` (peak over
    peak |F_i|), 0 where the divisor is not positive."""
    counts = [b - a for a, b in stats.bounds]
    term_reference, term_peak_F = np.repeat(reference, counts), np.repeat(peak_F, counts)
    share = np.zeros(len(stats.peaks))
    np.divide(stats.peaks, term_reference, out=share, where=term_reference > 0)
    of_peak = np.zeros(len(stats.peaks))
    np.divide(stats.peaks, term_peak_F, out=of_peak, where=term_peak_F > 0)
    return share, of_peak


def _ranked_terms(stats: _TermStatistics, share: np.ndarray, of_peak: np.ndarray) -> _Ranked:
    """Each term's entry (label, function, kind, peak, rms, share, of_peak_F), per joint by
    decreasing share (stable: ties keep the terms' order), and the arm's ranking: every
    entry with its joint, by decreasing share (stable over the joints' orders)."""
    joint_of = np.repeat(np.arange(len(stats.bounds)), [b - a for a, b in stats.bounds])
    order = np.lexsort((-share, joint_of))  # by joint, then by -share (lexsort is stable)
    labels, names, kinds = stats.words[order].T.tolist()
    columns = [labels, names, kinds, stats.peaks[order].tolist(), stats.rms[order].tolist(),
               share[order].tolist(), of_peak[order].tolist()]
    entries = [[{"label": label, "function": name, "kind": kind, "peak": p, "rms": r,
                 "share": s, "of_peak_F": o}
                for label, name, kind, p, r, s, o in zip(*(column[a:b] for column in columns))]
               for a, b in stats.bounds]
    visit_share = share[order]
    if np.isfinite(visit_share).all():  # the same stable order as sorting by -share
        at = order[np.argsort(-visit_share, kind="stable")]  # the terms in ranking order
        ranking = [{"joint": j, "label": label, "function": name, "kind": kind, "peak": p,
                    "rms": r, "share": s, "of_peak_F": o}
                   for j, label, name, kind, p, r, s, o in zip(
                       (joint_of[at] + 1).tolist(), *stats.words[at].T.tolist(),
                       stats.peaks[at].tolist(), stats.rms[at].tolist(), share[at].tolist(),
                       of_peak[at].tolist())]
    else:  # NaN: as list.sort orders it
        ranking = sorted(({"joint": i + 1, **entry} for i, joint in enumerate(entries)
                          for entry in joint), key=lambda e: -e["share"])
    return _Ranked(entries, ranking, names, of_peak[order], stats.names_distinct)


def _function_significance(ranked: _Ranked, cut: float) -> dict[str, dict[str, Any]]:
    """Per function (in the ranking's visiting order) its share, the largest ``of_peak_F`` of
    its terms (at least 0), and whether that reaches the threshold ``cut``."""
    if ranked.names_distinct:  # one term per function: max(0, its of_peak_F), NaN as 0
        shares = np.where(ranked.of_peak_F > 0.0, ranked.of_peak_F, 0.0)
        return {name: {"share": s, "significant": b} for name, s, b in
                zip(ranked.names, shares.tolist(), (shares >= cut).tolist())}
    function_share: dict[str, float] = {}
    for name, value in zip(ranked.names, ranked.of_peak_F.tolist()):
        function_share[name] = max(function_share.get(name, 0.0), value)
    return {name: {"share": s, "significant": s >= cut} for name, s in function_share.items()}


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
                values: dict | None = None) -> SpeedSweep:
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
