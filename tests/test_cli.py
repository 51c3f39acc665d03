"""The adaug command: verbs, --json, errors as one line with exit status 2."""

import json
import re
import subprocess
import sys

import pytest

from adaug.cli import main
from adaug.paper import CASE_NAMES


def run(*args):
    return subprocess.run([sys.executable, "-m", "adaug.cli", *args], capture_output=True,
                          text=True)


def test_cases_json(capsys):
    assert main(["cases", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in data["cases"]] == list(CASE_NAMES)


@pytest.mark.slow  # derives a paper case
@pytest.mark.parametrize("case", CASE_NAMES)
def test_derive_json(case, capsys):
    assert main(["derive", case, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("relative_degree", "normal_form", "zero_dynamics", "uncertainties",
                "transfer_functions", "model"):
        assert key in d
    expected_r = {"torsional-bottom": 2, "torsional-middle": 4, "cart-pendulum": 2}[case]
    assert d["relative_degree"]["r"] == expected_r
    assert d["zero_dynamics"]["minimum_phase"] is (case != "cart-pendulum")


@pytest.mark.slow  # derives every paper case
def test_derive_text(capsys):
    assert main(["derive", "torsional-bottom"]) == 0
    out = capsys.readouterr().out
    assert "relative degree r = 2" in out and "Delta1" in out


def test_unknown_case_is_usage_error():
    res = run("derive", "nope")
    assert res.returncode == 2
    assert "invalid choice: 'nope'" in res.stderr
    assert "Traceback" not in res.stderr


@pytest.mark.slow  # ten CLI start-ups
def test_every_verb_has_help():
    for verb in ("cases", "derive", "design", "verify", "paper-check", "run", "montecarlo",
                 "export-fmu", "codegen", "reproduce"):
        res = run(verb, "--help")
        assert res.returncode == 0 and "usage" in res.stdout


def test_run_modes_are_the_simulators():
    from adaug.cli import RUN_MODES
    from adaug.sim.augmented import MODES

    assert RUN_MODES == MODES


@pytest.mark.slow  # the whole adaug reproduce
def test_reproduce_writes_report(tmp_path, capsys):
    status = main(["reproduce", "--out", str(tmp_path / "r"), "--json"])
    summary = json.loads(capsys.readouterr().out)
    # exit 1 exactly when a claim fails at the design (docs/public_api.md)
    assert status == int(bool(summary["failed_claims"]))
    report = (tmp_path / "r" / "report.md").read_text()
    # the summary opens the report, then what does not reproduce, before the parameter tables
    sections = ("## Summary", "## Not reproduced", "## Parameter decisions",
                "## Assumption checks (adaug verify)", "## Paper audit (adaug paper-check)",
                "## Simulation of the experiments")
    at = [report.index(s) for s in sections]
    assert at == sorted(at)
    summ = report[at[0]:at[1]]
    assert "| experiment | claim | paper | at the design | range | verdict |" in summ
    # every claim has its range over the design neighbourhood and a verdict on its worst end
    claims = summary["claims"]
    assert claims and all(c["range"]["verdict"] in ("holds", "fragile", "fails")
                          and c["range"]["points"] == 11 for c in claims)
    for c in claims:
        r = c["range"]
        assert r["low"] <= c["measured"] <= r["high"]
        assert (r["verdict"] == "fails") == (not c["passed"])
    not_rep = report[at[1]:at[2]]
    for c in claims:
        if c["range"]["verdict"] != "holds":
            assert c["claim"] in not_rep
    # one count everywhere: the summary's line is the claims table's
    n_pass = sum(c["passed"] for c in claims)
    assert f"{n_pass} of {len(claims)} claims (the paper's and the NN ablations)" in report
    # Markdown for a reader outside Sphinx: no roles, no reST literals
    assert not re.search(r":(?:func|class|meth|mod|data|attr):`", report)
    assert not re.search(r"(?<!`)``(?!`)", report)  # a code fence's three are Markdown
    assert ("| experiment | metric | linear | linear + integral | NN frozen | NN linearised | "
            "adaptive |") in summ
    assert "condition (17)" in summ  # named beside the experiments that work anyway
    # every figure shows y_l and y_c over the whole horizon; the archives are compressed
    import zipfile

    for npz in (tmp_path / "r" / "sim").rglob("*.npz"):
        with zipfile.ZipFile(npz) as z:
            assert all(i.compress_type == zipfile.ZIP_DEFLATED for i in z.infolist())
    assert "cart-typos" in report
    assert set(json.loads((tmp_path / "r" / "derivations.json").read_text())) == set(CASE_NAMES)
    sim = json.loads((tmp_path / "r" / "simulation.json").read_text())
    assert summary["simulation"] == {k: v for k, v in sim.items()
                                     if k not in ("scenarios", "claims")}
    # the claims of Figs. 4-13 and the ordering of Figs. 5 and 8
    assert summary["simulation"]["paper_total"] == 14
    assert summary["simulation"]["ablation_total"] == 4  # one per torsional experiment
    assert summary["paper_check"]["total"] == 22
    assert summary["not_yet_reproduced"] == []


@pytest.mark.slow  # adaug reproduce up to its first write
def test_unwritable_output_dir_is_one_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = run("reproduce", "--out", str(blocker / "sub"))
    # refused before any work, in one line (issue 27 R10)
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1
    assert "cannot write to the output directory" in res.stderr
    assert "choose a writable directory" in res.stderr and "Traceback" not in res.stderr


@pytest.mark.slow  # adaug processes that design paper cases
def test_unknown_variant_names_the_known_ones():
    res = run("design", "torsional-bottom", "--variant", "fast")
    assert res.returncode == 2 and "the default (no --variant) and 'no-u_dc'" in res.stderr
    res = run("design", "cart-pendulum", "--variant", "fast")
    assert "the default (no --variant) and 'high-bandwidth'" in res.stderr


@pytest.mark.parametrize("argv, absent", [
    (["--help"], ("sympy", "casadi", "cvxpy", "matplotlib")),
    (["cases"], ("casadi", "cvxpy")),
])
def test_light_verbs_do_not_load_the_heavy_libraries(argv, absent):
    """What the module docstring of adaug.cli promises, in a fresh interpreter."""
    code = (f"import sys\nfrom adaug.cli import main\ntry:\n    main({argv!r})\n"
            f"except SystemExit:\n    pass\n"
            f"print(sorted(m for m in {absent!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"
