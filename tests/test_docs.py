"""The documentation: the paper-equation map points at real objects that cite their equation,
and the Sphinx site builds with ``-W`` (warnings are errors), with a page for every public name
and the notebooks executed."""

import importlib
import inspect
import re
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
SUBPACKAGES = ["modeling", "synthesis", "verify", "sim", "export", "paper", "errors"]


def _equation_rows() -> list[tuple[str, list[str]]]:
    rows = []
    for line in (DOCS / "equations.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or cells[0] in ("Paper", "---"):
            continue
        rows.append((cells[0], re.findall(r"`(adaug\.[\w.]+)`", cells[2])))
    return rows


def _resolve(dotted: str):
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(dotted)


def _cited(label: str) -> list[str]:
    """The ways a docstring may cite the paper item ``label`` ("(23)-(26)", "Assumption 2")."""
    out = [f"Assumption {n}" for n in re.findall(r"Assumption (\d)", label)]
    for a, b in re.findall(r"\((\d+)\)-\((\d+)\)", label):
        out += [f"({n})" for n in range(int(a), int(b) + 1)]
    out += re.findall(r"\(\d+\)", label)
    for a, b in re.findall(r"Figs\. (\d+)-(\d+)", label):
        out += [f"Fig. {n}" for n in range(int(a), int(b) + 1)]
    return out


ROWS = _equation_rows()


def test_the_equation_map_is_parsed():
    assert len(ROWS) >= 25 and all(names for _, names in ROWS)


@pytest.mark.parametrize("label,names", ROWS, ids=[r[0] for r in ROWS])
def test_each_mapped_object_exists_and_cites_its_equation(label, names):
    cites = _cited(label)
    if not cites:  # "every stated number": nothing to cite
        return
    for name in names:
        obj = _resolve(name)
        own = inspect.getdoc(obj) or ""
        module = sys.modules[getattr(obj, "__module__", None) or obj.__name__]
        text = own + "\n" + (module.__doc__ or "")
        if inspect.isclass(obj):
            text += "\n".join(inspect.getdoc(v) or "" for v in vars(obj).values()
                              if callable(v) or isinstance(v, property))
        assert any(c in text for c in cites), (
            f"{name} is listed for {label} but cites none of {cites}")


@pytest.mark.slow  # builds the site and executes the six notebooks
def test_sphinx_builds_warning_free_with_a_page_for_every_public_name(built_docs):
    assert built_docs.returncode == 0, f"sphinx-build -W failed:\n{built_docs.log_tail()}"
    html = built_docs.html
    for sub in SUBPACKAGES:
        module = importlib.import_module(f"adaug.{sub}")
        for name in module.__all__:
            page = html / "api" / "generated" / f"adaug.{sub}.{name}.html"
            assert page.exists(), f"no API page for adaug.{sub}.{name}"
    for page in ("public_api", "sign_conventions", "equations", "cli"):
        assert (html / f"{page}.html").exists()
    for nb in (DOCS.parent / "notebooks").glob("*.ipynb"):
        page = (html / "notebooks" / f"{nb.stem}.html").read_text()
        assert "<img" in page or "output" in page, f"{nb.stem}: no outputs rendered"
