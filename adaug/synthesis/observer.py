"""Error observers, designed in discrete time: the full-order observer (21) and the reduced
observer (33)/(34) as the controller runs them, every ``T`` seconds.

The controller samples its measurements and holds its output (zero order), so the error it
estimates obeys, at the sample instants, the sampled dynamics of
:mod:`adaug.synthesis.sampled` exactly. The observers are designed on those matrices
(predictor form, ``o_k`` from the data up to ``k - 1``)::

    o_(k+1) = Phi o_k + Gamma v_k + K (zeta_k - C_o o_k),      error dynamics Phi - K C_o,

reduced order (33): ``o = e_hat`` (m) estimates the model part ``e = (xi_l - xi, z_l - z)``;
``Phi = Ad``, ``Gamma = Bd``, ``C_o = C_meas``, the known input
``v = u_lc(y_l) - u_lc(y) + u_dc`` and ``zeta = (y_l - y)_meas``; the NN uses
``E_hat = [e_hat; x_cl - x_c]`` (34). Full order (21): ``o = E_hat`` (m + n_c),
``Phi = Abar_d``, ``Gamma = bbar_d``, ``C_o = Cbar``, ``v = u_dc`` and ``zeta = z`` of (15).
In both, ``u_nn`` is not a known input: ``u_nn - Delta_1`` is the residual the observer sees
through the measurements, as in (14).

The requested continuous poles ``lambda`` are mapped to ``exp(lambda T)``, so that the observer
error decays as the continuous design would, and the observer is exact at the samples: for a
trajectory of the model, its estimate converges to the sampled error itself. (The zero-order
hold of the *continuous* observer (21)/(33), with the measurement held over the sample, is
not: with the middle disk's gains its estimate of the highest derivative is biased by about
``-K_r T^2 / 12`` times the rate of ``e_1``, tests/test_synthesis_observer.py.)

The gain comes from pole placement (``scipy.signal.place_poles`` on ``(Phi^T, C_o^T)``) or from
an LMI (cvxpy + Clarabel) that puts the spectrum of ``Phi - K C_o`` in a disk of the z-plane
inscribed in the image ``exp(T S)`` of a continuous pole region ``S`` (:class:`PoleRegion`:
decay rate, damping cone, bandwidth), with ``Y = P K`` (the disk LMI of Chilali and Gahinet).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Literal

import cvxpy as cp
import numpy as np

from adaug.arrays import as_matrix, as_vector
from adaug.errors import DimensionError, ParameterError, UnknownNameError, UnobservableError
from adaug.modeling.linear import balancing_scale
from adaug.synthesis.poles import (
    UnassignableSpectrumError,
    conjugate_closed,
    eigenvalues,
    fmt_eigs,
    place_observer,
    sort_eigenvalues,
    unobservable_modes,
)
from adaug.synthesis.reference_model import ReferenceModel
from adaug.synthesis.sampled import SampledReference, sample_reference

ObserverKind = Literal["full-order", "reduced-order"]
KINDS = ("full-order", "reduced-order")

#: a design's sample time must satisfy ``T |lambda| <= T_LAMBDA_MAX`` for every requested
#: observer pole (and for Abar): at least one sample per time constant of the fastest mode,
#: and far from the aliasing limit ``|Im lambda| T = pi``
T_LAMBDA_MAX = 1.0

#: default observer poles: this many times the reference model's fastest pole (modulus)
OBSERVER_POLE_FACTOR = 3.0
#: ... spread as real poles -rho (1, 1 + s, 1 + 2 s, ...) with this step s (distinct poles:
#: one measured output can place a pole once)
OBSERVER_POLE_STEP = 0.1


@dataclass(frozen=True)
class PoleRegion:
    """A region ``S`` of the s-plane for the observer error spectrum (continuous equivalents).

    Given instead of poles to :func:`reduced_observer`, :func:`full_order_observer` or
    :func:`~adaug.synthesis.augmented_design` (``observer_region``): the observer gain is then
    found by an LMI (:func:`lmi_observer_gain`) that puts the z-plane eigenvalues in a disk
    inside ``exp(T S)``.

    Parameters
    ----------
    alpha : float, default 0.0
        Decay rate (1/s): every eigenvalue has ``Re < -alpha``. ``alpha >= 0``.
    cone_angle : float, optional
        Half-angle (rad, in (0, pi/2)) of the cone about the negative real axis; the damping
        ratio of every eigenvalue is at least ``cos(cone_angle)``. None: no cone.
    radius : float, optional
        Every eigenvalue has ``abs(lambda) < radius`` (1/s), ``radius > alpha``: bounds the
        observer bandwidth. None: no bound.

    Raises
    ------
    DimensionError
        When ``alpha < 0``, ``cone_angle`` is outside (0, pi/2) or ``radius <= alpha``.

    Examples
    --------
    Decay faster than 2 1/s, damping at least ``cos(pi/4) = 0.71``, bandwidth below 50 1/s.
    Of the points below, ``-10 + 5i`` is inside, ``-10 + 20i`` is too little damped, ``-1``
    too slow and ``-60`` too fast:

    >>> import math
    >>> from adaug.synthesis import PoleRegion
    >>> region = PoleRegion(alpha=2.0, cone_angle=math.pi / 4, radius=50.0)
    >>> region.contains([-10 + 5j, -10 + 20j, -1.0, -60.0])
    array([ True, False, False, False])

    At ``T = 1 ms`` the z-plane disk of the LMI lies between ``exp(-50 T)`` and
    ``exp(-2 T)``, the images of the region's ends on the real axis:

    >>> q, rho = region.z_disk(1e-3)
    >>> math.exp(-50e-3) < q - rho < q + rho < math.exp(-2e-3)
    True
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
        """Boolean array: which s-plane eigenvalues lie in the region.

        Parameters
        ----------
        w : array_like of complex
            Continuous-time eigenvalues (1/s).
        slack : float, default 1e-9
            Tolerance on each boundary, relative to ``max(1, max abs(w))`` (relative to
            ``radius`` for the bandwidth bound).

        Returns
        -------
        ndarray of bool, shape of ``w``
            True where the eigenvalue satisfies every bound of the region.
        """
        w = np.asarray(w, dtype=complex)
        scale = max(1.0, float(np.abs(w).max(initial=0.0)))
        ok = w.real < -self.alpha + slack * scale
        if self.cone_angle is not None:
            ok &= np.abs(w.imag) * math.cos(self.cone_angle) <= (
                -w.real * math.sin(self.cone_angle) + slack * scale)
        if self.radius is not None:
            ok &= np.abs(w) < self.radius * (1 + slack)
        return ok

    def z_disk(self, T: float) -> tuple[float, float]:
        """Centre ``q`` (real) and radius ``rho`` of a disk ``|z - q| < rho`` inside
        ``exp(T S)``, the largest centred on the real axis (``S`` cut at ``|Im| < pi/T``).

        The boundary of ``S`` is sampled densely, mapped by ``exp(T .)``, and the radius is
        the distance from ``q`` to the nearest mapped point less the sampling spacing, so the
        disk lies inside the image.

        Parameters
        ----------
        T : float
            Sample time (s), > 0.

        Returns
        -------
        q : float
            Centre of the disk, on the positive real axis of the z-plane.
        rho : float
            Its radius, > 0.

        Raises
        ------
        UnassignableSpectrumError
            When no such disk exists (the region is too thin at this ``T``).
        """
        W = math.pi / T
        n = 4000
        pieces = [-self.alpha + 1j * np.linspace(-W, W, n)]  # the decay line
        if self.cone_angle is not None:
            t = np.linspace(0.0, W / math.sin(self.cone_angle), n)
            ray = t * (-math.cos(self.cone_angle) + 1j * math.sin(self.cone_angle))
            pieces += [ray, ray.conj()]
        if self.radius is not None:
            pieces.append(self.radius * np.exp(1j * np.linspace(math.pi / 2, 3 * math.pi / 2, n)))
        x = -self.alpha - np.geomspace(1e-9, 60.0, n)[::-1] / T  # aliasing lines Im = +-pi/T
        pieces += [x + 1j * W, x - 1j * W]
        zb, step = [], 0.0
        for lam in pieces:
            keep = (lam.real <= -self.alpha + 1e-9 * W) & (np.abs(lam.imag) <= W * (1 + 1e-12))
            if self.cone_angle is not None:
                keep &= np.abs(lam.imag) * math.cos(self.cone_angle) <= (
                    -lam.real * math.sin(self.cone_angle) + 1e-9 * W)
            if self.radius is not None:
                keep &= np.abs(lam) <= self.radius * (1 + 1e-9)
            z = np.exp(T * lam[keep])
            if z.size > 1:
                step = max(step, float(np.abs(np.diff(z)).max()))
            zb.append(z)
        zb = np.concatenate(zb)
        lo = -(self.radius if self.radius is not None else 60.0 / T)
        q = np.exp(T * np.linspace(lo, -self.alpha, 2000)[1:-1])
        r = np.array([np.abs(zb - qq).min() for qq in q]) - step
        i = int(np.argmax(r))
        if not r[i] > 0:
            raise UnassignableSpectrumError(
                f"the pole region {self.as_dict()} has no disk of the z-plane inside its image "
                f"at T = {T:g} s; widen the region or place poles")
        return float(q[i]), float(r[i])

    def as_dict(self) -> dict:
        """The region as a JSON-friendly dict.

        Returns
        -------
        dict
            Keys ``"alpha"``, ``"cone_angle"`` and ``"radius"`` (None for an absent bound).
        """
        return {"alpha": self.alpha, "cone_angle": self.cone_angle, "radius": self.radius}


