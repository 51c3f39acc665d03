"""``adaug reproduce``: everything the toolkit can reproduce of the paper, into one report.

The modeling of the three cases (derivations, the paper's stated numbers against derived
ones, the choices made where the paper is silent), the ``adaug verify`` summary of each case,
the paper audit, and the simulation of the experiments on the truth models (figures, claims
measured against the paper's). What is not reproduced is listed as such, with the reason.
"""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

from adaug.io import to_jsonable, write_atomic
from adaug.paper import faults
from adaug.paper.audit import paper_check
from adaug.paper.cases import CASE_NAMES
from adaug.paper.derivation import derive, derive_text
from adaug.paper.parameters import CHOICES, DECISIONS, identify_torsional
from adaug.paper.scenarios import get_scenario, run_summary_metric, simulation_report
from adaug.paper.verify import verify_case
from adaug.sim.ablation import COMPARED_MODES

#: parts of the paper's results this version does not reproduce (empty: all are attempted;
#: what does not reproduce is reported claim by claim with the reason)
NOT_YET: tuple[str, ...] = ()

#: the fault tables of ``adaug reproduce`` (short horizons, adaug.paper.faults)
FAULT_RUNS = (("torsional-bottom", "tracking"), ("cart-pendulum", "regulation"))


def reproduce(out: Path, *, progress: bool = True, quick: bool = False) -> tuple[dict, str]:
    """Reproduce everything the toolkit can of the paper into one report: ``adaug reproduce``.

    Derives the three cases (:func:`~adaug.paper.derive`), audits the paper's stated numbers
    (:func:`~adaug.paper.paper_check`), verifies each case's design
    (:func:`~adaug.paper.verify_case`), simulates every experiment on the truth models with
    its claims (:func:`~adaug.paper.simulation_report`) and runs the fault tables of
    :data:`FAULT_RUNS`. This takes many minutes.

    Parameters
    ----------
    out : str or Path
        The report's directory. Written: ``report.md`` (Markdown, figures relative to
        ``out``), ``derivations.json``, ``paper-check.json``, ``simulation.json``,
        ``faults.json`` and the runs and figures under ``out/sim/<case>/``.
    progress : bool, default True
        Print what is being done to stderr.
    quick : bool, default False
        Skip the claims' ranges over the design neighbourhood
        (:mod:`adaug.paper.sensitivity`; about a minute).

    Returns
    -------
    summary : dict
        JSON-serialisable: ``"out"``, ``"report"``, ``"cases"``, ``"paper_check"``
        (``{"agree", "total"}``), ``"simulation"`` (claim counts), ``"verify"`` (case ->
        all required checks hold), ``"faults"`` (``{"passed", "total"}`` per table) and
        ``"not_yet_reproduced"``.
    text : str
        A few lines for the terminal: the files written and what reproduced.

    Raises
    ------
    AdaugError
        When ``out`` cannot be written.
    """
    out = Path(out)
    derivations = {}
    for i, name in enumerate(CASE_NAMES, 1):
        _say(progress, f"[{i}/{len(CASE_NAMES)}] deriving {name} ...")
        derivations[name] = derive(name)
    _say(progress, "auditing the paper's numbers ...")
    claims = paper_check()
    verified = {}
    for name in CASE_NAMES:
        _say(progress, f"verifying {name} ...")
        verified[name] = verify_case(name)
    ident = identify_torsional()
    sim_md, sim_summary = simulation_report(out, progress=progress, sensitivity=not quick)
    fault_md, fault_rows = _fault_section(progress)
    md = (["# adaug reproduce", ""] + _summary(sim_summary, verified)
          + _not_reproduced_section(sim_summary)
          + _decisions_section(ident) + _verify_section(verified) + _audit_section(claims)
          + [""] + sim_md + fault_md + _derivation_sections(derivations))
    write_atomic(out / "report.md", plain_markdown("\n".join(md) + "\n"))
    write_atomic(out / "derivations.json", json.dumps(derivations, indent=2))
    write_atomic(out / "paper-check.json", json.dumps([c.to_json() for c in claims], indent=2))
    write_atomic(out / "simulation.json", json.dumps(to_jsonable(sim_summary), indent=2))
    write_atomic(out / "faults.json", json.dumps(to_jsonable(fault_rows), indent=2))
    return _outcome(out, claims, sim_summary, verified, fault_rows)


