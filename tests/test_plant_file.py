"""Your own plant on the command line: ``adaug VERB path/to/file.py:NAME``.

The shipped example ``examples/two_mass_drive.py`` runs through every verb, in process
(``adaug.cli.main``). Expected values come from the example's parameters (first principles:
``dh/du = k_t / J_m``; the unmodelled load's decay rate from its characteristic polynomial),
from SciPy, and from FMPy running the exported FMU against the native simulation.
"""

import csv
import json
import re
import textwrap
from pathlib import Path

import numpy as np
import pytest

from adaug.cli import main
from adaug.errors import PlantFileError
from adaug.plant_file import PlantSetup, is_plant_file, load_setup

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = f"{ROOT / 'examples' / 'two_mass_drive.py'}:setup"

#: the example's parameters (examples/two_mass_drive.py)
J_M, J_L, K_S, C_S, K_T, F_C = 2e-3, 1e-3, 5.0, 2e-3, 0.1, 5e-3


def _json(capsys, argv, status=0):
    assert main([*argv, "--json"]) == status
    return json.loads(capsys.readouterr().out)


def test_derive_of_the_example(capsys):
    d = _json(capsys, ["derive", EXAMPLE])
    assert d["relative_degree"]["r"] == 2
    assert d["relative_degree"]["input_coefficient_value_at_origin"] == pytest.approx(
        K_T / J_M, rel=1e-12)
    # the linearisation keeps the plant's integrator (no spring to ground)
    assert d["transfer_function"]["integrators"] == 1
    assert d["transfer_function"]["gain"] == pytest.approx(K_T / J_M, rel=1e-9)
    # zero dynamics at rest: J_l s^2 + (c_s + f_c / 1e-3) s + k_s (tanh slope 1/1e-3)
    expected = np.sort(np.roots([J_L, C_S + F_C / 1e-3, K_S]).real)
    got = np.sort([re for re, _ in d["zero_dynamics"]["eigenvalues"]])
    np.testing.assert_allclose(got, expected, rtol=1e-9)
    assert d["zero_dynamics"]["minimum_phase"] is True
    assert d["uncertainties"]["unmodelled_internal"] == ["z1", "z2"]


def test_design_of_the_example_reports_the_loop_on_the_plant_too(capsys):
    d = _json(capsys, ["design", EXAMPLE])
    assert d["reference_dc_gain"] == pytest.approx(1.0, abs=1e-9)
    where = set(d["sampled_adaptive_loop"])
    assert where == {"model", "two-mass linearised at the origin"}
    for v in d["sampled_adaptive_loop"].values():
        assert v["stable"] and v["spectral_radius"] < 1


@pytest.mark.slow  # adaug verify of the example
def test_verify_of_the_example_reports_the_inconclusive_assumption_and_exits_0(capsys):
    d = _json(capsys, ["verify", EXAMPLE], status=0)  # inconclusive is not violated
    checks = {c["name"]: c for c in d["checks"]}
    a1 = checks["assumption 1 (unmodelled dynamics z2' = f2(0, z2, 0))"]
    # the friction makes f2 nonlinear: proved only near the origin, at the decay rate of
    # the slower root of the load's characteristic polynomial
    slow = -max(np.roots([J_L, C_S + F_C / 1e-3, K_S]).real)
    assert a1["status"] == "inconclusive" and a1["margin"] == pytest.approx(slow, rel=1e-6)
    assert a1["advice"]
    a2 = checks["assumption 2 (condition (17))"]
    assert a2["status"] == "holds"
    # |dh/du| / 2 < |b|: margin b - (k_t / J_m) / 2 with b of the rigid-body model
    b = K_T / (J_M + J_L)
    assert a2["margin"] == pytest.approx(b - K_T / J_M / 2, rel=1e-3)
    assert [n for n, c in checks.items() if c["required"] and c["status"] != "holds"] == [
        a1["name"]]


