"""``adaug reproduce``: everything the toolkit can reproduce of the paper, into one report.

The modeling of the three cases (derivations, the paper's stated numbers against derived
ones, the choices made where the paper is silent), the ``adaug verify`` summary of each case,
the paper audit, and the simulation of the experiments on the truth models (figures, claims
measured against the paper's). What is not reproduced is listed as such, with the reason.
"""

from __future__ import annotations

import json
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


def reproduce(out: Path, *, progress: bool = True) -> tuple[dict, str]:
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
    sim_md, sim_summary = simulation_report(out, progress=progress)
    fault_md, fault_rows = _fault_section(progress)
    md = (["# adaug reproduce", ""] + _summary(sim_summary, verified) + _not_yet_section()
          + _decisions_section(ident) + _verify_section(verified) + _audit_section(claims)
          + [""] + sim_md + fault_md + _derivation_sections(derivations))
    write_atomic(out / "report.md", "\n".join(md) + "\n")
    write_atomic(out / "derivations.json", json.dumps(derivations, indent=2))
    write_atomic(out / "paper-check.json", json.dumps([c.to_json() for c in claims], indent=2))
    write_atomic(out / "simulation.json", json.dumps(sim_summary, indent=2))
    write_atomic(out / "faults.json", json.dumps(to_jsonable(fault_rows), indent=2))
    return _outcome(out, claims, sim_summary, verified, fault_rows)


def _say(progress: bool, text: str) -> None:
    if progress:
        print(text, file=sys.stderr, flush=True)


def _not_yet_section() -> list[str]:
    """What this version does not reproduce (:data:`NOT_YET`)."""
    return ["## Not yet reproduced", "",
            ("This version of adaug does not yet contain: " + "; ".join(NOT_YET) + "."
             if NOT_YET else "Every experiment and claim of the paper is attempted; the claims "
             "that do not reproduce are marked below with the reason."), ""]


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


def _outcome(out: Path, claims: list, sim: dict, verified: dict, fault_rows: dict
             ) -> tuple[dict, str]:
    """The JSON summary and the terminal text of :func:`reproduce`."""
    agree = sum(c.agrees for c in claims)
    summary = {"out": str(out), "report": str(out / "report.md"), "cases": list(CASE_NAMES),
               "paper_check": {"agree": agree, "total": len(claims)},
               "simulation": {k: v for k, v in sim.items() if k != "scenarios"},
               "verify": {n: c.all_required_hold for n, c in verified.items()},
               "faults": {k: {"passed": sum(r.passed for r in v[1:]), "total": len(v) - 1}
                          for k, v in fault_rows.items()},
               "not_yet_reproduced": list(NOT_YET)}
    text = (f"wrote {out / 'report.md'} and {out / 'derivations.json'}\n"
            f"reproduced: modeling of {', '.join(CASE_NAMES)}; paper audit "
            f"({agree} of {len(claims)} claims agree); simulation of "
            f"the experiments ({sim['paper_passed']} of {sim['paper_total']} "
            f"claims reproduce; the NN beats its frozen self in {sim['ablation_passed']} "
            f"of {sim['ablation_total']} ablations); assumption checks: " + ", ".join(
                f"{n} {'hold' if c.all_required_hold else 'do NOT all hold'}"
                for n, c in verified.items()) + "\n"
            + (f"not in this version: {'; '.join(NOT_YET)}" if NOT_YET else ""))
    return summary, text
def _summary(sim: dict, verified: dict) -> list[str]:
    """The report's opening: every claim of the experiments (paper, measured, passed), the
    runs linear / NN frozen / adaptive side by side, and the assumptions the paper's own data
    violate beside the experiments that work anyway."""
    claims = [(s, c) for s in sim["scenarios"] for c in s["claims"]]
    paper = [c for _, c in claims if c.get("kind", "paper") == "paper"]
    abl = [c for _, c in claims if c.get("kind") == "ablation"]
    md = ["## Summary", "",
          f"{sum(c['passed'] for c in paper)} of {len(paper)} claims of the paper's experiments "
          "reproduce on the truth models; in "
          f"{sum(c['passed'] for c in abl)} of {len(abl)} torsional experiments the adaptive "
          "run beats the same design with the NN frozen at its initial weights by the required "
          "margin (the ablation: what adaptation adds; the NN-linearised column of the table "
          "below shows how much of that is the network's nonlinearity).", "",
          "| experiment | claim | paper | measured | passed |", "|---|---|---|---|---|"]
    for s, c in claims:
        meas = "n/a" if c["measured"] is None else f"{c['measured']:.4g}"
        cells = [f"{s['case']} / {s['scenario']}", c["claim"], c["required"], meas,
                 "yes" if c["passed"] else "**no**"]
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