def _say(progress: bool, text: str) -> None:
    if progress:
        print(text, file=sys.stderr, flush=True)


def plain_markdown(text: str) -> str:
    """``text`` with the Sphinx roles of docstrings it quotes (``:func:`~a.b```) written as
    plain Markdown code (```b```): the report is read outside Sphinx."""
    def code(m: re.Match) -> str:
        name = m.group(2)
        return f"`{name.rsplit('.', 1)[-1] if m.group(1) else name}`"

    text = re.sub(r":(?:func|class|meth|mod|data|attr|obj|exc):`(~?)([^`]+)`", code, text)
    # inline reST literals only: a Markdown code fence (three backticks) stays as it is
    return re.sub(r"(?<!`)``([^`\n]+)``(?!`)", r"`\1`", text)


def _failed(sim: dict) -> tuple[list[dict], list[dict]]:
    """The claims that fail at the design, and those that are fragile (pass at the design,
    fail somewhere in the neighbourhood)."""
    claims = sim["claims"]
    failed = [c for c in claims if not c["passed"]]
    fragile = [c for c in claims if c["passed"] and c.get("range", {}).get("failing")]
    return failed, fragile


def _not_reproduced_section(sim: dict) -> list[str]:
    """What does not reproduce: the claims that fail (with the reason), those that are
    fragile (with the points where they fail), and what this version leaves out."""
    failed, fragile = _failed(sim)
    md = ["## Not reproduced", ""]
    if not failed and not fragile:
        md += ["Every claim reproduces at the design" + (
            " and at every point of the design neighbourhood." if sim["sensitivity"]["measured"]
            else " (the neighbourhood was not measured: --quick)."), ""]
    for c in failed:
        md.append(f"- **fails**: {c['scenario']}: {c['claim']} (measured {_num(c['measured'])}, "
                  f"required {c['required']}): {c['reason'] or 'no reason recorded'}")
    for c in fragile:
        r = c["range"]
        md.append(f"- **fragile**: {c['scenario']}: {c['claim']} (at the design "
                  f"{_num(c['measured'])}, over the neighbourhood {_num(r['low'])} to "
                  f"{_num(r['high'])}, required {c['required']}): fails at "
                  + ", ".join(r["failing"]))
    if NOT_YET:
        md += ["", "This version of adaug does not contain: " + "; ".join(NOT_YET) + "."]
    return md + [""]


def _num(x) -> str:
    return "n/a" if x is None or not math.isfinite(x) else f"{x:.3g}"


def _decisions_section(ident) -> list[str]:
    """The parameter decisions, the torsional identification and the assumed values."""
    md = ["## Parameter decisions", ""]
    md += [f"- **{d['id']}**: stated {d['stated']}; used {d['used']}; why: {d['why']}"
           for d in DECISIONS]
    md += ["", "Torsional identification from eq. (28) (relative residuals):", "",
           "| coefficient | residual |", "|---|---|"]
    md += [f"| {k} | {v:+.3%} |" for k, v in ident.relative_residuals.items()]
    md += ["", f"J = {ident.J:.6g} kg m^2, B = {ident.B:.6g} N m s/rad, K = {ident.K:.6g} N m/rad,"
           f" K_vt = {ident.K_vt} N m/V", "", "Assumed values (the paper gives none):", ""]
    for plant, ch in CHOICES.items():
        md += [f"- {plant}.{k} = {c.value} {c.unit}: {c.reason}" for k, c in ch.items()]
    return md


def _verify_section(verified: dict) -> list[str]:
    """The table of every check of each case's design (``adaug verify``)."""
    md = ["", "## Assumption checks (adaug verify)", ""]
    for name, checks in verified.items():
        verdict = ("all required checks hold" if checks.all_required_hold
                   else "NOT all required checks hold")
        md += [f"### {name}: {verdict}",
               "", "| check | status | margin | method |", "|---|---|---|---|"]
        md += [f"| {c.name}{'' if req else ' (info)'} | {c.status} | {c.margin:.4g} | "
               f"{c.method.replace('|', '/')} |" for c, req in checks]
        md += [""]
    return md


