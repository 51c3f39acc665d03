"""Synthesis, linear part: controller (7), reference model (8)-(15), P (16), observers, u_dc."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg as sla
from numpy.testing import assert_allclose

from adaug.errors import (
    DimensionError,
    ModelError,
    NotHurwitzError,
    ParameterError,
    UnknownNameError,
    UnobservableError,
)
from adaug.modeling.linear_normal_form import LinearNormalForm
from adaug.paper import designs as design_cases
from adaug.paper.cases import get_case
from adaug.paper.parameters import STATED, STATED_MATRICES
from adaug.synthesis import (
    LinearController,
    LQGWeights,
    PoleRegion,
    ReferenceModel,
    UnassignableSpectrumError,
    error_dynamics_matrix,
    full_order_observer,
    lmi_observer_gain,
    lqg_compensator,
    reduced_observer,
    solve_lyapunov,
)
from adaug.synthesis.poles import spectrum_distance

PENDULUM_C = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])


def lead():
    s = STATED["lead32"]
    return LinearController.lead(s["K1"].value, s["a1"].value, s["b1"].value)


def same_spectrum(a, b, rtol=1e-8):
    a, b = np.asarray(a, dtype=complex), np.asarray(b, dtype=complex)
    assert a.size == b.size
    assert spectrum_distance(a, b) <= rtol * max(1.0, np.abs(b).max())


def freq_response(sys, w):
    return np.array([np.asarray(sys(1j * wk)).reshape(-1) for wk in w])


# ------------------------------------------------------------------------------ controller
def _lead_loop_roots(K, c):
    s = STATED["lead32"]
    K1, a1, b1 = s["K1"].value, s["a1"].value, s["b1"].value
    # 1 + K K1 (s + b1)/(s (s + c) (s + a1)) = 0
    poly = np.polymul(np.polymul([1.0, 0.0], [1.0, c]), [1.0, a1])
    return np.roots(np.polyadd(poly, K * K1 * np.array([1.0, b1])))


@pytest.mark.parametrize("source", ["derived model", "eq. (30) as printed"])
def test_lead_dominant_mode_from_independent_characteristic_polynomial(source):
    model = get_case("torsional-bottom").model
    if source == "derived model":
        K, c = model.b, -model.a[1]  # model (30): K/(s(s + c)) in normal form
    else:
        K, c = STATED["tf30"]["K"].value, STATED["tf30"]["c"].value
    roots = _lead_loop_roots(K, c)
    pair = roots[np.abs(roots.imag) > 1e-9]
    wn = np.abs(pair[0])
    zeta = -pair[0].real / wn
    assert abs(wn - 3.0) < 0.05  # paper: omega_n = 3 rad/s
    assert abs(zeta - 0.8) < 0.01  # paper: zeta = 0.8
    if source == "derived model":
        ref = ReferenceModel(model, lead(), model.C)
        same_spectrum(ref.eigenvalues, roots, rtol=1e-9)


def test_lead_transfer_function_is_eq_32():
    s = STATED["lead32"]
    K1, a1, b1 = s["K1"].value, s["a1"].value, s["b1"].value
    w = np.logspace(-2, 3, 40)
    got = freq_response(lead().to_control(), w)[:, 0]
    want = K1 * (1j * w + b1) / (1j * w + a1)
    assert_allclose(got, want, rtol=1e-12)


def test_user_transfer_function_round_trips():
    tf = control.tf([2.0, 3.0, 1.0], [1.0, 7.0, 12.0])  # proper, with feedthrough
    ctl = LinearController.from_control(tf)
    back = ctl.transfer_function()
    w = np.logspace(-2, 3, 50)
    assert_allclose(freq_response(back, w), freq_response(tf, w), rtol=1e-9)
    # the y -> u convention is the negative of the e -> u one
    neg = LinearController.from_control(-tf, sign="positive-feedback")
    assert_allclose(freq_response(neg.to_control(), w), freq_response(tf, w), rtol=1e-9)
    assert_allclose(freq_response(ctl.to_control("positive-feedback"), w),
                    -freq_response(tf, w), rtol=1e-9)


def test_mimo_controller_round_trips_through_statespace():
    ctl = design_cases.pendulum_controller()
    again = LinearController.from_control(ctl.to_control())
    for name in ("A_c", "b_c", "c_c", "d_c"):
        assert_allclose(getattr(again, name), getattr(ctl, name), rtol=0, atol=0)


def test_from_control_rejects_bad_objects():
    with pytest.raises(DimensionError, match="improper"):
        LinearController.from_control(control.tf([1.0, 0.0, 1.0], [1.0, 1.0]))
    with pytest.raises(DimensionError, match="one output"):
        LinearController.from_control(control.ss(-np.eye(2), np.eye(2), np.eye(2), 0))
    with pytest.raises(DimensionError, match="continuous-time"):
        LinearController.from_control(control.tf([1.0], [1.0, 0.5], 0.01))
    with pytest.raises(UnknownNameError, match="sign convention"):
        LinearController.from_control(control.tf([1.0], [1.0, 1.0]), sign="negative")


def test_controller_dimension_errors():
    with pytest.raises(DimensionError, match=r"b_c; expected \(2, 1\) but found \(3, 1\)"):
        LinearController(-np.eye(2), np.ones((3, 1)), [1.0, 1.0], [0.0])
    with pytest.raises(DimensionError, match="c_c; expected length 2"):
        LinearController(-np.eye(2), np.ones((2, 1)), [1.0], [0.0])


def test_lqg_controller_spectrum_is_union_of_independent_riccati_designs():
    model = get_case("cart-pendulum").model
    Q, R = np.diag([10.0, 0.1, 10.0, 0.1]), np.array([[1.0]])
    W, V = np.eye(4), 0.01 * np.eye(2)
    ctl = LinearController.lqg(model, PENDULUM_C, Q, R, W, V)
    A, B = model.A, model.B
    X = sla.solve_continuous_are(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ X)
    Y = sla.solve_continuous_are(A.T, PENDULUM_C.T, W, V)
    L = Y @ PENDULUM_C.T @ np.linalg.inv(V)
    want = np.concatenate([np.linalg.eigvals(A - B @ K), np.linalg.eigvals(A - L @ PENDULUM_C)])
    ref = ReferenceModel(model, ctl, PENDULUM_C)
    same_spectrum(ref.eigenvalues, want, rtol=1e-7)
    assert abs(ref.dc_gain() - 1.0) < 1e-9  # integrator in y: servo tracking without offset


def test_pendulum_controller_places_the_papers_abar_spectrum():
    model = get_case("cart-pendulum").model
    ref = ReferenceModel(model, design_cases.pendulum_controller(), PENDULUM_C)
    paper = [-0.3, -4.9 + 1.3j, -4.9 - 1.3j, -8.2 + 5.9j, -8.2 - 5.9j, -10.3 + 2.4j,
             -10.3 - 2.4j, -31.6]  # text before eq. (47)
    same_spectrum(ref.eigenvalues, paper, rtol=1e-8)


@pytest.mark.parametrize("variant", [None, "high-bandwidth"])
def test_pendulum_regulator_is_lqr_optimal(variant):
    """Kalman's inverse-optimality condition: |1 + K (jw I - A)^-1 B| >= 1 at every w."""
    model = get_case("cart-pendulum").model
    ctl = design_cases.pendulum_controller(variant)
    # c_c = -K of the observer-based form; the regulator is A - B K
    K = -ctl.c_c.reshape(1, -1)
    for w in np.logspace(-3, 4, 600):
        loop = (K @ np.linalg.solve(1j * w * np.eye(4) - model.A, model.B))[0, 0]
        assert abs(1 + loop) >= 1 - 1e-9


