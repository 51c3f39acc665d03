"""The paper's three plants: derived equations against independent computations and the paper."""

import control
import numpy as np
import pytest
import sympy as sp

from adaug.modeling import factor, linearize, normal_form, rigid_body_model
from adaug.modeling.friction import stribeck, tooth_ripple
from adaug.modeling.symbolic import is_identically_zero
from adaug.paper import STATED, get_case, identify_torsional
from adaug.paper.parameters import STATED_MATRICES

TF28_KEYS = ["K_a", "c", "zeta_z1", "omega_z1", "zeta_z2", "omega_z2", "zeta_p1", "omega_p1",
             "zeta_p2", "omega_p2"]


def chain_matrices(J, B, K, Kvt):
    """The linear, friction-free chain (27) written out by hand, states (theta1..3, omega1..3)."""
    J = np.asarray(J, float)
    Km = K * np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 1]])
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[3:, :3] = -np.linalg.solve(np.diag(J), Km)
    A[3:, 3:] = -np.diag(B / J)
    b = np.zeros(6)
    b[5] = Kvt / J[2]
    return A, b


def flat(f):
    """Factors as the flat dict of eq. (28)'s names."""
    d = {"K_a": f.gain, "c": f.pole_reals[0]}
    for i, (z, w) in enumerate(f.zero_pairs, 1):
        d[f"zeta_z{i}"], d[f"omega_z{i}"] = z, w
    for i, (z, w) in enumerate(f.pole_pairs, 1):
        d[f"zeta_p{i}"], d[f"omega_p{i}"] = z, w
    return d


@pytest.fixture(scope="module")
def bottom():
    return get_case("torsional-bottom")


@pytest.fixture(scope="module")
def middle():
    return get_case("torsional-middle")


@pytest.fixture(scope="module")
def cart():
    return get_case("cart-pendulum")


# ------------------------------------------------------------------ torsional pendulum
def test_bottom_physics_tf_against_hand_written_state_space(bottom):
    p = {k: bottom.truth.parameters[k].value for k in ("J1", "J2", "J3", "B", "K", "K_vt")}
    A, b = chain_matrices((p["J1"], p["J2"], p["J3"]), p["B"], p["K"], p["K_vt"])
    c = np.zeros(6)
    c[2] = 1.0
    ref = control.ss2tf(control.ss(A, b[:, None], c[None, :], 0))
    ours = bottom.physics_tf()
    for w in (0.05, 1.0, 9.0, 16.5, 30.0):
        g_ref = control.evalfr(ref, 1j * w)
        assert abs(control.evalfr(ours, 1j * w) - g_ref) <= 1e-7 * abs(g_ref)


def test_identified_parameters_reproduce_tf28(bottom):
    derived = flat(factor(bottom.physics_tf()))
    for k in TF28_KEYS:
        assert derived[k] == pytest.approx(STATED["tf28"][k].value, rel=0.02), k


def test_stated_physical_parameters_do_not_reproduce_tf28():
    s = {k: v.value for k, v in STATED["torsional"].items()}
    J = s["J"]
    A, b = chain_matrices((J, J, J), s["B"], s["K"], s["K_vt"])
    # high-frequency gain K_vt/J3 and rigid-body pole B/J: a factor ~10 away from eq. (28)
    assert s["K_vt"] / J == pytest.approx(4.078, rel=1e-3)
    assert STATED["tf28"]["K_a"].value / (s["K_vt"] / J) > 9
    assert STATED["tf28"]["c"].value / (s["B"] / J) > 9
    lowest_flexible = np.sort(np.abs(np.linalg.eigvals(A).imag))[-1]
    assert lowest_flexible < 0.5 * STATED["tf28"]["omega_p2"].value


def test_identification_scale_and_consistency():
    ident = identify_torsional()
    assert ident.K_vt == STATED["torsional"]["K_vt"].value
    # the printed J = 0.103 is a misplaced decimal point of the identified 0.0104
    assert ident.J == pytest.approx(STATED["torsional"]["J"].value / 10, rel=0.02)
    assert ident.B == pytest.approx(STATED["torsional"]["B"].value, rel=0.05)
    assert max(abs(v) for v in ident.relative_residuals.values()) < 0.02


