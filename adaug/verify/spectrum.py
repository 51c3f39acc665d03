"""Rigorous enclosures of eigenvalues (python-flint ``acb_mat.eig``, ball arithmetic).

The float64 matrices a design computes are taken as exact data; ``acb_mat.eig`` returns balls
that provably contain every eigenvalue of that data (van der Hoeven and Mourrain's method,
clusters handled with ``multiple=True``). The precision is raised (64 to 1024 bits) until
every eigenvalue is isolated, so a badly scaled or highly non-normal matrix (the sampled
adaptive loop of the middle disk has a Lyapunov matrix of condition 1e13) gets a conclusive
answer where float64 rounding allowances cannot give one. Matrices are first balanced by an
exact diagonal similarity (powers of two), which leaves the spectrum unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import flint
import numpy as np
import scipy.linalg as sla

PRECISIONS = (64, 128, 256, 512, 1024)


@dataclass(frozen=True)
class SpectrumEnclosure:
    """Rigorous bounds of the eigenvalues of a real square matrix.

    Returned by :func:`enclose_eigenvalues`; the Hurwitz, Schur and Lyapunov-certificate tests
    of :mod:`adaug.verify` decide on it (:func:`hurwitz`, :func:`schur`,
    :func:`check_lyapunov_certificate`).

    Parameters
    ----------
    real : ndarray, shape (n, 2)
        ``[lower, upper]`` of the real part of each eigenvalue (one row per ball; NaN when
        the enclosure failed).
    modulus : ndarray, shape (n, 2)
        ``[lower, upper]`` of ``|lambda|``.
    midpoints : ndarray of complex, shape (n,)
        The centres of the balls (float approximations of the eigenvalues).
    precision : int
        Bits at which every eigenvalue was isolated (0: it failed at every precision tried).
    """

    real: np.ndarray
    modulus: np.ndarray
    midpoints: np.ndarray
    precision: int

    @property
    def ok(self) -> bool:
        """Whether every eigenvalue was isolated (``precision > 0``)."""
        return self.precision > 0


def _bounds(x) -> tuple[float, float]:
    return float(x.lower()), float(x.upper())


def enclose_eigenvalues(A, *, balance: bool = True) -> SpectrumEnclosure:
    """Balls containing the eigenvalues of ``A`` (see the module docstring).

    The working precision is raised through 64, 128, 256, 512 and 1024 bits until
    ``acb_mat.eig`` isolates every eigenvalue in a finite ball.

    Parameters
    ----------
    A : array_like, shape (n, n), or callable
        A float matrix (its entries are taken as exact data), or a callable
        ``prec -> flint.arb_mat`` giving a ball matrix at that precision (then every matrix
        in the balls is covered, and nothing is balanced).
    balance : bool
        Balance a float ``A`` first by an exact diagonal similarity (powers of two; the
        spectrum is unchanged). Default True.

    Returns
    -------
    SpectrumEnclosure
        One row per eigenvalue (with multiplicity); ``precision == 0`` and NaN bounds when the
        eigenvalues could not be isolated at 1024 bits.

    Examples
    --------
    The companion matrix of ``(s + 1)(s + 2) = s^2 + 3 s + 2`` has the eigenvalues -1 and -2:

    >>> import numpy as np
    >>> from adaug.verify import enclose_eigenvalues
    >>> enc = enclose_eigenvalues(np.array([[0.0, 1.0], [-2.0, -3.0]]))
    >>> enc.ok, np.sort(np.round(enc.midpoints.real, 9))
    (True, array([-2., -1.]))
    >>> lo, hi = enc.real[np.argsort(enc.midpoints.real)].T
    >>> bool(np.all((lo <= [-2.0, -1.0]) & ([-2.0, -1.0] <= hi)))   # the balls contain them
    True
    """
    make = A if callable(A) else None
    if make is None:
        A = np.asarray(A, dtype=float)
        n = A.shape[0]
        if balance and n:
            A, _ = sla.matrix_balance(A, permute=False)  # exact: scaling by powers of two
        rows = A.tolist()
    else:
        n = make(PRECISIONS[0]).nrows()
    if n == 0:
        z = np.zeros((0, 2))
        return SpectrumEnclosure(z, z, np.zeros(0, dtype=complex), PRECISIONS[0])
    old = flint.ctx.prec
    try:
        for prec in PRECISIONS:
            flint.ctx.prec = prec
            try:
                M = flint.acb_mat(rows if make is None else make(prec))
                E = M.eig(multiple=True)
            except (ValueError, ZeroDivisionError):
                continue
            if not E or any(not (e.real.is_finite() and e.imag.is_finite()) for e in E):
                continue
            re = np.array([_bounds(e.real) for e in E])
            mod = np.array([_bounds(abs(e)) for e in E])
            mid = np.array([complex(float(e.real.mid()), float(e.imag.mid())) for e in E])
            return SpectrumEnclosure(re, mod, mid, prec)
    finally:
        flint.ctx.prec = old
    nan = np.full((n, 2), np.nan)
    return SpectrumEnclosure(nan, nan, np.full(n, np.nan, dtype=complex), 0)


def arb_matrix(A) -> flint.arb_mat:
    """A float array as an exact ``flint.arb_mat`` (at the current precision)."""
    return flint.arb_mat(np.asarray(A, dtype=float).tolist())
