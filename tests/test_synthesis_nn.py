"""Synthesis, NN (18)-(22): shapes, the corrected adaptive laws, the algebraic loop."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from adaug.errors import AssumptionViolated, DimensionError, UnknownNameError
from adaug.synthesis import (
    NNSettings,
    eta,
    nn_output,
    sigmoid,
    sigmoid_derivative,
    solve_control,
    weight_derivatives,
)


def settings(**kw):
    base = dict(n_hidden=5, slope=1.7, delay=0.01, n_u=3, n_y=5, outputs=(0,), bias=True,
                gamma_M=0.5, gamma_N=0.8, k=1.3, init_scale=0.5, seed=4)
    base.update(kw)
    return NNSettings(**base)


def random_case(s: NNSettings, nE: int = 3, seed: int = 0):
    rng = np.random.default_rng(seed)
    M, N = rng.normal(size=s.n_hidden), rng.normal(size=(s.n_eta, s.n_hidden))
    e = rng.normal(size=s.n_eta)
    E = rng.normal(size=nE)
    X = rng.normal(size=(nE, nE))
    P = X @ X.T + nE * np.eye(nE)
    b = np.zeros(nE)
    b[1] = 13.5
    return M, N, e, E, P, b


def test_eta_layout_and_shapes():
    s = settings()
    assert s.n_eta == 1 + 3 + 5  # eq. (19): [1, 3 samples of u, 5 of y] (bottom disk)
    e = eta([1.0, 2.0, 3.0], np.array([10.0, 11, 12, 13, 14]).reshape(5, 1), s)
    assert_allclose(e, [1, 1, 2, 3, 10, 11, 12, 13, 14], atol=0)
    # pendulum (47): [x, x(t-d), theta, theta(t-d), u] as a permutation of the layout
    sp = settings(n_hidden=6, n_u=1, n_y=2, outputs=(0, 1), bias=False)
    e = eta([0.5], [[1.0, 2.0], [3.0, 4.0]], sp)  # rows: t, t - d; columns: x, theta
    assert_allclose(e, [0.5, 1.0, 3.0, 2.0, 4.0], atol=0)
    M, N = sp.initial_weights()
    assert M.shape == (6,) and N.shape == (5, 6)
    assert isinstance(nn_output(M, N, e, sp.slope), float)
    with pytest.raises(DimensionError, match=r"y_samples; expected \(2, 2\)"):
        eta([0.5], [[1.0, 2.0, 3.0]] * 2, sp)


def test_nn_output_is_eq_20():
    s = settings()
    M, N, e, *_ = random_case(s)
    want = sum(M[i] / (1 + np.exp(-s.slope * (N[:, i] @ e))) for i in range(s.n_hidden))
    assert abs(nn_output(M, N, e, s.slope) - want) < 1e-12
    with pytest.raises(DimensionError, match="M; expected length 5"):
        nn_output(M[:4], N, e)


def test_sigmoid_derivative_matches_finite_difference():
    x = np.linspace(-40, 40, 81)
    h = 1e-6
    fd = (sigmoid(x + h, 1.7) - sigmoid(x - h, 1.7)) / (2 * h)
    assert_allclose(sigmoid_derivative(x, 1.7), fd, rtol=1e-6, atol=1e-9)  # FD: eps/h
    assert np.all(np.isfinite(sigmoid(np.array([-1e4, 1e4]))))


def test_n_law_is_gradient_of_lyapunov_like_term():
    """N' = -Gamma_N [d(w u_nn)/dN + k N], w = E^T P bbar (the corrected (22))."""
    s = settings()
    M, N, e, E, P, b = random_case(s)
    w = E @ P @ b
    _, Ndot = weight_derivatives(M, N, e, E, P, b, s)
    h = 1e-6
    grad = np.zeros_like(N)
    for i in range(N.shape[0]):
        for j in range(N.shape[1]):
            Np, Nm = N.copy(), N.copy()
            Np[i, j] += h
            Nm[i, j] -= h
            grad[i, j] = w * (nn_output(M, Np, e, s.slope) - nn_output(M, Nm, e, s.slope)) / (2 * h)
    assert_allclose(Ndot, -s.gamma_N * (grad + s.k * N), rtol=1e-6, atol=1e-7)


