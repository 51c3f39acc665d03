"""Lyapunov certificates (eq. (16)), Hurwitz and observability tests, the bounded-real gamma_1.

Every semidefinite program here is solved with cvxpy (Clarabel) and its answer is re-checked
in float64 as a certificate: the solver status is reported, never trusted. An SDP status of
``"infeasible"`` or ``"inaccurate"`` makes a result inconclusive until the returned matrices
pass the re-check. Eigenvalue tests carry a rounding allowance of ``4 n eps`` times the norms
of the matrices involved (a first-order bound on the error of forming and diagonalising them);
a test inside that allowance is inconclusive, not passed.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import cvxpy as cp
import numpy as np
import scipy.linalg as sla
import scipy.optimize as so

from adaug.errors import DimensionError, NotHurwitzError
from adaug.modeling import balanced
from adaug.modeling.linear import balancing_scale, eigenvalue_allowance, kalman_certifies
from adaug.verify.result import CheckResult
from adaug.verify.spectrum import arb_matrix, enclose_eigenvalues

EPS = float(np.finfo(float).eps)
#: a PBH sigma_min below this (relative, times n) is rounding: the mode is unobservable
PBH_ZERO = 100 * EPS
_SOLVER = "CLARABEL"


def _square(name: str, M, n: int | None = None) -> np.ndarray:
    M = np.asarray(M, dtype=float)
    if M.ndim != 2 or M.shape[0] != M.shape[1] or (n is not None and M.shape[0] != n):
        want = f"({n}, {n})" if n is not None else "a square matrix"
        raise DimensionError(f"Incompatible dimensions of {name}; expected {want} but found "
                             f"{M.shape}")
    if not np.all(np.isfinite(M)):
        raise DimensionError(f"{name} has non-finite entries")
    return M


def solve_sdp(prob: cp.Problem) -> str:
    """Solve an SDP with Clarabel; the status as text (a solver error is a status too)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            prob.solve(solver=_SOLVER)
        return str(prob.status)
    except cp.error.SolverError as exc:
        return f"solver error: {exc}"


def _allowance(n: int, *norms: float) -> float:
    return 4.0 * max(n, 1) * EPS * float(sum(norms))


