"""``adaug paper-check``: every number the paper states about its plants, derived again.

Each claim is re-derived from the equations and parameters it names (SymPy, NumPy,
python-control), independently of the design code. A claim *agrees* when every stated number
is reproduced within the precision to which the paper prints it or 2 %, whichever is looser,
and every stated expression is identical after simplification. Disagreements say what the
numbers imply instead. No verdict is typed in: all come from computation.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from decimal import Decimal

import control
import numpy as np
import scipy.signal as ss
import sympy as sp

from adaug.modeling import (
    LinearSystem,
    factor,
    from_factors,
    linear_coefficients,
    linearize,
    low_frequency_gain,
)
from adaug.modeling.friction import stribeck, tooth_ripple
from adaug.modeling.symbolic import is_identically_zero
from adaug.paper import STATED, get_case, identify_torsional
from adaug.paper.parameters import STATED_DESIGN, STATED_MATRICES, STATED_SPECTRA

REL_TOL = 0.02


@dataclass(frozen=True)
class AuditClaim:
    """One audited claim: what the paper states, what follows, and whether they agree.

    Parameters
    ----------
    id : str
        The claim's identifier, ``"P01"`` to ``"P22"``.
    claim : str
        What the paper states, with its equation.
    stated : object
        The stated numbers or expressions (a dict of named values, a list of ``[re, im]``
        eigenvalues, a string); JSON-serialisable.
    derived : object
        The same quantities derived again, in the same form.
    agrees : bool
        Whether every stated number is reproduced within :func:`close` (printed precision
        or 2 %) and every stated expression is identical after simplification.
    evidence : str
        How it was derived and, when it does not agree, what the numbers imply instead.
    """

    id: str
    claim: str
    stated: object
    derived: object
    agrees: bool
    evidence: str

    def to_json(self) -> dict:
        """The claim as a dict of its six fields (``adaug paper-check --json``).

        Returns
        -------
        dict
            ``{"id", "claim", "stated", "derived", "agrees", "evidence"}``.
        """
        return asdict(self)


def half_unit(value: float) -> float:
    """Half a unit in the last printed digit of ``value`` (0.0059 -> 5e-5, 16 -> 0.5)."""
    d = Decimal(repr(float(value))).normalize()
    return 0.5 * 10.0 ** d.as_tuple().exponent


def close(stated: float, derived: float) -> bool:
    """The agreement rule: printed precision or 2 %, whichever is looser."""
    tol = max(REL_TOL * abs(stated), half_unit(stated))
    return bool(abs(derived - stated) <= tol)


def _match_spectra(stated, derived) -> tuple[bool, list[list[float]]]:
    """Match each stated eigenvalue to the nearest derived one; compare Re and Im separately."""
    derived = list(np.asarray(derived, dtype=complex))
    used, pairs, ok = set(), [], len(stated) == len(derived)
    for s in stated:
        cand = [(abs(d - s), i) for i, d in enumerate(derived) if i not in used]
        if not cand:
            return False, pairs
        _, i = min(cand)
        used.add(i)
        d = derived[i]
        ok &= close(s.real, d.real) if s.real != 0 else abs(d.real) <= 0.02 * abs(s)
        ok &= close(s.imag, d.imag) if s.imag != 0 else abs(d.imag) <= 0.02 * abs(s)
        pairs.append([d.real, d.imag])
    return bool(ok), pairs


def _cx(w) -> list[list[float]]:
    return [[float(np.real(v)), float(np.imag(v))] for v in np.atleast_1d(w)]


def _flat(f) -> dict[str, float]:
    d = {"K_a": f.gain}
    if f.pole_reals:
        d["c"] = f.pole_reals[0]
    for i, (z, w) in enumerate(f.zero_pairs, 1):
        d[f"zeta_z{i}"], d[f"omega_z{i}"] = z, w
    for i, (z, w) in enumerate(f.pole_pairs, 1):
        d[f"zeta_p{i}"], d[f"omega_p{i}"] = z, w
    return d


def _compare(stated: dict[str, float], derived: dict[str, float]) -> tuple[bool, list[str]]:
    bad = [f"{k}: stated {v:g}, derived {derived.get(k, float('nan')):.4g}"
           for k, v in stated.items() if k not in derived or not close(v, derived[k])]
    return not bad, bad


def _stated_values(group: str) -> dict[str, float]:
    return {k: v.value for k, v in STATED[group].items()}


def _stated_tf(group: str) -> control.TransferFunction:
    s = _stated_values(group)
    nz = sum(1 for k in s if k.startswith("omega_z"))
    npp = sum(1 for k in s if k.startswith("omega_p"))
    return from_factors(s["K_a"], integrators=1, pole_reals=[s["c"]],
                        zero_pairs=[(s[f"zeta_z{i}"], s[f"omega_z{i}"]) for i in range(1, nz + 1)],
                        pole_pairs=[(s[f"zeta_p{i}"], s[f"omega_p{i}"])
                                    for i in range(1, npp + 1)])


def _torsional_tf(config: str, output: str, **values) -> control.TransferFunction:
    case = get_case("torsional-bottom" if config == "bottom" else "torsional-middle")
    plant = case.linear_truth.with_values(source="paper-check", **values)
    return linearize(plant).transfer_function(0, output)


def _stated_physics(config: str) -> dict[str, float]:
    s = _stated_values("torsional")
    if config == "bottom":
        J = {f"J{i}": s["J"] for i in (1, 2, 3)}
    else:
        J = {k: v.value for k, v in STATED["middle_inertias"].items()}
    return {**J, "B": s["B"], "K": s["K"], "K_vt": s["K_vt"]}


# ----------------------------------------------------------------------------- claims
def p01() -> AuditClaim:
    stated = _stated_values("tf28")
    derived = _flat(factor(_torsional_tf("bottom", "theta3", **_stated_physics("bottom"))))
    ok, bad = _compare(stated, derived)
    ident = identify_torsional()
    fit = _flat(factor(_torsional_tf("bottom", "theta3", J1=ident.J, J2=ident.J, J3=ident.J,
                                     B=ident.B, K=ident.K)))
    ok2, _ = _compare(stated, fit)
    ev = ("with the stated J_i = 0.103, B = 0.0018, K = 2.2625, K_vt = 0.42: " + "; ".join(bad)
          + f". The values J = {ident.J:.5g}, B = {ident.B:.4g}, K = {ident.K:.4g} (K_vt = 0.42)"
          f" reproduce every coefficient of (28) ({'all' if ok2 else 'not all'} within the rule;"
          f" worst {max(abs(v) for v in ident.relative_residuals.values()):.1%}): the printed "
          "J is ten times too large and K about 15 % too small")
    return AuditClaim(
        "P01", "The coefficients of (28) follow from (27) with the stated J_i = 0.103, "
        "B, K, K_vt and f_ci = 0", stated, derived, ok, ev)


def p02() -> AuditClaim:
    stated = STATED_SPECTRA["zeros29"][0]
    zeros = control.zeros(_stated_tf("tf28")) if hasattr(control, "zeros") else None
    zeros = np.roots(_stated_tf("tf28").num[0][0]) if zeros is None else zeros
    ok, _ = _match_spectra(stated, zeros)
    poles = [p for p in np.roots(_stated_tf("tf28").den[0][0]) if abs(p.imag) > 1]
    okp, _ = _match_spectra([s.real / 10 + 1j * s.imag if abs(s.real) > 0.5 else s
                             for s in stated], poles)
    ev = (f"zeros of the stated (28): {np.round(zeros, 4).tolist()}; the stated values are "
          f"instead the flexible poles of (28), {np.round(poles, 4).tolist()}, once -0.893 is "
          f"read as -0.0893 (a misplaced decimal point; match: {okp})")
    return AuditClaim(
        "P02", "The eigenvalues of the bottom-disk zero dynamics (29), -0.089 +- 15.97i "
        "and -0.893 +- 27.66i, are the zeros of (28)", _cx(stated), _cx(zeros), ok, ev)


def p03() -> AuditClaim:
    s28 = _stated_tf("tf28")
    c = STATED["tf28"]["c"].value
    K = c * low_frequency_gain(s28)
    stated = _stated_values("tf30")
    derived = {"K": K, "c": c}
    ok, bad = _compare(stated, derived)
    ev = (f"matching the low-frequency asymptote K/(c s) of (28) with c = {c} (the real pole of "
          f"(28)) gives K = c lim s G(s) = {K:.4g}" + ("" if ok else "; " + "; ".join(bad)))
    return AuditClaim("P03", "K = 13.49 and c = 0.18 in (30) match the low-frequency gain of (28)",
                 stated, derived, ok, ev)


def p04() -> AuditClaim:
    s30 = _stated_values("tf30")
    lead = _stated_values("lead32")
    G = control.tf([s30["K"]], [1, s30["c"], 0])
    C = control.tf([lead["K1"], lead["K1"] * lead["b1"]], [1, lead["a1"]])
    poles = control.feedback(C * G, 1).poles()
    cplx = [p for p in poles if p.imag > 1e-9]
    wn, zeta = (abs(cplx[0]), -cplx[0].real / abs(cplx[0])) if cplx else (np.nan, np.nan)
    stated = {"omega_n": STATED_DESIGN["lead_omega_n"].value,
              "zeta": STATED_DESIGN["lead_zeta"].value}
    derived = {"omega_n": float(wn), "zeta": float(zeta)}
    ok, bad = _compare(stated, derived)
    ev = (f"closed-loop poles of (32) with (30): {np.round(poles, 4).tolist()}; the third pole "
          f"sits at the lead zero -b1 = {-lead['b1']} next to the plant pole -{s30['c']} "
          "(near cancellation)" + ("" if ok else "; " + "; ".join(bad)))
    return AuditClaim("P04", "The lead compensator (32) with model (30) gives a dominant mode with "
                 "omega_n ~ 3 rad/s and zeta ~ 0.8", stated, derived, ok, ev)


def p05() -> AuditClaim:
    A, _ = STATED_MATRICES["A_m31"]
    b, _ = STATED_MATRICES["b_m31"]
    tf = LinearSystem(A, b.reshape(-1, 1), [[1.0, 0.0]], [[0.0]], ("x1", "x2"), ("u",),
                      ("y",)).transfer_function()
    f = factor(tf)
    s30 = _stated_values("tf30")
    derived = {"K": f.gain, "c": f.pole_reals[0]}
    ok, bad = _compare(s30, derived)
    return AuditClaim("P05", "(31) is a state-space realisation of (30)", s30, derived, ok,
                 f"transfer function of (31): {f.gain:.4g}/(s(s + {f.pole_reals[0]:.4g}))"
                 + ("" if ok else "; " + "; ".join(bad)))


def p06() -> AuditClaim:
    stated = _stated_values("tf36")
    derived = _flat(factor(_torsional_tf("middle", "theta2", **_stated_physics("middle"))))
    ok, bad = _compare(stated, derived)
    ident = identify_torsional()
    fit = _flat(factor(_torsional_tf("middle", "theta2", B=ident.B, K=ident.K)))
    ok2, bad2 = _compare(stated, fit)
    ev = ("with J1 = J2 = 0.0078, J3 = 0.0138 and the stated B, K, K_vt: " + "; ".join(bad)
          + f". With B = {ident.B:.4g}, K = {ident.K:.4g} identified from (28) instead, "
          + ("every coefficient agrees" if ok2 else "; ".join(bad2))
          + " — independent evidence for that identification")
    return AuditClaim("P06", "The coefficients of (36) follow from (27) with J1 = J2 = 0.0078, "
                 "J3 = 0.0138 and the other parameters as stated", stated, derived, ok, ev)


def _disk1_eigs(J1: float, B: float, K: float) -> np.ndarray:
    return np.linalg.eigvals(np.array([[0.0, 1.0], [-K / J1, -B / J1]]))


def p07() -> AuditClaim:
    stated = STATED_SPECTRA["zeros37"][0]
    s = _stated_values("torsional")
    J1 = STATED["middle_inertias"]["J1"].value
    w = _disk1_eigs(J1, s["B"], s["K"])
    ok, _ = _match_spectra(stated, w)
    ident = identify_torsional()
    wi = _disk1_eigs(J1, ident.B, ident.K)
    ev = (f"(37) with theta2 = 0 and V_d = 0 is J1 theta1'' + B theta1' + K theta1 = 0: "
          f"eigenvalues {np.round(w, 4).tolist()} with the stated B, K; "
          f"{np.round(wi, 4).tolist()} with the identified B, K (the zero of (36) at 18.4 "
          "rad/s). The stated value is the first flexible pole of (28) again")
    return AuditClaim("P07", "The middle-disk zero dynamics (37) have eigenvalues -0.089 +- 15.97i "
                 "with J1 = 0.0078", _cx(stated), _cx(w), ok, ev)


def p08() -> AuditClaim:
    A, _ = STATED_MATRICES["A_m39"]
    b, _ = STATED_MATRICES["b_m39"]
    tf = LinearSystem(A, b.reshape(-1, 1), [[1.0, 0, 0, 0]], [[0.0]],
                      ("theta2", "omega2", "theta3", "omega3"), ("u",), ("y",)).transfer_function()
    f = factor(tf, origin_tol=1e-6)
    stated = _stated_values("tf38")
    derived = {"K": f.gain, "c": f.pole_reals[0], "zeta_n": f.pole_pairs[0][0],
               "omega_n": f.pole_pairs[0][1]}
    ok, bad = _compare(stated, derived)
    return AuditClaim(
        "P08", "(39) is a realisation of (38) with K = 5159, c = 0.18, zeta_n = 0.0046, "
        "omega_n = 19.6", stated, derived, ok,
        f"factored transfer function of (39): {f.as_dict()}"
        + ("" if ok else "; " + "; ".join(bad)))


def p09() -> AuditClaim:
    tf = from_factors(1.0, integrators=1, pole_reals=[0.18], pole_pairs=[(0.0046, 19.6)])
    deg = len(tf.den[0][0]) - len(np.trim_zeros(tf.num[0][0], "f"))
    r_model = get_case("torsional-middle").model_nf.r
    ok = deg == 4 and r_model == 4
    return AuditClaim("P09", "The output theta2 of (38) has relative degree 4", 4,
                 {"tf_degree_difference": deg, "lie_derivatives_of_model": r_model}, ok,
                 "degree difference of (38), and the Lie-derivative relative degree of the "
                 "derived two-disk model")


def p10() -> AuditClaim:
    A, _ = STATED_MATRICES["A_m39"]
    b, _ = STATED_MATRICES["b_m39"]
    c = np.array([1.0, 0, 0, 0])
    Ac, _ = STATED_MATRICES["A_c40"]
    bc, _ = STATED_MATRICES["b_c40"]
    cc, _ = STATED_MATRICES["c_c40"]
    # independent of (9): python-control interconnection of plant and controller,
    # controller input e = y_c - y, output u
    plant = control.ss(A, b.reshape(-1, 1), c.reshape(1, -1), 0)
    ctrl = control.ss(Ac, bc.reshape(-1, 1), cc.reshape(1, -1), 0)
    w = control.feedback(ctrl * plant, 1).poles()
    w_flip = control.feedback(control.ss(Ac, bc.reshape(-1, 1), -cc.reshape(1, -1), 0) * plant,
                              1).poles()
    ok = bool(np.all(w.real < 0))
    rebuilt = A - np.outer(b, cc) + np.outer(bc, c)
    dev = np.abs(rebuilt - Ac)
    i, j = np.unravel_index(np.argmax(dev), dev.shape)
    ev = (f"eigenvalues {np.round(np.sort_complex(w), 3).tolist()}: unstable "
          f"{np.round(w[w.real >= 0], 3).tolist()}. The printed A_c equals "
          "A_m - b_m c_c^T + b_c c_m^T (an observer-based controller with u = -c_c^T x_c) up to "
          f"rounding, except A_c[{i + 1},{j + 1}] = {Ac[i, j]} where {rebuilt[i, j]:.4g} "
          "follows; so "
          "in the convention (7) the printed c_c has the wrong sign. With c_c -> -c_c the loop is "
          f"Hurwitz: {np.round(np.sort_complex(w_flip), 3).tolist()}")
    return AuditClaim(
        "P10", "With (40) connected as in (7), the reference model A-bar of (9) built "
        "from (39) and (40) is Hurwitz", "Hurwitz", _cx(np.sort_complex(w)), ok, ev)


def _printed43(case):
    """Eq. (43) exactly as printed, in the plant's normal coordinates (theta-dot kept)."""
    P = {p.name: p.symbol for p in case.truth.parameters.items_}
    M, m, l, g, a1, a2, cM, cm = (P[k] for k in ("M", "m", "l_p", "g", "a1", "a2", "c_M", "c_m"))
    _, x2 = case.truth_nf.xi_symbols
    th, z2 = case.truth_nf.z_symbols
    thd = sp.Symbol("thetadot_", real=True)
    u = case.truth.input
    psi = sp.Symbol("Psi", real=True)
    q = sp.Rational(3, 4)
    xdd = (a1 * u - a2 * x2 - cM * x2 - psi + m * l * thd**2 * sp.sin(th)
           + q * cm * thd * sp.cos(th) - q * m * g * sp.sin(th) * sp.cos(th)) / (
        M + m * (1 - q * sp.cos(th) ** 2))
    z1d = q * z2 - 3 * sp.cos(th) / (4 * l) * x2
    z2d = g / l * sp.sin(th) - cm / (m * l) * thd - x2 * thd * sp.sin(th) / l
    return {"P": P, "thd": thd, "thd_expr": q * (z2 - x2 * sp.cos(th) / l), "psi": psi,
            "xdd": xdd, "z1d": z1d, "z2d": z2d, "x2": x2, "th": th, "z2": z2, "u": u}


