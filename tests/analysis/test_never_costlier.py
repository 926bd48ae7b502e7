"""A simplified model is never costlier than the exact one, and errors name the user's input.

Code generation at a threshold or an error answers the exact program, with a note saying why,
where the simplified closed form would cost no fewer operations (a many-joint arm, or a tiny
threshold keeping every term) or where no terms can be dropped (a dense arm, whose functions
are not expanded); the significance report says the same in its warnings.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from random_arms import random_arm

from app.analysis.choose import choose_by_error
from app.analysis.codegen import exact_force_counts, generate
from app.analysis.motion import workspace_samples
from app.analysis.report import significance_report
from app.analysis.simplify import simplified_code, simplify_report
from app.arm_files import arm_document, load_arm
from app.dynamics.errors import FieldError
from app.dynamics.model import derive

ROOT = Path(__file__).resolve().parents[2]


def _dense(n: int):
    return random_arm(np.random.default_rng(77 + n), n, prismatic_probability=0.0)


@pytest.mark.slow
def test_a_threshold_keeping_every_term_answers_the_exact_program() -> None:
    """planar 3R: its closed form costs more than Newton–Euler, so a threshold that keeps
    every term gives a model no cheaper than the exact one: the exact code, with a note."""
    model = derive(load_arm("planar_3r"), "numeric")
    samples = workspace_samples(model.arm)
    exact = exact_force_counts(model)
    assert exact["exact_form"] == "rnea"
    code = simplified_code(model, samples, 1e-9, lang="python")
    assert code.ops == exact["exact"] and code.form == "rnea" and code.error is None
    assert "no less than the exact model" in code.note and code.note in code.code


@pytest.mark.slow
def test_a_cheaper_simplified_model_is_kept() -> None:
    model = derive(load_arm("stanford"), "numeric")
    code = simplified_code(model, workspace_samples(model.arm), 0.05, lang="python")
    exact = exact_force_counts(model)["exact"]
    assert code.note == "" and code.error is not None
    assert code.ops["mul"] + code.ops["add"] < exact["mul"] + exact["add"]


@pytest.mark.slow
def test_a_dense_arm_gets_the_exact_code_at_a_threshold_and_an_error() -> None:
    model = derive(_dense(6), "numeric")
    assert model.representation == "factored"
    samples = workspace_samples(model.arm)
    exact = generate(model, lang="c")
    assert exact.form == "rnea" and "lagrange" not in exact.alternatives
    at_threshold = simplified_code(model, samples, 0.01, lang="c")
    assert at_threshold.ops == exact.ops and "no simplified model" in at_threshold.note
    choice = choose_by_error(model, samples, None, 0.01)
    assert choice.chosen.threshold == 0.0 and choice.chosen.ops == exact.ops


def test_the_significance_report_warns_where_the_simplified_model_costs_more() -> None:
    model = derive(load_arm("planar_3r"), "numeric")
    samples = workspace_samples(model.arm, {"samples": 50})
    report = significance_report(model, samples, threshold=1e-9)
    assert any("no less than the exact model" in w for w in report.get("warnings", []))
    assert not significance_report(model, samples, threshold=0.2).get("warnings")


def test_simplifying_every_function_of_a_dense_arm_names_the_arm() -> None:
    model = derive(_dense(8), "numeric")
    with pytest.raises(FieldError) as caught:
        simplify_report(model, None, workspace_samples(model.arm, {"samples": 20}))
    assert caught.value.loc == ("arm",) and "D11" not in str(caught.value)


@pytest.mark.parametrize("flags", [[], ["--ops"], ["--threshold", "0.01"], ["--error", "0.01"]])
@pytest.mark.slow
def test_cli_codegen_of_a_dense_eight_joint_arm(flags: list[str], tmp_path: Path) -> None:
    """Exact, --ops, --threshold and --error all answer (exit 0), the exact Newton–Euler
    program; none names a function the user never gave."""
    path = tmp_path / "dense8.yaml"
    path.write_text(yaml.safe_dump(arm_document(_dense(8))))
    result = subprocess.run([sys.executable, "-m", "app.cli", "codegen", str(path), "--json",
                             *flags], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    answer = json.loads(result.stdout)
    ops = answer if flags == ["--ops"] else answer["ops"]
    assert set(ops) == {"mul", "add", "trig"} and ops["mul"] > 0
    if flags[:1] in (["--threshold"], ["--error"]):
        assert "no simplified model" in answer["note"]
    assert "function" not in result.stderr
