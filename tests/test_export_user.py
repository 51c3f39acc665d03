"""FMUs of a user's own design and plant (not a built-in case)."""

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from adaug.errors import ExportError
from adaug.export.fmu import export_fmu
from adaug.sim.design_loop import simulate_design
from adaug.synthesis import NNSettings, augmented_design
from adaug.synthesis.controller import LinearController


@pytest.fixture(scope="module")
def user():
    # the model of torsional-bottom with its truth plant, assembled through the public API
    from adaug.paper import get_case

    case = get_case("torsional-bottom")
    model = case.model
    ctl = LinearController.pole_placement(model, model.C, [-3 + 2j, -3 - 2j], [-15, -16])
    design = augmented_design(model, ctl, observer_poles=[-40 + 40j, -40 - 40j],
                              nn=NNSettings(n_hidden=3, n_u=1, n_y=2, gamma_M=0.2,
                                            gamma_N=0.2, k=1.0), name="My Drive #1")
    return design, case.truth


@pytest.mark.slow  # exports and compiles an FMU
def test_user_design_exports_a_valid_fmu(user, tmp_path):
    design, plant = user
    exp = export_fmu(design, tmp_path / "loop.fmu", what="closed-loop", plant=plant)
    assert validate_fmu(str(exp.path)) == []
    assert exp.identifier == "adaug_my_drive_1_closed_loop"
    res = simulate_fmu(str(exp.path), stop_time=0.5, output_interval=design.T,
                       start_values={"y_c": 0.1}, output=["y"])
    native = simulate_design(design, plant, t_final=0.5, y_c=0.1)
    np.testing.assert_allclose(res["y"], native["y"], rtol=0, atol=1e-12)


def test_user_design_needs_its_plant(user, tmp_path):
    design, _ = user
    with pytest.raises(ExportError, match="needs its plant"):
        export_fmu(design, tmp_path / "x.fmu")
    with pytest.raises(ExportError, match=r"expected an AugmentedDesign to export; found str "
                                          r"'cart-pendulum'.*adaug.paper.export_case_fmu"):
        export_fmu("cart-pendulum", tmp_path / "x.fmu", plant=user[1])


def test_a_plant_parameter_named_like_an_fmu_variable_is_refused():
    """The plant's parameters become FMU parameters: a name an input, output or other
    parameter already has would make two variables of one name."""
    import sympy as sp

    from adaug.export import fmu_model
    from adaug.modeling import (
        LinearNormalForm,
        Parameter,
        ParameterSet,
        from_mechanical,
        linearize,
    )

    x, v, a, F, m = sp.symbols("x v a F u_max")
    cart = from_mechanical("cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - F],
                           input=F, input_unit="N", q_units=("m",), outputs=[("x", x)],
                           regulated="x",
                           parameters=ParameterSet.of([Parameter(m, 2.0, "kg", "test")]))
    model = LinearNormalForm.from_transfer_function(linearize(cart).transfer_function())
    ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-10, -11])
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=3, n_y=2),
                              observer_poles=[-30, -31])
    with pytest.raises(ExportError, match=r"FMU variable name\(s\) u_max used twice .*"
                                          r"rename it"):
        fmu_model(design, cart)


@pytest.mark.slow  # exports and compiles an FMU
def test_the_plant_file_fmu_equals_adaug_run_bit_for_bit(tmp_path):
    """``adaug export-fmu`` and ``adaug run ... square-wave --mode adaptive`` of
    ``examples/two_mass_drive.py:setup``: the FMU stepped at T with the scenario's command
    gives the run's y at every one of its 16001 samples, bit for bit."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from adaug.plant_file import load_setup
    from adaug.sim import ablation

    setup = load_setup("examples/two_mass_drive.py:setup")
    sc = setup.scenario("square-wave", None)
    ab = ablation(setup.design, setup.plant, modes=("adaptive",), name=setup.name,
                  bounds=setup.run_bounds(sc["x0"], None), **sc)
    ref = ab.runs["adaptive"]
    t = np.asarray(ref.t)
    y_c = sc["y_c"](t) if callable(sc["y_c"]) else np.full(t.size, float(sc["y_c"]))
    exp = export_fmu(setup.design, tmp_path / "two_mass.fmu", plant=setup.plant,
                     name=setup.name)
    md = read_model_description(str(exp.path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(exp.path)),
                    modelIdentifier=exp.identifier, instanceName="two-mass")
    fmu.instantiate()
    fmu.setupExperiment(startTime=float(t[0]))
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    got = np.empty(t.size)
    T = setup.design.T
    try:
        for k in range(t.size):
            fmu.setReal([vr["y_c"]], [float(y_c[k])])
            got[k] = fmu.getReal([vr["y"]])[0]
            fmu.doStep(float(t[0]) + k * T, T)
    finally:
        fmu.terminate()
        fmu.freeInstance()
    y = np.asarray(ref["y"]).ravel()
    assert t.size == 16001 and np.ptp(y) > 0.1
    assert np.array_equal(got, y), f"max |dy| {np.max(np.abs(got - y)):.3g}"
