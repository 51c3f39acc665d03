"""The sampled error observer: exact at the samples, where the held continuous observer is not.

On a ramp of ``e_1`` (an exact trajectory of the middle disk's model (38), whose integrator
makes ``e = (v t, v, 0, 0)`` a solution for the constant input ``-a_2 v / b``), the observer
designed in discrete time converges to the sampled error itself, while the zero-order hold of
the continuous observer (33), with ``e_1`` held over the sample, keeps a bias on the highest
derivative. Its steady state at the samples is, from ``eps' = F eps - K v (t - kT)`` over one
sample (``F = A - K C``),

    eps* = -v (I - e^{F T})^-1 int_0^T e^{F (T - s)} s ds K,

whose last entry is ``-K_4 T^2 / 12 v`` to leading order in ``T``.
"""

import numpy as np
import pytest
import scipy.linalg as sla

from adaug.paper import designs as design_cases
from adaug.paper import get_case
from adaug.synthesis import ReferenceModel, reduced_observer
from adaug.synthesis.poles import place_observer

T = 1e-3
POLES = np.array([-182.3 + 440.5j, -182.3 - 440.5j, -440.1 + 182.5j, -440.1 - 182.5j])


@pytest.fixture(scope="module")
def middle():
    model = get_case("torsional-middle").model
    assert model.a[0] == 0.0  # the integrator that makes the ramp a trajectory
    ref = ReferenceModel(model, design_cases.middle_controller(), model.C)
    return model, ref


def _ramp(model, v: float, n: int):
    """Samples of e = (v t, v, 0, 0) and the constant known input that makes it exact."""
    u = -model.a[1] * v / model.b
    t = T * np.arange(n)
    E = np.zeros((n, model.m))
    E[:, 0], E[:, 1] = v * t, v
    return E, u


def _held_continuous_observer(model):
    """ZOH of the continuous observer (33) with the measurement held: o+ = Phi o + G [u; e1]."""
    C = model.C
    K = place_observer(model.A, C, POLES)
    F = model.A - K @ C
    n = model.m
    big = np.zeros((n + 2, n + 2))
    big[:n, :n], big[:n, n:] = F, np.hstack([model.B, K])
    Ex = sla.expm(big * T)
    return K[:, 0], F, Ex[:n, :n], Ex[:n, n:]


def test_discrete_observer_has_no_bias_on_a_ramp(middle):
    model, ref = middle
    obs = reduced_observer(ref, T=T, poles=POLES)
    v = 0.5
    E, u = _ramp(model, v, 3000)
    o = np.zeros(model.m)
    for k in range(E.shape[0] - 1):
        o = obs.update(o, [E[k, 0]], u)
    # relative to the held observer's bias below (about 4e3 v): nothing but rounding is left
    assert np.abs(o - E[-1]).max() < 1e-6 * v


def test_held_continuous_observer_bias_matches_the_analytic_value(middle):
    model, _ = middle
    K, F, Phi, G = _held_continuous_observer(model)
    v = 0.5
    E, u = _ramp(model, v, 3000)
    o = np.zeros(model.m)
    for k in range(E.shape[0] - 1):
        o = Phi @ o + G @ np.array([u, E[k, 0]])
    eps = o - E[-1]
    # exact periodic steady state: int_0^T e^{F(T-s)} s ds from the exponential of a 3x3 block
    n = model.m
    M3 = np.zeros((3 * n, 3 * n))
    M3[:n, :n], M3[:n, n:2 * n], M3[n:2 * n, 2 * n:] = F, np.eye(n), np.eye(n)
    W = sla.expm(M3 * T)[:n, 2 * n:]
    exact = -v * np.linalg.solve(np.eye(n) - sla.expm(F * T), W @ K)
    np.testing.assert_allclose(eps, exact, rtol=1e-6, atol=1e-9 * np.abs(exact).max())
    leading = -K[3] * T**2 / 12 * v
    assert eps[3] == pytest.approx(leading, rel=0.05)
    assert abs(eps[3]) > 1e3 * v  # the bias the discrete design removes
