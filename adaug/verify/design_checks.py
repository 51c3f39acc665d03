"""Checks of a complete design: every matrix the stability argument relies on.

Data flows one way: these functions take an :class:`~adaug.synthesis.design.AugmentedDesign`
and re-check it with the certificate tools of :mod:`adaug.verify.lyapunov`; they never design.
"""

from __future__ import annotations

import html
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import control
import numpy as np

from adaug.errors import AdaugError, ExportError
from adaug.modeling import linearize, normal_form
from adaug.modeling import uncertainties as derive_uncertainties
from adaug.synthesis.adaptive_loop import adaptation_edge, adaptive_loop_matrix
from adaug.synthesis.regression import disturbance_observer_loop
from adaug.synthesis.sampled import zoh
from adaug.verify.assumptions import assumption1, assumption2, assumption3, minimum_phase
from adaug.verify.interval import maximize, minimize
from adaug.verify.lyapunov import (
    hurwitz,
    lyapunov_lmi,
    max_gamma1_bounded_real,
    observable,
    schur,
)
from adaug.verify.result import CheckResult
from adaug.verify.ultimate import ultimate_bound


def _named(result: CheckResult, name: str) -> CheckResult:
    return CheckResult(name=name, status=result.status, margin=result.margin,
                       numbers=result.numbers, method=result.method, detail=result.detail)


def relative_degree_on_region(nf, region) -> CheckResult:
    """Check that the input coefficient ``dh/du`` of the normal form keeps one sign on ``Omega``.

    The relative degree ``r`` of the normal form (1) holds wherever ``dh/du`` (the
    coefficient of ``u`` in ``y^(r)``) does not vanish. A constant coefficient settles it
    globally; otherwise ``dh/du`` is bracketed over the box by interval branch-and-bound
    (:func:`~adaug.verify.minimize`, :func:`~adaug.verify.maximize`).

    Parameters
    ----------
    nf : NormalForm
        The plant's normal form (parameter values substituted here).
    region : dict of str to (lo, hi)
        ``Omega`` by state / input name; only the variables ``dh/du`` depends on are used.

    Returns
    -------
    CheckResult
        ``holds`` when ``dh/du`` is provably positive or provably negative on the box,
        ``violated`` when attained values of both signs (or zero) show that it vanishes,
        otherwise ``inconclusive``; ``margin = max(min dh/du, -max dh/du)`` from the rigorous
        bounds (units of ``y^(r)`` per unit input; ``|dh/du|`` when constant).

    Raises
    ------
    ModelError
        When ``dh/du`` depends on a variable that has no interval in ``region``.
    """
    rd = nf.rd
    plant = nf.plant
    syms = {str(s): s for s in (*plant.states, plant.input)}
    expr = plant.subs_values(rd.input_coefficient)
    box = {syms[k]: v for k, v in region.items() if syms.get(k) in expr.free_symbols}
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


ADAPTIVE_LOOP = "sampled adaptive loop (NN linearised)"


def sampled_adaptive_loop(design, *, plant=None, plant_name: str | None = None
                          ) -> CheckResult:
    """Check that the sampled closed loop with the NN linearised about ``M_0 = 0`` is stable.

    The loop of :func:`~adaug.synthesis.adaptive_loop_matrix` (plant, controller (7),
    reference model, the discrete error observer, ``u_dc``, and the laws (22) linearised about
    ``M_0 = 0``, where the NN is a leaky integrator of ``E_hat^T P bbar``), on the model or on
    ``plant``.
    Status: the Schur test of its one-sample matrix at the design's gains (:func:`schur`).
    Margin: ``q_edge / q_scale - 1``, with ``q_edge`` the largest stable scale of Q found by
    bisection (:func:`~adaug.synthesis.adaptation_edge`; ``numbers`` also give the largest
    stable ``Gamma_M``). Past the edge the weights grow from any error the model does not
    describe.

    Parameters
    ----------
    design : AugmentedDesign
        The design (its gains, observer, NN settings, ``P``).
    plant : LinearSystem or control.StateSpace, optional
        A linear plant in the loop instead of the design's model (first input ``u``, the
        design's measured outputs), e.g. an identified model.
    plant_name : str, optional
        Label of the plant in the check's name; default ``"model"``, or ``"given plant"``
        with ``plant``.

    Returns
    -------
    CheckResult
        Named ``"sampled adaptive loop (NN linearised) on the <plant>"``; ``inconclusive``
        with a NaN margin when the design has no ``P``. ``numbers``: ``q_scale`` and its edge
        and lower end, ``gamma_M`` and its edge and lower end, ``spectral_radius``, ``schur``.
    """
    where = plant_name or ("model" if plant is None else "given plant")
    name = f"{ADAPTIVE_LOOP} on the {where}"
    if design.nn.law == "regression":
        # the regression law's linear part: the disturbance observer closing the loop
        sch = schur(disturbance_observer_loop(design, plant=plant))
        return CheckResult(
            name=name, status=sch.status, margin=sch.margin, numbers={"schur": sch.numbers},
            method="Schur test of the one-sample matrix of the loop with the disturbance "
                   "observer of law='regression' (its first-order model: u_ad = Delta_hat)",
            detail=sch.detail)
    if design.P is None:
        return CheckResult(name=name, status="inconclusive", margin=float("nan"),
                           method="spectral radius of the linearised sampled loop",
                           detail="no P (Abar is not Hurwitz): there is no adaptive loop")
    sch = schur(adaptive_loop_matrix(design, plant=plant))
    eq = adaptation_edge(design, plant=plant, plant_name=where)
    eg = adaptation_edge(design, parameter="gamma_M", plant=plant, plant_name=where)
    numbers = {"q_scale": design.q_scale, "q_scale_edge": eq.edge, "q_scale_lower": eq.lower,
               "gamma_M": design.nn.gamma_M, "gamma_M_edge": eg.edge,
               "gamma_M_lower": eg.lower, "spectral_radius": sch.numbers["spectral_radius"],
               "schur": sch.numbers}
    margin = eq.margin - 1.0 if sch.status != "violated" else -1.0 + (
        eq.edge / design.q_scale if eq.edge > 0 else 0.0)
    # to first order the loop gain is Gamma_M q_scale and the leak Gamma_M k: at the design's
    # leak, Gamma_M and q_scale have one edge; with k fixed, Gamma_M also raises the leak
    g_same = design.nn.gamma_M * eq.edge / design.q_scale
    numbers["gamma_M_edge_at_the_design_leak"] = g_same
    gam = ("beyond the searched range" if np.isinf(eg.edge) else f"{eg.edge:.4g}")
    return CheckResult(
        name=name, status=sch.status, margin=margin, numbers=numbers,
        method="Schur test of the one-sample matrix of the sampled loop with the NN linearised "
               "about M_0 = 0; edges by bisection of the spectral radius",
        detail=f"{eq.detail}; the same edge in Gamma_M at the design's leak Gamma_M k: "
               f"{g_same:.4g} (design {design.nn.gamma_M:g}); with k fixed, Gamma_M is stable "
               f"up to {gam}, the leak growing with it; this loop is linearised about the "
               "initial weights and, on a nonlinear plant, about the origin: the simulated "
               "check of the scenarios confirms it on the plant; " + sch.detail)