def check_lyapunov_certificate(A, P, Q, *, margin: float | None = None,
                               sym_tol: float = 1e-10, coordinates=None) -> CheckResult:
    """Re-check that ``P`` certifies ``A^T P + P A + Q <= 0`` with ``P > 0`` (eq. (16)).

    The matrices are taken as exact float64 data and every test is decided on rigorous
    eigenvalue enclosures (ball arithmetic, :func:`enclose_eigenvalues`) of their congruent
    images ``S^T P S``, ``S^T (A^T P + P A) S`` and ``S^T Q S`` by the ``coordinates`` ``S``
    (default the identity). A congruence keeps definiteness, so the conclusion is about ``P``
    itself; it only chooses the coordinates in which the margins are read, e.g. a design's
    physical coordinates, where a badly scaled normal form is well conditioned.

    Parameters
    ----------
    A, P, Q : array_like, shape (n, n)
        ``A`` the (closed-loop) matrix (``A_bar`` of eq. (9)); ``P`` the candidate; ``Q > 0``.
    margin : float, optional
        Slack allowed in the inequality (in the coordinates ``S``): the check passes when
        ``lambda_max(S^T (A^T P + P A + Q) S) <= margin`` with ``margin <
        lambda_min(S^T Q S)``. Default ``1e-6 lambda_min(S^T Q S)``, or the rounding level
        ``4 n eps (2 ||A|| ||P|| + ||Q||)`` (in the coordinates ``S``) when that is larger: a
        solution of the equality (16) sits on the boundary and passes when its residual is
        below that.
    sym_tol : float
        Largest accepted ``||P - P^T||_F / ||P||_F``.
    coordinates : array_like, shape (n, n), optional
        ``S`` (invertible).

    Returns
    -------
    CheckResult
        ``margin`` is the guaranteed decay ``mu = -lambda_max(S^T (A^T P + P A) S)`` (``V' <=
        -mu |S^-1 E|^2`` for ``V = E^T P E``); ``numbers`` hold ``lambda_min_P``,
        ``lambda_max_P``, ``lambda_max_S``, ``lambda_min_Q`` (in the coordinates ``S``),
        ``backward_residual = ||A^T P + P A + Q||_F / (2 ||A||_F ||P||_F + ||Q||_F)``,
        ``cond_P``.

    Raises
    ------
    DimensionError
        When the shapes do not agree.
    """
    A = _square("A", A)
    n = A.shape[0]
    P = _square("P", P, n)
    Q = _square("Q", Q, n)
    S = np.eye(n) if coordinates is None else _square("coordinates", coordinates, n)
    asym = float(np.linalg.norm(P - P.T) / max(np.linalg.norm(P), np.finfo(float).tiny))
    Ps = 0.5 * (P + P.T)
    Qs = 0.5 * (Q + Q.T)

    def congruent(which: str):
        def make(prec: int):
            a, p, q, t = (arb_matrix(M) for M in (A, Ps, Qs, S))
            inner = {"P": p, "Q": q, "L": a.transpose() * p + p * a,
                     "S": a.transpose() * p + p * a + q}[which]
            return t.transpose() * inner * t
        return enclose_eigenvalues(make)

    eP, eQ, eL, eS = (congruent(w) for w in ("P", "Q", "L", "S"))
    resid = float(np.linalg.norm(A.T @ Ps + Ps @ A + Qs) / max(
        2 * np.linalg.norm(A) * np.linalg.norm(Ps) + np.linalg.norm(Qs), np.finfo(float).tiny))
    if not all(e.ok for e in (eP, eQ, eL, eS)):
        return CheckResult(name="Lyapunov certificate (16)", status="inconclusive",
                           margin=float("nan"), numbers={"backward_residual": resid},
                           method=_CERT_METHOD, detail="eigenvalues not isolated at 1024 bits")
    lp_lo, lp_hi = float(eP.real[:, 0].min()), float(eP.real[:, 1].max())
    lq_lo = float(eQ.real[:, 0].min())
    lS_lo, lS_hi = float(eS.real[:, 0].max()), float(eS.real[:, 1].max())
    lL_hi = float(eL.real[:, 1].max())
    if margin is None:
        # a P that solves (16) exactly in float64 still leaves a residual of the order of the
        # rounding of A^T P + P A + Q; demanding less than that would call an exact solution
        # "violated" whenever P is ill-conditioned
        Ai = np.linalg.solve(S, A @ S)
        rounding = 4 * n * EPS * (2 * np.linalg.norm(Ai, 2) * np.linalg.norm(S.T @ Ps @ S, 2)
                                  + np.linalg.norm(S.T @ Qs @ S, 2))
        margin = max(1e-6 * lq_lo, float(rounding))
    mu = -lL_hi
    numbers: dict[str, Any] = {
        "asymmetry": asym, "lambda_min_P": lp_lo, "lambda_max_P": lp_hi,
        "cond_P": lp_hi / lp_lo if lp_lo > 0 else float("inf"),
        "lambda_min_Q": lq_lo, "lambda_max_S": lS_hi, "lambda_max_ATP_PA": lL_hi,
        "backward_residual": resid, "margin_requested": margin,
        "precision_bits": max(e.precision for e in (eP, eQ, eL, eS)),
    }
    problems = []
    if asym > sym_tol:
        problems.append(f"P is not symmetric (||P - P^T||/||P|| = {asym:.2e} > {sym_tol:.0e})")
    p_upper_min = float(eP.real[:, 1].min())
    lL_lo = float(eL.real[:, 0].max())  # lambda_max(A^T P + P A) is at least this
    if problems or p_upper_min < 0 or lL_lo >= 0 or lS_lo > margin:
        status = "violated"
        detail = "; ".join(problems + [
            f"lambda_min(P) <= {p_upper_min:.3e}", f"lambda_max(A^T P + P A) >= {lL_lo:.3e}",
            f"lambda_max(A^T P + P A + Q) >= {lS_lo:.3e} vs margin {margin:g}"])
    elif lp_lo > 0 and lS_hi <= margin and mu > 0:
        # the decay mu > 0 is proved directly, so the slack need not stay below lambda_min(Q)
        limited = (f"; (16) is checked only to the rounding level {margin:.2e}, above "
                   f"lambda_min(Q) = {lq_lo:.2e} at this conditioning of P (the Q scale is "
                   "small against |A| |P|): P certifies the decay mu, not Q itself"
                   if margin >= lq_lo else "")
        status, detail = "holds", (
            f"P > 0 (lambda_min >= {lp_lo:.3e}, cond <= {numbers['cond_P']:.2e}), "
            f"A^T P + P A <= -{mu:.3e} and A^T P + P A + Q <= {margin:.3g} (lambda_max <= "
            f"{lS_hi:.3e}); backward residual of (16) {resid:.1e}" + limited)
    else:
        status, detail = "inconclusive", (
            f"lambda_min(P) >= {lp_lo:.3e}, lambda_max(A^T P + P A + Q) in [{lS_lo:.3e}, "
            f"{lS_hi:.3e}] vs margin {margin:.3g}: the float64 solution's residual exceeds the "
            "margin")
    return CheckResult(name="Lyapunov certificate (16)", status=status, margin=mu,
                       numbers=numbers, method=_CERT_METHOD, detail=detail)


_CERT_METHOD = ("rigorous eigenvalue enclosures (ball arithmetic) of P, A^T P + P A + Q, "
                "congruent to the coordinates of Q")


@dataclass(frozen=True)
class LyapunovSolutions:
    """``P`` of eq. (16) from an LMI and from the Bartels-Stewart solver, both re-checked.

    Returned by :func:`lyapunov_lmi`.

    Parameters
    ----------
    P_lmi : ndarray, shape (n, n) or None
        ``argmin trace P  s.t.  A^T P + P A + Q <= 0, P >= 0`` (its minimiser is the solution
        of (16): every feasible ``P`` dominates it). None when the solver returned nothing.
    P_scipy : ndarray, shape (n, n)
        ``scipy.linalg.solve_continuous_lyapunov(A^T, -Q)``.
    sdp_status : str
        cvxpy's status, for information only.
    check_lmi, check_scipy : CheckResult
        :func:`check_lyapunov_certificate` of each; a solver ``P`` that fails its re-check
        makes ``check_lmi`` inconclusive (not violated: it says nothing about ``A``).
    relative_difference : float
        ``||P_lmi - P_scipy||_F / ||P_scipy||_F`` (NaN without ``P_lmi``).
    """

    P_lmi: np.ndarray | None
    P_scipy: np.ndarray
    sdp_status: str
    check_lmi: CheckResult
    check_scipy: CheckResult
    relative_difference: float


#: the SDP's P agrees with SciPy's when their difference is below this (relative, Frobenius,
#: in the diagonally scaled coordinates the SDP is solved in)
LMI_AGREEMENT = 1e-4
#: interior-point solvers lose their accuracy on a P more ill-conditioned than about this
SDP_COND_LIMIT = 1e8


