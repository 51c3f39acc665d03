"""Assumptions 1-3 on cases built to pass and to fail, and on the paper's plants.

Expected numbers are derived here from closed forms and the case parameters, not read from
the code under test.
"""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
import sympy as sp

from adaug.errors import DimensionError, ModelError
from adaug.modeling import (
    LinearNormalForm,
    Parameter,
    ParameterSet,
    SymbolicPlant,
    normal_form,
    uncertainties,
)
from adaug.paper import get_case
from adaug.verify import (
    assumption1,
    assumption2,
    assumption3,
    condition17,
    contraction_multi_input,
    contraction_over_box,
    in_original_coordinates,
    minimum_phase,
    unmatched_bound,
)

x, y, u = sp.symbols("x y u", real=True)
z1, z2, z3 = sp.symbols("z1 z2 z3", real=True)


# ------------------------------------------------------------------ Assumption 1
def fake_uncertainties(f2, z2s):
    """The attributes assumption1 reads, for an f2 written by hand (no parameters)."""
    return SimpleNamespace(z2=tuple(z2s), xi=(x,), z1=(), f2=sp.ImmutableMatrix(f2),
                           truth=SimpleNamespace(plant=SimpleNamespace(subs_values=lambda e: e)))


def test_assumption1_linear_stable_holds_globally():
    r = assumption1(fake_uncertainties([[z3], [-4 * z2 - z3 + x]], (z2, z3)))
    assert r.status == "holds" and r.numbers["linear_in_z2"]
    # eigenvalues of [[0, 1], [-4, -1]]: -1/2 +- i sqrt(15)/2
    assert r.margin == pytest.approx(0.5, abs=1e-12)


def test_assumption1_unstable_is_violated_and_nonlinear_is_local_only():
    r = assumption1(fake_uncertainties([[z3], [4 * z2 - z3]], (z2, z3)))
    assert r.status == "violated"
    r = assumption1(fake_uncertainties([[z3], [-4 * z2 - z3 - sp.tanh(10 * z3)]], (z2, z3)))
    assert r.status == "inconclusive" and "global" in r.detail and r.margin > 0


def test_assumption1_without_unmodelled_dynamics_holds_trivially():
    r = assumption1(fake_uncertainties(sp.zeros(0, 1), ()))
    assert r.status == "holds" and "trivially" in r.detail


# ------------------------------------------------------------------ Assumption 2 (17)
def test_condition17_holds_with_the_closed_form_margin():
    g = 2 + sp.Rational(1, 2) * sp.sin(x) * (1 + u**2) / 2
    box = {x: (-1.0, 2.0), u: (-1.0, 1.0)}
    r = condition17(g, 2.0, box)
    # max g = 2 + 0.5 at sin = 1, u = +-1 (pi/2 in [-1, 2]); min g = 2 - 0.5 sin(1)
    g_max, g_min = 2.5, 2 - 0.5 * math.sin(1.0)
    expected = min(2.0 - g_max / 2, g_min)
    assert r.status == "holds"
    assert r.margin == pytest.approx(expected, abs=1e-5) and r.margin <= expected + 1e-12


def test_control_reversal_is_a_violation():
    # dh/du = cos(x) changes sign on [0, 2]: control reversal
    r = condition17(sp.cos(x), 1.0, {x: (0.0, 2.0)})
    assert r.status == "violated" and "reversal" in r.detail
    assert r.numbers["sign_margin"] <= math.cos(2.0) + 1e-9
    # too large an effectiveness: |dh/du|/2 = 2.5 > |b| = 2
    r = condition17(sp.Float(5.0), 2.0, {})
    assert r.status == "violated" and r.margin == pytest.approx(-0.5, abs=1e-12)
    with pytest.raises(ModelError, match="0 < \\|b\\|"):
        condition17(sp.Float(1.0), 0.0, {})