#: the name ending of the SDP cross-check of P (informational in :func:`verify_design`)
LMI_CROSS_CHECK = "LMI solution re-checked"

#: name of the check that the digital implementation keeps the reference model stable
SAMPLED_REFERENCE = "sampled reference model stable (controller at T)"


#: what to try when a check does not hold, by the start of its name (violated, inconclusive)
ADVICE: dict[str, tuple[str, str]] = {
    "Abar Hurwitz": (
        "the linear controller does not stabilise the plant model: check its sign convention "
        "(LinearController.from_control(sign=...)) and redesign it", ""),
    SAMPLED_REFERENCE: (
        "the controller's digital implementation at T destabilises the model although Abar "
        "is Hurwitz: shorten T, or design a controller with lower gains (or in discrete "
        "time)", ""),
    "design's scenarios at the region's amplitude": (
        "with the command grown to the edge of the region the runs leave their bounds: state "
        "the region the design keeps (shrink it), or lower the adaptation gain; a step whose "
        "kick in u leaves twice the region's u range is the linear controller's own", ""),
    "design's scenarios on the plant": (
        "the design's own scenarios diverge on the plant: lower the adaptation gain (q_scale "
        "or Gamma), or pass plant= to augmented_design so the default is set on the plant's "
        "linearisation too", "the margin on the plant is below 1.5: lower the gain"),
    "reference model's step response": (
        "the reference model rings or starts the wrong way: the controller's zeros do it; "
        "use real regulator poles, slower observer poles, or a controller that feeds y_c "
        "forward", ""),
    "reference model tracks": (
        "add integral action (pole_placement/lqg with integral=True, or "
        "controller.with_integrator(k_i)), or pass tracking=False for a regulator", ""),
    "(A_m, C_meas) observable": (
        "measure another output (C_meas), or check the model", "a mode is nearly unobservable: "
        "measure another output, or expect a slow or large observer for it"),
    "sampled adaptive loop": (
        "the adaptive loop with the NN linearised is unstable at the design's gain: lower "
        "q_scale (default: half the edge) or Gamma_M, or move the observer poles", ""),
    "sampled": (
        "move the observer poles (observer_poles) closer to the controller's, or shorten T",
        "give observer poles instead of a region"),
    "L of (26)": ("lower the u_dc LQG weights, or design without u_dc (u_dc=None)", ""),
    "P of": (
        "the Lyapunov certificate fails: Abar (or L) must be Hurwitz and its P well "
        "conditioned; give the model in coordinates with physical units",
        "the enclosures could not decide: give the model in coordinates with physical units"),
    "relative degree": (
        "dh/du changes sign on the region: shrink the region Omega to where it keeps one sign",
        "shrink the region Omega, or split it"),
    "assumption 1": (
        "the unmodelled internal dynamics are unstable on Omega: model them (a model of "
        "higher order), or shrink Omega", "the unmodelled dynamics are shown stable only near "
        "the origin (nonlinear f2): shrink Omega, or accept the local result"),
    "assumption 2": (
        "condition (17) fails: the model's b must exceed |dh/du|/2 with the same sign over "
        "Omega; use a model with more of the plant's high-frequency gain, or shrink Omega",
        "the bound could not be decided: shrink Omega or raise the interval search budget"),
    "gamma_1 tolerated": (
        "the error dynamics tolerate no unmatched uncertainty: a faster reference model or a "
        "model that captures more of the internal dynamics", "the bounded-real LMI could not "
        "be solved reliably: give the model in coordinates with physical units"),
    "assumption 3": (
        "Delta_2 grows faster than the tolerated gamma_1: shrink Omega, or model the "
        "unmatched dynamics", "shrink Omega, or raise the interval search budget"),
    "assumptions not checked": ("", "give region={name: (lo, hi), ...}, the box of the "
                                    "plant's states and u the loop operates in"),
    "ultimate bound": (
        "no finite bound, whatever ultimate={...} gives (lambda_min(Q) <= 2 ||P B|| gamma_1; "
        "the scale of Q does not help either, P scales with it): lower gamma_1 (shrink Omega, "
        "or model the unmatched dynamics Delta_2), make the reference model faster (a larger "
        "stability margin of Abar lowers ||P B|| against lambda_min(Q)), or reshape Q (Q=); "
        "without P, make Abar Hurwitz first", ""),
    "minimum phase": (
        "the plant is non-minimum phase: the model must capture its unstable zeros (the paper's "
        "cart pendulum does)", ""),
}


