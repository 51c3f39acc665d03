"""The SDP cross-check of P (16), scale-aware (issue 24, point 7).

The failing case of the issue: P's eigenvalues spanned 1e-5 to 2e7, the SDP returned
nothing ("cvxpy nan (infeasible)") and the advice was "give the model in coordinates with
physical units" although it was. Here: the same dynamics in coordinates scaled by 1e-4 ...
1e4 (a diagonal similarity), so that P's condition number is 9e10 but a diagonal scaling
takes it back to 1e3; and a P that no diagonal scaling conditions (its ill-conditioning is
along a rotated direction).
"""

import cvxpy as cp
import numpy as np
import pytest
import scipy.linalg as sla

from adaug.synthesis.lyapunov import solve_lyapunov
from adaug.verify.lyapunov import jacobi_scaling, lyapunov_lmi, solve_sdp

A0 = np.array([[-1.0, 0.5, 0, 0], [0, -2, 0.3, 0], [0.1, 0, -3, 0.2], [0, 0.4, 0, -4]])
D = np.diag(10.0 ** np.linspace(-4, 4, 4))
A = np.linalg.inv(D) @ A0 @ D  # the same dynamics in badly scaled coordinates
Q = np.eye(4)


def _plain_sdp(A, Q):
    """The SDP as it was set up before: min trace P, A^T P + P A + Q <= 0, P >= 0."""
    n = A.shape[0]
    Pv = cp.Variable((n, n), symmetric=True)
    L = A.T @ Pv + Pv @ A + Q
    solve_sdp(cp.Problem(cp.Minimize(cp.trace(Pv)), [0.5 * (L + L.T) << 0, Pv >> 0]))
    return None if Pv.value is None else np.asarray(Pv.value)


def test_a_p_with_eigenvalues_over_ten_decades_is_cross_checked_after_diagonal_scaling():
    P_ref = sla.solve_continuous_lyapunov(A.T, -Q)
    w = np.linalg.eigvalsh(P_ref)
    assert w[-1] / w[0] > 1e10
    # the failing case: unscaled, the solver returns nothing usable
    plain = _plain_sdp(A, Q)
    assert plain is None or np.linalg.norm(plain - P_ref) > 1e-3 * np.linalg.norm(P_ref)
    sol = lyapunov_lmi(A, Q)
    assert sol.check_lmi.status == "holds", sol.check_lmi.detail
    assert sol.check_scipy.status == "holds"
    # against SciPy's solution, and as a solution of (16) read where P has a unit diagonal
    d = jacobi_scaling(P_ref)
    Pd, Pd_ref = (d[:, None] * P * d[None, :] for P in (sol.P_lmi, P_ref))
    assert np.linalg.norm(Pd - Pd_ref) <= 1e-6 * np.linalg.norm(Pd_ref)
    assert sol.check_lmi.numbers["cond_P_scaled"] < 1e4
    assert sol.check_lmi.numbers["advice"] == ""


def test_the_designs_cvxpy_cross_check_is_scaled_too():
    sol = solve_lyapunov(A, Q)
    assert sol.cvxpy_status == "optimal"
    assert sol.relative_difference < 1e-6


def test_a_p_no_diagonal_scaling_conditions_gets_advice_that_fits():
    """A = R diag(-1, -1e-12) R^T, R a 45 degree rotation: P = R diag(1/2, 5e11) R^T has equal
    diagonal entries, so no diagonal scaling helps (van der Sluis: none beats cond / n)."""
    c = np.sqrt(0.5)
    R = np.array([[c, -c], [c, c]])
    A1 = R @ np.diag([-1.0, -1e-12]) @ R.T
    sol = lyapunov_lmi(A1, np.eye(2))
    lmi = sol.check_lmi
    assert sol.check_scipy.status == "holds"
    assert lmi.status == "inconclusive"
    assert lmi.numbers["cond_P_scaled"] == pytest.approx(1e12, rel=1e-3)
    assert "ill-conditioned in every diagonal scaling" in lmi.detail
    assert "SciPy's certificate holds and decides" in lmi.numbers["advice"]
    # Q given in coordinates of its own: the advice is to shape Q, not to change coordinates
    own = lyapunov_lmi(A1, np.eye(2), coordinates=np.diag([2.0, 1.0])).check_lmi
    assert own.status == "inconclusive"
    assert own.numbers["advice"].startswith("Shape Q to the error's expected sizes")
    assert "physical coordinates" not in own.numbers["advice"]


def test_the_relative_degree_4_design_gets_a_cvxpy_cross_check():
    """``1.43e4 / ((s^2 + 3.88 s + 1296.2) (s^2 + 0.3 s))`` from its transfer function: P's
    eigenvalues span 1.5e-10 to 11; the design's cvxpy cross-check was "infeasible" (printed
    as "cvxpy nan"), now it returns a P within 1e-3 of SciPy's."""
    import control

    from adaug.modeling import LinearNormalForm
    from adaug.synthesis import LinearController, NNSettings, augmented_design

    G = control.tf([1.43e4], np.polymul([1, 3.88, 1296.2], [1, 0.3, 0]))
    model = LinearNormalForm.from_transfer_function(G)
    ctl = LinearController.pole_placement(model, model.C, [-3 + 2j, -3 - 2j, -6, -7],
                                          [-20, -21, -22, -23])
    d = augmented_design(model, ctl, nn=NNSettings(n_hidden=3),
                         observer_poles=[-40, -41, -42, -43])
    ly = d.lyapunov
    w = np.linalg.eigvalsh(ly.P)
    assert w[-1] / w[0] > 1e10
    assert ly.P_cvxpy is not None
    assert np.linalg.norm(ly.P_cvxpy - ly.P) <= 1e-3 * np.linalg.norm(ly.P)
