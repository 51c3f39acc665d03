"""Pytest set-up shared by the tests and the doctests of ``adaug/``."""

import os
import subprocess
import sys
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

#: doctests of these packages compile C, design a paper case or run a closed loop
_SLOW_DOCTESTS = ("adaug.paper", "adaug.sim", "adaug.export")


def pytest_collection_modifyitems(items):
    for item in items:
        if type(item).__name__ == "DoctestItem" and item.name.startswith(_SLOW_DOCTESTS):
            item.add_marker(pytest.mark.slow)


class BuiltDocs:
    """The HTML site and the notebooks as myst-nb executed them (one build per test session)."""

    def __init__(self, root: Path):
        self.html = root / "html"
        self.executed = root / "jupyter_execute" / "notebooks"
        self.log = root / "sphinx.log"
        self.returncode: int | None = None

    def notebook(self, stem: str) -> Path:
        path = self.executed / f"{stem}.ipynb"
        if not path.exists():
            pytest.fail(f"the docs build did not execute {stem} (exit status "
                        f"{self.returncode}); its log ends:\n{self.log_tail()}")
        return path

    def log_tail(self, lines: int = 60) -> str:
        return "\n".join(self.log.read_text().splitlines()[-lines:])


@pytest.fixture(scope="session")
def built_docs(tmp_path_factory) -> BuiltDocs:
    """``sphinx-build -W --keep-going`` of ``docs/`` into a temporary folder, notebooks
    executed; the notebook tests read the executed copies, so each notebook runs once."""
    docs = Path(__file__).resolve().parent / "docs"
    out = BuiltDocs(tmp_path_factory.mktemp("docs"))
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
           "-d", str(out.html.parent / "doctrees"), str(docs), str(out.html)]
    env = {**os.environ, "ADAUG_DOCS_EXECUTE": "force", "MPLBACKEND": "Agg",
           "PYDEVD_DISABLE_FILE_VALIDATION": "1"}
    with out.log.open("w") as log:
        out.returncode = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env,
                                        check=False, timeout=1800).returncode
    return out


@pytest.fixture
def compiler_calls(monkeypatch):
    """The compiler command lines ``adaug.sim.compile`` runs during the test, in order."""
    import adaug.sim.compile as comp

    calls = []
    real = comp._run_compiler

    def counting(cmd):
        calls.append(cmd)
        return real(cmd)

    monkeypatch.setattr(comp, "_run_compiler", counting)
    return calls
