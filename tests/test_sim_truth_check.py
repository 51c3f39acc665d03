"""The edge confirmed on the truth (issue 24, point 1): a design whose linearised checks all
hold can still diverge on its own scenarios; PlantSetup.verify must then refuse it.

The plant: a 0.5 kg stage on a hardening flexure, ``m x'' + c x' + k1 x + k3 x^3 = k_f u``,
modelled by its linearisation at rest. At 15 mm of stroke the cubic term makes the flexure
7.75 times stiffer than at rest (``k1 + 3 k3 x^2 = 3875`` against 500 N/m), which the
linearisation at the origin, on which the adaptive loop's edge is computed, does not see.
"""

import dataclasses

import pytest

from adaug.sim.truth_check import scaled_gain, truth_edge_check


@pytest.fixture(scope="module")
def setup(hardening_stage):
    return hardening_stage  # tests/conftest.py


def test_scaled_gain_is_the_q_scale_of_the_adaptation_signal(setup):
    d = scaled_gain(setup.design, 2.0)
    assert d.nn.gamma_M * d.nn.k == pytest.approx(setup.design.nn.gamma_M * setup.design.nn.k)
    assert d.nn.gamma_M == 2.0 * setup.design.nn.gamma_M
    assert d.nn.gamma_N == 2.0 * setup.design.nn.gamma_N


def test_default_design_holds_and_reports_where_it_diverges(setup):
    runs = {n: setup.scenario(n) for n in setup.scenario_names}
    chk = truth_edge_check(setup.design, setup.plant, runs, region=setup.region)
    assert chk.status in ("holds", "inconclusive")
    assert chk.numbers["runs"]["x1"] == {n: None for n in runs}
    assert chk.numbers["command_amplitude"] == pytest.approx(0.015)
    assert "0.015 of the regulated output's range (-0.025, 0.025)" in chk.detail


@pytest.mark.slow  # runs the scenarios at three gains
def test_a_design_whose_scenarios_diverge_does_not_verify(setup):
    """Gamma_M = Gamma_N = 7: below the linearised loop's Gamma_M edge (8.2) on the model,
    so every linearised check holds; on the hardening plant the runs diverge within 1 s."""
    nn = dataclasses.replace(setup.design.nn, gamma_M=7.0, gamma_N=7.0)
    hot = dataclasses.replace(setup, design=dataclasses.replace(setup.design, nn=nn))
    linear_only = hot.verify(simulate=False)
    assert linear_only.all_required_hold
    ver = hot.verify()
    assert not ver.all_required_hold
    i = next(k for k, c in enumerate(ver.checks)
             if c.name.startswith("design's scenarios on the plant"))
    chk = ver.checks[i]
    assert chk.status == "violated" and ver.required[i]
    t = chk.numbers["runs"]["x1"]["wide"]
    assert t is not None and t < 2.0
    assert "diverge at its gain" in chk.detail


@pytest.mark.slow  # runs the scenarios
def test_amplitude_check_scales_the_command_to_the_region_edge(setup):
    """The stairs reach 15 mm; the region's edge is 25 mm, where the flexure's tangent
    stiffness k1 + 3 k3 x^2 is 19.75 times its value at rest: the design loses the loop there
    (measured), which the informational check reports with the scale 25/15."""
    from adaug.sim.truth_check import amplitude_check

    runs = {n: setup.scenario(n) for n in setup.scenario_names}
    chk = amplitude_check(setup.design, setup.plant, runs, setup.region)
    assert chk.numbers["amplitude"] == pytest.approx(0.025)
    assert chk.numbers["runs"]["wide"]["scale"] == pytest.approx(0.025 / 0.015)
    assert chk.status == "violated" and "leave their bounds" in chk.detail
    ver = setup.verify()
    i = [c.name for c in ver.checks].index(chk.name)
    assert not ver.required[i]  # informational: the linear controller's own kick can leave


def test_amplitude_check_holds_for_the_two_mass_example():
    from pathlib import Path

    from adaug.plant_file import load_setup
    from adaug.sim.truth_check import amplitude_check

    ex = Path(__file__).resolve().parents[1] / "examples" / "two_mass_drive.py"
    st = load_setup(f"{ex}:setup")
    chk = amplitude_check(st.design, st.plant, {"step": st.scenario("step")}, st.region)
    assert chk.status == "holds" and chk.numbers["runs"]["step"]["scale"] == pytest.approx(2.0)
    assert chk.numbers["runs"]["step"]["diverged_at"] is None