def reversal_plant(k=2.0):
    """p' = v, v' = -p - v + k (1 + 2 sin p) u: dh/du = k (1 + 2 sin p) changes sign at
    p = -pi/6; the linear model (a = (-1, -1), b = k) has the effectiveness at p = 0."""
    p, v, w, kk = sp.symbols("p v w k", real=True)
    plant = SymbolicPlant(
        name="reversal", states=(p, v), state_units=("m", "m/s"), input=w, input_unit="V",
        dynamics=sp.Matrix([v, -p - v + kk * (1 + 2 * sp.sin(p)) * w]), outputs=(("y", p),),
        regulated="y",
        parameters=ParameterSet.of([Parameter(symbol=kk, value=k, unit="m/s^2/V",
                                              source="test")]))
    model = LinearNormalForm(a=[-1.0, -1.0], b=k, F0=[], G0=[], h0=[])
    return uncertainties(normal_form(plant), model)


def test_condition17_on_a_plant_with_control_reversal():
    k = 2.0
    unc = reversal_plant(k)
    r = assumption2(unc, k, {"p": (-1.0, 1.0), "v": (-1.0, 1.0), "w": (-1.0, 1.0)})
    assert r.status == "violated"
    assert r.numbers["dh_du_min"]["upper"] <= k * (1 - 2 * math.sin(1.0)) + 1e-9 < 0
    # on |p| <= 0.2 the effectiveness stays in k [1 - 2 sin 0.2, 1 + 2 sin 0.2]
    r = assumption2(unc, k, {"p": (-0.2, 0.2), "v": (-1.0, 1.0), "w": (-1.0, 1.0)})
    expected = min(k - k * (1 + 2 * math.sin(0.2)) / 2, k * (1 - 2 * math.sin(0.2)))
    assert r.status == "holds" and r.margin == pytest.approx(expected, abs=1e-5)


def test_contraction_for_two_inputs():
    b = np.diag([2.0, 3.0])
    lo = np.array([[1.5, -0.2], [-0.3, 2.5]])
    hi = np.array([[2.5, 0.2], [0.3, 3.5]])
    r = contraction_multi_input(b, lo, hi)
    assert r.status == "holds" and r.numbers["vertices"] == 16
    # no matrix of the interval has a larger contraction factor than the certified one
    rng = np.random.default_rng(0)
    for _ in range(500):
        G = lo + (hi - lo) * rng.random((2, 2))
        assert np.linalg.norm(np.eye(2) - np.linalg.solve(b, G), 2) <= r.numbers["rho"] + 1e-12
    # an interval matrix reaching a singular effectiveness is not proved, and an attained
    # value with a reversed diagonal proves the violation
    lo2 = lo.copy()
    lo2[0, 0] = -0.5
    assert contraction_multi_input(b, lo2, hi).status == "inconclusive"
    assert contraction_multi_input(b, lo2, hi, samples=[lo2]).status == "violated"
    with pytest.raises(DimensionError, match="expected \\(2, 2\\)"):
        contraction_multi_input(b, lo[:1], hi)


def test_contraction_over_a_box_from_a_symbolic_effectiveness():
    b = np.diag([2.0, 3.0])
    G = sp.Matrix([[2 + 0.4 * sp.sin(x), 0.2 * y], [0.1 * x * y, 3 + 0.5 * sp.cos(y)]])
    box = {x: (-1.0, 1.0), y: (-1.0, 1.0)}
    r = contraction_over_box(G, b, box)
    assert r.status == "holds"
    # the rigorous entry bounds contain the closed-form ranges
    assert r.numbers["dh_du_hi"][0, 0] >= 2 + 0.4 * math.sin(1.0)
    assert r.numbers["dh_du_lo"][1, 1] <= 3 + 0.5 * math.cos(1.0)
    # a reversed first input (2 -> -2 + ...) is shown violated by attained samples
    G2 = G.copy()
    G2[0, 0] = -2 + 0.4 * sp.sin(x)
    assert contraction_over_box(G2, b, box).status == "violated"


@pytest.mark.parametrize("g_lo, g_hi, b", [(0.5, 3.0, 2.0), (-1.0, 1.0, 2.0), (1.0, 4.5, 2.0),
                                           (-3.0, -0.1, -2.0)])
