"""RK4 under zero-order hold, the sampled-data loop, the chunked runner, divergence detection.

Reference solutions come from ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-10, atol 1e-12)
on the NumPy dynamics of the plant (``plant.numeric_dynamics``, SymPy's lambdify, independent
of the CasADi translation), integrated sample by sample with the same held input.

Tolerance for RK4 vs reference: the RK4 global error at step h is ``E(h) = C h^4 + o(h^4)``,
so ``x_h - x_{h/2} = (15/16) E(h)`` and Richardson's estimate of the error of the run with
``substeps`` steps per sample is ``E_est = 16/15 |x_s - x_2s|``. The test allows twice that,
plus 1e-9 for the reference's own error (rtol 1e-10 on O(1) states over a few hundred
samples), and checks that the estimate is a faithful one by the observed order (error ratio
between s and 2s steps close to 2^4 = 16) where the flow is smooth.
"""

import math

import casadi
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from scipy.integrate import solve_ivp

from adaug.errors import DimensionError, ModelError, SimulationDiverged
from adaug.paper.cases import get_case
from adaug.sim import (
    Simulator,
    closed_loop,
    find_compiler,
    input_sequence_controller,
    plant_function,
    plant_loop,
    rk4_step,
)

TB = get_case("torsional-bottom").truth
REF_TOL = 1e-9


@pytest.fixture(autouse=True)
def _tmp_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("ADAUG_CACHE", str(tmp_path))
    monkeypatch.delenv("ADAUG_NO_COMPILE", raising=False)


def _reference_open_loop(plant, x0, u, T):
    f = plant.numeric_dynamics()
    xs, x = [np.asarray(x0, float)], np.asarray(x0, float)
    for k, uk in enumerate(u):
        sol = solve_ivp(lambda t, x, uk=uk: f(x, uk), (k * T, (k + 1) * T), x,
                        method="DOP853", rtol=1e-10, atol=1e-12)
        x = sol.y[:, -1]
        xs.append(x)
    return np.array(xs)  # (N + 1, n): x_0 .. x_N


def _states(result):
    """x_0 .. x_N from a SimResult (records x_0..x_{N-1}, metadata the final state)."""
    return np.vstack([result["x"], result.metadata["x_final"]])


def _open_loop_run(plant, x0, u, T, substeps):
    loop = plant_loop(plant, input_sequence_controller(len(plant.outputs)), T,
                      substeps=substeps)
    return _states(Simulator(loop, compile=False, chunk=128).run(x0, n_samples=len(u), y_c=u))


def _richardson(xs, xs2):
    return 16 / 15 * np.max(np.abs(xs - xs2))


def test_rk4_step_is_fourth_order_on_a_linear_oscillator():
    x, u, d = casadi.SX.sym("x", 2), casadi.SX.sym("u"), casadi.SX.sym("d", 0)
    f = casadi.Function("osc", [x, u, d], [casadi.vertcat(x[1], -x[0] + u)])
    T, u0 = 0.3, 0.5
    exact = np.array([u0 + (1 - u0) * np.cos(T), -(1 - u0) * np.sin(T)])  # from x = (1, 0)
    errs = [np.max(np.abs(np.asarray(rk4_step(f, T, s)([1, 0], u0, [])).ravel() - exact))
            for s in (1, 2, 4)]
    # one RK4 step multiplies the oscillation (amplitude 1 - u0) by the Taylor polynomial of
    # e^{iT} to degree 4: the error is (1 - u0) (T^5/120 + O(T^6))
    assert errs[0] <= (1 - u0) * T**5 / 120 * (1 + T)
    # global error over the sample ~ (T/s)^4: halving the substep divides it by 2^4
    assert 15 < errs[0] / errs[1] < 17 and 15 < errs[1] / errs[2] < 17


