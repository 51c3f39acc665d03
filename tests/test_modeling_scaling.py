"""Scale-aware numerics: relative degree, normal form and observability of badly scaled plants.

Random SISO plants of relative degree 1-6 with poles and zeros spread over 0.1-1e3 rad/s and
DC gains over 1e-3-1e5 (the spread a companion form turns into ``||A||`` up to 1e18). The
expected values come from the transfer function's polynomials, not from the code under test:
``r = deg(den) - deg(num)``, ``b = num_lead / den_lead``, the zeros are the numerator's roots,
and the frequency response of the normal form equals ``G(jw)`` evaluated by python-control.
"""

import re

import control
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adaug.errors import RelativeDegreeError
from adaug.modeling import LinearNormalForm, LinearSystem, balanced
from adaug.verify import observable

magnitudes = st.floats(min_value=-1.0, max_value=3.0)  # log10 of rad/s
dampings = st.floats(min_value=0.05, max_value=0.95)


@st.composite
def plants(draw):
    """``(num, den, r)``: stable, relative degree 1-6, poles and zeros over 0.1-1e3 rad/s."""
    r = draw(st.integers(1, 6))
    n_zeros = draw(st.integers(0, 6 - r))
    n = r + n_zeros

    def roots(k):
        out = []
        while len(out) < k:
            w = 10.0 ** draw(magnitudes)
            if k - len(out) >= 2 and draw(st.booleans()):
                z = draw(dampings)
                out += [complex(-z * w, w * np.sqrt(1 - z * z)),
                        complex(-z * w, -w * np.sqrt(1 - z * z))]
            else:
                out.append(complex(-w, 0.0))
        return np.array(out)

    poles, zeros = roots(n), roots(n_zeros)
    # zeros no faster than the fastest pole: with a zero far above every pole, the normal
    # form's own coefficients (the quotient of den by num) cancel to the den's small ones, an
    # ill-conditioning of the form itself, not of how it is computed
    if zeros.size:
        zeros = zeros * min(1.0, np.max(np.abs(poles)) / np.max(np.abs(zeros)))
    # a zero too close to a pole is a near cancellation, a different (ill-posed) question
    for zr in zeros:
        if np.min(np.abs(poles - zr)) < 0.05 * abs(zr):
            zeros = zeros * 1.3
    num = np.real(np.poly(zeros)) if n_zeros else np.array([1.0])
    den = np.real(np.poly(poles))
    dc = 10.0 ** draw(st.floats(min_value=-3.0, max_value=5.0))
    num = num * dc * den[-1] / num[-1]
    return num, den, r


@pytest.mark.slow  # a relative degree 4 design
@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plants())
def test_normal_form_of_a_badly_scaled_transfer_function(case):
    num, den, r = case
    G = control.tf(num, den)
    model = LinearNormalForm.from_transfer_function(G)
    assert model.r == r
    assert model.b == pytest.approx(num[0] / den[0], rel=1e-9)
    # the zeros of the model are the numerator's roots: compared as polynomials (the
    # characteristic polynomial of F0 against the monic numerator), since a repeated zero's
    # roots are ill-conditioned (eps^(1/k)) in either computation
    assert model.F0.shape == (len(num) - 1, len(num) - 1)
    if model.F0.size:
        monic = num / num[0]
        assert np.max(np.abs(np.poly(model.F0) - monic)) <= 1e-9 * np.max(np.abs(monic))
    # the normal form realises G: frequency responses agree at the plant's own frequencies
    # (relative, with a floor for the evaluation's own rounding where |G| is tiny)
    # The form's own conditioning: its coefficients are those of den = Qr num + R, so their
    # rounding is eps (|Qr| * |num| + |R|) coefficient-wise, which can far exceed |den| when a
    # zero is near the fastest pole and other poles are slow; the bound carries that
    w = np.logspace(-1.5, 3.5, 12)
    g_true = control.frequency_response(G, w).complex.ravel()
    g = control.frequency_response(model.to_control(), w).complex.ravel()
    N, D = num / num[0], den / den[0]
    Qr, R = np.polydiv(D, N)
    size = np.convolve(np.abs(Qr), np.abs(N))
    size[-R.size:] += np.abs(R)
    cond = np.abs(np.polyval(size, np.abs(w))) / np.abs(np.polyval(D, 1j * w))
    err = np.abs(g - g_true)
    allowed = (1e-6 + 1e3 * len(den) * np.finfo(float).eps * cond) * np.abs(g_true)
    assert np.all(err <= allowed + 1e-12 * np.max(np.abs(g_true)))
    # a minimal realisation is observable from y, whatever its scale
    chk = observable(model.A, model.C)
    assert chk.status in ("holds", "inconclusive"), chk.detail
    assert chk.status != "violated"


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plants())
def test_markov_relative_degree_in_any_realisation(case):
    """The relative degree from the Markov parameters of python-control's realisation (a
    companion form, ``||A||`` up to 1e18) and of a randomly rotated one."""
    num, den, r = case
    ss = control.tf2ss(control.tf(num, den))
    A, B, C = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C))
    n = A.shape[0]
    sysm = LinearSystem(A, B, C, np.zeros((1, 1)), tuple(f"x{i}" for i in range(n)),
                        ("u",), ("y",))
    rr, g = sysm.markov_gain()
    assert rr == r and g == pytest.approx(num[0] / den[0], rel=1e-9)
    # the same plant in rotated coordinates: no structural zero survives the rotation, the
    # Markov parameters below r are rounding of the size |C| |A|^k |B|
    Qm, _ = np.linalg.qr(np.random.default_rng(n).standard_normal((n, n)))
    rot = LinearSystem(Qm.T @ A @ Qm, Qm.T @ B, C @ Qm, np.zeros((1, 1)),
                       tuple(f"x{i}" for i in range(n)), ("u",), ("y",))
    try:
        rr, g = rot.markov_gain()
    except RelativeDegreeError as err:  # an honest "cannot tell", never a wrong degree
        assert "inconclusive" in str(err)
    else:
        assert rr == r and g == pytest.approx(num[0] / den[0], rel=1e-6)


