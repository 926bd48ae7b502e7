"""The API through its HTTP client: answers match the engine, bad input names the field."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from app.analysis.codegen import CodegenError
from app.analysis.tasks import CodegenTask
from app.arm_files import library_arms, load_arm
from app.dynamics.arm import ArmError, arm_from_data
from app.dynamics.collect import collect_on_parameters
from app.dynamics.errors import FieldError
from app.dynamics.evaluate import evaluate
from app.dynamics.model import derive
from app.dynamics.parameters import structure_key
from app.dynamics.printing import as_text
from app.dynamics.zeros import classify_zeros, zero_names

from .helpers import QUINTIC


def test_health_and_arm_library(client):
    assert client.get("/api/health").json() == {"status": "ok", "database": "ok", "jobs": "ok"}
    arms = client.get("/api/arms").json()
    assert [a["name"] for a in arms] == library_arms()
    stanford = next(a for a in arms if a["name"] == "stanford")
    assert stanford == {"name": "stanford", "title": "Stanford arm", "n": 6,
                        "joint_types": "RRPRRR"}
    arm = client.get("/api/arms/stanford").json()
    assert arm["joints"][0]["alpha"] == pytest.approx(-np.pi / 2)  # radians
    assert client.get("/api/arms/nonesuch").status_code == 404


def test_validate(client, stanford):
    answer = client.post("/api/arms/validate", json={"arm": stanford}).json()
    assert answer == {"valid": True, "n": 6, "joint_types": "RRPRRR",
                      "structure_key": structure_key(load_arm("stanford"))}
    by_name = client.post("/api/arms/validate", json={"arm": "stanford"}).json()
    assert by_name["structure_key"] == answer["structure_key"]


@pytest.mark.parametrize(("edit", "loc", "words"), [
    (lambda a: a["joints"][2].update(mass=-1), ["body", "arm", "joints", 2, "mass"], "> 0"),
    (lambda a: a["joints"][0].update(alpha="ninety"), ["body", "arm", "joints", 0, "alpha"],
     "not an angle"),
    (lambda a: a["joints"][1]["inertia"].update(xx=-5), ["body", "arm", "joints", 1, "inertia"],
     "semi-definite"),
    (lambda a: a.update(joints=[]), ["body", "arm", "joints"], "at least 1"),
    (lambda a: a["joints"][0].update(type="X"), ["body", "arm", "joints", 0, "type"], "'R'"),
    (lambda a: a.update(colour="red"), ["body", "arm", "colour"], "not permitted"),
    (lambda a: a["joints"][3].update(symmetry=["com_on_z", "Ixx=Izz"]),
     ["body", "arm", "joints", 3], "symmetry"),
    (lambda a: a["joints"][1].update(friction={"coulomb": -1}),
     ["body", "arm", "joints", 1, "friction", "coulomb"], "Coulomb friction must be >= 0"),
    (lambda a: a["joints"][0].update(friction={"viscous": "fast"}),
     ["body", "arm", "joints", 0, "friction", "viscous"], "expected a number"),
    (lambda a: a["joints"][0].update(friction={"stiction": 1.0}),
     ["body", "arm", "joints", 0, "friction", "stiction"], "not permitted"),
    (lambda a: a["joints"][4].update(rotor={"inertia": -2e-4, "gear_ratio": 50}),
     ["body", "arm", "joints", 4, "rotor", "inertia"], "must be >= 0"),
])
def test_malformed_arms_name_the_field(client, stanford, edit, loc, words):
    edit(stanford)
    response = client.post("/api/arms/validate", json={"arm": stanford})
    assert response.status_code == 422
    detail = response.json()["detail"]
    assert detail[0]["loc"] == loc
    assert words in detail[0]["msg"]


@pytest.mark.parametrize("name", ["../pyproject", "/etc/passwd", "stanford.yaml", "x" * 100])
def test_library_names_never_reach_the_file_system(client, name):
    response = client.post("/api/arms/validate", json={"arm": name})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "arm"]


def test_zeros_match_the_engine(client):
    answer = client.post("/api/zeros", json={"arm": "stanford", "mode": "symbolic"}).json()
    info = classify_zeros(derive(load_arm("stanford"), "symbolic"))
    assert answer["zero"] == zero_names(info)
    assert answer["classes"] == {name: info[name].kind for name in answer["zero"]}
    assert answer["classes"]["D111"] == "eq5"
    assert answer["classes"]["D133"] == "eq6"  # joint 3 is prismatic


def test_expressions_match_the_engine(client):
    answer = client.post("/api/expressions", json={
        "arm": "stanford", "mode": "symbolic", "functions": ["D11", "D111", "D3"]}).json()
    model = derive(load_arm("stanford"), "symbolic")
    assert answer["D11"]["text"] == as_text(model.function("D11"))
    assert answer["D11"]["mathml"].startswith("<math")
    assert answer["D111"] == {**answer["D111"], "zero": True, "class": "eq5", "text": "0"}
    assert set(answer["D3"]["ops"]) == {"expanded", "cse"}
    bad = client.post("/api/expressions", json={"arm": "stanford", "functions": ["D11", "D71"]})
    assert bad.status_code == 422
    assert bad.json()["detail"][0]["loc"] == ["body", "functions", 1]


def test_expressions_carry_the_collected_form(client):
    """Beside the expanded form, the function collected on its parameters (the page's
    default view of an equation): the engine's own grouping, in text, LaTeX and MathML."""
    answer = client.post("/api/expressions", json={
        "arm": "stanford", "mode": "symbolic", "functions": ["D11"]}).json()["D11"]
    model = derive(load_arm("stanford"), "symbolic")
    form = collect_on_parameters(model.function("D11"), model.variables, model.params.symbols)
    assert answer["collected"] == {"text": form.as_text(), "latex": form.as_latex(),
                                   "mathml": form.as_mathml(), "groups": form.mathml_pieces(),
                                   "terms": form.size}
    assert answer["collected"]["terms"] < len(answer["text"].split(" + "))
    numeric = client.post("/api/expressions", json={
        "arm": "stanford", "functions": ["D11"]}).json()["D11"]["collected"]
    assert "(" not in numeric["text"]  # numbers in place of the parameters: the expanded terms


