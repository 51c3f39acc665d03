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
    """Weights of the ``u_dc`` LQG design (the additional controller (24)).

    Passed as ``u_dc=`` to :func:`~adaug.synthesis.augmented_design`, which designs ``u_dc``
    with :func:`lqg_compensator`: an LQR with state weight
    ``Q = q_y cbar_y cbar_y^T + q_E S^-T S^-1`` and input weight ``r``, and a Kalman filter
    with process noise ``W = w_b bbar bbar^T + w_E S S^T`` and measurement noise ``v I``
    (``S`` the design's error coordinates, ``E = S E_own``). The paper designs ``u_dc`` as an
    LQG for the disks of the torsional pendulum and leaves it out (``u_dc = 0``) for the
    inverted pendulum.

    Parameters
    ----------
    q_y : float
        Weight on the tracking error ``y_l - y`` (1/unit of y^2), ``>= 0``.
    q_E : float
        Small weight on the whole error vector (makes ``Q > 0``), in the design's error
        coordinates; ``> 0``.
    r : float
        Weight of ``u_dc^2`` (1/unit of u^2), ``> 0``.
    w_b : float
        Process-noise intensity along ``bbar`` (the channel of ``u_nn - Delta_1``), ``>= 0``.
    w_E : float
        Process-noise intensity on every error state (in the design's error coordinates),
        ``> 0``.
    v : float
        Measurement-noise intensity on every entry of ``z`` (15), ``> 0``.

    Raises
    ------
    DimensionError
        When a weight is not a finite scalar, or ``r``, ``v``, ``q_E``, ``w_E`` are not
        positive, or ``q_y``, ``w_b`` negative.

    Examples
    --------
    >>> import control
    >>> import numpy as np
    >>> from adaug.modeling import LinearNormalForm
    >>> from adaug.synthesis import LQGWeights, LinearController, NNSettings, augmented_design
    >>> weights = LQGWeights(q_y=100.0, q_E=1e-3, r=1.0, w_b=10.0, w_E=1e-3, v=1e-4)
    >>> model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
    >>> ctl = LinearController.pole_placement(model, model.C, [-1, -2], [-5, -6])
    >>> d = augmented_design(model, ctl, nn=NNSettings(n_hidden=3), observer_poles=[-20, -25],
    ...                      u_dc=weights)

    The LQG is of the error dynamics (14), so its order is that of ``E``, ``m + n_c = 4``,
    and the redefined error dynamics (25) have ``2 * 4`` states; their matrix ``L`` (26) is
    Hurwitz:

    >>> d.compensator.n_dc, d.n_error
    (4, 8)
    >>> bool(np.all(d.compensator.L_eigenvalues.real < 0))
    True
    >>> LQGWeights(q_y=1.0, q_E=1.0, r=0.0, w_b=1.0, w_E=1.0, v=1.0)
    Traceback (most recent call last):
    ...
    adaug.errors.DimensionError: r, v, q_E and w_E must be > 0 (positive definite weights); ...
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
        """The weights as a JSON-friendly dict.

        Returns
        -------
        dict of str to float
            Keys ``"q_y"``, ``"q_E"``, ``"r"``, ``"w_b"``, ``"w_E"``, ``"v"``.
        """
        return {k: getattr(self, k) for k in ("q_y", "q_E", "r", "w_b", "w_E", "v")}


@dataclass(frozen=True)
class ErrorCompensator:
    """The controller (24) and the closed error-dynamics matrix (26).

    ``x_dc' = A_dc x_dc + B_dc z``, ``u_dc = c_dc^T x_dc + d_dc z`` with ``z`` of (15). Made
    by :func:`lqg_compensator`.

    Parameters
    ----------
    A_dc : ndarray, shape (n_dc, n_dc)
        Dynamics of ``x_dc`` (1/s).
    B_dc : ndarray, shape (n_dc, p + n_c)
        Input matrix of ``z``.
    c_dc : ndarray, shape (n_dc,)
        Output vector (units of u per unit of ``x_dc``).
    d_dc : ndarray, shape (p + n_c,)
        Feedthrough of ``z`` (units of u per unit of ``z``).
    L : ndarray, shape (m + n_c + n_dc, m + n_c + n_dc)
        Eq. (26): the matrix of the redefined error dynamics (25).
    L_eigenvalues : ndarray of complex, sorted
        Eigenvalues of ``L`` (1/s).
    weights : LQGWeights, optional
        The weights it was designed with; None for a compensator given otherwise.

    Raises
    ------
    DimensionError
        When the shapes disagree.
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
        """Order of the compensator (the length of ``x_dc``)."""
        return self.A_dc.shape[0]


def error_dynamics_matrix(reference: ReferenceModel, A_dc, B_dc, c_dc, d_dc) -> np.ndarray:
    """``L`` of eq. (26) for a given controller (24).

    Parameters
    ----------
    reference : ReferenceModel
        Gives ``Abar``, ``bbar`` and ``Cbar``.
    A_dc : array_like, shape (n_dc, n_dc)
        Compensator dynamics.
    B_dc : array_like, shape (n_dc, p + n_c)
        Its input matrix of ``z``.
    c_dc : array_like, shape (n_dc,)
        Its output vector.
    d_dc : array_like, shape (p + n_c,)
        Its feedthrough of ``z``.

    Returns
    -------
    ndarray, shape (m + n_c + n_dc, m + n_c + n_dc)
        ``[[Abar + bbar d_dc Cbar, bbar c_dc^T], [B_dc Cbar, A_dc]]``.
    """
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

    Parameters
    ----------
    reference : ReferenceModel
        Gives ``Abar``, ``bbar``, ``cbar_y`` and ``Cbar`` of the error dynamics (14).
    weights : LQGWeights
        The design weights.
    coordinates : array_like, shape (m + n_c, m + n_c), optional
        ``S`` (invertible); default the identity.

    Returns
    -------
    ErrorCompensator
        ``A_dc = Abar - bbar K_dc - L_dc Cbar``, ``B_dc = L_dc``, ``c_dc = -K_dc``,
        ``d_dc = 0`` (order ``n_dc = m + n_c``), with ``L`` of (26) and its eigenvalues.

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