def test_open_loop_truth_smooth_regime_matches_solve_ivp():
    """All disks spinning (no velocity reversal): friction is smooth, RK4 is asymptotic."""
    T, N = 5e-3, 200
    u = np.random.default_rng(0).uniform(-0.2, 0.2, N)
    x0 = np.array([0.01, -0.02, 0.03, 5.0, 5.0, 5.0])
    ref = _reference_open_loop(TB, x0, u, T)
    runs = {s: _open_loop_run(TB, x0, u, T, s) for s in (2, 4, 8)}
    assert np.min(np.abs(runs[4][:, 3:])) > 1.0  # no reversal
    err = {s: np.max(np.abs(runs[s] - ref)) for s in runs}
    tol = 2 * _richardson(runs[4], runs[8]) + REF_TOL
    print(f"\nsmooth: error {err[4]:.3g} (s=4), allowed {tol:.3g}, "
          f"order ratio {err[2] / err[4]:.2f}")
    assert err[4] <= tol
    assert 14 < err[2] / err[4] < 18


def test_open_loop_truth_with_friction_reversals_at_1khz_matches_solve_ivp():
    """1 kHz, 4 substeps, random held input: the velocities reverse, friction switches."""
    T, N = 1e-3, 500
    u = np.random.default_rng(3).uniform(-1.0, 1.0, N)
    x0 = np.array([0.01, -0.02, 0.03, 0.1, 0.0, -0.1])
    ref = _reference_open_loop(TB, x0, u, T)
    x4, x8 = _open_loop_run(TB, x0, u, T, 4), _open_loop_run(TB, x0, u, T, 8)
    reversals = np.sum(np.diff(np.sign(x4[:, 3:]), axis=0) != 0)
    assert reversals >= 10
    err, tol = np.max(np.abs(x4 - ref)), 2 * _richardson(x4, x8) + REF_TOL
    print(f"\nreversals ({reversals}): error {err:.3g}, allowed {tol:.3g}")
    assert err <= tol


def _pd_controller(T, kp=0.5, kd=0.05):
    """u_k = -kp (y_k - r_k) - kd (y_k - y_{k-1}) / T; state c = y_{k-1}; records e, ydot."""
    c, y, r = casadi.SX.sym("c"), casadi.SX.sym("y"), casadi.SX.sym("r")
    e = y - r
    ydot = (y - c) / T
    u = -kp * e - kd * ydot
    return casadi.Function("pd", [c, y, r], [u, y, casadi.vertcat(e, ydot)],
                           ["c", "y", "y_c"], ["u", "c_next", "record"])


def _reference_pd(plant, x0, r, T, kp=0.5, kd=0.05):
    f, h = plant.numeric_dynamics(), plant.numeric_outputs()
    x, c, xs, us = np.asarray(x0, float), float(h(x0)[0]), [], []
    for k, rk in enumerate(r):
        y = h(x)[0]
        u = -kp * (y - rk) - kd * (y - c) / T
        c = y
        xs.append(x)
        us.append(u)
        x = solve_ivp(lambda t, x, u=u: f(x, u), (k * T, (k + 1) * T), x, method="DOP853",
                      rtol=1e-10, atol=1e-12).y[:, -1]
    return np.array(xs + [x]), np.array(us)


def test_closed_loop_pd_matches_solve_ivp():
    T, N = 2e-3, 500
    r = np.where(np.arange(N) * T >= 0.1, 0.5, 0.0)
    x0 = np.zeros(6)
    ref_x, ref_u = _reference_pd(TB, x0, r, T)
    runs = {}
    for s in (4, 8):
        loop = plant_loop(TB, _pd_controller(T), T, substeps=s, record=["e", "ydot"])
        runs[s] = Simulator(loop, compile=False, chunk=200).run(x0, c0=[0.0], n_samples=N, y_c=r)
    res = runs[4]
    x4, x8 = _states(res), _states(runs[8])
    err, tol = np.max(np.abs(x4 - ref_x)), 2 * _richardson(x4, x8) + REF_TOL
    print(f"\nPD loop: error {err:.3g}, allowed {tol:.3g}")
    assert err <= tol
    assert_allclose(res["u"], ref_u, atol=10 * tol)  # u = O(1 V/rad) * state error
    assert_allclose(res["e"], res["y"] - r, rtol=0, atol=1e-15)
    assert 0.25 < np.max(res["y"]) < 1.0  # the loop follows the command, and is stable
    assert set(res.signals) == {"x", "u", "y", "y_c", "e", "ydot"}