def _audit_section(claims: list) -> list[str]:
    """The table of the paper audit (``adaug paper-check``)."""
    md = ["", "## Paper audit (adaug paper-check)", "",
          f"{sum(c.agrees for c in claims)} of {len(claims)} claims agree.", "",
          "| id | agrees | claim | evidence |", "|---|---|---|---|"]
    return md + [f"| {c.id} | {'yes' if c.agrees else '**no**'} | {c.claim} | "
                 f"{c.evidence.replace('|', '/')} |" for c in claims]


def _derivation_sections(derivations: dict) -> list[str]:
    """One section per case with the text of ``adaug derive CASE``."""
    md = []
    for name, d in derivations.items():
        md += ["", f"## {name}", "", "```", derive_text(d), "```"]
    return md


def _counts_line(sim: dict) -> str:
    """The one count of the claims, used by the report and the console."""
    claims = sim["claims"]
    paper = [c for c in claims if c.get("kind", "paper") == "paper"]
    abl = [c for c in claims if c.get("kind") == "ablation"]
    text = (f"{sum(c['passed'] for c in paper)} of {len(paper)} claims of the paper's "
            f"experiments and {sum(c['passed'] for c in abl)} of {len(abl)} NN ablations "
            "reproduce at the design")
    if sim["sensitivity"]["measured"]:
        hold = sum(c.get("range", {}).get("verdict") == "holds" for c in claims)
        text += f"; {hold} of the {len(claims)} hold over the whole design neighbourhood"
    return text


def _outcome(out: Path, claims: list, sim: dict, verified: dict, fault_rows: dict
             ) -> tuple[dict, str]:
    """The JSON summary and the terminal text of :func:`reproduce`."""
    agree = sum(c.agrees for c in claims)
    failed, fragile = _failed(sim)
    broken = {n: [c.name for c, req in checks if req and c.status == "violated"]
              for n, checks in verified.items()}
    summary = {"out": str(out), "report": str(out / "report.md"), "cases": list(CASE_NAMES),
               "paper_check": {"agree": agree, "total": len(claims)},
               "simulation": {k: v for k, v in sim.items() if k not in ("scenarios", "claims")},
               "claims": sim["claims"],
               "failed_claims": [f"{c['scenario']}: {c['claim']}" for c in failed],
               "fragile_claims": [f"{c['scenario']}: {c['claim']}" for c in fragile],
               "verify": {n: c.all_required_hold for n, c in verified.items()},
               "violated_checks": broken,
               "faults": {k: {"passed": sum(r.passed for r in v[1:]), "total": len(v) - 1}
                          for k, v in fault_rows.items()},
               "not_yet_reproduced": list(NOT_YET)}
    lines = [f"wrote {out / 'report.md'} and {out / 'derivations.json'}",
             _counts_line(sim) + f"; paper audit: {agree} of {len(claims)} stated numbers "
             "agree"]
    lines += [f"FAILED: {c['scenario']}: {c['claim']}: measured {_num(c['measured'])}, "
              f"required {c['required']}" for c in failed]
    lines += [f"fragile: {c['scenario']}: {c['claim']}: fails at "
              + ", ".join(c["range"]["failing"]) for c in fragile]
    for n, names in broken.items():
        if names:
            lines.append(f"assumption checks violated on the paper's data, {n}: "
                         + "; ".join(names))
    for k, v in fault_rows.items():
        failed_faults = [r.fault for r in v[1:] if not r.passed]
        lines.append(f"faults, {k}: {len(v) - 1 - len(failed_faults)} of {len(v) - 1} pass"
                     + (f" (failing: {', '.join(failed_faults)})" if failed_faults else ""))
    if NOT_YET:
        lines.append(f"not in this version: {'; '.join(NOT_YET)}")
    return summary, "\n".join(lines)