@dataclass(frozen=True)
class ErrorObserver:
    """A designed, sampled error observer (module docstring).

    Made by :func:`full_order_observer` or :func:`reduced_observer`.

    Parameters
    ----------
    kind : {"full-order", "reduced-order"}
        Full order (eq. (21)) or reduced order (eq. (33)).
    T : float
        Sample time (s) the observer was designed for.
    A_o : ndarray, shape (n_o, n_o)
        The continuous matrix it samples: ``Abar`` (full) or the model's ``A`` (reduced).
    C_o : ndarray, shape (p_o, n_o)
        ``Cbar`` (full) or ``C_meas`` (reduced).
    Phi : ndarray, shape (n_o, n_o)
        ``Abar_d`` (full) or ``Ad`` (reduced).
    Gamma : ndarray, shape (n_o,)
        Where the known input ``v`` enters: ``bbar_d`` (full) or ``Bd`` (reduced).
    K : ndarray, shape (n_o, p_o)
        Discrete observer gain (dimensionless per sample).
    eigenvalues : ndarray of complex, sorted
        Of the error dynamics ``Phi - K C_o`` (z-plane).
    method : {"poles", "lmi"}
        How ``K`` was found: pole placement or the LMI of :func:`lmi_observer_gain`.
    requested : ndarray of complex, optional
        The requested continuous poles (method ``"poles"``), 1/s; None otherwise.
    region : PoleRegion, optional
        The continuous pole region (method ``"lmi"``); None otherwise.
    note : str, default ""
        How the poles were chosen when they were not given (:func:`default_observer_poles`).

    Raises
    ------
    UnknownNameError
        When ``kind`` is neither observer kind.
    DimensionError
        When the shapes disagree.
    """

    kind: str
    T: float
    A_o: np.ndarray
    C_o: np.ndarray
    Phi: np.ndarray
    Gamma: np.ndarray
    K: np.ndarray
    eigenvalues: np.ndarray
    method: str
    requested: np.ndarray | None = None
    region: PoleRegion | None = None
    note: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise UnknownNameError(f"unknown observer kind {self.kind!r}; use {KINDS}")
        n = np.asarray(self.A_o).shape[0]
        A = as_matrix("A_o", self.A_o, (n, n))
        C = as_matrix("C_o", self.C_o, (None, n))
        object.__setattr__(self, "A_o", A)
        object.__setattr__(self, "C_o", C)
        object.__setattr__(self, "Phi", as_matrix("Phi", self.Phi, (n, n)))
        object.__setattr__(self, "Gamma", as_vector("Gamma", self.Gamma, n))
        object.__setattr__(self, "K", as_matrix("K", self.K, (n, C.shape[0])))

    @property
    def n(self) -> int:
        """Observer order."""
        return self.A_o.shape[0]

    @property
    def error_matrix(self) -> np.ndarray:
        """``Phi - K C_o``: the estimation error from one sample to the next."""
        return self.Phi - self.K @ self.C_o

    @property
    def spectral_radius(self) -> float:
        """``max |eig(Phi - K C_o)|`` (< 1: the estimation error decays)."""
        return float(np.abs(self.eigenvalues).max(initial=0.0))

    @property
    def equivalent_eigenvalues(self) -> np.ndarray:
        """``log(z) / T`` of the error eigenvalues: the continuous poles they realise (1/s)."""
        return sort_eigenvalues(np.log(self.eigenvalues.astype(complex)) / self.T)

    def update(self, state, measured_error, known_input: float = 0.0) -> np.ndarray:
        """The next observer state ``Phi o + Gamma v + K (zeta - C_o o)``.

        Parameters
        ----------
        state : array_like, shape (n_o,)
            ``o_k``: ``e_hat`` (reduced) or ``E_hat`` (full) at sample ``k``.
        measured_error : array_like, shape (p_o,)
            ``zeta_k``: ``(y_l - y)_meas`` (reduced) or ``z`` of (15) (full) at sample ``k``.
        known_input : float, default 0.0
            ``v_k``: ``u_lc(y_l) - u_lc(y) + u_dc`` (reduced) or ``u_dc`` (full), units of u.

        Returns
        -------
        ndarray, shape (n_o,)
            ``o_(k+1)``, the estimate at the next sample.
        """
        x = np.asarray(state, dtype=float)
        zz = np.asarray(measured_error, dtype=float)
        return self.Phi @ x + self.Gamma * known_input + self.K @ (zz - self.C_o @ x)