def _psi_expr(case):
    """The cart mechanism Psi(xdot, x) of the truth model, in its states."""
    P = {p.name: p.symbol for p in case.truth.parameters.items_}
    x, _, xd, _ = case.truth.states
    return (stribeck(xd, P["f_c"], P["f_s"], P["v_s"], P["v_eps"])
            + tooth_ripple(x, P["f_r"], P["pitch"])), case.truth.states


def p11() -> AuditClaim:
    case = get_case("cart-pendulum")
    nf = case.truth_nf
    e = _printed43(case)
    psi, (x, _, xd, _) = _psi_expr(case)
    xi1 = nf.xi_symbols[0]
    sub = {e["thd"]: e["thd_expr"], e["psi"]: psi.xreplace({xd: e["x2"], x: xi1})}
    diffs = {"xdd": nf.h - e["xdd"].xreplace(sub), "z1d": nf.internal[0] - e["z1d"].xreplace(sub),
             "z2d": nf.internal[1] - e["z2d"].xreplace(sub)}
    same = {k: is_identically_zero(v) for k, v in diffs.items()}
    cm = e["P"]["c_m"]
    same_cm0 = {k: is_identically_zero(v.xreplace({cm: 0})) for k, v in diffs.items()}
    ok = all(same.values())
    ev = (f"identical after simplification: {same}; with c_m = 0: {same_cm0}. The derived "
          "equations have c_m/(m l_p^2) thetadot in z2' and (3/4) c_m thetadot cos(theta)/l_p "
          "in xdd; the printed l_p powers are dimensionally inconsistent (c_m thetadot is a "
          f"torque). Derived: z2' = {nf.internal[1]}")
    return AuditClaim("P11", "The normal form (43) follows from (41)-(42) with J_p = m l_p^2/3",
                 {k: str(v) for k, v in (("xdd", e["xdd"]), ("z1d", e["z1d"]),
                                         ("z2d", e["z2d"]))},
                 {"xdd": str(nf.h), "z1d": str(nf.internal[0]), "z2d": str(nf.internal[1])},
                 ok, ev)


