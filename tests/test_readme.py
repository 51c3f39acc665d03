"""The README's quickstart runs as written, and its two fresh-machine commands are the contract."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_readme_opens_with_the_two_commands():
    block = re.search(r"```bash\n(.*?)```", README, re.S).group(1).strip().splitlines()
    assert block == ['pip install -e . && adaug reproduce',
                     'pip install -e ".[test]" && python -m pytest -q']
    ci = (ROOT / ".ci" / "run").read_text()
    assert block[1] in ci


@pytest.mark.slow  # designs, verifies and runs a campaign
def test_quickstart_runs_as_written(tmp_path):
    code = re.search(r"## Quickstart.*?```python\n(.*?)```", README, re.S).group(1)
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.strip().splitlines()
    # every design check holds (the sampled adaptive loop among them), and Assumption 1 is
    # the one required check the verifier cannot prove (f2 is nonlinear in z2)
    assert lines[0] == "(\"assumption 1 (unmodelled dynamics z2' = f2(0, z2, 0))\",)"
    y, yl = map(float, re.findall(r"(-?\d+\.\d+) rad", lines[1]))
    assert abs(yl - 0.5) < 1e-3 and abs(y - yl) < 0.02
    # the campaign: the adaptive loop keeps RMS(y - y_l) below 25 mrad for every load inertia
    # from half to twice the nominal one (about 18-20 mrad, transient included)
    assert float(lines[2]) == 1.0


def test_quickstart_uses_only_public_names():
    import ast
    import importlib

    code = re.search(r"## Quickstart.*?```python\n(.*?)```", README, re.S).group(1)
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.ImportFrom) and node.module.startswith("adaug"):
            public = importlib.import_module(node.module).__all__
            private = [a.name for a in node.names if a.name not in public]
            assert not private, f"the quickstart imports {private} from {node.module}"


def test_readme_commands_write_under_results_only():
    """Every ``adaug`` command of the README's command blocks writes under ``results/``, which
    git ignores: after the README's commands a clone's ``git status`` shows nothing new."""
    import shlex

    from adaug.cli import build_parser

    lines = [ln.split("#")[0].strip() for block in re.findall(r"```bash\n(.*?)```", README, re.S)
             for ln in block.splitlines()]
    commands = [shlex.split(part.strip()) for ln in lines for part in ln.split("&&")
                if part.strip().startswith("adaug ")]
    assert len(commands) >= 8  # reproduce and the seven of the plant file
    for argv in commands:
        args = build_parser().parse_args(argv[1:])
        for name in ("out", "output"):
            path = getattr(args, name, None)
            if path is not None:
                assert Path(path).parts[0] == "results", f"{' '.join(argv)} writes {path}"
    if (ROOT / ".git").exists():
        ignored = subprocess.run(["git", "check-ignore", "-q", "results/x"], cwd=ROOT).returncode
        assert ignored == 0, ".gitignore must ignore results/"
