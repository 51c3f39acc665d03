"""The derivation of any plant as JSON-ready data (:func:`derivation_dict`) and as text.

What ``adaug derive path/to/plant.py:NAME`` prints: the plant, its relative degree, normal
form (1), zero dynamics, linearisation at the origin and, against a plant model (3), the
uncertainties ``Delta_1``, ``Delta_2`` of (5), (6).
"""

from __future__ import annotations

import numpy as np

from adaug.errors import AdaugError, ModelError
from adaug.modeling.linear import linearize
from adaug.modeling.normal_form import normal_form
from adaug.modeling.transfer import factor
from adaug.modeling.uncertainty import uncertainties


def eigenvalue_pairs(w) -> list[list[float]]:
    """Eigenvalues as ``[[re, im], ...]`` in their order (for JSON)."""
    return [[float(np.real(v)), float(np.imag(v))] for v in np.atleast_1d(w)]


def eigenvalues_text(w: list[list[float]] | None) -> str:
    """``[[re, im], ...]`` as ``-1+2i, -1-2i`` text; ``(none)`` empty, ``(not defined)`` None."""
    if w is None:
        return "(not defined)"
    return ", ".join(f"{re:.4g}{im:+.4g}i" for re, im in w) or "(none)"


def _short(s: str, n: int = 240) -> str:
    return s if len(s) <= n else s[:n] + f" ... ({len(s)} characters; --json prints all)"


def plant_summary(plant) -> dict:
    """States, input, outputs, parameters and dynamics of a plant, as strings."""
    return {
        "name": plant.name,
        "description": plant.description,
        "states": [f"{s} [{u}]" for s, u in zip(plant.states, plant.state_units, strict=True)],
        "input": f"{plant.input} [{plant.input_unit}]",
        "measured_outputs": list(plant.output_names),
        "regulated_output": plant.regulated,
        "parameters": plant.parameters.table(),
        "dynamics": [str(e) for e in plant.dynamics],
    }


def normal_form_summary(nf) -> dict:
    """Relative degree, the normal form (1) and its zero dynamics, as strings and numbers."""
    plant = nf.plant
    at_rest = {s: 0 for s in plant.states}
    try:
        dhdu0 = float(plant.subs_values(nf.rd.input_coefficient).xreplace(at_rest).evalf())
    except (TypeError, ValueError):  # not a number at rest (a free symbol left)
        dhdu0 = float("nan")
    try:
        w = eigenvalue_pairs(nf.zero_dynamics_eigenvalues())
        mp = bool(all(re < 0 for re, _ in w))
    except (TypeError, ValueError, AdaugError):  # not differentiable at the origin
        w, mp = None, None
    return {
        "relative_degree": {"r": nf.r, "input_coefficient": str(nf.rd.input_coefficient),
                            "input_coefficient_value_at_origin": dhdu0,
                            "global": nf.rd.is_global},
        "normal_form": {
            "xi": {str(s): str(e) for s, e in zip(nf.xi_symbols, nf.xi_map, strict=True)},
            "z": {str(s): str(e) for s, e in zip(nf.z_symbols, nf.z_map, strict=True)},
            "inverse": {str(s): str(e) for s, e in zip(plant.states, nf.inverse, strict=True)},
            "internal_dynamics": {f"d{s}/dt": str(e) for s, e in zip(nf.z_symbols, nf.internal,
                                                                    strict=True)},
            "h": str(nf.h),
            "jacobian_det": str(nf.jacobian_det),
        },
        "zero_dynamics": {
            "equations": {f"d{s}/dt": str(e) for s, e in zip(nf.z_symbols, nf.zero_dynamics,
                                                             strict=True)},
            "eigenvalues": w,
            "minimum_phase": mp,
        },
    }


def model_summary(model) -> dict:
    """The plant model (3): ``r``, ``m``, ``a``, ``b``, ``A_m``, ``b_m``, ``F0``, ``G0``, ``h0``."""
    return {"r": model.r, "m": model.m, "a": model.a.tolist(), "b": model.b,
            "A_m": model.A_m.tolist(), "b_m": model.b_m.tolist(), "F0": model.F0.tolist(),
            "G0": model.G0.tolist(), "h0": model.h0.tolist(),
            "zero_dynamics_eigenvalues": eigenvalue_pairs(model.zero_dynamics_eigenvalues())}


def uncertainties_summary(U) -> dict:
    """``b``, ``dh/du``, ``Delta_1``, ``Delta_2`` and the unmodelled internal states."""
    return {"b": str(U.b), "delta1": str(U.delta1), "delta2": [str(e) for e in U.delta2],
            "dh_du": str(U.dh_du), "modelled_internal": [str(s) for s in U.z1],
            "unmodelled_internal": [str(s) for s in U.z2], "pairing": U.pairing}