def p12() -> AuditClaim:
    g, l, m, cm = sp.symbols("g l_p m c_m", positive=True)
    J = sp.Matrix([[0, sp.Rational(3, 4)], [g / l, -3 * cm / (4 * m * l)]])
    lam = sp.Symbol("lambda")
    roots = sp.solve(sp.expand((lam * sp.eye(2) - J).det()), lam)
    vals = {g: 9.8, l: 0.305, m: 0.21, cm: 0.0024}
    pos = max(roots, key=lambda r: float(r.subs(vals)))
    stated = cm / (m * l) * (-sp.Rational(3, 8) + sp.Rational(1, 2)
                             * sp.sqrt(1 + 3 * m**2 * g * l / cm**2))
    ok = is_identically_zero(pos - stated)
    fixed = cm / (m * l) * (-sp.Rational(3, 8) + sp.Rational(3, 8)
                            * sp.sqrt(1 + 16 * m**2 * g * l / (3 * cm**2)))
    big = {**vals, cm: 0.1}
    ev = (f"the positive root of det(lambda I - J) for (44) as printed is {sp.simplify(pos)}, "
          f"= (c_m/(m l_p)) (-3/8 + (3/8) sqrt(1 + 16 m^2 g l_p / (3 c_m^2))) "
          f"(identical: {is_identically_zero(pos - fixed)}). The two agree as c_m -> 0 "
          f"(c_m = 0.0024: {float(pos.subs(vals)):.5g} vs {float(stated.subs(vals)):.5g}) but "
          f"not in general (c_m = 0.1: {float(pos.subs(big)):.5g} vs "
          f"{float(stated.subs(big)):.5g})")
    return AuditClaim("P12", "The expression after (44) is the unstable eigenvalue of the "
                 "linearisation of (44)", str(stated), str(sp.simplify(pos)), ok, ev)


