"""The smooth friction models: limits and slopes from their definitions."""

import math

import pytest
import sympy as sp

from adaug.modeling import coulomb, stribeck, tooth_ripple

v, x = sp.symbols("v x", real=True)


def test_coulomb_is_a_smoothed_sign():
    f = coulomb(v, 0.5, 1e-3)
    assert float(f.subs(v, 1.0)) == pytest.approx(0.5, rel=1e-12)  # saturated far from 0
    assert float(f.subs(v, -1.0)) == pytest.approx(-0.5, rel=1e-12)
    assert float(sp.diff(f, v).subs(v, 0)) == pytest.approx(0.5 / 1e-3)  # slope f_c / v_eps


def test_stribeck_breaks_away_at_f_s_and_slides_at_f_c():
    f = stribeck(v, 0.5, 0.8, 0.01, 1e-4)
    # (f_c + (f_s - f_c) exp(-(v/v_s)^2)) tanh(v/v_eps) at v = v_s / 5, v / v_eps = 20
    assert float(f.subs(v, 2e-3)) == pytest.approx((0.5 + 0.3 * math.exp(-0.04))
                                                   * math.tanh(20), rel=1e-12)
    assert float(f.subs(v, 1.0)) == pytest.approx(0.5, rel=1e-9)


def test_tooth_ripple_is_periodic_in_the_pitch():
    r = tooth_ripple(x, 0.05, 3e-3)
    for x0 in (0.0, 1e-3, 2.2e-3):
        assert float(r.subs(x, x0 + 3e-3)) == pytest.approx(float(r.subs(x, x0)), abs=1e-15)
    assert max(abs(float(r.subs(x, k * 1e-4))) for k in range(31)) == pytest.approx(0.05, rel=2e-2)
