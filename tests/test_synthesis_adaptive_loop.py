"""The sampled adaptive loop with the NN linearised: its matrix, and its edge against simulation.

The loop matrix is assembled in NumPy from the design's sampled matrices; it is checked against
the Jacobian of the compiled controller (CasADi) closed around the sampled plant, and its
stability edge (the largest stable scale of Q) against simulations of the nonlinear adaptive
controller on the same linear plant, on both sides of the edge.
"""

import math

import casadi
import numpy as np
import pytest

from adaug.errors import ParameterError
from adaug.modeling import LinearNormalForm, LinearSystem, SymbolicPlant
from adaug.paper import design_for_case
from adaug.paper import designs as design_cases
from adaug.sim.augmented import controller_function, sampled_controller
from adaug.sim.design_loop import design_simulator
from adaug.synthesis import (
    LinearController,
    NNSettings,
    adaptation_edge,
    adaptive_loop_matrix,
    augmented_design,
    zoh,
)

CASES = ("torsional-bottom", "torsional-middle", "cart-pendulum")
#: the prediction must hold this far from the edge on each side
BELOW, ABOVE = 0.8, 1.25


def linear_plant(A, b, C, name="linear") -> SymbolicPlant:
    """``x' = A x + b u``, ``y = C x`` as a SymbolicPlant (numbers, no parameters)."""
    n, p = A.shape[0], C.shape[0]
    return LinearSystem(A, np.reshape(b, (n, 1)), C, np.zeros((p, 1)),
                        tuple(f"x{i}" for i in range(n)), ("u",),
                        tuple(f"y{i}" for i in range(p))).to_plant(name)


def _with_scale(d, q):
    return augmented_design(d.model, d.controller, d.C_meas, nn=d.nn,
                            observer_poles=d.observer.requested, Q=d.Q_shape,
                            Q_coordinates=d.Q_coordinates, q_scale=q,
                            u_dc=None if d.compensator is None else d.compensator.weights,
                            T=d.T, observer=d.observer.kind)


@pytest.mark.parametrize("name", CASES)
def test_loop_matrix_equals_the_jacobian_of_the_compiled_controller(name):
    """Eigenvalues of the NumPy loop = those of the CasADi controller's Jacobian closed around
    the sampled model, but for the inner weights N (leak 1 - T Gamma_N k) and the delay
    buffers (0), which the linearised loop leaves out because they do not feed back. The
    integral state x_i of the linear-integral mode is constant in adaptive mode (eigenvalue
    1, feeding nothing) and is left out here."""
    d = design_for_case(name)
    A_np = adaptive_loop_matrix(d)
    sc = sampled_controller(d)
    f = controller_function(sc, "adaptive")
    c, y = casadi.SX.sym("c", sc.n_state), casadi.SX.sym("y", d.reference.p)
    u, c_next, _ = f(c, y, casadi.DM([0.0, 1.0]))
    J = casadi.Function("J", [c, y], [casadi.jacobian(casadi.vertcat(u, c_next),
                                                       casadi.vertcat(c, y))])
    Jn = np.asarray(J(sc.initial_state(), np.zeros(d.reference.p)))
    nc = sc.n_state
    ix = sc.slices()["x_i"].start
    col = np.delete(Jn[:, ix], 1 + ix)  # d(u, c_next)/d x_i but for x_i+ itself (= 1)
    assert Jn[1 + ix, ix] == 1.0 and not np.any(col)
    keep = np.delete(np.arange(nc), ix)
    Jn = Jn[np.r_[0, 1 + keep]][:, np.r_[keep, nc + np.arange(d.reference.p)]]
    nc = keep.size
    Ad, Bd = zoh(d.model.A, d.model.B, d.T)
    du_dc, du_dy = Jn[0, :nc], Jn[0, nc:]
    dc_dc, dc_dy = Jn[1:, :nc], Jn[1:, nc:]
    C = d.C_meas
    # x+ = Ad x + Bd u(c, C x);  c+ = g(c, C x)
    A_full = np.block([[Ad + Bd @ du_dy.reshape(1, -1) @ C, Bd @ du_dc.reshape(1, -1)],
                       [dc_dy @ C, dc_dc]])
    w_full = np.linalg.eigvals(A_full)
    leak = 1 - d.T * d.nn.gamma_N * d.nn.k
    extra = [z for z in w_full
             if np.min(np.abs(np.linalg.eigvals(A_np) - z)) > 1e-7]
    assert all(abs(z) < 1e-9 or abs(z - leak) < 1e-9 for z in extra)
    assert np.abs(w_full).max() == pytest.approx(np.abs(np.linalg.eigvals(A_np)).max(),
                                                 abs=1e-12)


