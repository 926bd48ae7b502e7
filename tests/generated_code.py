"""Generated code (app/analysis/codegen.py) run as the user runs it: Python imported, C compiled
with gcc, MATLAB/Octave read line by line into NumPy (no MATLAB or Octave here); and its
operations counted from the emitted text, for the tests that check the header's counts."""

from __future__ import annotations

import ast
import importlib.util
import re
import subprocess
import textwrap
from pathlib import Path
from types import ModuleType

import numpy as np


def load_generated_python(code: str, folder: Path, name: str = "generated") -> ModuleType:
    """``code`` written to ``folder/name.py`` and imported as a module."""
    path = folder / f"{name}.py"
    path.write_text(code)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_generated_c(gcc: str, code: str, n: int, outputs: int, q, qd, qdd, folder: Path,
                    function: str = "termscope_forces") -> np.ndarray:
    """Compile the generated C with gcc -O2 -Wall -Werror and run it on the samples."""
    source = folder / "forces.c"
    main = textwrap.dedent(f"""
        #include <stdio.h>
        void {function}(const double q[{n}], const double qd[{n}],
                              const double qdd[{n}], double out[{outputs}]);
        int main(void) {{
            double q[{n}], qd[{n}], qdd[{n}], out[{outputs}];
            while (1) {{
                for (int i = 0; i < {n}; ++i) if (scanf("%lf", &q[i]) != 1) return 0;
                for (int i = 0; i < {n}; ++i) if (scanf("%lf", &qd[i]) != 1) return 1;
                for (int i = 0; i < {n}; ++i) if (scanf("%lf", &qdd[i]) != 1) return 1;
                {function}(q, qd, qdd, out);
                for (int i = 0; i < {outputs}; ++i) printf("%.17g ", out[i]);
                printf("\\n");
            }}
        }}
    """)
    source.write_text(code + main)
    binary = folder / "forces"
    subprocess.run([gcc, "-std=c99", "-O2", "-Wall", "-Werror", str(source), "-o", str(binary),
                    "-lm"], check=True, capture_output=True, text=True)
    lines = [" ".join(f"{x:.17g}" for x in np.concatenate([a, b, c]))
             for a, b, c in zip(q, qd, qdd)]
    result = subprocess.run([str(binary)], input="\n".join(lines) + "\n", check=True,
                            capture_output=True, text=True)
    return np.array([[float(x) for x in line.split()] for line in result.stdout.splitlines()])


_MATLAB_LINE = re.compile(r"\s*(\w+(?:\(\d+\))?) = (.+);")
_MATLAB_INDEX = re.compile(r"\b(q|qd|qdd|out)\((\d+)\)")


def run_generated_matlab(code: str, q, qd, qdd) -> np.ndarray:
    """The generated MATLAB function run on each sample: every statement of its body is one
    scalar assignment (``x = expr;``, ``out(k) = expr;``) of +, −, .*, ./, sin, cos, sign and
    1-based indices, read into Python one to one; any other statement fails the test."""
    lines = code.splitlines()
    assert lines[0].startswith("function out = ") and lines[-1] == "end", lines[0]
    statements = []
    for line in lines[1:-1]:
        if line.strip().startswith("%"):
            continue
        match = _MATLAB_LINE.fullmatch(line)
        assert match, f"not a scalar assignment: {line!r}"
        target, value = match.groups()
        if value.startswith("zeros("):
            statements.append(f"{target} = {{}}")
            continue
        for token, python in ((".*", "*"), ("./", "/"), (".^", "**")):
            value = value.replace(token, python)
        assert not re.search(r"[\^'\[\]{};]", value), value
        index = lambda m: f"{m.group(1)}[{int(m.group(2)) - 1}]"
        statements.append(f"{_MATLAB_INDEX.sub(index, target)} = {_MATLAB_INDEX.sub(index, value)}")
    program = compile("\n".join(statements), "generated.m", "exec")
    rows = []
    for qi, vi, ai in zip(q, qd, qdd):
        scope = {"q": list(qi), "qd": list(vi), "qdd": list(ai), "sin": np.sin, "cos": np.cos,
                 "sign": np.sign}
        exec(program, scope)  # the test's own generated code, never user text
        out = scope["out"]
        rows.append([out[k] for k in range(len(out))])
    return np.array(rows, float)


def count_python_ops(code: str) -> dict[str, int]:
    """{"mul", "add", "trig"} counted from generated NumPy code by the rules of
    docs/operation-counts.md: each * and / one multiplication, each + and − one addition (a
    sign free), each np.sin/np.cos call one trig function, the additions of an angle's
    argument once per distinct argument (sin and cos share it)."""
    tree = ast.parse(code)
    counts = {"mul": 0, "add": 0, "trig": 0}
    arguments: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.Call) and ast.unparse(node.func) in ("np.sin", "np.cos"):
            counts["trig"] += 1
            argument = ast.unparse(node.args[0])
            if argument not in arguments:
                arguments.add(argument)
                visit(node.args[0])
            return
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, (ast.Mult, ast.Div)):
                counts["mul"] += 1
            elif isinstance(node.op, (ast.Add, ast.Sub)):
                counts["add"] += 1
            else:
                raise AssertionError(f"uncounted operator {ast.unparse(node)}")
        for child in ast.iter_child_nodes(node):
            visit(child)

    function = next(n for n in tree.body if isinstance(n, ast.FunctionDef))
    for statement in function.body[3:]:  # after the docstring and the two np.asarray lines
        visit(statement)
    return counts
