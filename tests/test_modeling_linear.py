"""Relative degree, zeros and normal forms of linear systems, against python-control."""

import control
import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adaug.errors import DimensionError, ModelError, NormalFormError, RelativeDegreeError
from adaug.modeling import (
    LinearNormalForm,
    LinearSystem,
    Parameter,
    ParameterSet,
    SymbolicPlant,
    linearize,
    normal_form,
    relative_degree,
    uncertainties,
)


def linear_plant(A, b, c, name="lin"):
    n = A.shape[0]
    xs = sp.symbols(f"x1:{n + 1}", real=True)
    u = sp.Symbol("u", real=True)
    X = sp.Matrix(xs)
    dyn = sp.Matrix(sp.nsimplify(sp.Matrix(A))) * X + sp.Matrix(sp.nsimplify(sp.Matrix(b))) * u
    y = (sp.Matrix(sp.nsimplify(sp.Matrix(c))).T * X)[0]
    return SymbolicPlant(name=name, states=xs, state_units=("1",) * n, input=u, input_unit="1",
                         dynamics=dyn, outputs=(("y", y),), regulated="y",
                         parameters=ParameterSet())


def tf_degree_difference(A, b, c):
    """Relative degree from python-control's transfer function (trailing zeros trimmed)."""
    tf = control.ss2tf(control.ss(A, b.reshape(-1, 1), c.reshape(1, -1), 0))
    num = np.asarray(tf.num[0][0], dtype=float)
    den = np.asarray(tf.den[0][0], dtype=float)
    scale = np.abs(num).max()
    num = np.trim_zeros(np.where(np.abs(num) < 1e-9 * scale, 0.0, num), "f")
    return len(den) - len(num)


small_ints = st.integers(-3, 3)


@st.composite
def random_system(draw):
    n = draw(st.integers(2, 4))
    A = np.array(draw(st.lists(small_ints, min_size=n * n, max_size=n * n)), float).reshape(n, n)
    b = np.array(draw(st.lists(small_ints, min_size=n, max_size=n)), float)
    c = np.array(draw(st.lists(small_ints, min_size=n, max_size=n)), float)
    # keep systems whose transfer function is not zero
    if all(abs(c @ np.linalg.matrix_power(A, k) @ b) < 1e-12 for k in range(n)):
        b[0], c[0] = 1.0, 1.0
        if all(abs(c @ np.linalg.matrix_power(A, k) @ b) < 1e-12 for k in range(n)):
            A[0, 0] += 1
    return A, b, c


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_system())
def test_relative_degree_equals_transfer_function_degree_difference(sys_):
    A, b, c = sys_
    if all(abs(c @ np.linalg.matrix_power(A, k) @ b) < 1e-12 for k in range(A.shape[0])):
        return  # zero transfer function: covered by its own error test
    plant = linear_plant(A, b, c)
    rd = relative_degree(plant)
    assert rd.r == tf_degree_difference(A, b, c)
    # the input coefficient is the first non-zero Markov parameter
    assert float(rd.input_coefficient) == pytest.approx(
        c @ np.linalg.matrix_power(A, rd.r - 1) @ b, rel=1e-12)


@pytest.mark.slow  # normal forms of the paper's cases
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_system())
def test_zero_dynamics_are_the_transmission_zeros(sys_):
    A, b, c = sys_
    n = A.shape[0]
    if all(abs(c @ np.linalg.matrix_power(A, k) @ b) < 1e-12 for k in range(n)):
        return
    nf = normal_form(linear_plant(A, b, c))
    # independent: roots of python-control's numerator polynomial, the zeros of y/u
    tf = control.ss2tf(control.ss(A, b.reshape(-1, 1), c.reshape(1, -1), 0))
    num = np.asarray(tf.num[0][0], dtype=float)
    num = np.trim_zeros(np.where(np.abs(num) < 1e-9 * np.abs(num).max(), 0.0, num), "f")
    den = np.asarray(tf.den[0][0], dtype=float)
    # compare polynomials, not roots (repeated zeros make roots ill-conditioned): the
    # characteristic polynomial of the zero dynamics is the monic numerator of y/u
    # (ss2tf does not cancel pole-zero pairs, so its numerator has degree n - r)
    assert nf.zero_dynamics_jacobian().shape == (n - nf.r, n - nf.r)
    assert len(num) - 1 == n - nf.r == len(den) - 1 - nf.r
    charpoly = np.poly(nf.zero_dynamics_jacobian()) if n > nf.r else np.array([1.0])
    np.testing.assert_allclose(charpoly, num / num[0], rtol=1e-8, atol=1e-8)