def test_pole_placement_error_paths():
    model = get_case("cart-pendulum").model
    obs = [-8.0, -9.0, -10.0, -11.0]
    with pytest.raises(UnassignableSpectrumError, match=r"requested 2 times but rank\(B\) = 1"):
        LinearController.pole_placement(model, PENDULUM_C, [-1.0, -1.0, -2.0, -3.0], obs)
    with pytest.raises(UnassignableSpectrumError, match="not closed under complex conj"):
        LinearController.pole_placement(model, PENDULUM_C, [-1.0, -2 + 1j, -3.0, -4.0], obs)
    with pytest.raises(UnassignableSpectrumError, match="3 regulator poles requested"):
        LinearController.pole_placement(model, PENDULUM_C, [-1.0, -2.0, -3.0], obs)
    # an uncontrollable pair: internal state decoupled from xi
    dec = LinearNormalForm([0.0, -1.0], 1.0, [[-2.0]], [[0.0, 0.0]], [0.0])
    with pytest.raises(UnassignableSpectrumError, match=r"not controllable: the modes -2"):
        LinearController.pole_placement(dec, dec.C, [-1.0, -2.5, -3.0], [-4.0, -5.0, -6.0])


# ------------------------------------------------------------------------- reference model
def test_abar_equals_eq_9_block_by_block_siso():
    model = get_case("cart-pendulum").model.canonical()  # G0 = g0 c_m^T
    assert_allclose(model.G0[:, 1:], 0.0, atol=1e-12)
    ctl = LinearController.pole_placement(model, model.C, [-1.0, -2.0, -3.0, -4.0],
                                          [-6.0, -7.0, -8.0, -9.0])
    ctl = LinearController(ctl.A_c, ctl.b_c, ctl.c_c, [0.37])  # exercise the d_c terms
    ref = ReferenceModel(model, ctl, model.C, allow_unstable=True)
    Am, bm, cm, Bz, F0 = model.A_m, model.b_m, model.c_m, model.B_z, model.F0
    g0 = model.G0[:, 0]
    Ac, bc, cc, dc = ctl.A_c, ctl.b_c[:, 0], ctl.c_c, ctl.d_c[0]
    r, q, nc = model.r, model.m - model.r, ctl.n_c
    eq9 = np.block([
        [Am - dc * np.outer(bm, cm), Bz, np.outer(bm, cc)],
        [np.outer(g0, cm), F0, np.zeros((q, nc))],
        [-np.outer(bc, cm), np.zeros((nc, q)), Ac]])
    assert_allclose(ref.Abar, eq9, rtol=0, atol=1e-12)
    assert_allclose(ref.bbar_r, np.concatenate([bm * dc, np.zeros(q), bc]), atol=1e-15)
    assert_allclose(ref.cbar_y, np.concatenate([cm, np.zeros(q + nc)]), atol=0)
    assert_allclose(ref.bbar, np.concatenate([bm, np.zeros(q + nc)]), atol=0)  # eq. (12)
    B14 = np.vstack([np.zeros((r, q)), np.eye(q), np.zeros((nc, q))])  # eq. (14)
    assert_allclose(ref.B_unmatched, B14, atol=0)
    C15 = np.block([[cm, np.zeros(q), np.zeros(nc)],
                    [np.zeros((nc, r)), np.zeros((nc, q)), np.eye(nc)]])  # eq. (15)
    assert_allclose(ref.Cbar, C15, atol=0)


