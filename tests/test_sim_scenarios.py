"""The paper's experiments on the truth models: scenarios, metrics, claims, CLI, an independent
check of the sampled-data loop against scipy's solve_ivp."""

import dataclasses
import json
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from adaug.cli import main
from adaug.errors import SimulationDiverged, UnknownNameError
from adaug.paper import CHOICES, STATED, case_substeps, design_for_case, get_case
from adaug.paper.faults import encoder_quanta
from adaug.paper.scenarios import (
    SCENARIO_NAMES,
    _disturbance_mechanism,
    all_scenarios,
    disturbance_35,
    get_scenario,
    linear_truth_abscissa,
    run_scenario,
    scenario_names,
    simulate_run,
    simulation_report,
)
from adaug.sim import Simulator, plant_loop
from adaug.sim.augmented import controller_function, controller_step_numpy, sampled_controller
from adaug.sim.design_loop import design_simulator
from adaug.sim.metrics import level_windows

SIM = CHOICES["simulation"]


@pytest.fixture(scope="module")
def results():
    return {(s.case, s.name): run_scenario(s) for s in all_scenarios()}



def _find(sr, text):
    found = [c for c in sr.claims if text in c.claim]
    assert len(found) == 1, [c.claim for c in sr.claims]
    return found[0]


# ------------------------------------------------------------------ definitions
def test_every_case_has_its_scenarios():
    assert scenario_names("torsional-bottom") == ("tracking", "disturbance")
    assert scenario_names("torsional-middle") == ("tracking", "disturbance")
    assert scenario_names("cart-pendulum") == ("regulation", "square-wave")
    assert {s.name for s in all_scenarios()} == set(SCENARIO_NAMES)


def test_bad_scenario_name_names_the_valid_ones():
    with pytest.raises(UnknownNameError, match="unknown scenario 'fig4'.*tracking, disturbance"):
        get_scenario("torsional-bottom", "fig4")
    with pytest.raises(UnknownNameError, match="unknown case 'nope'"):
        scenario_names("nope")


def test_disturbance_is_eq_35():
    t = np.array([0.3, 1.7, 4.0])
    expected = (0.5 * np.sin(t) + 0.3 * np.sin(2 * t) + 0.2 * np.sin(10 * t)
                + 0.2 * np.sin(15.7 * t) + 0.2 * np.sin(27.7 * t))
    np.testing.assert_allclose(disturbance_35(t), expected, rtol=0, atol=1e-15)


def test_scenario_signals():
    tr = get_scenario("torsional-bottom", "tracking")
    t = np.array([0.0, 9.99, 10.0, 19.99, 20.0])
    amp = math.radians(STATED["experiments"]["torsional_square_amplitude"].value)
    np.testing.assert_allclose(tr.command(t), [amp, amp, 0, 0, amp])
    reg = get_scenario("cart-pendulum", "regulation")
    off = STATED["experiments"]["cart_nn_off"].value
    assert reg.t0 == STATED["experiments"]["cart_controller_on"].value
    np.testing.assert_array_equal(reg.gate(np.array([reg.t0, off - 1e-3, off, off + 5])),
                                  [1, 1, 0, 0])
    assert reg.x0[1] == pytest.approx(math.radians(SIM["cart_theta0"].value))
    assert dict(reg.bounds) == {"x": SIM["track_half_length"].value,
                                "theta": pytest.approx(math.pi / 2)}
    assert [r.key for r in reg.runs] == ["linear", "linear-high-bandwidth", "linear-integral",
                                        "nn-frozen", "nn-linearised", "adaptive"]


def test_level_windows_are_the_last_half_of_each_level():
    t = np.arange(0, 40.0005, 0.001)
    settled, ends = level_windows(t, 0.0, 20.0, 0.5, 0.5)
    assert settled[(t > 5.01) & (t < 9.99)].all() and not settled[(t > 0.01) & (t < 4.99)].any()
    assert len(ends) == 4
    assert t[ends[0]].min() > 9.5 - 1e-9 and t[ends[0]].max() == pytest.approx(10.0)


