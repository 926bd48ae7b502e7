"""The significance answer's hot path in its earlier, slower form (the code of commit 145feb0),
kept only so that ``bench_answer`` measures before and now in one run, on one machine, and
checks that now gives the same bytes: ``term_values`` built the full, symmetric D_ij and D_ijk
arrays (``Evaluator.functions``) and gathered every term from them; the summary built each
joint's one-hot of kinds, reduced |terms| twice, called the series hook once per series, and
made t and q Python lists. Not used by the app.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from app.analysis.motion import Samples
from app.analysis.significance import (
    DEFAULT_THRESHOLD,
    KINDS,
    TermValues,
    _peak,
    _rms,
    _rows_peak,
    _rows_rms,
    _shares_of,
    absent_kinds,
    kind_rows,
    references,
    term_layout,
    unit,
)
from app.dynamics.actuators import coefficients, sign
from app.dynamics.arm import Arm
from app.dynamics.evaluate import evaluator
from app.dynamics.model import DerivedModel

Series = Callable[[np.ndarray], Any]
"""How the summary held a force series (the hook the web passed down before issue 21)."""


def _round(values: np.ndarray) -> list:
    return np.round(values, 10).tolist()


def term_values(model: DerivedModel, samples: Samples, values: dict | None = None
                ) -> TermValues:
    """significance.term_values before: every term D·rate of every F_i (Eq. 1)."""
    D_ij, D_ijk, D_i = evaluator(model).functions(samples.q, values)
    N, n = D_i.shape
    qd, qdd = np.asarray(samples.qd, float), np.asarray(samples.qdd, float)
    j, k = np.triu_indices(n)
    rates = np.concatenate([qdd, qd[:, j] * qd[:, k], np.ones((N, 1)), qd, sign(qd)], axis=1)
    drive = np.broadcast_to(coefficients(model.params, values).reshape(1, -1), (N, 3 * n))
    functions = np.concatenate([D_ij.reshape(N, -1), D_ijk.reshape(N, -1), D_i, drive], axis=1)
    layout = term_layout(model)
    per_joint = [functions[:, f] * rates[:, r] * m for f, r, m in
                 zip(layout.function_index, layout.rate_index, layout.multiplicity)]
    F = np.stack([v.sum(axis=1) for v in per_joint], axis=1)
    return TermValues(layout.terms, per_joint, F, samples)


def significance_summary(tv: TermValues, threshold: float | None = None,
                         arm: Arm | None = None, series: Series | None = None
                         ) -> dict[str, Any]:
    """significance.significance_summary before (``series`` called on one series at a time)."""
    series_of = series or _round
    trajectory = tv.samples
    peaks_of = [_peak(vals) for vals in tv.values]
    peak_F = [float(_peak(tv.F[:, i])) for i in range(len(tv.values))]
    reference, reference_kinds = references(tv, arm)
    rows_of = [kind_rows(terms, vals) for terms, vals in zip(tv.terms, tv.values)]
    rms_by_kind = [dict(zip(KINDS, _rows_rms(rows))) for rows in rows_of]
    per_joint_kinds, totals = _shares_of(rms_by_kind)
    forces, ranking = [], []
    function_share: dict[str, float] = {}
    for i, (terms, vals) in enumerate(zip(tv.terms, tv.values)):
        peaks = peaks_of[i]
        share = peaks / reference[i] if reference[i] > 0 else np.zeros(vals.shape[1])
        of_peak = peaks / peak_F[i] if peak_F[i] > 0 else np.zeros_like(peaks)
        order = np.argsort(-share, kind="stable").tolist()
        peak_list, rms_list = peaks.tolist(), _rms(vals).tolist()
        share_list, of_peak_list = share.tolist(), of_peak.tolist()
        entries = []
        for c in order:
            term = terms[c]
            entry = {"label": term.label, "function": term.name, "kind": term.kind,
                     "peak": peak_list[c], "rms": rms_list[c], "share": share_list[c],
                     "of_peak_F": of_peak_list[c]}
            entries.append(entry)
            ranking.append({"joint": i + 1, **entry})
            function_share[term.name] = max(function_share.get(term.name, 0.0),
                                            entry["of_peak_F"])
        rows = rows_of[i]
        forces.append({
            "joint": i + 1, "F": series_of(tv.F[:, i]), "peak": peak_F[i],
            "rms": float(_rms(tv.F[:, i])), "unit": unit(arm, i + 1),
            "reference": float(reference[i]), "reference_kind": reference_kinds[i],
            "kind_shares": per_joint_kinds[i], "kind_rms": rms_by_kind[i],
            "kind_peak": dict(zip(KINDS, _rows_peak(rows))),
            "by_kind": {k: series_of(row) for k, row in zip(KINDS, rows)},
            "terms": entries,
        })
    ranking.sort(key=lambda e: -e["share"])
    cut = DEFAULT_THRESHOLD if threshold is None else threshold
    return {
        "n": tv.F.shape[1], "t": _round(np.asarray(trajectory.t, float)),
        "q": _round(np.asarray(trajectory.q, float)),
        "forces": forces, "totals": totals, "absent_kinds": absent_kinds(tv),
        "ranking": ranking, "threshold": threshold,
        "significance_threshold": cut,
        "function_significance": {name: {"share": s, "significant": s >= cut}
                                  for name, s in function_share.items()},
        "simplified": None,
        "warnings": list(getattr(trajectory, "warnings", []) or []),
    }
