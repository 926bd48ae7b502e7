"""The import structure of ``app``: no cycles, the layers of docs/architecture.md, no imports
hidden inside functions.

* Every module of ``app`` imports on its own, in an interpreter where no other ``app`` module
  was imported first (an import cycle between module-level imports fails there with a
  "partially initialized module" error, whatever order the rest of the suite happened to use).
  Each import runs in a forked child of one interpreter that has imported only the third-party
  libraries ``app`` uses: the same view of ``app`` as a fresh interpreter per module, in ~5 s
  instead of ~26 s.
* The import graph, read from the source with ``ast`` (module-level *and* function-level
  imports: a function-level import only hides a cycle until the function runs), has no cycle.
* Layers: ``app.dynamics`` (the core) imports nothing of the shell or of the analysis;
  ``app.analysis`` imports only the core and itself; nothing imports ``app.cli``.
* No ``app`` module imports another ``app`` module inside a function.

The allow-lists below name what the code does today and other branches of the same refactor
remove; an entry that no longer exists in the code fails ``test_allow_lists_are_current``,
so that it is deleted, not kept as a hole.
"""

from __future__ import annotations

import ast
import json
import os
import pkgutil
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

import app

PACKAGE_DIR = Path(app.__file__).resolve().parent
ROOT = PACKAGE_DIR.parent

Edge = tuple[str, str]  # (importer, imported)

# --- the lazy imports the design keeps, each with its reason -----------------------------------

LAZY_IMPORTS: dict[Edge, str] = {
    # Each CLI command imports its analysis on use: `termscope derive` and `zeros` start
    # without scipy, plotly and the analysis modules (the CLI's start-up is part of its time).
    ("app.cli", "app.analysis.choose"): "cli start-up",
    ("app.cli", "app.analysis.codegen"): "cli start-up",
    ("app.cli", "app.analysis.error_bound"): "cli start-up",
    ("app.cli", "app.analysis.lock"): "cli start-up",
    ("app.cli", "app.analysis.motion"): "cli start-up",
    ("app.cli", "app.analysis.report"): "cli start-up",
    ("app.cli", "app.analysis.simplify"): "cli start-up",
    ("app.cli", "app.server"): "cli start-up (uvicorn, FastAPI only for `serve`)",
    ("app.cli", "app.web.worker"): "cli start-up (RQ and Redis only for `worker`)",
    ("app.control_commands", "app.analysis.simulate"): "cli start-up",
    ("app.cli_regressor", "app.analysis.regressor_code"): "cli start-up",
    # viser is loaded only when the 3D view is switched on (TERMSCOPE_VIEW)
    ("app.server", "app.view"): "viser only with the view enabled",
    ("app.server", "app.view.api"): "with the view off, only its 404 router is loaded",
    ("app.server", "app.view.standalone"): "the view-only app for `termscope view` only",
}
"""``app`` imports inside functions that are there on purpose; any other one fails."""

SHELL = ("app.analysis", "app.web", "app.view", "app.reports", "app.cli")
"""What the core (app.dynamics) must not import."""
ANALYSIS_MAY_IMPORT = ("app.analysis", "app.dynamics")


# --- the modules and their imports -------------------------------------------------------------

def app_modules() -> dict[str, Path]:
    """Every module and package of ``app`` (found with pkgutil, without importing any)."""
    found = {"app": PACKAGE_DIR / "__init__.py"}

    def walk(directory: Path, prefix: str) -> None:
        for info in pkgutil.iter_modules([str(directory)]):
            name = f"{prefix}.{info.name}"
            if info.ispkg:
                found[name] = directory / info.name / "__init__.py"
                walk(directory / info.name, name)
            else:
                found[name] = directory / f"{info.name}.py"

    walk(PACKAGE_DIR, "app")
    return dict(sorted(found.items()))


MODULES = app_modules()


@dataclass(frozen=True)
class Import:
    importer: str
    imported: str
    line: int
    function: str | None  # the enclosing function (qualified name), None at import time

    def __str__(self) -> str:
        where = f"in {self.function}()" if self.function else "module level"
        path = MODULES[self.importer].relative_to(ROOT)
        return f"{self.importer} -> {self.imported} ({path}:{self.line}, {where})"