def p13() -> AuditClaim:
    case = get_case("cart-pendulum")
    co = linear_coefficients(case.model_nf)
    P = {p.name: p.symbol for p in case.model_plant.parameters.items_}
    M, m, l, g, a1, a2 = (P[k] for k in ("M", "m", "l_p", "g", "a1", "a2"))
    printed = {"a": sp.Matrix([0, -a2 / M]), "b": sp.Matrix([[a1 / M]]),
               "h0": sp.Matrix([-m * g / M, 0]), "F0": sp.Matrix([[0, 1], [g / l, 0]]),
               "G0": sp.Matrix([[0, -1 / l], [0, 0]])}
    same = {k: all(is_identically_zero(x - y) for x, y in zip(co[k], printed[k], strict=True))
            for k in printed}
    return AuditClaim("P13", "(45) is the linearisation of (41)-(42) with J_p = 0, c_M = c_m = 0, "
                 "Psi = 0, in the stated coordinates",
                 {k: str(v.tolist()) for k, v in printed.items()},
                 {k: str(co[k].tolist()) for k in printed}, all(same.values()),
                 f"coefficients of the derived normal form against (45), identical: {same}")


def p14() -> AuditClaim:
    case = get_case("cart-pendulum")
    e = _printed43(case)
    P = e["P"]
    M, m, l, g, a1, a2 = (P[k] for k in ("M", "m", "l_p", "g", "a1", "a2"))
    th, x2, z2, u, thd = e["th"], e["x2"], e["z2"], e["u"], e["thd"]
    # (5)-(6) from the printed (43) and (45)
    h_model = (a1 * u - a2 * x2 - m * g * th) / M
    d1 = (e["xdd"] - h_model) / (a1 / M)
    d2 = [e["z1d"] - (z2 - x2 / l), e["z2d"] - g * th / l]
    q = sp.Rational(3, 4)
    printed_d1 = (M / (M + m * (1 - q * sp.cos(th) ** 2)) * (
        a1 * u - a2 * x2 - P["c_M"] * x2 - e["psi"] + m * l * thd**2 * sp.sin(th)
        + q * P["c_m"] * thd * sp.cos(th) - q * m * g * sp.sin(th) * sp.cos(th))
        + m * g * th - a1 * u + a2 * x2) / a1
    printed_d2 = [-z2 / 4 + x2 / l * (1 - q * sp.cos(th)),
                  g / l * (sp.sin(th) - th) - P["c_m"] / (m * l) * thd - x2 * thd * sp.sin(th) / l]
    s1 = is_identically_zero(d1 - printed_d1)
    s2 = [is_identically_zero(a - b) for a, b in zip(d2, printed_d2, strict=True)]
    ok = s1 and all(s2)
    return AuditClaim("P14", "Delta1 and Delta2 in (46) are the uncertainties (5)-(6) between (43) "
                 "and (45)", {"delta1": str(printed_d1), "delta2": [str(x) for x in printed_d2]},
                 {"delta1": str(d1), "delta2": [str(x) for x in d2]}, ok,
                 f"(46) against (5)-(6) applied to the printed (43) and (45): Delta1 identical "
                 f"{s1}, Delta2 identical {s2}. (46) inherits the c_m typos of (43) (P11); "
                 "adaug derive cart-pendulum prints the uncertainties of the corrected (43)")


