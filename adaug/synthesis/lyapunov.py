"""The Lyapunov matrix ``P`` of eq. (16), ``Abar^T P + P Abar + Q = 0``, solved twice.

Once by ``scipy.linalg.solve_continuous_lyapunov`` (Bartels-Stewart) and once as a convex
feasibility problem in cvxpy (solver Clarabel): the equation as an equality constraint together
with the LMI ``P >= eps I``. The cvxpy answer is treated as a certificate to be checked, not
trusted by its status: its residual is recomputed, and a solver failure is reported in
:attr:`LyapunovSolution.cvxpy_status` with ``P_cvxpy = None``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.linalg as sla

from adaug.arrays import as_matrix
from adaug.errors import DimensionError, NotHurwitzError
from adaug.synthesis.poles import check_hurwitz


def lyapunov_residual(Abar: np.ndarray, P: np.ndarray, Q: np.ndarray) -> float:
    """``||Abar^T P + P Abar + Q|| / (2 ||Abar|| ||P|| + ||Q||)`` (Frobenius norms).

    The residual of eq. (16) relative to the size of its terms: of the order of the machine
    precision for an accurate solution.

    Parameters
    ----------
    Abar : ndarray, shape (n, n)
        The matrix of (16).
    P : ndarray, shape (n, n)
        A candidate solution.
    Q : ndarray, shape (n, n)
        The weight.

    Returns
    -------
    float
        The relative residual (dimensionless, >= 0).
    """
    R = Abar.T @ P + P @ Abar + Q
    den = 2 * np.linalg.norm(Abar) * np.linalg.norm(P) + np.linalg.norm(Q)
    return float(np.linalg.norm(R) / den)


@dataclass(frozen=True)
class LyapunovSolution:
    """``P`` of eq. (16) for a given ``Q`` with its checks.

    Made by :func:`solve_lyapunov`.

    Parameters
    ----------
    Q : ndarray, shape (n, n)
        Symmetric positive definite weight of (16).
    P : ndarray, shape (n, n)
        SciPy solution, symmetrised; the one the design uses.
    P_cvxpy : ndarray, shape (n, n) or None
        cvxpy/Clarabel solution (also when "optimal_inaccurate": its difference from SciPy's
        is reported); None when the solver did not report success.
    cvxpy_status : str
        Solver status as reported (``"optimal"`` on success, else the failure or exception).
    residual : float
        Relative residual of ``P`` (see :func:`lyapunov_residual`).
    residual_cvxpy : float
        Same for ``P_cvxpy`` (nan when absent).
    P_eigenvalues : ndarray, shape (n,)
        Eigenvalues of ``P``, ascending (all > 0).
    P_eigenvalues_cvxpy : ndarray, shape (n,) or None
        Eigenvalues of ``P_cvxpy``, ascending (None when absent).
    relative_difference : float
        ``||P - P_cvxpy|| / ||P||`` (Frobenius; nan when ``P_cvxpy`` is absent).
    eigenvalue_difference : float, default nan
        ``max(abs(eig(P) - eig(P_cvxpy))) / max(eig(P))`` (nan when ``P_cvxpy`` is absent).

    Raises
    ------
    DimensionError
        When ``Q``, ``P`` or ``P_cvxpy`` are not square of one size.
    """

    Q: np.ndarray
    P: np.ndarray
    P_cvxpy: np.ndarray | None
    cvxpy_status: str
    residual: float
    residual_cvxpy: float
    P_eigenvalues: np.ndarray
    P_eigenvalues_cvxpy: np.ndarray | None
    relative_difference: float
    eigenvalue_difference: float = float("nan")

    def __post_init__(self) -> None:
        n = self.Q.shape[0]
        for name in ("Q", "P"):
            object.__setattr__(self, name, as_matrix(name, getattr(self, name), (n, n)))
        if self.P_cvxpy is not None:
            object.__setattr__(self, "P_cvxpy", as_matrix("P_cvxpy", self.P_cvxpy, (n, n)))

    @property
    def cvxpy_ok(self) -> bool:
        """Whether the cvxpy cross-check produced a solution (``P_cvxpy`` is not None)."""
        return self.P_cvxpy is not None


def solve_lyapunov(Abar, Q=None, *, use_cvxpy: bool = True, eps: float = 1e-9,
                   coordinates=None) -> LyapunovSolution:
    """Solve eq. (16) for ``P = P^T > 0``.

    With ``coordinates`` ``S`` (``E = S E_S``) both solvers work on ``S^-1 Abar S`` and
    ``S^T Q S`` (a design's physical coordinates, where a badly scaled normal form is well
    conditioned) and ``P = S^-T P_S S^-1`` is returned; residuals are those of (16) itself.

    Parameters
    ----------
    Abar : array_like, shape (n, n)
        Hurwitz reference-model matrix (9).
    Q : array_like, shape (n, n), optional
        Symmetric positive definite; default the identity.
    use_cvxpy : bool
        Also solve with cvxpy/Clarabel (the cross-check).
    eps : float
        Margin of the LMI ``P >= eps ||Q|| I`` in the cvxpy problem.
    coordinates : array_like, shape (n, n), optional
        ``S`` (invertible).

    Returns
    -------
    LyapunovSolution

    Raises
    ------
    NotHurwitzError
        When ``Abar`` is not Hurwitz (no positive definite solution exists) or ``P`` is not
        positive definite.
    DimensionError
        Wrong shapes, or ``Q`` not symmetric positive definite.
    """
    A = np.asarray(Abar, dtype=float)
    n = A.shape[0] if A.ndim == 2 else -1
    A = as_matrix("Abar", A, (n, n))
    Q = np.eye(n) if Q is None else as_matrix("Q", Q, (n, n))
    _check_spd("Q", Q)
    check_hurwitz("Abar", A, "eq. (16) has a positive definite solution only for a Hurwitz "
                             "Abar; fix the linear controller first")
    S = np.eye(n) if coordinates is None else as_matrix("coordinates", coordinates, (n, n))
    Si = np.linalg.inv(S)
    Ao, Qo = Si @ A @ S, S.T @ Q @ S
    Qo = 0.5 * (Qo + Qo.T)

    def back(Po: np.ndarray) -> np.ndarray:
        Pn = Si.T @ Po @ Si
        return 0.5 * (Pn + Pn.T)

    Po = sla.solve_continuous_lyapunov(Ao.T, -Qo)
    P = back(Po)
    wP = np.linalg.eigvalsh(P)
    if wP[0] <= 0.0:
        raise NotHurwitzError(f"P of eq. (16) is not positive definite (eigenvalues {wP}); "
                              "Abar is numerically unstable")
    res = lyapunov_residual(A, P, Q)
    Pc, status, res_c, wPc = None, "not run", float("nan"), None
    diff = ediff = float("nan")
    if use_cvxpy:
        # solved where SciPy's P has a unit diagonal (D P D, D diagonal, powers of 2): an
        # interior-point solver cannot resolve a P whose eigenvalues span 1e-5 to 2e7, nor
        # meet P >= eps I on it, until that scale is taken out
        diag = np.diag(Po).copy()
        d = np.where(diag > 0, 2.0 ** np.round(-0.5 * np.log2(np.where(diag > 0, diag, 1.0))),
                     1.0)
        Pc, status = _cvxpy_lyapunov((Ao / d[:, None]) * d[None, :],
                                     d[:, None] * Qo * d[None, :], eps)
        Pc = None if Pc is None else back(Pc / d[:, None] / d[None, :])
        if Pc is not None:
            res_c = lyapunov_residual(A, Pc, Q)
            wPc = np.linalg.eigvalsh(Pc)
            diff = float(np.linalg.norm(P - Pc) / np.linalg.norm(P))
            ediff = float(np.abs(wP - wPc).max() / wP[-1])
    return LyapunovSolution(Q, P, Pc, status, res, res_c, wP, wPc, diff, ediff)


def _check_spd(name: str, Q: np.ndarray) -> None:
    if not np.allclose(Q, Q.T, rtol=1e-12, atol=0.0):
        raise DimensionError(f"{name} must be symmetric; found asymmetry "
                             f"{np.abs(Q - Q.T).max():.3g}")
    w = np.linalg.eigvalsh(Q)
    if w[0] <= 0.0:
        raise DimensionError(f"{name} must be positive definite; smallest eigenvalue {w[0]:.3g}")


def _cvxpy_lyapunov(A: np.ndarray, Q: np.ndarray, eps: float) -> tuple[np.ndarray | None, str]:
    """Equality ``A^T P + P A + Q = 0`` and LMI ``P >= eps I`` with Clarabel.

    The problem is scaled by ``s = ||A||``, ``q = ||Q||`` (``A/s``, ``Q/q``; ``P = (q/s) Ps``)
    so that the solver sees entries of order one; the returned ``P`` is unscaled.
    """
    n = A.shape[0]
    s = float(np.linalg.norm(A, 2)) or 1.0
    q = float(np.linalg.norm(Q, 2))
    As, Qs = A / s, Q / q
    Ps = cp.Variable((n, n), symmetric=True)
    cons = [As.T @ Ps + Ps @ As + Qs == 0, Ps >> eps * np.eye(n)]
    prob = cp.Problem(cp.Minimize(0), cons)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "may be inaccurate": checked below
            prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:  # reported, not raised: scipy's P stands
        return None, f"solver error: {exc}"
    status = str(prob.status)
    if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or Ps.value is None:  # compared below
        return None, status
    P = (q / s) * np.asarray(Ps.value)
    return 0.5 * (P + P.T), status