def default_observer_poles(reference: ReferenceModel, n: int, T: float
                           ) -> tuple[np.ndarray, str]:
    """The observer poles used when none are given: ``OBSERVER_POLE_FACTOR`` times faster.

    ``rho = OBSERVER_POLE_FACTOR * max |eig(Abar)|`` (3 times the reference model's fastest
    pole), as ``n`` distinct real poles ``-rho (1, 1.1, 1.2, ...)``. The reason: the
    estimate ``E_hat`` feeds the adaptation law (22), so its error should decay faster than
    the error dynamics it estimates (the usual rule of 2 to 5 times), but not much faster, or
    the observer amplifies measurement noise and its gain grows as ``rho^n``; real poles keep
    the observer error from ringing. When ``T`` does not allow that speed (``T |lambda| <=
    T_LAMBDA_MAX / 2``), the poles are slowed to that limit, provided they stay faster than
    the reference model.

    Parameters
    ----------
    reference : ReferenceModel
        The reference model (8).
    n : int
        Number of poles (``m`` reduced, ``m + n_c`` full order).
    T : float
        Sample time (s).

    Returns
    -------
    (ndarray of complex, str)
        The poles (1/s) and a sentence saying how they were chosen.

    Raises
    ------
    ParameterError
        When ``T`` is too long for observer poles faster than the reference model.

    Examples
    --------
    >>> import control
    >>> from adaug.modeling import LinearNormalForm
    >>> from adaug.synthesis import LinearController
    >>> from adaug.synthesis.observer import default_observer_poles
    >>> from adaug.synthesis.reference_model import ReferenceModel
    >>> model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
    >>> ctl = LinearController.pole_placement(model, model.C, [-1, -2], [-5, -6])
    >>> p, why = default_observer_poles(ReferenceModel(model, ctl, model.C), 2, 1e-3)
    >>> p.real.round(6).tolist()        # 3 x the fastest reference pole, |-6|
    [-18.0, -19.8]
    """
    w = np.linalg.eigvals(reference.Abar)
    fastest = float(np.abs(w).max(initial=0.0))
    if not fastest > 0:
        raise ParameterError("the reference model has no non-zero pole to scale default "
                             "observer poles from; give observer_poles=[...]")
    spread = 1.0 + OBSERVER_POLE_STEP * np.arange(n)
    rho = OBSERVER_POLE_FACTOR * fastest
    limit = 0.5 * T_LAMBDA_MAX / (T * spread[-1])
    why = (f"default: {OBSERVER_POLE_FACTOR:g} x the reference model's fastest pole "
           f"|{fastest:.4g}| 1/s")
    if rho > limit:
        if limit <= fastest:
            raise ParameterError(
                f"default observer poles must be faster than the reference model's fastest pole "
                f"|{fastest:.4g}| 1/s, but T = {T:g} s allows at most {limit:.4g} 1/s (T |lambda| "
                f"<= {0.5 * T_LAMBDA_MAX:g}); shorten T to at most "
                f"{0.5 * T_LAMBDA_MAX / (OBSERVER_POLE_FACTOR * fastest * spread[-1]):.3g} s, or "
                f"give observer_poles=[...] (e.g. {fmt_eigs(-2 * fastest * spread)})")
        rho = limit
        why += f", slowed to {rho:.4g} 1/s by the sample time T = {T:g} s"
    return (-rho * spread).astype(complex), why + (
        f": {fmt_eigs(-rho * spread)} (an observer faster than the error dynamics it "
        "estimates; pass observer_poles=[...] to choose)")