def p15() -> AuditClaim:
    s = _stated_values("cart")
    M, m, a1 = s["M"], s["m"], s["a1"]
    b = a1 / M
    # dh/du = a1/(M + m(1 - 3/4 cos^2)); monotone in cos^2 in [0, 1]
    lo, hi = a1 / (M + m), a1 / (M + m / 4)
    margin = b - hi / 2
    ok = lo > 0 and margin > 0
    return AuditClaim("P15", "The cart-pendulum plant (43) and model (45) satisfy (17) for every "
                 "pendulum angle", "(17) holds for all theta",
                 {"dh_du_range": [lo, hi], "b": b, "margin": margin}, ok,
                 f"dh/du = a1/(M + m(1 - 3/4 cos^2 theta)) in [{lo:.4g}, {hi:.4g}] for all "
                 f"theta (cos^2 in [0, 1]), same sign as b = a1/M = {b:.4g}; max |dh/du|/2 = "
                 f"{hi / 2:.4g} < |b| with margin {margin:.4g}")


def p16() -> AuditClaim:
    dhdu = STATED["tf28"]["K_a"].value  # relative degree 2: the high-frequency gain of (28)
    b = STATED["tf30"]["K"].value
    ok = dhdu / 2 < b
    return AuditClaim("P16", "The bottom-disk design satisfies (17), with dh/du from the plant of "
                 "(28) and b from (30)", "(17) holds", {"dh_du": dhdu, "b": b,
                                                       "margin": b - dhdu / 2}, bool(ok),
                 f"dh/du = K_a = {dhdu} (y'' = K_vt/J3 u + ...), |dh/du|/2 = {dhdu / 2:.4g} "
                 f"{'<' if ok else '>'} b = {b}: the contraction (Assumption 2) "
                 f"{'holds' if ok else 'fails'}; it would need b > {dhdu / 2:.4g} (the model's "
                 "b is the rigid-body gain K_vt/(3J), a third of the collocated high-frequency "
                 "gain)")


