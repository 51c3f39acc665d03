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


# ------------------------------------------------------------------ adaptation sign
def _dc_gains_by_hand(design):
    """The two DC gains from their definition, with SciPy's LU (independent of the check)."""
    import scipy.linalg as sla

    ref, obs = design.reference, design.observer
    b = np.asarray(ref.bbar, dtype=float).reshape(-1)
    E = -sla.lu_solve(sla.lu_factor(ref.Abar), b)
    m = obs.error_matrix.shape[0]
    E_hat = E.copy()
    E_hat[:m] += sla.lu_solve(sla.lu_factor(obs.error_matrix), b[:m])
    Pb = design.P @ b
    return E @ Pb, E_hat @ Pb


@pytest.mark.parametrize("case, status", [("torsional-bottom", "holds"),
                                          ("torsional-middle", "violated"),
                                          ("cart-pendulum", "holds")])
def test_adaptation_sign_check(case, status):
    from adaug.verify.design_checks import adaptation_sign

    d = design_for_case(case)
    c = adaptation_sign(d)
    true, seen = _dc_gains_by_hand(d)
    assert c.status == status
    assert c.numbers["true_dc_gain"] == pytest.approx(true, rel=1e-9)
    assert c.numbers["observed_dc_gain"] == pytest.approx(seen, rel=1e-9)
    assert c.numbers["true_dc_gain"] > 0  # E^T Q E / 2 by (16)
    if status == "violated":
        assert "integrates the wrong way" in c.detail and "sign_preserving_weight" in c.detail


def test_sign_preserving_weight_repairs_the_middle_disk_sign():
    from adaug.synthesis import adaptation_dc_gain, augmented_design, cases, sign_preserving_weight
    from adaug.verify.design_checks import adaptation_sign

    d = design_for_case("torsional-middle")
    Q = sign_preserving_weight(d.reference, d.observer, ratio=0.5)
    assert np.allclose(Q, Q.T) and np.linalg.eigvalsh(Q).min() > 0
    t = cases.numbers("torsional-middle")
    d2 = augmented_design(d.model, d.controller, d.C_meas, nn=d.nn, observer="reduced-order",
                          observer_poles=t["observer_poles"].value, Q=Q, T=d.T, name="m")
    assert np.linalg.norm(d2.P, 2) == pytest.approx(1.0, rel=1e-9)
    true, seen = adaptation_dc_gain(d2)
    assert seen >= 0.5 * true * (1 - 1e-6) and adaptation_sign(d2).holds


def test_sign_preserving_weight_errors():
    from adaug.errors import DesignInfeasible, NotHurwitzError
    from adaug.synthesis import sign_preserving_weight

    d = design_for_case("torsional-middle")
    with pytest.raises(DesignInfeasible, match="no weight Q of .16. keeps the observed DC gain"
                                               ".*move the observer poles or lower ratio"):
        sign_preserving_weight(d.reference, d.observer, ratio=1.0)
    bad = design_for_case("torsional-middle", "as-printed")
    with pytest.raises(NotHurwitzError, match="Abar is not Hurwitz"):
        sign_preserving_weight(bad.reference, bad.observer)
    with pytest.raises(ValueError, match=r"ratio must be in \(0, 1\]"):
        sign_preserving_weight(d.reference, d.observer, ratio=0.0)