@pytest.mark.slow  # three compiled runs
def test_run_of_the_example_is_an_ablation(capsys, tmp_path):
    d = _json(capsys, ["run", EXAMPLE, "square-wave", "--out", str(tmp_path)])
    assert d["modes"] == ["linear", "linear-integral", "nn-frozen", "nn-linearised", "adaptive"]
    m = d["metrics"]
    assert not any(v["diverged"] for v in m.values())
    # without u_dc and with zero initial weights the frozen network adds nothing
    assert m["nn-frozen"]["rms_error"] == m["linear"]["rms_error"]
    assert m["adaptive"]["rms_error"] < 0.5 * m["linear"]["rms_error"]
    # what the README says of the ablation: the network is its first-order model here
    assert m["nn-linearised"]["rms_error"] == pytest.approx(m["adaptive"]["rms_error"],
                                                            rel=1e-3)
    assert m["linear-integral"]["rms_error"] > 2 * m["adaptive"]["rms_error"]
    files = {k: Path(v) for k, v in d["files"].items()}
    assert all(p.is_file() for p in files.values())
    with np.load(files["adaptive"]) as z:
        t, y, y_l = z["t"], z["y"], z["y_l"]
    assert t[-1] == pytest.approx(16.0) and len(t) == 16001  # the example's t_final
    # the saved record reproduces the reported metric
    assert np.sqrt(np.mean((y - y_l) ** 2)) == pytest.approx(m["adaptive"]["rms_error"],
                                                             rel=1e-12)
    # the numbers the README states for this run
    readme = (ROOT / "README.md").read_text()
    stated = re.search(r"square\s+wave (\d\.\d+) rad with the linear controller alone and "
                       r"with the NN frozen, (\d\.\d+) rad adapting\s+\((\d\.\d)×", readme)
    assert stated, "the README's measured numbers of the example are missing"
    lin, ada, ratio = map(float, stated.groups())
    assert m["linear"]["rms_error"] == pytest.approx(lin, abs=1e-4)
    assert m["adaptive"]["rms_error"] == pytest.approx(ada, abs=1e-4)
    assert m["linear"]["rms_error"] / m["adaptive"]["rms_error"] == pytest.approx(ratio, abs=0.1)


@pytest.mark.slow  # compiles an FMU, runs it in FMPy
def test_export_fmu_of_the_example_runs_the_native_loop(capsys, tmp_path):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    from adaug.sim import simulate_design

    fmu = tmp_path / "loop.fmu"
    d = _json(capsys, ["export-fmu", EXAMPLE, "-o", str(fmu)])
    assert d["what"] == "closed-loop" and fmu.is_file()
    assert validate_fmu(str(fmu)) == []
    setup = load_setup(EXAMPLE)
    res = simulate_fmu(str(fmu), stop_time=1.0, output_interval=setup.design.T,
                       start_values={"y_c": 0.5}, output=["y"])
    native = simulate_design(setup.design, setup.plant, t_final=1.0, y_c=0.5)
    np.testing.assert_allclose(res["y"], native["y"], rtol=0, atol=1e-12)


@pytest.mark.slow  # compiles the controller
def test_codegen_of_the_example(capsys, tmp_path):
    d = _json(capsys, ["codegen", EXAMPLE, "-o", str(tmp_path)])
    header = (tmp_path / "adaug_two_mass_drive.h").read_text()
    for fn in ("adaug_two_mass_drive_init", "adaug_two_mass_drive_step",
               "adaug_two_mass_drive_reset"):
        assert fn in header
    assert {Path(p).name for p in d["paths"]} >= {"adaug_two_mass_drive.c",
                                                  "adaug_two_mass_drive.h"}


@pytest.mark.slow  # a campaign of compiled runs
def test_montecarlo_of_the_example(capsys, tmp_path):
    out = tmp_path / "mc.csv"
    argv = ["montecarlo", EXAMPLE, "step", "--samples", "3", "--t-final", "1", "--param",
            "J_l=uniform(0.8,1.25)", "--out", str(out), "--spec", "rms_error<=1"]
    s = _json(capsys, argv)
    assert s["samples"] == 3 and s["fraction_within_bounds"] == 1.0
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 3
    assert all(0.8 <= float(r["factor_J_l"]) <= 1.25 for r in rows)
    # the same seed gives the same table
    first = out.read_text()
    _json(capsys, argv)
    assert out.read_text() == first


# ------------------------------------------------------------------------ bad plant files
def _file(tmp_path, body: str) -> str:
    p = tmp_path / "myplant.py"
    p.write_text(textwrap.dedent(body))
    return str(p)


def _one_line_error(capsys, argv) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err