# ------------------------------------------------------------------ claims
@pytest.mark.slow  # runs the paper's scenarios (the module's results fixture)
def test_bottom_tracking(results):
    sr = results[("torsional-bottom", "tracking")]
    a, frz, lin = (sr.metrics[k] for k in ("adaptive", "nn-frozen", "linear"))
    assert not (a["diverged"] or frz["diverged"] or lin["diverged"])
    # reproduced: the friction-induced steady-state error (about 1.2 deg) is removed
    ss = _find(sr, "steady-state error")
    assert ss.passed and ss.measured < 0.1
    assert math.degrees(lin["steady_state_error"]) > 1.0
    assert math.degrees(a["steady_state_error"]) < 0.05
    rms = _find(sr, "RMS(y - y_l) after the transient")
    assert rms.passed and rms.measured >= 5
    # M_0 = 0: with the NN frozen the network outputs nothing and u_dc alone acts
    assert frz["peak_u_nn"] == 0 and frz["peak_u_dc"] > 0
    np.testing.assert_array_equal(np.asarray(sr.results["nn-frozen"]["u_nn"]), 0.0)
    abl = _find(sr, "ablation")
    assert abl.kind == "ablation" and abl.passed and abl.measured <= 0.67
    assert a["peak_u_dc"] > 0 and a["peak_u_nn"] > 0


@pytest.mark.slow  # runs the paper's scenarios (the module's results fixture)
def test_bottom_disturbance(results):
    sr = results[("torsional-bottom", "disturbance")]
    m = sr.metrics
    assert m["adaptive"]["rms_y"] < m["linear"]["rms_y"] < m["open"]["rms_y"]
    lin_open = _find(sr, "linear-only / open loop")
    assert lin_open.passed and lin_open.measured < 0.1
    # reproduced with the paper's u_dc (its Kalman filter's disturbance along bbar)
    ada = _find(sr, "adaptive / linear-only")
    assert ada.passed and 0.05 < ada.measured <= 0.25
    # the first-order loop (NN linearised, on the linear physics, against the linear
    # controller alone) explains the run: the mechanism the report gives when it fails
    why = _disturbance_mechanism("torsional-bottom", ada.measured, 0.25)
    pred = float(why.split("predicts ")[1].split("x")[0])
    assert pred == pytest.approx(ada.measured, rel=0.15)
    assert _find(sr, "ablation").passed


@pytest.mark.slow  # runs the paper's scenarios (the module's results fixture)
def test_middle_disk(results):
    sr = results[("torsional-middle", "tracking")]
    stuck = _find(sr, "stuck by stiction")
    assert stuck.passed and stuck.measured > 0.05
    removed = _find(sr, "removes the steady-state error")
    assert not sr.metrics["adaptive"]["diverged"]
    assert removed.passed and removed.measured < 0.1
    assert _find(sr, "ablation").passed
    sd = results[("torsional-middle", "disturbance")]
    c = _find(sd, "linear-only / adaptive")
    assert c.passed and c.measured >= 2
    assert _find(sd, "ablation").passed
    assert sd.metrics["linear"]["rms_y"] < sd.metrics["open"]["rms_y"]


