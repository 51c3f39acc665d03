"""The docstring standard of the public API, the one the ``-W`` Sphinx build enforces.

Every name in a subpackage's ``__all__`` (and every public method and property of a public
class) has a numpydoc docstring with a summary, every parameter documented, no parameter that is
not there, and a Returns section where it returns something: the validation codes of
``docs/conf.py``. The main names of the workflow (those importable from :mod:`adaug`) carry a
runnable ``Examples`` section, which ``pytest --doctest-modules`` runs.
"""

import ast
import importlib
import inspect
import re
from pathlib import Path

import pytest
from numpydoc.docscrape import FunctionDoc
from numpydoc.validate import validate

import adaug

CONF = Path(__file__).resolve().parents[1] / "docs" / "conf.py"
SUBPACKAGES = ["modeling", "synthesis", "verify", "sim", "export", "paper", "plant_file",
               "errors"]


def _conf_value(name: str):
    for node in ast.parse(CONF.read_text()).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == name
                                                 for t in node.targets):
            return ast.literal_eval(node.value)
    raise LookupError(f"{name} is not assigned in {CONF}")


CHECKS = _conf_value("numpydoc_validation_checks")
EXCLUDE = [re.compile(p) for p in _conf_value("numpydoc_validation_exclude")]


def _documented(sub: str) -> list[str]:
    """Dotted names Sphinx documents for ``adaug.<sub>`` (objects and class members)."""
    module = importlib.import_module(f"adaug.{sub}")
    out = []
    for name in module.__all__:
        obj = getattr(module, name)
        if not (inspect.isclass(obj) or inspect.isfunction(obj)):
            continue
        out.append(f"{obj.__module__}.{obj.__qualname__}")
        if inspect.isclass(obj):
            for member, value in vars(obj).items():
                if member.startswith("_"):
                    continue
                if (inspect.isfunction(value) or isinstance(value, (property, classmethod,
                                                                    staticmethod))
                        or type(value).__name__ == "cached_property"):
                    out.append(f"{obj.__module__}.{obj.__qualname__}.{member}")
    return [n for n in dict.fromkeys(out) if not any(p.search(n) for p in EXCLUDE)]


@pytest.mark.parametrize("sub", SUBPACKAGES)
def test_public_docstrings_follow_numpydoc(sub):
    problems = []
    for name in _documented(sub):
        for code, message in validate(name)["errors"]:
            if code in CHECKS:
                problems.append(f"{name}: {code} {message}")
    assert not problems, f"{len(problems)} docstring problems:\n" + "\n".join(problems)


MAIN_NAMES = [n for n in adaug.__all__ if n != "__version__"]


@pytest.mark.parametrize("name", MAIN_NAMES)
def test_main_names_have_runnable_examples(name):
    obj = getattr(adaug, name)
    doc = FunctionDoc(obj) if not inspect.isclass(obj) else None
    text = inspect.getdoc(obj) or ""
    examples = "\n".join(doc["Examples"]) if doc is not None else text.partition("Examples\n")[2]
    assert ">>>" in examples, f"adaug.{name} has no runnable Examples section"