def _python_loop(loop, x0, c0, yc, d):
    x, c, rec = np.asarray(x0, float), np.asarray(c0, float), []
    for k in range(yc.shape[0]):
        x, c, r = (np.asarray(v, dtype=float).ravel() for v in loop.step(x, c, yc[k], d[k]))
        rec.append(r)
    return np.array(rec), x, c


@pytest.mark.parametrize("chunk,native", [(64, False), (150, False), (1000, False),
                                          (2000, True)])
def test_runs_equal_python_loop_of_step(chunk, native):
    T, N = 1e-3, 300
    loop = plant_loop(TB, _pd_controller(T), T, substeps=4, record=["e", "ydot"])
    rng = np.random.default_rng(7)
    yc, d = rng.uniform(-0.5, 0.5, (N, 1)), rng.uniform(-0.1, 0.1, (N, 1))
    x0 = rng.uniform(-0.1, 0.1, 6)
    rec, x_end, c_end = _python_loop(loop, x0, [0.0], yc, d)
    sim = Simulator(loop, chunk=chunk, compile=native)
    if native and sim.native is None:
        pytest.skip("no C compiler")
    res = sim.run(x0, c0=[0.0], n_samples=N, y_c=yc, d=d)
    flat = np.column_stack([res["x"], res["u"], res["y"], res["y_c"], res["e"], res["ydot"]])
    # bit for bit: the same SX step, evaluated by the VM or compiled (no -ffast-math, no FMA
    # contraction without -march flags, the same libm)
    assert_array_equal(flat, rec)
    assert_array_equal(res.metadata["x_final"], x_end)
    assert_array_equal(res.metadata["c_final"], c_end)
    assert_allclose(res.t, np.arange(N) * T, rtol=1e-15)


@pytest.mark.slow  # the loop compiled and in CasADi's virtual machine
def test_native_run_equals_vm_chunks():
    """The compiled driver loop against the VM's chunks (two chunks, the second partial)."""
    T, N = 1e-3, 2500
    loop = plant_loop(TB, input_sequence_controller(1), T, substeps=4)
    u = 0.5 * np.sin(2 * np.pi * 2.0 * np.arange(N) * T)
    x0 = np.array([0.0, 0.0, 0.0, 0.05, -0.05, 0.0])
    vm = Simulator(loop, compile=False, chunk=2000).run(x0, n_samples=N, y_c=u)
    cc = Simulator(loop, chunk=2000, compile=True)
    assert (cc.native is not None) == (find_compiler() is not None)
    res = cc.run(x0, n_samples=N, y_c=u)
    scale = np.max(np.abs(vm["x"]), axis=0)
    assert_allclose(res["x"], vm["x"], rtol=1e-12, atol=1e-12 * scale.max())
    assert_allclose(res.metadata["x_final"], vm.metadata["x_final"], rtol=1e-12,
                    atol=1e-12 * scale.max())
    chunks = Simulator(loop, chunk=2000, native=False)  # compiled chunks: the same C step
    assert chunks.chunk_function.is_a("External") == (find_compiler() is not None)
    assert_array_equal(chunks.run(x0, n_samples=N, y_c=u)["x"], res["x"])


def test_parameters_as_input_loop_equals_substituted():
    T, N = 1e-3, 200
    ctrl = input_sequence_controller(1)
    u = np.random.default_rng(9).uniform(-1, 1, N)
    x0 = np.array([0.0, 0.0, 0.0, 0.2, 0.0, -0.2])
    a = Simulator(plant_loop(TB, ctrl, T), compile=False, chunk=100).run(x0, n_samples=N, y_c=u)
    loop_p = plant_loop(TB, ctrl, T, parameters_as_input=True)
    values = TB.parameters.values()
    p = [values[s] for s in TB.parameters.symbols]
    b = Simulator(loop_p, compile=False, chunk=100).run(x0, n_samples=N, y_c=u, p=p)
    assert_allclose(b["x"], a["x"], rtol=1e-12, atol=1e-14)
    with pytest.raises(DimensionError, match="pass p="):
        Simulator(loop_p, compile=False).run(x0, n_samples=N)