def test_balanced_keeps_the_transfer_function_and_shrinks_a_companion_form():
    den = np.polymul([1, 3.88, 1.94**2 + 35.95**2], [1, 1.0, 9.25])
    ss = control.tf2ss(control.tf([1.43e4], den))
    A, B, C = (np.asarray(M, dtype=float) for M in (ss.A, ss.B, ss.C))
    Ab, Bb, Cb = balanced(A, B, C)
    assert np.linalg.norm(Ab, 2) < np.linalg.norm(A, 2) / 10
    for s in (1j, 10j, 36j):
        g = (C @ np.linalg.solve(s * np.eye(4) - A, B))[0, 0]
        gb = (Cb @ np.linalg.solve(s * np.eye(4) - Ab, Bb))[0, 0]
        assert gb == pytest.approx(g, rel=1e-12)


@pytest.mark.slow  # designs and verifies
def test_the_relative_degree_4_plant_of_the_issue_designs_and_verifies():
    """``1.43e4 / ((s^2 + 3.88 s + 1296.2) (s^2 + 0.3 s))``: relative degree 4, b = 1.43e4,
    a companion ``||A||`` of 1.4e3 (1.4e6 for the error dynamics). Every design check but one
    holds; the SDP cross-check may fail on P's conditioning and says so, without a false
    verdict. The one that fails is the reference model's step (issue 24, point 4): the
    one-degree-of-freedom observer-based controller, fed y_c - y, puts zeros near the plant's
    lightly damped pair at 36 rad/s, and y_l's unit step peaks at about 73 times the command
    (python-control's step response, below, agrees)."""
    from adaug.synthesis import LinearController, NNSettings, augmented_design
    from adaug.verify import verify_design

    G = control.tf([1.43e4], np.polymul([1, 3.88, 1296.2], [1, 0.3, 0]))
    model = LinearNormalForm.from_transfer_function(G)
    assert (model.r, model.b) == (4, 1.43e4)
    ctl = LinearController.pole_placement(model, model.C, [-3 + 2j, -3 - 2j, -6, -7],
                                          [-20, -21, -22, -23])
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=3),
                              observer_poles=[-40, -41, -42, -43])
    ver = verify_design(design)
    assert ver.failed == ("reference model's step response (overshoot, undershoot)",), \
        ver.text()
    ref = design.reference
    sys_l = control.ss(ref.Abar, ref.bbar_r.reshape(-1, 1), ref.cbar_y.reshape(1, -1), 0)
    t = np.linspace(0, 4.0, 40001)
    y = np.asarray(control.step_response(sys_l, T=t).outputs).ravel()
    step = ver.by_name()["reference model's step response (overshoot, undershoot)"]
    assert step.numbers["overshoot"] == pytest.approx(y.max() - 1.0, rel=1e-3)
    assert y.max() > 20  # the issue's "peaks at 20.8" on its own plant; here 73
    lmi = next(c for c in ver.checks if c.name.endswith("LMI solution re-checked"))
    assert lmi.status == "holds" or "condition number" in lmi.detail


