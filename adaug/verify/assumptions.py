"""The paper's standing assumptions, checked: Assumption 1, condition (17), Assumption 3.

Region mapping. A case states ``Omega`` as a box in its ORIGINAL states and input
(``{"theta": (lo, hi), ...}``). The uncertainties live in the normal coordinates
``(xi, z)``; the image of the box under ``x -> (xi, z)`` is in general not a box (for the
pendulum ``z2 = 4 thetadot / 3 + xdot cos(theta) / l_p``). So every quantity is bounded over
the original box, exactly: the normal coordinates are replaced by the forward maps
``xi(x)``, ``z(x)`` of :class:`~adaug.modeling.normal_form.NormalForm` (parameters
substituted) before the interval branch-and-bound runs (:func:`in_original_coordinates`).

Norms are Euclidean throughout.
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import cvxpy as cp
import numpy as np
import sympy as sp

from adaug.errors import DimensionError, ModelError
from adaug.modeling.normal_form import NormalForm
from adaug.modeling.symbolic import is_identically_zero
from adaug.modeling.uncertainty import Uncertainties
from adaug.verify.interval import Bound, maximize, minimize
from adaug.verify.lyapunov import common_lyapunov, hurwitz, lyapunov_lmi, solve_sdp
from adaug.verify.result import CheckResult

Box = Mapping[sp.Symbol, tuple[float, float]]
_IB = "interval branch-and-bound (python-flint arb), sampled + L-BFGS-B witness"


def _w(b: Bound) -> dict[str, float]:
    return {str(k): v for k, v in b.witness.items()}


def _bound_numbers(b: Bound) -> dict[str, Any]:
    return {"lower": b.lower, "upper": b.upper, "status": b.status,
            "boxes_used": b.boxes_used, "witness": _w(b)}


# region mapping ---------------------------------------------------------------------------
def in_original_coordinates(nf: NormalForm, exprs: Sequence[sp.Expr],
                            region: Mapping[str, tuple[float, float]]
                            ) -> tuple[list[sp.Expr], dict[sp.Symbol, tuple[float, float]]]:
    """Compose expressions in ``(xi, z, u)`` with the maps ``x -> (xi, z)``.

    Parameters
    ----------
    nf : NormalForm
        The truth's normal form (its ``xi_map``, ``z_map`` are functions of the states).
    exprs : sequence of sympy.Expr
        In the normal coordinates and the input (parameters may still be symbolic).
    region : dict of str to (lo, hi)
        ``Omega`` by original state / input name.

    Returns
    -------
    (list of sympy.Expr, dict)
        The composed expressions (parameter values substituted) and the box over the
        original symbols they depend on.

    Raises
    ------
    ModelError
        When a state or input that the expressions depend on has no interval in ``region``.
    """
    plant = nf.plant
    sub = {s: plant.subs_values(m) for s, m in
           zip(nf.xi_symbols + nf.z_symbols, nf.xi_map + nf.z_map, strict=True)}
    out = [plant.subs_values(sp.sympify(e)).xreplace(sub) for e in exprs]
    by_name = {str(s): s for s in plant.states + (plant.input,)}
    free = set().union(*(e.free_symbols for e in out)) if out else set()
    unknown = sorted(str(s) for s in free if str(s) not in by_name)
    if unknown:
        raise ModelError(f"after substituting parameter values and the normal-form maps, "
                         f"symbols {unknown} remain; they are neither states nor the input")
    missing = sorted(str(s) for s in free if str(s) not in region)
    if missing:
        raise ModelError(f"the region Omega has no interval for {missing}; it covers "
                         f"{sorted(region)}. Add intervals for them")
    box = {by_name[k]: (float(v[0]), float(v[1])) for k, v in region.items()
           if k in by_name and by_name[k] in free}
    return out, box


# Assumption 1 -----------------------------------------------------------------------------
def assumption1(unc: Uncertainties, region: Mapping[str, tuple[float, float]] | None = None,
                *, max_vertices: int = 1024) -> CheckResult:
    """Assumption 1: ``z2' = f2(0, z2, 0)`` exponentially stable.

    The Jacobian ``J = d f2 / d z2`` at 0 (parameters substituted) must be Hurwitz and carry a
    Lyapunov certificate ``J^T P + P J + I = 0`` (re-checked). Where ``f2(0, z2, 0)`` is
    linear in ``z2`` this proves global exponential stability: status ``holds``. Otherwise it
    proves local exponential stability only, and the status is ``inconclusive`` (global
    stability of the nonlinear ``f2``, and its global Lipschitz constant, are not checked).
    With no unmodelled dynamics (``z2`` empty) the assumption holds trivially.

    Regional test (nonlinear ``f2``, ``region`` given, every ``z2`` coordinate one original
    state): the entries of ``J(z2)`` are enclosed over the box of ``z2`` by interval
    branch-and-bound, and a common quadratic Lyapunov function is sought for the vertices of
    that interval matrix (:func:`~adaug.verify.common_lyapunov`). By the mean-value
    theorem ``f2(0, z2, 0) = (int_0^1 J(s z2) ds) z2`` with the integral in the hull, so a
    certificate proves exponential decay on every sublevel set of ``V = z2^T P z2`` inside
    the box. Reported in ``numbers["regional"]``; the status stays ``inconclusive`` (the
    assumption is global).

    Parameters
    ----------
    unc : Uncertainties
        The plant against its model (:func:`adaug.modeling.uncertainties`); its ``f2`` and
        ``z2`` are read.
    region : dict of str to (lo, hi), optional
        ``Omega`` by original state / input name, for the regional test only.
    max_vertices : int
        The regional test is not run when the Jacobian enclosure has more vertices than
        this. Default 1024.

    Returns
    -------
    CheckResult
        ``holds`` (``z2`` empty, or ``f2(0, z2, 0)`` linear and certified), ``violated``
        (``z2 = 0`` is not an equilibrium, or the Jacobian at 0 has an eigenvalue provably
        right of the imaginary axis) or ``inconclusive``. ``margin``: ``-max Re`` of the
        Jacobian's eigenvalues (1/s; ``inf`` without ``z2``, NaN without an equilibrium).
    """
    name = "assumption 1 (unmodelled dynamics z2' = f2(0, z2, 0))"
    if not unc.z2:
        return CheckResult(name=name, status="holds", margin=float("inf"),
                           numbers={"n_z2": 0}, method="structure",
                           detail="no unmodelled internal dynamics (z2 is empty, m = n): "
                                  "Assumption 1 holds trivially")
    plant = unc.truth.plant
    zero = {s: 0 for s in unc.xi + unc.z1}
    f20 = sp.Matrix(plant.subs_values(unc.f2)).xreplace(zero)
    z2 = sp.Matrix(unc.z2)
    at0 = {s: 0 for s in unc.z2}
    Jsym = f20.jacobian(z2)
    J = np.array(Jsym.xreplace(at0).evalf(), dtype=float)
    f_at0 = np.array(f20.xreplace(at0).evalf(), dtype=float).reshape(-1)
    linear = all(is_identically_zero(e) for e in (f20 - Jsym.xreplace(at0) * z2))
    hw = hurwitz(J)
    cert = None
    if hw.status == "holds":
        cert = lyapunov_lmi(J, np.eye(J.shape[0])).check_scipy
    numbers = {"n_z2": len(unc.z2), "jacobian_eigenvalues": hw.numbers["eigenvalues"],
               "max_real_part": hw.numbers["max_real_part"], "linear_in_z2": linear,
               "f2_at_0": f_at0, "lyapunov": cert.numbers if cert else None}
    eig = ", ".join(f"{z:.4g}" for z in hw.numbers["eigenvalues"])
    if np.max(np.abs(f_at0)) > 1e-12:
        return CheckResult(name=name, status="violated", margin=float("nan"), numbers=numbers,
                           method="equilibrium test",
                           detail=f"z2 = 0 is not an equilibrium: f2(0, 0, 0) = {f_at0}")
    ok = hw.status == "holds" and cert is not None and cert.status == "holds"
    regional = None
    if ok and not linear and region is not None:
        regional = _regional_ldi(unc, f20, Jsym, region, max_vertices)
        numbers["regional"] = regional
    if hw.status == "violated":
        status, detail = "violated", (f"the Jacobian of f2(0, z2, 0) at 0 has eigenvalues {eig}"
                                      "; z2 = 0 is not exponentially stable")
    elif ok and linear:
        status, detail = "holds", (f"f2(0, z2, 0) is linear in z2, Hurwitz (eigenvalues {eig})"
                                   " with a re-checked Lyapunov certificate: globally "
                                   "exponentially stable")
    elif ok:
        status, detail = "inconclusive", (
            f"locally exponentially stable (Jacobian at 0 Hurwitz, eigenvalues {eig}, "
            "re-checked Lyapunov certificate); f2 is nonlinear in z2, so global exponential "
            "stability is not proved")
        if regional is not None:
            detail += f". Regional test: {regional['detail']}"
    else:
        status, detail = "inconclusive", f"Jacobian eigenvalues {eig}: {hw.detail}"
    return CheckResult(name=name, status=status, margin=hw.margin, numbers=numbers,
                       method="Jacobian eigenvalues + Lyapunov certificate (float64, re-checked)",
                       detail=detail)


def _regional_ldi(unc, f20, Jsym, region, max_vertices) -> dict[str, Any]:
    """Jacobian enclosure of f2(0, z2, 0) over the box of z2 and a common Lyapunov function."""
    nf = unc.truth
    maps = dict(zip(nf.z_symbols, nf.z_map, strict=True))
    box = {}
    for s in unc.z2:
        m = sp.sympify(maps[s])
        if not (m.is_Symbol and str(m) in region):
            return {"status": "not run", "detail": f"z2 coordinate {s} = {m} is not one state "
                    "with an interval in Omega, so its box is unknown"}
        box[s] = tuple(map(float, region[str(m)]))
    k = len(unc.z2)
    lo, hi = np.zeros((k, k)), np.zeros((k, k))
    used = 0
    for i in range(k):
        for j in range(k):
            e = Jsym[i, j]
            if not e.free_symbols:
                lo[i, j] = hi[i, j] = float(e)
                continue
            sub = {s: box[s] for s in e.free_symbols}
            top = maximize(e, sub, tol=1e-6, rtol=1e-6, max_boxes=5000)
            bot = minimize(e, sub, tol=1e-6, rtol=1e-6, max_boxes=5000)
            hi[i, j], lo[i, j] = top.upper, bot.lower
            used += top.boxes_used + bot.boxes_used
    free = [(i, j) for i in range(k) for j in range(k) if hi[i, j] > lo[i, j]]
    out: dict[str, Any] = {"box": {str(s): v for s, v in box.items()}, "jacobian_lo": lo,
                           "jacobian_hi": hi, "boxes_used": used}
    unstable_diag = [f"J[{i},{i}] <= {hi[i, i]:.4g}" for i in range(k) if hi[i, i] > 0]
    if 2 ** len(free) > max_vertices:
        out.update(status="not run", detail=f"2^{len(free)} vertices exceed max_vertices")
        return out
    verts = []
    for choice in itertools.product((0, 1), repeat=len(free)):
        V = lo.copy()
        for (i, j), c in zip(free, choice, strict=True):
            V[i, j] = hi[i, j] if c else lo[i, j]
        verts.append(V)
    res, _ = common_lyapunov(verts)
    out.update(status=res.status, vertices=len(verts), lyapunov=res.numbers)
    if res.status == "holds":
        out["detail"] = (f"a common quadratic Lyapunov function certifies the {len(verts)} "
                         f"vertices of the Jacobian enclosure over {out['box']}: exponentially "
                         "stable on every sublevel set of V inside that box")
    else:
        extra = (f"; diagonal entries reach positive values ({', '.join(unstable_diag)}): "
                 "negative damping somewhere in the box") if unstable_diag else ""
        out["detail"] = (f"no common quadratic Lyapunov function for the {len(verts)} vertices "
                         f"of the Jacobian enclosure over the box{extra}")
    return out


# Assumption 2 -----------------------------------------------------------------------------
def condition17(dh_du: sp.Expr, b: float, box: Box, *, tol: float = 1e-6,
                rtol: float = 1e-6, max_boxes: int = 20000, seed: int = 0) -> CheckResult:
    """Condition (17): ``sign(dh/du) = sign(b)`` and ``|dh/du| / 2 < |b|`` over a box.

    ``dh/du`` is bracketed over the box (states and input) by interval branch-and-bound: its
    rigorous range ``[g_lo, g_hi]`` and the values attained at the sampled/optimised witness
    points.

    Parameters
    ----------
    dh_du : sympy.Expr
        In the box symbols, parameter values substituted (units of ``y^(r)`` per unit input).
    b : float
        The model's high-frequency gain (eq. (3)); non-zero.
    box : dict of sympy.Symbol to (lo, hi)
        The region, in the symbols of ``dh_du``.
    tol, rtol, max_boxes, seed : float, float, int, int
        Passed to :func:`~adaug.verify.maximize` and
        :func:`~adaug.verify.minimize`.

    Returns
    -------
    CheckResult
        ``margin = min(|b| - max|dh/du| / 2, min sign(b) dh/du)`` from the rigorous bounds
        (units of ``dh/du``); ``numbers`` hold both parts, the rigorous and attained ranges,
        witnesses and boxes used. ``holds`` when the rigorous margin is positive,
        ``violated`` when a witness point violates (17), else ``inconclusive``.

    Raises
    ------
    ModelError
        When ``b`` is zero or not finite (condition (17) needs ``0 < |b| < inf``).
    """
    b = float(b)
    if not np.isfinite(b) or b == 0.0:
        raise ModelError(f"condition (17) needs 0 < |b| < inf; got b = {b}")
    kw = {"tol": tol, "rtol": rtol, "max_boxes": max_boxes, "seed": seed}
    hi = maximize(dh_du, box, **kw)
    lo = minimize(dh_du, box, **kw)
    s = np.sign(b)
    # rigorous: g in [lo.lower, hi.upper]; attained: g(w) >= hi.lower, g(w') <= lo.upper
    max_abs_rig = max(hi.upper, -lo.lower)
    max_abs_att = max(hi.lower, -lo.upper)
    sign_rig = lo.lower if s > 0 else -hi.upper
    sign_att = lo.upper if s > 0 else -hi.lower
    size_rig = abs(b) - max_abs_rig / 2
    size_att = abs(b) - max_abs_att / 2
    margin = min(size_rig, sign_rig)
    att = min(size_att, sign_att)
    numbers = {"b": b, "dh_du_max": _bound_numbers(hi), "dh_du_min": _bound_numbers(lo),
               "max_abs_dh_du_over_2": max_abs_rig / 2, "size_margin": size_rig,
               "sign_margin": sign_rig, "size_margin_attained": size_att,
               "sign_margin_attained": sign_att, "margin_attained": att,
               "boxes_used": hi.boxes_used + lo.boxes_used}
    rng = f"dh/du in [{lo.lower:.6g}, {hi.upper:.6g}] (attained [{lo.upper:.6g}, {hi.lower:.6g}])"
    if np.isfinite(margin) and margin > 0:
        status = "holds"
        detail = f"{rng}; |dh/du|/2 <= {max_abs_rig / 2:.6g} < |b| = {abs(b):.6g}, same sign"
    elif att < 0:
        status = "violated"
        why = (f"|dh/du|/2 reaches {max_abs_att / 2:.6g} >= |b| = {abs(b):.6g}"
               if size_att < 0 else "dh/du takes the sign opposite to b (control reversal)")
        detail = f"{rng}; {why}"
    else:
        status = "inconclusive"
        detail = (f"{rng}; the rigorous margin {margin:.3g} is not positive but no point "
                  f"violates (17) (attained margin {att:.3g}); refine (max_boxes, tol)")
    return CheckResult(name="assumption 2 (condition (17))", status=status, margin=margin,
                       numbers=numbers, method=_IB, detail=detail)


def contraction_multi_input(b, dh_du_lo, dh_du_hi, *, samples: Sequence[Any] = (),
                            max_vertices: int = 4096) -> CheckResult:
    """Assumption 2 for several inputs: ``||I - b^-1 dh/du||_2 < 1`` over an interval matrix.

    ``sigma_max(I - b^-1 G)`` is convex in ``G``, so its maximum over the interval matrix
    ``[dh_du_lo, dh_du_hi]`` (the rigorous enclosure of ``dh/du`` over ``Omega``) is attained
    at a vertex. The worst vertex is found as a cvxpy problem (``min t`` s.t.
    ``sigma_max(I - b^-1 G_v) <= t`` at every vertex) and re-checked with numpy SVDs; the
    re-checked value decides. For one input this is exactly condition (17):
    ``|1 - g/b| < 1`` iff ``sign g = sign b`` and ``|g| < 2 |b|``.

    Parameters
    ----------
    b : array_like, shape (k, k)
        The model's input matrix, invertible.
    dh_du_lo, dh_du_hi : array_like, shape (k, k)
        Elementwise bounds of ``dh/du`` over ``Omega``.
    samples : sequence of array_like, shape (k, k)
        Values of ``dh/du`` attained at points of ``Omega``; one with
        ``sigma_max >= 1`` proves a violation (vertices of an enclosure do not).
    max_vertices : int
        Refuse interval matrices with more than this many vertices.

    Returns
    -------
    CheckResult
        ``margin = 1 - rho`` with ``rho`` the re-checked largest ``sigma_max`` over the
        vertices (dimensionless): ``holds`` when ``rho < 1`` beyond the rounding allowance,
        ``violated`` when a sample reaches ``sigma_max >= 1``, otherwise ``inconclusive``.

    Raises
    ------
    DimensionError
        On shape mismatch, ``lo > hi``, a singular ``b`` or too many vertices.
    """
    B = np.atleast_2d(np.asarray(b, dtype=float))
    lo = np.atleast_2d(np.asarray(dh_du_lo, dtype=float))
    hi = np.atleast_2d(np.asarray(dh_du_hi, dtype=float))
    k = B.shape[0]
    for nm, M in (("b", B), ("dh_du_lo", lo), ("dh_du_hi", hi)):
        if M.shape != (k, k):
            raise DimensionError(f"Incompatible dimensions of {nm}; expected ({k}, {k}) but "
                                 f"found {M.shape}")
    if np.any(lo > hi):
        raise DimensionError("dh_du_lo must not exceed dh_du_hi elementwise")
    if np.linalg.cond(B) > 1e12:
        raise DimensionError(f"b is singular or nearly so (cond {np.linalg.cond(B):.2e}); "
                             "the contraction needs b^-1")
    Binv = np.linalg.inv(B)
    free = [(i, j) for i in range(k) for j in range(k) if hi[i, j] > lo[i, j]]
    if 2 ** len(free) > max_vertices:
        raise DimensionError(f"the interval matrix has 2^{len(free)} vertices, more than "
                             f"max_vertices = {max_vertices}; split Omega or raise the limit")
    verts = []
    for choice in itertools.product((0, 1), repeat=len(free)):
        G = lo.copy()
        for (i, j), c in zip(free, choice, strict=True):
            G[i, j] = hi[i, j] if c else lo[i, j]
        verts.append(np.eye(k) - Binv @ G)
    t = cp.Variable()
    prob = cp.Problem(cp.Minimize(t), [cp.sigma_max(M) <= t for M in verts])
    status_sdp = solve_sdp(prob)
    svals = [float(np.linalg.svd(M, compute_uv=False)[0]) for M in verts]
    rho = max(svals)
    worst = int(np.argmax(svals))
    samp = [float(np.linalg.svd(np.eye(k) - Binv @ np.atleast_2d(np.asarray(S, dtype=float)),
                                compute_uv=False)[0]) for S in samples]
    allow = 8 * k * np.finfo(float).eps * (1 + float(np.linalg.norm(Binv, 2))
                                          * float(np.max(np.abs(np.vstack([lo, hi])))))
    numbers = {"rho": rho, "sdp_value": None if t.value is None else float(t.value),
               "sdp_status": status_sdp, "vertices": len(verts),
               "worst_vertex": (np.eye(k) - verts[worst]) @ B if k else None,
               "sample_rho_max": max(samp) if samp else None}
    if rho < 1 - allow:
        status = "holds"
        detail = f"max over {len(verts)} vertices of ||I - b^-1 dh/du||_2 = {rho:.6g} < 1"
    elif samp and max(samp) >= 1 + allow:
        status = "violated"
        detail = f"an attained dh/du gives ||I - b^-1 dh/du||_2 = {max(samp):.6g} >= 1"
    else:
        status = "inconclusive"
        detail = (f"a vertex of the enclosure gives {rho:.6g} >= 1, but no attained value "
                  "violates the contraction; tighten the enclosure (split Omega)")
    return CheckResult(name="assumption 2 (contraction, several inputs)", status=status,
                       margin=1.0 - rho, numbers=numbers,
                       method="vertex enumeration, cvxpy sigma_max re-checked by numpy SVD",
                       detail=detail)


def contraction_over_box(dh_du: sp.Matrix, b, box: Box, *, tol: float = 1e-6,
                         rtol: float = 1e-6, max_boxes: int = 5000, samples: int = 200,
                         seed: int = 0, max_vertices: int = 4096) -> CheckResult:
    """Assumption 2 for several inputs over a box, from a rigorous enclosure of ``dh/du``.

    The enclosure of ``dh/du`` is computed entry by entry (interval branch-and-bound,
    rigorous), then :func:`contraction_multi_input` runs on it, with ``dh/du`` at random
    points of the box as attained samples.

    Parameters
    ----------
    dh_du : sympy.Matrix, shape (k, k)
        In the box symbols, parameter values substituted.
    b : array_like, shape (k, k)
        The model's input matrix, invertible.
    box : dict of sympy.Symbol to (lo, hi)
        The region, in the symbols of ``dh_du``.
    tol, rtol : float
        Tolerances of each entry's branch-and-bound (absolute in units of ``dh/du``,
        relative).
    max_boxes : int
        Budget of each entry's branch-and-bound (one maximum and one minimum per entry).
    samples : int
        Random points of the box where ``dh/du`` is evaluated as attained values.
    seed : int
        Seed of the branch-and-bound and of the random points.
    max_vertices : int
        Passed to :func:`contraction_multi_input`.

    Returns
    -------
    CheckResult
        That of :func:`contraction_multi_input`, its ``numbers`` with ``dh_du_lo``,
        ``dh_du_hi`` (the enclosure) and ``boxes_used``.

    Raises
    ------
    DimensionError
        When ``dh_du`` is not square, or as :func:`contraction_multi_input`.
    """
    G = sp.Matrix(dh_du)
    if G.rows != G.cols:
        raise DimensionError(f"dh_du must be square; found shape {G.shape}")
    kw = {"tol": tol, "rtol": rtol, "max_boxes": max_boxes, "seed": seed}
    lo = np.zeros(G.shape)
    hi = np.zeros(G.shape)
    used = 0
    for i in range(G.rows):
        for j in range(G.cols):
            top, bot = maximize(G[i, j], box, **kw), minimize(G[i, j], box, **kw)
            hi[i, j], lo[i, j] = top.upper, bot.lower
            used += top.boxes_used + bot.boxes_used
    syms = list(box)
    rng = np.random.default_rng(seed)
    fn = sp.lambdify(syms, G, "numpy")
    a = np.array([box[s][0] for s in syms], dtype=float)
    c = np.array([box[s][1] for s in syms], dtype=float)
    pts = a + (c - a) * rng.random((samples, len(syms)))
    attained = [np.asarray(fn(*p), dtype=float) for p in pts]
    r = contraction_multi_input(b, lo, hi, samples=attained, max_vertices=max_vertices)
    return CheckResult(name=r.name, status=r.status, margin=r.margin,
                       numbers=r.numbers | {"dh_du_lo": lo, "dh_du_hi": hi, "boxes_used": used},
                       method=_IB + "; " + r.method, detail=r.detail)


# Assumption 3 -----------------------------------------------------------------------------
def _norm_expr(exprs: Sequence[sp.Expr]) -> sp.Expr:
    return sp.sqrt(sp.Add(*[sp.sympify(e) ** 2 for e in exprs]))


def _sample_points(box: Box, samples: int, seed: int) -> tuple[list[sp.Symbol], np.ndarray]:
    """The box symbols and ``samples`` uniform random points, plus the corners (<= 10 sides)."""
    syms = list(box)
    lo = np.array([box[s][0] for s in syms], dtype=float)
    hi = np.array([box[s][1] for s in syms], dtype=float)
    rng = np.random.default_rng(seed)
    pts = lo + (hi - lo) * rng.random((samples, len(syms)))
    if len(syms) <= 10:  # the corners of Omega, where growth terms peak
        corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))), dtype=float)
        pts = np.vstack([pts, corners])
    return syms, pts


def _sample_norms(delta2: list[sp.Expr], x: list[sp.Expr], syms: list[sp.Symbol],
                  pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``||Delta_2||`` and ``||x||`` at the finite sample points, and the finite mask."""
    samples = pts.shape[0]
    fd = sp.lambdify(syms, delta2, "numpy")
    fx = sp.lambdify(syms, x, "numpy")
    with np.errstate(all="ignore"):
        D = np.array([np.broadcast_to(np.asarray(v, dtype=float), (samples,))
                      for v in fd(*pts.T)])
        X = np.array([np.broadcast_to(np.asarray(v, dtype=float), (samples,))
                      for v in fx(*pts.T)])
    nd = np.linalg.norm(D, axis=0)
    nx = np.linalg.norm(X, axis=0)
    ok = np.isfinite(nd) & np.isfinite(nx)
    return nd[ok], nx[ok], ok


