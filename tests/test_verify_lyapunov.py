"""Lyapunov certificates, Hurwitz/observability tests and the bounded-real gamma_1."""

import mpmath
import numpy as np
import pytest

from adaug.errors import DimensionError, NotHurwitzError
from adaug.verify import (
    check_lyapunov_certificate,
    common_lyapunov,
    hurwitz,
    lyapunov_lmi,
    max_gamma1_bounded_real,
    observable,
    schur,
)


def known_solution(n, seed, p_cond=10.0):
    """``A = P^-1 (-Q/2 + K)`` (K skew) has ``A^T P + P A + Q = 0`` with the chosen P, Q."""
    rng = np.random.default_rng(seed)
    U, _ = np.linalg.qr(rng.standard_normal((n, n)))
    P = U @ np.diag(np.logspace(0, np.log10(p_cond), n)) @ U.T
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    Q = V @ np.diag(rng.uniform(0.5, 2.0, n)) @ V.T
    S = rng.standard_normal((n, n))
    K = S - S.T
    A = np.linalg.solve(P, -Q / 2 + K)
    return A, 0.5 * (P + P.T), 0.5 * (Q + Q.T)


def mp_positive_definite(M, dps=40):
    """Independent test in 40-digit arithmetic: Cholesky of the exact float entries."""
    with mpmath.workdps(dps):
        try:
            mpmath.cholesky(mpmath.matrix(M.tolist()))
        except ValueError:
            return False
    return True


@pytest.mark.parametrize("n, seed", [(2, 0), (4, 1), (6, 2), (8, 3)])
def test_lmi_and_scipy_recover_a_known_solution(n, seed):
    A, P, Q = known_solution(n, seed)
    sol = lyapunov_lmi(A, Q)
    np.testing.assert_allclose(sol.P_scipy, P, rtol=1e-9, atol=1e-9 * np.linalg.norm(P))
    assert sol.check_scipy.status == "holds"
    assert sol.check_scipy.numbers["backward_residual"] < 1e-12
    assert sol.P_lmi is not None
    np.testing.assert_allclose(sol.P_lmi, P, rtol=1e-5, atol=1e-5 * np.linalg.norm(P))
    assert sol.check_lmi.status == "holds"
    # guaranteed decay: A^T P + P A = -Q, so mu is about lambda_min(Q)
    assert sol.check_scipy.margin == pytest.approx(np.linalg.eigvalsh(Q)[0], rel=1e-6)


def test_certificate_rejects_indefinite_or_asymmetric_P():
    A, P, Q = known_solution(3, 5)
    bad = P.copy()
    bad[0, 0] = -abs(bad[0, 0]) - 10
    assert check_lyapunov_certificate(A, bad, Q).status == "violated"
    asym = P + np.triu(np.ones_like(P), 1) * 1e-3 * np.linalg.norm(P)
    r = check_lyapunov_certificate(A, asym, Q)
    assert r.status == "violated" and "symmetric" in r.detail
    # a P that satisfies the equation for another A is not a certificate for this one
    r = check_lyapunov_certificate(A + 5 * np.eye(3), P, Q)
    assert r.status == "violated" and r.margin < 0


@pytest.mark.parametrize("seed", [0, 1])
def test_ill_conditioned_lyapunov_is_flagged_or_passes_honestly(seed):
    rng = np.random.default_rng(seed)
    n = 6
    lam = -np.logspace(-4, 4, n)
    V = rng.standard_normal((n, n))
    A = V @ np.diag(lam) @ np.linalg.inv(V)
    Q = np.eye(n)
    sol = lyapunov_lmi(A, Q)
    for P, chk in ((sol.P_scipy, sol.check_scipy), (sol.P_lmi, sol.check_lmi)):
        if chk.status == "holds":
            # honest pass: P > 0 and margin I - (A^T P + P A + Q) >= 0 in 40-digit arithmetic
            margin = chk.numbers["margin_requested"]
            S = A.T @ P + P @ A + Q
            with mpmath.workdps(40):
                Am, Pm, Qm = (mpmath.matrix(M.tolist()) for M in (A, P, Q))
                Sm = Am.T * Pm + Pm * Am + Qm
                Mm = margin * mpmath.eye(n) - Sm
                Pm_ok = mp_positive_definite(P)
                try:
                    mpmath.cholesky(Mm)
                    S_ok = True
                except ValueError:
                    S_ok = False
            assert Pm_ok and S_ok, (chk.detail, np.linalg.eigvalsh(0.5 * (S + S.T)))
        else:
            assert chk.status in ("inconclusive", "violated")
            assert chk.detail


def test_hurwitz_and_not_hurwitz():
    A = np.array([[0.0, 1.0], [-2.0, -3.0]])  # eigenvalues -1, -2
    r = hurwitz(A, margin=0.5)
    assert r.status == "holds" and r.margin == pytest.approx(0.5, abs=1e-12)
    r = hurwitz(np.array([[0.0, 1.0], [2.0, -1.0]]))  # eigenvalues 1, -2
    assert r.status == "violated" and r.margin == pytest.approx(-1.0, abs=1e-12)
    with pytest.raises(DimensionError, match=r"expected a square matrix but found \(2, 3\)"):
        hurwitz(np.zeros((2, 3)))


