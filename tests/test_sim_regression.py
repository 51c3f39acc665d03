"""The regression law of the network (issue 23): least squares over fixed random features on a
disturbance-observer estimate of Delta_1 (adaug.synthesis.regression), compiled.

Checked against the NumPy reference step, against the independent NumPy loop of
examples/learning/regression_prototype.py, for its ablation identities (NN frozen = NN linearised
= the disturbance observer alone), and for learning that pays on the hardening spring, whose
Delta_1 = -k3 x^3 / k_f is a function of the measured position.
"""

import dataclasses
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from adaug.errors import DimensionError, ParameterError
from adaug.paper import design_for_case
from adaug.plant_file import load_setup
from adaug.sim import ablation
from adaug.sim.augmented import controller_function, controller_step_numpy, sampled_controller
from adaug.synthesis import NNSettings, disturbance_observer

BENCH = Path(__file__).resolve().parents[1] / "examples" / "bench"


def _regression(setup, **kw):
    lo, hi = setup.region[str(setup.plant.regulated)]
    nn = dataclasses.replace(setup.design.nn, law="regression", n_hidden=16, n_u=0, n_y=3,
                             init_scale=4.0, y_scale=((hi - lo) / 2,), **kw)
    return dataclasses.replace(setup.design, nn=nn)


@pytest.fixture(scope="module")
def hardening():
    return load_setup(f"{BENCH / 'hardening_spring.py'}:setup")


@pytest.mark.parametrize("mode", ["adaptive", "nn-frozen", "nn-linearised", "linear",
                                  "linear-integral"])
def test_compiled_step_equals_numpy_reference(hardening, mode):
    sc = sampled_controller(_regression(hardening))
    f = controller_function(sc, mode)
    rng = np.random.default_rng(3)
    c = sc.initial_state() + rng.normal(scale=0.05, size=sc.n_state)
    y = [0.004]
    u1, c1, r1 = f(c, y, [0.01, 1.0])
    u2, c2, r2 = controller_step_numpy(sc, c, y, [0.01, 1.0], mode)
    assert float(u1) == pytest.approx(u2, rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(np.asarray(c1).ravel(), c2, rtol=1e-12,
                               atol=1e-12 * max(1.0, np.abs(c2).max()))


@pytest.mark.slow  # a NumPy loop of the whole run
def test_compiled_loop_equals_the_independent_numpy_prototype(hardening):
    """The same law written out in examples/learning/regression_prototype.py (plain NumPy, its
    own RK4): the RMS of y - y_l over the "wide" staircase agree to 1e-6."""
    spec = importlib.util.spec_from_file_location(
        "proto", BENCH.parent / "learning" / "regression_prototype.py")
    proto = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(proto)
    d = _regression(hardening, dob_bandwidth=proto.DOB_BANDWIDTH, rls_time=proto.TAU,
                    rls_p0=proto.P0)
    assert d.nn.n_hidden == proto.N_HIDDEN and d.nn.init_scale == proto.INIT
    ab = ablation(d, hardening.plant, modes=("adaptive",), **hardening.scenario("wide"))
    ref = proto.run("hardening_spring", "wide", "nn+dob")
    assert ab.metrics["adaptive"]["rms_error"] == pytest.approx(ref["rms"], rel=1e-6)


@pytest.mark.slow  # long runs of three designs
def test_learning_pays_where_delta1_is_a_function_of_position(hardening):
    """The network frozen and its first-order model are both the disturbance observer alone
    (the same runs to rounding: u_nn - M^T phi_f cancels); the fitted network is at least 2x
    better than it on the wide staircase (measured 3.0x) and 8x better than the linear
    controller (11.6x); no run diverges."""
    ab = ablation(_regression(hardening), hardening.plant, **hardening.scenario("wide"))
    m = {k: v["rms_error"] for k, v in ab.metrics.items()}
    assert not ab.diverged
    assert m["nn-frozen"] == pytest.approx(m["nn-linearised"], rel=1e-9)
    assert m["adaptive"] <= 0.5 * m["nn-linearised"]
    assert m["adaptive"] <= m["linear"] / 8


def test_disturbance_observer_estimates_a_constant_matched_input(hardening):
    """On the model itself with a constant input offset delta (u + delta enters the plant), the
    observer's estimate of Delta_1 converges to delta: -d_hat -> delta."""
    d = _regression(hardening)
    dob = disturbance_observer(d)
    delta = 0.3
    m = d.model.m
    o, e = np.zeros(m + 1), np.zeros(m)
    Ad, Bd = dob.Pa[:m, :m], dob.Pa[:m, m]
    for _ in range(3000):  # e+ = Ad e + Bd (known - delta) with known = 0: 3 s
        o = dob.update(o, float(d.C_meas[0] @ e), 0.0)
        e = Ad @ e + Bd * (0.0 - delta)
    assert -o[m] == pytest.approx(delta, rel=1e-6)


@pytest.mark.parametrize("kw, err, match", [
    ({"init_scale": 0.0}, DimensionError, "fixed random features"),
    ({"init_scale": 1.0, "u_in_eta": "fixed-point"}, DimensionError, "u_in_eta='previous'"),
    ({"init_scale": 1.0, "dob_bandwidth": -1.0}, DimensionError, "dob_bandwidth must be"),
    ({"init_scale": 1.0, "law": "newton"}, Exception, "unknown law 'newton'"),
])
def test_bad_regression_settings_are_refused(kw, err, match):
    kw = {"law": "regression"} | kw
    with pytest.raises(err, match=match):
        NNSettings(n_hidden=2, **kw)


def test_regression_needs_the_reduced_observer_and_no_u_dc():
    d = design_for_case("torsional-middle")  # has u_dc
    nn = dataclasses.replace(d.nn, law="regression", init_scale=1.0)
    with pytest.raises(ParameterError, match="without u_dc"):
        disturbance_observer(dataclasses.replace(d, nn=nn))
