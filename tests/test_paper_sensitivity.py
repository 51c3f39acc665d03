"""The claims' ranges over the design neighbourhood (adaug.paper.sensitivity)."""

import dataclasses
import math

import numpy as np
import pytest

from adaug.errors import ParameterError
from adaug.paper import CHOICES, design_for_case, get_case, get_scenario
from adaug.paper.designs import DESIGN_NUMBERS, nn_settings
from adaug.paper.faults import simulate_faults, simulate_faults_group
from adaug.paper.scenarios import ExperimentClaim, check_ordering, run_scenario
from adaug.paper.sensitivity import (
    FIXED,
    ClaimRange,
    claim_range,
    neighbourhood,
    point_metrics,
    scenario_ranges,
)
from adaug.synthesis import augmented_design

CASE = "torsional-bottom"
S = CHOICES["sensitivity"]


def test_the_neighbourhood_is_the_stated_one():
    pts = neighbourhood(CASE)
    g, o = S["gamma_M"].value, S["observer"].value
    assert [p.gains for p in pts[:4]] == [(1 - g, 1, 1), (1 + g, 1, 1), (0.8, 0.8, 1.25),
                                         (1.2, 1.2, 1 / 1.2)]
    assert [p.observer_scale for p in pts[4:6]] == [1 - o, 1 + o]
    draws = pts[6:]
    assert len(draws) == S["truth_draws"].value
    params = get_case(CASE).truth.parameters
    for p in draws:
        assert set(p.truth) == set(params) - set(FIXED)
        for name, v in p.truth.items():
            f = v / params[name].value
            s = S["friction"].value if name.startswith(("f_", "v_")) or name == "B" else (
                S["mechanical"].value)
            assert 1 - s <= f <= 1 + s
    # the draws differ from one another and are reproducible
    assert draws[0].truth != draws[1].truth
    assert [p.truth for p in neighbourhood(CASE)[6:]] == [p.truth for p in draws]
    # a point changes only the runs it can change
    assert pts[0].changes("adaptive") and not pts[0].changes("nn-frozen")
    assert pts[4].changes("nn-frozen") and not pts[4].changes("linear")
    assert draws[0].changes("linear") and draws[0].changes("open")


def test_a_q_scale_point_is_the_design_at_that_q_scale():
    """P is linear in q_scale and enters (22) only through w = E_hat^T P bbar, so the law with
    Gamma x f and k / f is the design at q_scale x f: the same run, to rounding."""
    scn = dataclasses.replace(get_scenario(CASE, "tracking"), t_final=3.0)
    d = design_for_case(CASE)
    f = 1.2
    t = DESIGN_NUMBERS[CASE]
    at_q = augmented_design(d.model, d.controller, nn=nn_settings(CASE),
                            observer="reduced-order", observer_poles=t["observer_poles"].value,
                            Q=t["Q_shape"].value, Q_coordinates=t["Q_coordinates"].value,
                            q_scale=f * d.q_scale, u_dc=t["u_dc"].value, T=d.T)
    np.testing.assert_allclose(at_q.P, f * d.P, rtol=1e-10)
    nn = d.nn
    by_gains = simulate_faults_group(CASE, scn, ("quantisation",), [(None, None)],
                                     gains=[(f * nn.gamma_M, f * nn.gamma_N, nn.k / f)])[0]
    by_design = simulate_faults(CASE, scn, ("quantisation",), design=at_q)
    nominal = simulate_faults(CASE, scn, ("quantisation",))
    u = np.asarray(by_gains["u"])
    np.testing.assert_allclose(u, np.asarray(by_design["u"]), rtol=0, atol=1e-9)
    assert np.max(np.abs(u - np.asarray(nominal["u"]))) > 1e-4  # and it is another run
    with pytest.raises(ParameterError, match="Gamma_M and Gamma_N > 0"):
        simulate_faults_group(CASE, scn, (), [(None, None)], gains=[(0.0, 1.0, 1.0)])
    with pytest.raises(ParameterError, match="one entry per run"):
        simulate_faults_group(CASE, scn, (), [(None, None)], gains=[None, None])


def _claim(value, passed):
    return ExperimentClaim("Fig. X: a ratio", value, "<= 0.25", passed)