def advice_for(check: CheckResult) -> str:
    """What to try when ``check`` does not hold: one sentence (empty when it holds).

    Parameters
    ----------
    check : CheckResult
        A check of :func:`verify_design`.

    Returns
    -------
    str
        From :data:`ADVICE` by the start of the check's name and its status; empty for a
        check that holds or that has no entry.
    """
    if check.holds:
        return ""
    for start, (violated, inconclusive) in ADVICE.items():
        if check.name.startswith(start):
            return violated if check.status == "violated" else (inconclusive or violated)
    return ""


#: the constants of Theorem 1 :func:`verify_design` evaluates the ultimate bound with by default
UNIT_ULTIMATE = {"M_bar": 1.0, "eps_star": 0.0, "y_c_max": 1.0}

#: relative tolerance of "reference model tracks y_c": |DC gain - 1| below it
DC_GAIN_RTOL = 1e-6


def tracks_command(design, *, rtol: float = DC_GAIN_RTOL) -> CheckResult:
    """Check that the reference model (8) tracks a constant command: DC gain ``y_l / y_c = 1``.

    The adaptive element makes the plant follow the reference model, so the reference model's
    own steady-state error is the loop's: a plant model without an integrator under a
    controller without integral action leaves one (a DC gain of 0.3 or -0.1 is common), which
    no adaptation removes.

    Parameters
    ----------
    design : AugmentedDesign
        The design; ``Abar`` must be Hurwitz (else the DC gain says nothing).
    rtol : float, default ``DC_GAIN_RTOL`` (1e-6)
        Largest accepted ``|DC gain - 1|``.

    Returns
    -------
    CheckResult
        Named ``"reference model tracks y_c (DC gain 1)"``; ``margin = rtol - |DC gain - 1|``,
        ``numbers["dc_gain"]`` the measured value.
    """
    dc = float(design.reference.dc_gain())
    err = abs(dc - 1.0)
    ok = err <= rtol
    detail = (f"DC gain y_l/y_c = {dc:.10g} (|error| {err:.2e} <= {rtol:g})" if ok else
              f"DC gain y_l/y_c = {dc:.6g}, not 1 (|error| {err:.3g} > {rtol:g}): the reference "
              "model, and so the augmented loop, keeps a steady-state error for a constant "
              "command. Add integral action (LinearController.pole_placement / lqg with "
              "integral=True, or controller.with_integrator(k_i) for your own), or pass "
              "tracking=False for a regulator that is not meant to follow y_c")
    return CheckResult(name="reference model tracks y_c (DC gain 1)",
                       status="holds" if ok else "violated", margin=rtol - err,
                       numbers={"dc_gain": dc, "rtol": rtol},
                       method="-cbar_y^T Abar^-1 bbar_r of (8)", detail=detail)


#: largest accepted overshoot of the reference model's unit step, as a fraction of its final
#: value: the adaptive element makes the plant follow y_l, overshoot included, so a reference
#: model that rings is what the loop is asked to do (the paper's designs: 1.5 % bottom disk,
#: none middle disk and cart; 25 % is a common upper limit of a step specification)
REFERENCE_OVERSHOOT_MAX = 0.25

#: largest accepted undershoot (initial move against the command), as a fraction of the final
#: value; a right-half-plane zero of the plant model forces some (the cart: 12 %), one the
#: controller adds need not
REFERENCE_UNDERSHOOT_MAX = 0.5

#: name of the check of the reference model's step response
REFERENCE_STEP = "reference model's step response (overshoot, undershoot)"


def _step(A: np.ndarray, b: np.ndarray, c: np.ndarray, t_end: float, n: int = 20001):
    """``(t, y)`` of the unit step response of ``x' = A x + b``, ``y = c x``, exact on an
    even grid (zero-order hold of a constant input is exact)."""
    dt = t_end / (n - 1)
    Phi, Gam = zoh(A, b.reshape(-1, 1), dt)
    x = np.zeros(A.shape[0])
    y = np.empty(n)
    for i in range(n):
        y[i] = c @ x
        x = Phi @ x + Gam[:, 0]
    return np.linspace(0.0, t_end, n), y


