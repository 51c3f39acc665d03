"""Synthesis, complete designs: the paper's three cases, a user's plant, the report."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest
import scipy.linalg as sla

from adaug.errors import DimensionError, UnknownNameError
from adaug.modeling.linear_normal_form import LinearNormalForm
from adaug.paper import design_for_case, design_report
from adaug.paper.designs import DESIGN_NUMBERS
from adaug.synthesis import (
    LinearController,
    LQGWeights,
    NNSettings,
    PoleRegion,
    augmented_design,
    design_text,
)
from adaug.synthesis.poles import spectrum_distance

PAPER_OBSERVER = {
    "torsional-bottom": [-46.2 + 46.2j, -46.2 - 46.2j],
    "torsional-middle": [-182.3 + 440.5j, -182.3 - 440.5j, -440.1 + 182.5j, -440.1 - 182.5j],
    "cart-pendulum": [-1.0, -99.9, -26.5 + 24.0j, -26.5 - 24.0j],
}


@pytest.mark.slow  # designs each paper case
@pytest.mark.parametrize("name,variant", [
    ("torsional-bottom", None), ("torsional-middle", None), ("cart-pendulum", None),
    ("cart-pendulum", "high-bandwidth")])
def test_case_designs_are_consistent(name, variant):
    d = design_for_case(name, variant)
    assert d.usable
    Ab = d.reference.Abar
    assert np.all(np.linalg.eigvals(Ab).real < 0)
    # P solves (16) for Abar, or with u_dc the Lyapunov equation of L (26)
    A = Ab if d.compensator is None else d.compensator.L
    assert A is d.A_error or np.array_equal(A, d.A_error)
    P = d.P
    assert np.linalg.eigvalsh(P).min() > 0
    assert np.linalg.norm(A.T @ P + P @ A + d.Q) <= 1e-10 * np.linalg.norm(A) * np.linalg.norm(P)
    assert d.lyapunov.relative_difference < 1e-5  # cvxpy/Clarabel against SciPy
    # Q = q_scale I in the coordinates of Q_coordinates: E^T Q E = q_scale |S^-1 E|^2
    rng = np.random.default_rng(0)
    S = d.coordinates
    E = rng.normal(size=S.shape[0])
    own = np.linalg.solve(S, E)
    assert E @ d.Q @ E == pytest.approx(d.q_scale * own @ d.Q_shape @ own, rel=1e-9)
    # the observer is designed in discrete time: exp(lambda T) of the paper's poles
    Ad = sla.expm(d.model.A * d.T)
    w = np.linalg.eigvals(Ad - d.observer.K @ d.C_meas)
    z = np.exp(np.asarray(PAPER_OBSERVER[name]) * d.T)
    assert spectrum_distance(w, z) < 1e-8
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
    for key in ("Abar_eigenvalues", "observer_eigenvalues_z", "P_eigenvalues",
                "observer_equivalent_eigenvalues", "q_scale", "q_scale_source",
                "sampled_adaptive_loop", "lyapunov_residual", "controller", "nn"):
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
    assert np.all(lmi.observer.equivalent_eigenvalues.real < -8.0)
    assert np.all(np.abs(lmi.observer.equivalent_eigenvalues) < 100.0)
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


def test_q_scale_and_coordinates_error_paths():
    from adaug.errors import ParameterError

    model = LinearNormalForm.from_transfer_function(control.tf([2.0], [1.0, 1.0, 0.0]))
    ctl = LinearController.lead(1.0, 10.0, 1.0)
    nn = NNSettings(n_hidden=2, delay=0.01)
    kw = dict(nn=nn, observer_poles=[-30.0, -31.0])
    for bad in (0.0, -1.0, float("nan"), "1"):
        with pytest.raises(ParameterError, match="q_scale must be a finite number > 0"):
            augmented_design(model, ctl, q_scale=bad, **kw)
    with pytest.raises(ParameterError, match=r"edge_fraction must be in \(0, 1\); found 1"):
        augmented_design(model, ctl, edge_fraction=1, **kw)
    with pytest.raises(UnknownNameError, match="unknown Q_coordinates 'physical'; use one of "
                                               "own, normal"):
        augmented_design(model, ctl, Q_coordinates="physical", q_scale=1.0, **kw)
    with pytest.raises(DimensionError, match=r"incompatible dimensions of Q; expected \(3, 3\) "
                                             r"but found \(2, 2\)"):
        augmented_design(model, ctl, Q=np.eye(2), q_scale=1.0, **kw)
    from adaug.errors import NormalFormError

    with pytest.raises(NormalFormError, match="T must be an invertible change of coordinates"):
        LinearNormalForm([0.0, -1.0], 2.0, np.zeros((0, 0)), np.zeros((0, 2)), np.zeros(0),
                         T=np.zeros((2, 2)))
    with pytest.raises(DimensionError, match="x_names given without T"):
        LinearNormalForm([0.0, -1.0], 2.0, np.zeros((0, 0)), np.zeros((0, 2)), np.zeros(0),
                         x_names=("a", "b"))
    with pytest.raises(DimensionError, match="controller's T must be an invertible"):
        LinearController([[-1.0]], [[1.0]], [1.0], [0.0], T=[[0.0]])


def test_default_q_scale_is_half_the_edge_and_says_so():
    from adaug.synthesis import adaptation_edge

    model = LinearNormalForm.from_transfer_function(control.tf([2.0], [1.0, 1.0, 0.0]))
    ctl = LinearController.lead(3.0, 10.0, 1.0)
    d = augmented_design(model, ctl, nn=NNSettings(n_hidden=3, delay=0.01),
                         observer_poles=[-30.0, -31.0])
    edge = adaptation_edge(d).edge
    assert d.q_scale == pytest.approx(0.5 * edge, rel=2e-3)
    assert d.q_scale_source.startswith("0.5 x the largest stable scale")
    given = augmented_design(model, ctl, nn=NNSettings(n_hidden=3, delay=0.01),
                             observer_poles=[-30.0, -31.0], q_scale=0.1)
    assert given.q_scale == 0.1 and given.q_scale_source == "given"
    np.testing.assert_allclose(given.P, d.P * 0.1 / d.q_scale, rtol=1e-10)  # P is linear in Q


def test_bottom_disk_u_dc_rule():
    """The bottom disk's u_dc (design table): the middle disk's LQG weights with the Kalman
    filter's disturbance along bbar at w_b = 100, the smallest decade at which the loop with the
    NN frozen is as damped on the identified plant (28) as on the model; variant 'no-u_dc'."""
    import dataclasses

    from adaug.paper import get_case
    from adaug.synthesis import adaptive_loop_matrix

    d = design_for_case("torsional-bottom")
    assert d.compensator is not None
    assert design_for_case("torsional-bottom", "no-u_dc").compensator is None
    w = DESIGN_NUMBERS["torsional-bottom"]["u_dc"].value
    middle = DESIGN_NUMBERS["torsional-middle"]["u_dc"].value
    assert dataclasses.replace(w, w_b=middle.w_b) == middle and w.w_b == 100.0
    phys = get_case("torsional-bottom").physics_linear

    def slowest(weights, plant):  # the loop with the NN's gain at zero: NN frozen, u_dc on
        dd = augmented_design(d.model, d.controller, nn=d.nn, observer="reduced-order",
                              observer_poles=PAPER_OBSERVER["torsional-bottom"], q_scale=1.0,
                              Q_coordinates="own", u_dc=weights, T=d.T)
        rho = np.abs(np.linalg.eigvals(adaptive_loop_matrix(dd, plant=plant, q_scale=1e-9)))
        return np.log(rho.max()) / d.T

    on_model = slowest(w, None)
    assert slowest(w, phys) == pytest.approx(on_model, rel=1e-3)  # w_b = 100: as damped
    assert slowest(dataclasses.replace(w, w_b=10.0), phys) > 0.5 * on_model  # far less
    assert slowest(dataclasses.replace(w, w_b=1.0), phys) > 0  # the flexible mode grows