def _sample_lp(nd: np.ndarray, nx: np.ndarray, weight: float) -> tuple[float, float, str]:
    """The LP ``min gamma_1 + weight gamma_2`` over the samples: its ``gamma_1``, the least
    ``gamma_2`` the samples allow with it, and the LP's status."""
    g1v, g2v = cp.Variable(nonneg=True), cp.Variable(nonneg=True)
    scale = max(float(np.max(nd)), 1e-300)
    lp = cp.Problem(cp.Minimize(g1v + weight * g2v),
                    [nd / scale <= g1v * (nx / scale) + g2v / scale])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lp.solve(solver="CLARABEL")
    if g1v.value is None:
        raise ModelError(f"the sample LP for (gamma_1, gamma_2) failed (status {lp.status})")
    lp_g1 = float(g1v.value)
    lp_g2 = float(np.max(nd - lp_g1 * nx))  # re-check: the least gamma_2 for this gamma_1
    return lp_g1, max(lp_g2, 0.0), str(lp.status)


def _tradeoff_curve(nd: np.ndarray, nx: np.ndarray) -> list[tuple[float, float]]:
    """``(gamma_1, least gamma_2)`` from the samples on a grid of 9 ``gamma_1`` from 0 to the
    largest sampled ratio ``||Delta_2|| / ||x||``."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(nx > 0, nd / nx, 0.0)
    g1_hi = float(np.max(ratio))
    grid = np.linspace(0.0, g1_hi, 9)
    return [(float(g), float(max(np.max(nd - g * nx), 0.0))) for g in grid]


def _chosen_gamma1(gamma1: float | None, gamma1_max: float | None, lp_g1: float) -> float:
    """The ``gamma_1`` to certify: the given one, else the LP's, else ``0.9 gamma1_max``."""
    if gamma1 is not None:
        return float(gamma1)
    if gamma1_max is not None and lp_g1 >= gamma1_max:
        return 0.9 * float(gamma1_max)  # the LP's gamma_1 is too large: stay below the limit
    return lp_g1