def jacobi_scaling(P) -> np.ndarray:
    """Diagonal ``d`` (powers of 2) with ``diag(d) P diag(d)`` of unit diagonal (to a factor 2).

    The congruence by a diagonal that equalises the diagonal of a positive definite ``P`` is
    within a factor ``n`` of the best diagonal scaling for its condition number (van der
    Sluis); powers of 2 keep it exact in floating point.

    Parameters
    ----------
    P : array_like, shape (n, n)
        Symmetric, positive diagonal.

    Returns
    -------
    ndarray, shape (n,)
        ``d``; ones where the diagonal is not positive.

    Examples
    --------
    >>> import numpy as np
    >>> from adaug.verify.lyapunov import jacobi_scaling
    >>> jacobi_scaling(np.diag([4.0, 1e-6])).tolist()
    [0.5, 1024.0]
    """
    diag = np.diag(np.asarray(P, dtype=float)).copy()
    d = np.ones(diag.size)
    ok = np.isfinite(diag) & (diag > 0)
    d[ok] = 2.0 ** np.round(-0.5 * np.log2(diag[ok]))
    return d


def lyapunov_lmi(A, Q, *, margin: float | None = None, coordinates=None) -> LyapunovSolutions:
    """Solve (16) ``A^T P + P A + Q = 0`` as an LMI (cvxpy/Clarabel) and with SciPy.

    The SDP is solved in the coordinates ``S D``, ``D`` the diagonal that scales SciPy's
    ``P`` (in the coordinates ``S``) to a unit diagonal (:func:`jacobi_scaling`): an
    interior-point solver resolves a ``P`` whose eigenvalues span ``1e-5`` to ``2e7`` only
    once its scale is taken out. Its answer is then re-checked as a certificate (in ``S D``)
    and compared with SciPy's: ``check_lmi`` holds only when both pass, to
    ``LMI_AGREEMENT``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Hurwitz matrix (``A_bar``, eq. (9)).
    Q : array_like, shape (n, n)
        Symmetric positive definite.
    margin : float, optional
        Passed to :func:`check_lyapunov_certificate`.
    coordinates : array_like, shape (n, n), optional
        ``S`` of ``E = S E_S``: both problems are solved for ``S^-1 A S`` and ``S^T Q S`` (a
        badly scaled normal form becomes well conditioned in a design's physical coordinates),
        ``P = S^-T P_S S^-1`` is returned, and SciPy's certificate is re-checked in ``S``.

    Returns
    -------
    LyapunovSolutions
        Both solutions (in the original coordinates) and their re-checks; a solver ``P``
        that fails its re-check, or disagrees with SciPy's, makes ``check_lmi``
        inconclusive, with advice that fits the case (the conditioning of ``P`` after the
        diagonal scaling; whether ``Q`` was given in coordinates of its own).

    Raises
    ------
    DimensionError
        On shape mismatch.
    """
    A = _square("A", A)
    n = A.shape[0]
    Q = _square("Q", Q, n)
    S = np.eye(n) if coordinates is None else _square("coordinates", coordinates, n)
    own = not np.array_equal(S, np.eye(n))
    Si = np.linalg.inv(S)
    Qs = 0.5 * (Q + Q.T)
    Ao, Qo = Si @ A @ S, S.T @ Qs @ S
    Qo = 0.5 * (Qo + Qo.T)

    def back(Po, T=S):
        Ti = np.linalg.inv(T)
        Pn = Ti.T @ Po @ Ti
        return 0.5 * (Pn + Pn.T)

    Po_sp = _lyapunov_balanced(Ao, Qo)
    P_sp = back(Po_sp)
    chk_sp = check_lyapunov_certificate(A, P_sp, Qs, margin=margin, coordinates=S)
    # the SDP in the coordinates S D where SciPy's P has a unit diagonal
    d = jacobi_scaling(Po_sp)
    SD = S * d[None, :]
    Ad = (Ao / d[:, None]) * d[None, :]
    Qd = d[:, None] * Qo * d[None, :]
    Pd_sp = d[:, None] * Po_sp * d[None, :]
    cond_raw, cond_d = _cond_spd(Po_sp), _cond_spd(Pd_sp)
    # and in a time unit where ||A|| = 1 (A/t, P t): entries of order one for the solver
    t_unit = max(float(np.linalg.norm(Ad, 2)), np.finfo(float).tiny)
    Pv = cp.Variable((n, n), symmetric=True)
    scale = max(float(np.linalg.norm(Qd, 2)), np.finfo(float).tiny) / t_unit
    Lyap = (Ad / t_unit).T @ Pv + Pv @ (Ad / t_unit) + Qd / (scale * t_unit)
    prob = cp.Problem(cp.Minimize(cp.trace(Pv)), [0.5 * (Lyap + Lyap.T) << 0, Pv >> 0])
    status = solve_sdp(prob)
    numbers: dict[str, Any] = {"sdp_status": status, "cond_P": cond_raw,
                               "cond_P_scaled": cond_d, "jacobi_scaling": d}
    where = ("the coordinates of Q" if own else "these coordinates")
    if cond_d > SDP_COND_LIMIT:
        why = (f"P is ill-conditioned in every diagonal scaling: condition number {cond_raw:.1e} "
               f"in {where}, still {cond_d:.1e} once scaled to a unit diagonal (no diagonal "
               f"scaling does better than {cond_d / n:.1e}), beyond what an interior-point "
               f"solver resolves (about {SDP_COND_LIMIT:.0e}). Q weighs some error directions "
               "(the slow or lightly damped modes of A_bar) that much less than others; ")
        fix = ("shape Q to the error's expected sizes (Q = diag(1 / e_max^2)) to condition P"
               if own else
               "give Q in coordinates of its own (a model with physical coordinates: "
               "LinearNormalForm.from_normal_form), or shape Q to the error's expected sizes")
        fix += ("; SciPy's certificate holds and decides" if chk_sp.status == "holds" else
                f"; SciPy's certificate is {chk_sp.status} too: at this conditioning P cannot "
                "be certified in float64")
    else:
        why, fix = "", ""
    # what to try, for a report's advice column (the detail says why)
    numbers["advice"] = (fix[0].upper() + fix[1:] if fix else
                         "the solver failed on a well-conditioned P: SciPy's certificate "
                         "decides; report the case")
    if Pv.value is None:
        chk_lmi = CheckResult(
            name="Lyapunov certificate (16), LMI", status="inconclusive",
            margin=float("nan"), numbers=numbers, method="cvxpy/Clarabel SDP, Jacobi-scaled",
            detail=f"the SDP returned no P (status {status}), solved where SciPy's P has a unit "
                   f"diagonal (condition {cond_d:.1e} there, {cond_raw:.1e} in {where}). "
                   + (why + fix if why else
                      "P is well conditioned there, so the solver failure is not the scaling; "
                      "SciPy's certificate decides") + ". This cross-check does not affect the "
                   "SciPy certificate")
        P_lmi, rel = None, float("nan")
    else:
        Pd = scale * 0.5 * (np.asarray(Pv.value) + np.asarray(Pv.value).T)
        P_lmi = back(Pd, SD)
        rel = float(np.linalg.norm(Pd - Pd_sp) / max(np.linalg.norm(Pd_sp), np.finfo(float).tiny))
        c = check_lyapunov_certificate(A, P_lmi, Qs, margin=margin, coordinates=S)
        agree = rel <= LMI_AGREEMENT
        # a solver answer that fails its re-check says nothing about A: inconclusive
        st = c.status if (c.status == "holds" and agree) else "inconclusive"
        if c.status == "violated":
            pre = "the SDP's P fails the re-check: "
        elif not agree:
            pre = (f"the SDP's P differs from SciPy's (solve_continuous_lyapunov) by {rel:.1e} "
                   f"relative (> {LMI_AGREEMENT:g}) in the scaled coordinates"
                   + (f": {why}{fix}" if why else "") + "; ")
        else:
            pre = ""
        chk_lmi = CheckResult(
            name="Lyapunov certificate (16), LMI", status=st, margin=c.margin,
            numbers=c.numbers | numbers | {"relative_difference_scaled": rel} | (
                {"advice": ""} if st == "holds" else {}),
            method="cvxpy/Clarabel SDP where SciPy's P has a unit diagonal, re-checked: "
                   + c.method,
            detail=pre + c.detail + f" (SDP status {status}, not trusted; agrees with SciPy's P "
                                    f"to {rel:.1e})")
        rel = float(np.linalg.norm(P_lmi - P_sp) / np.linalg.norm(P_sp))
    return LyapunovSolutions(P_lmi=P_lmi, P_scipy=P_sp, sdp_status=status, check_lmi=chk_lmi,
                             check_scipy=chk_sp, relative_difference=rel)