def test_a_syntax_error_is_one_line_with_file_and_line(capsys, tmp_path):
    f = _file(tmp_path, """\
        import adaug

        def setup(:
            pass
        """)
    err = _one_line_error(capsys, ["verify", f"{f}:setup"])
    assert re.search(rf"{re.escape(f)}:3: SyntaxError while importing the file", err), err


def test_an_exception_in_the_function_names_its_line(capsys, tmp_path):
    f = _file(tmp_path, """\
        def helper():
            return 1 / 0

        def setup():
            return helper()
        """)
    err = _one_line_error(capsys, ["derive", f"{f}:setup"])
    assert f"{f}:2: ZeroDivisionError in setup(): division by zero" in err


def test_an_adaug_error_raised_from_the_users_call_names_the_users_line(capsys, tmp_path):
    f = _file(tmp_path, """\
        import control
        from adaug import LinearNormalForm, LinearController

        def setup():
            model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
            ctl = LinearController.pole_placement(model, model.C, [-1.0], [-10, -11])
            return model, ctl
        """)
    err = _one_line_error(capsys, ["design", f"{f}:setup"])
    assert f"{f}:6: " in err and "in setup()" in err


def test_a_missing_function_lists_those_defined(capsys, tmp_path):
    f = _file(tmp_path, """\
        def make():
            pass
        """)
    err = _one_line_error(capsys, ["verify", f"{f}:setup"])
    assert "has no function 'setup' (functions defined there: make)" in err


def test_a_wrong_return_value_states_the_contract(capsys, tmp_path):
    f = _file(tmp_path, """\
        def setup():
            return 42
        """)
    err = _one_line_error(capsys, ["verify", f"{f}:setup"])
    assert "returned int; return adaug.PlantSetup(plant, design, ...)" in err


def test_a_missing_file(capsys, tmp_path):
    err = _one_line_error(capsys, ["verify", f"{tmp_path / 'nope.py'}:setup"])
    assert "nope.py: no such file" in err


@pytest.mark.parametrize("argv, needle", [
    (["design", EXAMPLE, "--variant", "as-printed"], "--variant: only for the paper's cases"),
    (["run", EXAMPLE, "step", "--fault", "noise"], "--fault: only for the paper's cases"),
    (["run", EXAMPLE, "ramp"], "unknown scenario 'ramp' of two_mass_drive; choose from step, "
                               "square-wave"),
    (["run", EXAMPLE, "step", "--t-final=-1"], "'-1' is not a positive, finite number"),
    (["run", "torsional-bottom", "tracking", "--t-final", "3"],
     "--t-final: the paper's scenarios have the horizons of its figures"),
])
def test_options_that_do_not_apply_are_refused(capsys, tmp_path, argv, needle):
    err = _one_line_error(capsys, [*argv, "--out", str(tmp_path)] if argv[0] == "run"
                          else argv)
    assert needle in err, err


def test_an_unknown_case_names_both_forms(capsys):
    assert main(["verify", "crane"]) == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'crane'" in err and "path/to/file.py:NAME" in err


def test_is_plant_file():
    assert is_plant_file("a/b.py:setup") and is_plant_file("C:/x/b.py:f")
    assert not is_plant_file("torsional-bottom") and not is_plant_file("b.py:")
    assert not is_plant_file("b.txt:setup")


def test_plant_setup_checks_its_fields():
    setup = load_setup(EXAMPLE)
    with pytest.raises(PlantFileError, match="PlantSetup.plant must be a SymbolicPlant"):
        PlantSetup("plant", setup.design)
    with pytest.raises(PlantFileError, match=r"scenario 'x': unknown key\(s\) \['yc'\]"):
        PlantSetup(setup.plant, setup.design, scenarios={"x": {"yc": 1.0}})
    with pytest.raises(PlantFileError, match="t_final must be a finite number"):
        PlantSetup(setup.plant, setup.design, t_final=float("nan"))
    # the built-in square wave: amplitude `command`, two periods per run
    sq = setup.scenario("square-wave", t_final=8.0)
    t = np.array([0.0, 1.9, 2.1, 4.0, 6.5])
    np.testing.assert_array_equal(sq["y_c"](t), 0.5 * np.array([1, 1, 0, 1, 0]))
    assert setup.scenario("step") == {"y_c": 0.5, "d": 0.0, "x0": None, "t_final": 16.0}