def _certified_gamma2(delta2: list[sp.Expr], x: list[sp.Expr], box: Box, g1: float,
                      **kw) -> Bound:
    """Branch-and-bound of ``max (||Delta_2|| - g1 ||x||)``, the norms over inner components."""
    wd = [sp.Dummy(f"d{i}") for i in range(len(delta2))]
    wx = [sp.Dummy(f"x{i}") for i in range(len(x))]
    return maximize(_norm_expr(wd) - g1 * _norm_expr(wx), box,
                    inner=dict(zip(wd + wx, delta2 + x, strict=True)), **kw)


def _requirement_margin(g1: float, g2: float, gamma1_max: float | None,
                        gamma2_max: float | None) -> float:
    """The smallest of ``gamma1_max - g1`` and ``gamma2_max - g2`` (``inf`` without either)."""
    margins = []
    if gamma1_max is not None:
        margins.append(float(gamma1_max) - g1)
    if gamma2_max is not None:
        margins.append(float(gamma2_max) - g2)
    return min(margins) if margins else float("inf")


def _assumption3_verdict(b: Bound, g1: float, g2: float, g2_att: float, margin: float,
                         gamma1_max: float | None, gamma2_max: float | None
                         ) -> tuple[str, str]:
    """Status and detail of :func:`unmatched_bound` from the bound and the requirements."""
    pair = f"gamma_1 = {g1:.6g}: gamma_2 = {g2:.6g} certified (>= {g2_att:.6g} needed)"
    if not np.isfinite(b.upper):
        status, detail = "inconclusive", (f"the bound of ||Delta_2|| - {g1:.4g} ||x|| did not "
                                          f"become finite in {b.boxes_used} boxes")
    elif (gamma2_max is not None and g2_att > gamma2_max) or (
            gamma1_max is not None and g1 >= gamma1_max):
        status, detail = "violated", f"{pair}; requirements gamma1_max = {gamma1_max}, " \
                                     f"gamma2_max = {gamma2_max} not met"
    elif margin > 0:
        status, detail = "holds", pair
    else:
        status, detail = "inconclusive", (f"{pair}; the certified gamma_2 exceeds gamma2_max = "
                                          f"{gamma2_max} but no point shows it must")
    if margin > 0 and status == "holds" and b.status != "converged":
        detail += f" (bound {b.status} after {b.boxes_used} boxes: valid, not tight)"
    return status, detail