def p17() -> AuditClaim:
    dhdu = STATED["tf36"]["K_a"].value
    b = STATED["tf38"]["K"].value
    ok = dhdu / 2 < b
    ident = identify_torsional()
    p = get_case("torsional-middle").truth.parameters
    dh_id = ident.K * ident.K_vt / (p["J2"].value * p["J3"].value)
    b_id = get_case("torsional-middle").model.b
    return AuditClaim(
        "P17", "The middle-disk design satisfies (17), with dh/du from (36) and b from "
        "(38)", "(17) holds", {"dh_du": dhdu, "b": b, "margin": b - dhdu / 2},
        bool(ok),
        f"|dh/du|/2 = {dhdu / 2:.5g} vs b = {b}: margin {b - dhdu / 2:.4g} "
        f"({(b - dhdu / 2) / b:.2%}). Fragile: with the identified physics dh/du = "
        f"{dh_id:.5g} and b = {b_id:.5g}, margin {b_id - dh_id / 2:.4g}")


def p18() -> AuditClaim:
    out = {}
    for label, (J, B, K) in {"stated": (0.103, 0.0018, 2.2625),
                             "identified": (identify_torsional().J, identify_torsional().B,
                                            identify_torsional().K)}.items():
        Km = K * np.array([[1.0, -1.0], [-1.0, 2.0]])
        A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Km / J, -B / J * np.eye(2)]])
        out[label] = np.linalg.eigvals(A)
    ok = all(np.all(w.real < 0) for w in out.values())
    return AuditClaim("P18", "The disk equations of (29) with V_d = 0 are exponentially stable "
                 "(Assumption 1 for the bottom-disk design)", "exponentially stable",
                 {k: _cx(v) for k, v in out.items()}, ok,
                 "eigenvalues of (29) with theta3 = 0, V_d = 0: max real part "
                 + ", ".join(f"{k} {np.max(v.real):.4g}" for k, v in out.items())
                 + " (B > 0 damps every mode)")