def _resolve(importer: str, node: ast.ImportFrom) -> str:
    """The absolute module name of a ``from ... import`` (relative imports included)."""
    if not node.level:
        return node.module or ""
    is_package = MODULES[importer].name == "__init__.py"
    parts = importer.split(".")
    base = parts if is_package else parts[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _in_app(name: str) -> bool:
    return name == "app" or name.startswith("app.")


def _target(name: str) -> str:
    """The module that importing ``name`` names: itself, else its longest known prefix."""
    while name not in MODULES and "." in name:
        name = name.rsplit(".", 1)[0]
    return name


def imports_of(importer: str) -> list[Import]:
    """Every import of an ``app`` module in ``importer``'s source, anywhere in the file."""
    tree = ast.parse(MODULES[importer].read_text(encoding="utf-8"), str(MODULES[importer]))
    found: list[Import] = []

    def visit(node: ast.AST, scope: str, function: str | None) -> None:
        if isinstance(node, ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            scope = f"{scope}.{getattr(node, 'name', '<lambda>')}".lstrip(".")
            if not isinstance(node, ast.ClassDef):
                function = scope  # a class body runs at import time, a function's does not
        if isinstance(node, ast.Import):
            for alias in node.names:
                if _in_app(alias.name):
                    found.append(Import(importer, _target(alias.name), node.lineno, function))
        elif isinstance(node, ast.ImportFrom):
            module = _resolve(importer, node)
            if _in_app(module):
                for alias in node.names:
                    candidate = f"{module}.{alias.name}"
                    target = candidate if candidate in MODULES else _target(module)
                    found.append(Import(importer, target, node.lineno, function))
        for child in ast.iter_child_nodes(node):
            visit(child, scope, function)

    visit(tree, "", None)
    return [i for i in dict.fromkeys(found) if i.imported != importer]


ALL_IMPORTS = [i for name in MODULES for i in imports_of(name)]


def strongly_connected(nodes: list[str], edges: set[Edge]) -> list[list[str]]:
    """Tarjan's strongly connected components."""
    successors: dict[str, list[str]] = {n: [] for n in nodes}
    for a, b in sorted(edges):
        successors[a].append(b)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def connect(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for succ in successors[node]:
            if succ not in index:
                connect(succ)
                low[node] = min(low[node], low[succ])
            elif succ in on_stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            components.append(sorted(component))

    for node in nodes:
        if node not in index:
            connect(node)
    return components


def cycles(imports: list[Import]) -> list[str]:
    """One line per strongly connected component of more than one module, with its edges."""
    edges = {(i.importer, i.imported) for i in imports}
    report = []
    for component in strongly_connected(list(MODULES), edges):
        if len(component) > 1:
            members = set(component)
            inside = [str(i) for i in imports if i.importer in members
                      and i.imported in members]
            report.append(f"cycle among {', '.join(component)}:\n    " + "\n    ".join(inside))
    return report


def _in(name: str, packages: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in packages)


# --- each module on its own ----------------------------------------------------------------

IMPORT_ALONE = textwrap.dedent('''
    """argv: libraries to import first, "--", modules. Import each module in its own forked
    child of this interpreter, in which no module of its package was imported before: a fresh
    interpreter's view of the package, without paying each time for the libraries it uses."""
    import importlib, json, os, sys, traceback

    split = sys.argv.index("--")
    libraries, names = sys.argv[1:split], sys.argv[split + 1:]
    own = {name.split(".")[0] for name in names}
    for library in libraries:
        try:
            importlib.import_module(library)
        except BaseException:  # the child that needs it reports it
            pass
    leaked = [m for m in sys.modules if m.split(".")[0] in own]
    assert not leaked, f"the libraries imported the package itself: {leaked}"

    def import_alone(name):
        read, write = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(read)
            try:
                importlib.import_module(name)
                error = None
            except BaseException:
                error = traceback.format_exc()
            with os.fdopen(write, "w") as out:
                json.dump(error, out)
            os._exit(0)
        os.close(write)
        with os.fdopen(read) as answer:
            text = answer.read()
        os.waitpid(pid, 0)
        return json.loads(text) if text else f"importing {name} killed the interpreter"

    print(json.dumps({name: import_alone(name) for name in names}))
''')


def libraries_used() -> list[str]:
    """The modules outside ``app`` that ``app`` imports (at any level), from the source."""
    found: set[str] = set()
    for path in MODULES.values():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                found.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                found.add(node.module)
    return sorted(name for name in found if not _in_app(name) and name != "__future__")


def import_each_alone(names: list[str], path: Path, libraries: list[str]
                      ) -> dict[str, str | None]:
    """{module: None, or the traceback of importing it on its own}."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(path), *filter(None, [os.environ.get("PYTHONPATH")])]))
    done = subprocess.run([sys.executable, "-c", IMPORT_ALONE, *libraries, "--", *names],
                          capture_output=True, text=True, cwd=path, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def imported_alone() -> dict[str, str | None]:
    return import_each_alone(list(MODULES), ROOT, libraries_used())


@pytest.mark.parametrize("name", list(MODULES))
@pytest.mark.slow
def test_module_imports_on_its_own(name: str, imported_alone: dict[str, str | None]) -> None:
    assert imported_alone[name] is None, imported_alone[name]


@pytest.mark.slow
def test_importing_alone_catches_a_cycle(tmp_path: Path) -> None:
    """The negative control: two modules importing each other's names at module level."""
    package = tmp_path / "cyclic"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("from cyclic.b import B\nA = 1\n")
    (package / "b.py").write_text("from cyclic.a import A\nB = 2\n")
    (package / "c.py").write_text("import json\nC = 3\n")
    result = import_each_alone(["cyclic.a", "cyclic.b", "cyclic.c"], tmp_path, ["json"])
    assert "partially initialized module" in result["cyclic.a"]
    assert "partially initialized module" in result["cyclic.b"]
    assert result["cyclic.c"] is None


# --- the import graph ----------------------------------------------------------------------

def test_every_module_is_found() -> None:
    assert {"app.dynamics.model", "app.analysis.horner", "app.web.routes.pages", "app.cli",
            "app.view", "app.web.routes"} <= set(MODULES)
    assert all(path.is_file() for path in MODULES.values())
    # imports are read at both levels, with their place
    model = {(i.imported, i.function) for i in imports_of("app.dynamics.model")}
    assert ("app.dynamics.arm", None) in model


def test_no_import_cycles() -> None:
    found = cycles(ALL_IMPORTS)
    assert not found, "import cycles in app:\n" + "\n".join(found)


def test_the_cycle_check_finds_a_cycle() -> None:
    """The negative control: one made-up back edge closes a cycle, and the report names it."""
    made_up = Import("app.dynamics.arm", "app.dynamics.model", 1, "f")
    found = cycles([*ALL_IMPORTS, made_up])
    named = [c for c in found if "app.dynamics.arm -> app.dynamics.model "
             "(app/dynamics/arm.py:1, in f())" in c]
    assert len(named) == 1 and "app.dynamics.model -> app.dynamics.arm" in named[0]


def test_no_function_level_imports_of_app() -> None:
    hidden = [i for i in ALL_IMPORTS if i.function is not None
              and (i.importer, i.imported) not in LAZY_IMPORTS]
    assert not hidden, "imports of app inside functions:\n" + "\n".join(map(str, hidden))


def _layer_violations(importers: tuple[str, ...], allowed) -> list[str]:
    return [str(i) for i in ALL_IMPORTS if _in(i.importer, importers) and not allowed(i.imported)
            ]


def test_the_core_imports_no_analysis_and_no_shell() -> None:
    wrong = _layer_violations(("app.dynamics",), lambda name: not _in(name, SHELL))
    assert not wrong, "app.dynamics imports:\n" + "\n".join(wrong)


def test_analysis_imports_only_the_core() -> None:
    wrong = _layer_violations(("app.analysis",), lambda name: _in(name, ANALYSIS_MAY_IMPORT))
    assert not wrong, "app.analysis imports:\n" + "\n".join(wrong)


VIEW_MAY_IMPORT_FROM_WEB = ("app.web.clients", "app.web.deps", "app.web.errors", "app.web.guard",
                            "app.web.ids", "app.web.schemas", "app.web.settings")
"""The web's edge the 3D view shares (client identity, arm references, origin checks, error
handlers, ids, settings, its request schemas): nothing of the jobs, the models or the routes."""


def test_the_web_never_imports_the_view_and_the_view_only_the_webs_edge() -> None:
    """One direction between the two halves of the shell; app.server alone puts them
    together (issue 21: the one arrow that ran back up)."""
    back = _layer_violations(("app.web",), lambda name: not _in(name, ("app.view",)))
    assert not back, "app.web imports app.view:\n" + "\n".join(back)
    deep = _layer_violations(("app.view",), lambda name: not _in(name, ("app.web",))
                             or name in VIEW_MAY_IMPORT_FROM_WEB)
    assert not deep, "app.view imports more of app.web than its edge:\n" + "\n".join(deep)


def test_nothing_imports_the_cli() -> None:
    wrong = [str(i) for i in ALL_IMPORTS if i.imported == "app.cli"]
    assert not wrong, "\n".join(wrong)


def test_lazy_imports_are_current() -> None:
    """Every lazy import listed is still in the code, inside a function (delete stale ones)."""
    hidden = {(i.importer, i.imported) for i in ALL_IMPORTS if i.function is not None}
    assert not set(LAZY_IMPORTS) - hidden, sorted(set(LAZY_IMPORTS) - hidden)


@pytest.mark.slow
def test_the_cli_starts_without_the_urdf_and_analysis_stacks() -> None:
    """`termscope derive` pays only for what it uses: yourdfpy (with trimesh) and scipy's
    spatial module load with a URDF file, the analysis with its commands (not a timing test:
    which modules a plain start imports)."""
    heavy = ["yourdfpy", "trimesh", "scipy.spatial", "app.analysis.significance", "plotly"]
    script = ("import sys, app.cli; print(' '.join(m for m in " + repr(heavy)
              + " if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            check=True, cwd=ROOT)
    assert result.stdout.strip() == "", f"imported at start: {result.stdout.strip()}"