def unmatched_bound(delta2: Sequence[sp.Expr], x: Sequence[sp.Expr], box: Box, *,
                    gamma1: float | None = None, weight: float = 1.0,
                    gamma1_max: float | None = None, gamma2_max: float | None = None,
                    samples: int = 4000, tol: float = 1e-3, rtol: float = 1e-2,
                    max_boxes: int = 100000, seed: int = 0) -> CheckResult:
    """Assumption 3: ``||Delta_2|| <= gamma_1 ||x|| + gamma_2`` over a box (2-norms).

    ``x`` here is the part of the closed-loop state ``x = (xi, z1, x_c)`` of eq. (12) that
    ``Delta_2`` depends on. ``Delta_2`` does not depend on the controller states ``x_c``, and
    they only add to ``||x||``, so the worst case of ``||Delta_2|| - gamma_1 ||x||`` is at
    ``x_c = 0``: bounding over ``(xi, z1)`` (and ``z2``, which enters ``Delta_2`` but not ``x``)
    is exact for every value of the controller states.

    1. Trade-off from samples (a LOWER bound for any valid pair): the LP
       ``min gamma_1 + weight gamma_2`` s.t. ``||Delta_2(p_i)|| <= gamma_1 ||x(p_i)|| +
       gamma_2``, ``gamma >= 0`` over random points ``p_i`` of the box and its corners
       (cvxpy; its ``gamma_2`` is recomputed from the samples for the LP's ``gamma_1``);
       and for a grid of ``gamma_1`` the least ``gamma_2 = max_i(||Delta_2|| - gamma_1 ||x||)``
       (the LP's solution for fixed ``gamma_1``).
    2. Certificate: for the chosen ``gamma_1`` (given, or the LP's), a rigorous upper bound of
       ``max (||Delta_2|| - gamma_1 ||x||)`` over the box by interval branch-and-bound is a
       valid ``gamma_2`` (clipped at 0).

    Parameters
    ----------
    delta2 : sequence of sympy.Expr
        Components of ``Delta_2`` (eq. (6)) in the box symbols (values substituted).
    x : sequence of sympy.Expr
        The components of ``x`` (expressions of the box symbols).
    box : dict of sympy.Symbol to (lo, hi)
    gamma1 : float, optional
        Certify ``gamma_2`` for this ``gamma_1``; default the LP's ``gamma_1``, or
        ``0.9 gamma1_max`` when that is not below ``gamma1_max``.
    weight : float
        LP weight of ``gamma_2`` against ``gamma_1`` (units of ``||x||``).
    samples : int
        Random points for the LP (the corners are added when the box has <= 10 sides).
    tol, rtol, max_boxes, seed
        Branch-and-bound tolerance on ``gamma_2`` (absolute, relative), budget, seed.
    gamma1_max, gamma2_max : float, optional
        Requirements (e.g. ``gamma1_max`` from
        :func:`~adaug.verify.max_gamma1_bounded_real`): ``holds`` needs
        ``gamma_1 < gamma1_max`` and certified ``gamma_2 <= gamma2_max``.

    Returns
    -------
    CheckResult
        ``numbers``: ``gamma1``, ``gamma2`` (certified), ``gamma2_attained`` (no smaller
        ``gamma_2`` works with this ``gamma_1``), the LP pair, the trade-off curve, boxes
        used. ``margin``: the smallest of ``gamma1_max - gamma1`` and
        ``gamma2_max - gamma2`` over the given requirements (``inf`` without requirements).
        ``violated`` when a witness point needs ``gamma_2 > gamma2_max`` for this
        ``gamma_1`` (the pair fails, not necessarily every pair), or a requested ``gamma1``
        is not below ``gamma1_max``.

    Raises
    ------
    ModelError
        When the sample LP returns no solution, or an expression has a node the interval
        translator does not support.
    """
    name = "assumption 3 (||Delta_2|| <= gamma_1 ||x|| + gamma_2)"
    delta2 = [sp.sympify(e) for e in delta2]
    if not delta2:
        return CheckResult(name=name, status="holds", margin=float("inf"),
                           numbers={"gamma1": 0.0, "gamma2": 0.0, "n_delta2": 0},
                           method="structure",
                           detail="Delta_2 is empty (no modelled internal dynamics): "
                                  "holds with gamma_1 = gamma_2 = 0")
    x = [sp.sympify(e) for e in x]
    syms, pts = _sample_points(box, samples, seed)
    nd, nx, ok = _sample_norms(delta2, x, syms, pts)
    lp_g1, lp_g2, lp_status = _sample_lp(nd, nx, weight)
    curve = _tradeoff_curve(nd, nx)
    g1 = _chosen_gamma1(gamma1, gamma1_max, lp_g1)
    b = _certified_gamma2(delta2, x, box, g1, tol=tol, rtol=rtol, max_boxes=max_boxes,
                          seed=seed)
    g2 = max(b.upper, 0.0)
    g2_att = max(b.lower, 0.0)
    margin = _requirement_margin(g1, g2, gamma1_max, gamma2_max)
    numbers = {"gamma1": g1, "gamma2": g2, "gamma2_attained": g2_att, "lp_gamma1": lp_g1,
               "lp_gamma2": lp_g2, "lp_status": lp_status, "weight": weight,
               "tradeoff_samples": curve, "samples": int(ok.sum()),
               "bound": _bound_numbers(b), "boxes_used": b.boxes_used,
               "gamma1_max": gamma1_max, "gamma2_max": gamma2_max}
    status, detail = _assumption3_verdict(b, g1, g2, g2_att, margin, gamma1_max, gamma2_max)
    return CheckResult(name=name, status=status, margin=margin, numbers=numbers,
                       method="sample LP (cvxpy) + " + _IB, detail=detail)


