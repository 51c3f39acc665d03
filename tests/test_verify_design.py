"""adaug verify: design checks on designs built to pass and to fail, and the command."""

import json

import numpy as np
import pytest

from adaug.cli import main
from adaug.modeling.cases import STATED, get_case
from adaug.synthesis.design import design_for_case
from adaug.verify.design_checks import (
    all_required_hold,
    design_checks,
    gamma1_tolerance,
    relative_degree_on_region,
    verify_case,
)


def _by_name(checks):
    return {c.name: c for c in checks}


def test_as_printed_middle_controller_fails_the_hurwitz_check():
    checks = _by_name(design_checks(design_for_case("torsional-middle", "as-printed")))
    c = checks["Abar Hurwitz (9)"]
    assert c.status == "violated"
    assert c.numbers["max_real_part"] == pytest.approx(0.894, abs=2e-3)


def test_corrected_middle_controller_passes_the_hurwitz_check():
    checks = _by_name(design_checks(design_for_case("torsional-middle")))
    assert checks["Abar Hurwitz (9)"].holds
    assert checks["reduced-order observer error dynamics stable"].margin == pytest.approx(182.3)


def test_relative_degree_region_matches_closed_form():
    case = get_case("cart-pendulum")
    s = {k: v.value for k, v in STATED["cart"].items()}
    th = case.region["theta"][1]
    # dh/du = a1/(M + m(1 - 3/4 cos^2 theta)) is smallest where cos^2 is smallest
    expect = s["a1"] / (s["M"] + s["m"] * (1 - 0.75 * np.cos(th) ** 2))
    r = relative_degree_on_region(case)
    assert r.holds and r.margin == pytest.approx(expect, rel=1e-5)


def test_gamma1_tolerance_against_a_frequency_sweep():
    d = design_for_case("cart-pendulum")
    A, B = d.reference.Abar, d.reference.B_unmatched
    w = np.logspace(-3, 3, 20001)
    n = A.shape[0]
    peak = max(np.linalg.norm(np.linalg.solve(1j * wi * np.eye(n) - A, B), 2) for wi in w)
    g = gamma1_tolerance(d)
    assert g.holds
    assert g.numbers["gamma1_lmi"] == pytest.approx(1 / peak, rel=2e-3)


def test_cart_design_passes_every_required_check():
    checks = verify_case("cart-pendulum")
    assert all_required_hold(checks)
    info = {c.name.split(" (")[0]: c for c, req in checks if not req}
    assert info["minimum phase"].status == "violated"  # non-minimum phase, as the paper says
    # the Lyapunov estimate needs lambda_min(Q) > 2 ||P B|| gamma_1; with this design's P and
    # gamma_1 = 0.9 gamma_1,max from the bounded-real lemma it does not close
    d = design_for_case("cart-pendulum")
    ub = info["ultimate bound"]
    PB = np.linalg.norm(d.P @ d.reference.B_unmatched, 2)
    lam_Q = np.linalg.eigvalsh(d.Q).min()
    assert 2 * PB * ub.numbers["gamma1"] > lam_Q
    assert ub.status == "inconclusive" and "too large" in ub.detail


def test_verify_command_exit_status_and_json(capsys):
    assert main(["verify", "cart-pendulum", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["all_required_hold"] is True
    assert all({"name", "status", "margin", "method", "required"} <= set(c) for c in d["checks"])
    # the bottom disk violates (17): |dh/du|/2 = 20.2 > b = 13.5, so the command fails
    assert main(["verify", "torsional-bottom"]) == 1
    out = capsys.readouterr().out
    assert "assumption 2" in out and "violated" in out
