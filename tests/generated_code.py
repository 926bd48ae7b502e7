"""Generated Python code (app/analysis/codegen.py) loaded as a module, for the tests that run it."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType


def load_generated_python(code: str, folder: Path, name: str = "generated") -> ModuleType:
    """``code`` written to ``folder/name.py`` and imported as a module."""
    path = folder / f"{name}.py"
    path.write_text(code)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
