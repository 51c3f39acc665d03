"""An ultimate-bound estimate for the tracking error and the NN weights (sigma-modification).

The estimate follows the standard sigma-modification argument, for the output layer ``M``
(the inner weights ``N`` held fixed, so the network is linear in ``M``; ``E_hat`` taken as
``E``, so the observer error is not part of it). Write ``u_nn - Delta_1 = M~^T s + d`` with
``M~ = M_hat - M``, ``s = sigma(N^T eta) in (0, 1)^n_h`` and ``|d| <= dbar = 2 sqrt(n_h) Mbar +
eps*`` (``Mbar`` a bound of the ideal weights and ``eps*`` the reconstruction error of
Theorem 1). With ``V = E^T P E + M~^T M~ / Gamma_M``, the error dynamics (14) (with u_dc: (25),
``E`` then ``(E, x_dc)`` and ``P`` that of ``L``), the law (22)
and Assumption 3 for ``x = x_l - E`` (``||Delta_2|| <= gamma_1 ||E|| + gamma_1 X_l + gamma_2``,
``X_l`` a bound of the reference-model state)::

    V' <= -lam ||E||^2 + c ||E|| - k ||M~||^2 + k Mbar^2,
    lam = lambda_min(Q) - 2 ||P B|| gamma_1,  c = 2 (||P bbar|| dbar + ||P B|| (gamma_1 X_l
                                                                              + gamma_2))

so ``V' < 0`` outside ``(lam/2) ||E||^2 + k ||M~||^2 <= rho = c^2/(2 lam) + k Mbar^2``; hence
ultimately ``V <= V* = lambda_max(P) 2 rho / lam + rho / (k Gamma_M)`` and
``||E|| <= sqrt(V* / lambda_min(P))``, ``||M_hat|| <= Mbar + sqrt(Gamma_M V*)``. The bound
needs ``lam > 0``. ``Mbar`` and ``eps*`` exist by Theorem 1 but are not known: they are
inputs, and every constant used is returned.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from adaug.verify.result import CheckResult

NAME = "ultimate bound (Lyapunov, sigma-modification)"


def reference_state_gain(Abar: np.ndarray, bbar_r: np.ndarray, *, samples: int = 20000
                         ) -> float:
    """``int_0^inf ||e^(Abar t) bbar_r|| dt``, so ``||x_l(t)|| <= this * max|y_c|`` from rest.

    The gain of the reference model (8) from the command ``y_c`` to its state ``x_l``, the
    ``X_l`` of the module docstring per unit command. Evaluated numerically by the trapezoidal
    rule on ``[0, 40 / s]``, ``s = -max Re(lambda(Abar))`` the slowest decay rate (an
    estimate, not a rigorous bound).

    Parameters
    ----------
    Abar : ndarray, shape (n, n)
        ``A_bar`` of eq. (9), Hurwitz (1/s).
    bbar_r : ndarray, shape (n,)
        ``b_bar_r`` of eq. (9), the command input of the reference model.
    samples : int
        Number of time points of the trapezoidal rule. Default 20000.

    Returns
    -------
    float
        The integral (units of ``x_l`` per unit of ``y_c``).
    """
    slow = float(-np.max(np.linalg.eigvals(Abar).real))
    t = np.linspace(0.0, 40.0 / slow, samples)
    step = sla.expm(Abar * (t[1] - t[0]))
    v = np.asarray(bbar_r, dtype=float).copy()
    norms = np.empty(samples)
    for i in range(samples):
        norms[i] = np.linalg.norm(v)
        v = step @ v
    return float(np.sum((norms[1:] + norms[:-1]) / 2) * (t[1] - t[0]))


def ultimate_bound(design, *, M_bar: float, eps_star: float, y_c_max: float,
                   gamma1: float = 0.0, gamma2: float = 0.0) -> CheckResult:
    """Ultimate bounds of ``||E||`` and ``||M_hat||`` for a design (the module's estimate).

    The estimate of the module docstring for an :class:`~adaug.synthesis.AugmentedDesign`.
    Informational in :func:`~adaug.verify.verify_design`: ``M_bar`` and ``eps_star`` of
    Theorem 1 (eq. (18)) exist but are not known, so the result depends on the values given.

    Parameters
    ----------
    design : AugmentedDesign
        The design (its ``P``, ``Q``, ``B_error_unmatched``, NN settings and reference model).
    M_bar : float
        Bound of the ideal output weights ``||M||`` (Theorem 1), units of ``u``.
    eps_star : float
        Reconstruction error bound of Theorem 1 (units of ``u``).
    y_c_max : float
        Largest command magnitude (units of the regulated output).
    gamma1, gamma2 : float
        Assumption 3's constants (0 when ``Delta_2`` is empty): ``gamma1`` in units of
        ``Delta_2`` per unit of ``x``, ``gamma2`` in units of ``Delta_2``. Default 0.

    Returns
    -------
    CheckResult
        ``holds`` with ``numbers["E_bound"]`` (ultimate bound of ``||E||``),
        ``numbers["M_bound"]`` (of ``||M_hat||``) and every constant used; ``margin`` is
        ``lam = lambda_min(Q) - 2 ||P B|| gamma_1``. ``inconclusive`` without ``P`` (NaN
        margin) or when ``lam <= 0`` (no bound).
    """
    ref, nn = design.reference, design.nn
    if design.P is None:
        return CheckResult(name=NAME, status="inconclusive", margin=float("nan"),
                           method="Lyapunov estimate", detail="no P: Abar is not Hurwitz")
    P, Q = design.P, design.Q
    lam_P = np.linalg.eigvalsh(0.5 * (P + P.T))
    lam_Q = float(np.linalg.eigvalsh(0.5 * (Q + Q.T)).min())
    Pb = float(np.linalg.norm(design.adaptation_vector))
    B = design.B_error_unmatched
    PB = float(np.linalg.norm(P @ B, 2)) if B.size else 0.0
    X_l = reference_state_gain(ref.Abar, ref.bbar_r) * y_c_max
    dbar = 2 * np.sqrt(nn.n_hidden) * M_bar + eps_star
    lam = lam_Q - 2 * PB * gamma1
    c = 2 * (Pb * dbar + PB * (gamma1 * X_l + gamma2))
    numbers = {"lambda_min_Q": lam_Q, "lambda_min_P": float(lam_P.min()),
               "lambda_max_P": float(lam_P.max()), "norm_P_bbar": Pb, "norm_P_B": PB,
               "M_bar": M_bar, "eps_star": eps_star, "d_bar": float(dbar), "gamma1": gamma1,
               "gamma2": gamma2, "X_l": X_l, "y_c_max": y_c_max, "k_sigma": nn.k,
               "Gamma_M": nn.gamma_M, "lam": lam, "c": c}
    if lam <= 0:
        return CheckResult(name=NAME, status="inconclusive", margin=lam, numbers=numbers,
                           method="Lyapunov estimate, V = E^T P E + M~^T M~ / Gamma_M",
                           detail=f"no bound: lambda_min(Q) = {lam_Q:.4g} <= 2 ||P B|| "
                                  f"gamma_1 = {2 * PB * gamma1:.4g} (Assumption 3's gamma_1 "
                                  "is too large for this design)")
    rho = c * c / (2 * lam) + nn.k * M_bar**2
    V_star = float(lam_P.max()) * 2 * rho / lam + rho / (nn.k * nn.gamma_M)
    E_bound = float(np.sqrt(V_star / lam_P.min()))
    M_bound = float(M_bar + np.sqrt(nn.gamma_M * V_star))
    numbers |= {"rho": rho, "V_star": V_star, "E_bound": E_bound, "M_bound": M_bound}
    return CheckResult(
        name=NAME, status="holds", margin=lam, numbers=numbers,
        method="Lyapunov estimate, V = E^T P E + M~^T M~ / Gamma_M (module docstring)",
        detail=f"ultimately ||E|| <= {E_bound:.4g} and ||M_hat|| <= {M_bound:.4g} with "
               f"Mbar = {M_bar:.4g}, eps* = {eps_star:.4g}, |y_c| <= {y_c_max:.4g}: an "
               "estimate, conservative, with the constants in numbers")
