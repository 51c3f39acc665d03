"""The sign of the adaptation signal at DC, and a weight of (16) that keeps it.

The weight law (22) is driven by ``E_hat^T P bbar``. A constant residual ``w = u_ad - Delta_1``
(stiction, a bias: what the NN must cancel first) gives the true error of (14) the steady state
``E_ss = -Abar^-1 bbar w`` and, by (16), ``E_ss^T P bbar = E_ss^T Q E_ss / 2 > 0``: the law
integrates so as to cancel ``w``. The observer does not see ``w`` (an unmeasured input of (21)
and (33)), so its estimate is off by ``eps_ss = -(A_o - K C_o)^-1 B_w w`` in steady state, and
``E_hat_ss^T P bbar`` can have the other sign: then the law integrates the wrong way at low
frequency (the middle disk of the paper: -124.9 against +0.239).

:func:`adaptation_dc_gain` computes both gains; :func:`sign_preserving_weight` chooses ``Q`` of
(16) by a semidefinite program so that the observed gain is at least a given fraction of the
true one, for the observer as designed.
"""

from __future__ import annotations

import numpy as np

from adaug.errors import DesignInfeasible, NotHurwitzError


def _dc_vectors(reference, observer) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(bbar, E_ss, eps_ss)`` for a unit constant residual (see the module docstring)."""
    bb = np.asarray(reference.bbar, dtype=float).reshape(-1)
    E = -np.linalg.solve(reference.Abar, bb)
    m = observer.error_matrix.shape[0]
    eps = np.zeros_like(E)
    eps[:m] = -np.linalg.solve(observer.error_matrix, bb[:m])
    return bb, E, eps


def adaptation_dc_gain(design) -> tuple[float, float]:
    """DC gain from a constant residual ``u_ad - Delta_1`` to the adaptation signal of (22).

    Returns
    -------
    (true, observed) : tuple of float
        ``E_ss^T P bbar`` with the true error of (14) (positive by (16)) and
        ``E_hat_ss^T P bbar`` with the estimate of the design's observer (units of ``P``
        times the error per unit of ``u``). A negative ``observed`` gain means that the
        weight law (22) integrates the wrong way at low frequency.
    """
    bb, E, eps = _dc_vectors(design.reference, design.observer)
    Pb = design.P @ bb
    return float(E @ Pb), float((E - eps) @ Pb)


def sign_preserving_weight(reference, observer, *, ratio: float = 0.5,
                           floor: float = 1e-3) -> np.ndarray:
    """A weight ``Q`` of (16) whose ``P`` keeps the observed DC gain >= ``ratio`` x the true.

    Maximises the observed gain ``(E_ss - eps_ss)^T P bbar`` over ``Q >= floor I``,
    ``trace Q = n``, subject to ``Abar^T P + P Abar + Q = 0`` and the ratio (a semidefinite
    program in ``(P, Q)``, cvxpy with Clarabel), then re-solves (16) with SciPy for the ``Q``
    found, checks the ratio on that ``P``, and scales ``Q`` so that ``P`` has unit spectral
    norm (as :func:`~adaug.synthesis.design.unit_P_weight`).

    Parameters
    ----------
    reference : ReferenceModel
    observer : ErrorObserver
        The observer the controller will run (its bias is what the weight must tolerate).
    ratio : float in (0, 1], default 0.5
        Least observed gain as a fraction of the true gain.
    floor : float, default 1e-3
        Least eigenvalue of ``Q`` before scaling (``Q`` stays positive definite).

    Returns
    -------
    ndarray, shape (n, n)

    Raises
    ------
    NotHurwitzError
        ``Abar`` is not Hurwitz (no ``P`` exists).
    DesignInfeasible
        No such ``Q`` exists for this observer (move its poles, or lower ``ratio``).
    """
    import cvxpy as cp
    import scipy.linalg as sla

    if not 0 < ratio <= 1:
        raise ValueError(f"ratio must be in (0, 1], got {ratio!r}")
    if not reference.hurwitz:
        raise NotHurwitzError("sign_preserving_weight: Abar is not Hurwitz, so (16) has no "
                              "solution P; fix the controller or the model first")
    A = np.asarray(reference.Abar, dtype=float)
    n = A.shape[0]
    bb, E, eps = _dc_vectors(reference, observer)
    Q = cp.Variable((n, n), symmetric=True)
    P = cp.Variable((n, n), symmetric=True)
    observed, true = (E - eps) @ P @ bb, E @ P @ bb
    prob = cp.Problem(cp.Maximize(observed),
                      [A.T @ P + P @ A + Q == 0, Q >> floor * np.eye(n), cp.trace(Q) == n,
                       observed >= ratio * true])
    try:
        prob.solve(solver="CLARABEL")
    except cp.error.SolverError:
        prob = None
    if prob is None or prob.status not in ("optimal", "optimal_inaccurate") or Q.value is None:
        raise DesignInfeasible(
            f"no weight Q of (16) keeps the observed DC gain of the adaptation signal at "
            f"{ratio:g} x the true one for this observer (eigenvalues "
            f"{np.round(observer.eigenvalues, 3)}); move the observer poles or lower ratio")
    Qv = 0.5 * (Q.value + Q.value.T)
    w = np.linalg.eigvalsh(Qv)
    if w.min() <= 0:
        raise DesignInfeasible(f"the weight found is not positive definite (least eigenvalue "
                               f"{w.min():.3g}); raise floor")
    Pv = sla.solve_continuous_lyapunov(A.T, -Qv)
    got, want = float((E - eps) @ Pv @ bb), float(E @ Pv @ bb)
    if not got >= ratio * want * (1 - 1e-6):
        raise DesignInfeasible(f"the weight found gives an observed DC gain {got:.4g} below "
                               f"{ratio:g} x the true {want:.4g} when (16) is re-solved; the "
                               "problem is ill-conditioned: move the observer poles")
    return Qv / float(np.linalg.eigvalsh(0.5 * (Pv + Pv.T)).max())