# ---------------------------------------------------------------------- divergence
def _unstable_loop(T):
    """x' = x (u, d unused), y = x, open loop."""
    x, u, d = casadi.SX.sym("x"), casadi.SX.sym("u"), casadi.SX.sym("d")
    f = casadi.Function("grow", [x, u, d], [x + 0 * u + 0 * d])
    h = casadi.Function("h", [x], [x])
    return closed_loop(f, h, input_sequence_controller(1), T, state_names=["z"],
                       output_names=["z"], name="grow")


@pytest.mark.parametrize("native", [False, True])
@pytest.mark.parametrize("x0,bound", [(1.0, 100.0), (0.01, 5.0)])
def test_divergence_time_of_exponential_growth(x0, bound, native):
    T = 0.01
    crossing = math.log(bound / x0)  # x(t) = x0 e^t reaches the bound
    first_sample = math.ceil(crossing / T) * T  # first sample beyond it
    # the VM's chunks of 128 samples put the crossing inside a chunk
    sim = Simulator(_unstable_loop(T), chunk=128, compile=native)
    with pytest.raises(SimulationDiverged, match=r"x\[z\] = .* left its bounds") as info:
        sim.run([x0], t_final=20.0, bounds={"z": bound})
    assert info.value.signal == "x[z]"
    assert info.value.time == pytest.approx(first_sample, abs=1e-9)
    assert crossing <= info.value.time < crossing + T

    res = sim.run([x0], t_final=20.0, bounds={"x": (-bound, bound)}, on_divergence="record")
    assert res.diverged
    assert res.metadata["divergence_time"] == pytest.approx(first_sample, abs=1e-9)
    assert res.metadata["divergence_signal"] == "x[z]"
    assert res.t[-1] == pytest.approx(first_sample, abs=1e-9)
    assert res["x"][-1] > bound >= res["x"][-2]


@pytest.mark.parametrize("native", [False, True])
def test_non_finite_value_is_located(native):
    T, N, k_nan = 0.01, 500, 337
    u = np.zeros(N)
    u[k_nan] = np.nan
    sim = Simulator(_unstable_loop(T), chunk=100, compile=native)
    with pytest.raises(SimulationDiverged, match="not finite") as info:
        sim.run([1e-3], n_samples=N, y_c=u)
    assert info.value.signal == "u"
    assert info.value.time == pytest.approx(k_nan * T, abs=1e-12)


def test_no_divergence_without_violation():
    res = Simulator(_unstable_loop(0.01), compile=False).run([1.0], n_samples=50,
                                                             bounds={"z": 100.0})
    assert not res.diverged and len(res) == 50


def test_native_loop_checks_its_arrays():
    sim = Simulator(_unstable_loop(0.01))
    if sim.native is None:
        pytest.skip("no C compiler")
    nl = sim.native
    with pytest.raises(DimensionError, match=r"x0 must have shape \(1,\), found \(2,\)"):
        nl.run([1.0, 2.0], [], np.zeros((5, 1)), np.zeros((5, 1)))
    with pytest.raises(DimensionError, match=r"D must have shape \(5, 1\), found \(4, 1\)"):
        nl.run([1.0], [], np.zeros((5, 1)), np.zeros((4, 1)))
    with pytest.raises(DimensionError, match=r"p must have shape \(0,\)"):
        nl.run([1.0], [], np.zeros((5, 1)), np.zeros((5, 1)), p=[1.0])
    out = nl.run([1.0], [], np.zeros((5, 1)), np.zeros((5, 1)))
    assert out.violation is None and out.records.shape == (5, sim.loop.step.numel_out(2))
    assert not out.records.flags.writeable
    assert out.x_final[0] == pytest.approx(math.exp(0.05), rel=1e-9)  # x' = x over 5 samples