def test_middle_as_printed_controller_is_observer_based_with_flipped_output_sign():
    """Lead's analysis: A_c(40) = A_m39 - b_m39 c_c^T + b_c c_m39^T (to the printed digits)."""
    t = design_cases.numbers("torsional-middle")
    Am, bm = STATED_MATRICES["A_m39"][0], STATED_MATRICES["b_m39"][0]
    Ac, bc, cc = t["A_c_printed"].value, t["b_c"].value, t["c_c"].value
    pred = Am - np.outer(bm, cc) + np.outer(bc, [1.0, 0, 0, 0])
    diff = np.abs(pred - Ac)
    assert abs(diff[1, 2] - 1.2) < 1e-9  # the one misprint: 128.7 for 127.5
    diff[1, 2] = 0.0
    assert diff.max() < 0.35
    # the default design's A_c is the printed one with that entry corrected, nothing else
    fixed = t["A_c"].value
    assert fixed[1, 2] == Am[1, 2] == 127.5
    changed = np.argwhere(fixed != Ac)
    assert changed.tolist() == [[1, 2]]
    # with u = +c_c^T x_c (eq. (7)) the plus-sign combination would be A_m + b_m c_c^T
    assert np.abs(Am + np.outer(bm, cc) + np.outer(bc, [1.0, 0, 0, 0]) - Ac).max() > 100


