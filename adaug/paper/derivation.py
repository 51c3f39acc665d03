"""What ``adaug derive CASE`` prints: the derivation of a case, as JSON-ready data and text."""

from __future__ import annotations

import numpy as np
import sympy as sp

from adaug.modeling.transfer import factor
from adaug.paper.cases import get_case


def _cplx(w) -> list[list[float]]:
    return [[float(np.real(v)), float(np.imag(v))] for v in np.atleast_1d(w)]


def _s(e) -> str:
    return str(e)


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
    U = c.uncertainties
    m = c.model
    zd = nf.zero_dynamics
    return {
        "case": c.name,
        "title": c.title,
        "section": c.section,
        "plant": {
            "description": c.truth.description,
            "states": [f"{s} [{u}]" for s, u in zip(c.truth.states, c.truth.state_units,
                                                   strict=True)],
            "input": f"{c.truth.input} [{c.truth.input_unit}]",
            "measured_outputs": list(c.truth.output_names),
            "regulated_output": c.truth.regulated,
            "parameters": c.truth.parameters.table(),
            "dynamics": [_s(e) for e in c.truth.dynamics],
        },
        "relative_degree": {
            "r": nf.r,
            "input_coefficient": _s(nf.rd.input_coefficient),
            "input_coefficient_value_at_origin": float(
                c.truth.subs_values(nf.rd.input_coefficient).xreplace(
                    {s: 0 for s in c.truth.states}).evalf()),
            "global": nf.rd.is_global,
        },
        "normal_form": {
            "xi": {str(s): _s(e) for s, e in zip(nf.xi_symbols, nf.xi_map, strict=True)},
            "z": {str(s): _s(e) for s, e in zip(nf.z_symbols, nf.z_map, strict=True)},
            "inverse": {str(s): _s(e) for s, e in zip(c.truth.states, nf.inverse, strict=True)},
            "internal_dynamics": {f"d{s}/dt": _s(e) for s, e in zip(nf.z_symbols, nf.internal,
                                                                   strict=True)},
            "h": _s(nf.h),
            "jacobian_det": _s(nf.jacobian_det),
        },
        "zero_dynamics": {
            "equations": {f"d{s}/dt": _s(e) for s, e in zip(nf.z_symbols, zd, strict=True)},
            "eigenvalues_linear_physics": _cplx(lnf.zero_dynamics_eigenvalues()),
            "eigenvalues_truth": _cplx(nf.zero_dynamics_eigenvalues()),
            "minimum_phase": lnf.is_minimum_phase(),
            "note": "linear physics: the truth with " + ", ".join(
                f"{k} = 0" for k in c.linear_overrides) + " (the paper's setting); truth: "
                "with friction linearised at rest (tanh slope)",
        },
        "model": {
            "description": c.model_plant.description,
            "r": m.r, "m": m.m, "a": m.a.tolist(), "b": m.b, "A_m": m.A_m.tolist(),
            "b_m": m.b_m.tolist(), "F0": m.F0.tolist(), "G0": m.G0.tolist(),
            "h0": m.h0.tolist(),
            "zero_dynamics_eigenvalues": _cplx(m.zero_dynamics_eigenvalues()),
        },
        "uncertainties": {
            "b": _s(U.b),
            "delta1": _s(U.delta1),
            "delta2": [_s(e) for e in U.delta2],
            "dh_du": _s(U.dh_du),
            "modelled_internal": [str(s) for s in U.z1],
            "unmodelled_internal": [str(s) for s in U.z2],
        },
        "transfer_functions": {
            "physics": factor(c.physics_tf()).as_dict(),
            "paper": None if c.paper_tf is None else factor(c.paper_tf).as_dict(),
            "model": factor(c.model_tf()).as_dict(),
            "paper_model": None if c.paper_model_tf is None else factor(
                c.paper_model_tf).as_dict(),
        },
        "notes": list(c.notes),
    }


