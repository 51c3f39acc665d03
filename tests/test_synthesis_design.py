"""Synthesis, complete designs: the paper's three cases, a user's plant, the report."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from adaug.errors import DimensionError, UnknownNameError
from adaug.modeling.linear_normal_form import LinearNormalForm
from adaug.synthesis import (
    DESIGN_NUMBERS,
    LinearController,
    LQGWeights,
    NNSettings,
    PoleRegion,
    augmented_design,
    design_for_case,
    design_report,
    design_text,
)
from adaug.synthesis.poles import spectrum_distance

PAPER_OBSERVER = {
    "torsional-bottom": [-46.2 + 46.2j, -46.2 - 46.2j],
    "torsional-middle": [-182.3 + 440.5j, -182.3 - 440.5j, -440.1 + 182.5j, -440.1 - 182.5j],
    "cart-pendulum": [-1.0, -99.9, -26.5 + 24.0j, -26.5 - 24.0j],
}


@pytest.mark.parametrize("name,variant", [
    ("torsional-bottom", None), ("torsional-middle", None), ("cart-pendulum", None),
    ("cart-pendulum", "high-bandwidth")])
def test_case_designs_are_consistent(name, variant):
    d = design_for_case(name, variant)
    assert d.usable
    Ab = d.reference.Abar
    assert np.all(np.linalg.eigvals(Ab).real < 0)
    P = d.P
    assert np.linalg.eigvalsh(P).min() > 0
    assert np.linalg.norm(Ab.T @ P + P @ Ab + d.Q) <= 1e-12 * np.linalg.norm(Ab) * np.linalg.norm(P)
    w = np.linalg.eigvals(d.model.A - d.observer.K @ d.C_meas)
    assert spectrum_distance(w, PAPER_OBSERVER[name]) < 1e-8 * 500
    assert d.nn.delay_steps(d.T) >= 1
    if d.compensator is not None:
        assert np.all(np.linalg.eigvals(d.compensator.L).real < 0)
    assert abs(d.reference.dc_gain() - 1.0) < 1e-9


def test_paper_nn_numbers():
    b = design_for_case("torsional-bottom").nn
    assert (b.n_hidden, b.n_y, b.n_u, b.gamma_M, b.gamma_N, b.k) == (5, 5, 3, 0.5, 0.5, 1.3)
    p = design_for_case("cart-pendulum")
    assert (p.nn.n_hidden, p.nn.n_eta, p.nn.gamma_M, p.nn.k, p.nn.delay) == (6, 5, 150, 1.2,
                                                                              0.01)
    assert p.compensator is None  # u_dc = 0


def test_every_design_number_has_a_source():
    for case, table in DESIGN_NUMBERS.items():
        for key, num in table.items():
            assert num.source, (case, key)
            assert num.source.startswith("chosen:") or "eq." in num.source or \
                "text" in num.source, (case, key, num.source)


def test_as_printed_middle_is_reported_not_refused():
    d = design_for_case("torsional-middle", "as-printed")
    assert not d.usable and d.P is None
    rep = design_report("torsional-middle", "as-printed")
    unstable = [complex(a, b) for a, b in rep["Abar_unstable_eigenvalues"]]
    assert len(unstable) == 1 and 0.5 < unstable[0].real < 1.5 and unstable[0].imag == 0
    assert "NOT Hurwitz" in design_text(rep)


@pytest.mark.parametrize("name", ["torsional-bottom", "torsional-middle", "cart-pendulum"])
def test_report_keys_and_json(name):
    rep = design_report(name)
    json.dumps(rep)
    for key in ("Abar_eigenvalues", "observer_eigenvalues", "P_eigenvalues",
                "lyapunov_residual", "controller", "nn"):
        assert key in rep
    assert set(rep["controller"]) >= {"A_c", "b_c", "c_c", "d_c"}
    assert all(len(pair) == 2 for pair in rep["Abar_eigenvalues"])
    assert rep["lyapunov_residual"] < 1e-12
    assert rep["nn"]["n_hidden"] == DESIGN_NUMBERS[name]["nn_hidden"].value
    text = design_text(rep)
    assert "Abar eigenvalues" in text and "observer" in text


def test_user_plant_and_python_control_controller():
    """A user's DC motor 2/(s (s + 1)) with a lead written as a python-control TF."""
    model = LinearNormalForm.from_transfer_function(control.tf([2.0], [1.0, 1.0, 0.0]))
    lead = control.tf([3.0, 3.0], [1.0, 10.0])  # e -> u
    ctl = LinearController.from_control(lead)
    nn = NNSettings(n_hidden=4, delay=0.005, n_u=1, n_y=3, gamma_M=1.0, gamma_N=1.0, k=0.5)
    d = augmented_design(model, ctl, nn=nn, observer_poles=[-30.0, -31.0],
                         u_dc=LQGWeights(q_y=10.0, q_E=1e-3, r=1.0, w_b=1.0, w_E=1e-3, v=1e-2))
    # closed loop of the model with the lead, independently: 1 + 2 (3 s + 3)/(s (s + 1)(s + 10))
    char = np.polyadd(np.polymul([1.0, 1.0, 0.0], [1.0, 10.0]), [6.0, 6.0])
    assert spectrum_distance(d.reference.eigenvalues, np.roots(char)) < 1e-9
    assert d.usable and d.compensator is not None
    lmi = augmented_design(model, ctl, nn=nn, observer_region=PoleRegion(alpha=8.0,
                                                                          radius=100.0))
    assert np.all(lmi.observer.eigenvalues.real < -8.0)
    assert np.all(np.abs(lmi.observer.eigenvalues) < 100.0)
    full = augmented_design(model, ctl, nn=nn, observer="full-order",
                            observer_poles=[-20.0, -21.0, -22.0])
    assert full.observer.K.shape == (3, 2)


def test_design_error_paths():
    with pytest.raises(UnknownNameError, match="unknown variant 'fast'"):
        design_for_case("torsional-bottom", "fast")
    with pytest.raises(UnknownNameError, match="unknown design case 'crane'"):
        design_for_case("crane")
    model = LinearNormalForm.from_transfer_function(control.tf([2.0], [1.0, 1.0, 0.0]))
    ctl = LinearController.lead(1.0, 10.0, 1.0)
    with pytest.raises(DimensionError, match="integer multiple of the sample time"):
        augmented_design(model, ctl, nn=NNSettings(n_hidden=2, delay=0.0105),
                         observer_poles=[-30.0, -31.0])
    with pytest.raises(DimensionError, match=r"nn.outputs \(1,\) refer to measured outputs"):
        augmented_design(model, ctl, nn=NNSettings(n_hidden=2, outputs=(1,)),
                         observer_poles=[-30.0, -31.0])
    with pytest.raises(UnknownNameError, match="unknown observer 'kalman'"):
        augmented_design(model, ctl, nn=NNSettings(n_hidden=2), observer="kalman",
                         observer_poles=[-30.0, -31.0])