@pytest.mark.slow  # symbolic inverses of the paper's cases
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_system(), st.integers(0, 2**31 - 1))
def test_normal_form_inverse_composes_to_identity(sys_, seed):
    A, b, c = sys_
    if all(abs(c @ np.linalg.matrix_power(A, k) @ b) < 1e-12 for k in range(A.shape[0])):
        return
    nf = normal_form(linear_plant(A, b, c))
    rng = np.random.default_rng(seed)
    for _ in range(3):
        x = rng.uniform(-2, 2, A.shape[0])
        np.testing.assert_allclose(nf.from_normal(nf.to_normal(x)), x, rtol=1e-10, atol=1e-10)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_system())
def test_linear_normal_form_preserves_transfer_function(sys_):
    A, b, c = sys_
    if all(abs(c @ np.linalg.matrix_power(A, k) @ b) < 1e-12 for k in range(A.shape[0])):
        return
    lnf = LinearNormalForm.from_statespace(A, b, c)
    # canonical: internal dynamics driven by y only (G0 = g0 c_m^T)
    assert np.allclose(lnf.G0[:, 1:], 0.0, atol=1e-9 * max(1, np.abs(lnf.A).max()))
    orig = control.ss(A, b.reshape(-1, 1), c.reshape(1, -1), 0)
    new = lnf.to_control()
    for w in (0.37, 1.3, 4.1):
        g1 = control.evalfr(orig, 1j * w)
        g2 = control.evalfr(new, 1j * w)
        if np.isfinite(g1):
            assert abs(g1 - g2) <= 1e-8 * max(1.0, abs(g1))


@pytest.mark.slow  # uncertainties of the paper's cases
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_system())
def test_uncertainties_vanish_when_plant_equals_model(sys_):
    A, b, c = sys_
    if all(abs(c @ np.linalg.matrix_power(A, k) @ b) < 1e-12 for k in range(A.shape[0])):
        return
    nf = normal_form(linear_plant(A, b, c))
    U = uncertainties(nf, nf)
    assert sp.simplify(U.delta1) == 0
    assert all(sp.simplify(e) == 0 for e in U.delta2)
    # and against the numeric model in normal form of the same plant
    U2 = uncertainties(nf, LinearNormalForm.from_normal_form(nf))
    fn = U2.numeric()
    rng = np.random.default_rng(0)
    args = rng.uniform(-1, 1, len(U2.variables))
    assert abs(fn["delta1"](*args)) < 1e-9
    assert np.all(np.abs(fn["delta2"](*args)) < 1e-9)


def test_linearize_matches_finite_differences():
    A = np.array([[0.0, 1.0], [-2.0, -0.3]])
    plant = linear_plant(A, np.array([0.0, 1.0]), np.array([1.0, 0.0]))
    lin = linearize(plant)
    np.testing.assert_allclose(lin.A, A, atol=1e-14)
    np.testing.assert_allclose(lin.B[:, 0], [0, 1], atol=1e-14)


def test_infinite_relative_degree_is_an_error():
    # y = x2 is not reachable from u (x2' = -x2, no coupling)
    A = np.array([[-1.0, 0.0], [0.0, -2.0]])
    plant = linear_plant(A, np.array([1.0, 0.0]), np.array([0.0, 1.0]))
    with pytest.raises(RelativeDegreeError, match="infinite"):
        relative_degree(plant)


def test_relative_degree_undefined_at_operating_point():
    x = sp.Symbol("x", real=True)
    u = sp.Symbol("u", real=True)
    plant = SymbolicPlant(name="bilinear", states=(x,), state_units=("1",), input=u,
                          input_unit="1", dynamics=sp.Matrix([x * u]), outputs=(("y", x),),
                          regulated="y", parameters=ParameterSet())
    with pytest.raises(RelativeDegreeError, match="vanishes|not defined"):
        relative_degree(plant)
    # away from x = 0 it is defined, but not on a region that contains x = 0
    rd = relative_degree(plant, x0=[1.0])
    assert rd.r == 1
    with pytest.raises(RelativeDegreeError, match="contains 0"):
        rd.check_region(plant, {"x": (-1.0, 1.0)})
    lo, hi = rd.check_region(plant, {"x": (0.5, 1.0)})
    assert 0.5 <= lo <= hi <= 1.0


