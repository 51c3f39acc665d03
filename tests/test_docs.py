"""The documentation: the paper-equation map points at real objects that cite their equation,
and the Sphinx site builds with ``-W`` (warnings are errors), with a page for every public name
and the notebooks executed."""

import importlib
import inspect
import re
import runpy
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
SUBPACKAGES = ["modeling", "synthesis", "verify", "sim", "export", "paper", "errors"]
#: the pages a newcomer reads, besides the API reference and the notebooks
PAGES = ["index", "getting_started", "tutorial", "guide/index", "guide/model",
         "guide/controller", "guide/design", "guide/verify", "guide/simulate", "guide/export",
         "gallery/index", "cli", "changelog", "cite", "public_api", "sign_conventions",
         "equations", "learning"]
#: the help text of a built-in type, which a constant's page showed in place of its own doc
BUILTIN_HELP = ("Built-in immutable sequence", "int([x])", "Convert a string or number",
                "dict() -> new empty dictionary", "str(object=")


@pytest.fixture(scope="module")
def conf():
    """``docs/conf.py`` as a namespace (importing it builds nothing)."""
    return runpy.run_path(str(DOCS / "conf.py"))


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


def test_every_public_name_is_in_exactly_one_task_section_of_the_api_reference(conf):
    for sub in conf["SUBPACKAGES"]:
        names = importlib.import_module(f"adaug.{sub}").__all__
        grouped = [n for _, _, group in conf["API_GROUPS"][sub] for n in group]
        assert sorted(grouped) == sorted(names), (
            f"adaug.{sub}: API_GROUPS of docs/conf.py misses "
            f"{sorted(set(names) - set(grouped))}, lists {sorted(set(grouped) - set(names))} "
            f"not in __all__, or lists a name twice")


def test_every_public_constant_has_its_own_doc_comment(conf):
    for sub in conf["SUBPACKAGES"]:
        module = importlib.import_module(f"adaug.{sub}")
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isclass(obj) or callable(obj) or inspect.ismodule(obj):
                continue
            comment = conf["_attribute_comment"](f"adaug.{sub}", name, obj)
            assert comment and " ".join(comment).strip(), (
                f"adaug.{sub}.{name}: no '#:' comment where it is defined")


def test_streams_are_joined_in_the_order_printed(conf):
    """myst-nb's own merge moved every print of a cell above the figures shown between them."""
    def out(kind, text=None):
        if kind == "figure":
            return {"output_type": "display_data", "data": {"image/png": "..."}}
        return {"output_type": "stream", "name": kind, "text": text}

    outputs = [out("stdout", "Fig. 4: ok\n"), out("stdout", "ratio 35\n"), out("figure"),
               out("stdout", "[FAIL] Fig. 5\n"), out("stderr", "warning\n"),
               out("stdout", "done\r\rdone\n")]
    merged = conf["_ordered_streams"](outputs)
    assert [(o["output_type"], o.get("name"), o.get("text")) for o in merged] == [
        ("stream", "stdout", "Fig. 4: ok\nratio 35\n"), ("display_data", None, None),
        ("stream", "stdout", "[FAIL] Fig. 5\n"), ("stream", "stderr", "warning\n"),
        ("stream", "stdout", "done\n")]


@pytest.mark.slow  # builds the site and executes the six notebooks
def test_sphinx_builds_warning_free_with_a_page_for_every_public_name(built_docs):
    assert built_docs.returncode == 0, f"sphinx-build -W failed:\n{built_docs.log_tail()}"
    html = built_docs.html
    for sub in SUBPACKAGES:
        module = importlib.import_module(f"adaug.{sub}")
        for name in module.__all__:
            page = html / "api" / "generated" / f"adaug.{sub}.{name}.html"
            assert page.exists(), f"no API page for adaug.{sub}.{name}"
    for page in PAGES:
        assert (html / f"{page}.html").exists(), f"no page {page}"
    gallery = sorted((DOCS / "gallery").glob("*.md"))
    assert len(gallery) >= 6
    for example in gallery:
        if example.stem != "index":
            page = (html / "gallery" / f"{example.stem}.html").read_text()
            assert "cell_output" in page, f"gallery/{example.stem}: no output rendered"
    for nb in (DOCS.parent / "notebooks").glob("*.ipynb"):
        page = (html / "notebooks" / f"{nb.stem}.html").read_text()
        assert "<img" in page or "output" in page, f"{nb.stem}: no outputs rendered"
    assert "<img" in (html / "tutorial.html").read_text()


@pytest.mark.slow
def test_the_site_renders_math_with_no_network(built_docs):
    """MathJax is shipped in the site, no page loads a script from elsewhere, and SymPy's
    results are math, not images."""
    html = built_docs.html
    assert (html / "_static" / "mathjax" / "tex-mml-chtml.js").exists()
    assert (html / "_static" / "mathjax" / "output" / "chtml" / "fonts" / "woff-v2").is_dir()
    for page in html.rglob("*.html"):
        text = page.read_text()
        remote = re.findall(r"<(?:script|link)[^>]+(?:src|href)=[\"'](?:https?:)?//[^\"']+", text)
        assert not remote, f"{page.relative_to(html)} loads {remote[0]}"
    nb01 = (html / "notebooks" / "01_torsional_bottom.html").read_text()
    assert "text_latex" in nb01 and "\\displaystyle" in nb01, "SymPy output is not LaTeX"


@pytest.mark.slow
def test_constants_show_their_own_doc_and_the_build_writes_nothing_into_docs(built_docs):
    html = built_docs.html / "api" / "generated"
    for sub, name in [("sim", "DEFAULT_SUBSTEPS"), ("sim", "DIVERGENCE_FACTOR"), ("sim", "MODES"),
                      ("sim", "COMPARED_MODES"), ("paper", "LINEAR_PHYSICS"), ("paper", "CHOICES")]:
        text = (html / f"adaug.{sub}.{name}.html").read_text()
        assert not any(h in text for h in BUILTIN_HELP), f"adaug.{sub}.{name} shows a type's help"
    signature = re.search(r'<dt class="sig[^>]*id="adaug.sim.DEFAULT_SUBSTEPS">(.*?)</dt>',
                          (html / "adaug.sim.DEFAULT_SUBSTEPS.html").read_text(), re.S)
    assert re.sub(r"<[^>]+>|\s|¶", "", signature.group(1)) == "adaug.sim.DEFAULT_SUBSTEPS=4"
    for generated in ("cli.rst", "api", "jupyter_execute", "_build", "changelog.rst"):
        assert not (DOCS / generated).exists(), f"the docs build wrote docs/{generated}"
