"""Shared linear-algebra checks of the synthesis: shapes, spectra, PBH tests, pole placement.

Every function names what it expected and what it found. Eigenvalue lists are sorted by real
part, then imaginary part, so that reports and tests compare like with like.
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.signal

from adaug.errors import (
    DimensionError,
    NotHurwitzError,
    UnassignableSpectrumError,
    UnobservableError,
)
from adaug.modeling import balanced
from adaug.modeling.linear import balancing_scale, eigenvalue_allowance, kalman_certifies


def sort_eigenvalues(w) -> np.ndarray:
    """Sorted by real part, then imaginary part (rounded to 10 significant digits)."""
    w = np.asarray(w, dtype=complex).reshape(-1)
    scale = max(1.0, float(np.abs(w).max(initial=0.0)))
    key_re = np.round(w.real / scale, 10)
    return w[np.lexsort((w.imag, key_re))]


def eigenvalues(A: np.ndarray) -> np.ndarray:
    """Sorted eigenvalues of a square matrix (empty for a 0x0 matrix)."""
    A = np.asarray(A, dtype=float)
    return sort_eigenvalues(np.linalg.eigvals(A)) if A.size else np.zeros(0, dtype=complex)


def as_pairs(w) -> list[list[float]]:
    """``[[re, im], ...]`` of sorted eigenvalues (for JSON reports)."""
    return [[float(z.real), float(z.imag)] for z in sort_eigenvalues(w)]


def fmt_eigs(w, digits: int = 4) -> str:
    """Eigenvalues as ``-1.2, -3 +- 4i`` text (one entry per conjugate pair)."""
    out = []
    for z in sort_eigenvalues(w):
        if z.imag < -1e-12 * max(1.0, abs(z)):
            continue
        if abs(z.imag) <= 1e-12 * max(1.0, abs(z)):
            out.append(f"{z.real:.{digits}g}")
        else:
            out.append(f"{z.real:.{digits}g} +- {z.imag:.{digits}g}i")
    return ", ".join(out)


def check_hurwitz(name: str, A: np.ndarray, what_to_do: str) -> np.ndarray:
    """Sorted eigenvalues of ``A``; raise :class:`NotHurwitzError` naming the unstable ones."""
    w = eigenvalues(A)
    bad = w[w.real >= 0.0]
    if bad.size:
        raise NotHurwitzError(f"{name} is not Hurwitz: eigenvalues with non-negative real part "
                              f"{fmt_eigs(bad)} (all: {fmt_eigs(w)}); {what_to_do}")
    return w


def conjugate_closed(name: str, poles) -> np.ndarray:
    """Requested poles as a sorted complex array; raise when not closed under conjugation."""
    p = sort_eigenvalues(poles)
    tol = 1e-9 * max(1.0, float(np.abs(p).max(initial=0.0)))
    for z in p:
        if abs(z.imag) > tol and np.min(np.abs(p - np.conj(z))) > tol:
            raise UnassignableSpectrumError(
                f"the requested {name} {fmt_eigs(p)} are not closed under complex conjugation "
                f"({z} has no conjugate partner); a real gain can only assign such spectra")
    return p


def uncontrollable_modes(A: np.ndarray, B: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Eigenvalues ``lam`` of ``A`` with ``rank [A - lam I, B] < n`` (PBH test).

    Decided scale-free: first the controllability matrix, which proves full rank when its
    smallest singular value exceeds its rounding (:func:`kalman_certifies`, in the given and
    in balanced coordinates; then no mode is returned); otherwise ``A`` balanced by a diagonal
    similarity and ``B`` brought to the size of ``A`` (:func:`adaug.modeling.linear.balanced`;
    neither changes the rank), and a mode is returned when ``sigma_min <= tol sigma_max`` of
    its PBH matrix. A rounding-size coefficient (a ``-9e-13`` where an integrator's ``0``
    belongs) thus cannot make a companion pair uncontrollable.
    """
    n = A.shape[0]
    Ab, Bb, _ = balanced(A, B, np.zeros((0, n)))
    if kalman_certifies(A, B) or kalman_certifies(Ab, Bb):
        return np.zeros(0, dtype=complex)
    nA, nB = float(np.linalg.norm(Ab, 2)), float(np.linalg.norm(Bb, 2))
    if nA > 0 and nB > 0:
        Bb = Bb * (nA / nB)
    out = []
    for lam in eigenvalues(Ab):
        M = np.hstack([Ab - lam * np.eye(n), Bb.astype(complex)])
        s = np.linalg.svd(M, compute_uv=False)
        if s[-1] <= tol * max(np.finfo(float).tiny, s[0]):
            out.append(lam)
    return np.array(out, dtype=complex)