def test_normal_form_rejects_bad_internal_coordinates():
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -2.0, -3.0]])
    # y = x1, x1' = x2 + u: r = 1, two internal coordinates, functions of x2 and x3
    plant = linear_plant(A, np.array([1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    x1, x2, x3 = plant.states
    xi1, z1, z2 = sp.symbols("xi1 z1 z2", real=True)
    with pytest.raises(NormalFormError, match="needs n - r = 2"):
        normal_form(plant, [x3])
    with pytest.raises(NormalFormError, match="depends on the input"):
        normal_form(plant, [x1 + x2, x3])
    with pytest.raises(NormalFormError, match="singular Jacobian"):
        normal_form(plant, [x2, 2 * x2])
    with pytest.raises(NormalFormError, match="does not invert"):
        normal_form(plant, [x2, x3], inverse=[xi1, z2, z1])
    ok = normal_form(plant, [x2, x3], inverse=[xi1, z1, z2])
    assert ok.r == 1


def test_linear_normal_form_errors():
    with pytest.raises(RelativeDegreeError, match="high-frequency gain"):
        LinearNormalForm(a=[0.0, 0.0], b=0.0, F0=np.zeros((0, 0)), G0=np.zeros((0, 2)),
                         h0=np.zeros(0))
    A = np.diag([-1.0, -2.0])
    with pytest.raises(NormalFormError, match="orthogonal to b"):
        LinearNormalForm.from_statespace(A, [1.0, 1.0], [1.0, 0.0], z_rows=[[1.0, 0.0]])
    with pytest.raises(DimensionError, match="incompatible dimensions of"):
        LinearNormalForm.from_statespace(A, [1.0, 1.0, 1.0], [1.0, 0.0])


def test_model_with_other_relative_degree_is_rejected():
    A = np.array([[0.0, 1.0], [0.0, -1.0]])
    nf2 = normal_form(linear_plant(A, np.array([0.0, 1.0]), np.array([1.0, 0.0])))
    nf1 = normal_form(linear_plant(A, np.array([0.0, 1.0]), np.array([1.0, 1.0])))
    with pytest.raises(RelativeDegreeError, match="same relative degree|requires the model"):
        uncertainties(nf2, nf1)


def test_parameters_validate():
    from adaug.errors import ParameterError

    s = sp.Symbol("J", positive=True)
    with pytest.raises(ParameterError, match="not finite"):
        Parameter(s, float("nan"), "kg*m^2", "test")
    with pytest.raises(ParameterError, match="mass or inertia and must be > 0"):
        Parameter(s, -1.0, "kg*m^2", "test")
    with pytest.raises(ParameterError, match="negative"):
        Parameter(s, -1.0, "N*m/rad", "test")
    with pytest.raises(ParameterError, match="not a number"):
        Parameter(s, "heavy", "kg*m^2", "test")
    ps = ParameterSet.of([Parameter(s, 1.0, "kg*m^2", "test")])
    with pytest.raises(ParameterError, match="unknown parameter"):
        ps.replace({"K": 2.0})
    with pytest.raises(ParameterError, match="defined twice"):
        ParameterSet.of([Parameter(s, 1.0, "kg", "a"), Parameter(s, 2.0, "kg", "b")])


# ------------------------------------------------------------- linear systems as plants
def test_linear_system_as_plant_linearises_back_to_itself():
    rng = np.random.default_rng(4)
    A, B, C = rng.normal(size=(3, 3)), rng.normal(size=(3, 2)), rng.normal(size=(2, 3))
    sys_ = LinearSystem(A, B, C, np.zeros((2, 2)), ("a", "b", "c"), ("u", "d"), ("y", "z"))
    plant = sys_.to_plant("lin")
    assert [str(s) for s in plant.disturbances] == ["d"] and plant.regulated == "y"
    back = linearize(plant)
    for M, N in ((back.A, A), (back.B, B), (back.C, C)):
        np.testing.assert_allclose(M, N, rtol=1e-14, atol=1e-14)
    again = LinearSystem.from_control(sys_.to_control())
    assert again.state_names == ("a", "b", "c") and again.output_names == ("y", "z")
    np.testing.assert_array_equal(again.A, A)


def test_linear_system_as_plant_errors():
    sys_ = LinearSystem(np.eye(1), np.ones((1, 1)), np.ones((1, 1)), np.ones((1, 1)), ("x",),
                        ("u",), ("y",))
    with pytest.raises(ModelError, match="to_plant needs D = 0"):
        sys_.to_plant()
    with pytest.raises(DimensionError, match="must be continuous-time; found dt = 0.1"):
        LinearSystem.from_control(control.ss(0.5, 1, 1, 0, 0.1))
    with pytest.raises(DimensionError, match="expected a control.StateSpace; found str"):
        LinearSystem.from_control("G")
