"""A plant the CLI could not derive (issue 24, point 7): branches of the inverse map, a
hand-written inverse checked on the region only, and PlantSetup(inverse=...).

The plant: a pendulum whose bob is measured horizontally by a camera, ``y = L sin(theta)``
(r = 2, n = 2). ``theta = asin(y / L)`` and ``pi - asin(y / L)`` both solve ``y = L sin
theta``: SymPy cannot invert the map uniquely, and before this change ``normal_form`` and
``adaug derive`` stopped with "SymPy could not invert the coordinate map".
"""

import textwrap

import numpy as np
import pytest
import sympy as sp

from adaug.cli import main
from adaug.errors import NormalFormError, PlantFileError
from adaug.modeling import (
    LinearNormalForm,
    Parameter,
    ParameterSet,
    derivation_dict,
    from_mechanical,
    normal_form,
    symbolic_linearization,
)

L_VAL = 0.5
XI1, XI2 = sp.Symbol("xi1", real=True), sp.Symbol("xi2", real=True)


def bob():
    th, om, al, tau = sp.symbols("theta omega alpha tau")
    L, g, m = sp.symbols("L g m", positive=True)
    return from_mechanical(
        "bob", q=(th,), qd=(om,), qdd=(al,), input=tau, input_unit="N*m",
        equations=[m * L**2 * al + m * g * L * sp.sin(th) - tau], q_units=("rad",),
        outputs=[("x", L * sp.sin(th))], regulated="x",
        parameters=ParameterSet.of([Parameter(L, L_VAL, "m", "test"),
                                    Parameter(g, 9.81, "m/s^2", "test"),
                                    Parameter(m, 0.2, "kg", "test")]))


#: valid for |theta| < pi/2 only (cos written as a square root): no Abs
HAND = [sp.asin(XI1 / L_VAL), XI2 / sp.sqrt(L_VAL**2 - XI1**2)]
REGION = {"theta": (1.0, 1.5), "omega": (-2.0, 2.0), "tau": (-5.0, 5.0)}


def _inverts(nf, points):
    for x in points:
        assert nf.from_normal(nf.to_normal(x)) == pytest.approx(x, rel=1e-9, abs=1e-12)


def test_the_branch_that_inverts_the_map_near_the_operating_point_is_kept():
    nf = normal_form(bob())
    assert (nf.r, nf.z_symbols) == (2, ())
    # theta = asin(y / L) and omega = y' / (L cos theta), by hand
    y, yd = 0.2, -0.3
    theta = np.arcsin(y / L_VAL)
    assert nf.from_normal([y, yd]) == pytest.approx([theta, yd / (L_VAL * np.cos(theta))])
    _inverts(nf, [np.array([0.4, 1.0]), np.array([-1.2, -0.5])])


def test_choosing_a_branch_that_does_not_invert_the_map_is_refused():
    nf = normal_form(bob())
    branches = 2  # asin and pi - asin, in SymPy's order
    refused = 0
    for k in range(branches):
        try:
            chosen = normal_form(bob(), branch=k)
        except NormalFormError as exc:
            assert "does not invert" in str(exc)
            refused += 1
        else:
            assert chosen.inverse == nf.inverse
    assert refused == 1
    with pytest.raises(NormalFormError, match=r"branch = 5 but SymPy finds 2 inverse\(s\)"):
        normal_form(bob(), branch=5)


def test_a_hand_inverse_is_checked_on_the_region_only():
    """About theta = 1.3 the default probes reach 1.8 rad > pi/2, where HAND is the other
    branch: refused, the issue's failing case; on the region (1.0, 1.5) it holds."""
    with pytest.raises(NormalFormError, match=r"does not invert x -> \(xi, z\).*near the "
                                              r"operating point.*region="):
        normal_form(bob(), inverse=HAND, x0=[1.3, 0.0])
    nf = normal_form(bob(), inverse=HAND, x0=[1.3, 0.0], region=REGION)
    _inverts(nf, [np.array([1.1, 0.7]), np.array([1.45, -1.9])])
    # and a wrong inverse is still refused on the region, at a point of it
    with pytest.raises(NormalFormError, match=r"on the region"):
        normal_form(bob(), inverse=[sp.pi - sp.asin(XI1 / L_VAL), HAND[1]], x0=[1.3, 0.0],
                    region=REGION)


@pytest.mark.slow  # SymPy's solve on a map it cannot invert
def test_a_map_sympy_cannot_invert_says_how_to_pass_the_inverse():
    x, v, a, u = sp.symbols("x v a u")
    k = sp.Symbol("k", positive=True)
    plant = from_mechanical(
        "odd", q=(x,), qd=(v,), qdd=(a,), input=u, input_unit="N", equations=[a + k * x - u],
        q_units=("m",), outputs=[("y", x + sp.sin(x) / 2)], regulated="y",
        parameters=ParameterSet.of([Parameter(k, 1.0, "N/m", "test")]))
    with pytest.raises(NormalFormError, match=r"SymPy could not invert the coordinate map; "
                                              r"pass inverse=\[x\(xi, z\), v\(xi, z\)\] \(to "
                                              r"normal_form, SymbolicPlant.with_normal_form or "
                                              r"PlantSetup\(inverse=...\)\)"):
        normal_form(plant)


def test_the_plant_carries_its_inverse_to_every_normal_form():
    plant = bob().with_normal_form(inverse=HAND, region=REGION)
    nf = normal_form(plant, x0=[1.3, 0.0])
    assert nf.inverse == tuple(HAND)
    assert normal_form(plant.with_values(m=0.3), x0=[1.3, 0.0]).inverse == tuple(HAND)
    # another regulated output drops them (they belong to this output's normal form)
    th = plant.states[0]
    assert plant.with_outputs([("theta", th)], "theta").coordinate_hints is None


def _design():
    from adaug.synthesis import LinearController, NNSettings, augmented_design

    model = LinearNormalForm.from_normal_form(normal_form(symbolic_linearization(bob())))
    ctl = LinearController.pole_placement(model, model.C, [-4.0, -5.0], [-20.0, -21.0])
    return augmented_design(model, ctl, nn=NNSettings(n_hidden=3), observer_poles=[-60, -61])


@pytest.mark.slow  # derives a plant file
def test_plant_setup_takes_the_inverse_and_derive_runs(tmp_path, capsys):
    from adaug import PlantSetup

    region = {"theta": (-1.2, 1.2), "omega": (-3.0, 3.0), "tau": (-5.0, 5.0)}
    setup = PlantSetup(bob(), _design(), region=region, inverse=HAND)
    assert normal_form(setup.plant).inverse == tuple(HAND)
    d = derivation_dict(setup.plant, setup.design.model)
    assert d["relative_degree"]["r"] == 2
    with pytest.raises(PlantFileError, match=r"PlantSetup.inverse: .*branch = 7"):
        PlantSetup(bob(), _design(), region=region, inverse=7)
    path = tmp_path / "bob_plant.py"
    path.write_text(textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(tmp_path.parent)!r})
        import sympy as sp
        from adaug import PlantSetup
        sys.path.insert(0, {str(__import__("pathlib").Path(__file__).parent)!r})
        from test_modeling_inverse import HAND, _design, bob

        def setup():
            return PlantSetup(bob(), _design(), region={region!r}, inverse=HAND)
        """))
    assert main(["derive", f"{path}:setup"]) == 0
    assert "relative degree" in capsys.readouterr().out.lower()
