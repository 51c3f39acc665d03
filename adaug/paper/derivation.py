"""What ``adaug derive CASE`` prints: the derivation of a case, as JSON-ready data and text."""

from __future__ import annotations

import sympy as sp

from adaug.modeling.report import (
    eigenvalue_pairs,
    eigenvalues_text,
    factors_text,
    model_summary,
    normal_form_summary,
    plant_summary,
    sections_text,
    uncertainties_summary,
)
from adaug.modeling.transfer import factor
from adaug.paper.cases import get_case


def derive(name: str) -> dict:
    """The derivation of a built-in case, as JSON-ready data (``adaug derive CASE --json``).

    Parameters
    ----------
    name : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`).

    Returns
    -------
    dict
        ``"case"``, ``"title"``, ``"section"``; ``"plant"`` (states, input, outputs,
        parameters, dynamics of the truth model); ``"relative_degree"`` (``r``, ``dh/du``);
        ``"normal_form"`` (1) and ``"zero_dynamics"`` (equations, eigenvalues as ``[re, im]``,
        minimum phase); ``"model"`` (the plant model (3): ``a``, ``b``, ``F0``, ...);
        ``"uncertainties"`` (``Delta_1``, ``Delta_2`` of (5), (6)); ``"transfer_functions"``
        (derived and stated, factored); ``"notes"``. Expressions are strings.
        :func:`derive_text` renders it.

    Raises
    ------
    UnknownNameError
        An unknown case.
    """
    c = get_case(name)
    nf = c.truth_nf
    lnf = c.linear_truth_nf
    m = c.model
    shared = normal_form_summary(nf)
    return {
        "case": c.name,
        "title": c.title,
        "section": c.section,
        "plant": plant_summary(c.truth),
        "relative_degree": shared["relative_degree"],
        "normal_form": shared["normal_form"],
        "zero_dynamics": {
            "equations": shared["zero_dynamics"]["equations"],
            "eigenvalues_linear_physics": eigenvalue_pairs(lnf.zero_dynamics_eigenvalues()),
            "eigenvalues_truth": eigenvalue_pairs(nf.zero_dynamics_eigenvalues()),
            "minimum_phase": lnf.is_minimum_phase(),
            "note": "linear physics: the truth with " + ", ".join(
                f"{k} = 0" for k in c.linear_overrides) + " (the paper's setting); truth: "
                "with friction linearised at rest (tanh slope)",
        },
        "model": {"description": c.model_plant.description} | model_summary(m),
        "uncertainties": uncertainties_summary(c.uncertainties),
        "transfer_functions": {
            "physics": factor(c.physics_tf()).as_dict(),
            "paper": None if c.paper_tf is None else factor(c.paper_tf).as_dict(),
            "model": factor(c.model_tf()).as_dict(),
            "paper_model": None if c.paper_model_tf is None else factor(
                c.paper_model_tf).as_dict(),
        },
        "notes": list(c.notes),
    }


def _fmt_factors(f: dict | None) -> str:
    return "(the paper states none)" if f is None else factors_text(f)


def derive_text(d: dict) -> str:
    """Human-readable rendering of :func:`derive`."""
    z = d["zero_dynamics"]
    L = [f"{d['case']}: {d['title']}", f"  ({d['section']})", ""]
    L += sections_text(d, [
        f"  eigenvalues (linear physics): {eigenvalues_text(z['eigenvalues_linear_physics'])}",
        f"  eigenvalues (truth, friction linearised): {eigenvalues_text(z['eigenvalues_truth'])}",
        f"  minimum phase: {z['minimum_phase']}"])
    t = d["transfer_functions"]
    L += ["", "transfer functions u -> y:",
          "  physics (derived): " + _fmt_factors(t["physics"]),
          "  paper (stated):    " + _fmt_factors(t["paper"]),
          "  model (derived):   " + _fmt_factors(t["model"]),
          "  model (stated):    " + _fmt_factors(t["paper_model"])]
    L += [f"note: {x}" for x in d["notes"]]
    return "\n".join(L)


def latex(expr) -> str:
    """LaTeX of an expression (for the notebooks)."""
    return sp.latex(expr)
