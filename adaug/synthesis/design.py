"""The complete augmenting design: reference model, P, error observer, NN and optional u_dc.

:func:`augmented_design` is the public entry point for a user's own plant model and linear
controller; :func:`design_for_case` builds the paper's three designs from the table in
:mod:`adaug.synthesis.cases`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from adaug.errors import DimensionError, ParameterError, UnknownNameError
from adaug.modeling.cases.registry import get_case
from adaug.modeling.linear_normal_form import LinearNormalForm
from adaug.synthesis import cases
from adaug.synthesis.compensator import ErrorCompensator, LQGWeights, lqg_compensator
from adaug.synthesis.controller import LinearController
from adaug.synthesis.lyapunov import LyapunovSolution, solve_lyapunov
from adaug.synthesis.nn import NNSettings
from adaug.synthesis.observer import (
    KINDS,
    ErrorObserver,
    PoleRegion,
    full_order_observer,
    reduced_observer,
)
from adaug.synthesis.reference_model import ReferenceModel, measurement_matrix


@dataclass(frozen=True)
class AugmentedDesign:
    """Everything the augmented controller needs, checked.

    Attributes
    ----------
    name : str
    model : LinearNormalForm
        Plant model (3), order ``m``.
    C_meas : ndarray, shape (p, m)
        Measured outputs in normal coordinates (regulated output first).
    controller : LinearController
        Eq. (7).
    reference : ReferenceModel
        Eqs. (8)-(15).
    Q : ndarray, shape (m + n_c, m + n_c)
        Weight of eq. (16).
    lyapunov : LyapunovSolution or None
        ``P`` of (16); None only when ``Abar`` is not Hurwitz and that was explicitly allowed.
    observer : ErrorObserver
        Full-order (21) or reduced-order (33); with the latter the NN uses
        ``E_hat = [e_hat; x_cl - x_c]`` (34).
    nn : NNSettings
        Eqs. (18)-(22).
    compensator : ErrorCompensator or None
        ``u_dc`` of (23)-(26); None for ``u_dc = 0``.
    T : float
        Sample time (s).
    notes : tuple of str
    """

    name: str
    model: LinearNormalForm
    C_meas: np.ndarray
    controller: LinearController
    reference: ReferenceModel
    Q: np.ndarray
    lyapunov: LyapunovSolution | None
    observer: ErrorObserver
    nn: NNSettings
    compensator: ErrorCompensator | None = None
    T: float = 1e-3
    notes: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        if not (math.isfinite(self.T) and self.T > 0):
            raise DimensionError(f"the sample time T must be finite and > 0 s; found {self.T}")
        self.nn.delay_steps(self.T)
        _check_sample_time(self.T, self.reference.Abar, self.observer.error_matrix)
        p = self.C_meas.shape[0]
        if max(self.nn.outputs) >= p:
            raise DimensionError(f"nn.outputs {self.nn.outputs} refer to measured outputs that "
                                 f"do not exist: C_meas has {p} row(s)")
        if self.lyapunov is None and self.reference.hurwitz:
            raise DimensionError("a design with a Hurwitz Abar needs its Lyapunov solution")

    @property
    def P(self) -> np.ndarray | None:
        """``P`` of (16) (None for a non-Hurwitz ``Abar``)."""
        return None if self.lyapunov is None else self.lyapunov.P

    @property
    def usable(self) -> bool:
        """True when ``Abar`` is Hurwitz (the design's stability argument applies)."""
        return self.reference.hurwitz and self.lyapunov is not None


def _check_sample_time(T: float, Abar: np.ndarray, observer_matrix: np.ndarray) -> None:
    """``T |lambda| <= CHOICES["simulation"]["T_lambda_max"]`` for the fastest eigenvalue of
    ``Abar`` and of the observer error dynamics; :class:`ParameterError` otherwise."""
    from adaug.modeling.cases.parameters import CHOICES

    bound = CHOICES["simulation"]["T_lambda_max"].value
    for what, A in (("Abar", Abar), ("the observer error matrix", observer_matrix)):
        A = np.asarray(A, dtype=float)
        if A.size == 0:
            continue
        lam = float(np.abs(np.linalg.eigvals(A)).max())
        if T * lam > bound:
            raise ParameterError(
                f"sample time T = {T:g} s is too long for the fastest eigenvalue of {what} "
                f"(|lambda| = {lam:.4g} 1/s): T |lambda| = {T * lam:.3g} > {bound:g}; use "
                f"T <= {bound / lam:.3g} s or slower observer poles")


def augmented_design(model: LinearNormalForm, controller: LinearController, C_meas=None, *,
                     nn: NNSettings, observer: str = "reduced-order", observer_poles=None,
                     observer_region: PoleRegion | None = None, Q=None,
                     u_dc: LQGWeights | None = None, T: float = 1e-3,
                     allow_unstable: bool = False, name: str = "user design",
                     notes: tuple[str, ...] = ()) -> AugmentedDesign:
    """Build and check an augmenting design for a user's plant model and controller.

    Parameters
    ----------
    model : LinearNormalForm
        The plant model (3).
    controller : LinearController
        The linear controller (7), reading the ``p`` outputs of ``C_meas``.
    C_meas : array_like, shape (p, m), optional
        Measured outputs in the model's normal coordinates; default ``[c_m^T 0]``.
    nn : NNSettings
    observer : ``"reduced-order"`` (eq. (33), default) or ``"full-order"`` (eq. (21))
    observer_poles : sequence of complex, optional
        ``m`` (reduced) or ``m + n_c`` (full) poles; or give ``observer_region``.
    observer_region : PoleRegion, optional
        LMI pole region instead of poles.
    Q : array_like, shape (m + n_c, m + n_c), optional
        Weight of (16); default the identity.
    u_dc : LQGWeights, optional
        Design the additional controller (24) as an LQG; None: ``u_dc = 0``.
    T : float
        Sample time (s); the NN delay must be a multiple of it.
    allow_unstable : bool
        Report a non-Hurwitz ``Abar`` instead of refusing it (no ``P``, no ``u_dc`` then).

    Raises
    ------
    NotHurwitzError
        ``Abar`` not Hurwitz (unless ``allow_unstable``), or ``L`` of (26) not Hurwitz.
    UnobservableError, UnassignableSpectrumError
        Observer design.
    DimensionError, ModelError
        Inconsistent sizes; ``C_meas`` not starting with the regulated output.
    """
    if observer not in KINDS:
        raise UnknownNameError(f"unknown observer {observer!r}; use one of {', '.join(KINDS)}")
    C = measurement_matrix(model, C_meas)
    ref = ReferenceModel(model, controller, C, allow_unstable=allow_unstable)
    n = ref.n
    Qm = np.eye(n) if Q is None else np.asarray(Q, dtype=float)
    lyap = solve_lyapunov(ref.Abar, Qm) if ref.hurwitz else None
    make = reduced_observer if observer == "reduced-order" else full_order_observer
    obs = make(ref, poles=observer_poles, region=observer_region)
    comp = lqg_compensator(ref, u_dc) if (u_dc is not None and ref.hurwitz) else None
    extra = ()
    if not ref.hurwitz:
        extra = ("Abar is NOT Hurwitz (allowed explicitly): no P, no u_dc; the design's "
                 "stability argument does not apply",)
    return AugmentedDesign(name, model, C, controller, ref, lyap.Q if lyap else Qm, lyap, obs,
                           nn, comp, T, tuple(notes) + extra)


def unit_P_weight(model: LinearNormalForm, controller: LinearController, C_meas=None
                  ) -> np.ndarray:
    """``Q = I / lambda_max(P_I)``: the weight of (16) whose ``P`` has unit spectral norm.

    ``P`` is linear in ``Q``, so this is ``P = P_I / lambda_max(P_I)``. For a non-Hurwitz
    ``Abar`` (no ``P``) it returns the identity.
    """
    import scipy.linalg as sla

    ref = ReferenceModel(model, controller, measurement_matrix(model, C_meas),
                         allow_unstable=True)
    n = ref.n
    if not ref.hurwitz:
        return np.eye(n)
    P_I = sla.solve_continuous_lyapunov(ref.Abar.T, -np.eye(n))
    return np.eye(n) / float(np.linalg.eigvalsh(0.5 * (P_I + P_I.T)).max())


def design_for_case(name: str, variant: str | None = None) -> AugmentedDesign:
    """The paper's design for a built-in case (numbers from :data:`cases.DESIGN_NUMBERS`).

    Parameters
    ----------
    name : ``"torsional-bottom"``, ``"torsional-middle"`` or ``"cart-pendulum"``
    variant : None, ``"as-printed"`` (middle disk: controller (40) with the printed ``c_c``,
        whose ``Abar`` is reported, not refused) or ``"high-bandwidth"`` (pendulum).
    """
    cases.check_variant(name, variant)
    t = cases.numbers(name)
    model = get_case(name).model
    notes: tuple[str, ...] = ()
    if name == "torsional-bottom":
        ctl, C = cases.bottom_controller(), None
    elif name == "torsional-middle":
        ctl, C = cases.middle_controller(variant), None
        notes = ("controller (40) " + ("as printed: c_c has the sign of u = -c_c^T x_c"
                                       if variant == "as-printed" else
                                       "with c_c -> -c_c, the sign of (7)"),)
    else:
        ctl, C = cases.pendulum_controller(variant), t["C_meas"].value
    full = f"{name}" + (f" ({variant})" if variant else "")
    return augmented_design(
        model, ctl, C, nn=cases.nn_settings(name), observer="reduced-order",
        observer_poles=t["observer_poles"].value,
        Q=unit_P_weight(get_case(name).model, ctl, C) if t["Q"].value == "unit-P" else
        t["Q"].value, u_dc=t["u_dc"].value,
        T=t["T"].value,
        allow_unstable=(variant == "as-printed"), name=full, notes=notes)
