"""SymPy -> CasADi translation against SymPy's own NumPy code (lambdify) at random points."""

import casadi
import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from adaug.errors import ModelError
from adaug.paper.cases import CASE_NAMES, get_case
from adaug.sim import output_function, plant_function, to_casadi


def _random_points(plant, rng, count=200):
    """States with angles in +-1, velocities in +-2 (many near the friction scale v_eps)."""
    n, nd = plant.n, len(plant.disturbances)
    x = rng.uniform(-1.0, 1.0, (count, n))
    x[: count // 2] *= rng.choice([1.0, 1e-2, 1e-3], size=(count // 2, 1))  # near v = 0
    u = rng.uniform(-5.0, 5.0, count)
    d = rng.uniform(-1.0, 1.0, (count, nd))
    return x, u, d


@pytest.mark.parametrize("name", CASE_NAMES)
def test_plant_function_equals_numeric_dynamics(name):
    plant = get_case(name).truth
    f_ref = plant.numeric_dynamics()
    f = plant_function(plant)
    assert f.name_in() == ["x", "u", "d"]
    rng = np.random.default_rng(1)
    for x, u, d in zip(*_random_points(plant, rng), strict=True):
        ref = f_ref(x, u, d)
        got = np.asarray(f(x, u, d)).ravel()
        # 1e-12 relative, measured against the size of the vector (a component can cancel)
        assert_allclose(got, ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref)))


@pytest.mark.parametrize("name", CASE_NAMES)
def test_parameters_as_input_equal_substituted_values(name):
    plant = get_case(name).truth
    f = plant_function(plant)
    fp = plant_function(plant, parameters_as_input=True)
    assert fp.name_in() == ["x", "u", "d", "p"]
    values = plant.parameters.values()
    p = np.array([values[s] for s in plant.parameters.symbols])
    rng = np.random.default_rng(2)
    for x, u, d in zip(*_random_points(plant, rng, 20), strict=True):
        a = np.asarray(f(x, u, d)).ravel()
        b = np.asarray(fp(x, u, d, p)).ravel()
        assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.max(np.abs(a)))


@pytest.mark.parametrize("name", CASE_NAMES)
def test_output_function_equals_numeric_outputs(name):
    plant = get_case(name).truth
    h, h_ref = output_function(plant), plant.numeric_outputs()
    x = np.random.default_rng(3).uniform(-1, 1, plant.n)
    assert_allclose(np.asarray(h(x)).ravel(), h_ref(x), rtol=1e-15)


def test_functions_and_piecewise_against_lambdify():
    x, y = sp.symbols("x y")
    exprs = [
        sp.Piecewise((x, x < 0), (x**2, x < 1), (sp.exp(-x), True)),
        sp.sqrt(sp.Abs(x)) * sp.sign(y) + x ** sp.Rational(3, 2) * 0 + sp.Max(x, y, 0.1),
        sp.atan2(y, x) + sp.tan(x) + sp.log(1 + x**2) + sp.Min(x, y) - y**-2,
        sp.cosh(x) * sp.sinh(y) + sp.pi * sp.E + sp.asin(x / 3) + sp.floor(3 * y),
        sp.Piecewise((1.0, sp.And(x > 0, sp.Not(y > 0))), (2.0, sp.Or(x < -0.5, y < 0)), (3, True)),
    ]
    X, Y = casadi.SX.sym("x"), casadi.SX.sym("y")
    F = casadi.Function("F", [X, Y], [casadi.vertcat(*to_casadi(exprs, {x: X, y: Y}))])
    ref = sp.lambdify([x, y], exprs, modules="numpy")
    rng = np.random.default_rng(4)
    for a, b in rng.uniform(-2, 2, (100, 2)):
        with np.errstate(invalid="ignore"):
            expected = np.array(ref(a, b), dtype=float)
        got = np.asarray(F(a, b)).ravel()
        ok = np.isfinite(expected)
        assert_allclose(got[ok], expected[ok], rtol=1e-13, atol=1e-14)


def test_piecewise_without_true_branch_is_nan_outside():
    x = sp.Symbol("x")
    X = casadi.SX.sym("x")
    (e,) = to_casadi(sp.Piecewise((x, x > 0)), {x: X})
    F = casadi.Function("F", [X], [e])
    assert float(F(2.0)) == 2.0
    assert np.isnan(float(F(-1.0)))


def test_shared_subexpressions_become_one_node():
    x = sp.Symbol("x")
    X = casadi.SX.sym("x")
    common = sp.tanh(x / 3)
    out = to_casadi([common + 1, 2 * common], {x: X})
    F = casadi.Function("F", [X], out)
    ops = [F.instruction_id(k) for k in range(F.n_instructions())]
    assert ops.count(casadi.OP_TANH) == 1


def test_unknown_node_is_named():
    x = sp.Symbol("x")
    with pytest.raises(ModelError, match="besselj"):
        to_casadi([sp.besselj(0, x)], {x: casadi.SX.sym("x")})


def test_missing_symbol_is_named():
    x, k = sp.symbols("x k")
    with pytest.raises(ModelError, match="symbol k has no CasADi counterpart"):
        to_casadi([k * x], {x: casadi.SX.sym("x")})


def test_complex_number_rejected():
    x = sp.Symbol("x")
    with pytest.raises(ModelError, match="ImaginaryUnit"):
        to_casadi([sp.I * x], {x: casadi.SX.sym("x")})


@pytest.mark.parametrize("name", ["torsional-bottom", "a--b", "3-disk", "_x_", "-"])
def test_function_names_are_valid_casadi_names(name):
    from adaug.sim.sympy_casadi import c_name

    casadi.Function(c_name(name), [casadi.SX.sym("x")], [casadi.SX.sym("x") * 0])