def _lyapunov_balanced(A: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """SciPy's solution of ``A^T P + P A + Q = 0``, computed in balanced coordinates.

    ``A_b = D^-1 A D`` (``D`` diagonal, powers of 2: exact) has row and column norms of one
    size, so Bartels-Stewart's Schur form loses fewer digits; ``P = D^-1 P_b D^-1`` solves
    the original equation exactly as ``P_b`` solves ``A_b^T P_b + P_b A_b + D Q D = 0``.
    """
    d = balancing_scale(A)
    Ab = (A / d[:, None]) * d[None, :]
    Pb = sla.solve_continuous_lyapunov(Ab.T, -(d[:, None] * Q * d[None, :]))
    P = Pb / d[:, None] / d[None, :]
    return 0.5 * (P + P.T)


def _cond_spd(P: np.ndarray) -> float:
    w = np.linalg.eigvalsh(0.5 * (P + P.T))
    return float(w[-1] / w[0]) if w[0] > 0 else float("inf")


def _spectrum_check(name: str, A, what: str, value, bound: float, margin_of, describe
                    ) -> CheckResult:
    """A test ``value(eigenvalue) < bound`` for every eigenvalue, on rigorous enclosures."""
    A = _square("A", A)
    enc = enclose_eigenvalues(A)
    w = enc.midpoints
    order = np.argsort(-np.abs(w)) if what == "modulus" else np.argsort(-w.real)
    worst = ", ".join(f"{z:.6g}" for z in w[order][:3])
    numbers: dict[str, Any] = {"eigenvalues": w[order], "precision_bits": enc.precision}
    if not enc.ok:
        return CheckResult(name=name, status="inconclusive", margin=float("nan"),
                           numbers=numbers, method=_SPECTRUM_METHOD,
                           detail="the eigenvalues could not be isolated at 1024 bits")
    lo, hi = value(enc)
    top_hi, top_lo = float(hi.max(initial=-np.inf)), float(lo.max(initial=-np.inf))
    status = ("holds" if top_hi < bound else "violated" if top_lo > bound else "inconclusive")
    numbers |= {f"max_{what}_upper": top_hi, f"max_{what}_lower": top_lo}
    return CheckResult(name=name, status=status, margin=margin_of(top_hi), numbers=numbers,
                       method=_SPECTRUM_METHOD,
                       detail=describe(top_lo, top_hi) + f"; extreme eigenvalues {worst}")


_SPECTRUM_METHOD = "rigorous eigenvalue enclosures (python-flint acb_mat.eig, ball arithmetic)"


def hurwitz(A, *, margin: float = 0.0, data_rtol: float = 0.0) -> CheckResult:
    """Test whether every eigenvalue of ``A`` lies left of ``-margin``.

    ``A_bar`` of eq. (9) is Hurwitz by design; this re-checks it. Decided on rigorous
    enclosures of the eigenvalues of the float64 matrix
    (:func:`~adaug.verify.enclose_eigenvalues`): ``holds`` when every real part is
    provably below ``-margin``, ``violated`` when one is provably above, ``inconclusive``
    otherwise (or when the eigenvalues cannot be isolated). With ``data_rtol`` the entries of
    ``A`` are taken as accurate to that relative size only (computed data): a verdict on an
    eigenvalue whose real part is within the distance such errors can move it
    (:func:`~adaug.modeling.linear.eigenvalue_allowance`) of ``-margin`` is inconclusive (an
    integrator computed as ``-1e-17`` is not a stable pole).

    Parameters
    ----------
    A : array_like, shape (n, n)
        A continuous-time matrix (1/s).
    margin : float
        Required decay rate (1/s): the real parts must be below ``-margin``. Default 0.
    data_rtol : float
        Relative accuracy of ``A``'s entries; default 0 (``A`` is exact data).

    Returns
    -------
    CheckResult
        ``margin = -max Re(lambda) - margin`` (from the upper bound of the real parts);
        ``numbers``: ``eigenvalues`` (midpoints, by decreasing real part),
        ``max_real_part_upper`` / ``max_real_part_lower`` (bounds of the largest real part;
        ``max_real_part`` repeats the upper one), ``precision_bits``.

    Raises
    ------
    DimensionError
        When ``A`` is not square or has non-finite entries.

    Examples
    --------
    The companion matrix of ``(s + 1)(s + 2)`` has the eigenvalues -1 and -2:

    >>> import numpy as np
    >>> from adaug.verify import hurwitz
    >>> A = np.array([[0.0, 1.0], [-2.0, -3.0]])
    >>> r = hurwitz(A)
    >>> r.status, round(r.margin, 9)
    ('holds', 1.0)
    >>> hurwitz(A, margin=1.5).status   # -1 is not left of -1.5
    'violated'
    """
    def real(enc):
        return enc.real[:, 0], enc.real[:, 1]

    out = _spectrum_check(
        "Hurwitz", A, "real_part", real, -margin, lambda top: -top - margin,
        lambda lo, hi: f"max Re(lambda) in [{lo:.6g}, {hi:.6g}] vs -{margin:g}")
    out.numbers["max_real_part"] = out.numbers.get("max_real_part_upper", float("nan"))
    if data_rtol > 0 and out.status != "inconclusive":
        w, allow = eigenvalue_allowance(_square("A", A), data_rtol)
        near = np.abs(w.real + margin) <= allow
        out.numbers["data_rtol"] = float(data_rtol)
        if near.any():
            z = ", ".join(f"{v:.3g} (+- {a:.1e})" for v, a in zip(w[near], allow[near],
                                                                   strict=True))
            return CheckResult(
                name=out.name, status="inconclusive", margin=out.margin, numbers=out.numbers,
                method=out.method + f"; entries accurate to {data_rtol:.1e} relative",
                detail=out.detail + f"; but the eigenvalue(s) {z} lie within the distance "
                f"errors of {data_rtol:.1e} in A's entries can move them of -{margin:g}: "
                "decided by rounding, not by the system")
    return out


def schur(A, *, margin: float = 0.0) -> CheckResult:
    """Test whether every eigenvalue of the one-sample matrix ``A`` is inside ``|z| < 1 - margin``.

    Then the sampled loop that ``A`` describes is stable. Decided on rigorous enclosures (as
    :func:`hurwitz`): ``holds`` when the spectral radius is provably below ``1 - margin``,
    ``violated`` when it is provably above, ``inconclusive`` otherwise.

    Parameters
    ----------
    A : array_like, shape (n, n)
        A discrete-time (one-sample) matrix.
    margin : float
        Required distance of the spectral radius from 1 (dimensionless). Default 0.

    Returns
    -------
    CheckResult
        ``margin = 1 - margin - rho(A)`` (from the upper bound of ``rho``); ``numbers``:
        ``eigenvalues`` (midpoints, by decreasing modulus), ``max_modulus_upper`` /
        ``max_modulus_lower`` (bounds of ``rho``; ``spectral_radius`` repeats the upper one),
        ``precision_bits``.

    Raises
    ------
    DimensionError
        When ``A`` is not square or has non-finite entries.

    Examples
    --------
    The companion matrix of ``(z - 1/2)(z + 1/4) = z^2 - z/4 - 1/8`` has the spectral
    radius 1/2:

    >>> import numpy as np
    >>> from adaug.verify import schur
    >>> r = schur(np.array([[0.0, 1.0], [0.125, 0.25]]))
    >>> r.status, round(r.numbers["spectral_radius"], 9), round(r.margin, 9)
    ('holds', 0.5, 0.5)
    >>> schur(np.diag([0.5, -1.5])).status
    'violated'
    """
    def modulus(enc):
        return enc.modulus[:, 0], enc.modulus[:, 1]

    out = _spectrum_check(
        "Schur stable", A, "modulus", modulus, 1.0 - margin, lambda top: 1.0 - margin - top,
        lambda lo, hi: f"spectral radius in [{lo:.10g}, {hi:.10g}] vs {1 - margin:g}")
    out.numbers["spectral_radius"] = out.numbers.get("max_modulus_upper", float("nan"))
    return out


def observable(A, C, *, state_names=None, rtol: float = 1e-9) -> CheckResult:
    """Test the observability of ``(A, C)``: rank of the observability matrix and the PBH test.

    First the observability matrix is tested against its own rounding
    (:func:`adaug.modeling.linear.kalman_certifies`, in the given and in balanced
    coordinates): when its smallest singular value exceeds the bound on its rounding, the pair
    is observable, proved, whatever the PBH test says (a companion pair with ``C = e_1``, whose
    observability matrix is the identity, holds even with coefficients from ``1e-13`` to
    ``1e4``). Otherwise both tests below decide.

    Both tests run in balanced coordinates with ``C`` scaled to the size of ``A``
    (:func:`adaug.modeling.linear.balanced`; neither changes a rank). PBH: mode ``lambda`` is
    unobservable when ``sigma_min([lambda I - A; C])`` is at the rounding level
    (``n PBH_ZERO`` relative to ``||[A; C]||``), nearly unobservable when it is below
    ``rtol`` times that. Each such mode is named by its eigenvalue and the state that
    dominates its (right) eigenvector. ``holds`` when no mode is (nearly) unobservable and the
    observability matrix has full numerical rank, ``violated`` when a mode is unobservable,
    ``inconclusive`` when a mode is only nearly so or only the rank test fails.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix (``A_m`` of the model, eq. (10)).
    C : array_like, shape (p, n)
        Measured outputs.
    state_names : sequence of str, optional
        Names of the ``n`` states for the report; default ``x1, ..., xn``.
    rtol : float
        PBH threshold relative to ``||[A; C]||_2``. Default ``1e-9``.

    Returns
    -------
    CheckResult
        ``margin`` is the smallest PBH ``sigma_min`` over the modes, relative to
        ``||[A; C]||``, minus ``rtol``.

    Raises
    ------
    DimensionError
        When ``C`` has not ``n`` columns or ``state_names`` not ``n`` names.
    """
    A = _square("A", A)
    n = A.shape[0]
    C = np.atleast_2d(np.asarray(C, dtype=float))
    if C.shape[1] != n:
        raise DimensionError(f"Incompatible dimensions of C; expected (p, {n}) but found "
                             f"{C.shape}")
    names = [f"x{i + 1}" for i in range(n)] if state_names is None else list(state_names)
    if len(names) != n:
        raise DimensionError(f"state_names must have {n} names, got {len(names)}")
    # Scale-free: balance A (a diagonal similarity) and bring C to the size of A (a non-zero
    # factor); neither changes a rank, so the tests below compare numbers of the same size
    # (a companion form with ||A|| = 1e4 and C = e_1 is as observable as it looks).
    Ab, _, Cb = balanced(A, np.zeros((n, 0)), C)
    nA = max(float(np.linalg.norm(Ab, 2)), np.finfo(float).tiny)
    nC = float(np.linalg.norm(Cb, 2))
    Cs = Cb * (nA / nC) if nC > 0 else Cb
    scale = max(float(np.linalg.norm(np.vstack([Ab, Cs]), 2)), np.finfo(float).tiny)
    O = np.vstack([Cs @ np.linalg.matrix_power(Ab / nA, k) for k in range(n)])
    sv = np.linalg.svd(O, compute_uv=False)
    rank = int(np.sum(sv > max(O.shape) * EPS * (sv[0] if sv.size else 0.0)))
    w, V = np.linalg.eig(Ab)
    pbh, bad, weak = [], [], []
    for i, lam in enumerate(w):
        M = np.vstack([lam * np.eye(n) - Ab, Cs.astype(complex)])
        smin = float(np.linalg.svd(M, compute_uv=False)[-1]) / scale
        pbh.append(smin)
        if smin <= rtol:
            v = np.abs(V[:, i])
            what = f"lambda = {lam:.4g} (mostly {names[int(np.argmax(v))]}, sigma {smin:.1e})"
            (bad if smin <= PBH_ZERO * n else weak).append(what)
    m = (min(pbh) if pbh else np.inf) - rtol
    certified = kalman_certifies(A.T, C.T) or kalman_certifies(Ab.T, Cb.T)
    if certified and (bad or weak or rank < n):
        status = "holds"
        detail = (f"the observability matrix has full rank beyond its rounding (certified), "
                  f"although the PBH test in balanced coordinates reads smallest sigma_min "
                  f"{min(pbh) if pbh else np.inf:.3e} (rounding of a badly scaled A)")
        bad = []
    elif not bad and not weak and rank == n:
        status = "holds"
        detail = f"rank O = {n}; smallest PBH sigma_min {min(pbh) if pbh else np.inf:.3e}"
    elif bad:
        status = "violated"
        detail = f"unobservable modes: {'; '.join(bad)} (rank O = {rank} of {n})"
    else:
        status = "inconclusive"
        detail = (f"nearly unobservable modes, PBH sigma_min between rounding and {rtol:.0e}: "
                  f"{'; '.join(weak)}; " if weak else
                  f"the PBH test passes but the observability matrix has numerical rank "
                  f"{rank} < {n}; ") + (
            "measure another output, or check the model's units (relative sizes in balanced "
            "coordinates)")
    return CheckResult(name="observability", status=status, margin=m,
                       numbers={"rank": rank, "n": n, "pbh_sigma_min": pbh,
                                "unobservable_modes": bad, "singular_values_O": sv,
                                "certified": certified},
                       method="observability-matrix rank and PBH test", detail=detail)


@dataclass(frozen=True)
class Gamma1Result:
    """Largest ``gamma_1`` that the error dynamics ``E' = A E + B Delta_2`` tolerate.

    With ``||Delta_2|| <= gamma_1 ||E||`` the dynamics stay exponentially stable (Lyapunov
    function ``E^T P E``) for every ``gamma_1 < 1 / ||(sI - A)^-1 B||_inf`` (small gain;
    bounded-real lemma). Returned by :func:`max_gamma1_bounded_real` (Assumption 3 meets
    eq. (14)).

    Parameters
    ----------
    gamma1 : float
        The certified value: ``sqrt(t)`` for the largest ``t`` whose LMI
        ``[[A^T P + P A + t I, P B], [B^T P, -I]] < 0, P > 0`` passed the re-check.
    P : ndarray, shape (n, n) or None
        The re-checked ``P`` of that LMI; None when no candidate passed.
    gamma1_hinf : float
        ``1 / ||(sI - A)^-1 B||_inf`` from the Hamiltonian bisection (upper end).
    hinf_sweep, hinf_hamiltonian : float
        ``||G||_inf`` from the frequency sweep (a value attained at ``omega_peak``, a lower
        bound) and from the Hamiltonian bisection (an upper bound to ``1e-9`` relative).
    omega_peak : float
        Frequency of the sweep's peak, rad/s (in the time unit of ``A``).
    sdp_status : str
        cvxpy's status, for information only.
    check : CheckResult
        ``holds`` when the LMI certificate passed and agrees with the H-infinity value to
        ``1e-3`` relative; ``margin = gamma1_hinf - gamma1`` is the agreement gap.
    """

    gamma1: float
    P: np.ndarray | None
    gamma1_hinf: float
    hinf_sweep: float
    hinf_hamiltonian: float
    omega_peak: float
    sdp_status: str
    check: CheckResult


def _sigma_max(A, B, w: float) -> float:
    n = A.shape[0]
    G = np.linalg.solve(1j * w * np.eye(n) - A, B)
    return float(np.linalg.svd(G, compute_uv=False)[0])


def _has_imaginary_eig(A, B, gamma: float) -> bool:
    n = A.shape[0]
    H = np.block([[A, (B @ B.T) / gamma**2], [-np.eye(n), -A.T]])
    lam = np.linalg.eigvals(H)
    scale = max(1.0, float(np.linalg.norm(H, 2)))
    return bool(np.any(np.abs(lam.real) <= 1e-8 * scale))


def hinf_norm(A, B) -> tuple[float, float, float]:
    """``||(sI - A)^-1 B||_inf`` (C = I, D = 0) by a sweep and by Hamiltonian bisection.

    The sweep (2000 log-spaced frequencies around the spectrum, plus 0, refined by bounded
    scalar minimisation) gives a value attained at ``omega_peak``; bisection on the
    Hamiltonian ``[[A, B B^T / g^2], [-I, -A^T]]`` (no imaginary eigenvalue iff
    ``||G||_inf < g``) brackets the norm from above to ``1e-9`` relative.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Hurwitz state matrix.
    B : array_like, shape (n, k) or (n,)
        Input matrix.

    Returns
    -------
    (float, float, float)
        ``(sweep_value, hamiltonian_upper, omega_peak)``: the attained (lower) value, the
        bisection's upper bound (both in units of ``E`` per unit of the input) and the peak
        frequency (rad per time unit of ``A``).

    Raises
    ------
    NotHurwitzError
        When ``A`` is not Hurwitz (the norm is infinite).
    """
    A = _square("A", A)
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, -1)
    w = np.linalg.eigvals(A)
    if np.max(w.real) >= 0:
        raise NotHurwitzError(
            f"A has eigenvalues with non-negative real part (max Re = {np.max(w.real):.4g}); "
            "the H-infinity norm is infinite. Stabilise A first (A_bar is Hurwitz by design)")
    rho = float(np.max(np.abs(w)))
    lo_w = max(float(np.min(np.abs(w))), 1e-12)
    grid = np.concatenate([[0.0], np.logspace(np.log10(lo_w) - 3, np.log10(rho) + 3, 2000)])
    vals = np.array([_sigma_max(A, B, x) for x in grid])
    k = int(np.argmax(vals))
    peak, wpk = float(vals[k]), float(grid[k])
    if 0 < k < grid.size - 1:
        res = so.minimize_scalar(lambda x: -_sigma_max(A, B, x),
                                 bounds=(grid[k - 1], grid[k + 1]), method="bounded",
                                 options={"xatol": 1e-12 * max(1.0, grid[k])})
        if -res.fun > peak:
            peak, wpk = float(-res.fun), float(res.x)
    lo, hi = peak, peak * (1 + 1e-6)
    while _has_imaginary_eig(A, B, hi):
        lo, hi = hi, hi * 2.0
    while hi - lo > 1e-9 * hi:
        mid = 0.5 * (lo + hi)
        if _has_imaginary_eig(A, B, mid):
            lo = mid
        else:
            hi = mid
    return peak, hi, wpk