def reference_step(design, *, overshoot_max: float = REFERENCE_OVERSHOOT_MAX,
                   undershoot_max: float = REFERENCE_UNDERSHOOT_MAX) -> CheckResult:
    """Check that the reference model (8) is worth following: its unit step from ``y_c`` to
    ``y_l`` neither overshoots nor undershoots by more than the stated fractions.

    A one-degree-of-freedom controller with integral action can put zeros in the reference
    model that make its step peak at many times the command or start the wrong way; every
    other check can hold for such a design while the plant, made to follow it, leaves its
    region. Reports also the right-half-plane zeros of ``y_l / y_c`` (those of the plant
    model are unavoidable, those the controller adds are not) and the 2 % settling time.

    Parameters
    ----------
    design : AugmentedDesign
        The design; ``Abar`` must be Hurwitz.
    overshoot_max : float, default :data:`REFERENCE_OVERSHOOT_MAX` (0.25)
        Largest accepted ``max(y_l) / y_final - 1``.
    undershoot_max : float, default :data:`REFERENCE_UNDERSHOOT_MAX` (0.5)
        Largest accepted ``-min(y_l) / y_final``.

    Returns
    -------
    CheckResult
        Named :data:`REFERENCE_STEP`; margin the smaller of ``overshoot_max - overshoot`` and
        ``undershoot_max - undershoot``; ``numbers``: ``overshoot``, ``undershoot``,
        ``settling_time`` (s), ``rhp_zeros``, ``rhp_zeros_of_the_model``.

    Examples
    --------
    A double integrator under pole placement with real regulator poles -1, -2: the
    observer-based controller, fed the error ``y_c - y``, adds a zero that makes ``y_l``
    overshoot, by 16 % with observer poles -20, -25 and by 25 % with -5, -6:

    >>> import control
    >>> from adaug.modeling import LinearNormalForm
    >>> from adaug.synthesis import LinearController, NNSettings, augmented_design
    >>> from adaug.verify import reference_step
    >>> model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
    >>> ctl = LinearController.pole_placement(model, model.C, [-1, -2], [-20, -25])
    >>> d = augmented_design(model, ctl, nn=NNSettings(n_hidden=3), observer_poles=[-40, -45])
    >>> chk = reference_step(d)
    >>> chk.status, round(chk.numbers["overshoot"], 2)
    ('holds', 0.16)
    """
    ref = design.reference
    A, b, c = ref.Abar, ref.bbar_r, ref.cbar_y
    lam = np.linalg.eigvals(A)
    slow = float(np.abs(lam.real).min())
    t, y = _step(A, b, c, 12.0 / slow)
    yf = float(ref.dc_gain())
    if not np.isfinite(yf) or abs(yf) < 1e-12:
        return CheckResult(name=REFERENCE_STEP, status="inconclusive", margin=float("nan"),
                           numbers={"dc_gain": yf}, method="exact step response of (8)",
                           detail=f"the reference model's DC gain is {yf:.3g}: no step to "
                                  "judge (see the DC-gain check)")
    yn = y / yf
    over = max(0.0, float(yn.max()) - 1.0)
    under = max(0.0, -float(yn.min()))
    out = np.flatnonzero(np.abs(yn - 1.0) > 0.02)
    settle = float(t[out[-1] + 1]) if out.size and out[-1] + 1 < t.size else (
        float("nan") if out.size else 0.0)

    def rhp(sys) -> list[complex]:
        z = np.asarray(control.zeros(sys) if hasattr(control, "zeros") else sys.zeros())
        return sorted((complex(v) for v in z if v.real > 1e-9 * max(1.0, abs(v))),
                      key=lambda v: v.real)

    z_ref = rhp(control.ss(A, b.reshape(-1, 1), c.reshape(1, -1), 0))
    m = design.model
    z_model = rhp(control.ss(m.A, m.B[:, :1], design.C_meas[:1], 0))
    added = [z for z in z_ref if not any(abs(z - w) <= 1e-6 * max(1.0, abs(w))
                                         for w in z_model)]
    ok = over <= overshoot_max and under <= undershoot_max
    parts = [f"unit step of y_l/y_c: overshoot {100 * over:.3g} % (at most "
             f"{100 * overshoot_max:g} %), undershoot {100 * under:.3g} % (at most "
             f"{100 * undershoot_max:g} %), 2 % settling {settle:.3g} s"]
    if z_ref:
        parts.append("right-half-plane zeros " + ", ".join(f"{z:.4g}" for z in z_ref)
                     + (f", of which {', '.join(f'{z:.4g}' for z in added)} the controller "
                        "adds" if added else " (all the plant model's)"))
    if not ok:
        parts.append("the plant would be made to follow that: place the controller's zeros "
                     "away from the right half plane and from the dominant poles (slower "
                     "observer poles or real regulator poles), or feed y_c forward instead of "
                     "through the integral of the error")
    return CheckResult(
        name=REFERENCE_STEP, status="holds" if ok else "violated",
        margin=min(overshoot_max - over, undershoot_max - under),
        numbers={"overshoot": over, "undershoot": under, "settling_time": settle,
                 "rhp_zeros": [str(z) for z in z_ref], "rhp_zeros_added": [str(z) for z in added],
                 "rhp_zeros_of_the_model": [str(z) for z in z_model]},
        method="exact step response of (8) (zero-order hold of the step on a grid of 12 "
               "slowest time constants); zeros by python-control", detail="; ".join(parts))