def _short(s: str, n: int = 240) -> str:
    return s if len(s) <= n else s[:n] + f" ... ({len(s)} characters; --json prints all)"


def _fmt_factors(f: dict | None) -> str:
    if f is None:
        return "(the paper states none)"
    parts = [f"gain {f['gain']:.5g}", f"s^{f['integrators']}" if f["integrators"] else ""]
    parts += [f"zero pair zeta={p['zeta']:.4g} w={p['omega']:.4g}" for p in f["zero_pairs"]]
    parts += [f"zero at {-c:.4g}" for c in f["zero_reals"]]
    parts += [f"pole pair zeta={p['zeta']:.4g} w={p['omega']:.4g}" for p in f["pole_pairs"]]
    parts += [f"pole at {-c:.4g}" for c in f["pole_reals"]]
    return ", ".join(p for p in parts if p)


def _fmt_eigs(w: list[list[float]]) -> str:
    return ", ".join(f"{re:.4g}{im:+.4g}i" for re, im in w) or "(none)"


def derive_text(d: dict) -> str:
    """Human-readable rendering of :func:`derive`."""
    L = [f"{d['case']}: {d['title']}", f"  ({d['section']})", ""]
    p = d["plant"]
    L += ["plant: " + p["description"], "  states: " + ", ".join(p["states"]),
          f"  input: {p['input']}; measured: {', '.join(p['measured_outputs'])}; regulated: "
          f"{p['regulated_output']}", "  parameters:"]
    L += [f"    {r['name']:8s} = {r['value']:<12.6g} {r['unit']:10s} {r['source']}"
          for r in p["parameters"]]
    rd = d["relative_degree"]
    L += ["", f"relative degree r = {rd['r']}  (dh/du = {_short(rd['input_coefficient'])}; "
          f"{rd['input_coefficient_value_at_origin']:.6g} at rest; "
          + ("constant: global)" if rd["global"] else "state dependent)")]
    n = d["normal_form"]
    L += ["", "normal form (eq. (1)):"]
    L += [f"  {k} = {_short(v)}" for k, v in n["xi"].items()]
    L += [f"  {k} = {_short(v)}" for k, v in n["z"].items()]
    L += [f"  {k} = {_short(v)}" for k, v in n["internal_dynamics"].items()]
    L += [f"  dxi{rd['r']}/dt = h = {_short(n['h'])}"]
    z = d["zero_dynamics"]
    L += ["", "zero dynamics:"] + [f"  {k} = {_short(v)}" for k, v in z["equations"].items()]
    L += [f"  eigenvalues (linear physics): {_fmt_eigs(z['eigenvalues_linear_physics'])}",
          f"  eigenvalues (truth, friction linearised): {_fmt_eigs(z['eigenvalues_truth'])}",
          f"  minimum phase: {z['minimum_phase']}"]
    m = d["model"]
    L += ["", f"plant model (eq. (3)): {m['description']}",
          f"  r = {m['r']}, m = {m['m']}, a = {np.round(m['a'], 6).tolist()}, b = {m['b']:.6g}",
          f"  F0 = {np.round(m['F0'], 6).tolist()}, G0 = {np.round(m['G0'], 6).tolist()}, "
          f"h0 = {np.round(m['h0'], 6).tolist()}"]
    u = d["uncertainties"]
    L += ["", "uncertainties (eqs. (5), (6)):", f"  b = {u['b']}",
          f"  dh/du = {_short(u['dh_du'])}", f"  Delta1 = {_short(u['delta1'])}"]
    L += [f"  Delta2[{i}] = {_short(e)}" for i, e in enumerate(u["delta2"])] or []
    if not u["delta2"]:
        L += ["  Delta2 = (empty: the model has no internal dynamics)"]
    L += [f"  unmodelled internal states z2: {', '.join(u['unmodelled_internal']) or '(none)'}"]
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
