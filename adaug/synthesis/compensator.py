"""The optional additional controller ``u_dc`` (23)-(26) on the error dynamics (14).

``x_dc' = A_dc x_dc + B_dc z``, ``u_dc = c_dc^T x_dc + d_dc z`` with ``z = Cbar E`` (15). It
is designed here as an LQG controller for ``E' = Abar E + bbar u_dc + noise``, ``z = Cbar E``:
``u_dc = -K_dc E_hat`` with a Kalman filter ``L_dc``, i.e. ``A_dc = Abar - bbar K_dc - L_dc Cbar``,
``B_dc = L_dc``, ``c_dc = -K_dc``, ``d_dc = 0``. The redefined error dynamics (25) have the
matrix (26)::

    L = [[Abar + bbar d_dc Cbar, bbar c_dc^T],
         [B_dc Cbar,              A_dc       ]],

assembled and checked Hurwitz.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from adaug.arrays import as_matrix, as_vector
from adaug.errors import DimensionError
from adaug.synthesis.poles import check_hurwitz
from adaug.synthesis.reference_model import ReferenceModel


@dataclass(frozen=True)
class LQGWeights:
    """Weights of the ``u_dc`` LQG design.

    Attributes
    ----------
    q_y : float
        State weight ``Q = q_y cbar_y cbar_y^T + q_E I`` on the tracking error ``y_l - y``.
    q_E : float
        Small weight on the whole error vector (makes ``Q > 0``), in the design's error
        coordinates.
    r : float
        Weight of ``u_dc^2`` (1/units of u^2).
    w_b : float
        Process-noise intensity along ``bbar`` (the channel of ``u_nn - Delta_1``).
    w_E : float
        Process-noise intensity on every error state (in the design's error coordinates).
    v : float
        Measurement-noise intensity on every entry of ``z``.
    """

    q_y: float
    q_E: float
    r: float
    w_b: float
    w_E: float
    v: float

    def __post_init__(self) -> None:
        for name in ("q_y", "q_E", "r", "w_b", "w_E", "v"):
            as_vector(name, getattr(self, name), 1)  # finite scalar
        if self.r <= 0 or self.v <= 0 or self.q_E <= 0 or self.w_E <= 0:
            raise DimensionError("r, v, q_E and w_E must be > 0 (positive definite weights); "
                                 f"found r={self.r}, v={self.v}, q_E={self.q_E}, w_E={self.w_E}")
        if self.q_y < 0 or self.w_b < 0:
            raise DimensionError(f"q_y and w_b must be >= 0; found {self.q_y}, {self.w_b}")

    def as_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("q_y", "q_E", "r", "w_b", "w_E", "v")}


@dataclass(frozen=True)
class ErrorCompensator:
    """The controller (24) and the closed error-dynamics matrix (26).

    Attributes
    ----------
    A_dc : ndarray, shape (n_dc, n_dc)
    B_dc : ndarray, shape (n_dc, p + n_c)
    c_dc : ndarray, shape (n_dc,)
    d_dc : ndarray, shape (p + n_c,)
    L : ndarray, shape (m + n_c + n_dc, m + n_c + n_dc)
        Eq. (26).
    L_eigenvalues : ndarray of complex, sorted
    weights : LQGWeights or None
    """

    A_dc: np.ndarray
    B_dc: np.ndarray
    c_dc: np.ndarray
    d_dc: np.ndarray
    L: np.ndarray
    L_eigenvalues: np.ndarray
    weights: LQGWeights | None = None

    def __post_init__(self) -> None:
        n = self.A_dc.shape[0]
        object.__setattr__(self, "A_dc", as_matrix("A_dc", self.A_dc, (n, n)))
        B = as_matrix("B_dc", self.B_dc, (n, None))
        object.__setattr__(self, "B_dc", B)
        object.__setattr__(self, "c_dc", as_vector("c_dc", self.c_dc, n))
        object.__setattr__(self, "d_dc", as_vector("d_dc", self.d_dc, B.shape[1]))

    @property
    def n_dc(self) -> int:
        return self.A_dc.shape[0]


def error_dynamics_matrix(reference: ReferenceModel, A_dc, B_dc, c_dc, d_dc) -> np.ndarray:
    """``L`` of eq. (26) for a given controller (24)."""
    Ab, b, Cb = reference.Abar, reference.bbar.reshape(-1, 1), reference.Cbar
    d = np.asarray(d_dc, dtype=float).reshape(1, -1)
    c = np.asarray(c_dc, dtype=float).reshape(1, -1)
    return np.block([[Ab + b @ d @ Cb, b @ c], [np.asarray(B_dc) @ Cb, np.asarray(A_dc)]])


def lqg_compensator(reference: ReferenceModel, weights: LQGWeights, *, coordinates=None
                    ) -> ErrorCompensator:
    """LQG design of ``u_dc`` on ``(Abar, bbar, Cbar)`` (``control.lqr``, ``control.lqe``).

    ``coordinates``: ``S`` of ``E = S E_own`` (the design's error coordinates, default the
    identity); the regularising weights ``q_E`` and ``w_E`` act on every state of ``E_own``
    (``q_E S^-T S^-1`` and ``w_E S S^T`` in the coordinates of ``Abar``), so that a badly
    scaled normal form does not make the filter's gains and the Lyapunov matrix of (26)
    ill-conditioned.

    Raises
    ------
    NotHurwitzError
        When ``L`` of (26) is not Hurwitz (cannot happen for a consistent LQG; checked anyway).
    """
    Ab, Cb = reference.Abar, reference.Cbar
    n, q = Ab.shape[0], Cb.shape[0]
    b = reference.bbar.reshape(-1, 1)
    cy = reference.cbar_y.reshape(-1, 1)
    S = np.eye(n) if coordinates is None else as_matrix("coordinates", coordinates, (n, n))
    Si = np.linalg.inv(S)
    Q = weights.q_y * (cy @ cy.T) + weights.q_E * (Si.T @ Si)
    K, _, _ = control.lqr(Ab, b, 0.5 * (Q + Q.T), np.array([[weights.r]]))
    W = weights.w_b * (b @ b.T) + weights.w_E * (S @ S.T)
    Lk, _, _ = control.lqe(Ab, np.eye(n), Cb, W, weights.v * np.eye(q))
    K, Lk = np.asarray(K), np.asarray(Lk)
    A_dc = Ab - b @ K - Lk @ Cb
    c_dc, d_dc = -K[0], np.zeros(q)
    Lmat = error_dynamics_matrix(reference, A_dc, Lk, c_dc, d_dc)
    w = check_hurwitz("the error-dynamics matrix L of eq. (26)", Lmat,
                      "change the u_dc weights")
    return ErrorCompensator(A_dc, Lk, c_dc, d_dc, Lmat, w, weights)
