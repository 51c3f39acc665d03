"""``adaug reproduce``: everything the toolkit can reproduce of the paper, into one report.

At this stage that is the modeling of the three cases (derivations, the paper's stated
numbers against derived ones, the choices made where the paper is silent). Simulation,
verification and export sections are added as those subpackages land; until then the report
says plainly that they are missing rather than showing anything in their place.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from adaug.io import write_atomic
from adaug.modeling.cases import CASE_NAMES, CHOICES, DECISIONS, identify_torsional
from adaug.modeling.cases.report import derive, derive_text
from adaug.verify.paper_check import paper_check

NOT_YET = ("simulation of the experiments (Figs. 4-13)", "verification of Assumptions 1-3",
           "FMU and C-code export")


def reproduce(out: Path, *, progress: bool = True) -> tuple[dict, str]:
    out = Path(out)
    derivations = {}
    for i, name in enumerate(CASE_NAMES, 1):
        if progress:
            print(f"[{i}/{len(CASE_NAMES)}] deriving {name} ...", file=sys.stderr, flush=True)
        derivations[name] = derive(name)
    if progress:
        print("auditing the paper's numbers ...", file=sys.stderr, flush=True)
    claims = paper_check()
    ident = identify_torsional()
    md = ["# adaug reproduce", "",
          "## Not yet reproduced", "",
          "This version of adaug does not yet contain: " + "; ".join(NOT_YET) + ".", "",
          "## Parameter decisions", ""]
    for d in DECISIONS:
        md += [f"- **{d['id']}**: stated {d['stated']}; used {d['used']}; why: {d['why']}"]
    md += ["", "Torsional identification from eq. (28) (relative residuals):", "",
           "| coefficient | residual |", "|---|---|"]
    md += [f"| {k} | {v:+.3%} |" for k, v in ident.relative_residuals.items()]
    md += ["", f"J = {ident.J:.6g} kg m^2, B = {ident.B:.6g} N m s/rad, K = {ident.K:.6g} N m/rad,"
           f" K_vt = {ident.K_vt} N m/V", "", "Assumed values (the paper gives none):", ""]
    for plant, ch in CHOICES.items():
        md += [f"- {plant}.{k} = {c.value} {c.unit}: {c.reason}" for k, c in ch.items()]
    md += ["", "## Paper audit (adaug paper-check)", "",
           f"{sum(c.agrees for c in claims)} of {len(claims)} claims agree.", "",
           "| id | agrees | claim | evidence |", "|---|---|---|---|"]
    md += [f"| {c.id} | {'yes' if c.agrees else '**no**'} | {c.claim} | "
           f"{c.evidence.replace('|', '/')} |" for c in claims]
    for name, d in derivations.items():
        md += ["", f"## {name}", "", "```", derive_text(d), "```"]
    write_atomic(out / "report.md", "\n".join(md) + "\n")
    write_atomic(out / "derivations.json", json.dumps(derivations, indent=2))
    write_atomic(out / "paper-check.json", json.dumps([c.as_dict() for c in claims], indent=2))
    summary = {"out": str(out), "report": str(out / "report.md"), "cases": list(CASE_NAMES),
               "paper_check": {"agree": sum(c.agrees for c in claims), "total": len(claims)},
               "not_yet_reproduced": list(NOT_YET)}
    text = (f"wrote {out / 'report.md'} and {out / 'derivations.json'}\n"
            f"reproduced: modeling of {', '.join(CASE_NAMES)}; paper audit "
            f"({sum(c.agrees for c in claims)} of {len(claims)} claims agree)\n"
            f"not yet reproduced (not implemented in this version): {'; '.join(NOT_YET)}")
    return summary, text
