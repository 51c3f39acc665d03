"""The sampled augmented controller: CasADi against the NumPy reference, and what it does."""

import dataclasses

import numpy as np
import pytest
import sympy as sp

from adaug.errors import UnknownNameError
from adaug.modeling import SymbolicPlant
from adaug.paper import design_for_case, get_case
from adaug.sim import Simulator, plant_loop
from adaug.sim.augmented import (
    MODES,
    controller_function,
    controller_step_numpy,
    sampled_controller,
)
from adaug.synthesis.sampled import zoh

CASES = ("torsional-bottom", "torsional-middle", "cart-pendulum")


@pytest.fixture(scope="module")
def designs():
    return {n: design_for_case(n) for n in CASES}


def test_zoh_matches_integration_of_a_scalar_system():
    # x' = a x + b v, v held: x(T) = e^{aT} x0 + (e^{aT} - 1)/a b v
    Phi, Gam = zoh([[-2.0]], [[3.0]], 0.1)
    assert Phi[0, 0] == pytest.approx(np.exp(-0.2), rel=1e-14)
    assert Gam[0, 0] == pytest.approx((np.exp(-0.2) - 1) / -2.0 * 3.0, rel=1e-13)


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("mode", MODES)
def test_casadi_step_equals_numpy_reference(designs, name, mode):
    sc = sampled_controller(designs[name])
    f = controller_function(sc, mode)
    rng = np.random.default_rng(CASES.index(name) * 10 + MODES.index(mode))  # fixed per test
    for _ in range(3):
        c = rng.normal(scale=0.2, size=sc.n_state)
        y = rng.normal(scale=0.2, size=designs[name].reference.p)
        w = [rng.normal(scale=0.3), float(rng.integers(0, 2))]
        u1, c1, r1 = f(c, y, w)
        u2, c2, r2 = controller_step_numpy(sc, c, y, w, mode)
        c1 = np.asarray(c1).ravel()
        scale = max(1.0, np.abs(c2).max())
        assert float(u1) == pytest.approx(u2, rel=1e-12, abs=1e-12)
        np.testing.assert_allclose(c1, c2, rtol=1e-12, atol=1e-13 * scale)
        np.testing.assert_allclose(np.asarray(r1).ravel()[:-1], r2[:-1], rtol=1e-12,
                                   atol=1e-12)


def test_fixed_point_mode_equals_numpy_reference(designs):
    d = designs["torsional-bottom"]
    d = dataclasses.replace(d, nn=dataclasses.replace(d.nn, u_in_eta="fixed-point",
                                                      fixed_point_maxiter=40))
    sc = sampled_controller(d)
    f = controller_function(sc, "adaptive")
    rng = np.random.default_rng(5)
    c = rng.normal(scale=0.05, size=sc.n_state)
    u1, c1, r1 = f(c, [0.01], [0.1, 1.0])
    u2, c2, _ = controller_step_numpy(sc, c, [0.01], [0.1, 1.0], "adaptive")
    assert float(u1) == pytest.approx(u2, rel=1e-9)
    assert float(np.asarray(r1).ravel()[-1]) < 1e-10  # converged


def test_tunable_gains_equal_the_design_gains(designs):
    d = designs["cart-pendulum"]
    sc = sampled_controller(d)
    fixed, tun = controller_function(sc), controller_function(sc, tunable=True)
    rng = np.random.default_rng(2)
    c = rng.normal(scale=0.2, size=sc.n_state)
    y = rng.normal(scale=0.1, size=2)
    a = fixed(c, y, [0.1, 1.0])
    b = tun(c, y, [0.1, 1.0, d.nn.gamma_M, d.nn.gamma_N, d.nn.k])
    for x1, x2 in zip(a, b, strict=True):
        np.testing.assert_array_equal(np.asarray(x1), np.asarray(x2))
    # other gains change the weight update and nothing else this sample
    b2 = tun(c, y, [0.1, 1.0, 2 * d.nn.gamma_M, d.nn.gamma_N, d.nn.k])
    assert float(b2[0]) == float(a[0])
    assert not np.allclose(np.asarray(b2[1]), np.asarray(a[1]))


def test_unknown_mode(designs):
    sc = sampled_controller(designs["torsional-bottom"])
    with pytest.raises(UnknownNameError, match="unknown mode 'fast'.*adaptive"):
        controller_function(sc, "fast")


