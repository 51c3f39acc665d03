"""Sphinx configuration of the adaug documentation.

Build it with ``sphinx-build -W -b html docs docs/_build/html`` (the README says how). The API
pages are written here, from each subpackage's ``__all__``, so that every public name has a page
and none is listed by hand. The notebooks are executed at build time by myst-nb (the copies in
the repository stay output-free), so the figures and numbers a reader sees are today's.
"""

from __future__ import annotations

import importlib
import inspect
import os
from pathlib import Path

import adaug

project = "adaug"
author = "the adaug developers"
release = version = adaug.__version__
copyright = "2026, the adaug developers"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_nb",
]

HERE = Path(__file__).resolve().parent
exclude_patterns = ["_build", "jupyter_execute", "**.ipynb_checkpoints", "api/generated/*.md"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
html_theme = "furo"
html_title = f"adaug {release}"
nitpicky = False

autosummary_generate = True
autodoc_typehints = "none"  # numpydoc sections carry the types, with shapes and units
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
# the docstring standard, enforced by the -W build (tests/test_docstrings.py checks the same codes)
numpydoc_validation_checks = {"GL08", "SS01", "PR01", "PR02", "RT01"}
numpydoc_validation_exclude = {r"\.__init__$", r"\.__call__$", r"^builtins\.", r"\.NamedTuple\."}

myst_enable_extensions = ["dollarmath", "amsmath"]
# notebooks run at build time; an error in one fails the build
nb_execution_mode = os.environ.get("ADAUG_DOCS_EXECUTE", "force")
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True

#: the subpackages whose ``__all__`` makes the API reference, in reading order
SUBPACKAGES = ["modeling", "synthesis", "verify", "sim", "export", "paper", "plant_file",
               "errors"]


def _kind(obj) -> str:
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if callable(obj):
        return "function"
    return "data"


_TITLES = {"class": "Classes", "exception": "Exceptions", "function": "Functions",
           "data": "Constants"}


def _write_api_pages() -> None:
    api = HERE / "api"
    api.mkdir(exist_ok=True)
    for sub in SUBPACKAGES:
        name = f"adaug.{sub}"
        module = importlib.import_module(name)
        lines = [name, "=" * len(name), "", f".. automodule:: {name}", "   :no-members:", "",
                 f".. currentmodule:: {name}", ""]
        groups: dict[str, list[str]] = {}
        for public in module.__all__:
            groups.setdefault(_kind(getattr(module, public)), []).append(public)
        for kind in ("class", "function", "exception", "data"):
            if kind not in groups:
                continue
            title = _TITLES[kind]
            lines += [title, "-" * len(title), "", ".. autosummary::", "   :toctree: generated",
                      "   :template: object.rst" if kind != "data" else "   :template: data.rst",
                      "", *[f"   {n}" for n in groups[kind]], ""]
        _write_if_changed(api / f"{sub}.rst", "\n".join(lines))


def _summary(obj) -> str:
    doc = inspect.getdoc(obj) or ""
    return " ".join(doc.split("\n\n", 1)[0].split())


def _write_main_names() -> None:
    """The table of the names importable from :mod:`adaug`, linked to their pages."""
    rows = [".. list-table::", "   :header-rows: 1", "   :widths: 30 15 55", "",
            "   * - name", "     - defined in", "     - summary"]
    for name in adaug.__all__:
        if name == "__version__":
            continue
        sub = adaug._EXPORTS[name]
        obj = getattr(adaug, name)
        role = "class" if inspect.isclass(obj) else "func"
        rows += [f"   * - :{role}:`{name} <adaug.{sub}.{name}>`", f"     - :mod:`adaug.{sub}`",
                 f"     - {_summary(obj)}"]
    _write_if_changed(HERE / "api" / "main_names.rst", "\n".join(rows) + "\n")


def _write_cli_page() -> None:
    """The command line's help, verb by verb, as ``adaug VERB --help`` prints it."""
    import argparse

    from adaug.cli import build_parser

    os.environ["COLUMNS"] = "100"  # argparse wraps to the terminal otherwise
    parser = build_parser()
    lines = ["Command line", "============", "",
             "``adaug`` is installed with the package; every verb prints this help with "
             "``--help``. Every CASE may also be your own plant, ``path/to/file.py:NAME`` "
             "(:class:`adaug.plant_file.PlantSetup`).", "",
             "Exit status: 0 done; 1 done, but a required check (``verify``), a claim or the "
             "design's own run (``run``) failed; 2 bad input or an environment problem (an "
             "unwritable path, a full disk, an unsafe compile cache, too little memory), "
             "reported in one line naming the problem and the fix; 3 an internal error (one "
             "line; ``--debug`` shows the traceback, to report); 130 interrupted.", "",
             ".. code-block:: text", ""]
    lines += ["   " + ln for ln in parser.format_help().splitlines()] + [""]
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for verb, verb_parser in sub.choices.items():
        title = f"adaug {verb}"
        lines += [title, "-" * len(title), "", ".. code-block:: text", ""]
        lines += ["   " + ln for ln in verb_parser.format_help().splitlines()] + [""]
    _write_if_changed(HERE / "cli.rst", "\n".join(lines))


def _write_if_changed(path: Path, text: str) -> None:
    # an unchanged file keeps its time stamp, so that Sphinx does not re-read the page
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


_write_api_pages()
_write_main_names()
_write_cli_page()
templates_path = ["_templates"]