def _step_overshoot(ref: ReferenceModel) -> float:
    """Overshoot of the unit step response y_l of the reference model (8), by scipy.signal."""
    import scipy.signal

    t = np.linspace(0.0, 80.0, 80001)
    _, y = scipy.signal.step((ref.Abar, ref.bbar_r.reshape(-1, 1), ref.cbar_y.reshape(1, -1),
                              np.zeros((1, 1))), T=t)
    return float(y.max() - 1.0)


@pytest.mark.slow  # designs a paper case twice
def test_middle_misprint_decides_the_reference_models_ringing():
    """With the printed 128.7 the reference model (39)+(40) has a pole pair -0.22 +- 0.99i and
    overshoots 59 %; with 127.5 the pair is -0.86 +- 0.89i (and -0.11) and it does not."""
    model = get_case("torsional-middle").model
    printed = ReferenceModel(model, design_cases.middle_controller("printed-A_c"), model.C)
    fixed = ReferenceModel(model, design_cases.middle_controller(), model.C)

    def near(w, z):
        return float(np.min(np.abs(np.asarray(w) - z)))

    assert near(printed.eigenvalues, -0.22 + 0.99j) < 0.01
    assert near(fixed.eigenvalues, -0.86 + 0.89j) < 0.01
    assert near(fixed.eigenvalues, -0.11) < 0.01
    assert _step_overshoot(printed) == pytest.approx(0.59, abs=0.01)
    assert _step_overshoot(fixed) < 1e-3
    assert abs(fixed.dc_gain() - 1.0) < 1e-9 and abs(printed.dc_gain() - 1.0) < 1e-9


def test_middle_coordinate_map_reproduces_printed_model_39():
    """xi = T39 s_l: the model in (39) coordinates is the printed A_m39, b_m39 (to 0.5 %)."""
    model = get_case("torsional-middle").model
    T = design_cases.middle_coordinates_39()
    A39 = np.linalg.solve(T, model.A @ T)
    b39 = np.linalg.solve(T, model.B[:, 0])
    Am, bm = STATED_MATRICES["A_m39"][0], STATED_MATRICES["b_m39"][0]
    assert np.abs(A39 - Am).max() <= 5e-3 * np.abs(Am).max()
    assert np.abs(b39 - bm).max() <= 5e-3 * np.abs(bm).max()
    assert_allclose(T[0], [1.0, 0, 0, 0], atol=0)  # xi_1 = theta2 = y


def test_middle_as_printed_abar_is_refused_and_corrected_is_hurwitz():
    model = get_case("torsional-middle").model
    with pytest.raises(NotHurwitzError, match=r"not Hurwitz.*0\.89.*allow_unstable=True"):
        ReferenceModel(model, design_cases.middle_controller("as-printed"), model.C)
    bad = ReferenceModel(model, design_cases.middle_controller("as-printed"), model.C,
                         allow_unstable=True)
    assert not bad.hurwitz
    good = ReferenceModel(model, design_cases.middle_controller(), model.C)
    assert np.all(good.eigenvalues.real < 0)
    assert abs(good.dc_gain() - 1.0) < 1e-9


def test_controller_state_transformation_keeps_abar_spectrum():
    model = get_case("torsional-middle").model
    ctl = design_cases.middle_controller()
    T = np.array([[2.0, 1, 0, 0], [0, 1, 0, 0], [0, 0, 3, 1], [1, 0, 0, 1]])
    a = ReferenceModel(model, ctl, model.C).eigenvalues
    b = ReferenceModel(model, ctl.transformed(T), model.C).eigenvalues
    same_spectrum(a, b, rtol=1e-8)