def _bounded_real_block(A, B, P, t):
    n = A.shape[0]
    top = A.T @ P + P @ A + t * np.eye(n)
    return np.block([[top, P @ B], [B.T @ P, -np.eye(B.shape[1])]])


def max_gamma1_bounded_real(A, B) -> Gamma1Result:
    """The largest ``gamma_1`` for which ``E' = A E + B Delta_2`` is provably stable.

    Here ``||Delta_2|| <= gamma_1 ||E||`` (Assumption 3 meets eq. (14)).

    The S-procedure on ``V = E^T P E`` gives the LMI
    ``[[A^T P + P A + t I, P B], [B^T P, -I]] < 0``, ``P > 0`` with ``t = gamma_1^2``;
    ``t`` is maximised in cvxpy (Clarabel), backed off until the float64 re-check of the
    returned ``P`` passes, and compared with ``1 / ||(sI - A)^-1 B||_inf`` (:func:`hinf_norm`).
    Norms are Euclidean; ``gamma_1`` has the units of ``Delta_2`` per unit of ``E``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Hurwitz (``A_bar`` of eq. (9), or ``L`` of eq. (26)).
    B : array_like, shape (n, k)
        Input of ``Delta_2`` (``B`` after eq. (15)).

    Returns
    -------
    Gamma1Result
        ``gamma1`` the certified value (0 when no LMI candidate passed the re-check), and its
        comparison with ``1 / ||(sI - A)^-1 B||_inf`` in ``check``.

    Raises
    ------
    NotHurwitzError
        When ``A`` is not Hurwitz.
    DimensionError
        On shape mismatch.
    """
    A = _square("A", A)
    n = A.shape[0]
    B = np.asarray(B, dtype=float)
    if B.ndim == 1:
        B = B.reshape(n, 1)
    if B.shape[0] != n:
        raise DimensionError(f"Incompatible dimensions of B; expected ({n}, k) but found "
                             f"{B.shape}")
    sweep, ham, wpk = hinf_norm(A, B)
    g_hinf = 1.0 / ham
    k = B.shape[1]
    Pv = cp.Variable((n, n), symmetric=True)
    t = cp.Variable(nonneg=True)
    M = cp.bmat([[A.T @ Pv + Pv @ A + t * np.eye(n), Pv @ B], [B.T @ Pv, -np.eye(k)]])
    eps = 1e-9
    prob = cp.Problem(cp.Maximize(t), [0.5 * (M + M.T) << -eps * np.eye(n + k),
                                       Pv >> eps * np.eye(n)])
    status = solve_sdp(prob)
    gamma1, P = 0.0, None
    tried = []
    if Pv.value is not None and t.value is not None:
        P0 = 0.5 * (Pv.value + Pv.value.T)
        t0 = float(t.value)
        for back in (0.0, 1e-9, 1e-7, 1e-5, 1e-3, 1e-2, 1e-1):
            tt = t0 * (1.0 - back)
            blk = _bounded_real_block(A, B, P0, tt)
            lmax = float(np.linalg.eigvalsh(0.5 * (blk + blk.T))[-1])
            lminP = float(np.linalg.eigvalsh(P0)[0])
            allow = _allowance(n + k, 2 * float(np.linalg.norm(A, 2) * np.linalg.norm(P0, 2)),
                               float(np.linalg.norm(P0 @ B, 2)), tt, 1.0)
            tried.append((tt, lmax, allow))
            if lmax < -allow and lminP > _allowance(n, float(np.linalg.norm(P0, 2))):
                gamma1, P = float(np.sqrt(max(tt, 0.0))), P0
                break
    gap = g_hinf - gamma1
    agree = P is not None and abs(gap) <= 1e-3 * g_hinf
    if agree:
        st, detail = "holds", (
            f"LMI gamma_1 = {gamma1:.6g} (re-checked) agrees with 1/||G||_inf = {g_hinf:.6g}")
    elif P is None:
        st, detail = "inconclusive", (
            f"no LMI certificate passed the re-check (SDP status {status}); "
            f"1/||G||_inf = {g_hinf:.6g} from the Hamiltonian bisection")
    else:
        st, detail = "inconclusive", (
            f"the re-checked LMI gamma_1 = {gamma1:.6g} and 1/||G||_inf = {g_hinf:.6g} differ "
            "by more than 1e-3 relative (the LMI value is certified, conservative)")
    check = CheckResult(
        name="bounded-real gamma_1", status=st, margin=gap,
        numbers={"gamma1_lmi": gamma1, "gamma1_hinf": g_hinf, "hinf_sweep": sweep,
                 "hinf_hamiltonian": ham, "omega_peak": wpk, "sdp_status": status,
                 "recheck_trials": tried},
        method="bounded-real LMI (cvxpy/Clarabel, re-checked) vs Hamiltonian bisection",
        detail=detail)
    return Gamma1Result(gamma1=gamma1, P=P, gamma1_hinf=g_hinf, hinf_sweep=sweep,
                        hinf_hamiltonian=ham, omega_peak=wpk, sdp_status=status, check=check)