def derivation_dict(plant, model=None) -> dict:
    """The derivation of ``plant`` (and its uncertainties against ``model``), JSON-ready.

    Parameters
    ----------
    plant : SymbolicPlant
        The plant (its nonlinear equations).
    model : LinearNormalForm, optional
        The plant model (3) of a design; with it the uncertainties of (5), (6) are derived.

    Returns
    -------
    dict
        ``"plant"`` (:func:`plant_summary`), ``"relative_degree"``, ``"normal_form"``,
        ``"zero_dynamics"`` (eigenvalues as ``[re, im]`` at the origin, ``None`` where the
        zero dynamics cannot be linearised there), ``"transfer_function"`` (of the
        linearisation at the origin, factored; ``None`` without an equilibrium there); with
        ``model`` also ``"model"`` and ``"uncertainties"`` (None, with
        ``"uncertainties_note"`` saying why and what to do, when the model's internal states
        cannot be paired with the plant's: :func:`~adaug.modeling.uncertainties`).
        Expressions are strings.
        :func:`derivation_text` renders it.

    Raises
    ------
    RelativeDegreeError
        The output has no well-defined relative degree.
    ModelError
        ``model``'s relative degree differs from the plant's.

    Examples
    --------
    >>> import sympy as sp
    >>> from adaug.modeling import Parameter, ParameterSet, from_mechanical
    >>> from adaug.modeling.report import derivation_dict
    >>> x, v, a, F, m = sp.symbols("x v a F m")
    >>> cart = from_mechanical("cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - F],
    ...                        input=F, input_unit="N", q_units=("m",), outputs=[("x", x)],
    ...                        regulated="x",
    ...                        parameters=ParameterSet.of([Parameter(m, 2.0, "kg", "assumed")]))
    >>> d = derivation_dict(cart)
    >>> d["relative_degree"]["r"], d["relative_degree"]["input_coefficient_value_at_origin"]
    (2, 0.5)
    >>> d["transfer_function"]["gain"], d["transfer_function"]["integrators"]
    (0.5, 2)
    """
    nf = normal_form(plant)
    out = {"plant": plant_summary(plant)} | normal_form_summary(nf)
    try:
        out["transfer_function"] = factor(linearize(plant).transfer_function()).as_dict()
    except AdaugError as exc:  # no equilibrium at the origin
        out["transfer_function"] = None
        out["transfer_function_note"] = str(exc)
    if model is not None:
        out["model"] = model_summary(model)
        try:
            out["uncertainties"] = uncertainties_summary(uncertainties(nf, model))
        except ModelError as exc:  # the model's internal states cannot be paired: say why
            out["uncertainties"] = None
            out["uncertainties_note"] = str(exc)
    return out


def factors_text(f: dict | None) -> str:
    """One line of a factored transfer function (:meth:`Factors.as_dict`)."""
    if f is None:
        return "(none)"
    parts = [f"gain {f['gain']:.5g}", f"s^{f['integrators']}" if f["integrators"] else ""]
    parts += [f"zero pair zeta={p['zeta']:.4g} w={p['omega']:.4g}" for p in f["zero_pairs"]]
    parts += [f"zero at {-c:.4g}" for c in f["zero_reals"]]
    parts += [f"pole pair zeta={p['zeta']:.4g} w={p['omega']:.4g}" for p in f["pole_pairs"]]
    parts += [f"pole at {-c:.4g}" for c in f["pole_reals"]]
    return ", ".join(p for p in parts if p)


def sections_text(d: dict, zero_dynamics_lines: list[str] | None = None) -> list[str]:
    """Lines for the sections :func:`derivation_dict` and the paper's derivation share.

    Parameters
    ----------
    d : dict
        With ``"plant"``, ``"relative_degree"``, ``"normal_form"``, ``"zero_dynamics"`` and
        optionally ``"model"``, ``"uncertainties"``.
    zero_dynamics_lines : list of str, optional
        What to say of the zero dynamics' eigenvalues instead of ``d["zero_dynamics"]``'s.

    Returns
    -------
    list of str
        The lines, sections separated by empty lines.
    """
    p = d["plant"]
    L = ["plant: " + (p.get("description") or p.get("name", "")),
         "  states: " + ", ".join(p["states"]),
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
    if zero_dynamics_lines is not None:
        L += zero_dynamics_lines
    elif "eigenvalues" in z:
        L += [f"  eigenvalues at the origin: {eigenvalues_text(z['eigenvalues'])}",
              f"  minimum phase: {z['minimum_phase']}"]
    m = d.get("model")
    if m is not None:
        L += ["", "plant model (eq. (3))" + (f": {m['description']}" if "description" in m
                                             else ""),
              f"  r = {m['r']}, m = {m['m']}, a = {np.round(m['a'], 6).tolist()}, "
              f"b = {m['b']:.6g}",
              f"  F0 = {np.round(m['F0'], 6).tolist()}, G0 = {np.round(m['G0'], 6).tolist()}, "
              f"h0 = {np.round(m['h0'], 6).tolist()}"]
    u = d.get("uncertainties")
    if u is not None:
        L += ["", "uncertainties (eqs. (5), (6)):", f"  b = {u['b']}",
              f"  dh/du = {_short(u['dh_du'])}", f"  Delta1 = {_short(u['delta1'])}"]
        L += [f"  Delta2[{i}] = {_short(e)}" for i, e in enumerate(u["delta2"])]
        if not u["delta2"]:
            L += ["  Delta2 = (empty: the model has no internal dynamics)"]
        L += ["  unmodelled internal states z2: "
              + (", ".join(u["unmodelled_internal"]) or "(none)")]
        if u.get("pairing"):
            L += [f"  pairing of the model's internal states: {u['pairing']}"]
    elif d.get("uncertainties_note"):
        L += ["", "uncertainties (eqs. (5), (6)): not derived", f"  ({d['uncertainties_note']})"]
    return L


def derivation_text(d: dict) -> str:
    """Readable text of :func:`derivation_dict`.

    Parameters
    ----------
    d : dict
        As :func:`derivation_dict` returns it.

    Returns
    -------
    str
        The plant, relative degree, normal form, zero dynamics, transfer function of the
        linearisation and, when present, the model and the uncertainties.
    """
    L = [f"{d['plant']['name']}", ""] + sections_text(d)
    L += ["", "transfer function u -> y of the linearisation at the origin: "
          + factors_text(d["transfer_function"])]
    if d.get("transfer_function_note"):
        L.append(f"  ({d['transfer_function_note']})")
    return "\n".join(L)
