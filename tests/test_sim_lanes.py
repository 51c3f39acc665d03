"""SIMD lanes (adaug.sim.lanes): W runs at once give each run's scalar record.

Expected values come from the scalar native loop (CasADi's own C of the same step), which
tests/test_sim_loop.py checks against CasADi's virtual machine bit for bit. The exact
operations (+ - * /, comparisons, masks, floor, fmin, ...) must agree bit for bit; libmvec's
functions within 4 units in the last place (glibc's stated bound for libmvec).
"""

import warnings

import casadi as ca
import numpy as np
import pytest

from adaug.errors import DimensionError, ModelError, ParameterError, SimulationDiverged
from adaug.sim.lanes import (
    SUPPORTED_OPS,
    LanesUnavailable,
    best_width,
    lane_loop,
    lane_width,
    step_source,
)
from adaug.sim.native import native_loop

WIDTH = best_width()
needs_lanes = pytest.mark.skipif(WIDTH == 1, reason="no AVX2/AVX-512 with libmvec here")


def _step_of(exprs_exact, exprs_libm):
    """A loop-shaped step ``(x[2], c[1], y_c[2], d[1], p[1]) -> (x, c, record)`` whose record
    holds the given expressions of a = y_c[0], b = y_c[1] (the state is carried unchanged).
    A non-finite value (which would stop the run) is recorded as -12345 (``|v| < inf`` is
    false for inf and NaN), so that inf and NaN inputs are exercised too."""
    x, c = ca.SX.sym("x", 2), ca.SX.sym("c", 1)
    yc, d, p = ca.SX.sym("y_c", 2), ca.SX.sym("d", 1), ca.SX.sym("p", 1)
    a, b = yc[0], yc[1]
    rec = [ca.if_else(ca.fabs(v) < ca.inf, v, -12345.0)
           for v in (f(a, b) for f in (*exprs_exact, *exprs_libm))]
    return ca.Function("ops_step", [x, c, yc, d, p], [x + d[0] * p[0], c, ca.vertcat(*rec)],
                       ["x", "c", "y_c", "d", "p"], ["x_next", "c_next", "record"])


EXACT = [lambda a, b: a + b, lambda a, b: a - b, lambda a, b: a * b, lambda a, b: a / b,
         lambda a, b: -a, lambda a, b: a * a, lambda a, b: 2 * a, lambda a, b: 1 / a,
         lambda a, b: a < b, lambda a, b: a <= b, lambda a, b: a == b, lambda a, b: a != b,
         lambda a, b: ca.logic_not(a), lambda a, b: ca.logic_and(a, b),
         lambda a, b: ca.logic_or(a, b), lambda a, b: ca.if_else(a > 0, b, 0),
         lambda a, b: ca.if_else(a > b, a * b, a - b), lambda a, b: ca.floor(a),
         lambda a, b: ca.ceil(a), lambda a, b: ca.sqrt(a), lambda a, b: ca.fabs(a),
         lambda a, b: ca.fmin(a, b), lambda a, b: ca.fmax(a, b), lambda a, b: ca.fmod(a, b),
         lambda a, b: ca.copysign(a, b), lambda a, b: ca.sign(a),
         lambda a, b: ca.remainder(a, b), lambda a, b: a + 3.25]
LIBM = [ca.exp, ca.log, ca.sin, ca.cos, ca.tan, ca.asin, ca.acos, ca.atan, ca.sinh, ca.cosh,
        ca.tanh, ca.asinh, ca.acosh, ca.atanh, ca.erf, ca.log1p, ca.expm1,
        lambda a: a ** 2.5, lambda a: ca.atan2(a, 0.7), lambda a: ca.hypot(a, 1.5)]


@pytest.fixture(scope="module")
def ops(tmp_path_factory):
    step = _step_of(EXACT, [lambda a, b, f=f: f(a * 0.9) for f in LIBM])
    cache = tmp_path_factory.mktemp("lanes")
    return step, native_loop(step, cache=cache), cache


def _inputs(n, seed):
    rng = np.random.default_rng(seed)
    v = rng.uniform(-3, 3, (n, 2))
    special = np.array([[0.0, -0.0], [-0.0, 0.0], [np.inf, 1.0], [-np.inf, 2.0],
                        [np.nan, 1.0], [1.0, np.nan], [2.0, 2.0], [-1.5, -1.5],
                        [0.5, 0.0], [1e-310, 3.0]])
    v[:len(special)] = special
    return v