def common_lyapunov(vertices) -> tuple[CheckResult, np.ndarray | None]:
    """A common quadratic Lyapunov function for the matrices ``A_v`` (a polytope's vertices).

    Solves ``P >= I``, ``A_v^T P + P A_v <= -I`` for every vertex (cvxpy/Clarabel; the LMI is
    homogeneous in ``P``, so the normalisation loses nothing), then re-checks every vertex
    with :func:`check_lyapunov_certificate` (``Q = I``). Every matrix of the convex hull then
    satisfies ``A^T P + P A <= -I``.

    Parameters
    ----------
    vertices : sequence of array_like, shape (n, n)

    Returns
    -------
    (CheckResult, ndarray or None)
        ``holds`` when every vertex passed the re-check; ``margin`` the smallest re-checked
        decay over the vertices. ``P`` when the solver returned one.

    Raises
    ------
    DimensionError
        When the vertices are not square matrices of one size.
    """
    Vs = [_square("vertex", V) for V in vertices]
    if not Vs:
        raise DimensionError("common_lyapunov needs at least one vertex matrix")
    n = Vs[0].shape[0]
    Vs = [_square("vertex", V, n) for V in Vs]
    Pv = cp.Variable((n, n), symmetric=True)
    cons = [Pv >> np.eye(n)]
    for V in Vs:
        L = V.T @ Pv + Pv @ V
        cons.append(0.5 * (L + L.T) << -np.eye(n))
    prob = cp.Problem(cp.Minimize(cp.lambda_max(Pv)), cons)
    status = solve_sdp(prob)
    if Pv.value is None:
        return CheckResult(name="common quadratic Lyapunov function", status="inconclusive",
                           margin=float("nan"), numbers={"sdp_status": status,
                                                         "vertices": len(Vs)},
                           method="cvxpy/Clarabel SDP",
                           detail=f"no common P found (SDP status {status}); the polytope "
                                  "may contain unstable matrices"), None
    P = 0.5 * (Pv.value + Pv.value.T)
    checks = [check_lyapunov_certificate(V, P, np.eye(n)) for V in Vs]
    worst = min(checks, key=lambda c: c.margin)
    ok = all(c.status == "holds" for c in checks)
    return CheckResult(
        name="common quadratic Lyapunov function", status="holds" if ok else "inconclusive",
        margin=worst.margin,
        numbers={"sdp_status": status, "vertices": len(Vs),
                 "vertex_status": [c.status for c in checks], "cond_P": worst.numbers["cond_P"]},
        method="cvxpy/Clarabel SDP, every vertex re-checked in float64",
        detail=(f"P certifies all {len(Vs)} vertices (smallest decay {worst.margin:.3e})" if ok
                else f"the re-check failed at a vertex: {worst.detail} (SDP status {status})")
    ), P