# minimum phase --------------------------------------------------------------------------
def minimum_phase(nf: NormalForm, *, margin: float = 0.0) -> CheckResult:
    """Test the zero dynamics for minimum phase (``NormalForm.zero_dynamics_eigenvalues``).

    Informational: the method does not require minimum phase, only that non-minimum-phase
    zeros are modelled. ``violated`` here means "not minimum phase". Decided by
    :func:`~adaug.verify.hurwitz` on the Jacobian of the zero dynamics, whose entries are
    taken as accurate to ``ZERO_DYNAMICS_RTOL`` (computed from the parameters): a zero within
    the distance such errors move it of the axis (an integrator in the zero dynamics computed
    as ``-1e-17``) is inconclusive, not minimum phase.

    Parameters
    ----------
    nf : NormalForm
        The plant's normal form (1).
    margin : float
        Required decay rate of the linearised zero dynamics (1/s). Default 0.

    Returns
    -------
    CheckResult
        The Hurwitz test's status and margin; ``numbers["eigenvalues"]`` the zero-dynamics
        eigenvalues. ``holds`` with an infinite margin when there are no zero dynamics
        (``r = n``).
    """
    w = nf.zero_dynamics_eigenvalues()
    if w.size == 0:
        return CheckResult(name="minimum phase (zero dynamics)", status="holds",
                           margin=float("inf"), numbers={"eigenvalues": w},
                           method="structure", detail="no zero dynamics (r = n)")
    J = nf.zero_dynamics_jacobian()
    hw = hurwitz(J, margin=margin, data_rtol=ZERO_DYNAMICS_RTOL * J.shape[0])
    eig = ", ".join(f"{z:.4g}" for z in w)
    near = "; a zero lies within rounding of the axis" if (
        hw.status == "inconclusive" and "rounding" in hw.detail) else ""
    return CheckResult(name="minimum phase (zero dynamics)", status=hw.status,
                       margin=hw.margin, numbers={"eigenvalues": w},
                       method="eigenvalues of the linearised zero dynamics",
                       detail=f"zero-dynamics eigenvalues {eig}{near}")


