"""Benchmarks of termscope, one module per area: ``bench_<area>.py`` with a ``main()``.

    .venv/bin/python -m benchmarks.run            # every bench_*.py module (also: make bench)
    .venv/bin/python -m benchmarks.run engine     # only bench_engine.py

Each module prints its figures and a PASS/FAIL line per goal; no test asserts a timing.
"""
