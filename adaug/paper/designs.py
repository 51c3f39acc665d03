"""The paper's three designs: every design number in ONE table, with its source.

``DESIGN_NUMBERS[case][name]`` is a :class:`DesignNumber` whose ``source`` is the paper
equation or text, or ``"chosen: reason"`` for what the paper leaves open. The plant numbers
live in :mod:`adaug.paper.parameters`; nothing here repeats them (the lead (32) is
read from ``STATED["lead32"]``).

The middle-disk controller (40)
-------------------------------
As printed, (40) satisfies ``A_c = A_m39 - b_m39 c_c^T + b_c c_m39^T`` to the printed
precision (the last row ``[992.6, -22.8, -1016.9, -133.8]`` is ``A_m39[3] - 40.47 c_c^T``
within 0.3, and the first column is ``A_m39[:, 0] + b_c`` within 0.05): it is an observer-based
LQG controller ``x_hat' = A x_hat + B u + L (y - C x_hat)`` with ``L = -b_c`` and
``u = -c_c^T x_hat``. In the convention (7), ``u_lc = +c_c^T x_c``, so the printed ``c_c`` has
the wrong sign: with it ``Abar`` has an eigenvalue at about +0.89 (reported for
``variant="as-printed"``); with ``c_c -> -c_c`` (the default) ``Abar`` is Hurwitz and the
reference model has unit DC gain. Entry ``A_c[1, 2] = 128.7`` (row 2, column 3) is, by the
same identity, a misprint of ``A_m39[1, 2] = 127.5``: every other entry of rows 1 and 3 of
(40) is the row of ``A_m39`` plus ``b_c c_m39^T`` (``A_c[1, 0] = -128.7 = -127.5 - 1.20``).
With 128.7 the reference model (39)+(40) has the pole pair ``-0.22 +- 0.99i`` and its step
response overshoots 59 %; with 127.5 that pair moves to ``-0.86 +- 0.89i`` (and a pole at
-0.11) and it does not overshoot (tests/test_synthesis_cases.py). The default design uses
127.5; variant ``"printed-A_c"`` keeps 128.7 (with ``c_c`` sign-corrected) and variant
``"as-printed"`` keeps all of (40) as printed.

The pendulum controller
-----------------------
The paper gives only the eight eigenvalues of ``Abar``. By the separation principle an
observer-based controller has ``eig(Abar) = eig(A - B K) U eig(A - L C_meas)``. The split into
four regulator and four observer poles (each set closed under conjugation) must put the two
real poles -0.3 and -31.6 in the same set. They go to the regulator: -0.3 is the slow cart
position (integrator) mode that makes the design low-bandwidth, which an observer with ``x``
measured directly would not have. The regulator's pair is -4.9 +- 1.3i, the pair next to the
model's pendulum poles (+-5.9, -5.2; LQR's expensive-control limit mirrors the unstable one);
the two faster pairs -8.2 +- 5.9i, -10.3 +- 2.4i form the observer, about twice the regulator's
dominant bandwidth, the usual LQG practice. The resulting state feedback is LQR-optimal for some
weight (its return difference ``|1 + K (jw I - A)^-1 B| >= 1`` at every frequency, Kalman's
inverse-optimality condition; tested), and of the splits with both real poles in the regulator
it has the smallest gains (``|K| ~ 44`` against ~78 and ~94), as a low-bandwidth design should.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy as sp

from adaug.errors import ModelError, ParameterError, UnknownNameError
from adaug.io import to_jsonable
from adaug.paper.cases import get_case
from adaug.paper.parameters import CHOICES, STATED, STATED_MATRICES, STATED_SPECTRA
from adaug.synthesis.compensator import LQGWeights
from adaug.synthesis.controller import LinearController
from adaug.synthesis.design import AugmentedDesign, augmented_design
from adaug.synthesis.nn import NNSettings
from adaug.synthesis.report import adaptive_loop_summary, design_dict


@dataclass(frozen=True)
class DesignNumber:
    """A design number with its unit and source: one entry of :data:`DESIGN_NUMBERS`.

    Parameters
    ----------
    value : object
        The number (a float, an int, a bool, an array, a tuple of eigenvalues, LQG weights;
        None where it is derived at design time, as ``q_scale``).
        ``DESIGN_NUMBERS[case][name].value`` is what :func:`design_for_case` uses.
    unit : str
        Its unit (``"1"``: dimensionless, ``"-"``: not a quantity).
    source : str
        The paper's equation or text it comes from, or ``"chosen: <reason>"`` for what the
        paper leaves open.
    """

    value: Any
    unit: str
    source: str


_L32 = STATED["lead32"]


def _corrected_a_c40() -> np.ndarray:
    A = np.array(STATED_MATRICES["A_c40"][0], dtype=float)
    A[1, 2] = STATED_MATRICES["A_m39"][0][1, 2]  # 127.5, the entry of A_m39 it repeats
    A.setflags(write=False)
    return A


_A_C40_CORRECTED = _corrected_a_c40()


def _printed(key: str, unit: str, note: str = "") -> DesignNumber:
    """A matrix printed in the paper, from the one table of printed numbers."""
    value, where = STATED_MATRICES[key]
    return DesignNumber(value, unit, where + note)


def _spectrum(key: str) -> DesignNumber:
    value, where = STATED_SPECTRA[key]
    return DesignNumber(value, "1/s", where)


_T = DesignNumber(CHOICES["simulation"]["T"].value, "s",
                  "chosen: " + CHOICES["simulation"]["T"].reason)
_U_DC_TORSIONAL = ("chosen: the paper says only 'an LQG controller'; tracking-error weight "
                   "q_y = 0.1 against r = 1, the disturbance modelled along bbar (w_b = 1, where "
                   "u_nn - Delta_1 enters (14)), small regularising q_E, w_E; L of (26) is "
                   "checked Hurwitz; q_E and w_E act in the error's own coordinates, as Q of "
                   "(16). For the middle disk u_dc widens the stable range of the adaptive loop "
                   "on the identified plant (36): largest stable Q scale 0.0695 with it "
                   "against 0.0077 without (adaptation_edge on the linear physics, "
                   "2026-12-16)")
_U_DC_BOTTOM = ("chosen: the paper designs u_dc 'as a linear quadratic Gaussian (LQG) "
                "controller so as to attenuate the disturbance, NN reconstruction error "
                "u_nn - Delta_1 in (14)' (text before eq. (35)) and gives no weights. The "
                "middle disk's weights (q_y = 0.1, q_E = 1e-3, r = 1, w_E = 1e-3, v = 1e-2) "
                "with the Kalman filter's process noise along bbar, where u_nn - Delta_1 "
                "enters, at w_b = 100: the smallest decade of w_b at which the loop with the "
                "NN frozen is as damped on the identified plant (28) as on the model "
                "(slowest mode -0.178 1/s on both; w_b = 1: +0.064 1/s, the 16.9 rad/s "
                "flexible mode grows; w_b = 10: -0.0025 1/s). Largest stable Q scale on the "
                "linear physics 0.67 (2.47 on the model), against 0.097 without u_dc "
                "(adaptation_edge, 2026-12-22). Variant 'no-u_dc' keeps the design without it")
_SPLIT = ("chosen: split of the Abar eigenvalues of the text before eq. (47): both real poles "
          "and the slowest pair to the regulator, the two faster pairs to the observer (module "
          "docstring)")
_Q_SHAPE = ("chosen: the paper gives no Q; Q of (16) (of L in (26) with u_dc) is the identity in "
            "the coordinates of Q_coordinates (and the same again for x_dc). In the normal "
            "coordinates of the middle disk the identity would weigh th2'' and th2''' like the "
            "angle itself (adaug.synthesis.design.error_coordinates)")
_Q_COORDS = ("chosen: the coordinates the paper writes the plant model in: (31) theta3, "
             "theta3' (bottom disk), (39) s_l = [th2, th2', th3, th3'] (middle disk), with the "
             "controller's own states (the lead's, those of (40))")
_Q_COORDS_CART = ("chosen: the coordinates the paper writes the model in, (45): x, x', theta, "
                  "z_l2 = x'/l_p + theta' (its normal coordinates), with the controller's "
                  "states as estimates of them. Measured alternative (adaug run cart-pendulum "
                  "regulation, 2026-12-16): the identity in (x, theta, x', theta') weighs the "
                  "cart position error 3.5x less in P bbar and the augmented cart settles into "
                  "a 2.1 rad/s limit cycle of 2.4 deg at every stable scale tried (q = 1 to 3)")
_Q_SCALE = ("chosen: half the largest scale of Q for which the sampled adaptive loop with the "
            "NN linearised is stable, the smaller of that on the model and on the linear "
            "physics (for the torsional cases the identified (28)/(36)): a gain margin of 2 on "
            "the plant the paper's designers had (adaptation_edge; the check 'sampled adaptive "
            "loop (NN linearised)' of adaug verify). Derived at design time, not copied")
_SLOPE = "chosen: unit slope of the sigmoid (the paper gives no activation parameters)"
_INIT = ("chosen: M(0) = 0 (u_nn = 0 at start, the linear design acts alone) and N(0) uniform "
         "in [-0.1, 0.1], seed 0 (the paper gives no initial weights)")

DESIGN_NUMBERS: dict[str, dict[str, DesignNumber]] = {
    "torsional-bottom": {
        "K1": DesignNumber(_L32["K1"].value, _L32["K1"].unit, _L32["K1"].where),
        "a1": DesignNumber(_L32["a1"].value, _L32["a1"].unit, _L32["a1"].where),
        "b1": DesignNumber(_L32["b1"].value, _L32["b1"].unit, _L32["b1"].where),
        "observer_poles": _spectrum("observer_bottom"),
        "Q_shape": DesignNumber(None, "1", _Q_SHAPE),
        "Q_coordinates": DesignNumber("own", "-", _Q_COORDS),
        "q_scale": DesignNumber(None, "V^2/(error unit)^2", _Q_SCALE),
        "nn_hidden": DesignNumber(5, "1", "text after eq. (34) ('5 hidden layers': neurons)"),
        "nn_n_y": DesignNumber(5, "1", "text after eq. (34): 5 delayed y; = n1 of (19)"),
        "nn_n_u": DesignNumber(3, "1", "text after eq. (34): 3 delayed u; = n1 - r of (19)"),
        "nn_bias": DesignNumber(True, "1", "eq. (19): eta starts with 1"),
        "gamma_M": DesignNumber(0.5, "1", "text after eq. (34)"),
        "gamma_N": DesignNumber(0.5, "1", "text after eq. (34)"),
        "k": DesignNumber(1.3, "1", "text after eq. (34)"),
        "delay": DesignNumber(0.01, "s", "chosen: not given for the torsional cases; the one "
                              "delay the paper gives (eq. (47)); 10 samples at T = 1 ms, the "
                              "4 d = 40 ms window is 1/10 of the first flexible mode's period"),
        "slope": DesignNumber(1.0, "1", _SLOPE),
        "init_scale": DesignNumber(0.1, "1", _INIT),
        "u_dc": DesignNumber(LQGWeights(q_y=0.1, q_E=1e-3, r=1.0, w_b=100.0, w_E=1e-3, v=1e-2),
                             "-", _U_DC_BOTTOM),
        "T": _T,
    },
    "torsional-middle": {
        "A_c": DesignNumber(_A_C40_CORRECTED, "1/s", "eq. (40) with A_c[1, 2] = 127.5 for the "
                            "printed 128.7 (a misprint: module docstring), coordinates "
                            "s_l = [th2, th2', th3, th3'] of (39)"),
        "A_c_printed": _printed("A_c40", "1/s", ", as printed (variants 'printed-A_c' and "
                                "'as-printed')"),
        "b_c": _printed("b_c40", "1/s"),
        "c_c": _printed("c_c40", "V/rad", " as printed (sign: see module docstring)"),
        "d_c": DesignNumber(float(STATED_MATRICES["d_c40"][0][0]), "V/rad",
                            STATED_MATRICES["d_c40"][1]),
        "c_c_sign": DesignNumber(-1.0, "1", "chosen: c_c -> -c_c, the sign of (7) (evidence in "
                                 "the module docstring); variant 'as-printed' uses +1"),
        "observer_poles": _spectrum("observer_middle"),
        "Q_shape": DesignNumber(None, "1", _Q_SHAPE),
        "Q_coordinates": DesignNumber("own", "-", _Q_COORDS),
        "q_scale": DesignNumber(None, "V^2/(error unit)^2", _Q_SCALE),
        "nn_hidden": DesignNumber(5, "1", "chosen: 'in the similar manner as in the bottom "
                                  "disk' (text after eq. (40)): the same numbers"),
        "nn_n_y": DesignNumber(5, "1", "chosen: as the bottom disk"),
        "nn_n_u": DesignNumber(3, "1", "chosen: as the bottom disk"),
        "nn_bias": DesignNumber(True, "1", "eq. (19)"),
        "gamma_M": DesignNumber(0.5, "1", "chosen: as the bottom disk"),
        "gamma_N": DesignNumber(0.5, "1", "chosen: as the bottom disk"),
        "k": DesignNumber(1.3, "1", "chosen: as the bottom disk"),
        "delay": DesignNumber(0.01, "s", "chosen: as the bottom disk"),
        "slope": DesignNumber(1.0, "1", _SLOPE),
        "init_scale": DesignNumber(0.1, "1", _INIT),
        "u_dc": DesignNumber(LQGWeights(q_y=0.1, q_E=1e-3, r=1.0, w_b=1.0, w_E=1e-3, v=1e-2),
                             "-", _U_DC_TORSIONAL),
        "T": _T,
    },
    "cart-pendulum": {
        "C_meas": DesignNumber(np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]]), "1",
                               "text before eq. (46): measured x = xi_1 and theta = z_l1"),
        "Abar_eigenvalues": _spectrum("abar_pendulum"),
        "regulator_poles": DesignNumber(
            tuple(w for w in STATED_SPECTRA["abar_pendulum"][0] if w.imag == 0 or w.real == -4.9),
            "1/s", _SPLIT),
        "controller_observer_poles": DesignNumber(
            tuple(w for w in STATED_SPECTRA["abar_pendulum"][0]
                  if w.imag != 0 and w.real != -4.9), "1/s", _SPLIT),
        "high_bandwidth_regulator_poles": DesignNumber(
            tuple(w for w in STATED_SPECTRA["abar_pendulum"][0] if w.imag == 0 or w.real == -4.9),
            "1/s", "chosen: 'a high bandwidth design is stabilizing' (text before eq. (47)) "
            "gives no numbers; the regulator of the low-bandwidth design, the bandwidth is the "
            "observer's (next entry)"),
        "high_bandwidth_observer_poles": DesignNumber(
            tuple(4 * w for w in STATED_SPECTRA["abar_pendulum"][0]
                  if w.imag != 0 and w.real != -4.9), "1/s",
            "chosen: the low-bandwidth observer poles x 4. A sweep on the truth model "
            "(2026-12-12; regulation run, friction and encoders, 4 RK4 sub-steps, linear "
            "controller alone): "
            "observer x 1 diverges at 17.6 s, x 2, 3, 4, 6 hold the pendulum for the whole "
            "60 s (peak |theta| after 5 s 2.1, 0.61, 0.24, 0.33 deg), x 4 the best; speeding "
            "up the regulator instead makes the loop unstable on the frictionless linearised "
            "truth (regulator x 2 with observer x 2: real part +0.04 1/s; the earlier choice, "
            "cart mode x 10 and pendulum pair x 1.7, +0.89 1/s), because model (45) omits the "
            "rod inertia and damping"),
        "observer_poles": _spectrum("observer_pendulum"),
        "Q_shape": DesignNumber(None, "1", _Q_SHAPE),
        "Q_coordinates": DesignNumber("normal", "-", _Q_COORDS_CART),
        "q_scale": DesignNumber(None, "V^2/(error unit)^2", _Q_SCALE),
        "nn_hidden": DesignNumber(6, "1", "text before eq. (47)"),
        "nn_n_y": DesignNumber(2, "1", "eq. (47) text: x, x(t-d), theta, theta(t-d)"),
        "nn_n_u": DesignNumber(1, "1", "eq. (47) text: u"),
        "nn_outputs": DesignNumber((0, 1), "1", "eq. (47) text: both measured outputs"),
        "nn_bias": DesignNumber(False, "1", "eq. (47) text lists no constant entry"),
        "gamma_M": DesignNumber(150.0, "1", "eq. (47)"),
        "gamma_N": DesignNumber(150.0, "1", "eq. (47)"),
        "k": DesignNumber(1.2, "1", "eq. (47)"),
        "delay": DesignNumber(0.01, "s", "text before eq. (47)"),
        "slope": DesignNumber(1.0, "1", _SLOPE),
        "init_scale": DesignNumber(0.1, "1", _INIT),
        "u_dc": DesignNumber(None, "-", "text before eq. (47): 'u_dc = 0'"),
        "T": _T,
    },
}

VARIANTS: dict[str, tuple[str | None, ...]] = {
    "torsional-bottom": (None, "no-u_dc"),
    "torsional-middle": (None, "printed-A_c", "as-printed"),
    "cart-pendulum": (None, "high-bandwidth"),
}


def numbers(case: str) -> dict[str, DesignNumber]:
    """The design numbers of ``case``."""
    if case not in DESIGN_NUMBERS:
        raise UnknownNameError(f"unknown design case {case!r}; the built-in designs are "
                               f"{', '.join(DESIGN_NUMBERS)}")
    return DESIGN_NUMBERS[case]


def check_variant(case: str, variant: str | None) -> None:
    numbers(case)
    if variant not in VARIANTS[case]:
        named = [repr(v) for v in VARIANTS[case] if v is not None]
        known = ("none (only the default design)" if not named else
                 "the default (no --variant) and " + ", ".join(named))
        raise UnknownNameError(f"unknown variant {variant!r} of {case!r}; known: {known}")


def nn_settings(case: str) -> NNSettings:
    """The NN settings of ``case`` from the table."""
    t = numbers(case)
    return NNSettings(
        n_hidden=t["nn_hidden"].value, slope=t["slope"].value, delay=t["delay"].value,
        n_u=t["nn_n_u"].value, n_y=t["nn_n_y"].value,
        outputs=t["nn_outputs"].value if "nn_outputs" in t else (0,),
        bias=t["nn_bias"].value, gamma_M=t["gamma_M"].value, gamma_N=t["gamma_N"].value,
        k=t["k"].value, init_scale=t["init_scale"].value, seed=0)


def middle_coordinates_39() -> np.ndarray:
    """``T39`` (4, 4) with ``xi = T39 s_l``, ``s_l = [th2, th2', th3, th3']`` of (39).

    Evaluated from the xi maps of ``get_case("torsional-middle").model_nf`` (linear in the
    states of ``model_plant``), re-ordered from the plant's state order to that of (39).

    Raises
    ------
    ModelError
        When the maps are not linear or the plant's states are not named as expected.
    """
    case = get_case("torsional-middle")
    nf = case.model_nf
    states = list(nf.plant.states)
    X = sp.Matrix(states)
    J = sp.Matrix([nf.plant.subs_values(e) for e in nf.xi_map]).jacobian(X)
    if J.free_symbols & set(states):
        raise ModelError("the middle-disk model's xi maps are not linear in the states")
    J = np.array(J.evalf(), dtype=float)
    names = [str(s) for s in states]
    order39 = ["theta2", "omega2", "theta3", "omega3"]
    if sorted(names) != sorted(order39):
        raise ModelError(f"expected model_plant states {order39} in some order; found {names}")
    perm = np.zeros((4, 4))  # x_plant = perm @ s_l
    for k, nm in enumerate(order39):
        perm[names.index(nm), k] = 1.0
    return J @ perm


def middle_controller(variant: str | None = None) -> LinearController:
    """Controller (40) in the model's normal coordinates (``x_c -> T39 x_c``).

    ``variant=None``: ``c_c`` sign corrected (see module docstring); ``"as-printed"``: as
    printed. The state transformation does not change the transfer function ``e -> u``.
    """
    t = numbers("torsional-middle")
    sign = 1.0 if variant == "as-printed" else t["c_c_sign"].value
    A_c = t["A_c" if variant is None else "A_c_printed"].value
    ctl = LinearController(A_c, t["b_c"].value.reshape(-1, 1), sign * t["c_c"].value,
                           [t["d_c"].value])
    desc = {"as-printed": "controller (40) as printed",
            "printed-A_c": "controller (40) with c_c -> -c_c (sign of (7)), A_c as printed",
            None: "controller (40) with c_c -> -c_c (sign of (7)) and A_c[1, 2] = 127.5"}[variant]
    return ctl.transformed(middle_coordinates_39()).with_description(
        desc + ", state in normal coordinates x_c = T39 s_l")


def pendulum_controller(variant: str | None = None) -> LinearController:
    """Observer-based pole-placement controller for model (45), measuring ``x`` and ``theta``."""
    t = numbers("cart-pendulum")
    model = get_case("cart-pendulum").model
    key = "high_bandwidth_" if variant == "high-bandwidth" else ""
    reg = t[f"{key}regulator_poles"].value
    obs = t[f"{key}observer_poles" if key else "controller_observer_poles"].value
    ctl = LinearController.pole_placement(model, t["C_meas"].value, reg, obs)
    label = "high-bandwidth (chosen)" if key else "low-bandwidth (the paper's Abar spectrum)"
    return ctl.with_description(f"observer-based controller for model (45), {label}")


def bottom_controller() -> LinearController:
    t = numbers("torsional-bottom")
    return LinearController.lead(t["K1"].value, t["a1"].value, t["b1"].value)


#: the plant the built-in designs' adaptation gain is also checked on
LINEAR_PHYSICS = "linear physics (the truth without friction: eq. (28)/(36) identified)"


@functools.cache
def design_for_case(name: str, variant: str | None = None, *,
                    observer_scale: float = 1.0) -> AugmentedDesign:
    """The paper's augmented design for a built-in case (numbers from :data:`DESIGN_NUMBERS`).

    The linear controller (7) of the paper (the lead (32), the LQG (40) sign-corrected, or
    the observer-based controller with the ``Abar`` spectrum of the text before eq. (47)),
    the reference model (8)-(10), the reduced-order error observer (33) with the paper's
    poles, the NN (19)-(22) and, for the two disks, ``u_dc`` (23)-(26), sampled at
    ``T``. The scale of ``Q`` (16) is half the stability edge of the sampled adaptive loop
    (see ``DESIGN_NUMBERS[case]["q_scale"].source``). Built once per process and
    argument (cached).

    Parameters
    ----------
    name : {"torsional-bottom", "torsional-middle", "cart-pendulum"}
        The built-in case.
    variant : str or None, default None
        None: the default design. ``"printed-A_c"`` (middle disk: controller (40) with
        ``A_c`` as printed), ``"as-printed"`` (middle disk: (40) entirely as printed, whose
        unstable ``Abar`` is reported, not refused), ``"high-bandwidth"`` (pendulum: the
        high-bandwidth LQG of the text before eq. (47)) or ``"no-u_dc"`` (bottom disk: the
        design without ``u_dc``, the default before 2026-12-22).
    observer_scale : float, default 1.0
        Every error-observer pole times this factor (> 0), the rest of the design as it is
        (``q_scale`` that of the unscaled design): a point of the sensitivity neighbourhood
        of :mod:`adaug.paper.sensitivity`.

    Returns
    -------
    AugmentedDesign
        The design (:func:`adaug.synthesis.augmented_design`).

    Raises
    ------
    UnknownNameError
        An unknown case, or a variant the case does not have.

    Examples
    --------
    >>> import numpy as np
    >>> from adaug.paper import design_for_case
    >>> cart = design_for_case("cart-pendulum")
    >>> # Abar has the eigenvalues of the text before eq. (47):
    >>> # -0.3, -4.9 +- 1.3i, -8.2 +- 5.9i, -10.3 +- 2.4i, -31.6
    >>> sorted({(round(z.real, 1), round(abs(z.imag), 1))
    ...         for z in map(complex, cart.reference.eigenvalues)})
    [(-31.6, 0.0), (-10.3, 2.4), (-8.2, 5.9), (-4.9, 1.3), (-0.3, 0.0)]
    >>> cart.nn.n_hidden, cart.nn.gamma_M, cart.nn.k  # eq. (47)
    (6, 150.0, 1.2)
    >>> bottom = design_for_case("torsional-bottom")
    >>> # the lead (32) gives a dominant mode with omega_n = 3 rad/s and zeta = 0.8
    >>> z = next(complex(w) for w in bottom.reference.eigenvalues if w.imag > 0)
    >>> round(abs(z), 1), round(-z.real / abs(z), 1)
    (3.0, 0.8)
    """
    check_variant(name, variant)
    if not (isinstance(observer_scale, int | float) and math.isfinite(observer_scale)
            and observer_scale > 0):
        raise ParameterError(f"observer_scale must be a finite number > 0, got "
                             f"{observer_scale!r}")
    t = numbers(name)
    model = get_case(name).model
    poles = t["observer_poles"].value
    q_scale = t["q_scale"].value
    if observer_scale != 1.0:
        poles = tuple(observer_scale * complex(p) for p in poles)
        q_scale = design_for_case(name, variant).q_scale
    notes: tuple[str, ...] = ()
    if name == "torsional-bottom":
        ctl, C = bottom_controller(), None
    elif name == "torsional-middle":
        ctl, C = middle_controller(variant), None
        notes = (ctl.description,)
    else:
        ctl, C = pendulum_controller(variant), t["C_meas"].value
    full = f"{name}" + (f" ({variant})" if variant else "")
    return augmented_design(
        model, ctl, C, nn=nn_settings(name), observer="reduced-order",
        observer_poles=poles, Q=t["Q_shape"].value,
        Q_coordinates=t["Q_coordinates"].value, q_scale=q_scale,
        edge_plants={LINEAR_PHYSICS: get_case(name).physics_linear},
        u_dc=None if variant == "no-u_dc" else t["u_dc"].value,
        T=t["T"].value,
        allow_unstable=(variant == "as-printed"), name=full, notes=notes)


def design_report(name: str, variant: str | None = None) -> dict:
    """The built-in design as JSON-ready data, with the table of its numbers and sources.

    What ``adaug design CASE --json`` prints.

    Parameters
    ----------
    name : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`).
    variant : str or None, default None
        A design variant, as in :func:`design_for_case`.

    Returns
    -------
    dict
        :func:`adaug.synthesis.report.design_dict` of the design (its sampled adaptive loop
        also on the linear physics, when the design is usable), with ``"case"``,
        ``"variant"`` and ``"numbers"``: each entry of :data:`DESIGN_NUMBERS` as
        ``{"value", "unit", "source"}``.

    Raises
    ------
    UnknownNameError
        An unknown case or variant.
    """
    d = design_for_case(name, variant)
    out = design_dict(d)
    if d.usable:
        out["sampled_adaptive_loop"][LINEAR_PHYSICS] = adaptive_loop_summary(
            d, get_case(name).physics_linear, LINEAR_PHYSICS)
    out["case"] = name
    out["variant"] = variant
    out["numbers"] = {k: {"value": to_jsonable(v.value), "unit": v.unit, "source": v.source}
                      for k, v in numbers(name).items()}
    return out