def p19() -> AuditClaim:
    s = _stated_values("cart")
    cm = get_case("cart-pendulum").truth.parameters["c_m"].value
    J = np.array([[0, 0.75], [s["g"] / s["l_p"], -3 * cm / (4 * 0.21 * s["l_p"] ** 2)]])
    w = np.linalg.eigvals(J)
    ok = bool(np.max(w.real) > 0)
    return AuditClaim("P19", "The zero dynamics (44) are unstable (non-minimum phase)", "unstable",
                 _cx(w), ok,
                 f"linearisation of (44) (c_m = {cm}): det = -(3/4) g/l_p < 0 for every c_m >= "
                 f"0, so one eigenvalue is positive: {np.round(w, 4).tolist()}")


def p20() -> AuditClaim:
    s = _stated_values("cart")
    z = get_case("cart-pendulum").model.to_linear_system().zeros()
    target = np.sqrt(s["g"] / s["l_p"])
    ok = bool(np.any([close(target, float(v.real)) and abs(v.imag) < 1e-9 for v in z]))
    return AuditClaim("P20", "The transfer function of (45) from u to x has a zero at "
                 "+sqrt(g/l_p)", target, _cx(z), ok,
                 f"zeros of the derived model (45): {np.round(z, 5).tolist()}")


def p21() -> AuditClaim:
    case = get_case("cart-pendulum")
    mod = case.model
    A, B = mod.A, mod.B
    C = np.zeros((2, 4))
    C[0, 0] = 1.0  # x = xi1
    C[1, 2] = 1.0  # theta = z_l1
    stated = STATED_SPECTRA["abar_pendulum"][0]
    ctrb = np.linalg.matrix_rank(control.ctrb(A, B))
    obsv = np.linalg.matrix_rank(control.obsv(A, C))
    reg = [-0.3, -31.6, -4.9 + 1.3j, -4.9 - 1.3j]
    obs = [-8.2 + 5.9j, -8.2 - 5.9j, -10.3 + 2.4j, -10.3 - 2.4j]
    K = ss.place_poles(A, B, reg).gain_matrix
    L = ss.place_poles(A.T, C.T, obs).gain_matrix.T
    Acl = np.block([[A, -B @ K], [L @ C, A - B @ K - L @ C]])
    w = np.linalg.eigvals(Acl)
    ok_match, _ = _match_spectra(stated, w)
    ok = ctrb == 4 and obsv == 4 and ok_match
    return AuditClaim("P21", "A 4th-order observer-based controller for (45) measuring x and theta "
                 "can place the eight listed eigenvalues of A-bar", _cx(stated),
                 _cx(np.sort_complex(w)), bool(ok),
                 f"(A, b) controllable (rank {ctrb}), (C, A) observable with C = [x; theta] "
                 f"(rank {obsv}); separation principle: regulator poles {reg}, observer poles "
                 f"{obs} give exactly the listed spectrum (the printed '-10.3 +- 2.4' read as "
                 "-10.3 +- 2.4i)")