def test_observability_names_the_unobservable_mode():
    A = np.diag([-1.0, -2.0, -3.0])
    r = observable(A, [[1.0, 1.0, 0.0]], state_names=["p", "q", "s"])
    assert r.status == "violated"
    assert r.numbers["rank"] == 2
    assert "lambda = -3" in r.detail and "mostly s" in r.detail
    r = observable(A, [[1.0, 1.0, 1.0]])
    assert r.status == "holds" and r.margin > 0
    with pytest.raises(DimensionError, match=r"expected \(p, 3\)"):
        observable(A, [[1.0, 0.0]])


def hinf_oscillator(zeta, wn, omegas):
    """||G(jw)|| for G = (sI - A)^-1 b of the oscillator, by hand: [1, s]^T / (s^2 + ...)."""
    s = 1j * omegas
    return float(np.max(np.sqrt(1 + omegas**2) / np.abs(s**2 + 2 * zeta * wn * s + wn**2)))


@pytest.mark.parametrize("zeta, wn", [(0.05, 3.0), (0.3, 1.0), (0.9, 10.0)])
def test_gamma1_against_independent_hinf_sweep(zeta, wn):
    A = np.array([[0.0, 1.0], [-wn**2, -2 * zeta * wn]])
    B = np.array([[0.0], [1.0]])
    res = max_gamma1_bounded_real(A, B)
    hinf = hinf_oscillator(zeta, wn, np.linspace(0, 5 * wn, 2_000_001))
    assert res.check.status == "holds"
    assert res.gamma1_hinf == pytest.approx(1 / hinf, rel=1e-4)
    assert res.gamma1 == pytest.approx(1 / hinf, rel=1e-3)
    # the certificate really is one: re-evaluate the LMI block with the returned P
    P, t = res.P, res.gamma1**2
    blk = np.block([[A.T @ P + P @ A + t * np.eye(2), P @ B], [B.T @ P, -np.eye(1)]])
    assert np.linalg.eigvalsh(blk)[-1] < 0 and np.linalg.eigvalsh(P)[0] > 0


def test_gamma1_of_a_symmetric_matrix_is_its_smallest_decay_rate():
    A = -np.diag([0.5, 2.0, 7.0])  # normal: ||(sI - A)^-1||_inf = 1 / 0.5
    res = max_gamma1_bounded_real(A, np.eye(3))
    assert res.gamma1_hinf == pytest.approx(0.5, rel=1e-8)
    assert res.gamma1 == pytest.approx(0.5, rel=1e-3) and res.gamma1 <= 0.5 * (1 + 1e-9)


def test_gamma1_refuses_unstable_matrix():
    with pytest.raises(NotHurwitzError, match="non-negative real part"):
        max_gamma1_bounded_real(np.array([[1.0]]), np.array([[1.0]]))


def test_common_lyapunov_for_a_stable_polytope_and_not_for_an_unstable_one():
    # A(k) = [[-1, k], [-k, -1]] for k in [-5, 5]: P = I works (A + A^T = -2 I)
    verts = [np.array([[-1.0, k], [-k, -1.0]]) for k in (-5.0, 5.0)]
    res, P = common_lyapunov(verts)
    assert res.status == "holds"
    for V in verts + [np.array([[-1.0, 0.3], [-0.3, -1.0]])]:  # a point of the hull
        assert np.linalg.eigvalsh(V.T @ P + P @ V)[-1] < 0
    # a vertex with a positive eigenvalue: no common certificate can exist
    res, _ = common_lyapunov([verts[0], np.array([[0.1, 0.0], [0.0, -1.0]])])
    assert res.status != "holds"


@pytest.mark.parametrize("seed", range(6))
def test_schur_and_hurwitz_agree_with_numpy_away_from_the_boundary(seed):
    """Rigorous enclosures: the verdict is numpy's whenever the spectrum is not within 1e-6
    of the boundary; a non-normal matrix (Jordan-like chain) gets a conclusive answer too."""
    rng = np.random.default_rng(seed)
    n = 8
    A = rng.normal(size=(n, n)) / np.sqrt(n)
    rho = np.abs(np.linalg.eigvals(A)).max()
    for s in (0.9 / rho, 1.1 / rho):
        r = schur(s * A)
        assert r.status == ("holds" if s * rho < 1 else "violated")
        assert r.numbers["spectral_radius"] == pytest.approx(s * rho, abs=1e-9)
    top = np.linalg.eigvals(A).real.max()
    assert hurwitz(A - (top + 0.1) * np.eye(n)).status == "holds"
    assert hurwitz(A - (top - 0.1) * np.eye(n)).status == "violated"
    # far from normal (a chain with gain 50 per step): a Lyapunov matrix of this A has a
    # condition number beyond float64, the enclosures still decide
    J = np.diag(0.999 - 1e-4 * np.arange(n)) + np.diag(np.full(n - 1, 50.0), 1)
    assert schur(J).status == "holds"
    assert schur(J).margin == pytest.approx(1e-3, rel=1e-6)
    # an exactly defective block cannot be isolated: said so, not guessed
    r = schur(0.999 * np.eye(n) + np.diag(np.full(n - 1, 50.0), 1))
    assert r.status == "inconclusive" and "could not be isolated" in r.detail