def test_one_input_contraction_is_condition17(g_lo, g_hi, b):
    m = contraction_multi_input([[b]], [[g_lo]], [[g_hi]])
    c = condition17(g_lo + (g_hi - g_lo) * (sp.sin(x) + 1) / 2, b, {x: (-2.0, 2.0)})
    assert (m.status == "holds") == (c.status == "holds")


# ------------------------------------------------------------------ Assumption 3
def test_assumption3_linear_growth_is_certified():
    d2 = [sp.Rational(1, 2) * sp.sin(x) + 0.1 * y**2]
    box = {x: (-2.0, 2.0), y: (-1.0, 1.0)}
    r = unmatched_bound(d2, [x, y], box, gamma1=0.6, gamma1_max=1.0, gamma2_max=1.0)
    assert r.status == "holds"
    f = sp.lambdify([x, y], sp.Abs(d2[0]) - 0.6 * sp.sqrt(x**2 + y**2), "numpy")
    gx, gy = np.meshgrid(np.linspace(-2, 2, 401), np.linspace(-1, 1, 201))
    needed = max(float(np.max(f(gx, gy))), 0.0)
    assert needed <= r.numbers["gamma2"] <= needed + 0.02 + 1e-3
    # the LP pair fits every sample it was fitted to (re-checked lower bound)
    assert r.numbers["lp_gamma1"] >= 0 and r.numbers["lp_gamma2"] >= 0


def test_assumption3_superlinear_growth_is_violated():
    # Delta_2 = x^3 on [-10, 10] with gamma_1 = 1 needs gamma_2 = max(|x|^3 - |x|) = 990
    r = unmatched_bound([x**3], [x], {x: (-10.0, 10.0)}, gamma1=1.0, gamma2_max=10.0)
    assert r.status == "violated" and r.margin < 0
    assert r.numbers["gamma2_attained"] == pytest.approx(990.0, rel=1e-9)
    assert r.numbers["gamma2"] >= 990.0


def test_assumption3_empty_delta2_holds_with_zero_gammas():
    r = unmatched_bound([], [], {})
    assert r.status == "holds" and r.numbers["gamma1"] == r.numbers["gamma2"] == 0.0


# ------------------------------------------------------------------ the paper's cases
@pytest.fixture(scope="module")
def cart():
    return get_case("cart-pendulum")


@pytest.fixture(scope="module")
def bottom():
    return get_case("torsional-bottom")


@pytest.mark.parametrize("theta_range", [(-0.5, 0.5), (-math.pi, math.pi)])
def test_cart_pendulum_condition17_matches_closed_form(cart, theta_range):
    p = {k: cart.truth.parameters[k].value for k in ("a1", "M", "m")}
    a1, M, m = p["a1"], p["M"], p["m"]
    b = a1 / M

    def dhdu(th):
        return a1 / (M + m * (1 - 0.75 * np.cos(th) ** 2))

    th = np.linspace(*theta_range, 200001)
    g_max = float(np.max(dhdu(th)))  # cos^2 = 1 at theta = 0 in both ranges
    assert g_max == pytest.approx(a1 / (M + m / 4), rel=1e-12)
    g_min = float(np.min(dhdu(th)))
    expected = min(b - g_max / 2, g_min)
    region = dict(cart.region, theta=theta_range)
    r = assumption2(cart.uncertainties, cart.model.b, region)
    assert cart.model.b == pytest.approx(b, rel=1e-12)
    assert r.status == "holds"
    assert expected - 1e-5 <= r.margin <= expected + 1e-9
    assert r.numbers["size_margin"] == pytest.approx(b - g_max / 2, abs=1e-5)


def test_torsional_bottom_violates_condition17(bottom):
    K_vt = bottom.truth.parameters["K_vt"].value
    J3 = bottom.truth.parameters["J3"].value
    J = bottom.model_plant.parameters["J"].value
    g, b = K_vt / J3, K_vt / (3 * J)  # dh/du of the truth; b of the rigid model
    assert g / 2 > b
    r = assumption2(bottom.uncertainties, bottom.model.b, bottom.region)
    assert r.status == "violated"
    assert r.numbers["max_abs_dh_du_over_2"] == pytest.approx(g / 2, rel=1e-9)
    assert r.margin == pytest.approx(b - g / 2, rel=1e-6)