def unobservable_modes(A: np.ndarray, C: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Eigenvalues ``lam`` of ``A`` with ``rank [A - lam I; C] < n`` (PBH test).

    The dual of :func:`uncontrollable_modes` (observability matrix certificate first, then
    PBH in balanced coordinates).
    """
    return uncontrollable_modes(A.T, C.T, tol)


#: a placement is never accepted farther than this (relative) from the requested spectrum
PLACE_RTOL_MAX = 1e-3


def _ackermann(A: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray | None:
    """Single-input gain by Ackermann's formula, in balanced coordinates; None if singular."""
    n = A.shape[0]
    d = balancing_scale(A)
    Ab, bb = (A / d[:, None]) * d[None, :], b.reshape(-1) / d
    ctrb = np.column_stack([np.linalg.matrix_power(Ab, k) @ bb for k in range(n)])
    try:
        row = np.linalg.solve(ctrb.T, np.eye(n)[-1])
    except np.linalg.LinAlgError:
        return None
    phi = np.zeros((n, n))
    for c in np.real(np.poly(p)):  # Horner: phi(A) = A^n + c_1 A^(n-1) + ... + c_n I
        phi = phi @ Ab + c * np.eye(n)
    K = (row @ phi) / d
    return K.reshape(1, n) if np.all(np.isfinite(K)) else None


def place(A: np.ndarray, B: np.ndarray, poles, *, name: str = "poles",
          rtol: float = 1e-6) -> np.ndarray:
    """State-feedback gain ``K`` with ``eig(A - B K) = poles`` (``scipy.signal.place_poles``).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        System matrix.
    B : ndarray, shape (n, q)
        Input matrix.
    poles : sequence of complex, length n
        The requested spectrum, closed under conjugation.
    name : str, default "poles"
        What the poles are, for the error messages.
    rtol : float, default 1e-6
        The achieved spectrum must match the request to this tolerance, relative to
        ``max(1, max abs(poles))``, or to the accuracy its eigenvalues can be computed with
        (:func:`~adaug.modeling.linear.eigenvalue_allowance` of the balanced closed loop,
        entries to ``4 n eps``) when that is larger, but never more than ``PLACE_RTOL_MAX``.
        With one input the gain is unique: ``scipy.signal.place_poles`` and Ackermann's
        formula in balanced coordinates are both tried and the more accurate kept.

    Returns
    -------
    K : ndarray, shape (q, n)

    Raises
    ------
    UnassignableSpectrumError
        Wrong number of poles, not conjugate-closed, uncontrollable pair (the modes are named),
        a pole repeated more than ``rank(B)`` times, or an inaccurate placement.
    """
    n = A.shape[0]
    p = conjugate_closed(name, poles)
    if p.size != n:
        raise UnassignableSpectrumError(f"{p.size} {name} requested for a system of order {n}; "
                                        f"give exactly {n}")
    bad = uncontrollable_modes(A, B)
    if bad.size:
        raise UnassignableSpectrumError(
            f"the pair (A, B) is not controllable: the modes {fmt_eigs(bad)} cannot be moved, so "
            f"the {name} {fmt_eigs(p)} cannot be assigned; include those modes in the request "
            "only if they are stable, or change the input/output structure")
    rank_b = np.linalg.matrix_rank(B)
    tol = 1e-9 * max(1.0, float(np.abs(p).max()))
    for z in p:
        mult = int(np.sum(np.abs(p - z) <= tol))
        if mult > rank_b:
            raise UnassignableSpectrumError(
                f"the pole {fmt_eigs([z])} is requested {mult} times but rank(B) = {rank_b}: "
                "a gain can repeat a pole at most rank(B) times; perturb the repeated "
                f"{name} slightly")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        res = scipy.signal.place_poles(A, B, p, method="YT", maxiter=100)
    K = np.asarray(np.real_if_close(res.gain_matrix), dtype=float)
    got = eigenvalues(A - B @ K)
    err = _spectrum_distance(got, p)
    if B.shape[1] == 1 and err > 0:
        # one input: the gain is unique, and place_poles loses digits on a companion form
        # with large coefficients (a relative degree 4 model: -15.9996 for -16); Ackermann's
        # formula in balanced coordinates is exact there (its controllability matrix is
        # triangular); the more accurate of the two is kept
        Ka = _ackermann(A, B, p)
        if Ka is not None:
            got_a = eigenvalues(A - B @ Ka)
            err_a = _spectrum_distance(got_a, p)
            if err_a < err:
                K, got, err = Ka, got_a, err_a
    # the achieved spectrum is known only to the accuracy its eigenvalues can be computed
    # with (kappa_i n eps ||A - B K||, balanced): a placement within that is not inaccurate
    Acl, _, _ = balanced(A - B @ K, np.zeros((n, 0)), np.zeros((0, n)))
    _, allow = eigenvalue_allowance(Acl, 4 * n * float(np.finfo(float).eps))
    seen = float(np.max(allow, initial=0.0))
    size = max(1.0, float(np.abs(p).max()))
    # (never more than PLACE_RTOL_MAX: a spectrum off by more than that is not the one asked)
    tol = max(rtol * size, min(seen if np.isfinite(seen) else 0.0, PLACE_RTOL_MAX * size))
    if err > tol:
        raise UnassignableSpectrumError(
            f"pole placement of the {name} is inaccurate: requested {fmt_eigs(p)}, obtained "
            f"{fmt_eigs(got)} (off by {err:.2g}, more than the {tol:.2g} the eigenvalues are "
            "computed to: the pair is nearly uncontrollable); move the poles or rescale")
    return np.asarray(K, dtype=float)


def place_observer(A: np.ndarray, C: np.ndarray, poles, *, name: str = "observer poles",
                   rtol: float = 1e-6) -> np.ndarray:
    """Output-injection gain ``L`` with ``eig(A - L C) = poles``; shape (n, p).

    The dual problem, :func:`place` on ``(A^T, C^T)``.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        System matrix.
    C : ndarray, shape (p, n)
        Output matrix.
    poles : sequence of complex, length n
        The requested spectrum of ``A - L C``, closed under conjugation.
    name : str, default "observer poles"
        What the poles are, for the error messages.
    rtol : float, default 1e-6
        Tolerance of the achieved spectrum, as in :func:`place`.

    Returns
    -------
    L : ndarray, shape (n, p)
        The gain.

    Raises
    ------
    UnobservableError
        When ``(A, C)`` has unobservable modes (named in the message).
    UnassignableSpectrumError
        As :func:`place`.
    """
    bad = unobservable_modes(A, C)
    if bad.size:
        raise UnobservableError(
            f"the pair (A, C) is not observable: the modes {fmt_eigs(bad)} do not appear in the "
            f"measured outputs, so the {name} cannot be assigned; measure more outputs or "
            "design on an observable model")
    return place(A.T, C.T, poles, name=name, rtol=rtol).T


def _spectrum_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance of a greedy one-to-one matching of two spectra."""
    b = list(b)
    worst = 0.0
    for z in a:
        d = [abs(z - w) for w in b]
        i = int(np.argmin(d))
        worst = max(worst, d[i])
        b.pop(i)
    return worst


def spectrum_distance(a, b) -> float:
    """Largest distance of a one-to-one matching of spectra ``a`` and ``b`` (same length)."""
    a, b = sort_eigenvalues(a), sort_eigenvalues(b)
    if a.size != b.size:
        raise DimensionError(f"spectra of different sizes {a.size} and {b.size}")
    return _spectrum_distance(a, b)
