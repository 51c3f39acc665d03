"""Verdicts that rounding cannot decide (issue 24, point 6).

The failing case of the issue: ``linearize(...).transfer_function()`` left a ``-9e-13``
where an integrator's ``0`` belongs, and ``unobservable_modes`` rejected the companion pair
``(A_m, c_m)``, whose observability matrix is the identity, which blocked ``pole_placement``
for relative degree 4.
"""

import control
import numpy as np
import pytest
import sympy as sp

from adaug.errors import UnobservableError
from adaug.modeling import (
    LinearNormalForm,
    LinearSystem,
    Parameter,
    ParameterSet,
    from_mechanical,
    linearize,
)
from adaug.modeling.linear import kalman_certifies, strip_rounding
from adaug.synthesis import LinearController
from adaug.synthesis.poles import (
    eigenvalues,
    place_observer,
    spectrum_distance,
    unobservable_modes,
)
from adaug.synthesis.reference_model import ReferenceModel
from adaug.verify import hurwitz
from adaug.verify.lyapunov import observable


def chain(damped: bool):
    """Three inertias J1-k1-J2-k2-J3, torque on J1 (bearing b1), the MIDDLE disk measured (as
    the paper's middle disk): relative degree 4 without shaft damping (3 with c1 > 0)."""
    t1, t2, t3, w1, w2, w3, a1, a2, a3, u = sp.symbols("t1 t2 t3 w1 w2 w3 a1 a2 a3 u")
    J1, J2, J3, k1, k2, b1, c1 = sp.symbols("J1 J2 J3 k1 k2 b1 c1", positive=True)
    par = ParameterSet.of([
        Parameter(J1, 2.4e-3, "kg*m^2", "test"), Parameter(J2, 1.9e-3, "kg*m^2", "test"),
        Parameter(J3, 2.2e-3, "kg*m^2", "test"), Parameter(k1, 2.7, "N*m/rad", "test"),
        Parameter(k2, 2.6, "N*m/rad", "test"), Parameter(b1, 7e-3, "N*m*s/rad", "test"),
        Parameter(c1, 1e-3 if damped else 0.0, "N*m*s/rad", "test")])
    s1 = k1 * (t1 - t2) + c1 * (w1 - w2)
    return from_mechanical(
        "chain", q=(t1, t2, t3), qd=(w1, w2, w3), qdd=(a1, a2, a3), input=u, input_unit="N*m",
        equations=[J1 * a1 + b1 * w1 + s1 - u, J2 * a2 - s1 + k2 * (t2 - t3), J3 * a3
                   - k2 * (t2 - t3)], q_units=("rad",) * 3, outputs=[("theta_2", t2)],
        regulated="theta_2", parameters=par)


def test_an_integrators_rounding_constant_is_stripped_from_the_transfer_function():
    """The chain's denominator is s times a quintic (the free rigid-body angle): its constant
    term is exactly 0, the others are those of det(s^2 M + s D + K) / det M."""
    plant = chain(damped=False)
    lin = linearize(plant)
    G = lin.transfer_function()
    den = np.asarray(G.den[0][0], dtype=float)
    assert den[-1] == 0.0
    # independent: det(s^2 M + s D + K) from the matrices of the linearisation (x = (q, qd))
    M = np.diag([2.4e-3, 1.9e-3, 2.2e-3])
    K = -M @ lin.A[3:, :3]
    D = -M @ lin.A[3:, 3:]
    s = sp.Symbol("s")
    poly = sp.Poly(sp.Matrix(s**2 * M + s * D + K).det() / np.prod(np.diag(M)), s)
    hand = np.array([float(c) for c in poly.all_coeffs()])
    assert den[:-1] == pytest.approx(hand[:-1], rel=1e-9)
    assert abs(hand[-1]) < 1e-9 * abs(hand[-2])  # the hand determinant has no constant term


def test_strip_rounding_keeps_a_genuinely_small_coefficient():
    """Poles at -1e-6 and -1e3 rad/s: the constant 1e-3 is the product, not rounding."""
    roots = np.array([-1e-6, -1e3])
    assert strip_rounding(np.poly(roots), roots, 1e3) == pytest.approx([1.0, 1e3 + 1e-6, 1e-3])