@pytest.mark.slow  # interval branch-and-bound of a paper case
def test_torsional_bottom_assumption1_is_local_and_minimum_phase(bottom):
    unc = bottom.uncertainties
    r = assumption1(unc, bottom.region)
    assert r.status == "inconclusive"  # friction makes f2 nonlinear in z2
    assert np.all(np.real(r.numbers["jacobian_eigenvalues"]) < 0)
    # the Stribeck dip gives negative damping: d(omega1')/d(omega1) > 0 somewhere in Omega
    reg = r.numbers["regional"]
    assert reg["status"] != "holds"
    plant = unc.truth.plant
    w1 = unc.z2[2]
    f = sp.Matrix(plant.subs_values(unc.f2)).xreplace({s: 0 for s in unc.xi + unc.z1})[2]
    d = sp.lambdify([w1], sp.diff(f, w1), "numpy")
    grid = np.linspace(-10, 10, 400001)
    peak = float(np.max(d(grid)))
    assert peak > 0 and peak <= reg["jacobian_hi"][2, 2] <= peak + 1e-4
    assert minimum_phase(bottom.truth_nf).status == "holds"
    assert assumption3(bottom.uncertainties, bottom.region).numbers["gamma2"] == 0.0


@pytest.mark.slow  # interval branch-and-bound of the cart
def test_cart_pendulum_is_non_minimum_phase_and_assumption3_certified(cart):
    assert minimum_phase(cart.truth_nf).status == "violated"
    assert assumption1(cart.uncertainties).status == "holds"  # no z2
    r = assumption3(cart.uncertainties, cart.region, gamma1=4.0, max_boxes=4000, tol=1e-2,
                    rtol=5e-2)
    assert r.status == "holds"
    # independent grid of Omega: the certified gamma_2 covers every grid point
    unc = cart.uncertainties
    exprs, box = in_original_coordinates(unc.truth, list(unc.delta2) + list(unc.xi + unc.z1),
                                         cart.region)
    syms = list(box)
    f = sp.lambdify(syms, sp.sqrt(exprs[0]**2 + exprs[1]**2)
                    - 4.0 * sp.sqrt(sum(e**2 for e in exprs[2:])), "numpy")
    grid = np.meshgrid(*[np.linspace(*box[s], 15) for s in syms], indexing="ij")
    assert float(np.max(f(*grid))) <= r.numbers["gamma2"]
    assert r.numbers["gamma2_attained"] <= r.numbers["gamma2"]


def test_region_must_cover_the_states_used(cart):
    with pytest.raises(ModelError, match="no interval for \\['theta'\\]"):
        region = {k: v for k, v in cart.region.items() if k != "theta"}
        assumption2(cart.uncertainties, cart.model.b, region)


@pytest.mark.slow  # verifies a paper case
def test_verification_serialises_to_json(bottom):
    from adaug.paper import verify_case

    v = verify_case("torsional-bottom", simulate=False)
    names = " ".join(c.name for c in v.checks)
    for part in ("assumption 1", "assumption 2", "assumption 3", "minimum phase"):
        assert part in names
    d = json.loads(json.dumps(v.to_json()))
    assert d["all_required_hold"] is v.all_required_hold and len(d["checks"]) == len(v)
    for c in d["checks"]:
        assert c["status"] in ("holds", "violated", "inconclusive") and c["detail"]


def test_assumption3_chooses_gamma1_below_the_limit():
    # ||Delta_2|| = 2 |x|: the LP (gamma_2 weighted 10) picks gamma_1 = 2, above the limit 1
    r = unmatched_bound([2 * x], [x], {x: (-1.0, 1.0)}, gamma1_max=1.0, weight=10.0)
    assert r.numbers["lp_gamma1"] == pytest.approx(2.0, rel=1e-6)
    assert r.numbers["gamma1"] == pytest.approx(0.9, rel=1e-12)
    # needed gamma_2 = max (2 - 0.9)|x| = 1.1 on |x| <= 1
    assert 1.1 - 1e-9 <= r.numbers["gamma2"] <= 1.1 + 0.02 and r.status == "holds"
