"""The ultimate-bound estimate against a case worked out by hand."""

import numpy as np
import pytest

from adaug.paper import design_for_case
from adaug.verify.ultimate import reference_state_gain, ultimate_bound


def test_reference_state_gain_of_a_first_order_lag():
    # x' = -a x + a y_c: impulse response a e^{-a t}, L1 norm 1
    assert reference_state_gain(np.array([[-3.0]]), np.array([3.0])) == pytest.approx(1, rel=1e-3)


def test_bound_formula_by_hand():
    d = design_for_case("torsional-bottom")  # Delta_2 empty: gamma terms vanish
    r = ultimate_bound(d, M_bar=1.0, eps_star=0.1, y_c_max=0.3)
    n = r.numbers
    dbar = 2 * np.sqrt(d.nn.n_hidden) * 1.0 + 0.1
    lam = n["lambda_min_Q"]
    c = 2 * n["norm_P_bbar"] * dbar
    rho = c**2 / (2 * lam) + d.nn.k * 1.0
    V = n["lambda_max_P"] * 2 * rho / lam + rho / (d.nn.k * d.nn.gamma_M)
    assert r.holds
    assert n["E_bound"] == pytest.approx(np.sqrt(V / n["lambda_min_P"]), rel=1e-12)


def test_too_large_gamma1_gives_no_bound():
    d = design_for_case("cart-pendulum")
    r = ultimate_bound(d, M_bar=1.0, eps_star=0.1, y_c_max=0.15, gamma1=1e6, gamma2=0.0)
    assert r.status == "inconclusive" and "too large" in r.detail
