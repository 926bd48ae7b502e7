"""tests/js/fixtures/python_side.json, which the JS unit tests (tests/js/*.test.mjs, run by
`make js-test`) check the page's modules against, is what make_python_side.py writes today:
a change on the Python side (the packed series, ε's text, the vocabulary, the function names,
the zero reasons, the library arms) fails here until the fixture is regenerated, and the JS
tests then check the page against the new answer. (Here, not in node: the JS tests need no
Python and run in seconds.)"""

from __future__ import annotations

import contextlib
import importlib.util
import io
from pathlib import Path

FIXTURES = Path(__file__).parent / "fixtures"


def test_python_side_fixture_is_current():
    spec = importlib.util.spec_from_file_location("make_python_side",
                                                  FIXTURES / "make_python_side.py")
    assert spec is not None and spec.loader is not None
    generator = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(generator)
    written = io.StringIO()
    with contextlib.redirect_stdout(written):
        generator.main()
    assert written.getvalue() == (FIXTURES / "python_side.json").read_text(encoding="utf-8"), (
        "the Python side has changed: regenerate with .venv/bin/python "
        "tests/js/fixtures/make_python_side.py > tests/js/fixtures/python_side.json")