def test_reference_model_dimension_and_row_errors():
    model = get_case("cart-pendulum").model
    ctl = design_cases.pendulum_controller()
    with pytest.raises(DimensionError, match=r"reads 2 measured output\(s\) but C_meas has 1"):
        ReferenceModel(model, ctl, model.C)
    with pytest.raises(ModelError, match="first row of C_meas must be the regulated output"):
        ReferenceModel(model, ctl, PENDULUM_C[::-1])
    with pytest.raises(DimensionError, match=r"expected \(any, 4\) but found \(2, 3\)"):
        ReferenceModel(model, ctl, PENDULUM_C[:, :3])


# ------------------------------------------------------------------------------ lyapunov
@pytest.mark.parametrize("name", ["torsional-bottom", "torsional-middle", "cart-pendulum"])
def test_lyapunov_scipy_and_cvxpy_agree(name):
    model = get_case(name).model
    C = PENDULUM_C if name == "cart-pendulum" else model.C
    ctl = {"torsional-bottom": lead, "torsional-middle": design_cases.middle_controller,
           "cart-pendulum": design_cases.pendulum_controller}[name]()
    Abar = ReferenceModel(model, ctl, C).Abar
    Q = np.diag(np.linspace(1.0, 2.0, Abar.shape[0]))
    sol = solve_lyapunov(Abar, Q)
    P = sol.P
    assert_allclose(P, P.T, rtol=0, atol=0)
    assert np.linalg.eigvalsh(P).min() > 0
    R = Abar.T @ P + P @ Abar + Q
    assert np.linalg.norm(R) / (2 * np.linalg.norm(Abar) * np.linalg.norm(P)) < 1e-12
    assert sol.residual < 1e-12
    assert sol.cvxpy_status == "optimal"
    assert_allclose(sol.P_cvxpy, P, rtol=1e-6, atol=1e-6 * np.abs(P).max())
    assert sol.relative_difference < 1e-6
    assert sol.eigenvalue_difference < 1e-6


def test_lyapunov_errors_and_reported_solver_failure(monkeypatch):
    with pytest.raises(NotHurwitzError, match=r"Abar is not Hurwitz.*fix the linear controller"):
        solve_lyapunov(np.array([[0.5, 1.0], [0.0, -1.0]]))
    with pytest.raises(DimensionError, match="Q must be positive definite"):
        solve_lyapunov(-np.eye(2), np.diag([1.0, -1.0]))
    with pytest.raises(DimensionError, match="Q must be symmetric"):
        solve_lyapunov(-np.eye(2), np.array([[1.0, 0.5], [0.0, 1.0]]))
    import cvxpy as cp

    def broken(self, *args, **kwargs):
        raise cp.error.SolverError("simulated failure")

    monkeypatch.setattr(cp.Problem, "solve", broken)
    sol = solve_lyapunov(-np.eye(2) + np.eye(2, k=1))
    assert sol.P_cvxpy is None and "simulated failure" in sol.cvxpy_status
    assert sol.residual < 1e-14  # scipy's P stands


# ------------------------------------------------------------------------------ observers
T_S = 1e-3


def _zoh_independent(A, B, T):
    """x(T) = e^{AT} x0 + int_0^T e^{As} ds B v, by the series of the augmented exponential."""
    A, B = np.asarray(A, float), np.asarray(B, float).reshape(A.shape[0], -1)
    n, k = A.shape[0], B.shape[1]
    M = np.zeros((n + k, n + k))
    M[:n, :n], M[:n, n:] = A * T, B * T
    E, term = np.eye(n + k), np.eye(n + k)
    for j in range(1, 60):  # Taylor series, ||M|| < 1 for these cases
        term = term @ M / j
        E = E + term
    return E[:n, :n], E[:n, n:]


