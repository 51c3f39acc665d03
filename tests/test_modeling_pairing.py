"""Delta_1, Delta_2 in one set of coordinates (issue 24, point 5).

A two-mass drive measured at the motor (r = 2, n = 4), WITHOUT the rigid-body reduction: the
model from its transfer function has two internal states whose coordinates are those of the
transfer function (N(s) z_1 = y, z_2 = z_1'), not the load's angle and speed. The hand
values below follow from the load equation J_l theta_l'' + c_s theta_l' + k_s theta_l =
c_s theta_m' + k_s theta_m alone.
"""

import control
import numpy as np
import pytest
import sympy as sp

from adaug.errors import ModelError, NormalFormError
from adaug.modeling import (
    LinearNormalForm,
    Parameter,
    ParameterSet,
    from_mechanical,
    linearize,
    normal_form,
    symbolic_linearization,
    uncertainties,
)

VALUES = {"J_m": 2e-3, "J_l": 1e-3, "k_s": 5.0, "c_s": 2e-3, "b_m": 4e-3, "k_t": 0.1,
          "f_c": 5e-3, "f_m": 3e-3}
EPS_V = 1e-3  # rad/s, the tanh's velocity scale


def drive(**overrides):
    """Two-mass drive, load Coulomb friction f_c, motor Coulomb friction f_m, at the motor."""
    tm, tl, wm, wl, am, al, u = sp.symbols("theta_m theta_l omega_m omega_l alpha_m alpha_l u")
    P = {k: sp.Symbol(k, positive=True) for k in VALUES}
    par = ParameterSet.of([Parameter(P[k], overrides.get(k, v), "1", "test")
                           for k, v in VALUES.items()])
    shaft = P["k_s"] * (tm - tl) + P["c_s"] * (wm - wl)
    return from_mechanical(
        "two-mass", q=(tm, tl), qd=(wm, wl), qdd=(am, al), input=u, input_unit="V",
        equations=[P["J_m"] * am + P["b_m"] * wm + shaft + P["f_m"] * sp.tanh(wm / EPS_V)
                   - P["k_t"] * u,
                   P["J_l"] * al - shaft + P["f_c"] * sp.tanh(wl / EPS_V)],
        q_units=("rad", "rad"), outputs=[("theta_m", tm)], regulated="theta_m",
        parameters=par)


FRICTIONLESS = drive(f_c=0.0, f_m=0.0)


@pytest.fixture(scope="module")
def tf_model():
    """The README's path: the model from the linearisation's transfer function (m = n = 4)."""
    model = LinearNormalForm.from_transfer_function(linearize(FRICTIONLESS).transfer_function())
    assert (model.r, model.m, model.T) == (2, 4, None)
    return model