def test_every_supported_operation_is_exercised(ops):
    import adaug.sim.lanes as lanes_module

    step, _, _ = ops
    used = {lanes_module._NAME[step.instruction_id(k)] for k in range(step.n_instructions())}
    assert used <= SUPPORTED_OPS
    assert SUPPORTED_OPS - used <= {"OP_ASSIGN", "OP_CONSTPOW", "OP_POW"}, \
        SUPPORTED_OPS - used - {"OP_ASSIGN", "OP_CONSTPOW", "OP_POW"}


@pytest.mark.slow  # compiles and runs the lanes per width
@needs_lanes
@pytest.mark.parametrize("width", sorted({4, WIDTH}))
def test_lanes_give_the_scalar_bits_and_libm_within_4_ulp(ops, width):
    step, scalar, cache = ops
    if width > WIDTH:
        pytest.skip("width not available")
    lanes = lane_loop(step, width, cache=cache)
    n = 200
    YC = [_inputs(n, s) for s in range(width)]
    D = [np.zeros((n, 1))] * width
    x0, c0, p = np.zeros((width, 2)), np.zeros((width, 1)), np.ones((width, 1))
    runs = lanes.run(x0, c0, YC, D, p)
    n_exact = len(EXACT)
    for j, run in enumerate(runs):
        ref = scalar.run(x0[j], c0[j], YC[j], D[j], p[j]).records
        got = run.records
        assert got.shape == ref.shape == (n, n_exact + len(LIBM))
        # bit for bit, the sign of zero and NaN included
        assert np.array_equal(got[:, :n_exact].view(np.int64) == ref[:, :n_exact].view(np.int64)
                              | (np.isnan(got[:, :n_exact]) & np.isnan(ref[:, :n_exact])),
                              np.ones((n, n_exact), bool))
        a, b = got[:, n_exact:], ref[:, n_exact:]
        assert np.array_equal(a == -12345.0, b == -12345.0)  # the same non-finite results
        ulp = np.abs(a - b) / np.spacing(np.abs(b))
        assert ulp.max() <= 4.0


def _decay_step():
    """x' = p x per sample (record x, flags): runs of different p diverge at different
    samples; the state is a 2-vector so that final states can be checked."""
    x, c = ca.SX.sym("x", 2), ca.SX.sym("c", 1)
    yc, d, p = ca.SX.sym("y_c", 1), ca.SX.sym("d", 1), ca.SX.sym("p", 1)
    xn = ca.vertcat(p[0] * x[0] + yc[0], ca.tanh(x[1]) + d[0])
    return ca.Function("grow_step", [x, c, yc, d, p], [xn, c + 1, ca.vertcat(x, c)],
                       ["x", "c", "y_c", "d", "p"], ["x_next", "c_next", "record"])


@needs_lanes
def test_each_lane_stops_at_its_own_divergence_with_its_own_final_state(tmp_path):
    step = _decay_step()
    scalar, lanes = native_loop(step, cache=tmp_path), lane_loop(step, cache=tmp_path)
    W = lanes.width
    growth = np.array([1.5, 0.5, 2.0, 1.1, 3.0, 0.9, 1.01, 4.0][:W] + [1.2] * (W - 8))
    n = 120
    YC = [np.full((n, 1), 0.01 * j) for j in range(W)]
    D = [np.zeros((n, 1))] * W
    x0, c0 = np.tile([1.0, 0.3], (W, 1)), np.zeros((W, 1))
    lo, hi = np.array([-1e3, -10, -1e9]), np.array([1e3, 10, 1e9])
    runs = lanes.run(x0, c0, YC, D, growth[:, None], lo, hi)
    stopped = set()
    for j, run in enumerate(runs):
        ref = scalar.run(x0[j], c0[j], YC[j], D[j], growth[j:j + 1], lo, hi)
        assert run.violation == ref.violation
        # x[0] and c: exact arithmetic. x[1] iterates tanh: the lane and the scalar tanh
        # differ by at most 4 ulp per call (test above) and |tanh'| <= 1 carries an earlier
        # difference on at most undiminished, so after k steps they differ by at most the
        # sum of 4 ulp of the k values so far
        assert np.array_equal(run.records[:, [0, 2]], ref.records[:, [0, 2]])
        x1 = np.append(ref.records[:, 1], ref.x_final[1])
        bound = np.concatenate([[0.0], np.cumsum(4.0 * np.spacing(np.abs(x1[1:])))])
        got = np.append(run.records[:, 1], run.x_final[1])
        assert np.all(np.abs(got - x1) <= bound)
        assert np.array_equal(run.c_final, ref.c_final)
        if ref.violation is not None:
            stopped.add(ref.violation[0])
            assert run.violation_value == ref.records[-1, ref.violation[1]]
    assert len(stopped) >= 3  # the lanes did stop at different samples


