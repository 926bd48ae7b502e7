"""The analysis commands: significance, simplify, codegen."""

from __future__ import annotations

import json

import pytest

from app.cli import main


def run(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def motion_file(tmp_path):
    path = tmp_path / "motion.json"
    path.write_text(json.dumps({"type": "quintic", "from": "home", "to": "reach",
                                "duration": 2.0, "samples": 200}))
    return str(path)


def test_significance_json_ranks_terms(capsys, motion_file):
    code, out, _ = run(capsys, "significance", "stanford", "--motion", motion_file,
                       "--threshold", "0.05", "--json")
    assert code == 0
    report = json.loads(out)
    assert len(report["forces"]) == 6 and len(report["t"]) == 200
    shares = [e["share"] for e in report["ranking"]]
    assert shares == sorted(shares, reverse=True)
    simplified = report["simplified"]
    assert set(simplified["accuracy"]) == {"motion", "workspace"}
    assert simplified["ops"]["simplified"]["mul"] < simplified["ops"]["exact"]["mul"]


def test_significance_text_names_the_kinds_the_arm_has_none_of(capsys, motion_file):
    code, out, _ = run(capsys, "significance", "stanford", "--motion", motion_file)
    assert code == 0
    shares = out.split("per joint:")[0]
    assert "gravity" in shares and "friction" not in shares.split("not in this arm")[0]
    assert ("not in this arm (no term of the kind): actuator_inertia, viscous_friction, "
            "coulomb_friction") in shares


def test_significance_text_names_the_form_of_each_count(capsys, motion_file):
    code, out, _ = run(capsys, "significance", "stanford", "--motion", motion_file,
                       "--threshold", "0.05")
    assert code == 0
    line = next(line for line in out.splitlines() if line.startswith("threshold 0.05"))
    _, json_out, _ = run(capsys, "significance", "stanford", "--motion", motion_file,
                         "--threshold", "0.05", "--json")
    ops = json.loads(json_out)["simplified"]["ops"]
    # the row names the page and the report show (app.dynamics.vocabulary), Stanford's exact
    # code being Newton–Euler's
    assert ops["exact_form"] == "rnea"
    words = [f"{name} {c['mul']}/{c['add']}/{c['trig']}" for name, c in (
        ("F exact, Newton–Euler", ops["exact"]), ("F exact, closed form", ops["exact_closed_form"]),
        ("F simplified (closed form)", ops["simplified"]))]
    assert line.endswith("generated code, mul/add/trig: " + "; ".join(words)), line


def test_significance_over_the_workspace_without_a_motion(capsys):
    code, out, _ = run(capsys, "significance", "puma560", "--workspace", "--json")
    assert code == 0 and len(json.loads(out)["t"]) == 500


def test_simplify_one_function_reports_both_accuracies_and_ops(capsys):
    code, out, _ = run(capsys, "simplify", "stanford", "--workspace", "--function", "D11",
                       "--accuracy", "0.95", "--json")
    assert code == 0
    result = json.loads(out)
    assert result["accuracy"]["relative_to_peak"] >= 0.95
    assert "worst_pointwise_relative_error" in result["accuracy"]
    assert result["ops"]["simplified"]["mul"] <= 6 <= result["ops"]["exact"]["mul"]


def test_codegen_ops_for_the_wrist_fixed_stanford_arm(capsys):
    code, out, _ = run(capsys, "codegen", "stanford", "--lock", "4=0,5=0,6=0", "--ops")
    assert code == 0
    ops = json.loads(out)
    assert ops["mul"] <= 48 and ops["add"] <= 26 and ops["trig"] == 2


@pytest.mark.parametrize("lang", ["c", "python", "matlab", "latex"])
def test_codegen_languages(capsys, lang):
    code, out, _ = run(capsys, "codegen", "puma560", "--lang", lang, "--function", "D23")
    assert code == 0 and "operations:" in out


@pytest.mark.parametrize(("args", "field"), [
    (["significance", "stanford", "--motion", "MISSING.json"], "motion"),
    (["simplify", "stanford", "--workspace", "--function", "D99"], "function"),
    (["codegen", "stanford", "--lock", "4=abc"], "lock.4"),
    (["codegen", "stanford", "--lock", "9=0"], "lock.9"),
])
def test_bad_input_exits_2_naming_the_field(capsys, args, field):
    code, out, err = run(capsys, *args)
    assert code == 2 and out == ""
    assert err.startswith("termscope: ") and field in err and err.count("\n") == 1


def test_motion_outside_limits_names_the_joint(capsys, tmp_path):
    path = tmp_path / "m.json"
    path.write_text(json.dumps({"type": "quintic", "from": [0, 0, 0.5, 0, 0, 0],
                                "to": [0, 0, 2.0, 0, 0, 0], "duration": 1.0}))
    code, _, err = run(capsys, "significance", "stanford", "--motion", str(path))
    assert code == 2 and "motion.to" in err and "joint 3" in err


def test_codegen_json_carries_the_error_over_the_box(capsys, tmp_path):
    """The contract: {"code", "lang", "ops", "error": {"worst", "joint", "at", "box",
    "bound"}}; --workspace sets the box; --ops stays as it was."""
    workspace = tmp_path / "w.json"
    workspace.write_text(json.dumps({"velocity": 2, "acceleration": 3, "samples": 200}))
    code, out, _ = run(capsys, "codegen", "planar_2r", "--threshold", "0.05", "--workspace",
                       str(workspace), "--json")
    assert code == 0
    result = json.loads(out)
    assert {"code", "lang", "ops", "error"} <= set(result)
    assert set(result["ops"]) == {"mul", "add", "trig"}
    error = result["error"]
    assert {"worst", "joint", "at", "box", "bound"} <= set(error)
    assert error["box"]["velocity"] == [2.0, 2.0] and error["box"]["acceleration"] == [3.0, 3.0]
    assert 0 < error["worst"] <= error["bound"]  # searched worst, proven bound
    assert f"proven bound {error['bound']:.2%}" in result["code"]
    assert f"worst error {error['worst']:.2%}" in result["code"]
    code, out, _ = run(capsys, "codegen", "planar_2r", "--threshold", "0.05", "--ops")
    assert code == 0 and set(json.loads(out)) == {"mul", "add", "trig"}


def test_codegen_by_error(capsys):
    code, out, _ = run(capsys, "codegen", "planar_2r", "--error", "0.02", "--json")
    assert code == 0
    result = json.loads(out)
    assert result["error"]["worst"] <= 0.02
    assert result["choice"]["target"] == 0.02 and result["choice"]["tried"]


@pytest.mark.parametrize("extra", [["--threshold", "0.1"], ["--function", "D11"]])
def test_codegen_error_excludes_threshold_and_function(capsys, extra):
    code, _, err = run(capsys, "codegen", "planar_2r", "--error", "0.02", *extra)
    assert code == 2 and err.startswith("termscope: error:")


def test_codegen_error_out_of_range_exits_2(capsys):
    code, _, err = run(capsys, "codegen", "planar_2r", "--error", "1.5")
    assert code == 2 and "error" in err
