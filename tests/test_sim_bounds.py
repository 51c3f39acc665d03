"""Divergence a user can set and trust (issue 24, point 3): the default bounds of a design's run.

The failing cases are the issue's, measured on examples/two_mass_drive.py (2026-12-21): past
its edge (q_scale 5, 10 and 30 times the design's) the old rule, every signal within
``DIVERGENCE_FACTOR * max(1, |x0|, |y_c|)`` (1e6), never flags the square-wave run although
``max |y|`` reaches 127, 16.6 and 575 rad (RMS(y - y_l) up to 169 rad), and the middle disk's
one-revolution rule misses 296 deg bursts under the disturbance of (35) at 8 times its gain.
The envelope rule (twice the reference model's envelope, adaug.sim.bounds) flags each of them
within half a second of leaving the envelope; no healthy run reaches half its bound.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from adaug.errors import ParameterError, SimulationDiverged
from adaug.paper import design_for_case, get_case, get_scenario
from adaug.paper.cases import case_substeps
from adaug.paper.experiments import scenario_bounds
from adaug.plant_file import load_setup
from adaug.sim import (
    DIVERGENCE_BOUND_FACTOR,
    ablation,
    check_bounds,
    divergence_bounds,
    linear_response_peak,
    monte_carlo,
    region_bounds,
    simulate_design,
)
from adaug.sim.bounds import discrete_response, merged, reference_envelope
from adaug.sim.design_loop import design_simulator
from adaug.synthesis import augmented_design

EXAMPLE = f"{Path(__file__).resolve().parents[1] / 'examples' / 'two_mass_drive.py'}:setup"

#: the old rule's bounds (DIVERGENCE_FACTOR = 1e6 times the run's scale, here 1)
OLD = {"x": 1e6, "y": 1e6, "u": 1e6}


@pytest.fixture(scope="module")
def setup():
    return load_setup(EXAMPLE)


def _with_scale(d, factor):
    return augmented_design(d.model, d.controller, d.C_meas, nn=d.nn,
                            observer_poles=d.observer.requested, Q=d.Q_shape,
                            Q_coordinates=d.Q_coordinates, q_scale=factor * d.q_scale,
                            u_dc=None if d.compensator is None else d.compensator.weights,
                            T=d.T, observer=d.observer.kind)


#: a run has departed once its regulated output passes this many times its envelope: past what
#: any healthy run reaches (1.12 times, the bottom disk's linear-integral run; the example's
#: adaptive run 0.98 times)
DEPARTED = 1.25


def _departure(t, y, envelope):
    """When the run departs: its first sample past ``DEPARTED`` times the envelope."""
    return float(t[int(np.argmax(np.abs(y) > DEPARTED * envelope))])


def test_discrete_response_is_the_sample_by_sample_recursion():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(5, 5))
    A *= 0.999 / np.abs(np.linalg.eigvals(A)).max()
    B, C = rng.normal(size=(5, 2)), rng.normal(size=(2, 5))
    for N in (1, 2, 7, 1000, 4099):
        U, x = rng.normal(size=(N, 2)), rng.normal(size=5)
        Y = discrete_response(A, B, C, U, x)
        ref = np.empty((N, 2))
        for k in range(N):
            ref[k], x = C @ x, A @ x + B @ U[k]
        np.testing.assert_allclose(Y, ref, rtol=0, atol=1e-12 * max(1.0, np.abs(ref).max()))


def test_the_envelope_is_the_recorded_reference_model(setup):
    res = simulate_design(setup.design, setup.plant, **setup.scenario("square-wave"))
    yc = np.asarray(res["y_c"])[:, 0]
    peak = float(np.abs(res["y_l"]).max())
    assert reference_envelope(setup.design, yc) == pytest.approx(peak, rel=1e-12)
    # the 0.5 rad square wave: y_l overshoots it to 0.565 rad; the bound is twice that
    assert DIVERGENCE_BOUND_FACTOR == 2.0
    assert res.metadata["bounds"]["y[theta_m]"] == pytest.approx((-2 * peak, 2 * peak))


@pytest.mark.slow  # five modes, two scenarios
@pytest.mark.parametrize("scenario", ["step", "square-wave"])
def test_healthy_runs_of_the_example_stay_inside_half_their_bounds(setup, scenario):
    """The adaptive run peaks at 0.976 times its envelope (0.488 of its bound), the others
    lower; states and u at most 0.28 of twice the region (measured)."""
    kw = setup.scenario(scenario)
    ab = ablation(setup.design, setup.plant, bounds=setup.run_bounds(kw["x0"]), **kw)
    assert ab.diverged == ()
    for mode, r in ab.runs.items():
        b = r.metadata["bounds"]
        assert np.abs(r["y"]).max() <= 0.5 * b["y[theta_m]"][1], mode
        for i, s in enumerate(setup.plant.states):
            assert np.abs(r["x"][:, i]).max() <= 0.3 * b[str(s)][1], (mode, s)
        assert np.abs(r["u"]).max() <= 0.3 * b["u"][1], mode


@pytest.mark.parametrize(("factor", "flag_by"), [(5, 2.2), (10, 0.91), (30, 0.47)])
def test_a_loop_past_its_edge_is_flagged_soon_after_it_departs(setup, factor, flag_by):
    """Measured: departed (past 1.25 envelopes) at 1.98, 0.73 and 0.43 s, flagged 0.22, 0.17
    and 0.04 s later."""
    d = _with_scale(setup.design, factor)
    kw = setup.scenario("square-wave")
    old = simulate_design(d, setup.plant, bounds=OLD, **kw)
    assert not old.diverged  # the failing case: max |y| of 16.6 to 575 rad passes
    y = np.asarray(old["y"])
    assert np.abs(y).max() > 10.0
    new = simulate_design(d, setup.plant, **kw)
    assert new.diverged and new.metadata["divergence_signal"] == "y[theta_m]"
    lo, hi = new.metadata["bounds"]["y[theta_m]"]
    envelope = hi / DIVERGENCE_BOUND_FACTOR
    t_flag = new.metadata["divergence_time"]
    assert t_flag <= flag_by
    # flagged at the first sample past twice the envelope (30x: |y| grows by 10 % a sample)
    assert np.abs(np.asarray(new["y"])[:-1]).max() <= hi < abs(float(new["y"][-1]))
    assert t_flag - _departure(old.t, y, envelope) <= 0.25
    assert "2 times the reference envelope" in new.metadata["divergence_message"]
    # with the region the design was verified on, u leaves twice its range even sooner
    reg = simulate_design(d, setup.plant, bounds=setup.run_bounds(kw["x0"]), **kw)
    assert reg.diverged and reg.metadata["divergence_time"] <= t_flag
    assert "times the verified region" in reg.metadata["divergence_message"]


@pytest.mark.parametrize(("k_t", "flag_by", "old_time", "after"),
                         [(1.0, 2.83, None, 2.7), (3.0, 0.11, 2.18, 0.05)])
def test_an_unstable_linear_loop_is_flagged_when_it_leaves_twice_its_envelope(
        setup, k_t, flag_by, old_time, after):
    """Ten and thirty times the motor's torque constant: the linear controller alone is
    unstable on the plant. The old rule missed the first (|y| grows to 9.8 rad over the 16 s)
    and flagged the second at 2.18 s, at |y| = 2.6e4 rad. The first grows slowly: its
    oscillation already swings to 1.7 times the envelope in the first 0.13 s and then grows
    by about 6 % a second, so it is flagged 2.7 s later, when it crosses twice the envelope;
    the second within 0.03 s."""
    plant = setup.plant.with_values(k_t=k_t)
    kw = dict(mode="linear", t_final=16.0, y_c=0.5)
    old = simulate_design(setup.design, plant, bounds=OLD, **kw)
    assert old.metadata.get("divergence_time") == (None if old_time is None else
                                                   pytest.approx(old_time, abs=0.01))
    new = simulate_design(setup.design, plant, **kw)
    assert new.diverged and new.metadata["divergence_time"] <= flag_by
    hi = new.metadata["bounds"]["y[theta_m]"][1]
    t_flag = new.metadata["divergence_time"]
    assert t_flag - _departure(old.t, np.asarray(old["y"]), hi / 2) <= after
    assert np.abs(np.asarray(new["y"])[:-1]).max() <= hi < abs(float(new["y"][-1]))
    with pytest.raises(SimulationDiverged, match="2 times the reference envelope 0.56"):
        simulate_design(setup.design, plant, on_divergence="raise", **kw)


def test_given_bounds_replace_the_defaults_of_the_signals_they_name(setup):
    kw = dict(t_final=2.0, y_c=0.5)
    res = simulate_design(setup.design, setup.plant, bounds={"theta_m": 0.2}, **kw)
    assert res.diverged and res.metadata["divergence_signal"] == "x[theta_m]"
    assert "left its bounds [-0.2, 0.2] (given as bounds=)" in res.metadata[
        "divergence_message"]
    # a bound on the regulated output replaces its envelope bound; the others stay
    b = simulate_design(setup.design, setup.plant, bounds={"y": 3.0}, **kw).metadata["bounds"]
    assert b["y"] == (-3.0, 3.0) and "y[theta_m]" not in b and b["x"] == 1e6
    # the region rule about the region's centre, an initial state outside it included
    rb = region_bounds({"theta_m": (0.0, 1.0), "u": (-5, 5)}, [2.0, 0, 0, 0],
                       setup.plant.states)
    assert rb == {"theta_m": (-2.5, 3.5), "u": (-10.0, 10.0)}  # centre 0.5 +- 2 * 1.5
    assert merged({"x": 1, "u": 2}, {"x": 3}) == {"u": 2, "x": 3}
    assert list(merged({"x": 1, "u": 2}, {"x": 3})) == ["u", "x"]


@pytest.mark.parametrize(("bounds", "match"), [
    ({"thta_m": 1.0}, r"bounds: unknown signal 'thta_m' of two-mass; use one of x, y, u, "
                      r"theta_m, theta_l, omega_m, omega_l, x\[theta_m\]"),
    ({"u": 0.0}, r"bounds\['u'\] = 0.0: a bound must be a positive, finite number"),
    ({"u": -2}, r"bounds\['u'\] = -2: a bound must be a positive, finite number"),
    ({"u": math.inf}, r"bounds\['u'\] = inf: a bound must be a positive, finite number"),
    ({"u": math.nan}, r"bounds\['u'\] = nan: a bound must be a positive, finite number"),
    ({"u": "big"}, r"bounds\['u'\] = 'big': a bound must be a positive, finite number"),
    ({"u": (2.0, 1.0)}, r"bounds\['u'\] = \(2.0, 1.0\): need finite lo < hi"),
    ({"u": (0.0, math.inf)}, r"bounds\['u'\] = \(0.0, inf\): need finite lo < hi"),
    ({"u": (1, 2, 3)}, r"bounds\['u'\] = \(1, 2, 3\): give a positive number b"),
    ({"u": True}, r"bounds\['u'\] = True: give a positive number b"),
    ([("u", 1.0)], r"bounds must map signal names to bounds .* got list"),
])
def test_bad_bounds_are_refused_before_the_run(setup, bounds, match):
    with pytest.raises(ParameterError, match=match):
        simulate_design(setup.design, setup.plant, t_final=1.0, bounds=bounds)
    with pytest.raises(ParameterError, match=match.replace("bounds", "PlantSetup.bounds", 1)):
        check_bounds(bounds, setup.plant, what="PlantSetup.bounds")


def test_the_names_a_bound_takes(setup):
    b = check_bounds({"theta_m": 1, "y[theta_m]": 2, "u_ad": (-1, 3), "x": 9}, setup.plant)
    assert b == {"theta_m": (-1.0, 1.0), "y[theta_m]": (-2.0, 2.0), "u_ad": (-1.0, 3.0),
                 "x": (-9.0, 9.0)}


@pytest.mark.slow  # runs a paper case
def test_the_floor_of_a_disturbance_run_is_the_linear_controllers_response():
    """y_c = 0 under (35): y_l = 0, so the floor is the linear controller's own peak on the
    truth (39.8 deg bottom, 87.3 deg middle); the open loop (about 300 deg) keeps the
    one-revolution bound only."""
    for case, peak in (("torsional-bottom", 39.80), ("torsional-middle", 87.28)):
        scn = get_scenario(case, "disturbance")
        b = scenario_bounds(scn, "adaptive")
        label = f"y[{get_case(case).truth.output_names[0]}]"
        assert math.degrees(b[label][1]) == pytest.approx(2 * peak, abs=0.01)
        assert scenario_bounds(scn, "open") == dict(scn.bounds)
    tracking = scenario_bounds(get_scenario("torsional-bottom", "tracking"), "linear")
    assert math.degrees(tracking["y[theta3]"][1]) == pytest.approx(2 * 20.31, abs=0.01)
    # the cart keeps its physical bounds (track, fall of the pendulum)
    cart = get_scenario("cart-pendulum", "square-wave")
    assert scenario_bounds(cart, "adaptive") == dict(cart.bounds)


def test_the_floor_is_left_out_when_the_linear_controller_alone_diverges(setup):
    plant = setup.plant.with_values(k_t=3.0)
    t = setup.design.T * np.arange(2001)
    assert linear_response_peak(setup.design, plant, t, np.zeros((2001, 0)),
                                [0.1, 0.0, 0.0, 0.0]) == 0.0
    stable = linear_response_peak(setup.design, setup.plant, t, np.zeros((2001, 0)),
                                  [0.1, 0.0, 0.0, 0.0])
    assert 0.1 <= stable < 0.2
    b = divergence_bounds(setup.design, setup.plant, t_final=2.0, x0=[0.1, 0, 0, 0])
    assert b["y[theta_m]"][1] == pytest.approx(2 * stable)
    # nothing sets a scale: no command, no disturbance, from rest
    assert "y[theta_m]" not in divergence_bounds(setup.design, setup.plant, t_final=1.0)


@pytest.mark.slow  # 40 s of the middle disk past its edge, with a new design to compile
def test_the_middle_disk_past_its_edge_is_flagged_where_one_revolution_misses_it():
    case = "torsional-middle"
    d = _with_scale(design_for_case(case), 8)
    scn = get_scenario(case, "disturbance")
    sc, sim = design_simulator(d, get_case(case).truth, "adaptive",
                               substeps=case_substeps(case))
    runs = {name: sim.run(np.asarray(scn.x0), c0=sc.initial_state(), t0=scn.t0,
                          t_final=scn.t_final, y_c=scn.controller_input,
                          d=lambda t: scn.disturbance(t)[:, None], bounds=b,
                          on_divergence="record")
            for name, b in (("revolution", dict(scn.bounds)),
                            ("envelope", scenario_bounds(scn, "adaptive", design=d)))}
    y = np.asarray(runs["revolution"]["y"]).ravel()
    assert not runs["revolution"].diverged and math.degrees(np.abs(y).max()) > 290
    env = runs["envelope"]
    assert env.diverged and env.metadata["divergence_time"] == pytest.approx(7.448, abs=0.01)
    hi = scenario_bounds(scn, "adaptive", design=d)["y[theta2]"][1]
    t_flag = env.metadata["divergence_time"]
    assert t_flag - _departure(runs["revolution"].t, y, hi / 2) <= 0.5


def test_a_campaign_past_the_edge_diverges_and_meets_no_spec(setup):
    d = _with_scale(setup.design, 10)
    kw = dict(samples=4, t_final=4.0, y_c=lambda t: 0.5 * (t % 2.0 < 1.0),
              spreads=["J_l=uniform(0.9,1.1)"], spec=["rms_error<=100"])
    old = monte_carlo(d, setup.plant, bounds=OLD, **kw)
    assert old.summary(spec=["rms_error<=100"])["fraction_within_bounds"] == 1.0
    new = monte_carlo(d, setup.plant, **kw)
    s = new.summary(spec=["rms_error<=100"])
    assert s["fraction_within_bounds"] == 0.0 and s["fraction_meeting_spec"] == 0.0
    assert all(r["divergence_time"] < 1.0 for r in new.rows)
    with pytest.raises(ParameterError, match="unknown signal 'w_m'"):
        monte_carlo(d, setup.plant, bounds={"w_m": 1.0}, **kw)


def test_a_diverged_run_fails_every_spec_whatever_its_numbers():
    from adaug.sim import Campaign, parse_spread

    rows = ({"run": 0, "factor_m": 1.0, "rms_error": 0.002, "diverged": False},
            {"run": 1, "factor_m": 2.0, "rms_error": 0.001, "diverged": True})
    camp = Campaign("cart", "custom", "adaptive", 0, (parse_spread("m=uniform(0.5,3)"),),
                    rows=rows)
    for spec in ([], ["rms_error<=0.005"], ["factor_m>=0"]):
        assert camp.summary(spec=spec)["fraction_meeting_spec"] == 0.5
