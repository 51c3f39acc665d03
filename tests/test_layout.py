"""The package's layout: the toolkit never imports the paper, no import cycle, no private name
imported across modules, and every function-local import says why it is local."""

import ast
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "adaug"
GENERIC = ("adaug.modeling", "adaug.synthesis", "adaug.verify", "adaug.sim", "adaug.export")


def _modules() -> dict[str, ast.Module]:
    out = {}
    for p in ROOT.rglob("*.py"):
        parts = p.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = ast.parse(p.read_text(), filename=str(p))
    return out


MODULES = _modules()


def _imports(tree: ast.Module, *, top_level_only: bool):
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("adaug"):
            yield node.module, [a.name for a in node.names], node
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("adaug"):
                    yield a.name, [], node


def test_the_toolkit_never_imports_the_paper():
    bad = [(m, target) for m, tree in MODULES.items() if m.startswith(GENERIC)
           for target, _, _ in _imports(tree, top_level_only=False)
           if target == "adaug.paper" or target.startswith("adaug.paper.")]
    assert not bad, bad


def import_graph(modules) -> dict[str, set[str]]:
    """Module-level imports between adaug modules: ``from pkg import sub`` is an edge to the
    submodule ``pkg.sub`` (not to ``pkg``); ``from pkg import name`` an edge to ``pkg``."""
    graph = defaultdict(set)
    for m, tree in modules.items():
        for target, names, _ in _imports(tree, top_level_only=True):
            subs = [f"{target}.{n}" for n in names if f"{target}.{n}" in modules]
            graph[m].update(subs)
            if len(subs) < len(names) or not names:
                graph[m].add(target)
    return graph


def find_cycles(graph) -> list[list[str]]:
    state, stack, cycles = {}, [], []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for t in sorted(graph.get(m, ())):
            if t == m:
                continue
            if state.get(t) == "open":
                cycles.append(stack[stack.index(t):] + [t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m)
    return cycles


def test_no_import_cycle_at_module_level():
    assert find_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}})  # the search finds a cycle
    cycles = find_cycles(import_graph(MODULES))
    assert not cycles, cycles


def test_no_private_name_is_imported_across_modules():
    bad = [(m, target, n) for m, tree in MODULES.items()
           for target, names, _ in _imports(tree, top_level_only=False)
           for n in names if n.startswith("_") and not n.startswith("__")]
    assert not bad, bad


def test_function_local_imports_say_why():
    """A local import is allowed for start-up time (the CLI's verbs), an optional dependency,
    or to keep a lazily loaded module light; the line (or the one before) says so."""
    bad = []
    for p in ROOT.rglob("*.py"):
        lines = p.read_text().splitlines()
        tree = ast.parse("\n".join(lines))
        for fn in ast.walk(tree):
            if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            for node in ast.walk(fn):
                if isinstance(node, ast.Import | ast.ImportFrom):
                    here = lines[node.lineno - 1]
                    before = lines[node.lineno - 2] if node.lineno > 1 else ""
                    if "#" not in here and "#" not in before and p.name != "cli.py":
                        bad.append(f"{p.relative_to(ROOT.parent)}:{node.lineno}: {here.strip()}")
    assert not bad, "\n".join(bad)


def test_the_main_names_are_importable_from_adaug_and_light():
    import subprocess
    import sys

    import adaug

    for name in adaug.__all__:
        assert getattr(adaug, name) is not None, name
    # import adaug alone loads neither CasADi nor cvxpy (the CLI's start-up)
    code = "import sys, adaug; print('casadi' in sys.modules, 'cvxpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False"]


def test_one_json_encoder():
    """adaug.io.to_jsonable: NaN and inf are null, complex numbers {re, im}, results by their
    to_json(); nothing else in the package defines a JSON default or converter."""
    import json
    import math

    import numpy as np

    from adaug.io import to_jsonable
    from adaug.verify import CheckResult

    out = to_jsonable({"a": np.array([1.0, math.nan]), "b": 1 + 2j, "c": (np.int64(3),),
                       "d": CheckResult("x", "holds", math.inf)})
    assert json.loads(json.dumps(out)) == {"a": [1.0, None], "b": {"re": 1.0, "im": 2.0},
                                           "c": [3], "d": {"name": "x", "status": "holds",
                                                           "margin": None, "numbers": {},
                                                           "method": "", "detail": ""}}
    others = []
    for m, tree in MODULES.items():
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in ("dump", "dumps")
                    and any(k.arg == "default" for k in node.keywords)):
                others.append(f"{m}: json.{node.func.attr}(..., default=...)")
            if (isinstance(node, ast.FunctionDef) and "json" in node.name and m != "adaug.io"
                    and node.name != "to_json"):  # a result's own method is fine
                others.append(f"{m}: def {node.name}")
    assert not others, others


def test_no_lazy_public_name_is_shadowed_by_a_submodule():
    """A lazily loaded public name that is also a submodule's name turns into the module once
    that submodule is imported (``adaug.paper.derive`` was both)."""
    import importlib
    import pkgutil

    for package in ("adaug", *GENERIC, "adaug.paper"):
        module = importlib.import_module(package)
        submodules = {m.name for m in pkgutil.iter_modules(module.__path__)}
        lazy = set(getattr(module, "_LAZY", {})) | set(getattr(module, "_EXPORTS", {}))
        assert not lazy & submodules, (package, lazy & submodules)