def test_middle_physics_reproduces_tf36(middle):
    """Independent evidence for the identification: (36) from the added-mass inertias."""
    derived = flat(factor(middle.physics_tf()))
    for k, v in STATED["tf36"].items():
        assert derived[k] == pytest.approx(v.value, rel=0.02), k


def test_bottom_model_is_the_low_frequency_model_of_tf28(bottom):
    via_tf = rigid_body_model(bottom.physics_tf())
    for w in (0.1, 1.0, 3.0):
        g1 = control.evalfr(via_tf, 1j * w)
        assert abs(control.evalfr(bottom.model_tf(), 1j * w) - g1) <= 1e-9 * abs(g1)
    m = bottom.model
    assert m.b == pytest.approx(STATED["tf30"]["K"].value, rel=0.005)
    assert -m.a[1] == pytest.approx(STATED["tf30"]["c"].value, rel=0.01)
    np.testing.assert_allclose(m.A_m, [[0, 1], [0, m.a[1]]])


def test_middle_model_matches_eq39(middle):
    lin = linearize(middle.model_plant)
    # (39) orders the states theta2, theta2', theta3, theta3'
    names = list(lin.state_names)
    order = [names.index(n) for n in ("theta2", "omega2", "theta3", "omega3")]
    A = lin.A[np.ix_(order, order)]
    b = lin.B[order, 0]
    A39, _ = STATED_MATRICES["A_m39"]
    b39, _ = STATED_MATRICES["b_m39"]
    nz = A39 != 0
    np.testing.assert_allclose(A[nz], A39[nz], rtol=0.01)
    assert np.all(A[~nz] == 0)
    np.testing.assert_allclose(b, b39, rtol=0.01)
    f = factor(middle.model_tf())
    s = STATED["tf38"]
    assert f.gain == pytest.approx(s["K"].value, rel=0.01)
    assert f.pole_pairs[0][1] == pytest.approx(s["omega_n"].value, rel=0.01)
    assert f.pole_pairs[0][0] == pytest.approx(s["zeta_n"].value, rel=0.02)
    assert f.pole_reals[0] == pytest.approx(s["c"].value, rel=0.01)


@pytest.mark.slow  # normal forms of the paper's cases
def test_torsional_relative_degrees_and_coordinates(bottom, middle):
    assert bottom.truth_nf.r == 2 and bottom.truth_nf.rd.is_global
    assert middle.truth_nf.r == 4 and middle.truth_nf.rd.is_global
    assert tuple(map(str, bottom.truth_nf.z_map)) == ("theta1", "theta2", "omega1", "omega2")
    assert tuple(map(str, middle.truth_nf.z_map)) == ("theta1", "omega1")
    p = middle.truth.parameters
    # dh/du = K K_vt / (J2 J3) (leading coefficient of (36)); b = K K_vt / (2 J^2) of (38)
    k = p["K"].value * p["K_vt"].value / (p["J2"].value * p["J3"].value)
    assert float(middle.truth.subs_values(middle.uncertainties.dh_du)) == pytest.approx(k, 1e-12)


def test_torsional_zero_dynamics_are_the_zeros(bottom, middle):
    for case in (bottom, middle):
        def by_imag(v):
            return np.array(sorted(v, key=lambda c: (round(c.imag, 6), round(c.real, 6))))

        w = by_imag(case.linear_truth_nf.zero_dynamics_eigenvalues())
        z = by_imag(case.physics_linear.zeros(0, case.truth.regulated))
        np.testing.assert_allclose(w, z, rtol=1e-8)
        assert case.linear_truth_nf.is_minimum_phase()
    # with J1 of the middle configuration the zero is at sqrt(K/J1) (eq. (37) with theta2 = 0)
    p = middle.truth.parameters
    w = middle.linear_truth_nf.zero_dynamics_eigenvalues()
    assert np.abs(w[0]) == pytest.approx(np.sqrt(p["K"].value / p["J1"].value), rel=1e-9)