def p22() -> AuditClaim:
    A, _ = STATED_MATRICES["A_m31"]
    c = np.array([[1.0, 0.0]])
    rank = np.linalg.matrix_rank(control.obsv(A, c))
    stated = STATED_SPECTRA["observer_bottom"][0]
    K = ss.place_poles(A.T, c.T, list(stated)).gain_matrix.T
    w = np.linalg.eigvals(A - K @ c)
    ok_match, _ = _match_spectra(stated, w)
    return AuditClaim(
        "P22", "(A_m, c_m) of (31) is observable, so an observer gain with eigenvalues "
        "-46.2 +- 46.2i exists", _cx(stated), _cx(w), bool(rank == 2 and ok_match),
        f"observability matrix rank {rank}; K = {np.round(K.ravel(), 4).tolist()} "
        "places the eigenvalues of A_m - K c_m^T")


CLAIMS: tuple[Callable[[], AuditClaim], ...] = (p01, p02, p03, p04, p05, p06, p07, p08, p09, p10,
                                           p11, p12, p13, p14, p15, p16, p17, p18, p19, p20,
                                           p21, p22)


def paper_check() -> list[AuditClaim]:
    """Every audited claim of the paper's stated numbers, in order (``adaug paper-check``).

    Each claim is derived again from the equations and parameters it names, independently of
    the design code (module docstring): among them, the identified transfer functions (28)
    and (36) against the equations of motion (27) with the printed parameters, the zero
    dynamics (29) and (37), the models (30)-(31) and (38)-(39), the controllers (32) and (40),
    the cart's normal form (43)-(46), and condition (17) for each design.

    Returns
    -------
    list of AuditClaim
        The claims ``P01`` to ``P22``.
    """
    return [c() for c in CLAIMS]


def paper_check_text(claims: list[AuditClaim]) -> str:
    lines = [f"{'id':4s} {'agrees':6s} claim"]
    for c in claims:
        lines.append(f"{c.id:4s} {'yes' if c.agrees else 'NO':6s} {c.claim}")
        lines.append(f"{'':11s}evidence: {c.evidence}")
    n = sum(c.agrees for c in claims)
    lines.append(f"{n} of {len(claims)} claims agree")
    return "\n".join(lines)
