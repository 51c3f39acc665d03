"""Checks of a complete design: every matrix the stability argument relies on.

Data flows one way: these functions take an :class:`~adaug.synthesis.design.AugmentedDesign`
and re-check it with the certificate tools of :mod:`adaug.verify.lyapunov`; they never design.
"""

from __future__ import annotations

import numpy as np

from adaug.verify.assumptions import check_case
from adaug.verify.interval import maximize, minimize
from adaug.verify.lyapunov import hurwitz, lyapunov_lmi, max_gamma1_bounded_real, observable
from adaug.verify.result import CheckResult
from adaug.verify.ultimate import ultimate_bound


def _named(result: CheckResult, name: str) -> CheckResult:
    return CheckResult(name=name, status=result.status, margin=result.margin,
                       numbers=result.numbers, method=result.method, detail=result.detail)


def relative_degree_on_region(case) -> CheckResult:
    """The input coefficient ``dh/du`` keeps one sign on ``Omega`` (rigorous interval bound)."""
    rd = case.truth_nf.rd
    plant = case.truth
    syms = {str(s): s for s in (*plant.states, plant.input)}
    expr = plant.subs_values(rd.input_coefficient)
    box = {syms[k]: v for k, v in case.region.items() if syms.get(k) in expr.free_symbols}
    if not expr.free_symbols:
        c = float(expr)
        return CheckResult(name=f"relative degree r = {rd.r} on Omega",
                           status="holds" if c != 0 else "violated", margin=abs(c),
                           numbers={"dh_du": c}, method="constant input coefficient",
                           detail=f"dh/du = {c:.6g} is constant: the relative degree is global")
    # minimize: .lower is the rigorous bound, .upper an attained value; maximize: the reverse
    lo, hi = minimize(expr, box), maximize(expr, box)
    ok = (lo.rigorous and lo.lower > 0) or (hi.rigorous and hi.upper < 0)
    # attained values of both signs: by continuity dh/du vanishes inside the (connected) box
    status = "holds" if ok else ("violated" if lo.upper <= 0 <= hi.lower else "inconclusive")
    margin = max(lo.lower, -hi.upper)
    return CheckResult(
        name=f"relative degree r = {rd.r} on Omega", status=status, margin=margin,
        numbers={"dh_du_min": [lo.lower, lo.upper], "dh_du_max": [hi.lower, hi.upper],
                 "expression": str(rd.input_coefficient)},
        method="interval branch-and-bound (arb balls) of dh/du over Omega",
        detail=f"dh/du in [{lo.lower:.6g}, {hi.upper:.6g}] over Omega")


def adaptation_sign(design) -> CheckResult:
    """The observer keeps the sign of the adaptation signal ``E_hat^T P bbar`` at DC.

    For a constant residual ``u_ad - Delta_1`` the true error of (14) drives the weight law
    (22) with the gain ``E_ss^T P bbar > 0``; the observer's estimate, biased by the residual
    it does not see, with ``(E_ss - eps_ss)^T P bbar`` (see :mod:`adaug.synthesis.adaptation`).
    Both are evaluated at 50 digits on the design's float64 matrices, so the sign is exact for
    that data. Margin: observed / true (1: no bias; negative: the law integrates the wrong way
    at low frequency).
    """
    import mpmath

    ref, obs = design.reference, design.observer
    m = obs.error_matrix.shape[0]
    with mpmath.workdps(50):
        A, Ao = mpmath.matrix(ref.Abar.tolist()), mpmath.matrix(obs.error_matrix.tolist())
        P = mpmath.matrix(np.asarray(design.P, dtype=float).tolist())
        b = mpmath.matrix(np.asarray(ref.bbar, dtype=float).reshape(-1).tolist())
        E = -mpmath.lu_solve(A, b)
        eps = -mpmath.lu_solve(Ao, mpmath.matrix([b[i] for i in range(m)]))
        E_hat = E.copy()
        for i in range(m):
            E_hat[i] -= eps[i]
        Pb = P * b
        true = float(sum(E[i] * Pb[i] for i in range(len(E))))
        seen = float(sum(E_hat[i] * Pb[i] for i in range(len(E))))
    status = "holds" if seen > 0 else "violated"
    return CheckResult(
        name="observer keeps the sign of the adaptation signal at DC", status=status,
        margin=seen / true, numbers={"true_dc_gain": true, "observed_dc_gain": seen},
        method="DC gains E_ss^T P bbar and E_hat_ss^T P bbar at 50 digits (mpmath)",
        detail=(f"observed {seen:+.4g} against true {true:+.4g}" + (
            "" if seen > 0 else "; the weight law (22) integrates the wrong way at low "
            "frequency: move the observer poles or choose Q with "
            "adaug.synthesis.sign_preserving_weight")))