@pytest.mark.parametrize("name,C,poles", [
    ("torsional-bottom", None, [-46.2 + 46.2j, -46.2 - 46.2j]),
    ("torsional-middle", None, [-182.3 + 440.5j, -182.3 - 440.5j, -440.1 + 182.5j,
                                -440.1 - 182.5j]),
    ("cart-pendulum", PENDULUM_C, [-1.0, -99.9, -26.5 + 24.0j, -26.5 - 24.0j]),
])
def test_reduced_observer_has_the_papers_poles_mapped_to_the_z_plane(name, C, poles):
    model = get_case(name).model
    Cm = model.C if C is None else C
    ctl = {"torsional-bottom": lead, "torsional-middle": design_cases.middle_controller,
           "cart-pendulum": design_cases.pendulum_controller}[name]()
    obs = reduced_observer(ReferenceModel(model, ctl, Cm), T=T_S, poles=poles)
    Ad, _ = _zoh_independent(model.A, model.B, T_S)
    assert obs.K.shape == (model.m, Cm.shape[0])
    same_spectrum(np.linalg.eigvals(Ad - obs.K @ Cm), np.exp(np.asarray(poles) * T_S),
                  rtol=1e-8)
    # log(z)/T amplifies the z-plane placement error (about 1e-9) by 1/(|z| T)
    same_spectrum(obs.equivalent_eigenvalues, poles, rtol=1e-6)


def test_reduced_observer_error_obeys_phi_minus_kc():
    model = get_case("cart-pendulum").model
    ref = ReferenceModel(model, design_cases.pendulum_controller(), PENDULUM_C)
    obs = reduced_observer(ref, T=T_S, poles=[-1.0, -99.9, -26.5 + 24.0j, -26.5 - 24.0j])
    Ad, Bd = _zoh_independent(model.A, model.B, T_S)
    rng = np.random.default_rng(3)
    e, ehat, du = rng.normal(size=4), rng.normal(size=4), 0.7
    e_next = Ad @ e + Bd[:, 0] * du  # the sampled model-part error, Delta = 0
    ehat_next = obs.update(ehat, PENDULUM_C @ e, du)
    assert_allclose(ehat_next - e_next, (Ad - obs.K @ PENDULUM_C) @ (ehat - e), atol=1e-12)


def test_full_order_observer_poles():
    model = get_case("torsional-bottom").model
    ref = ReferenceModel(model, lead(), model.C)
    poles = [-20.0, -30 + 5j, -30 - 5j]
    obs = full_order_observer(ref, T=T_S, poles=poles)
    # the sampled loop of the model and the lead, assembled here from their own ZOHs
    ctl = lead()
    Ad, Bd = _zoh_independent(model.A, model.B, T_S)
    Pc, Gc = _zoh_independent(ctl.A_c, ctl.b_c, T_S)
    C = model.C
    Abar_d = np.block([[Ad - Bd @ ctl.d_c.reshape(1, -1) @ C, Bd @ ctl.c_c.reshape(1, -1)],
                       [-Gc @ C, Pc]])
    same_spectrum(np.linalg.eigvals(Abar_d - obs.K @ ref.Cbar), np.exp(np.asarray(poles) * T_S),
                  rtol=1e-8)


def test_lmi_observer_places_spectrum_in_region():
    model = get_case("cart-pendulum").model
    ref = ReferenceModel(model, design_cases.pendulum_controller(), PENDULUM_C)
    region = PoleRegion(alpha=5.0, cone_angle=np.pi / 4, radius=200.0)
    obs = reduced_observer(ref, T=T_S, region=region)
    Ad, _ = _zoh_independent(model.A, model.B, T_S)
    z = np.linalg.eigvals(Ad - obs.K @ PENDULUM_C)
    w = np.log(z.astype(complex)) / T_S  # continuous equivalents
    assert np.all(w.real < -5.0)
    assert np.all(-w.real / np.abs(w) >= np.cos(np.pi / 4) - 1e-9)  # damping >= 0.707
    assert np.all(np.abs(w) < 200.0)
    q, rho = region.z_disk(T_S)
    assert np.all(np.abs(z - q) < rho)


