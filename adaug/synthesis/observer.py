"""Error observers: the full-order observer (21) and the reduced-order observer (33)/(34).

Full order (21), state ``E_hat`` (m + n_c)::

    E_hat' = Abar E_hat + K (z - Cbar E_hat),         error dynamics Abar - K Cbar.

Reduced order (33), state ``e_hat`` (m) estimating only the model part
``e = (xi_l - xi, z_l - z)``; the controller-state error ``x_cl - x_c`` is known::

    e_hat' = A e_hat + B [u_lc(y_l) - u_lc(y)] + B u_dc + K ((y_l - y)_meas - C_meas e_hat),

with error dynamics ``A - K C_meas`` (the paper's ``K (e_1 - e_hat_1)``; an innovation written
``K (C_meas e_hat - (y_l - y)_meas)`` would give ``A + K C_meas``). The NN then uses
``E_hat = [e_hat; x_cl - x_c]`` (34).

The gain ``K`` comes from pole placement (``scipy.signal.place_poles``) or from an LMI
(cvxpy + Clarabel) that places the spectrum in a region: decay rate ``alpha``
(``Re < -alpha``), a damping cone of half-angle ``cone_angle`` about the negative real axis
(damping ratio ``>= cos(cone_angle)``) and a disk of radius ``radius`` (Chilali and Gahinet's
LMI regions, with ``Y = P K``).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Literal

import cvxpy as cp
import numpy as np

from adaug.errors import DimensionError, UnknownNameError, UnobservableError
from adaug.synthesis.poles import (
    UnassignableSpectrumError,
    as_matrix,
    as_vector,
    eigenvalues,
    fmt_eigs,
    place_observer,
    sort_eigenvalues,
    unobservable_modes,
)
from adaug.synthesis.reference_model import ReferenceModel

ObserverKind = Literal["full-order", "reduced-order"]
KINDS = ("full-order", "reduced-order")


@dataclass(frozen=True)
class PoleRegion:
    """An LMI region for the observer error spectrum.

    Attributes
    ----------
    alpha : float
        Decay rate (1/s): every eigenvalue has ``Re < -alpha``. ``alpha >= 0``.
    cone_angle : float or None
        Half-angle (rad, in (0, pi/2)) of the cone about the negative real axis; the damping
        ratio of every eigenvalue is at least ``cos(cone_angle)``.
    radius : float or None
        Every eigenvalue has ``|lambda| < radius`` (1/s): bounds the observer bandwidth.
    """

    alpha: float = 0.0
    cone_angle: float | None = None
    radius: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.alpha) and self.alpha >= 0.0):
            raise DimensionError(f"alpha must be a finite decay rate >= 0; found {self.alpha}")
        if self.cone_angle is not None and not 0.0 < self.cone_angle < math.pi / 2:
            raise DimensionError(f"cone_angle must be in (0, pi/2) rad; found {self.cone_angle}")
        if self.radius is not None and not (math.isfinite(self.radius) and
                                            self.radius > self.alpha):
            raise DimensionError(f"radius must be finite and larger than alpha = {self.alpha}; "
                                 f"found {self.radius}")

    def contains(self, w, *, slack: float = 1e-9) -> np.ndarray:
        """Boolean array: which eigenvalues lie in the region (within a relative ``slack``)."""
        w = np.asarray(w, dtype=complex)
        scale = max(1.0, float(np.abs(w).max(initial=0.0)))
        ok = w.real < -self.alpha + slack * scale
        if self.cone_angle is not None:
            ok &= np.abs(w.imag) * math.cos(self.cone_angle) <= (
                -w.real * math.sin(self.cone_angle) + slack * scale)
        if self.radius is not None:
            ok &= np.abs(w) < self.radius * (1 + slack)
        return ok

    def as_dict(self) -> dict:
        return {"alpha": self.alpha, "cone_angle": self.cone_angle, "radius": self.radius}


@dataclass(frozen=True)
class ErrorObserver:
    """A designed error observer.

    Attributes
    ----------
    kind : ``"full-order"`` (eq. (21)) or ``"reduced-order"`` (eq. (33))
    A_o : ndarray, shape (n_o, n_o)
        ``Abar`` (full) or the model's ``A`` (reduced).
    C_o : ndarray, shape (p_o, n_o)
        ``Cbar`` (full) or ``C_meas`` (reduced).
    B_o : ndarray, shape (n_o,)
        Where the known input enters: ``bbar`` (full, not used by (21)) or ``B`` (reduced).
    K : ndarray, shape (n_o, p_o)
        Observer gain.
    eigenvalues : ndarray of complex, sorted
        Of the error dynamics ``A_o - K C_o``.
    method : ``"poles"`` or ``"lmi"``
    requested : ndarray of complex or None
        The requested poles (method ``"poles"``).
    region : PoleRegion or None
        The LMI region (method ``"lmi"``).
    """

    kind: str
    A_o: np.ndarray
    C_o: np.ndarray
    B_o: np.ndarray
    K: np.ndarray
    eigenvalues: np.ndarray
    method: str
    requested: np.ndarray | None = None
    region: PoleRegion | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise UnknownNameError(f"unknown observer kind {self.kind!r}; use {KINDS}")
        n = self.A_o.shape[0]
        A = as_matrix("A_o", self.A_o, (n, n))
        C = as_matrix("C_o", self.C_o, (None, n))
        object.__setattr__(self, "A_o", A)
        object.__setattr__(self, "C_o", C)
        object.__setattr__(self, "B_o", as_vector("B_o", self.B_o, n))
        object.__setattr__(self, "K", as_matrix("K", self.K, (n, C.shape[0])))

    @property
    def n(self) -> int:
        """Observer order."""
        return self.A_o.shape[0]

    @property
    def error_matrix(self) -> np.ndarray:
        """``A_o - K C_o``: the estimation-error dynamics."""
        return self.A_o - self.K @ self.C_o

    def derivative(self, state, measured_error, known_input: float = 0.0) -> np.ndarray:
        """Right-hand side of the observer.

        Parameters
        ----------
        state : (n_o,)
            ``E_hat`` (full) or ``e_hat`` (reduced).
        measured_error : (p_o,)
            ``z`` of (15) (full) or ``(y_l - y)_meas`` (reduced).
        known_input : float
            Reduced observer only: ``u_lc(y_l) - u_lc(y) + u_dc`` (units of ``u``).
        """
        x = np.asarray(state, dtype=float)
        zz = np.asarray(measured_error, dtype=float)
        out = self.A_o @ x + self.K @ (zz - self.C_o @ x)
        if self.kind == "reduced-order":
            out = out + self.B_o * known_input
        return out


def _observer(kind: str, A, C, Bv, *, poles, region) -> ErrorObserver:
    if (poles is None) == (region is None):
        raise DimensionError("give exactly one of poles=... (pole placement) or region=... "
                             "(LMI pole region)")
    if poles is not None:
        K = place_observer(A, C, poles, name=f"{kind} observer poles")
        return ErrorObserver(kind, A, C, Bv, K, eigenvalues(A - K @ C), "poles",
                             requested=sort_eigenvalues(poles))
    K = lmi_observer_gain(A, C, region)
    return ErrorObserver(kind, A, C, Bv, K, eigenvalues(A - K @ C), "lmi", region=region)


def full_order_observer(reference: ReferenceModel, *, poles=None,
                        region: PoleRegion | None = None) -> ErrorObserver:
    """The full-order error observer (21) for ``(Abar, Cbar)``; ``m + n_c`` poles or a region.

    Raises
    ------
    UnobservableError
        ``(Abar, Cbar)`` not observable (the modes are named).
    UnassignableSpectrumError
        Wrong number of poles, not conjugate-closed, or an infeasible region.
    """
    return _observer("full-order", reference.Abar, reference.Cbar, reference.bbar,
                     poles=poles, region=region)


def reduced_observer(reference: ReferenceModel, *, poles=None,
                     region: PoleRegion | None = None) -> ErrorObserver:
    """The reduced-order error observer (33) for ``(A, C_meas)`` of the model; ``m`` poles.

    Raises
    ------
    UnobservableError
        ``(A, C_meas)`` not observable (the modes are named).
    UnassignableSpectrumError
        Wrong number of poles, not conjugate-closed, or an infeasible region.
    """
    mdl = reference.model
    return _observer("reduced-order", mdl.A, reference.C_meas, mdl.B[:, 0],
                     poles=poles, region=region)


def lmi_observer_gain(A, C, region: PoleRegion, *, margin: float = 1e-6,
                      p_max: float = 1e3) -> np.ndarray:
    """Gain ``K`` (n, p) that puts ``eig(A - K C)`` in ``region``, by an LMI (cvxpy + Clarabel).

    Variables ``P = P^T >= I`` and ``Y = P K``; with ``M = P A - Y C`` the constraints are
    ``M + M^T + 2 alpha P < 0`` (decay), ``[[-rho P, M], [M^T, -rho P]] < 0`` (disk) and
    ``[[sin(t)(M + M^T), cos(t)(M - M^T)], [cos(t)(M^T - M), sin(t)(M + M^T)]] < 0`` (cone),
    each with the strictness ``margin`` on the problem scaled by ``||A||``, and ``P <= p_max I``
    (bounds the gain). It is a feasibility problem: the interior-point solver returns a point
    well inside the feasible set, so the spectrum is not pushed onto the region's boundary (as
    minimising the gain would). The result is a certificate that is checked, whatever the
    solver status: the eigenvalues of ``A - K C`` must lie in the region.

    Raises
    ------
    UnobservableError
        ``(A, C)`` not observable.
    UnassignableSpectrumError
        Infeasible LMI, solver failure, or a solution that fails the eigenvalue check.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    A = as_matrix("A", A, (n, n))
    C = as_matrix("C", C, (None, n))
    bad = unobservable_modes(A, C)
    if bad.size:
        raise UnobservableError(f"the pair (A, C) is not observable: the modes {fmt_eigs(bad)} "
                                "cannot be moved by an observer gain; measure more outputs")
    p = C.shape[0]
    s = max(1.0, float(np.linalg.norm(A, 2)))
    As = A / s  # scaled problem: eigenvalues of A/s, region scaled by 1/s
    P = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((n, p))
    M = P @ As - Y @ C
    I = np.eye(n)

    def sym(X):
        return 0.5 * (X + X.T)

    cons = [P >> I, sym(M + M.T + 2 * (region.alpha / s) * P) << -margin * I]
    if region.radius is not None:
        rho = region.radius / s
        cons.append(sym(cp.bmat([[-rho * P, M], [M.T, -rho * P]])) << -margin * np.eye(2 * n))
    if region.cone_angle is not None:
        st, ct = math.sin(region.cone_angle), math.cos(region.cone_angle)
        cons.append(sym(cp.bmat([[st * (M + M.T), ct * (M - M.T)],
                                 [ct * (M.T - M), st * (M + M.T)]])) << -margin * np.eye(2 * n))
    cons.append(P << p_max * I)
    prob = cp.Problem(cp.Minimize(0), cons)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "may be inaccurate": checked below
            prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:
        raise UnassignableSpectrumError(f"the observer LMI could not be solved ({exc}); "
                                        "relax the pole region") from exc
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or P.value is None:
        raise UnassignableSpectrumError(
            f"the LMI for the pole region {region.as_dict()} is not solved (status "
            f"{prob.status}; the region conditions with one common P are sufficient, not "
            "necessary); enlarge the radius, widen the cone, lower alpha, or place poles")
    K = s * np.linalg.solve(P.value, Y.value)  # A - K C = s (As - P^-1 Y C)
    w = eigenvalues(A - K @ C)
    if not np.all(region.contains(w)):
        raise UnassignableSpectrumError(
            f"the LMI solver reported {prob.status} but eig(A - K C) = {fmt_eigs(w)} is not in "
            f"the region {region.as_dict()}: the certificate fails; relax the region")
    return K
