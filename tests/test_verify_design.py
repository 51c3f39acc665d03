"""adaug verify: design checks on designs built to pass and to fail, and the command."""

import json

import numpy as np
import pytest

from adaug.cli import main
from adaug.paper import STATED, design_for_case, get_case
from adaug.paper.verify import verify_case
from adaug.verify.design_checks import (
    design_checks,
    gamma1_tolerance,
    relative_degree_on_region,
)


def _by_name(checks):
    return {c.name: c for c in checks}


def test_as_printed_middle_controller_fails_the_hurwitz_check():
    checks = _by_name(design_checks(design_for_case("torsional-middle", "as-printed")))
    c = checks["Abar Hurwitz (9)"]
    assert c.status == "violated"
    assert c.numbers["max_real_part"] == pytest.approx(0.894, abs=2e-3)


@pytest.mark.slow  # designs a paper case
def test_corrected_middle_controller_passes_the_hurwitz_check():
    d = design_for_case("torsional-middle")
    checks = _by_name(design_checks(d))
    assert checks["Abar Hurwitz (9)"].holds
    # the slowest observer pole -182.3 +- 440.5i lies at |z| = exp(-182.3 T)
    c = checks["sampled reduced-order observer error dynamics stable"]
    # (pole placement puts z to about 1e-8)
    assert c.holds and c.margin == pytest.approx(1 - np.exp(-182.3 * d.T), rel=1e-7)


def test_relative_degree_region_matches_closed_form():
    case = get_case("cart-pendulum")
    s = {k: v.value for k, v in STATED["cart"].items()}
    th = case.region["theta"][1]
    # dh/du = a1/(M + m(1 - 3/4 cos^2 theta)) is smallest where cos^2 is smallest
    expect = s["a1"] / (s["M"] + s["m"] * (1 - 0.75 * np.cos(th) ** 2))
    r = relative_degree_on_region(case.truth_nf, case.region)
    assert r.holds and r.margin == pytest.approx(expect, rel=1e-5)


@pytest.mark.slow  # a frequency sweep of a paper case
def test_gamma1_tolerance_against_a_frequency_sweep():
    d = design_for_case("cart-pendulum")
    A, B = d.reference.Abar, d.reference.B_unmatched
    w = np.logspace(-3, 3, 20001)
    n = A.shape[0]
    peak = max(np.linalg.norm(np.linalg.solve(1j * wi * np.eye(n) - A, B), 2) for wi in w)
    g = gamma1_tolerance(d)
    assert g.holds
    assert g.numbers["gamma1_lmi"] == pytest.approx(1 / peak, rel=2e-3)


@pytest.mark.slow  # verify_design of the cart, scenarios included
def test_cart_design_passes_every_required_check():
    """Every required check, the cart's own experiments on its truth model at 1, 1.5 and 2
    times the adaptation gain among them (up to the NN's switch-off in regulation)."""
    checks = verify_case("cart-pendulum")
    assert checks.all_required_hold
    sim = checks.by_name()["design's scenarios on the plant (adaptive, gain x1, x1.5, x2)"]
    assert sim.status == "holds" and set(sim.numbers["runs"]["x1"]) == {"regulation",
                                                                      "square-wave"}
    info = {c.name.split(" (")[0]: c for c, req in checks if not req}
    assert info["minimum phase"].status == "violated"  # non-minimum phase, as the paper says
    # the Lyapunov estimate needs lambda_min(Q) > 2 ||P B|| gamma_1; with this design's P and
    # gamma_1 = 0.9 gamma_1,max from the bounded-real lemma it does not close
    d = design_for_case("cart-pendulum")
    ub = info["ultimate bound"]
    PB = np.linalg.norm(d.P @ d.B_error_unmatched, 2)
    lam_Q = np.linalg.eigvalsh(d.Q).min()
    assert 2 * PB * ub.numbers["gamma1"] > lam_Q
    assert ub.status == "inconclusive" and "too large" in ub.detail