@pytest.mark.slow  # runs the paper's scenarios (the module's results fixture)
def test_pendulum(results):
    sr = results[("cart-pendulum", "regulation")]
    m = sr.metrics
    off = STATED["experiments"]["cart_nn_off"].value
    # reproduced: the low-bandwidth LQG alone falls; with the NN it is held within the bounds
    # of Figs. 10-11 until the NN is switched off, and then falls
    low = _find(sr, "low-bandwidth LQG alone does not")
    assert low.passed and m["linear"]["diverged"] and m["linear"]["divergence_time"] < off
    assert _find(sr, "augmented, peak |x|").passed and m["adaptive"]["peak_x"] < 0.05
    assert _find(sr, "augmented, peak |theta|").passed
    assert math.degrees(m["adaptive"]["peak_theta"]) < 1.0
    nn_off = _find(sr, "switching the NN off")
    assert nn_off.passed and off < m["adaptive"]["divergence_time"] < scn_end(sr)
    # reproduced: the high-bandwidth LQG (observer 4x faster) alone holds the pendulum, and it
    # is stable on the frictionless linearised truth, as the low-bandwidth one
    hb = _find(sr, "high-bandwidth LQG alone stabilises")
    assert hb.passed and not m["linear-high-bandwidth"]["diverged"]
    assert hb.measured < 1.0  # peak |theta| after the transient, deg
    assert linear_truth_abscissa("cart-pendulum",
                                    design_for_case("cart-pendulum", "high-bandwidth")) < 0
    sq = results[("cart-pendulum", "square-wave")]
    c = _find(sq, "pendulum stabilised")
    assert c.passed and not sq.metrics["adaptive"]["diverged"]
    assert sq.metrics["adaptive"]["rms_x_error"] < 0.05
    assert sq.metrics["linear"]["diverged"]


def scn_end(sr):
    return sr.scenario.t_final


@pytest.mark.slow  # runs the paper's scenarios (the module's results fixture)
def test_every_claim_is_a_number_with_a_reason_when_it_fails(results):
    for sr in results.values():
        for c in sr.claims:
            d = c.to_json()
            assert set(d) == {"claim", "measured", "required", "passed", "reason", "kind",
                              "diverges"}
            assert d["kind"] in ("paper", "ablation")
            assert isinstance(d["passed"], bool)
            assert c.passed == (c.reason == "")


# ------------------------------------------------------------------ divergence
@pytest.mark.slow  # runs the paper's scenarios (the module's results fixture)
def test_divergence_is_recorded_at_the_first_sample_out_of_bounds(results):
    res = results[("cart-pendulum", "regulation")].results["linear"]
    x = res["y"][:, 0]
    half = SIM["track_half_length"].value
    assert res.diverged and res.metadata["divergence_signal"] == "x[x]"
    assert abs(x[-1]) > half and np.all(np.abs(x[:-1]) <= half)
    assert res.metadata["divergence_time"] == pytest.approx(res.t[-1])
    scn = get_scenario("cart-pendulum", "regulation")
    run = scn.runs[0]
    from adaug.paper.scenarios import _simulator

    # the same loop without encoders (another run: it may cross a sample earlier or later),
    # recorded and raised: both stop at its first sample out of bounds
    sc, sim = _simulator(scn.case, run.variant, run.mode)
    kw = dict(c0=sc.initial_state(), t0=scn.t0, t_final=scn.t_final,
              y_c=scn.controller_input, bounds=dict(scn.bounds))
    rec = sim.run(np.asarray(scn.x0), on_divergence="record", **kw)
    xr = rec["y"][:, 0]
    assert abs(xr[-1]) > half and np.all(np.abs(xr[:-1]) <= half)
    with pytest.raises(SimulationDiverged) as info:
        sim.run(np.asarray(scn.x0), **kw)
    assert info.value.time == pytest.approx(rec.t[-1]) and info.value.signal == "x[x]"
    assert abs(info.value.time - res.t[-1]) < 0.05  # and close to the run with encoders