def _rigid_truth(gain_factor: float) -> SymbolicPlant:
    """The bottom-disk model (30) itself, with a constant torque bias and a scaled input gain.

    With ``gain_factor = 1`` the only uncertainty is matched and constant (Delta_1 = const).
    """
    mp = get_case("torsional-bottom").model_plant
    th, w = mp.states
    u = mp.input
    J = mp.parameters["J"].value
    bias = sp.Float(0.003 / (3 * J))
    acc = mp.dynamics[1] + (gain_factor - 1) * mp.dynamics[1].diff(u) * u - bias
    return SymbolicPlant(name=f"rigid-x{gain_factor:g}", states=(th, w),
                         state_units=("rad", "rad/s"), input=u, input_unit="V",
                         dynamics=sp.Matrix([w, acc]), outputs=(("theta3", th),),
                         regulated="theta3", parameters=mp.parameters)


def _track(design, truth, mode):
    sc = sampled_controller(design)
    loop = plant_loop(truth, controller_function(sc, mode), design.T, substeps=4,
                      record=list(sc.record_layout))
    A = np.deg2rad(20.0)
    res = Simulator(loop, chunk=2000).run(
        np.zeros(truth.n), c0=sc.initial_state(), t_final=20.0,
        y_c=lambda t: np.stack([A * ((t % 20.0) < 10.0), np.ones_like(t)], axis=1),
        d=np.zeros(0), bounds={"u": 100.0}, on_divergence="record")
    return res


def test_adaptive_element_cancels_a_matched_constant_uncertainty(designs):
    truth = _rigid_truth(1.0)
    lin = _track(designs["torsional-bottom"], truth, "linear")
    ada = _track(designs["torsional-bottom"], truth, "adaptive")
    assert not lin.diverged and not ada.diverged

    def err(res):
        t, s = res
        e = (s["y"].reshape(len(t), -1)[:, 0] - s["y_l"].reshape(len(t), -1)[:, 0])[t > 5]
        return np.sqrt(np.mean(e**2)), abs(e[-1])

    rms_l, end_l = err(lin)
    rms_a, end_a = err(ada)
    # the bias torque 0.003 N m against the lead's DC stiffness gives a large offset linearly
    assert end_l > np.deg2rad(5)
    assert rms_a < rms_l / 10 and end_a < end_l / 10


def test_linear_integral_removes_the_offset_of_a_constant_bias(designs):
    """A constant input bias leaves the lead loop an offset; the same controller with integral
    action in series (omega_i of integral_baseline) removes it, and its loop on the model is
    the one integral_baseline reports stable."""
    from adaug.synthesis import integral_baseline

    d = designs["torsional-bottom"]
    ib = integral_baseline(d)
    assert ib.omega_i > 0 and np.all(ib.eigenvalues.real < 0)
    truth = _rigid_truth(1.0)
    from adaug.sim import simulate_design

    runs = {m: simulate_design(d, truth, t_final=60.0, y_c=A_SQUARE, mode=m)
            for m in ("linear", "linear-integral")}
    assert not any(r.diverged for r in runs.values())
    end = {m: abs(float(r["y"].reshape(-1)[-1]) - A_SQUARE) for m, r in runs.items()}
    # the linear offset stays; the integral's decays with the loop's slowest pole (the lead's
    # zero at -0.1786 1/s leaves the plant pole -0.18 visible to an input bias): by 60 s
    # exp(-0.18 * 50) ~ 1e-4 of it is left
    assert end["linear"] > np.deg2rad(5)
    assert end["linear-integral"] < 1e-2 * end["linear"]
    assert np.all(runs["linear-integral"]["u_ad"] == 0)  # no adaptive element in this mode


A_SQUARE = np.deg2rad(20.0)


def test_nn_linearised_mode_is_the_linear_adaptive_loop(designs):
    """The nn-linearised mode on the plant model equals adaptive_loop_system, the linear loop
    the edge check analyses, stepped from the same initial plant state (the plant by RK4,
    the loop by the exact zero-order hold: they agree to the RK4 error)."""
    import control

    from adaug.sim import simulate_design
    from adaug.synthesis import adaptive_loop_system

    d = designs["torsional-bottom"]
    model_plant = get_case("torsional-bottom").model_plant
    x0 = np.array([0.05, -0.2])  # theta3 (rad), omega3 (rad/s): the model's own coordinates
    res = simulate_design(d, model_plant, t_final=3.0, x0=x0, mode="nn-linearised")
    sys = adaptive_loop_system(d)
    s0 = np.zeros(sys.nstates)
    s0[:2] = x0  # the model's normal coordinates (theta3, theta3') are the plant's states
    n = len(res.t)
    lin = control.forced_response(sys, T=np.arange(n) * d.T, X0=s0)
    y_lin = np.asarray(lin.outputs)[0]
    assert not res.diverged
    assert np.abs(res["u_nn"]).max() > 1e-4  # the integrator did act
    np.testing.assert_allclose(res["y"].reshape(n), y_lin, atol=1e-8 * np.abs(x0).max())