@pytest.mark.slow  # adaug verify processes
def test_verify_command_exit_status_and_json(capsys):
    assert main(["verify", "cart-pendulum", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["all_required_hold"] is True
    assert all({"name", "status", "margin", "method", "required"} <= set(c) for c in d["checks"])
    # the bottom disk violates (17): |dh/du|/2 = 20.2 > b = 13.5, so the command fails
    assert main(["verify", "torsional-bottom"]) == 1
    out = capsys.readouterr().out
    assert "assumption 2" in out and "violated" in out


# ------------------------------------------------------------- sampled adaptive loop
@pytest.mark.slow  # verifies each paper case
@pytest.mark.parametrize("case", ["torsional-bottom", "torsional-middle", "cart-pendulum"])
def test_sampled_adaptive_loop_check_holds_with_the_edge_it_reports(case):
    from adaug.paper.designs import LINEAR_PHYSICS
    from adaug.synthesis import adaptation_edge, adaptive_loop_matrix

    d = design_for_case(case)
    checks = _by_name(c for c, _ in verify_case(case, d, simulate=False))
    model = checks["sampled adaptive loop (NN linearised) on the model"]
    truth = checks[f"sampled adaptive loop (NN linearised) on the {LINEAR_PHYSICS}"]
    for c, plant in ((model, None), (truth, get_case(case).physics_linear)):
        assert c.holds
        e = adaptation_edge(d, plant=plant)
        assert c.numbers["q_scale_edge"] == pytest.approx(e.edge, rel=2e-3)
        assert c.margin == pytest.approx(e.edge / d.q_scale - 1.0, rel=2e-3)
        # the spectral radius it reports is numpy's, to the enclosure's width
        rho = np.abs(np.linalg.eigvals(adaptive_loop_matrix(d, plant=plant))).max()
        assert c.numbers["spectral_radius"] == pytest.approx(rho, abs=1e-12)
    # the design's scale is half the smaller edge: margin 1 on the limiting plant
    assert min(model.margin, truth.margin) == pytest.approx(1.0, rel=5e-3)


def test_sampled_adaptive_loop_check_is_violated_past_the_edge():
    from adaug.synthesis import augmented_design
    from adaug.verify.design_checks import sampled_adaptive_loop

    d = design_for_case("cart-pendulum")
    edge = sampled_adaptive_loop(d).numbers["q_scale_edge"]
    t = d.observer.requested
    past = augmented_design(d.model, d.controller, d.C_meas, nn=d.nn, observer_poles=t,
                            Q_coordinates="normal", q_scale=1.5 * edge, T=d.T)
    c = sampled_adaptive_loop(past)
    assert c.status == "violated" and c.margin < 0
    assert "stable up to" in c.detail


def test_udc_that_destabilises_the_linear_physics_is_refused():
    """The bottom disk with the middle disk's u_dc weights: the loop with the NN frozen is
    unstable on the identified plant (28), so no scale of Q is stable there."""
    from adaug.errors import DesignInfeasible
    from adaug.paper import designs as dc
    from adaug.synthesis import augmented_design

    d = design_for_case("torsional-bottom")
    weights = dc.numbers("torsional-middle")["u_dc"].value
    with pytest.raises(DesignInfeasible, match=r"unstable at every scale of Q: unstable at "
                                               r"every q_scale .* on the plant"):
        augmented_design(d.model, d.controller, nn=d.nn, observer_poles=d.observer.requested,
                         u_dc=weights, T=d.T,
                         edge_plants={"plant": get_case("torsional-bottom").physics_linear})


def _cart_and_design():
    """A 1 kg cart pushed by a force (y'' = u / m) and a design on its exact model."""
    import sympy as sp

    from adaug.modeling import (
        LinearNormalForm,
        Parameter,
        ParameterSet,
        from_mechanical,
        normal_form,
    )
    from adaug.synthesis import LinearController, NNSettings, augmented_design

    x, v, a, u, m = sp.symbols("x v a u m")
    cart = from_mechanical(
        "cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - u], input=u, input_unit="N",
        q_units=("m",), outputs=[("x", x)], regulated="x",
        parameters=ParameterSet.of([Parameter(m, 1.0, "kg", "test")]))
    model = LinearNormalForm.from_normal_form(normal_form(cart))
    # observer poles -30, -31: with -10, -11 the controller's zero makes the reference model
    # overshoot 27 %, which the reference-model check refuses
    ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-30, -31])
    design = augmented_design(model, ctl, observer_poles=[-30 + 30j, -30 - 30j],
                              nn=NNSettings(n_hidden=3, n_u=1, n_y=2))
    return cart, design


OMEGA = {"x": (-1, 1), "v": (-5, 5), "u": (-10, 10)}


def test_verify_design_with_a_plant_but_no_region_says_the_assumptions_were_not_checked():
    from adaug.verify import verify_design

    cart, design = _cart_and_design()
    ver = verify_design(design, cart)
    c = ver.by_name()["assumptions not checked (no region Omega)"]
    assert c.status == "inconclusive"
    assert ver.failed == ("assumptions not checked (no region Omega)",)
    assert "region=" in ver.advice[ver.checks.index(c)]
    # the plant's linearisation is one of the plants the sampled adaptive loop is checked on
    assert "sampled adaptive loop (NN linearised) on the cart linearised at the origin" \
        in ver.by_name()


@pytest.mark.parametrize("mass", [0.6, 0.4])
def test_condition_17_margin_on_a_lighter_cart_is_one_minus_half_the_gain_ratio(mass):
    """dh/du = 1/m against the model's b = 1: condition (17) margin 1 - (1/m)/2."""
    from adaug.verify import verify_design

    cart, design = _cart_and_design()
    ver = verify_design(design, cart.with_values(m=mass), region=OMEGA)
    a2 = ver.by_name()["assumption 2 (condition (17))"]
    assert a2.margin == pytest.approx(1 - 0.5 / mass, abs=1e-9)
    assert a2.holds == (1 - 0.5 / mass > 0)
    doc = ver.to_json()
    json.dumps(doc, allow_nan=False)
    entry = next(e for e in doc["checks"] if e["name"] == a2.name)
    assert (entry["advice"] == "") == a2.holds
    assert ("condition (17) fails" in ver.text()) == (not a2.holds)


def test_verification_rejects_advice_of_the_wrong_length():
    from adaug.verify import CheckResult, Verification

    c = CheckResult("Abar Hurwitz (9)", "holds", margin=1.0)
    with pytest.raises(ValueError, match="one entry per check"):
        Verification("x", checks=(c,), required=(True,), advice=("a", "b"))