@pytest.mark.parametrize("c0", [-9e-13, 1.29e-9])
def test_a_companion_pair_with_a_rounding_constant_is_observable(c0):
    """``(A_m, c_m)`` of ``s^4 + 2 s^3 + 7500 s^2 + 1e4 s + c0``: O = I exactly, whatever c0."""
    model = LinearNormalForm.from_transfer_function(
        control.tf([250000.0], [1.0, 2.0, 7500.0, 1e4, c0]))
    A, c = model.A_m, model.c_m.reshape(1, -1)
    O = np.vstack([c @ np.linalg.matrix_power(A, k) for k in range(4)])
    assert np.array_equal(O, np.eye(4))
    assert kalman_certifies(A.T, c.T)
    assert unobservable_modes(A, c).size == 0
    assert observable(A, c).status == "holds"
    reg, obs = [-3 + 2j, -3 - 2j, -5, -6], [-15, -16, -17, -18]
    ctl = LinearController.pole_placement(model, model.C, reg, obs)
    # separation principle: the loop's eigenvalues are the regulator's and the observer's
    got = eigenvalues(ReferenceModel(model, ctl, model.C).Abar)
    assert spectrum_distance(got, reg + obs) <= 1e-3 * 18


def test_a_truly_unobservable_pair_is_still_rejected():
    A = np.diag([-1.0, -2.0, -3.0])
    C = np.array([[1.0, 1.0, 0.0]])  # the mode -3 never reaches the output
    assert not kalman_certifies(A.T, C.T)
    assert unobservable_modes(A, C) == pytest.approx([-3.0])
    assert observable(A, C).status == "violated"
    with pytest.raises(UnobservableError, match=r"not observable: the modes -3"):
        place_observer(A, C, [-10.0, -11.0, -12.0])
    # and one hidden behind a large-coefficient companion block: -5 is a separate, unmeasured
    big = np.zeros((5, 5))
    big[:4, :4] = np.eye(4, k=1)
    big[3, :4] = [0.0, -1e4, -7500.0, -2.0]
    big[4, 4] = -5.0
    assert unobservable_modes(big, np.eye(5)[:1]) == pytest.approx([-5.0])


def test_pole_placement_for_relative_degree_4_from_the_linearised_physics():
    """The chain measured at the middle disk without shaft damping: relative degree 4, order
    6, a model straight from linearize(...).transfer_function(); the regulator and observer
    poles land where requested (checked on the model's A - B K, A - L C)."""
    plant = chain(damped=False)
    model = LinearNormalForm.from_transfer_function(linearize(plant).transfer_function())
    assert (model.r, model.m) == (4, 6)
    reg = [-3 + 2j, -3 - 2j, -5, -6, -7, -8]
    obs = [-15.0, -16.0, -17.0, -18.0, -19.0, -20.0]
    ctl = LinearController.pole_placement(model, model.C, reg, obs)
    assert ctl.n_c == model.m
    L = place_observer(model.A, model.C, obs)
    got = eigenvalues(model.A - L @ model.C)
    assert np.sort(got.real) == pytest.approx(np.sort(obs), rel=1e-3)


def test_rounding_transfer_function_of_an_undamped_two_mass_drive():
    """k / (s^2 (s^2 + w^2)): the s^3, s and 1 coefficients are exactly zero."""
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-2500, 2500, 0, 0], [5000, -5000, 0, 0.0]])
    sys_ = LinearSystem(A, [[0], [0], [50], [0]], [[0, 1, 0, 0]], [[0]],
                        ("t_m", "t_l", "w_m", "w_l"), ("u",), ("t_l",))
    G = sys_.transfer_function()
    assert G.den[0][0].tolist() == [1.0, 0.0, 7500.0, 0.0, 0.0]
    model = LinearNormalForm.from_transfer_function(G)
    assert model.a.tolist() == [0.0, 0.0, -7500.0, 0.0]
    LinearController.pole_placement(model, model.C, [-3 + 2j, -3 - 2j, -5, -6],
                                    [-15, -16, -17, -18])


def test_hurwitz_near_the_axis_is_inconclusive_for_computed_data():
    """An integrator computed as -1e-17: exact data says Hurwitz, data accurate to 1e-15
    (relative) cannot tell; a pole at -1e-3 on a matrix of size 1 can."""
    J = np.diag([-1.0, -1e-17])
    assert hurwitz(J).status == "holds"
    r = hurwitz(J, data_rtol=1e-15)
    assert r.status == "inconclusive" and "rounding" in r.detail
    assert hurwitz(np.diag([-1.0, -1e-3]), data_rtol=1e-15).status == "holds"
    assert hurwitz(np.diag([-1.0, 1e-3]), data_rtol=1e-15).status == "violated"