def _summary(sim: dict, verified: dict) -> list[str]:
    """The report's opening: every claim of the experiments (paper, at the design, range over
    the design neighbourhood, verdict), the runs of the five modes side by side, and the
    assumptions the paper's own data violate beside the experiments that work anyway."""
    claims = sim["claims"]
    paper = [c for c in claims if c.get("kind", "paper") == "paper"]
    abl = [c for c in claims if c.get("kind") == "ablation"]
    ranged = sim["sensitivity"]["measured"]
    md = ["## Summary", "", _counts_line(sim) + ".", ""]
    if ranged:
        md += ["Each claim is measured at the design and at "
               f"{len(sim['sensitivity']['points'])} points of a stated neighbourhood of it "
               "(one choice moved at a time: " + ", ".join(sim["sensitivity"]["points"])
               + "; CHOICES['sensitivity'], adaug.paper.sensitivity). A claim *holds* when it "
               "passes at every point, is *fragile* when it passes at the design only, "
               "*fails* when it fails at the design.", "",
               "| experiment | claim | paper | at the design | range | verdict |",
               "|---|---|---|---|---|---|"]
    else:
        md += ["| experiment | claim | paper | at the design | verdict |", "|---|---|---|---|---|"]
    for c in paper + abl:
        verdict = c["range"]["verdict"] if "range" in c else (
            "holds" if c["passed"] else "fails")
        cells = [c["scenario"], c["claim"], c["required"], _num(c["measured"])]
        if ranged:
            r = c.get("range")
            cells.append(f"{_num(r['low'])} to {_num(r['high'])}" if r else "-")
        cells.append(verdict if verdict == "holds" else f"**{verdict}**")
        md.append("| " + " | ".join(x.replace("|", "\\|") for x in cells) + " |")
    md += ["", "The five modes, each run on the truth model with encoders:", "",
           "| experiment | metric | linear | linear + integral | NN frozen | NN linearised | "
           "adaptive |", "|---|---|---|---|---|---|---|"]
    for s in sim["scenarios"]:
        scn = get_scenario(s["case"], s["scenario"])
        name, unit, scale = run_summary_metric(scn)
        cells = []
        for mode in COMPARED_MODES:
            m = s["metrics"].get(mode)
            if m is None:
                cells.append("= linear (u_dc = 0, M_0 = 0)" if mode == "nn-frozen" else "-")
                continue
            v = m.get(name)
            txt = "-" if v is None else f"{v * scale:.4g}"
            if m.get("diverged"):
                txt += f" (diverged at {m['divergence_time']:.2f} s)"
            cells.append(txt)
        md.append(f"| {s['case']} / {s['scenario']} | {name} [{unit}] | " + " | ".join(cells)
                  + " |")
    md += ["", "NN frozen: the adaptive design with its weights held at M_0 = 0, N_0 (u_dc "
           "kept); without u_dc it is the linear loop itself. NN linearised: the network "
           "replaced by its first-order model about those weights (a leaky integrator of "
           "E_hat^T P b, what the edge check analyses): where it matches the adaptive run, the "
           "network's nonlinearity adds nothing. Linear + integral: the linear controller "
           "with integral action C(s)(s + omega_i)/s in series (adaug.synthesis."
           "integral_baseline), no adaptation.", ""]
    broken = [(n, c) for n, checks in verified.items() for c, req in checks
              if req and c.status == "violated"]
    if broken:
        md += ["Assumptions the paper's own data violate, for experiments that work anyway:", ""]
        md += [f"- {n}: {c.name}: {c.detail}" for n, c in broken]
        md += [""]
    return md


def _fault_section(progress: bool) -> tuple[list[str], dict[str, list[dict]]]:
    """The fault tables of :data:`FAULT_RUNS` (Markdown lines, rows by ``case/scenario``)."""
    md = ["## Faults (adaug.paper.faults)", "",
          "Each fault at its default value (CHOICES['simulation']['fault_*']) injected into the "
          "adaptive loop on the truth model, against the fault-free run over the same short "
          "horizon. " + faults.__doc__.split("\n\n")[-1].replace("\n", " ").strip(), ""]
    rows = {}
    for case, scenario in FAULT_RUNS:
        if progress:
            print(f"faults: {case} / {scenario} ...", file=sys.stderr, flush=True)
        r = faults.fault_table(case, scenario)
        rows[f"{case}/{scenario}"] = r
        md += [f"Horizon: t = {faults.default_horizon(case, scenario):g} s.", ""]
        md += faults.fault_table_markdown(case, scenario, r)
    return md, rows