def _from_plant(design, plant, uncertainties):
    """The uncertainties of ``plant`` against the design's model, and its linearisation."""
    if uncertainties is None:
        uncertainties = derive_uncertainties(normal_form(plant), design.model)
    try:
        lin = linearize(plant)
    except AdaugError:  # no equilibrium at the origin, or not differentiable there
        lin = None
    return uncertainties, lin


def design_checks(design, *, plants=None, tracking: bool = True) -> list[CheckResult]:
    """Re-check the matrices of a design that its stability argument relies on.

    In order: ``A_bar`` Hurwitz (eq. (9)), the reference model sampled at ``T`` stable (the
    controller's digital implementation: model and controller under zero-order hold, Schur),
    its DC gain 1 (with ``tracking``),
    ``(A_m, C_meas)`` observable, the sampled error
    observer stable (Schur), ``L`` of (26) Hurwitz when the design has ``u_dc``; then, when
    ``A_bar`` is Hurwitz, ``P`` of (16) (of ``L`` in (26) with ``u_dc``) from SciPy and from
    the LMI, each re-checked as a certificate, and the sampled adaptive loop with the NN
    linearised (:func:`sampled_adaptive_loop`) on the model and on each of ``plants``.
    These are the required design checks of :func:`verify_design`.

    Parameters
    ----------
    design : AugmentedDesign
        The design to re-check (nothing is redesigned).
    plants : mapping of str to LinearSystem or control.StateSpace, optional
        Further linear plants, by name, the sampled adaptive loop is checked on.
    tracking : bool, default True
        The design must follow a constant command: check that the reference model's DC gain
        is 1 (:func:`tracks_command`, after ``A_bar`` Hurwitz). False for a regulator.

    Returns
    -------
    list of CheckResult
        One result per check, in the order above.

    Examples
    --------
    A cart of 1 kg pushed by a force, with a pole-placement controller (regulator poles
    ``-2 +- 1j``, observer poles -30 and -31):

    >>> import sympy as sp
    >>> from adaug.modeling import (LinearNormalForm, Parameter, ParameterSet,
    ...                             from_mechanical, normal_form)
    >>> from adaug.synthesis import LinearController, NNSettings, augmented_design
    >>> from adaug.verify import design_checks
    >>> x, v, a, u, m = sp.symbols("x v a u m")
    >>> cart = from_mechanical(
    ...     "cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - u], input=u,
    ...     input_unit="N", q_units=("m",), outputs=[("x", x)], regulated="x",
    ...     parameters=ParameterSet.of([Parameter(m, 1.0, "kg", "a 1 kg cart")]))
    >>> model = LinearNormalForm.from_normal_form(normal_form(cart))     # y'' = u / (1 kg)
    >>> ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-30, -31])
    >>> design = augmented_design(model, ctl, observer_poles=[-30 + 30j, -30 - 30j],
    ...                           nn=NNSettings(n_hidden=3, n_u=1, n_y=2, gamma_M=0.5,
    ...                                         gamma_N=0.5, k=1.0))
    >>> checks = design_checks(design)
    >>> [c.name for c in checks]
    ['Abar Hurwitz (9)', 'sampled reference model stable (controller at T)',
     'reference model tracks y_c (DC gain 1)',
     "reference model's step response (overshoot, undershoot)", '(A_m, C_meas) observable',
     'sampled reduced-order observer error dynamics stable',
     'P of (16): SciPy solution re-checked', 'P of (16): LMI solution re-checked',
     'sampled adaptive loop (NN linearised) on the model']
    >>> all(c.holds for c in checks)
    True
    >>> round(checks[0].margin, 6)   # the slowest poles of Abar, -2 +- 1j, decay at 2 /s
    2.0
    """
    ref = design.reference
    out = [_named(hurwitz(ref.Abar), "Abar Hurwitz (9)")]
    if ref.hurwitz:
        out.append(_named(schur(design.sampled.Abar_d), SAMPLED_REFERENCE))
    if tracking and ref.hurwitz:
        out.append(tracks_command(design))
        out.append(reference_step(design))
    names = [f"xi{i + 1}" for i in range(design.model.r)] + [
        f"z{j + 1}" for j in range(design.model.m - design.model.r)]
    out.append(_named(observable(design.model.A, design.C_meas, state_names=names),
                      "(A_m, C_meas) observable"))
    out.append(_named(schur(design.observer.error_matrix),
                      f"sampled {design.observer.kind} observer error dynamics stable"))
    if design.compensator is not None:
        out.append(_named(hurwitz(design.compensator.L), "L of (26) Hurwitz (u_dc)"))
    if ref.hurwitz:
        eq = "(16)" if design.compensator is None else "(26)"
        sol = lyapunov_lmi(design.A_error, design.Q, coordinates=design.coordinates)
        out.append(_named(sol.check_scipy, f"P of {eq}: SciPy solution re-checked"))
        out.append(_named(sol.check_lmi, f"P of {eq}: {LMI_CROSS_CHECK}"))
        out.append(sampled_adaptive_loop(design))
        for nm, pl in dict(plants or {}).items():
            out.append(sampled_adaptive_loop(design, plant=pl, plant_name=nm))
    return out


