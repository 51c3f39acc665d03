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

    Decided scale-free: ``A`` balanced by a diagonal similarity and ``B`` brought to the size
    of ``A`` (:func:`adaug.modeling.linear.balanced`; neither changes the rank), then
    ``sigma_min <= tol sigma_max`` of the PBH matrix.
    """
    n = A.shape[0]
    Ab, Bb, _ = balanced(A, B, np.zeros((0, n)))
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
    """Eigenvalues ``lam`` of ``A`` with ``rank [A - lam I; C] < n`` (PBH test)."""
    return uncontrollable_modes(A.T, C.T, tol)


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
        ``max(1, max abs(poles))``.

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
    K = np.real_if_close(res.gain_matrix)
    got = eigenvalues(A - B @ K)
    err = _spectrum_distance(got, p)
    if err > rtol * max(1.0, float(np.abs(p).max())):
        raise UnassignableSpectrumError(
            f"pole placement of the {name} is inaccurate: requested {fmt_eigs(p)}, obtained "
            f"{fmt_eigs(got)} (the pair is nearly uncontrollable); move the poles or rescale")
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