def _observer(kind: str, A, C, Phi, Gamma, T: float, *, poles, region,
              reference: ReferenceModel | None = None) -> ErrorObserver:
    if poles is not None and region is not None:
        raise DimensionError("give one of poles=... (pole placement) or region=... (LMI pole "
                             "region), not both")
    note = ""
    if poles is None and region is None:
        if reference is None:
            raise DimensionError("give poles=... (pole placement) or region=... (LMI pole "
                                 "region)")
        poles, note = default_observer_poles(reference, A.shape[0], T)
    name = f"{kind} observer poles"
    if poles is not None:
        p = conjugate_closed(name, poles)
        fast = float(np.abs(p).max(initial=0.0))
        if T * fast > T_LAMBDA_MAX:
            raise ParameterError(
                f"the {name} {fmt_eigs(p)} are too fast for the sample time T = {T:g} s: "
                f"T |lambda| = {T * fast:.3g} > {T_LAMBDA_MAX:g}; use T <= "
                f"{T_LAMBDA_MAX / fast:.3g} s or slower observer poles")
        K = place_observer(Phi, C, np.exp(p * T), name=f"{name} (mapped to exp(lambda T))")
        return ErrorObserver(kind, T, A, C, Phi, Gamma, K, eigenvalues(Phi - K @ C), "poles",
                             requested=p, note=note)
    K = lmi_observer_gain(Phi, C, region, T)
    return ErrorObserver(kind, T, A, C, Phi, Gamma, K, eigenvalues(Phi - K @ C), "lmi",
                         region=region)


