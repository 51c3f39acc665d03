"""Every modeling error path names the problem and the fix."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from adaug.errors import DimensionError, ModelError, UnknownNameError
from adaug.modeling import (
    Parameter,
    ParameterSet,
    SymbolicPlant,
    factor,
    from_factors,
    from_mechanical,
    linearize,
    low_frequency_gain,
    rigid_body_model,
)
from adaug.paper import get_case

x, v, a, u = sp.symbols("x v a u", real=True)
k = sp.Symbol("k", positive=True)
P = ParameterSet.of([Parameter(k, 2.0, "N/m", "test")])


def plant(**kw):
    base = dict(name="p", states=(x, v), state_units=("m", "m/s"), input=u, input_unit="N",
                dynamics=sp.Matrix([v, -k * x + u]), outputs=(("y", x),), regulated="y",
                parameters=P)
    base.update(kw)
    return SymbolicPlant(**base)


def test_valid_plant():
    p = plant()
    np.testing.assert_allclose(p.numeric_dynamics()([1.0, 0.5], 0.25), [0.5, -1.75])


def test_unknown_symbol():
    c = sp.Symbol("c")
    with pytest.raises(ModelError, match=r"neither states.*\['c'\].*declare them"):
        plant(dynamics=sp.Matrix([v, -k * x - c * v + u]))


def test_regulated_not_measured():
    with pytest.raises(ModelError, match="not among the measured outputs"):
        plant(regulated="theta")


def test_output_with_feedthrough():
    with pytest.raises(ModelError, match="depends directly on the input"):
        plant(outputs=(("y", x + u),))


def test_output_with_a_disturbance():
    w = sp.Symbol("w")
    with pytest.raises(ModelError, match=r"output depends on the disturbances \['w'\].*y = h\(x\)"):
        plant(dynamics=sp.Matrix([v, -k * x + u + w]), disturbances=(w,), disturbance_units=("N",),
              outputs=(("y", x + w),))


def test_dimension_mismatches():
    with pytest.raises(DimensionError, match="column of 2"):
        plant(dynamics=sp.Matrix([v]))
    with pytest.raises(DimensionError, match="2 states but 1 state units"):
        plant(state_units=("m",))
    with pytest.raises(DimensionError, match="shape"):
        plant().numeric_dynamics()(np.zeros(3), 0.0)


def test_not_an_equilibrium():
    p = plant(dynamics=sp.Matrix([v, -k * x + u + 1]))
    with pytest.raises(ModelError, match="not an equilibrium"):
        linearize(p)


def test_multiple_inputs_rejected():
    with pytest.raises(ModelError, match="single-input"):
        plant(input=(u,))


def test_mechanical_nonlinear_in_acceleration():
    with pytest.raises(ModelError, match="not linear in the accelerations"):
        from_mechanical("m", q=(x,), qd=(v,), qdd=(a,), equations=[a**2 + k * x - u],
                        input=u, input_unit="N", q_units=("m",), outputs=[("y", x)],
                        regulated="y", parameters=P)


def test_mechanical_singular_mass_matrix():
    y2, w2, b2 = sp.symbols("y2 w2 b2", real=True)
    with pytest.raises(ModelError, match="mass matrix .* singular"):
        from_mechanical("m", q=(x, y2), qd=(v, w2), qdd=(a, b2),
                        equations=[a + b2 + k * x - u, 2 * a + 2 * b2 + y2],
                        input=u, input_unit="N", q_units=("m", "m"), outputs=[("y", x)],
                        regulated="y", parameters=P)


def test_mechanical_counts():
    with pytest.raises(DimensionError, match="as many velocities"):
        from_mechanical("m", q=(x,), qd=(v,), qdd=(a,), equations=[a, a], input=u,
                        input_unit="N", q_units=("m",), outputs=[("y", x)], regulated="y",
                        parameters=P)


def test_unknown_case():
    with pytest.raises(UnknownNameError, match="unknown case 'nope'.*torsional-bottom"):
        get_case("nope")


def test_rigid_body_model_needs_an_integrator():
    import control

    with pytest.raises(ModelError, match="one integrator"):
        rigid_body_model(control.tf([1.0], [1.0, 2.0, 1.0]))


@settings(max_examples=40, deadline=None)
@given(st.floats(0.5, 50), st.lists(st.tuples(st.floats(0.001, 0.9), st.floats(0.5, 40)),
                                    min_size=0, max_size=2),
       st.lists(st.tuples(st.floats(0.001, 0.9), st.floats(0.5, 40)), min_size=1, max_size=2),
       st.floats(0.05, 5))
def test_factor_round_trip(gain, zp, pp, c):
    # distinct, well separated roots: repeated roots are ill-conditioned (error ~ sqrt(eps))
    ws = sorted([w for _, w in zp + pp] + [c])
    assume(all(b > 1.2 * a for a, b in zip(ws, ws[1:])))
    tf = from_factors(gain, integrators=1, zero_pairs=zp, pole_pairs=pp, pole_reals=[c])
    f = factor(tf)
    assert f.integrators == 1
    assert f.gain == pytest.approx(gain, rel=1e-9)
    assert f.pole_reals[0] == pytest.approx(c, rel=1e-6)
    for (z1, w1), (z2, w2) in zip(sorted(pp, key=lambda t: t[1]), f.pole_pairs, strict=True):
        assert w2 == pytest.approx(w1, rel=1e-5) and z2 == pytest.approx(z1, rel=1e-4, abs=1e-7)
    # low-frequency gain: K prod(w_z^2) / (c prod(w_p^2))
    expect = gain * np.prod([w * w for _, w in zp]) / (c * np.prod([w * w for _, w in pp]))
    assert low_frequency_gain(tf) == pytest.approx(expect, rel=1e-6)


# ---------------------------------------------------------------- the remaining error paths
def _lin():
    from adaug.modeling import LinearSystem

    return LinearSystem(np.diag([-1.0, -2.0]), [[1.0], [1.0]], [[1.0, 0.0]], [[0.0]],
                        ("a", "b"), ("u",), ("y",))


def _cases():
    import control

    from adaug.errors import (
        NormalFormError,
        ParameterError,
        RelativeDegreeError,
    )
    from adaug.modeling import (
        LinearNormalForm,
        LinearSystem,
        construct_internal_coordinates,
        linear_coefficients,
        normal_form,
        relative_degree,
        uncertainties,
    )

    w = sp.Symbol("w", real=True)
    nl = plant(dynamics=sp.Matrix([v, -k * sp.sin(x) + u]))
    # input direction that rotates with the state: no linear or momentum construction
    rot = SymbolicPlant(name="rot", states=(x, v, w), state_units=("1",) * 3, input=u,
                        input_unit="1", dynamics=sp.Matrix([v, sp.cos(w) * u, sp.sin(w) * u]),
                        outputs=(("y", x),), regulated="y", parameters=P)
    yield "symbol", ParameterError, "must be a sympy.Symbol", lambda: Parameter("J", 1.0, "kg", "t")
    yield "unknown-param", ParameterError, "unknown parameter 'c'", lambda: P["c"]
    yield "no-states", DimensionError, "at least one state", lambda: plant(
        states=(), state_units=(), dynamics=sp.zeros(0, 1))
    yield "repeat", ModelError, "repeat", lambda: plant(states=(x, x))
    yield "dist-units", DimensionError, "disturbance units", lambda: plant(
        disturbances=(sp.Symbol("d"),))
    yield "output-name", ModelError, "has no output 'z'", lambda: plant().output("z")
    yield "nonfinite", DimensionError, "non-finite", lambda: LinearSystem(
        [[np.nan]], [[1.0]], [[1.0]], [[0.0]], ("a",), ("u",), ("y",))
    yield "state-names", DimensionError, "state names", lambda: LinearSystem(
        np.eye(2), [[1.0], [1.0]], [[1.0, 0.0]], [[0.0]], ("a",), ("u",), ("y",))
    yield "io-name", ModelError, "no output named 'q'", lambda: _lin().siso(0, "q")
    yield "io-index", DimensionError, "out of range", lambda: _lin().siso(3, 0)
    yield "zero-tf", ModelError, "Markov parameters vanish", lambda: LinearSystem(
        np.diag([-1.0, -2.0]), [[1.0], [0.0]], [[0.0, 1.0]], [[0.0]], ("a", "b"), ("u",),
        ("y",)).transfer_function()
    yield "x0-shape", DimensionError, "x0 must have shape", lambda: linearize(plant(), [0.0])
    yield "bounds-name", RelativeDegreeError, "unknown variables", lambda: relative_degree(
        nl).coefficient_range(nl, {"q": (0, 1)})
    yield "bounds-order", RelativeDegreeError, "lo > hi", lambda: relative_degree(
        nl).coefficient_range(nl, {"x": (1, 0)})
    yield "construct", NormalFormError, "could construct only", lambda: (
        construct_internal_coordinates(rot))
    yield "z-names", DimensionError, "z_names has 2 names for 1", lambda: normal_form(
        plant(dynamics=sp.Matrix([u - x, -v])), z_names=("a", "b"))
    yield "inverse-len", NormalFormError, "inverse must have 2", lambda: normal_form(
        SymbolicPlant(name="r1", states=(x, v), state_units=("1", "1"), input=u,
                      input_unit="1", dynamics=sp.Matrix([u - x, -v]), outputs=(("y", x),),
                      regulated="y", parameters=P), [v], inverse=[x])
    yield "no-inverse", NormalFormError, "could not invert", lambda: normal_form(
        SymbolicPlant(name="r2", states=(x, v), state_units=("1", "1"), input=u,
                      input_unit="1", dynamics=sp.Matrix([u - x, -v]), outputs=(("y", x),),
                      regulated="y", parameters=P), [v**3 + v + sp.exp(v)])
    yield "region-names", NormalFormError, "unknown states", lambda: normal_form(
        nl).check_region({"q": (0, 1)})
    yield "rank", NormalFormError, "not independent", lambda: LinearNormalForm.from_statespace(
        np.diag([-1.0, -2.0, -3.0]), [1.0, 0.0, 0.0], [1.0, 0.0, 0.0],
        z_rows=[[0.0, 1.0, 0.0], [0.0, 2.0, 0.0]])
    yield "tf-siso", DimensionError, "SISO", lambda: LinearNormalForm.from_transfer_function(
        control.tf([[[1.0], [1.0]]], [[[1.0, 1.0], [1.0, 2.0]]]))
    yield "not-linear", NormalFormError, "not linear", lambda: linear_coefficients(
        normal_form(nl))
    yield "model-bigger", DimensionError, "cannot exceed", lambda: uncertainties(
        normal_form(plant(dynamics=sp.Matrix([u - x, -v]))),
        LinearNormalForm(a=[-1.0], b=1.0, F0=-np.eye(3), G0=np.zeros((3, 1)), h0=np.zeros(3)))
    yield "modelled", DimensionError, "distinct indices", lambda: uncertainties(
        normal_form(plant(dynamics=sp.Matrix([u - x, -v]))),
        LinearNormalForm(a=[-1.0], b=1.0, F0=-np.eye(1), G0=np.zeros((1, 1)), h0=np.zeros(1)),
        modelled=[3])
    yield "factor-siso", DimensionError, "SISO", lambda: factor(
        control.tf([[[1.0], [1.0]]], [[[1.0, 1.0], [1.0, 2.0]]]))
    yield "factor-zero", ModelError, "is zero", lambda: factor(control.tf([0.0], [1.0, 1.0]))
    yield "factor-origin", ModelError, "zero\\(s\\) at the origin", lambda: factor(
        control.tf([1.0, 0.0], [1.0, 1.0, 1.0]))


@pytest.mark.parametrize("label, exc, pattern, call", list(_cases()),
                         ids=[c[0] for c in _cases()])
def test_error_path(label, exc, pattern, call):
    with pytest.raises(exc, match=pattern):
        call()