def test_worked_derivation_is_the_cores_with_the_zero_class(client):
    """POST /api/worked: the core's term-by-term sum (app/dynamics/worked.py) with the
    function's zero class; a bad name is a 422 at ``function``."""
    answer = client.post("/api/worked", json={"arm": "stanford", "function": "D21"}).json()
    assert answer["canonical"] == "D12" and answer["agrees"] is True
    assert answer["mode"] == "symbolic" and answer["class"] == "nonzero"
    assert [t["p"] for t in answer["terms"]] == [2, 3, 4, 5, 6]
    zero = client.post("/api/worked", json={"arm": "stanford", "function": "D212"}).json()
    assert zero["class"] == "eq5" and all(t["zero"] for t in zero["terms"])
    bad = client.post("/api/worked", json={"arm": "stanford", "function": "D71"})
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == ["body", "function"]


def test_evaluate_matches_the_engine(client, stanford):
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-1, 1, (20, 6)) for _ in range(3))
    q[:, 2] = rng.uniform(0.4, 1.0, 20)
    stanford["joints"][5]["mass"] = 2.5  # a numeric edit: the same structure
    answer = client.post("/api/evaluate", json={"arm": stanford, "samples": {
        "q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist()}})
    assert answer.status_code == 200
    arm = arm_from_data(stanford)
    expected = evaluate(derive(arm, "numeric"), q, qd, qdd)
    got = answer.json()
    np.testing.assert_allclose(got["F"], expected.F, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(got["D_ijk"], expected.D_ijk, rtol=1e-9, atol=1e-12)


def test_evaluate_and_significance_carry_the_drive(client, stanford):
    """A rotor and friction sent with the arm: F has their terms, the report
    their kinds, numeric edits of them reuse the structure."""
    stanford["joints"][0]["rotor"] = {"inertia": 3.0e-4, "gear_ratio": 80.0}
    stanford["joints"][1]["friction"] = {"viscous": 2.0, "coulomb": 1.5}
    rng = np.random.default_rng(2)
    q, qd, qdd = (rng.uniform(-1, 1, (10, 6)) for _ in range(3))
    q[:, 2] = rng.uniform(0.4, 1.0, 10)
    answer = client.post("/api/evaluate", json={"arm": stanford, "samples": {
        "q": q.tolist(), "qd": qd.tolist(), "qdd": qdd.tolist()}})
    assert answer.status_code == 200
    arm = arm_from_data(stanford)
    expected = evaluate(derive(arm, "numeric"), q, qd, qdd).F
    np.testing.assert_allclose(answer.json()["F"], expected, rtol=1e-9, atol=1e-9)
    bare = evaluate(derive(load_arm("stanford"), "numeric"), q, qd, qdd).F
    np.testing.assert_allclose(expected[:, 1] - bare[:, 1],
                               2.0 * qd[:, 1] + 1.5 * np.sign(qd[:, 1]), atol=1e-9)
    report = client.post("/api/significance", json={"arm": stanford, "motion": QUINTIC}).json()
    kinds = {entry["kind"] for entry in report["ranking"]}
    assert {"actuator_inertia", "viscous_friction", "coulomb_friction"} <= kinds
    assert {"Ja1", "Bv2", "Fc2"} <= {entry["function"] for entry in report["ranking"]}


@pytest.mark.parametrize(("samples", "loc"), [
    ({"q": [[0, 1]], "qd": [[0] * 6], "qdd": [[0] * 6]}, ["body", "samples", "q"]),
    ({"q": [[0] * 6], "qd": [[0] * 6] * 2, "qdd": [[0] * 6]}, ["body", "samples"]),
    ({"q": [[0] * 6], "qd": [["a"] * 6], "qdd": [[0] * 6]}, ["body", "samples", "qd"]),
    ({"q": [[0] * 6], "qd": [[0] * 6]}, ["body", "samples", "qdd"]),
    ({"q": [[1e300] * 6], "qd": [[1e300] * 6], "qdd": [[1e300] * 6]}, ["body", "samples"]),
])
def test_bad_samples_are_422(client, samples, loc):
    response = client.post("/api/evaluate", json={"arm": "stanford", "samples": samples})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"][:len(loc)] == loc


def test_non_finite_numbers_in_json_are_422(client):
    body = '{"arm": "stanford", "samples": {"q": [[NaN,0,0,0,0,0]], "qd": [[0,0,0,0,0,0]], ' \
           '"qdd": [[0,0,0,0,0,0]]}}'
    response = client.post("/api/evaluate", content=body,
                           headers={"content-type": "application/json"})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"][:3] == ["body", "samples", "q"]


def test_not_json_is_422(client):
    response = client.post("/api/arms/validate", content=b"{not json",
                           headers={"content-type": "application/json"})
    assert response.status_code == 422


def test_too_large_bodies_are_413(client):
    limit = client.app.state.settings.max_body_bytes
    big = json.dumps({"arm": "stanford", "pad": "x" * (limit + 10)})
    declared = client.post("/api/arms/validate", content=big,
                           headers={"content-type": "application/json"})
    assert declared.status_code == 413  # Starlette's answer, before the body is read

    def chunks():  # no Content-Length: the streamed size decides
        for _ in range(limit // 65536 + 2):
            yield b" " * 65536

    response = client.post("/api/arms/validate", content=chunks(),
                           headers={"content-type": "application/json"})
    assert response.status_code == 413
    assert response.json() == {"detail": f"request body larger than {limit} bytes"}


def test_unknown_ids_are_404(client):
    for method, path in [("GET", "/api/derivations/nope"), ("DELETE", "/api/derivations/nope"),
                         ("GET", "/api/derivations/nope/events"), ("GET", "/api/reports/nope"),
                         ("DELETE", "/api/reports/nope"), ("GET", "/reports/nope")]:
        assert client.request(method, path).status_code == 404, path


def test_significance(client):
    answer = client.post("/api/significance", json={"arm": "stanford", "motion": QUINTIC,
                                                      "threshold": 0.05})
    assert answer.status_code == 200
    report = answer.json()
    assert report["n"] == 6 and len(report["t"]) == QUINTIC["samples"]
    assert sum(report["totals"].values()) == pytest.approx(1.0)
    for force in report["forces"]:
        by_kind = np.sum([force["by_kind"][k] for k in force["by_kind"]], axis=0)
        np.testing.assert_allclose(by_kind, force["F"], atol=1e-6)
    assert report["simplified"]["kept"]


def test_significance_bad_motion_names_the_field(client):
    motion = {**QUINTIC, "duration": -1}
    response = client.post("/api/significance", json={"arm": "stanford", "motion": motion})
    assert response.status_code == 422
    assert response.json()["detail"][0]["loc"] == ["body", "motion", "duration"]
    motion = {**QUINTIC, "to": [0, 1]}
    response = client.post("/api/significance", json={"arm": "stanford", "motion": motion})
    assert response.json()["detail"][0]["loc"] == ["body", "motion", "to"]


def test_speeds_show_velocity_terms_growing(client):
    answer = client.post("/api/significance/speeds", json={
        "arm": "stanford", "motion": QUINTIC, "speeds": [0.2, 1, 4]}).json()
    assert answer["speeds"] == [0.2, 1, 4]
    assert answer["kinds"]["gravity"][0] > answer["kinds"]["gravity"][-1]


@pytest.mark.slow
def test_lock_and_codegen(client):
    locked = client.post("/api/lock", json={"arm": "stanford", "lock": {"4": 0, "5": 0, "6": 0}})
    assert locked.status_code == 200
    assert len(locked.json()["joints"]) == 3
    bad = client.post("/api/lock", json={"arm": "stanford", "lock": {"9": 0}})
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == ["body", "lock", "9"]
    code = client.post("/api/codegen", json={"arm": locked.json(), "lang": "python"}).json()
    assert "def termscope_forces" in code["code"]
    assert code["ops"]["mul"] > 0
    simplified = client.post("/api/codegen", json={
        "arm": locked.json(), "lang": "c", "threshold": 0.2,
        "workspace": {"samples": 100}}).json()
    assert simplified["ops"]["mul"] < code["ops"]["mul"]  # fewer terms, fewer operations
    assert "share >= 0.2" in simplified["code"]
    assert code["error"] is None  # the exact code has no error to report
    error = simplified["error"]  # the worst over the workspace box (docs/api-contract.md)
    assert {"worst", "joint", "at", "box", "bound"} <= set(error)
    assert error["box"]["velocity"] == [1.0] * 3 and error["bound"] >= error["worst"]
    chosen = client.post("/api/codegen", json={"arm": locked.json(), "error": 0.05,
                                               "workspace": {"samples": 100}}).json()
    assert chosen["error"]["worst"] <= 0.05 and chosen["choice"]["target"] == 0.05
    both = client.post("/api/codegen", json={"arm": "stanford", "error": 0.05, "threshold": 0.1})
    assert both.status_code == 422 and both.json()["detail"][0]["loc"] == ["body", "error"]
    one = client.post("/api/codegen", json={"arm": "stanford", "function": "D11", "lang": "c"})
    assert one.status_code == 200 and one.json()["outputs"]
    bad = client.post("/api/codegen", json={"arm": "stanford", "function": "D99"})
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == ["body", "function"]


def test_static_page_and_files(tmp_path):
    from fastapi.testclient import TestClient

    from app.server import create_app

    from .helpers import make_settings

    static = tmp_path / "static"
    (static / "css").mkdir(parents=True)
    (static / "index.html").write_text("<!doctype html><title>page</title>")
    (static / "css" / "app.css").write_text("body{}")
    app = create_app(make_settings(tmp_path / "data", static_dir=static))
    with TestClient(app) as client:
        assert client.get("/").text == "<!doctype html><title>page</title>"
        head = client.head("/")  # monitors and link checkers ask HEAD first
        assert head.status_code == 200 and head.headers["content-type"].startswith("text/html")
        assert head.content == b""
        assert client.get("/css/app.css").text == "body{}"
        assert client.get("/css/nothing.css").status_code == 404
        assert client.get("/vendor/plotly.min.js").status_code == 200
        assert client.get("/docs").status_code == 200
    (static / "index.html").unlink()
    with TestClient(create_app(make_settings(tmp_path / "data", static_dir=static))) as client:
        assert "/docs" in client.get("/").text  # a pointer to the API until the page exists


def test_settings_from_the_environment(monkeypatch, tmp_path):
    from app.web.settings import Settings

    monkeypatch.setenv("DATABASE_URL", "postgres://u:p@db/termscope")
    monkeypatch.setenv("TERMSCOPE_QUEUE_SIZE", "3")
    monkeypatch.setenv("TERMSCOPE_VIEW", "0")
    settings = Settings()
    assert settings.resolved_database_url == "postgresql+psycopg://u:p@db/termscope"
    assert settings.queue_size == 3 and settings.view is False
    monkeypatch.delenv("DATABASE_URL")
    monkeypatch.setenv("TERMSCOPE_DATA_DIR", str(tmp_path))
    assert Settings().resolved_database_url == f"sqlite:///{tmp_path / 'termscope.sqlite'}"


@pytest.mark.parametrize(("body", "path", "loc", "start"), [
    ({"arm": "stanford", "motion": {**QUINTIC, "to": [0, 0, "1deg", 0, 0, 0]}},
     "/api/significance", ["body", "motion", "to", 2], "motion.to[2]: joint 3 is prismatic"),
    ({"arm": "stanford", "motion": {**QUINTIC, "to": [0, 0, 1.5, 0, 0, 0]}},
     "/api/significance", ["body", "motion", "to"], "motion.to: joint 3 leaves its limits"),
    ({"arm": "stanford", "workspace": {"velocity": [1, 1]}},
     "/api/simplify", ["body", "workspace", "velocity"], "workspace.velocity: 2 values"),
    ({"arm": "stanford", "lock": {"9": 0}}, "/api/lock", ["body", "lock", "9"], "lock.9: no "),
    ({"arm": "nonesuch"}, "/api/arms/validate", ["body", "arm"], "arm: no library arm"),
    ({"arm": "stanford", "samples": {"q": [[0] * 6], "qd": [[0] * 5], "qdd": [[0] * 6]}},
     "/api/evaluate", ["body", "samples", "qd"], "samples.qd: expected N rows"),
])
def test_core_errors_answer_422_with_their_loc(client, body, path, loc, start):
    """A FieldError's loc goes into the answer as it is, after "body"; msg is its text."""
    response = client.post(path, json=body)
    assert response.status_code == 422
    item = response.json()["detail"][0]
    assert item["loc"] == loc and item["type"] == "value_error"
    assert item["msg"].startswith(start), item["msg"]


def test_arm_locs_count_joints_from_zero_as_pydantic_does(client, stanford):
    """The core's ArmError and the API's pydantic errors agree on loc: indices from 0 (the
    core's text numbers joints from 1, for people: joints[3].mass is joints[2])."""
    stanford["joints"][2]["mass"] = -1
    answer = client.post("/api/arms/validate", json={"arm": stanford}).json()["detail"][0]
    with pytest.raises(ArmError) as caught:
        arm_from_data(stanford)
    assert answer["loc"] == ["body", *caught.value.loc] == ["body", "arm", "joints", 2, "mass"]
    assert str(caught.value).startswith("joints[3].mass: ")


@pytest.fixture
def loose_client(tmp_path):
    """A client that answers a server error as the server does instead of raising it."""
    from fastapi.testclient import TestClient

    from app.server import create_app

    from .helpers import make_settings

    with TestClient(create_app(make_settings(tmp_path)), raise_server_exceptions=False) as client:
        yield client


@pytest.mark.parametrize("error", [RuntimeError("boom"), ValueError("not a field error"),
                                   KeyError("D11")])
def test_internal_errors_are_500_with_an_id_in_the_log(loose_client, monkeypatch, caplog, error):
    """Only input errors (FieldError, pydantic's) are 422; anything else is a bug: 500 with an
    id that the log line carries, never a 422 that blames the input."""
    def broken(*args, **kwargs):
        raise error

    monkeypatch.setattr("app.web.routes.functions.evaluate", broken)
    samples = {"q": [[0] * 6], "qd": [[0] * 6], "qdd": [[0] * 6]}
    with caplog.at_level("ERROR", logger="app.web.errors"):
        response = loose_client.post("/api/evaluate", json={"arm": "stanford",
                                                            "samples": samples})
    assert response.status_code == 500
    answer = response.json()
    assert set(answer) == {"detail", "error_id"} and answer["error_id"] in answer["detail"]
    logged = [record for record in caplog.records if answer["error_id"] in record.getMessage()]
    assert logged and logged[0].exc_info is not None
    assert type(error).__name__ in logged[0].getMessage()


def test_non_finite_results_are_found():
    from app.web.errors import finite_json

    assert finite_json({"a": [1.0, 2.5], "b": "NaN, Infinity"}, "motion").startswith(b"{")
    for bad in (float("nan"), float("inf"), -float("inf")):
        with pytest.raises(FieldError) as caught:
            finite_json({"forces": [{"F": [0.0, bad]}]}, "motion")
        assert caught.value.loc == ("motion",)


def test_a_workers_field_error_reaches_the_server_whole(client):
    """A FieldError raised in a worker process arrives with its type and loc (no text to
    parse): the codegen route raises it as it is."""
    engine = client.app.state.engine
    arm = load_arm("planar_2r")
    models = client.portal.call(engine.models, arm, "numeric")
    job = engine.pool.submit("codegen", CodegenTask(models.numeric, "c", function="D99"))
    with pytest.raises(RuntimeError):
        job.future.result(timeout=120)
    assert job.error_kind == "input"
    assert isinstance(job.input_error, CodegenError)
    assert job.input_error.loc == ("function",) and str(job.input_error) == job.error


def test_simplify_answers_its_error_over_the_box_or_along_the_motion(client):
    over = client.post("/api/simplify", json={"arm": "planar_2r", "function": "D11",
                                              "workspace": {"samples": 100, "velocity": 2}})
    assert over.status_code == 200
    error = over.json()["error"]
    assert error["box"]["along"] == "box" and error["box"]["velocity"] == [2.0, 2.0]
    assert 0 <= error["worst"] <= 1 and error["bound"] is None
    along = client.post("/api/simplify", json={"arm": "stanford", "function": "D11",
                                               "motion": QUINTIC})
    assert along.status_code == 200
    assert along.json()["error"]["box"]["along"] == "motion"


def test_zeros_set_the_papers_list_against_a_stanford_shaped_arm(client):
    """The paper's §4 list comes with the zeros of an RRPRRR arm (as `zeros --paper`), and
    only then: the 35 are found on the Stanford arm; a planar arm gets no such field."""
    stanford = client.post("/api/zeros", json={"arm": "stanford", "mode": "symbolic"}).json()
    assert stanford["paper"]["listed"] == 35 and not stanford["paper"]["missing"]
    assert set(stanford["paper"]["found"]) <= set(stanford["zero"])
    assert client.post("/api/zeros", json={"arm": "planar_2r"}).json()["paper"] is None


@pytest.mark.parametrize("name", library_arms())
@pytest.mark.slow
def test_every_library_arms_default_motion_shows_velocity_terms(client, name):
    """The page's default motion (first pose → second, static/js/motion.js defaultMotion) loads
    some joint with centripetal or Coriolis terms: the planar arms' stretched → up turned the
    stretched arm about joint 1 alone, where both are zero at every speed (the §5 lesson empty)."""
    arm = client.get(f"/api/arms/{name}").json()
    first, second = list(arm["poses"])[:2]
    motion = {"type": "quintic", "from": first, "to": second, "duration": 2.0, "samples": 100}
    kinds = client.post("/api/significance/speeds", json={
        "arm": name, "motion": motion, "speeds": [1]}).json()["kinds"]
    assert kinds["centripetal"][0] + kinds["coriolis"][0] > 1e-6, (name, first, second)


@pytest.mark.parametrize("typed", ["1e400", " -1e400 ", "1e400deg"])
def test_a_number_past_the_float_range_reads_the_same_in_a_length_and_an_angle(
        client, stanford, typed):
    """What the page's editor sends for "1e400" (Number() is infinite, so the text): one
    message in d and in θ (they said "expected a number" and "must be finite"), each at its
    own field."""
    answers = {}
    for field in ("d", "theta"):
        if field == "d" and typed.endswith("deg"):
            continue
        arm = copy.deepcopy(stanford)
        arm["joints"][1][field] = typed
        detail = client.post("/api/arms/validate", json={"arm": arm}).json()["detail"]
        assert [item["loc"] for item in detail] == [["body", "arm", "joints", 1, field]]
        answers[field] = detail[0]["msg"]
    for msg in answers.values():
        assert msg == (f"must be finite: {typed.strip()} is out of range (|value| at most "
                       "1e+06, SI units)"), msg