def test_z_disk_of_a_decay_region_is_the_image_disk():
    """exp(T {Re < -alpha}) is the disk |z| < exp(-alpha T): its largest inscribed disk centred
    on the real axis is, to the boundary sampling, centred near 0 with that radius."""
    q, rho = PoleRegion(alpha=10.0).z_disk(T_S)
    assert rho + abs(q) <= np.exp(-10.0 * T_S) + 1e-12
    assert rho > 0.49 * np.exp(-10.0 * T_S)


def test_observer_error_paths():
    dec = LinearNormalForm([0.0, -1.0], 1.0, [[-2.0]], [[0.0, 0.0]], [0.0])
    ctl = LinearController.lead(1.0, 5.0, 0.5)
    ref = ReferenceModel(dec, ctl, dec.C)
    with pytest.raises(UnobservableError, match=r"not observable: the modes"):
        reduced_observer(ref, T=T_S, poles=[-10.0, -11.0, -12.0])
    with pytest.raises(UnobservableError, match=r"not observable: the modes -2"):
        lmi_observer_gain(_zoh_independent(dec.A, dec.B, T_S)[0], dec.C, PoleRegion(alpha=1.0),
                          T_S)
    model = get_case("torsional-bottom").model
    ref = ReferenceModel(model, lead(), model.C)
    with pytest.raises(UnassignableSpectrumError, match="3 reduced-order observer poles"):
        reduced_observer(ref, T=T_S, poles=[-1.0, -2.0, -3.0])
    with pytest.raises(DimensionError, match="one of poles=.*not both"):
        reduced_observer(ref, T=T_S, poles=[-10.0, -11.0, -12.0], region=PoleRegion(alpha=1.0))
    with pytest.raises(ParameterError, match=r"too fast for the sample time T = 0.001 s: "
                                             r"T \|lambda\| = 2 > 1"):
        reduced_observer(ref, T=T_S, poles=[-2000.0, -1500.0])
    Ad, _ = _zoh_independent(model.A, model.B, T_S)
    with pytest.raises(UnassignableSpectrumError, match=r"has no disk of the z-plane inside its "
                                                        r"image at T = 0.001 s; widen"):
        lmi_observer_gain(Ad, model.C, PoleRegion(alpha=10.0, radius=10.001), T_S)
    with pytest.raises(DimensionError, match="radius must be finite and larger than alpha"):
        PoleRegion(alpha=10.0, radius=5.0)


# ----------------------------------------------------------------------------------- u_dc
def test_udc_lqg_closed_error_dynamics():
    model = get_case("torsional-bottom").model
    ref = ReferenceModel(model, lead(), model.C)
    wts = LQGWeights(q_y=100.0, q_E=1e-3, r=1.0, w_b=1.0, w_E=1e-3, v=1e-2)
    comp = lqg_compensator(ref, wts)
    Ab, b, Cb = ref.Abar, ref.bbar.reshape(-1, 1), ref.Cbar
    L26 = np.block([[Ab + b @ comp.d_dc.reshape(1, -1) @ Cb, b @ comp.c_dc.reshape(1, -1)],
                    [comp.B_dc @ Cb, comp.A_dc]])
    assert_allclose(comp.L, L26, atol=0)
    assert_allclose(error_dynamics_matrix(ref, comp.A_dc, comp.B_dc, comp.c_dc, comp.d_dc),
                    L26, atol=0)
    assert np.all(np.linalg.eigvals(L26).real < 0)
    # separation: eig(L) = eig(Abar - bbar K) U eig(Abar - L_k Cbar), with K = -c_dc
    K = -comp.c_dc.reshape(1, -1)
    want = np.concatenate([np.linalg.eigvals(Ab - b @ K),
                           np.linalg.eigvals(Ab - comp.B_dc @ Cb)])
    same_spectrum(np.linalg.eigvals(L26), want, rtol=1e-7)
    with pytest.raises(DimensionError, match="must be > 0"):
        LQGWeights(q_y=1.0, q_E=1e-3, r=0.0, w_b=1.0, w_E=1e-3, v=1e-2)