def _excursion(d, plant, t_final, amplitude=1e-4, bound=0.1):
    """Run the adaptive loop from a small output offset; (diverged, final |y| / amplitude)."""
    sc, sim = design_simulator(d, plant, "adaptive", compile=False)
    x0 = np.zeros(plant.n)
    x0[0] = amplitude  # y_0 = x_0 for these plants (normal coordinates)
    res = sim.run(x0, c0=sc.initial_state(), t_final=t_final,
                  y_c=lambda t: np.stack([0 * t, 1 + 0 * t], axis=1),
                  d=lambda t: np.zeros((len(t), 0)), bounds={"y[y0]": bound},
                  on_divergence="record")
    y = np.abs(np.asarray(res["y"], dtype=float).reshape(len(res.t), -1)[:, 0])
    return res.diverged, float(y[-200:].max() / amplitude)


def _check_edge(d, plant):
    e = adaptation_edge(d)
    assert 0 < e.edge < math.inf
    for f in (BELOW, ABOVE):
        dq = _with_scale(d, f * e.edge)
        rho = float(np.abs(np.linalg.eigvals(adaptive_loop_matrix(dq))).max())
        rate = abs(math.log(rho)) / d.T
        # long enough for the predicted growth (or decay) to reach a factor 1e4
        t_final = min(150.0, max(5.0, math.log(1e4) / rate))
        diverged, tail = _excursion(dq, plant, t_final)
        if f < 1:
            assert rho < 1 and not diverged and tail < 1.0, (f, rho, tail)
        else:
            assert rho > 1 and diverged, (f, rho, tail)


@pytest.mark.slow  # designs and runs each paper case past its edge
@pytest.mark.parametrize("name", CASES)
def test_edge_predicts_divergence_on_the_papers_models(name):
    d = design_for_case(name)
    m = d.model
    _check_edge(d, linear_plant(m.A, m.B[:, 0], d.C_meas, name=f"{name}-model"))


def _random_design(seed: int):
    """A random model (r = 1..3, stable zero dynamics or none), an observer-based controller,
    an error observer and a small NN."""
    rng = np.random.default_rng(seed)
    r = int(rng.integers(1, 4))
    q = int(rng.integers(0, 2))
    a = np.concatenate([[0.0], -rng.uniform(0.1, 3.0, r - 1)])  # an integrator in y
    F0 = -np.diag(rng.uniform(2.0, 8.0, q)) if q else np.zeros((0, 0))
    model = LinearNormalForm(a, float(rng.uniform(0.5, 5.0)), F0,
                             rng.normal(scale=0.5, size=(q, r)), rng.normal(scale=0.5, size=q))
    m = model.m
    reg = -np.linspace(1.0, 3.0, m) * rng.uniform(0.8, 1.2)
    obs = -np.linspace(6.0, 10.0, m)
    ctl = LinearController.pole_placement(model, model.C, reg, obs)
    nn = NNSettings(n_hidden=3, delay=0.005, n_u=1, n_y=2, gamma_M=1.0, gamma_N=1.0, k=1.0,
                    init_scale=0.1, seed=seed)
    return augmented_design(model, ctl, nn=nn, observer_poles=-np.linspace(30.0, 45.0, m),
                            q_scale=1.0)


@pytest.mark.slow  # designs and runs random plants past their edge
@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_edge_predicts_divergence_on_random_plants(seed):
    d = _random_design(seed)
    m = d.model
    _check_edge(d, linear_plant(m.A, m.B[:, 0], d.C_meas, name=f"random-{seed}"))


def test_edge_on_another_plant_and_the_gamma_edge():
    """On the linear physics of the bottom disk (3x the model's input gain at high frequency)
    the edge is lower than on the model; the Gamma_M edge scales the same loop."""
    from adaug.paper import get_case

    d = design_for_case("torsional-bottom")
    on_model = adaptation_edge(d)
    on_truth = adaptation_edge(d, plant=get_case("torsional-bottom").physics_linear)
    assert on_truth.edge < on_model.edge
    assert d.q_scale == pytest.approx(0.5 * on_truth.edge, rel=1e-2)
    g = adaptation_edge(d, parameter="gamma_M")
    assert g.value == d.nn.gamma_M and g.stable and g.edge > g.value


def test_adaptive_loop_error_paths():
    d = design_for_case("cart-pendulum")
    with pytest.raises(ParameterError, match="unknown parameter 'k'; use one of q_scale, "
                                             "gamma_M"):
        adaptation_edge(d, parameter="k")
    nn = NNSettings(n_hidden=2, M0=np.array([0.1, 0.0]), n_u=1, n_y=1, delay=0.01)
    d2 = augmented_design(d.model, d.controller, d.C_meas, nn=nn,
                          observer_poles=d.observer.requested, q_scale=1.0)
    with pytest.raises(ParameterError, match=r"linearised about M_0 = 0"):
        adaptive_loop_matrix(d2)
    from adaug.errors import DimensionError

    with pytest.raises(DimensionError, match="reads 2 measured output"):
        adaptation_edge(d, plant=design_cases.get_case("torsional-bottom").physics_linear)