@pytest.mark.slow  # compiles and runs the lanes
@needs_lanes
def test_a_run_does_not_depend_on_its_lane_or_its_neighbours(ops):
    step, _, cache = ops
    lanes = lane_loop(step, cache=cache)
    W, n = lanes.width, 64
    target = _inputs(n, 99)
    others = [_inputs(n, s) for s in range(2 * W)]
    D = [np.zeros((n, 1))] * W
    x0, c0, p = np.zeros((W, 2)), np.zeros((W, 1)), np.ones((W, 1))
    first = lanes.run(x0, c0, [target, *others[:W - 1]], D, p)[0].records
    last = lanes.run(x0, c0, [*others[W:2 * W - 1], target], D, p)[-1].records
    alone = lanes.run(x0[:1], c0[:1], [target], D[:1], p[:1])[0].records  # padded group
    assert np.array_equal(first.view(np.int64), last.view(np.int64))
    assert np.array_equal(first.view(np.int64), alone.view(np.int64))


@needs_lanes
def test_only_the_asked_rows_are_written_but_every_row_is_checked(tmp_path):
    step = _decay_step()
    lanes = lane_loop(step, cache=tmp_path)
    n = 50
    YC, D = [np.zeros((n, 1))], [np.zeros((n, 1))]
    full = lanes.run([[1.0, 0.3]], [[0.0]], YC, D, [[1.2]], [-1e9, -1e9, -1e9],
                     [1e9, 1e9, 20.0])[0]
    part = lanes.run([[1.0, 0.3]], [[0.0]], YC, D, [[1.2]], [-1e9, -1e9, -1e9],
                     [1e9, 1e9, 20.0], rows=[1])[0]
    assert full.violation == part.violation == (21, 2)     # c = 21 > 20 at sample 21
    assert np.array_equal(part.records, full.records[:, 1:2])
    assert part.violation_value == 21.0


@needs_lanes
def test_lane_loop_checks_its_arguments(ops):
    step, _, cache = ops
    lanes = lane_loop(step, cache=cache)
    W, n = lanes.width, 5
    ok = dict(x0=np.zeros((1, 2)), c0=np.zeros((1, 1)), YC=[np.zeros((n, 2))],
              D=[np.zeros((n, 1))], p=np.ones((1, 1)))
    with pytest.raises(DimensionError, match="1 to"):
        lanes.run(**ok | {"YC": [np.zeros((n, 2))] * (W + 1), "D": [np.zeros((n, 1))] * (W + 1)})
    with pytest.raises(DimensionError, match="x0 must have shape"):
        lanes.run(**ok | {"x0": np.zeros((1, 3))})
    with pytest.raises(DimensionError, match="plant parameters"):
        lanes.run(**ok | {"p": None})
    with pytest.raises(DimensionError, match="rows must be"):
        lanes.run(**ok, rows=[99])
    with pytest.raises(DimensionError, match="records must be"):
        lanes.run(**ok, records=[np.zeros((len(EXACT) + len(LIBM), n + 1))])


def test_lane_width_reads_the_setting(monkeypatch):
    monkeypatch.setenv("ADAUG_LANES", "1")
    assert lane_width() == 1
    monkeypatch.setenv("ADAUG_LANES", "auto")
    assert lane_width() == WIDTH
    assert lane_width(1) == 1
    for bad in ("3", "wide", "16"):
        monkeypatch.setenv("ADAUG_LANES", bad)
        with pytest.raises(ParameterError, match="ADAUG_LANES"):
            lane_width()
    with pytest.raises(ParameterError, match="lanes = 2"):
        lane_width(2)


def test_an_untranslated_operation_falls_back_to_the_scalar_path(tmp_path):
    a = ca.SX.sym("a")
    x, c, yc, d = ca.SX.sym("x", 1), ca.SX.sym("c", 1), ca.SX.sym("y_c", 1), ca.SX.sym("d", 1)
    rec = ca.erfinv(yc * 0.5)
    step = ca.Function("erfinv_step", [x, c, yc, d], [x, c, rec])
    with pytest.raises(LanesUnavailable, match="OP_ERFINV"):
        step_source(step, 8)
    if WIDTH > 1:
        with pytest.warns(UserWarning, match="scalar path"):
            assert lane_loop(step, cache=tmp_path) is None
    del a