def test_m_law_is_gradient_of_first_order_taylor_term():
    """M' = -Gamma_M [d(w M^T (sigma(N^T eta) linearised at N_hat, evaluated at N = 0))/dM + k M].

    ``sigma_hat - sigma_hat' N_hat^T eta`` is the Taylor expansion of ``sigma(N^T eta)`` about
    ``N_hat`` evaluated at ``N = 0``; checked against finite differences of the sigmoid.
    """
    s = settings()
    M, N, e, E, P, b = random_case(s, seed=2)
    w = E @ P @ b
    Mdot, _ = weight_derivatives(M, N, e, E, P, b, s)
    sh = N.T @ e
    h = 1e-6
    dsig_fd = (sigmoid(sh + h, s.slope) - sigmoid(sh - h, s.slope)) / (2 * h)
    taylor_at_zero = sigmoid(sh, s.slope) - dsig_fd * sh
    assert_allclose(Mdot, -s.gamma_M * (w * taylor_at_zero + s.k * M), rtol=1e-6, atol=1e-7)
    # with E_hat = 0 only the sigma-modification acts
    Mdot0, Ndot0 = weight_derivatives(M, N, e, np.zeros(3), P, b, s)
    assert_allclose(Mdot0, -s.gamma_M * s.k * M, atol=1e-15)
    assert_allclose(Ndot0, -s.gamma_N * s.k * N, atol=1e-15)


def test_weight_derivative_shapes_and_errors():
    s = settings()
    M, N, e, E, P, b = random_case(s, nE=5)
    Mdot, Ndot = weight_derivatives(M, N, e, E, P, b, s)
    assert Mdot.shape == (5,) and Ndot.shape == (9, 5)
    with pytest.raises(DimensionError, match=r"P; expected \(5, 5\) but found \(4, 4\)"):
        weight_derivatives(M, N, e, E, P[:4, :4], b, s)
    with pytest.raises(DimensionError, match="eta; expected length 9 but found 8"):
        weight_derivatives(M, N, e[:8], E, P, b, s)


def test_fixed_point_resolves_algebraic_loop():
    s = settings(u_in_eta="fixed-point", init_scale=0.3)
    M, N = s.initial_weights()
    M = M + 0.2
    past, ys = [0.1, 0.2], np.linspace(0, 1, 5).reshape(5, 1)
    sol = solve_control(1.5, 0.1, M, N, past, ys, s, u_previous=0.0)
    assert sol.iterations >= 1
    e = eta(np.concatenate([[sol.u], past]), ys, s)
    assert abs(sol.u - (1.5 - 0.1 - nn_output(M, N, e, s.slope))) < 1e-9
    prev = solve_control(1.5, 0.1, M, N, past, ys, settings(), u_previous=0.7)
    assert prev.iterations == 0 and prev.u_eta == 0.7


def test_fixed_point_non_convergence_raises():
    # u_nn = 10 sigma(2 u): slope of u -> u_lc - u_nn is -5 at the fixed point, no contraction
    s = NNSettings(n_hidden=1, n_u=1, n_y=0, bias=False, u_in_eta="fixed-point",
                   fixed_point_maxiter=30)
    with pytest.raises(AssumptionViolated, match="did not converge in 30 iterations"):
        solve_control(0.0, 0.0, [10.0], [[2.0]], [], np.zeros((0, 1)), s, u_previous=0.3)


def test_settings_validation():
    with pytest.raises(DimensionError, match="n_hidden must be an integer >= 1"):
        settings(n_hidden=0)
    with pytest.raises(UnknownNameError, match="unknown u_in_eta 'loop'"):
        settings(u_in_eta="loop")
    with pytest.raises(DimensionError, match="gamma_M must be finite and > 0"):
        settings(gamma_M=-1.0)
    with pytest.raises(DimensionError, match="N0; expected \\(9, 5\\)"):
        settings(N0=np.zeros((5, 5)))
    with pytest.raises(DimensionError, match="integer multiple of the sample time"):
        settings(delay=0.0125).delay_steps(1e-3 * 1.0 / 0.3)
    assert settings().delay_steps(1e-3) == 10
    a, b = settings().initial_weights(), settings().initial_weights()
    assert_allclose(a[1], b[1], atol=0)  # seeded
    assert np.abs(a[1]).max() <= 0.5 and np.all(a[0] == 0)


def test_eta_is_divided_by_the_operating_range():
    from adaug.synthesis import NNSettings, eta

    nn = NNSettings(n_hidden=2, n_u=2, n_y=2, outputs=(0, 1), u_scale=4.0, y_scale=(0.5, 2.0))
    e = eta([4.0, -8.0], [[0.5, 2.0], [1.0, -4.0]], nn)
    np.testing.assert_array_equal(e, [1.0, 1.0, -2.0, 1.0, 2.0, 1.0, -2.0])
    np.testing.assert_array_equal(nn.eta_scale, [1, 4, 4, 0.5, 0.5, 2, 2])


@pytest.mark.parametrize("kw, match", [
    ({"y_scale": (1.0, 2.0)}, "one scale per output"),
    ({"y_scale": (0.0,)}, "finite and > 0"),
    ({"u_scale": -1.0}, "u_scale must be finite and > 0"),
    ({"leak": "half"}, "unknown leak 'half'"),
])
def test_bad_scales_and_leak_are_refused(kw, match):
    from adaug.errors import DimensionError, UnknownNameError
    from adaug.synthesis import NNSettings

    with pytest.raises((DimensionError, UnknownNameError), match=match):
        NNSettings(n_hidden=2, **kw)