@pytest.mark.slow  # finite differences of the paper's truth models
def test_truth_dynamics_in_normal_coordinates_by_finite_differences(bottom, middle, cart):
    rng = np.random.default_rng(3)
    for case in (bottom, middle, cart):
        nf = case.truth_nf
        f = case.truth.numeric_dynamics()
        zdot = sp.lambdify(list(nf.coordinates),
                           [case.truth.subs_values(e) for e in nf.internal], "numpy")
        hfun = sp.lambdify([*nf.coordinates, case.truth.input],
                           case.truth.subs_values(nf.h), "numpy")
        # complex-step derivative of the coordinate map along the flow: d/dt T(x) exactly
        # to rounding, independent of the symbolic derivation of h and z'
        T = sp.lambdify(list(case.truth.states),
                        [case.truth.subs_values(e) for e in nf.xi_map + nf.z_map], "numpy")
        for _ in range(3):
            x = rng.uniform(-0.4, 0.4, case.truth.n)
            u = rng.uniform(-1, 1)
            dx = f(x, u)
            h = 1e-30
            dn = np.imag(np.array(T(*(x + 1j * h * dx)), dtype=complex)) / h
            coords = nf.to_normal(x)
            r = nf.r
            np.testing.assert_allclose(dn[:r - 1], coords[1:r], rtol=1e-10, atol=1e-12)
            assert dn[r - 1] == pytest.approx(hfun(*coords, u), rel=1e-9, abs=1e-10)
            np.testing.assert_allclose(dn[r:], zdot(*coords), rtol=1e-9, atol=1e-10)


# ------------------------------------------------------------------ cart pendulum
def _cart_symbols(cart):
    P = {p.name: p.symbol for p in cart.truth.parameters.items_}
    xi1, xi2 = cart.truth_nf.xi_symbols
    z1, z2 = cart.truth_nf.z_symbols
    return P, xi2, z1, z2


def _paper43(cart, *, printed: bool):
    """Eq. (43) written out; ``printed=False`` with the dimensionally correct l_p powers."""
    P, x2, th, z2 = _cart_symbols(cart)
    M, m, l, g, a1, a2, cM, cm = (P[k] for k in ("M", "m", "l_p", "g", "a1", "a2", "c_M", "c_m"))
    u = cart.truth.input
    thd = sp.Rational(3, 4) * (z2 - x2 * sp.cos(th) / l)
    xs = cart.truth.states[0]

    Psi = (stribeck(x2, P["f_c"], P["f_s"], P["v_s"], P["v_eps"])
           + tooth_ripple(xs, P["f_r"], P["pitch"]))
    k3 = sp.Rational(3, 4) * cm * thd * sp.cos(th) / (1 if printed else l)
    xdd = (a1 * u - a2 * x2 - cM * x2 - Psi + m * l * thd**2 * sp.sin(th) + k3
           - sp.Rational(3, 4) * m * g * sp.sin(th) * sp.cos(th)) / (
        M + m * (1 - sp.Rational(3, 4) * sp.cos(th) ** 2))
    z1d = sp.Rational(3, 4) * z2 - 3 * sp.cos(th) / (4 * l) * x2
    lp2 = l * (1 if printed else l)
    z2d = g / l * sp.sin(th) - cm / (m * lp2) * thd - x2 * thd * sp.sin(th) / l
    return xdd.xreplace({xs: cart.truth_nf.xi_symbols[0]}), z1d, z2d


def test_cart_normal_form_is_eq43_with_dimensions_corrected(cart):
    nf = cart.truth_nf
    xdd, z1d, z2d = _paper43(cart, printed=False)
    assert is_identically_zero(nf.h - xdd)
    assert is_identically_zero(nf.internal[0] - z1d)
    assert is_identically_zero(nf.internal[1] - z2d)


def test_cart_eq43_as_printed_differs_only_in_cm_terms(cart):
    nf = cart.truth_nf
    xdd, _, z2d = _paper43(cart, printed=True)
    P, *_ = _cart_symbols(cart)
    assert not is_identically_zero(nf.h - xdd)
    assert not is_identically_zero(nf.internal[1] - z2d)
    # ... and with c_m = 0 the printed equations are right
    assert is_identically_zero((nf.h - xdd).xreplace({P["c_m"]: 0}))
    assert is_identically_zero((nf.internal[1] - z2d).xreplace({P["c_m"]: 0}))