@pytest.mark.parametrize("mode", ["adaptive", "nn-frozen"])
def test_scaled_inputs_and_leak_to_initial_weights_equal_numpy_reference(designs, mode):
    """The network options u_scale, y_scale (eta divided by the operating range) and
    leak="initial" (sigma-modification towards N_0): CasADi against the NumPy reference."""
    d = designs["cart-pendulum"]
    nn = dataclasses.replace(d.nn, u_scale=3.0, y_scale=(0.05, 0.02), leak="initial",
                             init_scale=0.7, seed=3)
    sc = sampled_controller(dataclasses.replace(d, nn=nn))
    f = controller_function(sc, mode)
    rng = np.random.default_rng(11)
    c = sc.initial_state() + rng.normal(scale=0.1, size=sc.n_state)
    y = rng.normal(scale=0.05, size=2)
    u1, c1, _ = f(c, y, [0.1, 1.0])
    u2, c2, _ = controller_step_numpy(sc, c, y, [0.1, 1.0], mode)
    assert float(u1) == pytest.approx(u2, rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(np.asarray(c1).ravel(), c2, rtol=1e-12, atol=1e-13)


def test_leak_to_initial_weights_keeps_them_without_error(designs):
    """With no error signal (w = 0) the weights stay at N_0 under leak="initial" and decay
    by exactly (1 - T Gamma_N k) per sample towards 0 under the printed law (22)."""
    d = designs["torsional-bottom"]
    for leak in ("initial", "zero"):
        nn = dataclasses.replace(d.nn, leak=leak, init_scale=0.5)
        sc = sampled_controller(dataclasses.replace(d, nn=nn))
        c0 = sc.initial_state()
        _, c1, _ = controller_step_numpy(sc, c0, [0.0], [0.0, 1.0], "adaptive")
        N0, N1 = c0[sc.slices()["N"]], c1[sc.slices()["N"]]
        factor = 1.0 if leak == "initial" else 1 - d.T * nn.gamma_N * nn.k
        np.testing.assert_allclose(N1, factor * N0, rtol=1e-14)


def test_linear_integral_is_refused_when_no_integral_action_keeps_the_loop_stable():
    """G = 1/(s + 1) under C = -5/(s + 10) (a Hurwitz loop, s^2 + 11 s + 5, but L(0) = -0.5):
    with C (s + w)/s the loop's polynomial is s^3 + 11 s^2 + 5 s - 5 w, unstable for every
    w > 0. Only that mode is refused; the others still build."""
    import control

    from adaug.errors import DesignInfeasible
    from adaug.modeling import LinearNormalForm
    from adaug.synthesis import LinearController, NNSettings, augmented_design, integral_baseline

    model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 1.0]))
    ctl = LinearController([[-10.0]], [[1.0]], [-5.0], [0.0])
    d = augmented_design(model, ctl, nn=NNSettings(n_hidden=2), observer_poles=[-20.0],
                         q_scale=1.0)
    with pytest.raises(DesignInfeasible, match="keeps the model's loop Hurwitz"):
        integral_baseline(d)
    sc = sampled_controller(d)
    controller_function(sc, "adaptive")
    with pytest.raises(DesignInfeasible, match="no omega_i > 0 keeps its loop"):
        controller_function(sc, "linear-integral")


@pytest.mark.parametrize("make, args, match", [
    ("staircase", ([], 1.0), "at least one level"),
    ("staircase", ([1.0], 0.0), "dwell must be"),
    ("pulse", (2.0, 1.0, 1.0), "must come after t_on"),
])
def test_bad_signal_profiles_are_refused(make, args, match):
    import adaug.sim
    from adaug.errors import ParameterError

    with pytest.raises(ParameterError, match=match):
        getattr(adaug.sim, make)(*args)