#: relative accuracy of a zero-dynamics Jacobian computed from the parameters, per state
ZERO_DYNAMICS_RTOL = 16 * float(np.finfo(float).eps)


# cases -----------------------------------------------------------------------------------
def assumption2(unc: Uncertainties, b: float, region: Mapping[str, tuple[float, float]], *,
                tol: float = 1e-6, rtol: float = 1e-6, max_boxes: int = 20000) -> CheckResult:
    """Check condition (17) (Assumption 2, one input) for a plant's ``dh/du`` over ``Omega``.

    ``Omega`` is given in original coordinates (see the module docstring for the mapping);
    ``dh/du`` is composed with the normal-form maps and bounded by :func:`condition17`.

    Parameters
    ----------
    unc : Uncertainties
        The plant against its model; its ``dh_du`` is read.
    b : float
        The model's high-frequency gain (eq. (3)), non-zero.
    region : dict of str to (lo, hi)
        ``Omega`` by original state / input name.
    tol, rtol, max_boxes : float, float, int
        Passed to :func:`condition17`.

    Returns
    -------
    CheckResult
        As :func:`condition17`.

    Raises
    ------
    ModelError
        When ``region`` lacks an interval ``dh/du`` needs, or ``b`` is zero or not finite.
    """
    (g,), box = in_original_coordinates(unc.truth, [unc.dh_du], region)
    return condition17(g, b, box, tol=tol, rtol=rtol, max_boxes=max_boxes)


