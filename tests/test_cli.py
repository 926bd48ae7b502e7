"""The ``termscope`` command line: derive, zeros and evaluate with --json, output shapes, and
bad input → exit status 2 with one line naming the field."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from oracle import oracle_terms

from app.arm_files import load_arm
from app.cli import main

ROOT = Path(__file__).resolve().parents[1]


def run(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def write_samples(path: Path, n: int, count: int, seed: int = 0) -> dict[str, list]:
    rng = np.random.default_rng(seed)
    samples = {"q": rng.uniform(-1, 1, (count, n)).tolist(),
               "qd": rng.normal(size=(count, n)).tolist(),
               "qdd": rng.normal(size=(count, n)).tolist()}
    path.write_text(json.dumps(samples))
    return samples


def test_derive_json(capsys) -> None:
    status, out, _ = run(capsys, "derive", "planar_2r", "--json")
    assert status == 0
    result = json.loads(out)
    assert result["n"] == 2 and result["mode"] == "numeric" and result["joint_types"] == "RR"
    assert result["seconds"] >= 0
    names = set(result["functions"])
    assert names == {"D11", "D12", "D21", "D22", "D1", "D2"} | {
        f"D{i}{j}{k}" for i in (1, 2) for j in (1, 2) for k in (1, 2)}
    for entry in result["functions"].values():
        assert {"expression", "zero", "class", "reason", "ops"} <= set(entry)
        assert set(entry["ops"]) == {"expanded", "cse"}
        assert set(entry["ops"]["cse"]) == {"mul", "add", "trig"}
        assert entry["zero"] == (entry["expression"] == "0")
    assert result["functions"]["D111"]["class"] == "eq5"
    assert "C2" in result["functions"]["D11"]["expression"]
    assert set(result["F"]) == {"F1", "F2"}
    assert result["F_ops"]["all"]["cse"]["mul"] > 0


def test_derive_symbolic_json(capsys) -> None:
    status, out, _ = run(capsys, "derive", "cylindrical", "--symbolic", "--json")
    assert status == 0
    result = json.loads(out)
    assert result["mode"] == "symbolic"
    assert result["parameters"], "symbolic mode lists its parameter symbols"
    for symbol, entry in result["parameters"].items():
        assert np.isfinite(entry["value"]) and entry["definition"], symbol
    # Eq. 6: joint 2 is prismatic, so D_i2k = 0 for k ≥ 2
    assert result["functions"]["D123"]["class"] == "eq6"


def test_derive_text(capsys) -> None:
    status, out, _ = run(capsys, "derive", "planar_2r")
    assert status == 0
    assert out.splitlines()[0].startswith("Planar 2R arm (RR, numeric): derived in")
    assert any(line.strip().startswith("D111 = 0") for line in out.splitlines())


def test_zeros_json(capsys) -> None:
    status, out, _ = run(capsys, "zeros", "scara", "--json")
    assert status == 0
    result = json.loads(out)
    assert set(result) >= {"zero", "reasons"}
    assert set(result["reasons"]) == set(result["zero"])
    # SCARA: joint 3 prismatic (Eq. 6), and every D_iii (Eq. 5)
    assert {"D111", "D222", "D333", "D444", "D133", "D134", "D143"} <= set(result["zero"])
    assert "D11" not in result["zero"]


def test_evaluate_shapes_and_values(capsys, tmp_path: Path) -> None:
    arm = load_arm("stanford")
    samples = write_samples(tmp_path / "s.json", arm.n, 7)
    status, out, _ = run(capsys, "evaluate", "stanford", "--samples", str(tmp_path / "s.json"),
                         "--json")
    assert status == 0
    result = {key: np.array(value) for key, value in json.loads(out).items()}
    n, N = arm.n, 7
    assert result["F"].shape == (N, n)
    assert result["D_ij"].shape == (N, n, n)
    assert result["D_ijk"].shape == (N, n, n, n)
    assert result["D_i"].shape == (N, n)
    q, qd, qdd = (np.array(samples[key]) for key in ("q", "qd", "qdd"))
    reference = oracle_terms(arm, q, qd, qdd)
    np.testing.assert_allclose(result["F"], reference["tau"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(result["D_ij"], reference["M"], rtol=1e-9, atol=1e-9)


def test_evaluate_json_is_the_default(capsys, tmp_path: Path) -> None:
    write_samples(tmp_path / "s.json", 2, 3)
    status, out, _ = run(capsys, "evaluate", "planar_2r", "--samples", str(tmp_path / "s.json"))
    assert status == 0
    assert np.array(json.loads(out)["F"]).shape == (3, 2)


def test_arm_given_as_a_path(capsys) -> None:
    status, out, _ = run(capsys, "zeros", str(ROOT / "arms" / "planar_3r.yaml"), "--json")
    assert status == 0 and "D111" in json.loads(out)["zero"]


BAD_SAMPLES = [
    ({"q": [[0, 0]], "qd": [[0, 0]]}, "samples.qdd"),
    ({"q": [[0, 0, 0]], "qd": [[0, 0]], "qdd": [[0, 0]]}, "samples.q"),
    ({"q": [[0, 0]], "qd": [[0, "x"]], "qdd": [[0, 0]]}, "samples.qd"),
    ({"q": [[0, 0]], "qd": [[0, 0]], "qdd": [[0, 1e999]]}, "samples.qdd"),
    ({"q": [[0, 0]], "qd": [[0, 0]], "qdd": [[0, 0]], "t": [0]}, "samples.t"),
    ({"q": [[0, 0], [1, 1]], "qd": [[0, 0]], "qdd": [[0, 0]]}, "samples"),
    ([1, 2, 3], "samples"),
]


@pytest.mark.parametrize(("document", "field"), BAD_SAMPLES)
def test_bad_samples_exit_2(capsys, tmp_path: Path, document, field: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(document))
    status, out, err = run(capsys, "evaluate", "planar_2r", "--samples", str(path))
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith(f"termscope: {field}"), err


def test_samples_not_json_or_missing(capsys, tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text("{not json")
    status, _, err = run(capsys, "evaluate", "planar_2r", "--samples", str(path))
    assert status == 2 and err.startswith("termscope: samples:") and err.count("\n") == 1
    status, _, err = run(capsys, "evaluate", "planar_2r", "--samples", str(tmp_path / "none"))
    assert status == 2 and "samples: no file" in err


def test_bad_arm_file_exit_2(capsys, tmp_path: Path) -> None:
    text = (ROOT / "arms" / "planar_2r.yaml").read_text().replace("mass: 1.5", "mass: -1.5")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    for command in (["derive", str(path)], ["zeros", str(path), "--json"],
                    ["evaluate", str(path), "--samples", "unused.json"]):
        status, out, err = run(capsys, *command)
        assert status == 2 and out == ""
        assert err == "termscope: joints[2].mass: mass must be > 0\n", err
    status, _, err = run(capsys, "derive", "no_such_arm")
    assert status == 2 and err.startswith("termscope: arm: no file")


def test_bad_friction_in_an_arm_file_exits_2_naming_the_field(capsys, tmp_path: Path) -> None:
    text = (ROOT / "arms" / "puma560.yaml").read_text().replace("coulomb: 10.62", "coulomb: -1")
    path = tmp_path / "bad_friction.yaml"
    path.write_text(text)
    status, out, err = run(capsys, "codegen", str(path), "--ops")
    assert status == 2 and out == ""
    assert err == "termscope: joints[2].friction.coulomb: Coulomb friction must be >= 0\n", err


@pytest.mark.parametrize("error", [RuntimeError("boom"), ValueError("boom, not a field")])
def test_internal_error_exits_1_with_an_id(capsys, monkeypatch, tmp_path: Path, error) -> None:
    """A bug is not bad input: status 1, one line with an error id; the traceback is in the
    file the line names."""
    def broken(*args, **kwargs):
        raise error

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.setattr("app.cli.derive", broken)
    status, out, err = run(capsys, "derive", "planar_2r")
    assert status == 1 and out == "" and err.count("\n") == 1
    match = re.fullmatch(rf"termscope: internal error ([0-9a-f]{{12}}): {type(error).__name__}: "
                         r"boom.* \(traceback in (.+)\)\n", err)
    assert match, err
    log = Path(match[2])
    assert log.parent == tmp_path and match[1] in log.name
    assert "Traceback" in log.read_text() and "boom" in log.read_text()


def test_input_error_exits_2_naming_the_field(capsys, tmp_path: Path) -> None:
    text = (ROOT / "arms" / "planar_2r.yaml").read_text().replace("alpha: 0", "alpha: up", 1)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    status, out, err = run(capsys, "zeros", str(path))
    assert status == 2 and out == ""
    assert err.startswith("termscope: joints[1].alpha: 'up' is not an angle") and \
        err.count("\n") == 1, err


@pytest.mark.slow
def test_console_script_in_a_subprocess(tmp_path: Path) -> None:
    """The installed entry point, as a user runs it: status 2 and one stderr line."""
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\njoints:\n  - {type: R, alpha: 90 degrees, mass: 1,"
                    " inertia: {xx: 1, yy: 1, zz: 1}}\n")
    script = Path(sys.executable).parent / "termscope"
    command = [str(script)] if script.exists() else [sys.executable, "-m", "app.cli"]
    result = subprocess.run([*command, "zeros", str(path)], capture_output=True, text=True,
                            cwd=ROOT, timeout=120)
    assert result.returncode == 2
    assert result.stderr.strip().startswith("termscope: joints[1].alpha:")
    assert result.stderr.count("\n") == 1
    good = subprocess.run([*command, "zeros", "planar_2r", "--json"], capture_output=True,
                          text=True, cwd=ROOT, timeout=120)
    assert good.returncode == 0 and "D111" in json.loads(good.stdout)["zero"]


@pytest.mark.slow
def test_output_into_a_closed_pipe_is_not_an_error() -> None:
    """`termscope derive puma560 --symbolic | head -1`: the reader leaves early; no traceback,
    status 0. (176 kB of output: more than a pipe holds, so the writer meets the closed pipe.)"""
    import subprocess
    import sys

    process = subprocess.Popen([sys.executable, "-m", "app.cli", "derive", "puma560", "--symbolic"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert process.stdout is not None
    process.stdout.readline()
    process.stdout.close()  # as `head -1` does
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 0, stderr
    assert b"Traceback" not in stderr