# ------------------------------------------------------------------ independent check
def test_linear_loop_matches_solve_ivp_of_the_truth():
    """0.4 s of the bottom-disk linear loop (step command and V_d of (35)), sample by sample:
    the controller in NumPy, the truth plant (lambdified from SymPy) by solve_ivp with the same
    held u and V_d. Tolerance: 10x the engine's own RK4 error, estimated by Richardson
    extrapolation (the case's substeps s against 2 s: error ~ |x_s - x_2s| * 16/15), plus
    solve_ivp's."""
    case = get_case("torsional-bottom")
    truth = case.truth
    design = design_for_case("torsional-bottom")
    sc = sampled_controller(design)
    T, n = design.T, 400
    amp = math.radians(STATED["experiments"]["torsional_square_amplitude"].value)

    def w(t):
        return np.stack([np.full_like(t, amp), np.ones_like(t)], axis=1)

    def d(t):
        return disturbance_35(t)[:, None]

    runs, s = {}, case_substeps("torsional-bottom")
    for sub in (s, 2 * s):
        loop = plant_loop(truth, controller_function(sc, "linear"), T, substeps=sub,
                          record=list(sc.record_layout))
        runs[sub] = Simulator(loop, chunk=500).run(np.zeros(truth.n), c0=sc.initial_state(),
                                                   n_samples=n, y_c=w, d=d)
    x4, x8 = runs[s]["x"], runs[2 * s]["x"]
    rk4_err = np.abs(x4 - x8).max(axis=0) * 16 / 15

    Vd = truth.disturbances[0]
    f = sp.lambdify((truth.states, truth.input, Vd), list(truth.subs_values(truth.dynamics)),
                    "numpy")
    h = sp.lambdify((truth.states,), [truth.subs_values(e) for _, e in truth.outputs], "numpy")
    x, c = np.zeros(truth.n), sc.initial_state()
    X = np.zeros((n, truth.n))
    t_k = T * np.arange(n)
    vd = disturbance_35(t_k)
    for k in range(n):
        X[k] = x
        u, c, _ = controller_step_numpy(sc, c, np.array(h(x), dtype=float), [amp, 1.0],
                                        "linear")
        sol = solve_ivp(lambda t, s, u=u, v=vd[k]: f(s, u, v), (t_k[k], t_k[k] + T), x,
                        method="DOP853", rtol=1e-11, atol=1e-13)
        x = sol.y[:, -1]
    tol = 10 * rk4_err + 1e-10
    assert np.all(np.abs(X - x4).max(axis=0) <= tol), (np.abs(X - x4).max(axis=0), tol)
    assert np.abs(X[:, 2]).max() > 0.01  # the loop really moved (a 20 deg step)


def test_case_substeps_of_an_unknown_case_is_an_error():
    assert case_substeps("cart-pendulum") == CHOICES["simulation"]["cart_substeps"].value
    with pytest.raises(UnknownNameError, match="unknown case 'torsional'; the built-in cases"):
        case_substeps("torsional")


@pytest.mark.parametrize("case", ["torsional-bottom", "torsional-middle", "cart-pendulum"])
@pytest.mark.slow  # every run twice
def test_case_substeps_keep_the_rk4_error_below_a_tenth_of_a_quantum(case):
    """The criterion of CHOICES['simulation'][*_substeps]: on every closed-loop run of the
    case's scenarios (exact outputs), the RK4 error of the case's substeps s, estimated by
    step doubling (|y_s - y_2s| * 16/15), stays below 0.1 encoder quantum; compared up to
    50 ms before a run diverges (both runs diverge at the same sample or none does). The
    quantised cart loop amplifies any difference about a thousandfold every 1.4 s (README,
    "Lanes change the cart's runs"), so there step doubling stops measuring the RK4 error
    after a while: its runs are compared over the first 10 s after the controller starts
    (the nn-linearised square wave's two runs part by 3.7 quanta only at 66.7 s)."""
    s, q, T = case_substeps(case), encoder_quanta(case), design_for_case(case).T
    window = 10.0 if case == "cart-pendulum" else math.inf
    worst = 0.0
    for scn in [x for x in all_scenarios() if x.case == case]:
        for run in scn.runs:
            if run.mode == "open":
                continue
            ys, t_div = [], []
            for sub in (s, 2 * s):
                sc, sim = design_simulator(design_for_case(case, run.variant), get_case(case).truth,
                                           run.mode, substeps=sub)
                r = sim.run(np.asarray(scn.x0), c0=sc.initial_state(), t0=scn.t0,
                            t_final=scn.t_final, y_c=scn.controller_input,
                            d=lambda t, scn=scn: scn.disturbance(t)[:, None],
                            bounds=dict(scn.bounds), on_divergence="record")
                ys.append(np.asarray(r["y"]).reshape(len(r.t), -1))
                t_div.append(r.metadata.get("divergence_time"))
            assert t_div[0] == pytest.approx(t_div[1], abs=0.05) if t_div[0] else not t_div[1]
            n = min(len(ys[0]), len(ys[1]))
            if t_div[0]:
                n = min(n, int((t_div[0] - 0.05 - scn.t0) / T))
            n = min(n, int(min(window, 1e9) / T) + 1)
            err = np.abs(ys[0][:n] - ys[1][:n]).max(axis=0) * 16 / 15 / q
            worst = max(worst, float(err.max()))
    assert worst <= 0.1, worst


