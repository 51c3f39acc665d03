"""Interval enclosures and branch-and-bound maxima against sampling and closed forms."""

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adaug.errors import DimensionError, ModelError
from adaug.verify import enclose, maximize, minimize

x, y = sp.symbols("x y", real=True)

coef = st.floats(-3, 3, allow_nan=False, allow_infinity=False)
freq = st.floats(-4, 4, allow_nan=False, allow_infinity=False)


@st.composite
def function_and_box(draw):
    """A random polynomial + trig + tanh combination and a random box."""
    c = [draw(coef) for _ in range(6)]
    w = [draw(freq) for _ in range(4)]
    expr = (c[0] * x**2 + c[1] * x * y + c[2] * y**3 + c[3] * sp.sin(w[0] * x + w[1] * y)
            + c[4] * sp.cos(w[2] * x * y) + c[5] * sp.tanh(w[3] * y - x))
    lo = [draw(st.floats(-3, 2)) for _ in range(2)]
    width = [draw(st.floats(0.01, 3)) for _ in range(2)]
    return expr, {x: (lo[0], lo[0] + width[0]), y: (lo[1], lo[1] + width[1])}


def grid_values(expr, box, n=121):
    f = sp.lambdify([x, y], expr, "numpy")
    gx, gy = np.meshgrid(np.linspace(*box[x], n), np.linspace(*box[y], n), indexing="ij")
    return np.broadcast_to(np.asarray(f(gx, gy), dtype=float), gx.shape)


@pytest.mark.slow  # many branch-and-bound runs
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(function_and_box())
def test_upper_bound_encloses_sampled_maximum(fb):
    expr, box = fb
    tol = 1e-3
    b = maximize(expr, box, tol=tol, rtol=0.0, max_boxes=4000, samples=200)
    vals = grid_values(expr, box)
    assert b.upper >= vals.max() - 1e-12
    assert b.lower <= b.upper
    if b.status == "converged":
        assert b.upper - b.lower <= tol * (1 + 1e-9)
    # the attained value is a value of f at the witness point
    f = sp.lambdify([x, y], expr, "numpy")
    assert f(b.witness[x], b.witness[y]) == pytest.approx(b.lower, abs=1e-9)


@settings(max_examples=25, deadline=None)
@given(function_and_box())
def test_single_enclosure_contains_all_samples(fb):
    expr, box = fb
    lo, hi = enclose(expr, box)
    vals = grid_values(expr, box, 41)
    assert lo <= vals.min() + 1e-12 and vals.max() <= hi + 1e-12


@pytest.mark.parametrize("bx, by", [((-1.0, 2.0), (-0.5, 3.0)),   # contains pi/2 and 0
                                    ((2.0, 4.0), (1.0, 2.5)),    # endpoints only
                                    ((-4.0, -2.5), (3.5, 7.0))])  # contains 2 pi for cos
def test_known_maximum_of_sin_plus_cos(bx, by):
    def max_sin(a, b):
        k = math.ceil((a - math.pi / 2) / (2 * math.pi))
        return 1.0 if math.pi / 2 + 2 * math.pi * k <= b else max(math.sin(a), math.sin(b))

    def max_cos(a, b):
        k = math.ceil(a / (2 * math.pi))
        return 1.0 if 2 * math.pi * k <= b else max(math.cos(a), math.cos(b))

    exact = max_sin(*bx) + max_cos(*by)
    b = maximize(sp.sin(x) + sp.cos(y), {x: bx, y: by}, tol=1e-8, rtol=0.0)
    assert b.status == "converged"
    assert b.lower <= exact + 1e-12 <= b.upper + 2e-12
    assert b.upper - exact <= 1e-7


def test_minimum_of_a_quadratic_is_bracketed():
    b = minimize((x - 0.3) ** 2 + (y + 0.2) ** 2 - 1, {x: (-1, 1), y: (-1, 1)}, tol=1e-7)
    assert b.lower <= -1.0 <= b.upper
    assert b.upper + 1.0 <= 1e-6 and b.status == "converged"


def test_even_powers_and_sqrt_respect_their_domain():
    lo, hi = enclose(x**2, {x: (-1.0, 2.0)})
    assert 0.0 <= 1e-12 + lo and lo <= 0.0 and 4.0 <= hi <= 4.0 * (1 + 1e-7)
    lo, hi = enclose(sp.sqrt(x), {x: (-1.0, 4.0)})
    assert lo <= 0.0 <= lo + 1e-12 and 2.0 <= hi <= 2.0 * (1 + 1e-7)
    lo, hi = enclose(sp.exp(x) * sp.tanh(y), {x: (-1.0, 2.0), y: (0.5, 1.0)})
    assert lo <= math.exp(-1) * math.tanh(0.5) and hi >= math.exp(2) * math.tanh(1.0)
    assert hi <= math.exp(2) * math.tanh(1.0) * (1 + 1e-6)


def test_pole_inside_the_box_is_unbounded():
    b = maximize(1 / x, {x: (-1.0, 1.0)}, max_boxes=200)
    assert b.status == "unbounded" and b.upper == math.inf


def test_constant_expression_without_variables():
    b = maximize(sp.Float(3.5) * sp.pi, {})
    assert b.lower <= 3.5 * math.pi <= b.upper and b.gap <= 1e-12


def test_errors_name_the_problem():
    with pytest.raises(ModelError, match="unsupported node gamma"):
        maximize(sp.gamma(x), {x: (1.0, 2.0)})
    with pytest.raises(ModelError, match="symbol y"):
        maximize(x + y, {x: (0.0, 1.0)})
    with pytest.raises(DimensionError, match="lo <= hi"):
        maximize(x, {x: (1.0, 0.0)})