def full_order_observer(reference: ReferenceModel, *, T: float, poles=None,
                        region: PoleRegion | None = None,
                        sampled: SampledReference | None = None) -> ErrorObserver:
    """The full-order error observer (21), sampled at ``T`` (s), for ``(Abar_d, Cbar)``.

    Give at most one of ``poles`` and ``region``.

    Parameters
    ----------
    reference : ReferenceModel
        The reference model (8) whose error (13) is estimated.
    T : float
        Sample time (s); ``T abs(lambda) <= 1`` for every requested pole.
    poles : sequence of complex, length m + n_c, optional
        Continuous poles (1/s) of the error dynamics, placed at ``exp(lambda T)``; closed
        under conjugation. Default (neither ``poles`` nor ``region``):
        :func:`default_observer_poles`.
    region : PoleRegion, optional
        A continuous pole region instead (LMI design, :func:`lmi_observer_gain`).
    sampled : SampledReference, optional
        The reference sampled at ``T`` when already at hand; computed otherwise.

    Returns
    -------
    ErrorObserver
        Kind ``"full-order"``: ``Phi = Abar_d``, ``Gamma = bbar_d``, ``C_o = Cbar``.

    Raises
    ------
    UnobservableError
        ``(Abar_d, Cbar)`` not observable (the modes are named).
    UnassignableSpectrumError
        Wrong number of poles, not conjugate-closed, or an infeasible region.
    ParameterError
        Poles too fast for ``T``, or ``T`` too long for the default poles.
    DimensionError
        Both ``poles`` and ``region`` given.
    """
    s = sample_reference(reference, T) if sampled is None else sampled
    return _observer("full-order", reference.Abar, reference.Cbar, s.Abar_d, s.bbar_d, T,
                     poles=poles, region=region, reference=reference)


def reduced_observer(reference: ReferenceModel, *, T: float, poles=None,
                     region: PoleRegion | None = None,
                     sampled: SampledReference | None = None) -> ErrorObserver:
    """The reduced-order error observer (33), sampled at ``T`` (s), for ``(Ad, C_meas)``.

    It estimates the model part ``e`` of the error; the NN then uses
    ``E_hat = [e_hat; x_cl - x_c]`` (34). Give at most one of ``poles`` and ``region``.

    Parameters
    ----------
    reference : ReferenceModel
        The reference model (8) (its model and measurement matrix are used).
    T : float
        Sample time (s); ``T abs(lambda) <= 1`` for every requested pole.
    poles : sequence of complex, length m, optional
        Continuous poles (1/s) of the error dynamics, placed at ``exp(lambda T)``; closed
        under conjugation. Default (neither ``poles`` nor ``region``):
        :func:`default_observer_poles`.
    region : PoleRegion, optional
        A continuous pole region instead (LMI design, :func:`lmi_observer_gain`).
    sampled : SampledReference, optional
        The reference sampled at ``T`` when already at hand; computed otherwise.

    Returns
    -------
    ErrorObserver
        Kind ``"reduced-order"``: ``Phi = Ad``, ``Gamma = Bd``, ``C_o = C_meas``.

    Raises
    ------
    UnobservableError
        ``(Ad, C_meas)`` not observable (the modes are named).
    UnassignableSpectrumError
        Wrong number of poles, not conjugate-closed, or an infeasible region.
    ParameterError
        Poles too fast for ``T``, or ``T`` too long for the default poles.
    DimensionError
        Both ``poles`` and ``region`` given.
    """
    s = sample_reference(reference, T) if sampled is None else sampled
    return _observer("reduced-order", reference.model.A, reference.C_meas, s.Ad, s.Bd, T,
                     poles=poles, region=region, reference=reference)