def assumption3(unc: Uncertainties, region: Mapping[str, tuple[float, float]], *,
                gamma1: float | None = None, **kw) -> CheckResult:
    """Check Assumption 3 for a plant's ``Delta_2`` (eq. (6)) over ``Omega``.

    ``Omega`` is given in original coordinates; ``Delta_2`` and ``x = (xi, z1)`` (normal
    coordinates) are composed with the normal-form maps and bounded by
    :func:`unmatched_bound`.

    Parameters
    ----------
    unc : Uncertainties
        The plant against its model; its ``delta2``, ``xi`` and ``z1`` are read.
    region : dict of str to (lo, hi)
        ``Omega`` by original state / input name.
    gamma1 : float, optional
        Certify ``gamma_2`` for this ``gamma_1`` (see :func:`unmatched_bound`).
    **kw
        Further keywords of :func:`unmatched_bound` (``gamma1_max``, ``gamma2_max``,
        ``weight``, ``samples``, ``tol``, ``rtol``, ``max_boxes``, ``seed``).

    Returns
    -------
    CheckResult
        As :func:`unmatched_bound`; ``holds`` with ``gamma_1 = gamma_2 = 0`` when ``Delta_2``
        is empty.

    Raises
    ------
    ModelError
        When ``region`` lacks an interval the expressions need, or the sample LP fails.
    """
    d2 = list(unc.delta2)
    if not d2:
        return unmatched_bound([], [], {}, gamma1=gamma1)
    exprs, box = in_original_coordinates(unc.truth, d2 + list(unc.xi + unc.z1), region)
    return unmatched_bound(exprs[:len(d2)], exprs[len(d2):], box, gamma1=gamma1, **kw)