def test_claim_range_verdicts_and_worst_end():
    holds = claim_range("c / s", _claim(0.1, True), {"a": _claim(0.2, True),
                                                     "b": _claim(0.05, True)}, "<=")
    assert (holds.low, holds.high, holds.worst, holds.verdict) == (0.05, 0.2, 0.2, "holds")
    fragile = claim_range("c / s", _claim(0.1, True), {"a": _claim(0.3, False),
                                                       "b": _claim(math.nan, False)}, "<=")
    assert fragile.verdict == "fragile" and fragile.failing == ("a", "b")
    assert (fragile.low, fragile.high) == (0.1, 0.3)  # the non-finite value is not a bound
    fails = claim_range("c / s", _claim(0.3, False), {"a": _claim(0.1, True)}, ">=")
    assert fails.verdict == "fails" and fails.worst == 0.1 and fails.points == 2
    assert ClaimRange(**{**fails.__dict__}).to_json()["verdict"] == "fails"


@pytest.mark.slow  # a scenario at every point of the neighbourhood
def test_ranges_of_a_short_scenario():
    # the first level of Fig. 4 (10 s): every claim measured at all 11 points
    scn = dataclasses.replace(get_scenario(CASE, "tracking"), t_final=10.0)
    sr = run_scenario(scn)
    at = point_metrics(scn, sr.metrics)
    assert set(at) == {p.name for p in neighbourhood(CASE)}
    # the linear run changes only at the truth draws
    for name, m in at.items():
        same = m["linear"] is sr.metrics["linear"]
        assert same == (not name.startswith("truth"))
    ranges = scenario_ranges(scn, sr.metrics, at)
    assert [r.claim for r in ranges] == [c.claim for c in sr.claims]
    for r, c in zip(ranges, sr.claims, strict=True):
        assert r.nominal == c.measured and r.points == 11 and r.low <= r.nominal <= r.high
    fig4 = ranges[0]
    assert fig4.high > 1.2 * fig4.low  # the ratio moves with the design's free choices
    # the q_scale point at 0.6 of the edge: its Fig. 4 value is that of its own metrics
    m = at["q_scale at 0.6 of the edge"]
    assert m["adaptive"]["rms_error"] != sr.metrics["adaptive"]["rms_error"]


def test_ordering_of_figs_5_and_8():
    def mets(lin, ad):
        return {"linear": {"rms_y": lin}, "adaptive": {"rms_y": ad}}

    ok = check_ordering({("torsional-bottom", "disturbance"): mets(10.0, 1.0),
                         ("torsional-middle", "disturbance"): mets(10.0, 2.0)})
    assert ok.passed and ok.measured == pytest.approx(0.5) and ok.required == "< 1"
    rev = check_ordering({("torsional-bottom", "disturbance"): mets(10.0, 2.0),
                          ("torsional-middle", "disturbance"): mets(10.0, 1.0)})
    assert not rev.passed and "reversed" in rev.reason
    assert check_ordering({("torsional-bottom", "disturbance"): mets(1.0, 1.0)}) is None


def test_the_claims_table_without_ranges_and_the_quick_flag():
    from adaug.cli import build_parser
    from adaug.paper.scenarios import claims_markdown

    rows = [("c / s", _claim(0.1, True), None), ("c / s", _claim(0.3, False), None)]
    md = "\n".join(claims_markdown(rows, False))
    assert "1 of 2 claims" in md and "not measured: --quick" in md and "range" not in md
    assert "| c / s | Fig. X: a ratio | <= 0.25 | 0.3 | **fails** |" in md
    r = claim_range("c / s", _claim(0.1, True), {"truth 1": _claim(0.3, False)}, "<=")
    md = "\n".join(claims_markdown([("c / s", _claim(0.1, True), r)], True))
    assert "| 0.1 to 0.3 | **fragile** | fails at: truth 1 |" in md
    assert build_parser().parse_args(["reproduce", "--quick"]).quick
    assert not build_parser().parse_args(["reproduce"]).quick


def test_an_observer_scale_that_is_no_positive_number_is_refused():
    for bad in (0.0, -1.1, float("nan"), "1.1"):
        with pytest.raises(ParameterError, match=r"observer_scale must be a finite number > 0"):
            design_for_case(CASE, observer_scale=bad)