def test_native_loop_with_parameters_needs_them():
    ctrl = input_sequence_controller(1)
    loop = plant_loop(TB, ctrl, 1e-3, parameters_as_input=True)
    sim = Simulator(loop)
    if sim.native is None:
        pytest.skip("no C compiler")
    with pytest.raises(DimensionError, match=r"takes \d+ plant parameters p"):
        sim.native.run(np.zeros(6), [], np.zeros((3, 1)), np.zeros((3, 1)))


def test_bad_options_are_rejected():
    loop = _unstable_loop(0.01)
    sim = Simulator(loop, chunk=10, compile=False)
    with pytest.raises(ModelError, match="unknown signal 'w'"):
        sim.run([1.0], n_samples=5, bounds={"w": 1.0})
    with pytest.raises(ValueError, match="on_divergence"):
        sim.run([1.0], n_samples=5, on_divergence="ignore")
    with pytest.raises(DimensionError, match="x0 must have 1 entries"):
        sim.run([1.0, 2.0], n_samples=5)
    with pytest.raises(DimensionError, match="y_c: expected"):
        sim.run([1.0], n_samples=5, y_c=np.zeros(7))
    with pytest.raises(ValueError, match="exactly one of"):
        sim.run([1.0])
    x6 = casadi.SX.sym("x", 6)
    h2 = casadi.Function("h", [x6], [x6[:2]])
    with pytest.raises(DimensionError, match="ctrl input y_meas"):
        closed_loop(plant_function(TB), h2, input_sequence_controller(1), 1e-3)


def _saddle():
    """``x'' = x + F`` (unit mass): unforced from (1, 0), ``x = cosh t``, ``v = sinh t``."""
    import sympy as sp

    from adaug.modeling import ParameterSet, from_mechanical

    q, v, a, F = sp.symbols("q v a F")
    return from_mechanical("saddle", q=(q,), qd=(v,), qdd=(a,), equations=[a - q - F],
                           input=F, input_unit="N", q_units=("m",), outputs=[("q", q)],
                           regulated="q", parameters=ParameterSet.of([]))


def test_an_unstable_run_is_diverged_by_default_at_the_time_the_bound_is_crossed():
    from adaug.sim import DIVERGENCE_FACTOR

    loop = plant_loop(_saddle(), input_sequence_controller(n_y=1), T=0.01)
    res = Simulator(loop, compile=False).run([1.0, 0.0], t_final=20.0, on_divergence="record")
    # the default bound is 1e6 x max(1, |x0|, |y_c|) = 1e6; q = cosh t crosses it first, at
    # acosh(1e6) = 14.5087 s, and the run stops at the first sample past it
    t_cross = math.acosh(DIVERGENCE_FACTOR)
    assert res.diverged
    assert res.metadata["divergence_signal"] == "x[q]"
    assert t_cross <= res.metadata["divergence_time"] < t_cross + 0.01 + 1e-9
    assert "default divergence bounds" in res.metadata["divergence_message"]
    # bounds={} stops only at non-finite values: cosh(20) = 2.4e8 is finite
    free = Simulator(loop, compile=False).run([1.0, 0.0], t_final=20.0, bounds={})
    assert not free.diverged and math.isclose(free["x"][-1, 0], math.cosh(20.0), rel_tol=1e-6)


def test_the_default_bound_scales_with_the_initial_state_and_the_command():
    from adaug.sim import default_bounds

    loop = plant_loop(_saddle(), input_sequence_controller(n_y=1), T=0.01)
    assert default_bounds(loop, [0.0, 0.0], np.zeros((5, 1))) == {"x": 1e6, "y": 1e6, "u": 1e6}
    b = default_bounds(loop, [3.0, -40.0], np.full((5, 1), 7.0))
    assert b == {"x": 4e7, "y": 4e7, "u": 4e7}
