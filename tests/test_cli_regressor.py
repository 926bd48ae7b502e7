"""``termscope regressor`` and ``termscope codegen --regressor``: the answers' shapes, the
library arms' counts, the generated code run against Pinocchio, bad input exiting 2 with one
line naming the field."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from generated_code import load_generated_python
from oracle import oracle_terms

from app.arm_files import load_arm
from app.cli import main


def run(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.mark.parametrize(("arm", "drives", "count"), [
    ("puma560", "arm", 52), ("puma560", "none", 36), ("stanford", "arm", 33)])
def test_regressor_json(capsys, arm: str, drives: str, count: int) -> None:
    status, out, _ = run(capsys, "regressor", arm, "--drives", drives, "--json")
    assert status == 0
    answer = json.loads(out)
    assert answer["count"] == count == len(answer["base"])
    assert answer["standard"][:10] == ["Jxx1", "Jxy1", "Jxz1", "Jyy1", "Jyz1", "Jzz1", "mx1",
                                       "my1", "mz1", "m1"]
    for entry in answer["base"]:
        assert {"name", "expression", "value"} <= set(entry)
        assert entry["value"] == pytest.approx(sum(
            k * answer["standard_values"][name] for name, k in entry["coefficients"].items()),
            abs=1e-12)
    assert answer["regrouping_rules"] == {"explained": len(answer["standard"]) - count,
                                          "null_space": len(answer["standard"]) - count}
    ident = answer["identifiable"]
    assert sorted(ident["alone"] + ident["only_in_combinations"] + ident["unidentifiable"]) \
        == sorted(answer["standard"])


def test_regressor_text(capsys) -> None:
    status, out, _ = run(capsys, "regressor", "stanford")
    assert status == 0
    assert out.startswith("Stanford arm: 33 base parameters of 60 standard")
    assert "unidentifiable (no effect) (8): " in out
    assert "  Jzz2R = Jzz2 + Jzz3 + Jyy4" in out


@pytest.mark.slow
def test_codegen_regressor_python_gives_the_torques(capsys, tmp_path: Path) -> None:
    status, out, _ = run(capsys, "codegen", "puma560", "--regressor", "--lang", "python",
                         "--json")
    assert status == 0
    answer = json.loads(out)
    assert answer["shape"] == [6, 52] and len(answer["columns"]) == 52
    module = load_generated_python(answer["code"], tmp_path)
    arm = load_arm("puma560")
    rng = np.random.default_rng(4)
    q, qd, qdd = (rng.normal(size=(10, 6)) for _ in range(3))
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    Y = module.termscope_regressor(q, qd, qdd)
    assert np.abs(Y @ np.array(answer["values"]) - tau).max() < 1e-9 * np.abs(tau).max()
    status, out, _ = run(capsys, "codegen", "puma560", "--regressor", "--ops")
    assert status == 0 and json.loads(out) == answer["ops"]


def test_regressor_in_khalils_basis(capsys) -> None:
    status, out, _ = run(capsys, "regressor", "puma560", "--basis", "inertia", "--json")
    assert status == 0
    answer = json.loads(out)
    assert answer["count"] == 52 and answer["standard"][:2] == ["XX1", "XY1"]
    assert answer["base"][0]["name"] == "YY1R"  # the inertia about axis 1 (y_1), with J_a,1


@pytest.mark.slow
def test_codegen_regrouped_gives_the_torques(capsys, tmp_path: Path) -> None:
    status, out, _ = run(capsys, "codegen", "puma560", "--regrouped", "--lang", "python",
                         "--json")
    assert status == 0
    answer = json.loads(out)
    assert answer["ops"]["mul"] <= 275 and answer["ops"]["add"] <= 190
    module = load_generated_python(answer["code"], tmp_path)
    arm = load_arm("puma560")
    rng = np.random.default_rng(5)
    q, qd, qdd = (rng.normal(size=(10, 6)) for _ in range(3))
    tau = oracle_terms(arm, q, qd, qdd)["tau"]
    assert np.abs(module.termscope_forces(q, qd, qdd) - tau).max() < 1e-9 * np.abs(tau).max()


def test_codegen_beta_inputs(capsys) -> None:
    status, out, _ = run(capsys, "codegen", "planar_2r", "--beta-inputs", "--lang", "python")
    assert status == 0
    assert "def termscope_forces(q, qd, qdd, beta):" in out
    assert "# beta: ZZ1R, MX1R, MY1, ZZ2R, MX2R, MY2" in out


@pytest.mark.parametrize(("argv", "field"), [
    (("codegen", "planar_2r", "--regressor", "--beta-inputs"), "beta_inputs"),
    (("codegen", "planar_2r", "--regrouped", "--function", "D11"), "regrouped"),
    (("codegen", "planar_2r", "--regressor", "--lang", "latex"), "lang"),
    (("codegen", "planar_2r", "--regressor", "--function", "D11"), "regressor"),
    (("codegen", "planar_2r", "--regressor", "--threshold", "0.1"), "regressor"),
    (("regressor", "no_such_arm"), "arm")])
def test_bad_input_exits_2_naming_the_field(capsys, argv: tuple[str, ...], field: str) -> None:
    status, _, err = run(capsys, *argv)
    assert status == 2
    assert err.startswith(f"termscope: {field}") and len(err.strip().splitlines()) == 1
