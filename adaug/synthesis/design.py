"""The complete augmenting design: reference model, P, error observer, NN and optional u_dc.

:func:`augmented_design` is the entry point for a plant model and a linear controller (the
paper's three designs, :func:`adaug.paper.design_for_case`, are built with it).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from adaug.errors import (
    AdaugError,
    DesignInfeasible,
    DimensionError,
    ParameterError,
    UnknownNameError,
)
from adaug.modeling.linear import linearize
from adaug.modeling.linear_normal_form import LinearNormalForm
from adaug.synthesis.adaptive_loop import adaptation_edge
from adaug.synthesis.compensator import ErrorCompensator, LQGWeights, lqg_compensator
from adaug.synthesis.controller import LinearController
from adaug.synthesis.lyapunov import LyapunovSolution, solve_lyapunov
from adaug.synthesis.nn import NNSettings
from adaug.synthesis.observer import (
    KINDS,
    T_LAMBDA_MAX,
    ErrorObserver,
    PoleRegion,
    full_order_observer,
    reduced_observer,
)
from adaug.synthesis.reference_model import ReferenceModel, measurement_matrix
from adaug.synthesis.sampled import SampledReference, sample_reference


@dataclass(frozen=True)
class AugmentedDesign:
    """Everything the augmented controller needs, checked.

    Made by :func:`augmented_design` (and, for the paper's cases, by
    :func:`adaug.paper.design_for_case`); what :mod:`adaug.verify`, :mod:`adaug.sim` and
    :mod:`adaug.export` take. The construction checks the pieces against each other: one
    sample time, an NN delay that is a multiple of it, NN outputs that exist, a ``P`` for a
    Hurwitz ``Abar``.

    Parameters
    ----------
    name : str
        Name of the design, for reports.
    model : LinearNormalForm
        Plant model (3), order ``m``.
    C_meas : ndarray, shape (p, m)
        Measured outputs in normal coordinates (regulated output first).
    controller : LinearController
        Eq. (7).
    reference : ReferenceModel
        Eqs. (8)-(15).
    sampled : SampledReference
        The model, the controller and the reference model as the controller runs them, at
        ``T`` (:mod:`adaug.synthesis.sampled`).
    observer : ErrorObserver
        Full-order (21) or reduced-order (33), designed in discrete time at ``T``; with the
        latter the NN uses ``E_hat = [e_hat; x_cl - x_c]`` (34).
    nn : NNSettings
        Eqs. (18)-(22).
    compensator : ErrorCompensator or None
        ``u_dc`` of (23)-(26); None for ``u_dc = 0``.
    Q_shape : ndarray, shape (n_a, n_a)
        The weight of (16)/(26) in the coordinates ``Q_coordinates`` (:attr:`coordinates`),
        before scaling; ``n_a = m + n_c`` (+ ``n_dc`` with ``u_dc``).
    Q_coordinates : ``"own"`` or ``"normal"``
        ``"own"``: the error's own coordinates (the model's ``x``, the controller's own
        states); ``"normal"``: the normal coordinates of (3) and the controller as stored.
    q_scale : float
        The scale of the weight: ``Q = q_scale S^-T Q_shape S^-1``. ``P`` is linear in ``Q``,
        so ``q_scale`` is the gain of the adaptation signal ``E_hat^T P bbar`` of (22) for a
        given error: with ``Q_shape`` dimensionless, its unit is (unit of u)^2 per (unit of
        the error)^2 and ``E_hat^T P bbar`` is in units of u.
    q_scale_source : str
        Where ``q_scale`` comes from (given, or chosen from the stability edge).
    Q : ndarray, shape (n_a, n_a)
        The weight of (16) (``Abar``) or, with ``u_dc``, of the Lyapunov equation of ``L`` in
        (26), in the normal coordinates the design computes in.
    lyapunov : LyapunovSolution or None
        ``P`` for :attr:`A_error`; None only when ``Abar`` is not Hurwitz and that was
        explicitly allowed.
    T : float, default 1e-3
        Sample time (s) of the digital implementation; the observer and ``sampled`` must be
        designed at it.
    notes : tuple of str, default ()
        Remarks carried into reports.

    Raises
    ------
    DimensionError
        When ``T`` is not finite and positive, the observer or ``sampled`` were designed at
        another ``T``, the NN delay is not a multiple of ``T``, ``nn.outputs`` refer to
        missing outputs, or a Hurwitz design has no Lyapunov solution.
    ParameterError
        When ``T`` is too long for the fastest eigenvalue of ``Abar``
        (``T abs(lambda) > 1``) or ``q_scale`` is not finite and positive.

    Examples
    --------
    A design for the double integrator ``1/s^2``, and the properties the stability argument
    of the paper rests on: ``Abar`` Hurwitz, ``P = P^T > 0`` solving (16), and a sampled
    observer whose error decays (eigenvalues inside the unit circle):

    >>> import control
    >>> import numpy as np
    >>> from adaug.modeling import LinearNormalForm
    >>> from adaug.synthesis import LinearController, NNSettings, augmented_design
    >>> model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
    >>> ctl = LinearController.pole_placement(model, model.C, [-1, -2], [-5, -6])
    >>> d = augmented_design(model, ctl, nn=NNSettings(n_hidden=3), observer_poles=[-20, -25])
    >>> d.usable, d.n_error
    (True, 4)
    >>> bool(np.all(np.linalg.eigvals(d.reference.Abar).real < 0))
    True
    >>> P = d.P
    >>> bool(np.allclose(P, P.T) and np.all(np.linalg.eigvalsh(P) > 0))
    True
    >>> bool(np.allclose(d.A_error.T @ P + P @ d.A_error, -d.Q))
    True
    >>> bool(np.all(np.abs(d.observer.eigenvalues) < 1))
    True
    """

    name: str
    model: LinearNormalForm
    C_meas: np.ndarray
    controller: LinearController
    reference: ReferenceModel
    sampled: SampledReference
    observer: ErrorObserver
    nn: NNSettings
    compensator: ErrorCompensator | None
    Q_shape: np.ndarray
    Q_coordinates: str
    q_scale: float
    q_scale_source: str
    Q: np.ndarray
    lyapunov: LyapunovSolution | None
    T: float = 1e-3
    notes: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        if not (math.isfinite(self.T) and self.T > 0):
            raise DimensionError(f"the sample time T must be finite and > 0 s; found {self.T}")
        self.nn.delay_steps(self.T)
        if abs(self.sampled.T - self.T) > 1e-15 * self.T or abs(self.observer.T - self.T) > \
                1e-15 * self.T:
            raise DimensionError(f"the observer (T = {self.observer.T:g} s) and the sampled "
                                 f"reference (T = {self.sampled.T:g} s) must be designed at the "
                                 f"design's sample time T = {self.T:g} s")
        _check_sample_time(self.T, self.reference.Abar)
        p = self.C_meas.shape[0]
        if max(self.nn.outputs) >= p:
            raise DimensionError(f"nn.outputs {self.nn.outputs} refer to measured outputs that "
                                 f"do not exist: C_meas has {p} row(s)")
        if self.lyapunov is None and self.reference.hurwitz:
            raise DimensionError("a design with a Hurwitz Abar needs its Lyapunov solution")
        if not (math.isfinite(self.q_scale) and self.q_scale > 0):
            raise ParameterError(f"q_scale must be finite and > 0; found {self.q_scale}")

    @property
    def n_error(self) -> int:
        """``n_a``: the error vector the weight law sees, ``E`` (13) and, with u_dc, ``x_dc``."""
        return self.reference.n + (self.compensator.n_dc if self.compensator else 0)

    @property
    def A_error(self) -> np.ndarray:
        """``Abar`` (14), or ``L`` of (26) with ``u_dc``: the matrix ``P`` is solved for."""
        return self.reference.Abar if self.compensator is None else self.compensator.L

    @property
    def b_error(self) -> np.ndarray:
        """``bbar`` (14), or ``[bbar; 0]`` of (25) with ``u_dc``."""
        return _pad(self.reference.bbar, self.n_error)

    @property
    def B_error_unmatched(self) -> np.ndarray:
        """``B`` of (14), or ``[B; 0]`` of (25): where ``Delta_2`` enters."""
        B = self.reference.B_unmatched
        return np.vstack([B, np.zeros((self.n_error - B.shape[0], B.shape[1]))])

    @property
    def coordinates(self) -> np.ndarray:
        """``S`` of ``E_a = S E_a,Q`` (n_a, n_a), ``E_a,Q`` the coordinates ``Q_shape`` is
        given in: with ``"own"``, the model's ``T`` on the model part, the controller's ``T``
        on ``x_c`` and the same again on ``x_dc`` (an estimate of ``E``); the identity with
        ``"normal"``."""
        return error_coordinates(self.model, self.controller, self.compensator,
                                 self.Q_coordinates)

    @property
    def P(self) -> np.ndarray | None:
        """``P`` of (16), or of ``L`` with u_dc (None for a non-Hurwitz ``Abar``)."""
        return None if self.lyapunov is None else self.lyapunov.P

    @property
    def adaptation_vector(self) -> np.ndarray | None:
        """``P b_error`` (n_a,): the weight law (22) is driven by ``E_hat_a^T P b_error`` with
        ``E_hat_a = E_hat`` (no u_dc) or ``(E_hat, x_dc)``."""
        return None if self.P is None else self.P @ self.b_error

    @property
    def usable(self) -> bool:
        """True when ``Abar`` is Hurwitz (the design's stability argument applies)."""
        return self.reference.hurwitz and self.lyapunov is not None


def _plant_linearisation(plant, p: int):
    """The plant's linearisation at the origin, or None when it has none (no equilibrium
    there, not differentiable) or measures another number of outputs than the design."""
    try:
        lin = linearize(plant)
    except AdaugError:
        return None
    return lin if lin.C.shape[0] == p else None


def _pad(v: np.ndarray, n: int) -> np.ndarray:
    return np.concatenate([v, np.zeros(n - v.size)])


Q_COORDINATES = ("own", "normal")


def error_coordinates(model: LinearNormalForm, controller: LinearController,
                      compensator: ErrorCompensator | None = None,
                      kind: str = "own") -> np.ndarray:
    """``S`` with ``E_a = S E_a,Q`` (see :attr:`AugmentedDesign.coordinates`).

    ``E_a`` is the error ``E`` of (13) (with ``u_dc``, ``E_a = (E, x_dc)`` of (25)) in the
    normal coordinates; ``E_a,Q`` the same error in the coordinates the weight ``Q_shape`` is
    given in.

    Parameters
    ----------
    model : LinearNormalForm
        The plant model; its :attr:`~adaug.modeling.LinearNormalForm.coordinates` map the
        model's own coordinates to the normal ones.
    controller : LinearController
        The controller; its :attr:`~LinearController.coordinates` likewise.
    compensator : ErrorCompensator, optional
        With ``u_dc``, the same map is repeated for ``x_dc`` (an estimate of ``E``).
    kind : {"own", "normal"}, default "own"
        ``"own"``: the block-diagonal map of the model's and the controller's coordinates;
        ``"normal"``: the identity.

    Returns
    -------
    ndarray, shape (n_a, n_a)
        ``S``; ``n_a = m + n_c``, doubled with a compensator.

    Raises
    ------
    UnknownNameError
        When ``kind`` is neither ``"own"`` nor ``"normal"``.
    """
    if kind not in Q_COORDINATES:
        raise UnknownNameError(f"unknown Q_coordinates {kind!r}; use one of "
                               f"{', '.join(Q_COORDINATES)}")
    n = model.m + controller.n_c
    if kind == "normal":
        S = np.eye(n)
    else:
        S = sla.block_diag(model.coordinates, controller.coordinates)
    return S if compensator is None else sla.block_diag(S, S)


def _check_sample_time(T: float, Abar: np.ndarray) -> None:
    """``T |lambda| <= T_LAMBDA_MAX`` for the fastest eigenvalue of ``Abar``;
    :class:`ParameterError` otherwise (the observer checks its own poles)."""
    A = np.asarray(Abar, dtype=float)
    if A.size == 0:
        return
    lam = float(np.abs(np.linalg.eigvals(A)).max())
    if T * lam > T_LAMBDA_MAX:
        raise ParameterError(
            f"sample time T = {T:g} s is too long for the fastest eigenvalue of Abar "
            f"(|lambda| = {lam:.4g} 1/s): T |lambda| = {T * lam:.3g} > {T_LAMBDA_MAX:g}; use "
            f"T <= {T_LAMBDA_MAX / lam:.3g} s or a slower controller")


def weight_in_normal_coordinates(Q_shape, S, q_scale: float) -> np.ndarray:
    """``q_scale S^-T Q_shape S^-1``: the weight of ``E_own^T Q_shape E_own`` for ``E = S
    E_own``, scaled."""
    Si = np.linalg.inv(S)
    Q = q_scale * Si.T @ Q_shape @ Si
    return 0.5 * (Q + Q.T)


def _q_shape(Q, n: int, n_a: int) -> np.ndarray:
    if Q is None:
        return np.eye(n_a)
    Qs = np.atleast_2d(np.asarray(Q, dtype=float))
    if Qs.shape == (n, n) and n_a != n:
        return sla.block_diag(Qs, Qs)  # x_dc estimates E: the same weight
    if Qs.shape != (n_a, n_a):
        raise DimensionError(f"incompatible dimensions of Q; expected ({n_a}, {n_a})"
                             + (f" or ({n}, {n})" if n_a != n else "") + f" but found {Qs.shape}")
    return Qs


def _check_sampled_reference(smp) -> None:
    """Refuse a controller whose digital implementation at ``T`` destabilises the model."""
    z = np.linalg.eigvals(smp.Abar_d)
    k = int(np.argmax(np.abs(z)))
    if abs(z[k]) >= 1:
        lam = np.log(complex(z[k])) / smp.T
        raise DesignInfeasible(
            f"the linear controller's digital implementation at T = {smp.T:g} s destabilises "
            f"the model although Abar is Hurwitz: the reference model sampled at T (model "
            f"and controller under zero-order hold) has |z| = {abs(z[k]):.6g} (continuous "
            f"equivalent {lam.real:+.4g} 1/s); shorten T, or design a controller with lower "
            "gains (or in discrete time)")


def augmented_design(model: LinearNormalForm, controller: LinearController, C_meas=None, *,
                     nn: NNSettings, observer: str = "reduced-order", observer_poles=None,
                     observer_region: PoleRegion | None = None, Q=None,
                     Q_coordinates: str = "own", q_scale: float | None = None,
                     edge_fraction: float = 0.5, edge_plants=(), plant=None,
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
        The network (18)-(22).
    observer : {"reduced-order", "full-order"}, default "reduced-order"
        The reduced-order error observer (33) or the full-order one (21).
    observer_poles : sequence of complex, optional
        ``m`` (reduced) or ``m + n_c`` (full) continuous poles (1/s), placed at
        ``exp(lambda T)`` by the discrete-time design; or give ``observer_region``. Default
        (neither): real poles at 3 times the reference model's fastest pole
        (:func:`~adaug.synthesis.observer.default_observer_poles`, the rule and its reason;
        ``design.observer.note`` says which were used).
    observer_region : PoleRegion, optional
        A continuous pole region instead of poles (an LMI in the z-plane).
    Q : array_like, shape (n, n) or (n_a, n_a), optional
        The shape of the weight of (16) (of ``L`` in (26) with ``u_dc``) in the coordinates
        ``Q_coordinates``. Default the identity. ``n = m + n_c``; an ``(n, n)`` shape with
        ``u_dc`` is repeated for ``x_dc``.
    Q_coordinates : ``"own"`` (default) or ``"normal"``
        ``"own"``: the error's own coordinates, the model's coordinates ``x`` (``model.T``; a
        plant's angles and velocities), the controller's own states (``controller.T``) and,
        with ``u_dc``, the same again for ``x_dc``. ``"normal"``: the normal coordinates of
        (3) (``xi = (y, y', ..., y^(r-1))``, ``z``), where an identity weighs the output's
        derivatives like the output itself.
    q_scale : float, optional
        The scale of the weight, ``Q = q_scale S^-T Q_shape S^-1`` (unit: (unit of u)^2 per
        (error unit)^2, so that ``E_hat^T P bbar`` of (22) is in units of u). It is the gain of
        the adaptation signal: too large and the sampled adaptive loop is unstable. Default:
        ``edge_fraction`` times the largest stable scale of the sampled adaptive loop with the
        NN linearised (:func:`~adaug.synthesis.adaptation_edge`), the smallest of that on the
        model and on each of ``edge_plants``.
    edge_fraction : float, default 0.5
        In (0, 1); used when ``q_scale`` is not given (one half: a gain margin of 2).
    edge_plants : sequence or mapping of LinearSystem or control.StateSpace, default ()
        Linear plants the default ``q_scale`` must also be stable on, e.g. an identified model
        of the real plant (first input ``u``, the design's measured outputs); a mapping names
        them (name -> plant).
    plant : SymbolicPlant, optional
        The plant the design is for (its nonlinear equations): its linearisation at the
        origin joins ``edge_plants``, so that the default ``q_scale`` is stable on the plant's
        own linear physics too, not only on the model (a reduced model can put the edge many
        times higher than the plant's flexible modes allow). Ignored when ``q_scale`` is given
        or the plant has no linearisation at the origin.
    u_dc : LQGWeights, optional
        Design the additional controller (24) as an LQG; None: ``u_dc = 0``.
    T : float, default 1e-3
        Sample time (s); the NN delay must be a multiple of it.
    allow_unstable : bool, default False
        Report a non-Hurwitz ``Abar`` instead of refusing it (no ``P``, no ``u_dc`` then).
    name : str, default "user design"
        Name of the design.
    notes : tuple of str, default ()
        Remarks carried into the design and its reports.

    Returns
    -------
    AugmentedDesign
        The checked design; :attr:`AugmentedDesign.q_scale_source` says how ``q_scale`` was
        chosen.

    Raises
    ------
    NotHurwitzError
        ``Abar`` not Hurwitz (unless ``allow_unstable``), or ``L`` of (26) not Hurwitz.
    UnobservableError, UnassignableSpectrumError
        Observer design.
    DimensionError, ModelError, ParameterError
        Inconsistent sizes; ``C_meas`` not starting with the regulated output; a sample time
        too long for the poles; a bad ``q_scale``.
    DesignInfeasible
        ``q_scale`` not given and the reference model sampled at ``T`` is unstable (the
        controller's digital implementation destabilises the model), or the sampled adaptive
        loop is unstable at every scale.
    UnknownNameError
        Unknown ``observer`` or ``Q_coordinates``.

    Examples
    --------
    The double integrator ``1/s^2`` with a pole-placement controller and the reduced-order
    observer (33), sampled at ``T = 1 ms``: the observer's z-plane eigenvalues are the
    requested poles mapped by ``exp(lambda T)``, and the default ``q_scale`` is half the
    largest stable one:

    >>> import control
    >>> import numpy as np
    >>> from adaug.modeling import LinearNormalForm
    >>> from adaug.synthesis import LinearController, NNSettings, augmented_design
    >>> model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
    >>> ctl = LinearController.pole_placement(model, model.C, [-1, -2], [-5, -6])
    >>> d = augmented_design(model, ctl, nn=NNSettings(n_hidden=3), observer_poles=[-20, -25])
    >>> d.observer.kind, d.T
    ('reduced-order', 0.001)
    >>> bool(np.allclose(d.observer.eigenvalues, np.exp(np.array([-25.0, -20.0]) * d.T)))
    True
    >>> d.q_scale_source
    '0.5 x the largest stable scale ... of the sampled adaptive loop with the NN linearised ...'
    """
    if observer not in KINDS:
        raise UnknownNameError(f"unknown observer {observer!r}; use one of {', '.join(KINDS)}")
    if not (math.isfinite(T) and T > 0):
        raise DimensionError(f"the sample time T must be finite and > 0 s; found {T}")
    if q_scale is not None and not (isinstance(q_scale, int | float) and math.isfinite(q_scale)
                                    and q_scale > 0):
        raise ParameterError(f"q_scale must be a finite number > 0; found {q_scale!r}")
    if not (isinstance(edge_fraction, int | float) and 0 < edge_fraction < 1):
        raise ParameterError(f"edge_fraction must be in (0, 1); found {edge_fraction!r}")
    C = measurement_matrix(model, C_meas)
    ref = ReferenceModel(model, controller, C, allow_unstable=allow_unstable)
    smp = sample_reference(ref, T)
    make = reduced_observer if observer == "reduced-order" else full_order_observer
    obs = make(ref, T=T, poles=observer_poles, region=observer_region, sampled=smp)
    comp = (lqg_compensator(ref, u_dc,
                            coordinates=error_coordinates(model, controller, None, Q_coordinates))
            if (u_dc is not None and ref.hurwitz) else None)
    n_a = ref.n + (comp.n_dc if comp else 0)
    Qs = _q_shape(Q, ref.n, n_a)
    S = error_coordinates(model, controller, comp, Q_coordinates)
    A_err = ref.Abar if comp is None else comp.L
    extra = ()
    if not ref.hurwitz:
        extra = ("Abar is NOT Hurwitz (allowed explicitly): no P, no u_dc; the design's "
                 "stability argument does not apply",)

    def build(scale: float, source: str) -> AugmentedDesign:
        Qn = weight_in_normal_coordinates(Qs, S, scale)
        lyap = solve_lyapunov(A_err, Qn, coordinates=S) if ref.hurwitz else None
        return AugmentedDesign(name, model, C, controller, ref, smp, obs, nn, comp, Qs,
                               Q_coordinates, float(scale), source, Qn, lyap, T,
                               tuple(notes) + extra)

    if q_scale is not None or not ref.hurwitz:
        return build(1.0 if q_scale is None else q_scale, "given" if q_scale else "unit")
    _check_sampled_reference(smp)
    unit = build(1.0, "unit")
    named = (dict(edge_plants) if isinstance(edge_plants, Mapping) else
             {f"edge plant {i + 1}": pl for i, pl in enumerate(edge_plants)})
    if plant is not None:
        lin = _plant_linearisation(plant, C.shape[0])
        if lin is not None:
            named.setdefault(f"{plant.name} linearised at the origin", lin)
    edges = [adaptation_edge(unit)] + [adaptation_edge(unit, plant=pl, plant_name=nm)
                                       for nm, pl in named.items()]
    bad = [e for e in edges if e.edge <= 0]
    if bad:
        raise DesignInfeasible(
            "the sampled adaptive loop (NN linearised) is unstable at every scale of Q: "
            f"{bad[0].detail}; move the observer poles, change u_dc or the controller")
    top = min(edges, key=lambda e: e.edge)
    low = max(edges, key=lambda e: e.lower)
    if low.lower >= top.edge:
        raise DesignInfeasible(
            f"no scale of Q keeps the sampled adaptive loop (NN linearised) stable on every "
            f"plant: it needs q_scale > {low.lower:.4g} on the {low.plant} and q_scale < "
            f"{top.edge:.4g} on the {top.plant}; change the controller, the observer or u_dc")
    if not math.isfinite(top.edge):
        return build(1.0, f"1: the sampled adaptive loop (NN linearised) is stable up to the "
                          f"largest scale searched ({top.searched_to:.3g})")
    on = f"on the {top.plant}" + (f"; on the model {edges[0].edge:.4g}"
                                  if top is not edges[0] else "")
    if edge_fraction * top.edge > low.lower:
        return build(edge_fraction * top.edge,
                     f"{edge_fraction:g} x the largest stable scale {top.edge:.4g} of the "
                     f"sampled adaptive loop with the NN linearised (adaptation_edge, {on})")
    centre = math.sqrt(low.lower * top.edge)
    return build(centre, f"the geometric centre of the stable scales {low.lower:.4g} to "
                         f"{top.edge:.4g} of the sampled adaptive loop with the NN linearised "
                         f"(adaptation_edge, {on}): the loop needs a least adaptation gain")