def gamma1_tolerance(design) -> CheckResult | None:
    """The largest ``gamma_1`` of Assumption 3 that the error dynamics tolerate.

    :func:`~adaug.verify.max_gamma1_bounded_real` on the error dynamics (14) (or
    (25) with ``u_dc``): ``A_error`` and the input ``B`` of ``Delta_2``.

    Parameters
    ----------
    design : AugmentedDesign
        The design.

    Returns
    -------
    CheckResult or None
        Named ``"gamma_1 tolerated by (14) (bounded-real lemma)"`` (``(25)`` with ``u_dc``),
        with ``numbers["gamma1_lmi"]`` the certified value (units of ``Delta_2`` per unit of
        ``E``); None when ``A_bar`` is not Hurwitz or ``Delta_2`` has no input (``m = r``).
    """
    ref = design.reference
    if not ref.hurwitz or ref.B_unmatched.shape[1] == 0:
        return None
    g = max_gamma1_bounded_real(design.A_error, design.B_error_unmatched)
    eq = "(14)" if design.compensator is None else "(25)"
    return _named(g.check, f"gamma_1 tolerated by {eq} (bounded-real lemma)")


@dataclass(frozen=True)
class Verification:
    """Every check of a design, each with whether it is required to pass.

    Returned by :func:`verify_design`. Iterating yields ``(check, required)`` pairs;
    ``len()`` is the number of checks.

    Parameters
    ----------
    name : str
        Label of the verification (the design's name by default in :func:`verify_design`).
    checks : tuple of CheckResult
        The checks, in the order they ran.
    required : tuple of bool
        For each check, whether it must hold (``False``: informational).
    advice : tuple of str, default ()
        For each check, what to try when it does not hold (empty when it holds); default
        :func:`advice_for` of each check.

    Raises
    ------
    ValueError
        When ``checks`` and ``required`` differ in length.

    Examples
    --------
    >>> from adaug.verify import CheckResult, Verification
    >>> stable = CheckResult("Abar Hurwitz (9)", "holds", margin=2.0)
    >>> phase = CheckResult("minimum phase (zero dynamics)", "violated", margin=-0.5)
    >>> ver = Verification("demo", checks=(stable, phase), required=(True, False))
    >>> ver.all_required_hold, ver.failed      # the violated check is informational
    (True, ())
    >>> [(c.name, req) for c, req in ver]
    [('Abar Hurwitz (9)', True), ('minimum phase (zero dynamics)', False)]
    >>> strict = Verification("demo", checks=(stable, phase), required=(True, True))
    >>> strict.all_required_hold, strict.failed
    (False, ('minimum phase (zero dynamics)',))
    >>> strict.to_json()["all_required_hold"]
    False
    """

    name: str
    checks: tuple[CheckResult, ...]
    required: tuple[bool, ...]
    advice: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if len(self.checks) != len(self.required):
            raise ValueError("checks and required must have the same length")
        if not self.advice:
            object.__setattr__(self, "advice", tuple(advice_for(c) for c in self.checks))
        elif len(self.advice) != len(self.checks):
            raise ValueError("advice must have one entry per check")

    def __str__(self) -> str:
        return self.text()

    def _repr_html_(self) -> str:
        rows = "".join(
            f"<tr><td>{html.escape(c.name)}{'' if req else ' (info)'}</td>"
            f"<td>{html.escape(c.status)}</td><td>{c.margin:.4g}</td>"
            f"<td>{html.escape(a)}</td></tr>" for (c, req), a in zip(self, self.advice,
                                                                      strict=True))
        verdict = ("all required checks hold" if not self.failed else
                   "NOT all required checks hold: " + "; ".join(self.failed))
        return (f"<p><b>verify {html.escape(self.name)}</b>: {html.escape(verdict)}</p>"
                "<table><tr><th>check</th><th>status</th><th>margin</th><th>what to try"
                f"</th></tr>{rows}</table>")

    def to_pandas(self):
        """The checks as a ``pandas.DataFrame``: one row per check.

        Returns
        -------
        pandas.DataFrame
            Columns ``check``, ``status``, ``margin``, ``required``, ``method``, ``advice``.

        Raises
        ------
        ExportError
            pandas is not installed (``pip install pandas``).
        """
        try:
            import pandas as pd  # optional: not a dependency of adaug
        except ImportError as exc:
            raise ExportError("Verification.to_pandas needs pandas: pip install pandas") from exc
        return pd.DataFrame([{"check": c.name, "status": c.status, "margin": c.margin,
                              "required": req, "method": c.method, "advice": a}
                             for (c, req), a in zip(self, self.advice, strict=True)])

    def __iter__(self) -> Iterator[tuple[CheckResult, bool]]:
        return iter(zip(self.checks, self.required, strict=True))

    def __len__(self) -> int:
        return len(self.checks)

    @property
    def all_required_hold(self) -> bool:
        """Whether every required check holds (informational ones do not count)."""
        return all(c.holds for c, req in self if req)

    @property
    def failed(self) -> tuple[str, ...]:
        """Names of the required checks that do not hold."""
        return tuple(c.name for c, req in self if req and not c.holds)

    def by_name(self) -> dict[str, CheckResult]:
        """The checks keyed by their names.

        Returns
        -------
        dict of str to CheckResult
            In the order of the checks (a later check of the same name would win).
        """
        return {c.name: c for c in self.checks}

    def to_json(self) -> dict:
        """A JSON-serialisable dict (the CLI's ``adaug verify --json``).

        Returns
        -------
        dict
            ``name``, ``all_required_hold`` and ``checks``: each check's
            :meth:`CheckResult.to_json` with a ``required`` flag.
        """
        return {"name": self.name, "all_required_hold": self.all_required_hold,
                "checks": [c.to_json() | {"required": req, "advice": a}
                           for (c, req), a in zip(self, self.advice, strict=True)]}

    def text(self) -> str:
        """A table: check, status, margin, method; then the verdict.

        Returns
        -------
        str
            One line per check (informational ones tagged ``(info)``, names and methods
            truncated to fit), then ``all required checks hold`` or the failed checks, then
            what to try for each check that does not hold.
        """
        lines = [f"verify {self.name}", f"{'check':58s} {'status':13s} {'margin':>11s}  method"]
        for c, req in self:
            m = f"{c.margin:11.4g}" if np.isfinite(c.margin) else f"{'-':>11s}"
            tag = "" if req else " (info)"
            lines.append(f"{(c.name + tag)[:58]:58s} {c.status:13s} {m}  {c.method[:60]}")
        lines.append("all required checks hold" if not self.failed else
                     "NOT all required checks hold: " + "; ".join(self.failed))
        for (c, req), a in zip(self, self.advice, strict=True):
            if a and not c.holds:
                lines.append(f"  {'' if req else '(info) '}{c.name}: {a}")
        return "\n".join(lines)


