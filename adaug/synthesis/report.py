"""A design as a JSON-able dict (:func:`design_dict`) and as text (:func:`design_text`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from adaug.synthesis.adaptive_loop import adaptation_edge
from adaug.synthesis.design import AugmentedDesign
from adaug.synthesis.poles import as_pairs, fmt_eigs


def design_dict(d: AugmentedDesign) -> dict:
    """A JSON-serialisable summary of a design (lists of ``[re, im]`` for eigenvalues).

    Parameters
    ----------
    d : AugmentedDesign
        The design.

    Returns
    -------
    dict
        The model, controller, reference model, observer, weight, Lyapunov solution (with
        the SciPy/cvxpy cross-check), NN, ``u_dc`` and sample time; for a usable design also
        ``"sampled_adaptive_loop"``, the spectral radius and stability edges of
        :func:`adaptation_edge` on the model.
    """
    ctl, ref, obs, ly = d.controller, d.reference, d.observer, d.lyapunov
    out: dict[str, Any] = {
        "name": d.name,
        "model": {"r": d.model.r, "m": d.model.m, "A": d.model.A.tolist(),
                  "B": d.model.B[:, 0].tolist()},
        "C_meas": d.C_meas.tolist(),
        "controller": {"description": ctl.description, "A_c": ctl.A_c.tolist(),
                       "b_c": ctl.b_c.tolist(), "c_c": ctl.c_c.tolist(),
                       "d_c": ctl.d_c.tolist(), "b_r": ctl.b_r.tolist(), "d_r": ctl.d_r,
                       "eigenvalues": as_pairs(ctl.eigenvalues())},
        "Abar_hurwitz": ref.hurwitz,
        "Abar_eigenvalues": as_pairs(ref.eigenvalues),
        "Abar_unstable_eigenvalues": as_pairs(ref.eigenvalues[ref.eigenvalues.real >= 0]),
        "reference_dc_gain": ref.dc_gain() if ref.hurwitz else None,
        "observer_kind": obs.kind,
        "observer_method": obs.method,
        "observer_requested": None if obs.requested is None else as_pairs(obs.requested),
        "observer_gain_discrete": obs.K.tolist(),
        "observer_eigenvalues_z": as_pairs(obs.eigenvalues),
        "observer_equivalent_eigenvalues": as_pairs(obs.equivalent_eigenvalues),
        "Q_coordinates": d.Q_coordinates,
        "Q_shape": d.Q_shape.tolist(),
        "q_scale": d.q_scale,
        "q_scale_source": d.q_scale_source,
        "lyapunov_equation": "(16) for Abar" if d.compensator is None else "(26) for L",
        "Q": d.Q.tolist(),
        "P_eigenvalues": None if ly is None else ly.P_eigenvalues.tolist(),
        "lyapunov_residual": None if ly is None else ly.residual,
        "lyapunov_residual_cvxpy": None if ly is None else ly.residual_cvxpy,
        "lyapunov_cvxpy_status": None if ly is None else ly.cvxpy_status,
        "P_relative_difference_scipy_cvxpy": None if ly is None else ly.relative_difference,
        "P_eigenvalue_difference_scipy_cvxpy": None if ly is None else ly.eigenvalue_difference,
        "nn": d.nn.as_dict(),
        "u_dc": None if d.compensator is None else {
            "weights": d.compensator.weights.as_dict(),
            "n_dc": d.compensator.n_dc,
            "L_eigenvalues": as_pairs(d.compensator.L_eigenvalues),
        },
        "T": d.T,
        "notes": list(d.notes),
    }
    if d.usable:
        out["sampled_adaptive_loop"] = {"model": adaptive_loop_summary(d)}
    return out


def adaptive_loop_summary(d: AugmentedDesign, plant=None, name: str | None = None) -> dict:
    """Spectral radius and stability edges of the sampled adaptive loop (NN linearised)."""
    eq = adaptation_edge(d, plant=plant, plant_name=name)
    eg = adaptation_edge(d, parameter="gamma_M", plant=plant, plant_name=name)
    return {"spectral_radius": eq.rho, "stable": eq.stable, "q_scale": eq.value,
            "q_scale_edge": _finite(eq.edge), "gamma_M": eg.value,
            "gamma_M_edge": _finite(eg.edge), "detail": eq.detail}


def _finite(x: float) -> float | None:
    return x if np.isfinite(x) else None


def design_text(d: dict) -> str:
    """Readable text of a :func:`design_dict` dict.

    Parameters
    ----------
    d : dict
        As :func:`design_dict` returns it (optionally with a ``"numbers"`` entry of
        ``{name: {"value", "unit", "source"}}``, which is listed too).

    Returns
    -------
    str
        Several lines, one fact per line.
    """

    def eig(pairs) -> str:
        return fmt_eigs([complex(a, b) for a, b in pairs]) if pairs else "-"

    c = d["controller"]
    lines = [
        f"design: {d['name']}",
        f"  model: r = {d['model']['r']}, m = {d['model']['m']}; measured outputs: "
        f"{len(d['C_meas'])}",
        f"  controller (7): {c['description']}; n_c = {len(c['A_c'])}",
        f"  Abar eigenvalues: {eig(d['Abar_eigenvalues'])}"
        + ("" if d["Abar_hurwitz"] else "   <-- NOT Hurwitz, unstable: "
           + eig(d["Abar_unstable_eigenvalues"])),
    ]
    if d.get("reference_dc_gain") is not None:
        lines.append(f"  reference model DC gain y_l/y_c: {d['reference_dc_gain']:.6g}")
    lines.append(f"  Q = q_scale I in the {d['Q_coordinates']} coordinates, q_scale = "
                 f"{d['q_scale']:.4g} ({d['q_scale_source']})")
    if d["P_eigenvalues"] is not None:
        lines += [
            f"  P of {d['lyapunov_equation']}: eigenvalues "
            f"{', '.join(f'{v:.4g}' for v in d['P_eigenvalues'])}",
            f"    residual scipy {d['lyapunov_residual']:.2e}, cvxpy "
            f"{d['lyapunov_residual_cvxpy']:.2e} ({d['lyapunov_cvxpy_status']}), "
            f"|P - P_cvxpy|/|P| = {d['P_relative_difference_scipy_cvxpy']:.2e}",
        ]
    else:
        lines.append("  P (16): none (Abar not Hurwitz)")
    lines.append(f"  observer: {d['observer_kind']} ({d['observer_method']}), designed in "
                 f"discrete time: eigenvalues z = {eig(d['observer_eigenvalues_z'])} "
                 f"(log(z)/T = {eig(d['observer_equivalent_eigenvalues'])})")
    for where, e in d.get("sampled_adaptive_loop", {}).items():
        edge = "inf" if e["q_scale_edge"] is None else f"{e['q_scale_edge']:.4g}"
        lines.append(f"  sampled adaptive loop (NN linearised) on the {where}: spectral radius "
                     f"{e['spectral_radius']:.8f}, largest stable q_scale {edge}")
    nn = d["nn"]
    lines.append(f"  NN: {nn['n_hidden']} neurons, eta of length {nn['n_eta']} "
                 f"(bias {nn['bias']}, {nn['n_u']} u and {nn['n_y']} samples of outputs "
                 f"{nn['outputs']}, d = {nn['delay']} s), Gamma_M = {nn['gamma_M']}, "
                 f"Gamma_N = {nn['gamma_N']}, k = {nn['k']}")
    if d["u_dc"] is None:
        lines.append("  u_dc: 0")
    else:
        lines.append(f"  u_dc: LQG of order {d['u_dc']['n_dc']}, L (26) eigenvalues "
                     f"{eig(d['u_dc']['L_eigenvalues'])}")
    lines.append(f"  sample time T = {d['T']} s")
    for note in d.get("notes", []):
        lines.append(f"  note: {note}")
    if "Q_shape" in d and len(d["Q_shape"]) and not np.allclose(d["Q_shape"],
                                                                np.eye(len(d["Q_shape"]))):
        lines.append("  Q_shape: (matrix, see --json)")
    if "numbers" in d:
        lines.append("  design numbers:")
        for k, v in d["numbers"].items():
            val = v["value"]
            txt = val if not isinstance(val, list) or len(str(val)) < 60 else "(matrix)"
            lines.append(f"    {k} = {txt} [{v['unit']}]  -- {v['source']}")
    return "\n".join(lines)