@pytest.mark.slow  # a relative degree 4 design per route
@pytest.mark.parametrize("observer", ["reduced-order", "full-order"])
def test_every_observer_route_designs_for_a_relative_degree_4_plant(observer):
    """Poles placed, and an LMI pole region (solved in balanced coordinates): the pair is
    observable, so every route must give an observer whose equivalents lie where asked."""
    from adaug.synthesis import LinearController, NNSettings, PoleRegion, augmented_design

    G = control.tf([1.43e4], np.polymul([1, 3.88, 1.94**2 + 35.95**2], [1, 1.0, 9.25]))
    model = LinearNormalForm.from_transfer_function(G)
    ctl = LinearController.pole_placement(model, model.C, [-3 + 2j, -3 - 2j, -6, -7],
                                          [-20, -21, -22, -23])
    n_o = 4 if observer == "reduced-order" else 8
    poles = list(-40.0 - np.arange(n_o))
    region = PoleRegion(alpha=20, cone_angle=np.pi / 4, radius=200)
    for kw in (dict(observer_poles=poles), dict(observer_region=region)):
        d = augmented_design(model, ctl, nn=NNSettings(n_hidden=3), observer=observer, **kw)
        lam = d.observer.equivalent_eigenvalues
        if "observer_poles" in kw:
            # poles 1 rad/s apart are a cluster: their eigenvalues carry a condition number of
            # about 1e3, so 1e-3 rad/s, a thousandth of the spacing
            assert np.allclose(np.sort(lam.real), np.sort(poles), rtol=0, atol=1e-3)
            assert np.allclose(lam.imag, 0, atol=1e-3)
        else:
            assert np.all(region.contains(lam))


#: relative degree 4 with modes at 19.6 and 36 rad/s: 1.43e4 / ((s^2 + 3.88 s + 1296.2)
#: (s^2 + 8 s + 400)), a companion-form ||A|| of 5.2e5
DEN_FAST = np.polymul([1, 3.88, 1296.2], [1, 8, 400])


def test_relative_degree_4_with_a_companion_norm_above_1e4_tracks_and_verifies():
    from adaug.synthesis import LinearController, NNSettings, augmented_design
    from adaug.verify import verify_design

    G = control.tf([1.43e4], DEN_FAST)
    companion = np.vstack([np.eye(3, 4, 1), -DEN_FAST[:0:-1][None, :]])
    assert np.linalg.norm(companion, 2) > 1e4
    model = LinearNormalForm.from_transfer_function(G)
    assert (model.r, model.b) == (4, 1.43e4)
    ctl = LinearController.pole_placement(model, model.C,
                                          [-5 + 15j, -5 - 15j, -6 + 30j, -6 - 30j, -4],
                                          [-30 + 30j, -30 - 30j, -40 + 20j, -40 - 20j],
                                          integral=True)
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=3),
                              observer_poles=[-60, -61, -62, -63])
    assert design.reference.dc_gain() == pytest.approx(1.0, abs=1e-9)
    ver = verify_design(design)
    assert ver.all_required_hold, ver.text()
    assert not [c.name for c in ver.checks if c.status == "violated"]


def test_a_controller_whose_digital_implementation_destabilises_the_model_is_refused():
    """Regulator poles at -3 +- 2j, -6, -7 for modes at 19.6 and 36 rad/s: Abar is Hurwitz,
    but the controller (an unstable pole at +24 rad/s, gains of 1e5) sampled at 1 ms is not:
    python-control's c2d of model and controller closes a loop with a pole outside the unit
    circle, and the design says so instead of blaming the adaptive loop."""
    from adaug.errors import DesignInfeasible
    from adaug.synthesis import LinearController, NNSettings, augmented_design

    model = LinearNormalForm.from_transfer_function(control.tf([1.43e4], DEN_FAST))
    ctl = LinearController.pole_placement(model, model.C, [-3 + 2j, -3 - 2j, -6, -7],
                                          [-40, -41, -42, -43])
    assert np.linalg.eigvals(ctl.A_c).real.max() > 20
    T = 1e-3
    Gd = control.c2d(control.ss(model.A, model.B, model.C, 0), T, "zoh")
    Cd = control.c2d(control.ss(ctl.A_c, ctl.b_c, ctl.c_c, ctl.d_c), T, "zoh")
    rho = np.abs(control.feedback(Gd * Cd, 1).poles()).max()
    assert rho > 1
    with pytest.raises(DesignInfeasible, match=r"digital implementation at T = 0.001 s "
                       r"destabilises the model although Abar is Hurwitz.*\|z\| = "
                       + re.escape(f"{rho:.6g}")):
        augmented_design(model, ctl, nn=NNSettings(n_hidden=3), observer_poles=[-60, -61, -62,
                                                                                -63], T=T)