def verify_design(design, plant=None, *, region=None, uncertainties=None, plants=None,
                  ultimate: Mapping[str, float] | None = None,
                  name: str | None = None, tracking: bool = True) -> Verification:
    """Every check of a design: the entry point of verification.

    Required: the design checks (:func:`design_checks`) but the SDP cross-check of ``P``
    (the design uses SciPy's ``P``, whose certificate is required), and with ``uncertainties``: the
    relative degree on ``Omega`` (:func:`relative_degree_on_region`), Assumptions 1 and 2
    (condition (17)), the ``gamma_1`` the error dynamics tolerate (:func:`gamma1_tolerance`)
    and Assumption 3 at 0.9 of it (a finite ``gamma_2``). Without ``uncertainties`` the
    ``gamma_1`` tolerance is still checked. Informational: the SDP cross-check, the ultimate
    bound and minimum phase (the approach allows non-minimum-phase plants when the model
    captures the zeros). "All required checks hold" therefore does not say that the error is
    ultimately bounded: that is the informational ultimate-bound check, which also needs
    ``lambda_min(Q) > 2 ||P B|| gamma_1`` and depends on constants of Theorem 1 that are not
    known (``ultimate``).

    Parameters
    ----------
    design : AugmentedDesign
        The design to verify.
    plant : SymbolicPlant, optional
        The plant the design is for (its nonlinear equations). Its uncertainties against the
        design's model are derived (:func:`adaug.modeling.uncertainties` of its
        :func:`~adaug.modeling.normal_form`), and the sampled adaptive loop is also checked
        on its linearisation at the origin (when it has one). Without ``region`` the
        assumption checks are reported as not checked.
    region : mapping of str to (lo, hi), optional
        ``Omega`` of the assumption checks, by variable name (the plant's states and ``u``),
        in their units.
    uncertainties : Uncertainties, optional
        ``Delta_1``, ``Delta_2`` of the plant against the design's model, when you have them
        in internal coordinates of your own (the paper's cases do); instead of deriving them
        from ``plant``.
    plants : mapping of str to LinearSystem or control.StateSpace, optional
        Linear plants, by name, the sampled adaptive loop is also checked on (e.g. an
        identified model).
    ultimate : mapping of str to float, optional
        ``M_bar``, ``eps_star``, ``y_c_max`` of :func:`~adaug.verify.ultimate_bound`
        (informational); default ``UNIT_ULTIMATE`` (1, 0, 1): whether a bound exists does not
        depend on them, its size does.
    name : str, optional
        Label (default the design's name).
    tracking : bool, default True
        Require the reference model's DC gain to be 1 (:func:`tracks_command`); False for a
        regulator.

    Returns
    -------
    Verification
        The checks in the order above, each marked required or informational.

    Raises
    ------
    ModelError
        When ``plant`` has no normal form of the design's relative degree (its uncertainties
        against the model cannot be formed).

    Examples
    --------
    A cart of 1 kg pushed by a force, with a pole-placement controller, checked against the
    plant it was modelled from:

    >>> import sympy as sp
    >>> from adaug.modeling import (LinearNormalForm, Parameter, ParameterSet,
    ...                             from_mechanical, normal_form)
    >>> from adaug.synthesis import LinearController, NNSettings, augmented_design
    >>> from adaug.verify import verify_design
    >>> x, v, a, u, m = sp.symbols("x v a u m")
    >>> cart = from_mechanical(
    ...     "cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - u], input=u,
    ...     input_unit="N", q_units=("m",), outputs=[("x", x)], regulated="x",
    ...     parameters=ParameterSet.of([Parameter(m, 1.0, "kg", "a 1 kg cart")]))
    >>> model = LinearNormalForm.from_normal_form(normal_form(cart))     # y'' = u / (1 kg)
    >>> ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-30, -31])
    >>> design = augmented_design(model, ctl, observer_poles=[-30 + 30j, -30 - 30j],
    ...                           nn=NNSettings(n_hidden=3, n_u=1, n_y=2, gamma_M=0.5,
    ...                                         gamma_N=0.5, k=1.0))
    >>> omega = {"x": (-1, 1), "v": (-5, 5), "u": (-10, 10)}
    >>> ver = verify_design(design, cart, region=omega)
    >>> ver.all_required_hold
    True
    >>> [c.name for c, required in ver if not required]
    ['P of (16): LMI solution re-checked', 'ultimate bound (Lyapunov, sigma-modification)',
     'minimum phase (zero dynamics)']

    A real cart of 0.2 kg has ``dh/du = 5`` per kg where the model has ``b = 1``: condition
    (17), ``|dh/du| / 2 < |b|``, fails by ``1 - 5 / 2``; and the sampled adaptive loop on
    that cart's linearisation is unstable at the design's ``q_scale``. The report says what to
    try for each:

    >>> ver = verify_design(design, cart.with_values(m=0.2), region=omega)
    >>> ver.failed
    ('sampled adaptive loop (NN linearised) on the cart linearised at the origin',
     'assumption 2 (condition (17))')
    >>> a2 = ver.by_name()["assumption 2 (condition (17))"]
    >>> a2.status, round(a2.margin, 6)
    ('violated', -1.5)
    >>> print(ver.text().splitlines()[-1])
      assumption 2 (condition (17)): condition (17) fails: the model's b must exceed ...
    """
    plants = dict(plants or {})
    if plant is not None:
        uncertainties, lin = _from_plant(design, plant, uncertainties)
        if lin is not None:
            plants.setdefault(f"{plant.name} linearised at the origin", lin)
    # the design's P is SciPy's; the SDP's P is an independent cross-check of it, which an
    # interior-point solver may fail on an ill-conditioned P: informational
    checks: list[tuple[CheckResult, bool]] = [
        (c, not c.name.endswith(LMI_CROSS_CHECK))
        for c in design_checks(design, plants=plants, tracking=tracking)]
    tol = gamma1_tolerance(design)
    gmax = None if tol is None else float(tol.numbers.get("gamma1_lmi", float("nan")))
    use_g1 = 0.9 * gmax if (gmax is not None and np.isfinite(gmax) and gmax > 0) else None
    a3 = None
    if uncertainties is not None and region is None:
        checks.append((CheckResult(
            name="assumptions not checked (no region Omega)", status="inconclusive",
            margin=float("nan"), method="-",
            detail="Assumptions 1-3, condition (17) and the relative degree on Omega need the "
                   "region the loop operates in"), True))
        uncertainties = None
    if uncertainties is not None:
        nf = uncertainties.truth
        checks.append((relative_degree_on_region(nf, region), True))
        checks += [(assumption1(uncertainties, region), True),
                   (assumption2(uncertainties, design.model.b, region), True)]
        if tol is not None:
            checks.append((tol, True))
        a3 = assumption3(uncertainties, region, gamma1=use_g1)
        if use_g1 is not None:
            a3 = CheckResult(name=a3.name + f", gamma_1 = 0.9 gamma_1,max = {use_g1:.4g}",
                             status=a3.status, margin=a3.margin,
                             numbers=a3.numbers | {"gamma1_max": gmax}, method=a3.method,
                             detail=a3.detail + f"; gamma_1,max = {gmax:.4g} from the "
                             "bounded-real lemma on the error dynamics")
        checks.append((a3, True))
    elif tol is not None:
        checks.append((tol, True))
    # whether an ultimate bound exists (lambda_min(Q) > 2 ||P B|| gamma_1) does not depend on
    # the constants of Theorem 1, only its size does: evaluated always, with unit constants
    # when none are given
    ultimate = dict(UNIT_ULTIMATE if ultimate is None else ultimate)
    if ultimate:
        g2 = a3.numbers.get("gamma2", 0.0) if (a3 is not None and use_g1 is not None) else 0.0
        checks.append((ultimate_bound(
            design, M_bar=float(ultimate["M_bar"]), eps_star=float(ultimate["eps_star"]),
            y_c_max=float(ultimate["y_c_max"]), gamma1=(use_g1 or 0.0) if a3 else 0.0,
            gamma2=float(g2) if np.isfinite(float(g2)) else 0.0), False))
    if uncertainties is not None:
        checks.append((minimum_phase(uncertainties.truth), False))
    return Verification(name or design.name, tuple(c for c, _ in checks),
                        tuple(r for _, r in checks))