def design_checks(design) -> list[CheckResult]:
    """Abar Hurwitz, observability, observer and (26) stable, the P certificate, gamma_1 max,
    the sign of the adaptation signal."""
    ref = design.reference
    out = [_named(hurwitz(ref.Abar), "Abar Hurwitz (9)")]
    names = [f"xi{i + 1}" for i in range(design.model.r)] + [
        f"z{j + 1}" for j in range(design.model.m - design.model.r)]
    out.append(_named(observable(design.model.A, design.C_meas, state_names=names),
                      "(A_m, C_meas) observable"))
    out.append(_named(hurwitz(design.observer.error_matrix),
                      f"{design.observer.kind} observer error dynamics stable"))
    if design.compensator is not None:
        out.append(_named(hurwitz(design.compensator.L), "L of (26) Hurwitz (u_dc)"))
    if ref.hurwitz:
        sol = lyapunov_lmi(ref.Abar, design.Q)
        out.append(_named(sol.check_scipy, "P of (16): SciPy solution re-checked"))
        out.append(_named(sol.check_lmi, "P of (16): LMI solution re-checked"))
        out.append(adaptation_sign(design))
    return out


def gamma1_tolerance(design) -> CheckResult | None:
    """Largest gamma_1 of Assumption 3 the error dynamics (14) tolerate (bounded-real lemma)."""
    ref = design.reference
    if not ref.hurwitz or ref.B_unmatched.shape[1] == 0:
        return None
    g = max_gamma1_bounded_real(ref.Abar, ref.B_unmatched)
    return _named(g.check, "gamma_1 tolerated by (14) (bounded-real lemma)")


def verify_case(name: str, design=None) -> list[tuple[CheckResult, bool]]:
    """Every check of a built-in case, each with whether it is required to pass.

    Required: the design checks, relative degree, Assumptions 1-3 (with Assumption 3's gamma_1
    against the tolerated one). Informational: minimum phase (the approach allows
    non-minimum-phase plants when the model captures the zeros).
    """
    from adaug.modeling.cases import get_case
    from adaug.synthesis.design import design_for_case

    case = get_case(name)
    design = design_for_case(name) if design is None else design
    checks: list[tuple[CheckResult, bool]] = [(c, True) for c in design_checks(design)]
    checks.append((relative_degree_on_region(case), True))
    tol = gamma1_tolerance(design)
    gmax = None if tol is None else float(tol.numbers.get("gamma1_lmi", float("nan")))
    # Assumption 3 is useful only with gamma_1 below what (14) tolerates: certify gamma_2 for
    # gamma_1 = 0.9 gamma_1,max (a finite gamma_2 then bounds the error ultimately)
    use_g1 = 0.9 * gmax if (gmax is not None and np.isfinite(gmax) and gmax > 0) else None
    a = check_case(case, gamma1=use_g1)
    checks += [(a["assumption1"], True), (a["assumption2"], True)]
    if tol is not None:
        checks.append((tol, True))
    a3 = a["assumption3"]
    if use_g1 is not None:
        a3 = CheckResult(name=a3.name + f", gamma_1 = 0.9 gamma_1,max = {use_g1:.4g}",
                         status=a3.status, margin=a3.margin,
                         numbers=a3.numbers | {"gamma1_max": gmax}, method=a3.method,
                         detail=a3.detail + f"; gamma_1,max = {gmax:.4g} from the "
                         "bounded-real lemma on (Abar, B) of (14)")
    checks.append((a3, True))
    checks.append((_ultimate(case, design, a3, use_g1), False))
    checks.append((a["minimum_phase"], False))
    return checks


def _ultimate(case, design, a3: CheckResult, gamma1: float | None) -> CheckResult:
    from adaug.modeling.cases import CHOICES, STATED

    ver = CHOICES["verification"]
    exp = STATED["experiments"]
    y_c_max = (exp["cart_square_amplitude"].value if case.name == "cart-pendulum"
               else np.deg2rad(exp["torsional_square_amplitude"].value))
    g2 = a3.numbers.get("gamma2", 0.0) if gamma1 is not None else 0.0
    return ultimate_bound(design, M_bar=ver["M_bar"].value, eps_star=ver["eps_star"].value,
                          y_c_max=float(y_c_max), gamma1=gamma1 or 0.0,
                          gamma2=float(g2) if np.isfinite(float(g2)) else 0.0)


def verify_text(name: str, checks: list[tuple[CheckResult, bool]]) -> str:
    lines = [f"verify {name}", f"{'check':58s} {'status':13s} {'margin':>11s}  method"]
    for c, req in checks:
        m = f"{c.margin:11.4g}" if np.isfinite(c.margin) else f"{'-':>11s}"
        tag = "" if req else " (info)"
        lines.append(f"{(c.name + tag)[:58]:58s} {c.status:13s} {m}  {c.method[:60]}")
    bad = [c.name for c, req in checks if req and not c.holds]
    lines.append("all required checks hold" if not bad else
                 "NOT all required checks hold: " + "; ".join(bad))
    return "\n".join(lines)


def all_required_hold(checks: list[tuple[CheckResult, bool]]) -> bool:
    return all(c.holds for c, req in checks if req)