def _points(unc, n=6, seed=0, speed=1.0):
    """(states x, arguments (xi, z1, z2, u)) at random states and inputs."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        x = rng.uniform(-1, 1, 4) * np.array([1.0, 1.0, speed, speed])
        out.append((x, [*unc.truth.to_normal(x), rng.uniform(-5, 5)]))
    return out


def _model_size(model, args):
    """|a| |xi| + |h0| |z1| + |b u|: the size of the terms Delta_1 is a difference of."""
    xi, z, u = np.asarray(args[:2]), np.asarray(args[2:4]), args[-1]
    return (np.abs(model.a) @ np.abs(xi) + np.abs(model.h0) @ np.abs(z)
            + abs(model.b * u)) / abs(model.b)


@pytest.mark.slow  # symbolic uncertainties of a 4th-order plant
def test_frictionless_plant_against_its_own_linearisation_has_no_uncertainty(tf_model):
    U = uncertainties(normal_form(FRICTIONLESS), tf_model)
    assert U.pairing.startswith("derived: the model is the linearisation")
    fn = U.numeric()
    for _, args in _points(U):
        assert abs(fn["delta1"](*args)) <= 1e-9 * _model_size(tf_model, args)
        z = np.abs(args[2:4])
        scale = np.abs(tf_model.F0) @ z + np.abs(tf_model.G0) @ np.abs(args[:2])
        assert np.all(np.abs(fn["delta2"](*args)) <= 1e-9 * scale)
    # the failing case of the issue: pairing the model's z_l with the load's angle and speed
    # as they are (the old default) leaves a Delta_1 of the size of the model's own terms
    wrong = uncertainties(normal_form(FRICTIONLESS), tf_model, modelled=[0, 1]).numeric()
    big = [abs(wrong["delta1"](*a)) / _model_size(tf_model, a) for _, a in _points(U)]
    assert max(big) > 0.1


def test_derived_internal_coordinates_are_the_transfer_functions_hand_values(tf_model):
    """N(s) zl1 = y with N = s^2 + (c_s/J_l) s + k_s/J_l and zl2 = zl1', so from the load
    equation theta_l = (k_s zl1 + c_s zl2) / J_l and omega_l = theta_l'."""
    U = uncertainties(normal_form(FRICTIONLESS), tf_model)
    J_l, k_s, c_s = VALUES["J_l"], VALUES["k_s"], VALUES["c_s"]
    n0, n1 = k_s / J_l, c_s / J_l
    rng = np.random.default_rng(3)
    for _ in range(5):
        xi1, xi2, z1, z2 = rng.uniform(-1, 1, 4)
        x = U.truth.from_normal([xi1, xi2, z1, z2])
        theta_l = (k_s * z1 + c_s * z2) / J_l
        omega_l = (k_s * z2 + c_s * (xi1 - n0 * z1 - n1 * z2)) / J_l
        assert x == pytest.approx([xi1, theta_l, xi2, omega_l], rel=1e-9, abs=1e-9)
    assert [str(s) for s in U.z1] == ["zl1", "zl2"] and U.z2 == ()


@pytest.mark.slow  # symbolic uncertainties of a 4th-order plant
def test_load_friction_is_unmatched_in_the_models_coordinates(tf_model):
    """Friction at the load enters the load equation only: Delta_1 = 0, and Delta_2 is the
    friction torque mapped into (zl1, zl2) by the inverse of d(theta_l, omega_l)/d(zl)."""
    plant = drive(f_m=0.0)
    with pytest.raises(ModelError, match=r"not the linearisation of 'two-mass'.*"
                                         r"from_normal_form\(normal_form\(symbolic_"
                                         r"linearization\(plant\)\)\)"):
        uncertainties(normal_form(plant), tf_model)  # its linearisation has the tanh's slope
    U = uncertainties(normal_form(plant), tf_model, linear_plant=FRICTIONLESS)
    J_l, k_s, c_s, f_c = (VALUES[k] for k in ("J_l", "k_s", "c_s", "f_c"))
    M = np.array([[k_s, c_s], [-c_s * k_s / J_l, k_s - c_s**2 / J_l]]) / J_l
    fn = U.numeric()
    for x, args in _points(U, speed=0.01):
        assert abs(fn["delta1"](*args)) <= 1e-9 * _model_size(tf_model, args)
        hand = np.linalg.solve(M, [0.0, -f_c * np.tanh(x[3] / EPS_V) / J_l])
        assert np.asarray(fn["delta2"](*args), dtype=float) == pytest.approx(
            hand, rel=1e-6, abs=1e-9 * np.abs(hand).max())


def test_motor_friction_is_matched_delta1_is_the_friction_torque_in_volts(tf_model):
    """Friction at the motor enters xi_2' = h: Delta_1 = (h - h_lin) / b = -f_m tanh(w_m /
    eps) / J_m / (k_t / J_m) = -f_m tanh(xi_2 / eps) / k_t (V), and Delta_2 = 0."""
    plant = drive(f_c=0.0)
    U = uncertainties(normal_form(plant), tf_model, linear_plant=FRICTIONLESS)
    assert tf_model.b == pytest.approx(VALUES["k_t"] / VALUES["J_m"], rel=1e-12)
    fn = U.numeric()
    for _, args in _points(U, speed=0.01):
        hand = -VALUES["f_m"] * np.tanh(args[1] / EPS_V) / VALUES["k_t"]
        assert fn["delta1"](*args) == pytest.approx(hand, rel=1e-7, abs=1e-12)
        assert np.all(np.abs(fn["delta2"](*args)) <= 1e-9 * (1 + np.abs(args[:4]).max()))


