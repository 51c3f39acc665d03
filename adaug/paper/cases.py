"""The paper's three cases as named built-ins: plant, model, normal forms, uncertainties."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import control
import sympy as sp

from adaug.errors import UnknownNameError
from adaug.modeling.linear import LinearSystem, linearize, symbolic_linearization
from adaug.modeling.linear_normal_form import LinearNormalForm
from adaug.modeling.normal_form import NormalForm, normal_form
from adaug.modeling.plant import SymbolicPlant
from adaug.modeling.transfer import from_factors
from adaug.modeling.uncertainty import Uncertainties, uncertainties
from adaug.paper import CASE_NAMES as _PAPER_CASE_NAMES
from adaug.paper import cart_pendulum as cp
from adaug.paper import torsional as tor
from adaug.paper.parameters import CHOICES, STATED


@dataclass(frozen=True)
class ModelingCase:
    """One of the paper's plants with its linear plant model.

    Built by :func:`get_case`; the derived objects (normal forms (1) and (3), the
    uncertainties (5)-(6), transfer functions) are computed on first use and cached.

    Parameters
    ----------
    name : str
        The case's name (one of :data:`adaug.paper.CASE_NAMES`).
    title : str
        A one-line description.
    section : str
        The paper's section that treats it (the paper's sections are not numbered).
    truth : SymbolicPlant
        The nonlinear truth model (eq. (27) or (41)-(42) with friction, damping, mechanism).
    linear_overrides : dict of str to float
        Parameter values that turn the truth into the paper's linear physics (e.g. the
        friction coefficients set to 0: ``f_ci = 0`` of eq. (28)).
    model_plant : SymbolicPlant
        The plant the linear model (3) is derived from, symbolic in its parameters (the
        rigid model of (30), the two-disk model of (38), model (45) of the pendulum).
    truth_z : tuple of sympy.Expr or None
        Internal coordinates of the truth's normal form (1) as functions of its states
        (the cart: ``z1 = theta``, ``z2`` of (43)); None: constructed.
    truth_z_names : tuple of str or None
        Names of the truth's internal coordinates; None: ``z1, z2, ...``.
    model_z : tuple of sympy.Expr or None
        Internal coordinates of the model's normal form (3) (the cart: ``z_l1``, ``z_l2`` of
        (45)); None: constructed (the disks' models have none).
    modelled : tuple of int
        Indices (0-based) of the truth's internal coordinates that the model's ``z_l``
        represent (``z1`` of eq. (4)); the others are unmodelled (``z2``).
    region : dict of str to (float, float)
        ``Omega`` of the assumption checks: ``{variable: (lo, hi)}`` in state and input
        units (rad, rad/s, m, m/s, V).
    paper_tf : control.TransferFunction or None
        The transfer function ``u -> y`` of the linear physics as the paper states it (eq.
        (28) or (36)); None where the paper states none (the pendulum).
    paper_model_tf : control.TransferFunction or None
        The model's transfer function as the paper states it (eq. (30) or (38)); None for
        the pendulum.
    notes : tuple of str, default ()
        Remarks printed by ``adaug derive``.
    """

    name: str
    title: str
    section: str
    truth: SymbolicPlant
    linear_overrides: dict[str, float]
    model_plant: SymbolicPlant
    truth_z: tuple[sp.Expr, ...] | None
    truth_z_names: tuple[str, ...] | None
    model_z: tuple[sp.Expr, ...] | None
    modelled: tuple[int, ...]
    region: dict[str, tuple[float, float]]
    paper_tf: control.TransferFunction | None
    paper_model_tf: control.TransferFunction | None
    notes: tuple[str, ...] = field(default=())

    @cached_property
    def linear_truth(self) -> SymbolicPlant:
        """The truth with the nonlinear terms removed (the paper's ``f_ci = 0``).

        Returns
        -------
        SymbolicPlant
            :attr:`truth` with the values of :attr:`linear_overrides`.
        """
        return self.truth.with_values(source="set to zero: the paper's linear physics",
                                      **self.linear_overrides)

    @cached_property
    def truth_nf(self) -> NormalForm:
        """The truth model in the normal form (1): relative degree, ``xi``, ``z``, dynamics.

        Returns
        -------
        NormalForm
            :func:`adaug.modeling.normal_form` of :attr:`truth` with :attr:`truth_z`.
        """
        return normal_form(self.truth, self.truth_z, z_names=self.truth_z_names)

    @cached_property
    def linear_truth_nf(self) -> NormalForm:
        """The normal form (1) of :attr:`linear_truth` (the paper's ``f_ci = 0`` physics).

        Its zero dynamics are those the paper states for the disks (eqs. (29), (37)) and
        linearises for the cart (eq. (44)).

        Returns
        -------
        NormalForm
            :func:`adaug.modeling.normal_form` of :attr:`linear_truth`.
        """
        return normal_form(self.linear_truth, self.truth_z, z_names=self.truth_z_names)

    @cached_property
    def model_linearization(self) -> SymbolicPlant:
        """The Jacobian linearisation of :attr:`model_plant` at the origin, still symbolic.

        Returns
        -------
        SymbolicPlant
            :func:`adaug.modeling.symbolic_linearization` of :attr:`model_plant` (the linear
            plant model (3) before its normal form).
        """
        return symbolic_linearization(self.model_plant, name=self.model_plant.name)

    @cached_property
    def model_nf(self) -> NormalForm:
        """The linear plant model in the normal form (3), coefficients kept symbolic.

        Returns
        -------
        NormalForm
            :func:`adaug.modeling.normal_form` of :attr:`model_linearization` with
            :attr:`model_z` (internal coordinates named ``zl1, zl2, ...``).
        """
        return normal_form(self.model_linearization, self.model_z,
                           z_names=[f"zl{i + 1}" for i in range(len(self.model_z))]
                           if self.model_z else None)

    @cached_property
    def model(self) -> LinearNormalForm:
        """The numeric plant model in normal form (3): ``a``, ``b``, ``F0``, ``G0``, ``h0``.

        Returns
        -------
        LinearNormalForm
            :attr:`model_nf` evaluated at the parameter values.
        """
        return LinearNormalForm.from_normal_form(self.model_nf)

    @cached_property
    def uncertainties(self) -> Uncertainties:
        """The matched and unmatched uncertainties ``Delta_1``, ``Delta_2`` of eqs. (5), (6).

        The truth (:attr:`truth_nf`) written against the model (:attr:`model_nf`) as in eq.
        (4), with the internal coordinates :attr:`modelled` paired with the model's.

        Returns
        -------
        Uncertainties
            :func:`adaug.modeling.uncertainties` of the two normal forms.
        """
        return uncertainties(self.truth_nf, self.model_nf, self.modelled)

    @cached_property
    def physics_linear(self) -> LinearSystem:
        """Linearisation of the truth with the nonlinear terms removed, at the origin.

        Returns
        -------
        LinearSystem
            :func:`adaug.modeling.linearize` of :attr:`linear_truth` (numeric ``A, B, C, D``).
        """
        return linearize(self.linear_truth)

    def physics_tf(self) -> control.TransferFunction:
        """Transfer function ``u -> y`` of the linear physics (what eqs. (28), (36) state).

        Returns
        -------
        control.TransferFunction
            From the input ``u`` (V) to the regulated output (rad or m) of
            :attr:`physics_linear`.
        """
        return self.physics_linear.transfer_function(0, self.truth.regulated)

    def model_tf(self) -> control.TransferFunction:
        """Transfer function ``u -> y`` of the linear plant model (what eqs. (30), (38) state).

        Returns
        -------
        control.TransferFunction
            From the input ``u`` (V) to the regulated output (rad or m) of the linearised
            :attr:`model_plant`.
        """
        return linearize(self.model_plant).transfer_function(0, self.model_plant.regulated)


def _tf_from_stated(group: str, zeros: int, poles: int) -> control.TransferFunction:
    s = {k: v.value for k, v in STATED[group].items()}
    return from_factors(
        s["K_a"], integrators=1, pole_reals=[s["c"]],
        zero_pairs=[(s[f"zeta_z{i}"], s[f"omega_z{i}"]) for i in range(1, zeros + 1)],
        pole_pairs=[(s[f"zeta_p{i}"], s[f"omega_p{i}"]) for i in range(1, poles + 1)])


TORSIONAL_LINEAR = {k: 0.0 for k in tor.FRICTION}
TORSIONAL_REGION = {"theta1": (-1.0, 1.0), "theta2": (-1.0, 1.0), "theta3": (-1.0, 1.0),
                    "omega1": (-10.0, 10.0), "omega2": (-10.0, 10.0), "omega3": (-10.0, 10.0),
                    "u": (-5.0, 5.0)}


def _torsional_bottom() -> ModelingCase:
    s30 = STATED["tf30"]
    return ModelingCase(
        name="torsional-bottom", title="3-disk torsional pendulum, bottom disk (collocated)",
        section="Bottom Disk Control - a Collocated Control Problem",
        truth=tor.torsional_plant("bottom", 3), linear_overrides=TORSIONAL_LINEAR,
        model_plant=tor.rigid_model(), truth_z=None, truth_z_names=None, model_z=None,
        modelled=(), region=TORSIONAL_REGION, paper_tf=_tf_from_stated("tf28", 2, 2),
        paper_model_tf=control.tf([s30["K"].value], [1.0, s30["c"].value, 0.0]),
    )


def _torsional_middle() -> ModelingCase:
    s38 = {k: v.value for k, v in STATED["tf38"].items()}
    return ModelingCase(
        name="torsional-middle", title="3-disk torsional pendulum, middle disk (non-collocated)",
        section="Middle Disk Control - a Non-collocated Control Problem",
        truth=tor.torsional_plant("middle", 2), linear_overrides=TORSIONAL_LINEAR,
        model_plant=tor.two_disk_model(), truth_z=None, truth_z_names=None, model_z=None,
        modelled=(), region=TORSIONAL_REGION, paper_tf=_tf_from_stated("tf36", 1, 2),
        paper_model_tf=from_factors(s38["K"], integrators=1, pole_reals=[s38["c"]],
                                    pole_pairs=[(s38["zeta_n"], s38["omega_n"])]),
    )


def _cart_pendulum() -> ModelingCase:
    truth = cp.cart_plant()
    model = cp.cart_plant(rod_inertia=False, damping=False, mechanism=False,
                          name="cart-pendulum-model")
    return ModelingCase(
        name="cart-pendulum", title="Cart inverted pendulum (non-minimum phase)",
        section="Experimental Results with an Inverted Pendulum",
        truth=truth,
        linear_overrides={"c_M": 0.0, "c_m": 0.0, "f_c": 0.0, "f_s": 0.0, "f_r": 0.0},
        model_plant=model, truth_z=cp.paper_truth_z(), truth_z_names=("z1", "z2"),
        model_z=cp.paper_model_z(), modelled=(0, 1),
        region={"x": (-0.4, 0.4), "theta": (-0.5, 0.5), "xdot": (-1.0, 1.0),
                "thetadot": (-3.0, 3.0), "u": (-6.0, 6.0)},
        paper_tf=None, paper_model_tf=None,
        notes=("the paper states no transfer function for the pendulum; the model's follows "
               "from eq. (45) as derived above",),
    )


_BUILDERS: dict[str, Callable[[], ModelingCase]] = {
    "torsional-bottom": _torsional_bottom,
    "torsional-middle": _torsional_middle,
    "cart-pendulum": _cart_pendulum,
}

CASE_NAMES: tuple[str, ...] = tuple(_BUILDERS)
assert CASE_NAMES == _PAPER_CASE_NAMES, "adaug.paper.CASE_NAMES must list the builders"


@functools.cache
def get_case(name: str) -> ModelingCase:
    """The built-in case ``name``: one of the paper's three plants with its model.

    ``"torsional-bottom"`` (3-disk torsional pendulum (27), bottom disk: collocated, relative
    degree 2, model (30)), ``"torsional-middle"`` (middle disk: non-collocated, relative
    degree 4, model (38)) and ``"cart-pendulum"`` (cart inverted pendulum (41)-(42), normal
    form (43), non-minimum phase, model (45)). Built once per process.

    Parameters
    ----------
    name : str
        One of :data:`adaug.paper.CASE_NAMES`.

    Returns
    -------
    ModelingCase
        The truth model, the plant model and what derives from them.

    Raises
    ------
    UnknownNameError
        An unknown name (the message lists the built-in cases).

    Examples
    --------
    The relative degrees the paper states (Secs. "Bottom Disk Control" and "Middle Disk
    Control"), and the pendulum's non-minimum phase zero dynamics (text after eq. (44)):

    >>> import numpy as np
    >>> from adaug.paper import get_case
    >>> get_case("torsional-bottom").truth_nf.r  # collocated
    2
    >>> get_case("torsional-middle").truth_nf.r  # non-collocated
    4
    >>> cart = get_case("cart-pendulum")
    >>> cart.linear_truth_nf.is_minimum_phase()
    False
    >>> # model (45): z_l dynamics at y = 0 have the eigenvalues +-sqrt(g / l_p), a zero in
    >>> # the right half plane: sqrt(9.8 / 0.305) = 5.67
    >>> np.sort(cart.model.zero_dynamics_eigenvalues().real).round(2)
    array([-5.67,  5.67])
    """
    if name not in _BUILDERS:
        raise UnknownNameError(
            f"unknown case {name!r}; the built-in cases are {', '.join(CASE_NAMES)} "
            "(adaug cases lists them)"
        )
    return _BUILDERS[name]()


def case_substeps(case: str) -> int:
    """RK4 steps per sample of the truth model of a built-in case.

    From ``CHOICES["simulation"]``: ``torsional_substeps`` or ``cart_substeps``, each chosen by
    an accuracy criterion.

    Parameters
    ----------
    case : str
        One of :data:`adaug.paper.CASE_NAMES`.

    Returns
    -------
    int
        The number of RK4 steps per sample ``T``.

    Raises
    ------
    UnknownNameError
        An unknown case.
    """
    get_case(case)  # an unknown name is an error naming the known ones
    sim = CHOICES["simulation"]
    return int(sim["cart_substeps" if case == "cart-pendulum" else "torsional_substeps"].value)