def lmi_observer_gain(Phi, C, region: PoleRegion, T: float, *, margin: float = 1e-7,
                      p_max: float = 1e6) -> np.ndarray:
    """Gain ``K`` (n, p) that puts ``eig(Phi - K C)`` in a z-plane disk inside ``exp(T S)``.

    The disk ``|z - q| < rho`` is :meth:`PoleRegion.z_disk`. Variables ``P = P^T >= I`` and
    ``Y = P K``; with ``M = P Phi - Y C`` the disk LMI is
    ``[[-rho P, M - q P], [(M - q P)^T, -rho P]] < 0`` with the strictness ``margin``, and
    ``P <= p_max I`` bounds the gain. A feasibility problem: the interior-point solver returns
    a point inside the feasible set, not on its boundary. The result is checked as a
    certificate, whatever the solver status: ``eig(Phi - K C)`` must lie in the disk and their
    continuous equivalents ``log(z)/T`` in the region.

    Parameters
    ----------
    Phi : array_like, shape (n, n)
        The sampled error dynamics (``Ad`` or ``Abar_d``).
    C : array_like, shape (p, n)
        The measured part (``C_meas`` or ``Cbar``).
    region : PoleRegion
        The continuous pole region ``S``.
    T : float
        Sample time (s).
    margin : float, default 1e-7
        Strictness of the disk LMI.
    p_max : float, default 1e6
        Upper bound on ``P``, which bounds the gain.

    Returns
    -------
    ndarray, shape (n, p)
        The discrete observer gain ``K = P^-1 Y``.

    Raises
    ------
    UnobservableError
        ``(Phi, C)`` not observable.
    UnassignableSpectrumError
        Infeasible LMI, solver failure, or a solution that fails the check.
    """
    Phi = np.asarray(Phi, dtype=float)
    n = Phi.shape[0]
    Phi = as_matrix("Phi", Phi, (n, n))
    C = as_matrix("C", C, (None, n))
    bad = unobservable_modes(Phi, C)
    if bad.size:
        raise UnobservableError(f"the pair (Phi, C) is not observable: the modes "
                                f"{fmt_eigs(np.log(bad.astype(complex)) / T)} (continuous "
                                "equivalents) cannot be moved by an observer gain; measure "
                                "more outputs")
    q, rho = region.z_disk(T)
    p = C.shape[0]
    # solved in balanced coordinates, Phi_b = D^-1 Phi D, C_b = C D (K = D K_b: the spectrum
    # of Phi - K C is that of Phi_b - K_b C_b), so that the bound p_max on P is not spent on
    # the scaling of a companion form
    d = balancing_scale(Phi - np.eye(n))  # Phi = I + O(T): balance what is not I
    Phi_o, C_o = Phi, C
    Phi, C = (Phi / d[:, None]) * d[None, :], C * d[None, :]
    P = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((n, p))
    M = P @ Phi - Y @ C - q * P
    I = np.eye(n)
    big = cp.bmat([[-rho * P, M], [M.T, -rho * P]])
    cons = [P >> I, 0.5 * (big + big.T) << -margin * np.eye(2 * n), P << p_max * I]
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
            f"{prob.status}; the z-plane disk |z - {q:.4g}| < {rho:.4g} inside its image at "
            f"T = {T:g} s is sufficient, not necessary); enlarge the radius, widen the cone, "
            "lower alpha, or place poles")
    K = d[:, None] * np.linalg.solve(P.value, Y.value)
    Phi, C = Phi_o, C_o
    w = eigenvalues(Phi - K @ C)
    ws = np.log(w.astype(complex)) / T
    if not (np.all(np.abs(w - q) < rho) and np.all(region.contains(ws))):
        raise UnassignableSpectrumError(
            f"the LMI solver reported {prob.status} but the observer's continuous equivalents "
            f"{fmt_eigs(ws)} are not in the region {region.as_dict()}: the certificate fails; "
            "relax the region")
    return K