def test_lanes_are_none_without_a_compiler(monkeypatch, tmp_path):
    monkeypatch.setenv("ADAUG_NO_COMPILE", "1")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert lane_loop(_decay_step(), cache=tmp_path) is None or WIDTH == 1


# ------------------------------------------------------------------- Simulator.run_group
@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    import sympy as sp

    from adaug.modeling import Parameter, ParameterSet, from_mechanical
    from adaug.sim import Simulator, input_sequence_controller, plant_loop

    x, v, a, F, m = sp.symbols("x v a F m")
    plant = from_mechanical("cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - F],
                            input=F, input_unit="N", q_units=("m",), outputs=[("x", x)],
                            regulated="x",
                            parameters=ParameterSet.of([Parameter(m, 2.0, "kg", "test")]))
    loop = plant_loop(plant, input_sequence_controller(n_y=1), T=0.1, parameters_as_input=True)
    return Simulator(loop, cache=tmp_path_factory.mktemp("rg"))


def _runs(k):
    return [dict(x0=[0.0, 0.0], n_samples=30, y_c=1.0 + 0.1 * j, p=[2.0 + j],
                 bounds={"x": 1.5}, on_divergence="record") for j in range(k)]


@pytest.mark.parametrize("lanes", [1, None])
def test_run_group_gives_the_runs_of_run(sim, lanes):
    runs = _runs(11)  # more than one group, the last one padded
    group = sim.run_group(runs, lanes=lanes)
    for kw, res in zip(runs, group, strict=True):
        ref = sim.run(**kw)
        assert res.diverged == ref.diverged
        assert res.metadata.get("divergence_time") == ref.metadata.get("divergence_time")
        assert res.metadata.get("divergence_message") == ref.metadata.get("divergence_message")
        for k in ref.signals:  # no libm call in this loop: identical in lanes too
            assert np.array_equal(res[k], ref[k]), k
    assert any(r.diverged for r in group) and not all(r.diverged for r in group)


def test_run_group_keeps_the_asked_signals(sim):
    res = sim.run_group(_runs(3), signals=["y", "u"])
    ref = sim.run(**_runs(3)[2])
    assert set(res[2].signals) == {"y", "u"}
    assert np.array_equal(res[2]["y"], ref["y"]) and np.array_equal(res[2]["u"], ref["u"])
    assert res[2].diverged == ref.diverged
    with pytest.raises(ModelError, match="no recorded signal 'q'"):
        sim.run_group(_runs(1), signals=["q"])


def test_run_group_checks_its_runs(sim):
    runs = _runs(2)
    runs[1]["n_samples"] = 31
    with pytest.raises(DimensionError, match="same number of samples"):
        sim.run_group(runs)
    with pytest.raises(DimensionError, match="x0 required"):
        sim.run_group([dict(n_samples=3, p=[2.0])])
    with pytest.raises(DimensionError, match="'speed'"):
        sim.run_group([dict(x0=[0, 0], n_samples=3, p=[2.0], speed=1)])
    with pytest.raises(SimulationDiverged):
        sim.run_group([dict(x0=[0.0, 0.0], n_samples=30, y_c=5.0, p=[2.0], bounds={"x": 1.0})])


def test_a_group_whose_runs_have_different_bounds_runs_each_alone(sim):
    runs = _runs(3)
    runs[1]["bounds"] = {"x": 0.5}  # the lanes share one set of bounds: this group cannot
    group = sim.run_group(runs, signals=["y"])
    for kw, res in zip(runs, group, strict=True):
        ref = sim.run(**kw)
        assert set(res.signals) == {"y"}
        assert res.diverged == ref.diverged
        assert res.metadata.get("divergence_time") == ref.metadata.get("divergence_time")
        assert np.array_equal(res["y"], ref["y"])
    assert group[1].metadata["divergence_time"] < group[0].metadata["divergence_time"]


def test_run_group_refuses_metadata_of_another_count(sim):
    with pytest.raises(DimensionError, match="1 metadata for 2 runs"):
        sim.run_group(_runs(2), metadata=[{"seed": 0}])
