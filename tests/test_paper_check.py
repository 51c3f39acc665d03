"""The paper audit: output contract, the agreement rule, and verdicts derived by hand."""

import json

import numpy as np
import pytest

from adaug.cli import main
from adaug.paper import STATED
from adaug.paper.audit import close, half_unit, paper_check

IDS = [f"P{i:02d}" for i in range(1, 23)]


@pytest.fixture(scope="module")
def claims():
    return {c.id: c for c in paper_check()}


@pytest.mark.slow  # adaug paper-check
def test_json_output_has_every_id(capsys):
    assert main(["paper-check", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [d["id"] for d in data] == IDS
    for d in data:
        assert set(d) >= {"id", "claim", "stated", "derived", "agrees", "evidence"}
        assert isinstance(d["agrees"], bool) and d["evidence"]


@pytest.mark.parametrize("value, half", [(0.0059, 5e-5), (16.0, 0.5), (27.7, 0.05),
                                         (10170.0, 5.0), (0.18, 0.005), (13.49, 0.005)])
def test_printed_precision(value, half):
    assert half_unit(value) == pytest.approx(half)


def test_agreement_rule_takes_the_looser_tolerance():
    assert close(16.0, 16.45)  # printed precision (0.5) looser than 2 %
    assert not close(16.0, 16.55)
    assert close(5159.0, 5159.0 * 1.019)  # 2 % looser than printed precision
    assert not close(5159.0, 5159.0 * 1.021)


def test_verdicts_worked_out_by_hand(claims):
    s = {k: v.value for k, v in STATED["torsional"].items()}
    # P01: K_vt/J3 with the printed J is 4.08, not the 40.46 of (28)
    assert s["K_vt"] / s["J"] < 0.2 * STATED["tf28"]["K_a"].value
    assert claims["P01"].agrees is False
    # P16: |dh/du|/2 = 40.46/2 = 20.23 > b = 13.49
    assert STATED["tf28"]["K_a"].value / 2 > STATED["tf30"]["K"].value
    assert claims["P16"].agrees is False
    # P17: 10170/2 = 5085 < 5159
    assert claims["P17"].agrees is True
    # P15: M/(M + m/4) < 2 for the stated M, m
    c = {k: v.value for k, v in STATED["cart"].items()}
    assert c["M"] / (c["M"] + c["m"] / 4) < 2
    assert claims["P15"].agrees is True
    # P20: sqrt(g/l_p) = 5.668 is a zero of (45)
    assert claims["P20"].agrees is True
    assert [5.668] == pytest.approx([np.sqrt(c["g"] / c["l_p"])], abs=1e-3)


def test_p10_finds_the_sign_of_c_c(claims):
    c = claims["P10"]
    assert c.agrees is False
    unstable = [re for re, _ in c.derived if re >= 0]
    assert len(unstable) == 1 and unstable[0] == pytest.approx(0.894, abs=2e-3)
    assert "wrong sign" in c.evidence


def test_p12_expression_differs_but_not_for_small_damping(claims):
    assert claims["P12"].agrees is False
    assert "c_m = 0.1" in claims["P12"].evidence