def test_physics_path_keeps_the_plants_own_coordinates():
    """from_normal_form(normal_form(symbolic_linearization(plant))): the model's coordinates
    are the plant's states, z_l = (theta_l, omega_l); Delta_2 = (0, -f_c tanh(w_l/eps)/J_l)."""
    plant = drive(f_m=0.0)
    model = LinearNormalForm.from_normal_form(normal_form(symbolic_linearization(FRICTIONLESS)))
    U = uncertainties(normal_form(plant), model)
    assert "plant's own internal coordinates" in U.pairing
    assert U.truth.z_map == normal_form(plant).z_map
    fn = U.numeric()
    for x, args in _points(U, speed=0.01):
        assert abs(fn["delta1"](*args)) <= 1e-9 * _model_size(model, args)
        hand = [0.0, -VALUES["f_c"] * np.tanh(x[3] / EPS_V) / VALUES["J_l"]]
        assert np.asarray(fn["delta2"](*args), dtype=float) == pytest.approx(hand, abs=1e-9)


def test_a_reduced_model_with_internal_states_is_refused_unless_the_map_is_given():
    """A third-order model K (s + c) / (s (s^2 + ...)): one internal state, the plant has two;
    which plant coordinate it stands for is the user's statement."""
    tf = control.tf([50.0, 100.0], [1.0, 3.0, 50.0, 0.0])
    model = LinearNormalForm.from_transfer_function(tf)
    nf = normal_form(FRICTIONLESS)
    with pytest.raises(ModelError, match=r"1 internal states and the plant 2.*reduced model.*"
                                         r"modelled=\[\.\.\.\]"):
        uncertainties(nf, model)
    own = uncertainties(nf, model, internal_map=[sp.Symbol("theta_l")])
    assert "plant's own" in own.pairing and own.z1 == (nf.z_symbols[0],)
    # the shaft's twist theta_l - theta_m: z1 = theta_l - xi1, the load speed completes it
    U = uncertainties(nf, model, internal_map=[sp.Symbol("theta_l") - sp.Symbol("theta_m")])
    assert [str(s) for s in U.z1] == ["zl1"] and [str(s) for s in U.z2] == ["z2"]
    x = np.array([0.1, -0.2, 0.3, 0.4])
    assert U.truth.to_normal(x) == pytest.approx([0.1, 0.3, -0.3, 0.4])
    assert U.truth.from_normal([0.1, 0.3, -0.3, 0.4]) == pytest.approx(x)
    with pytest.raises(NormalFormError, match="not linear in the states"):
        uncertainties(nf, model, internal_map=[sp.Symbol("theta_l") ** 2])
    with pytest.raises(NormalFormError, match="see the input"):
        uncertainties(nf, model, internal_map=[sp.Symbol("omega_m")])
    assert uncertainties(nf, model, modelled=[0]).z1 == (nf.z_symbols[0],)


def test_the_derivation_report_says_why_the_uncertainties_are_not_derived(tf_model):
    """``adaug derive`` of a setup whose model cannot be paired: the rest of the derivation,
    and the reason with the constructor to use, instead of an error or wrong Delta's."""
    from adaug.modeling import derivation_dict, derivation_text

    d = derivation_dict(drive(f_m=0.0), tf_model)
    assert d["uncertainties"] is None
    assert "from_normal_form(normal_form(symbolic_linearization" in d["uncertainties_note"]
    assert "uncertainties (eqs. (5), (6)): not derived" in derivation_text(d)
    ok = derivation_dict(FRICTIONLESS, tf_model)["uncertainties"]
    assert ok["pairing"].startswith("derived") and ok["modelled_internal"] == ["zl1", "zl2"]