# ------------------------------------------------------------------ CLI and report
@pytest.mark.slow  # adaug run of a scenario
def test_run_json(tmp_path, capsys):
    out = tmp_path / "sim"
    assert main(["run", "torsional-bottom", "tracking", "--mode", "linear", "--out", str(out),
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["case"] == "torsional-bottom" and data["scenario"] == "tracking"
    assert set(data["metrics"]) == {"linear"}
    assert data["metrics"]["linear"]["steady_state_error"] > 0
    assert isinstance(data["claims"], list)
    with np.load(out / "tracking-linear.npz") as z:
        for k in ("t", "y", "y_l", "y_c", "u", "u_ad", "u_lc"):
            assert k in z.files
    assert (out / "torsional-bottom-tracking-linear.png").stat().st_size > 1000


@pytest.mark.slow  # adaug run of every mode
def test_run_every_mode_and_claims_json(tmp_path, capsys):
    status = main(["run", "torsional-bottom", "disturbance", "--out", str(tmp_path),
                   "--json"])
    data = json.loads(capsys.readouterr().out)
    assert set(data["metrics"]) == {"open", "linear", "linear-integral", "nn-frozen",
                                    "nn-linearised", "adaptive", "adaptive-no-u_dc"}
    for c in data["claims"]:
        assert set(c) >= {"claim", "measured", "required", "passed"}
        assert isinstance(c["passed"], bool)
    # every claim of Fig. 5 reproduces (the paper's u_dc), so the run exits 0
    assert all(c["passed"] for c in data["claims"]) and status == 0
    # the variant without u_dc runs beside it and attenuates about half as much
    m = data["metrics"]
    assert 0.25 < m["adaptive-no-u_dc"]["rms_y"] / m["linear"]["rms_y"] < 0.75


@pytest.mark.slow  # adaug run of a scenario
def test_run_exits_1_on_a_failed_claim(tmp_path, capsys, monkeypatch):
    # like verify, a failed claim exits 1: Fig. 5's claim held to a bound it cannot meet
    import adaug.paper.scenarios as scenarios

    tight = tuple(dataclasses.replace(c, bound=1e-3) if c.figure == "Fig. 5" and c.op == "<="
                  else c for c in scenarios.CLAIMS)
    monkeypatch.setattr(scenarios, "CLAIMS", tight)
    status = main(["run", "torsional-bottom", "disturbance", "--out", str(tmp_path), "--json"])
    data = json.loads(capsys.readouterr().out)
    failed = [c["claim"] for c in data["claims"] if not c["passed"]]
    assert status == 1 and failed == ["Fig. 5: RMS(y) under V_d of (35), adaptive / linear-only"]


def test_run_bad_scenario_is_one_line(capsys):
    assert main(["run", "torsional-bottom", "regulation"]) == 2
    err = capsys.readouterr().err
    assert "unknown scenario 'regulation' for torsional-bottom; use one of tracking, " \
           "disturbance" in err
    assert main(["run", "cart-pendulum", "regulation", "--mode", "open"]) == 2
    assert "compares the modes adaptive, linear" in capsys.readouterr().err


@pytest.mark.slow  # every scenario again, with figures
def test_simulation_report_lists_every_claim(tmp_path):
    md, summary = simulation_report(tmp_path, progress=False)
    text = "\n".join(md)
    # every claim a row of the claims table with its verdict (the ordering of Figs. 5 and 8
    # included), and the count line says the same
    verdicts = [text.count(f"| {v} |") for v in ("holds", "**fragile**", "**fails**")]
    assert summary["total"] == sum(verdicts) == len(summary["claims"]) >= 14
    assert f"{summary['passed']} of {summary['total']} claims" in text
    for s in all_scenarios():
        assert f"### {s.case} / {s.name}" in text
    assert (tmp_path / "sim" / "cart-pendulum").is_dir()
    assert len(list((tmp_path / "sim").rglob("*.png"))) == len(all_scenarios())


@pytest.mark.slow  # runs the paper's scenarios (the module's results fixture)
def test_figure_draws_the_command_over_the_whole_horizon(results):
    """A run that diverges early (the cart's linear loop at 17.6 s) does not cut the command
    and y_l short: they come from the longest run."""
    from adaug.paper.plots import scenario_figure

    sr = results[("cart-pendulum", "square-wave")]
    assert sr.metrics["linear"]["diverged"]
    fig = scenario_figure(sr)
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    longest = max(len(r) for r in sr.results.values())
    for label in ("command y_c", "reference model y_l"):
        assert len(lines[label].get_xdata()) == longest


def test_short_horizon_changes_nothing_before_it():
    scn = get_scenario("torsional-bottom", "tracking")
    full = simulate_run(scn, scn.runs[1])
    import dataclasses

    short = simulate_run(dataclasses.replace(scn, t_final=2.0), scn.runs[1])
    np.testing.assert_array_equal(short["y"], full["y"][:len(short)])


@pytest.mark.parametrize("name", ["torsional-middle", "cart-pendulum"])
def test_a_plant_equal_to_its_model_follows_the_reference_model(name):
    """The reference model is the sampled loop of the model and the controller, so on the
    model itself (no uncertainty) y = y_l at the samples up to the plant's RK4 error, and the
    NN, seeing no error, stays at rest (with it on, the loop stays on the reference)."""
    model = get_case(name).model_linearization  # the linear model (3) as a plant
    design = design_for_case(name)
    scn = all_scenarios()[[s.case for s in all_scenarios()].index(name)]
    amp = 0.1 if name == "cart-pendulum" else math.radians(20.0)
    for mode in ("linear", "adaptive"):
        sc = sampled_controller(design)
        loop = plant_loop(model, controller_function(sc, mode), design.T, substeps=8,
                          record=list(sc.record_layout))
        x0 = np.zeros(model.n)
        res = Simulator(loop, chunk=500).run(
            x0, c0=sc.initial_state(), t_final=3.0,
            y_c=lambda t: np.stack([np.full_like(t, amp), np.ones_like(t)], axis=1),
            d=lambda t: np.zeros((len(t), len(model.disturbances))))
        y = np.asarray(res["y"]).reshape(len(res.t), -1)
        y_l = np.asarray(res["y_l"]).reshape(len(res.t), -1)
        assert np.abs(y - y_l).max() < 1e-8 * amp, (mode, np.abs(y - y_l).max())
        assert np.abs(y[:, 0]).max() > 0.1 * amp  # it moved
    assert scn.case == name


def test_scenario_runs_read_quantised_encoders():
    from adaug.paper.faults import encoder_quanta
    from adaug.paper.scenarios import simulate_run

    scn = get_scenario("cart-pendulum", "regulation")
    res = simulate_run(scn, scn.runs[0], t_final=scn.t0 + 1.0)
    q = encoder_quanta("cart-pendulum")
    steps = res["y_meas"] / q[None, :]
    assert np.max(np.abs(steps - np.round(steps))) < 1e-6  # whole encoder counts
    assert np.max(np.abs(res["y"] / q[None, :] - np.round(res["y"] / q[None, :]))) > 0.1
