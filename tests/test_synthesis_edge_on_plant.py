"""The default adaptation gain on a plant that differs from its model (issue 24, points 1-2).

A two-mass drive measured at the motor with a light, barely damped shaft: its rigid-body
model (the design's) puts the edge of the sampled adaptive loop about ten times higher than
the plant's own linearisation does. With ``plant=`` the default ``q_scale`` is half the edge
on the plant's linearisation; simulations of the frictionless physics (the plant is linear
then) stay bounded below that edge and diverge above it.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from adaug import (
    LinearController,
    LinearNormalForm,
    NNSettings,
    augmented_design,
    linearize,
    rigid_body_model,
)
from adaug.sim import simulate_design
from adaug.synthesis import adaptation_edge

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "two_mass_drive.py"


@pytest.fixture(scope="module")
def flexible():
    spec = importlib.util.spec_from_file_location("two_mass_drive", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    # load inertia 3x the example's, shaft damping a tenth: a resonance the model leaves out
    plant = mod.plant().with_values(J_l=0.006, c_s=2e-4, f_c=0.0)
    model = LinearNormalForm.from_transfer_function(
        rigid_body_model(linearize(plant).transfer_function()))
    ctl = LinearController.pole_placement(model, model.C, [-3 + 2j, -3 - 2j], [-15, -16])
    kw = dict(observer_poles=[-40 + 40j, -40 - 40j],
              nn=NNSettings(n_hidden=5, n_u=2, n_y=3, gamma_M=0.5, gamma_N=0.5, k=1.0))
    return plant, model, ctl, kw


def test_default_gain_comes_from_the_smaller_edge(flexible):
    plant, model, ctl, kw = flexible
    on_model = augmented_design(model, ctl, **kw)
    on_plant = augmented_design(model, ctl, plant=plant, **kw)
    lin = linearize(plant)
    e_model = adaptation_edge(on_model)
    e_plant = adaptation_edge(on_model, plant=lin)
    # the model's edge is many times the plant's (measured 10.8x)
    assert e_model.edge > 5 * e_plant.edge
    # the model-only default sits past the plant's edge: unstable there
    assert not adaptation_edge(on_model, plant=lin).stable
    # with plant=: half the edge on the plant, a gain margin of 2 there
    assert on_plant.q_scale == pytest.approx(0.5 * e_plant.edge, rel=2e-3)
    assert adaptation_edge(on_plant, plant=lin).margin == pytest.approx(2.0, rel=2e-3)
    assert "linearised at the origin" in on_plant.q_scale_source


@pytest.mark.parametrize("fraction, diverges", [(0.5, False), (3.0, True)])
def test_simulation_crosses_the_edge_where_the_plant_linearisation_says(flexible, fraction,
                                                                         diverges):
    """The linearised loop's slowest mode decays at 0.12 1/s at half the edge and grows at
    0.46 1/s at three times it (spectral radii 0.99988 and 1.00046 per 1 ms sample): over
    40 s the first run's error shrinks, the second leaves 10 x the command."""
    plant, model, ctl, kw = flexible
    edge = adaptation_edge(augmented_design(model, ctl, **kw), plant=linearize(plant)).edge
    d = augmented_design(model, ctl, q_scale=fraction * edge, **kw)
    res = simulate_design(d, plant, t_final=40.0, y_c=0.5, bounds={"theta_m": 5.0})
    assert res.diverged is diverges
    if not diverges:
        t = res.t
        e = np.abs(np.asarray(res["y"]).reshape(-1)
                   - np.asarray(res["y_l"]).reshape(len(t), -1)[:, 0])
        assert e[(t > 30)].max() < 0.5 * e[(t > 10) & (t < 20)].max()


def test_gamma_and_q_scale_edges_agree_at_the_design_leak(flexible):
    """Issue 24, point 1: to first order the loop gain is Gamma_M q_scale and the leak
    Gamma_M k. Scaling Gamma_M and Gamma_N by f with k / f (the leak kept) crosses the edge
    at the same f as q_scale does: the reported Gamma_M edge at the design's leak is that
    point, while with k fixed the leak grows and Gamma_M's own edge lies far above."""
    import dataclasses

    from adaug.synthesis import adaptive_loop_matrix
    from adaug.verify import sampled_adaptive_loop

    plant, model, ctl, kw = flexible
    d = augmented_design(model, ctl, plant=plant, **kw)
    chk = sampled_adaptive_loop(d)
    g_edge = chk.numbers["gamma_M_edge_at_the_design_leak"]
    f = g_edge / d.nn.gamma_M
    assert f == pytest.approx(chk.numbers["q_scale_edge"] / d.q_scale, rel=1e-12)

    def rho(factor):
        nn = dataclasses.replace(d.nn, gamma_M=d.nn.gamma_M * factor,
                                 gamma_N=d.nn.gamma_N * factor, k=d.nn.k / factor)
        A = adaptive_loop_matrix(dataclasses.replace(d, nn=nn))
        return np.abs(np.linalg.eigvals(A)).max()

    assert rho(0.99 * f) < 1.0 < rho(1.01 * f)
    assert chk.numbers["gamma_M_edge"] > 2 * g_edge