def test_cart_model_is_eq45(cart):
    s = {k: v.value for k, v in STATED["cart"].items()}
    M, m, l, g, a1, a2 = (s[k] for k in ("M", "m", "l_p", "g", "a1", "a2"))
    mod = cart.model
    np.testing.assert_allclose(mod.a, [0.0, -a2 / M], rtol=1e-12)
    assert mod.b == pytest.approx(a1 / M, rel=1e-12)
    np.testing.assert_allclose(mod.h0, [-m * g / M, 0.0], rtol=1e-12)
    np.testing.assert_allclose(mod.F0, [[0, 1], [g / l, 0]], rtol=1e-12)
    np.testing.assert_allclose(mod.G0, [[0, -1 / l], [0, 0]], rtol=1e-12)
    # zeros of x/u at +- sqrt(g/l_p) (non-minimum phase)
    z = np.sort(cart.model.to_linear_system().zeros().real)
    np.testing.assert_allclose(z, [-np.sqrt(g / l), np.sqrt(g / l)], rtol=1e-9)


def test_cart_uncertainties_are_eq46(cart):
    U = cart.uncertainties
    P, x2, th, z2 = _cart_symbols(cart)
    M, m, l, g, a1, a2 = (P[k] for k in ("M", "m", "l_p", "g", "a1", "a2"))
    xdd, _, _ = _paper43(cart, printed=False)
    u = cart.truth.input
    d1 = (M * xdd + m * g * th - a1 * u + a2 * x2) / a1
    thd = sp.Rational(3, 4) * (z2 - x2 * sp.cos(th) / l)
    d2 = [-z2 / 4 + x2 / l * (1 - sp.Rational(3, 4) * sp.cos(th)),
          g / l * (sp.sin(th) - th) - P["c_m"] / (m * l**2) * thd - x2 * thd * sp.sin(th) / l]
    assert is_identically_zero(U.delta1 - d1)
    assert all(is_identically_zero(a - b) for a, b in zip(U.delta2, d2, strict=True))
    # condition (17) ingredients: dh/du = a1/(M + m(1 - 3/4 cos^2)), b = a1/M
    assert is_identically_zero(U.dh_du - a1 / (M + m * (1 - sp.Rational(3, 4) * sp.cos(th) ** 2)))
    assert is_identically_zero(U.b - a1 / M)


def test_cart_zero_dynamics_non_minimum_phase(cart):
    s = {k: v.value for k, v in STATED["cart"].items()}
    w = np.sort(cart.linear_truth_nf.zero_dynamics_eigenvalues().real)
    # c_m = 0 in the linear physics: eigenvalues +- sqrt(3 g / (4 l_p)) (J_p = m l_p^2/3)
    np.testing.assert_allclose(w, [-np.sqrt(0.75 * s["g"] / s["l_p"]),
                                   np.sqrt(0.75 * s["g"] / s["l_p"])], rtol=1e-9)
    assert not cart.truth_nf.is_minimum_phase()


def test_constructed_cart_coordinates_give_the_same_zero_dynamics(cart):
    """Conjugate-momentum construction instead of the paper's z: zero dynamics invariant."""
    nf = normal_form(cart.truth)
    w1 = np.sort_complex(nf.zero_dynamics_eigenvalues())
    w2 = np.sort_complex(cart.truth_nf.zero_dynamics_eigenvalues())
    np.testing.assert_allclose(w1, w2, rtol=1e-9)


def test_cart_relative_degree_strong_on_region(cart):
    rd = cart.truth_nf.rd
    assert rd.r == 2 and not rd.is_global
    lo, hi = rd.check_region(cart.truth, {"theta": (-np.pi, np.pi)})
    s = {k: v.value for k, v in STATED["cart"].items()}
    # a1/(M + m) <= dh/du <= a1/(M + m/4)
    assert s["a1"] / (s["M"] + s["m"]) - 1e-12 <= lo <= hi <= s["a1"] / (s["M"] + s["m"] / 4)


def test_coordinate_maps_are_diffeomorphisms_on_the_region(bottom, middle, cart):
    for case in (bottom, middle, cart):
        box = {k: v for k, v in case.region.items() if k in map(str, case.truth.states)}
        lo, hi = case.truth_nf.check_region(box)
        assert lo * hi > 0


def test_singular_coordinates_on_region_are_rejected(cart):
    import adaug.errors as E

    th = cart.truth.states[1]
    # z2 = thetadot * cos(theta) is singular at theta = +-pi/2
    nf = normal_form(cart.truth, [th, cart.truth_z[1] * sp.cos(th)], z_names=("z1", "z2"))
    with pytest.raises(E.NormalFormError, match="not a diffeomorphism"):
        nf.check_region({"theta": (-2.0, 2.0), "xdot": (-1.0, 1.0), "thetadot": (-1.0, 1.0)})
