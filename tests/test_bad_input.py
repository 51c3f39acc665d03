"""Bad input fails with an adaug error naming the problem and the fix; robustness properties.

The command line: exit status 2 and one readable line on stderr (no traceback) for every
class of bad input. The entry points: the adaug error class and its message. Properties
(hypothesis, few examples): random stable plants and controllers either design consistently
(Abar against python-control's closed loop, a bounded simulation of the model as its own
truth) or raise an adaug error; a seed gives bit-identical simulations.
"""

import math
import re
import subprocess
import sys

import control
import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adaug.errors import (
    AdaugError,
    DimensionError,
    NotHurwitzError,
    ParameterError,
    RelativeDegreeError,
    UnknownNameError,
    UnobservableError,
)
from adaug.modeling import Parameter, ParameterSet, SymbolicPlant
from adaug.modeling.linear_normal_form import LinearNormalForm
from adaug.modeling.relative_degree import relative_degree
from adaug.paper import design_for_case, get_case
from adaug.synthesis import LinearController, PoleRegion, lmi_observer_gain
from adaug.synthesis.design import augmented_design
from adaug.synthesis.nn import NNSettings
from adaug.synthesis.poles import spectrum_distance

CASE = "torsional-bottom"


def cli(*args):
    return subprocess.run([sys.executable, "-m", "adaug.cli", *args], capture_output=True,
                          text=True, timeout=120)


# ------------------------------------------------------------------------ the command line
@pytest.fixture(scope="module")
def a_file(tmp_path_factory):
    f = tmp_path_factory.mktemp("bad") / "a-file"
    f.write_text("not a directory")
    return f


CLI_CASES = [
    ("unknown scenario", ["run", CASE, "nope"],
     r"^adaug run: error: unknown scenario 'nope' for torsional-bottom; use one of tracking, "
     r"disturbance$"),
    ("mode not compared", ["run", "cart-pendulum", "square-wave", "--mode", "open"],
     r"compares the modes adaptive, linear, linear-integral, nn-frozen, nn-linearised, not "
     r"'open'$"),
    ("unknown fault", ["run", CASE, "tracking", "--fault", "wind"],
     r"^adaug run: error: unknown fault 'wind'; use one of noise, quantisation, saturation"),
    ("malformed fault value", ["run", CASE, "tracking", "--fault", "noise=lots"],
     r"cannot read the value 'lots' as a number; write noise=<number in quanta>"),
    ("negative fault value", ["run", CASE, "tracking", "--fault", "saturation=-2"],
     r"saturation: the value must be > 0 V, found -2$"),
    ("NaN fault value", ["run", CASE, "tracking", "--fault", "dropout=nan"],
     r"dropout: the value must be a finite number \(s\), found nan$"),
    ("out-of-range fault value", ["run", CASE, "tracking", "--fault", "delay=3"],
     r"delay: the value must be 1 \(one sample"),
    ("repeated fault", ["run", CASE, "tracking", "--fault", "noise", "--fault", "noise=2"],
     r"noise given more than once; give each fault once$"),
    ("unknown design variant", ["design", CASE, "--variant", "fast"],
     r"^adaug design: error: unknown variant 'fast' of 'torsional-bottom'"),
]


def cli_in_process(capsys, *args) -> tuple[int, str, str]:
    """``adaug ARGS`` through :func:`adaug.cli.main` in this process (exit status, stdout,
    stderr): the same code path as the command without a Python start-up per case;
    ``test_cli_debug_shows_the_traceback`` and ``test_cli_unknown_case_is_a_usage_error``
    run the real command."""
    from adaug.cli import main

    status = main(list(args))  # usage errors too return 2 (not SystemExit)
    out = capsys.readouterr()
    return status, out.out, out.err


@pytest.mark.parametrize("label, args, pattern", CLI_CASES, ids=[c[0] for c in CLI_CASES])
def test_cli_bad_input_is_one_line_exit_2(label, args, pattern, capsys):
    status, out, err = cli_in_process(capsys, *args)
    assert status == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert re.search(pattern, lines[0]), lines[0]
    assert out == ""


@pytest.mark.slow  # several adaug processes
def test_cli_bad_input_as_a_process_is_one_line_exit_2():
    res = cli("run", CASE, "tracking", "--fault", "wind")
    assert res.returncode == 2 and res.stdout == ""
    assert re.fullmatch(r"adaug run: error: unknown fault 'wind'; use one of .*\n", res.stderr)


@pytest.mark.slow  # CLI start-up and a design
def test_cli_unwritable_output_directory_fails_before_simulating(a_file):
    res = cli("run", CASE, "tracking", "--out", str(a_file / "sim"))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert re.fullmatch(r"adaug run: error: cannot write to the output directory .*a-file/sim: "
                        r"Not a directory; choose a writable directory \(--out / -o\)\n",
                        res.stderr), res.stderr
    res = cli("codegen", CASE, "-o", str(a_file / "c"))
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1
    # the output path is checked before any work, as run's is (issue 27 R10)
    assert re.fullmatch(r"adaug codegen: error: cannot write to the output directory "
                        r".*a-file/c: Not a directory; choose a writable directory "
                        r"\(--out / -o\)\n", res.stderr), res.stderr


def test_cli_unknown_case_is_a_usage_error():
    res = cli("run", "crane", "tracking")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "invalid choice: 'crane'" in res.stderr


@pytest.mark.slow  # an adaug process that designs a case
def test_cli_debug_shows_the_traceback():
    res = cli("--debug", "run", CASE, "tracking", "--fault", "wind")
    assert res.returncode == 2
    assert "Traceback" in res.stderr and "UnknownNameError" in res.stderr


# ------------------------------------------------------------------------ entry points
x, v, u = sp.symbols("x v u", real=True)
k = sp.Symbol("k", positive=True)


def _plant(dynamics, output=x):
    return SymbolicPlant(name="p", states=(x, v), state_units=("m", "m/s"), input=u,
                         input_unit="N", dynamics=sp.Matrix(dynamics), outputs=(("y", output),),
                         regulated="y",
                         parameters=ParameterSet.of([Parameter(k, 2.0, "N/m", "test")]))


def _motor():
    model = LinearNormalForm.from_transfer_function(control.tf([2.0], [1.0, 1.0, 0.0]))
    return model, LinearController.lead(1.0, 10.0, 1.0)


def _nan_override():
    get_case(CASE).truth.with_values(J3=math.nan)


def _negative_override():
    get_case(CASE).truth.with_values(J3=-0.01)


def _unknown_override():
    get_case(CASE).truth.with_values(J9=1.0)


def _non_hurwitz():
    model, _ = _motor()
    augmented_design(model, LinearController.lead(-1.0, 10.0, 1.0), nn=NNSettings(n_hidden=2),
                     observer_poles=[-30.0, -31.0])


def _unobservable():
    lmi_observer_gain(np.diag([0.99, 0.98]), np.array([[1.0, 0.0]]),
                      PoleRegion(alpha=1.0, radius=100.0), 1e-3)


def _rd_not_defined():
    relative_degree(_plant([v, -k * x + x * u]), x0=[0.0, 0.0])


def _rd_infinite():
    relative_degree(_plant([v, -k * v]))


def _sample_time_too_long():
    model, ctl = _motor()
    augmented_design(model, ctl, nn=NNSettings(n_hidden=2, delay=0.02),
                     observer_poles=[-300.0, -310.0], T=0.01)


def _outputs_mismatch():
    from adaug.sim.design_loop import design_closed_loop

    design_closed_loop(design_for_case(CASE), get_case("cart-pendulum").truth)


def _x0_mismatch():
    from adaug.sim.design_loop import simulate_design

    simulate_design(design_for_case(CASE), get_case(CASE).truth, t_final=0.01, x0=[0.0],
                    compile=False)


def _unknown_scenario_case():
    from adaug.paper.scenarios import get_scenario

    get_scenario("crane", "tracking")


def _unknown_mode():
    from adaug.paper.faults import simulate_faults

    simulate_faults(CASE, "tracking", (), t_final=0.01, mode="fast")


ENTRY_CASES = [
    ("NaN parameter override", _nan_override, ParameterError, r"J3 = nan is not finite"),
    ("negative parameter override", _negative_override, ParameterError,
     r"J3 = -0.01 kg\*m\^2 is a mass or inertia and must be > 0"),
    ("unknown parameter override", _unknown_override, ParameterError,
     r"cannot override unknown parameter\(s\) J9; known: J1"),
    ("non-Hurwitz Abar", _non_hurwitz, NotHurwitzError, r"Hurwitz"),
    ("unobservable pair", _unobservable, UnobservableError, r"not observable"),
    ("relative degree not defined at the point", _rd_not_defined, RelativeDegreeError,
     r"not defined there.*pick another operating point"),
    ("relative degree infinite", _rd_infinite, RelativeDegreeError,
     r"relative degree is infinite.*choose another output"),
    ("sample time too long", _sample_time_too_long, ParameterError,
     r"observer poles -310, -300 are too fast for the sample time T = 0.01 s: "
     r"T \|lambda\| = 3.1 > 1; use T <= 0.00323 s or slower observer poles"),
    ("plant outputs do not match the design", _outputs_mismatch, DimensionError,
     r"reads 1 measured output\(s\) but plant .* has 2"),
    ("initial state of the wrong size", _x0_mismatch, DimensionError,
     r"x0 must have 6 entries \(the states of torsional-bottom: theta1, .*\), found 1"),
    ("unknown case", _unknown_scenario_case, UnknownNameError,
     r"unknown case 'crane'; scenarios exist for"),
    ("unknown mode", _unknown_mode, UnknownNameError, r"unknown mode 'fast'; use one of"),
]


@pytest.mark.parametrize("label, call, exc, pattern", ENTRY_CASES,
                         ids=[c[0] for c in ENTRY_CASES])
def test_entry_point_bad_input(label, call, exc, pattern):
    with pytest.raises(exc, match=pattern) as info:
        call()
    assert isinstance(info.value, AdaugError)


# ------------------------------------------------------------------------ properties
def _linear_plant(model: LinearNormalForm) -> SymbolicPlant:
    """The model itself as a symbolic truth: ``x' = A x + B u``, ``y = C x``."""
    return model.to_linear_system().to_plant("random")


@st.composite
def plants_and_controllers(draw):
    n = draw(st.integers(2, 3))
    r = draw(st.integers(1, 2))
    poles = [-draw(st.floats(0.5, 10.0)) for _ in range(n)]
    zeros = [-draw(st.floats(0.5, 10.0)) for _ in range(n - r)]
    gain = draw(st.floats(0.5, 5.0))
    kc = draw(st.floats(0.1, 5.0))
    zc, pc = draw(st.floats(0.5, 5.0)), draw(st.floats(6.0, 20.0))
    return n, r, poles, zeros, gain, kc, zc, pc


@pytest.mark.slow  # designs and runs many random plants
@settings(max_examples=6, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(plants_and_controllers())
def test_random_stable_plants_design_consistently_or_fail_cleanly(spec):
    n, r, poles, zeros, gain, kc, zc, pc = spec
    G = control.tf(gain * np.poly(zeros) if zeros else [gain], np.poly(poles))
    C = control.tf([kc, kc * zc], [1.0, pc])  # e -> u, a lead/lag
    try:
        model = LinearNormalForm.from_transfer_function(G)
        ctl = LinearController.from_control(C)
        design = augmented_design(model, ctl, nn=NNSettings(n_hidden=2, n_u=1, n_y=2),
                                  observer_poles=[-30.0 - 2 * i for i in range(model.m)])
    except AdaugError:
        return
    assert model.r == r and model.m == n
    # Abar against python-control's closed loop of the plant and the controller
    cl = control.feedback(control.ss(G) * control.ss(C), 1)
    assert spectrum_distance(design.reference.eigenvalues, control.poles(cl)) < 1e-6 * max(
        1.0, np.abs(control.poles(cl)).max())
    # the model as its own truth: the linear loop is Abar sampled, so it follows y_l
    from adaug.sim.design_loop import simulate_design

    plant = _linear_plant(model)
    lin = simulate_design(design, plant, t_final=2.0, y_c=1.0, mode="linear", compile=False,
                          bounds={"y": 1e3})
    assert not lin.diverged
    y, yl = lin["y"], lin["y_l"]
    assert np.max(np.abs(y - yl)) <= 0.05 * max(1.0, np.max(np.abs(yl)))
    ada = simulate_design(design, plant, t_final=2.0, y_c=1.0, mode="adaptive", compile=False,
                          bounds={"y": 1e3})
    assert not ada.diverged and np.all(np.isfinite(ada["norm_N"]))


def test_same_inputs_bit_identical_simulation():
    from adaug.sim.design_loop import simulate_design

    design, plant = design_for_case(CASE), get_case(CASE).truth
    rng = np.random.default_rng(3)
    yc = rng.normal(0.0, 0.1, 1001)
    runs = [simulate_design(design, plant, t_final=1.0, y_c=yc, d=0.2) for _ in range(2)]
    for name in runs[0].signals:
        np.testing.assert_array_equal(runs[0][name], runs[1][name])


# ------------------------------------------------------------------------ physical parameters
def test_a_zero_inertia_is_refused_where_it_is_declared():
    """A zero inertia used to pass until SymPy's KeyError 'ComplexInfinity' in linearize."""
    import sympy as sp

    from adaug.modeling import Parameter

    J = sp.Symbol("J")
    for unit in ("kg*m^2", "kg m^2", "kg*m**2", "kg"):
        with pytest.raises(ParameterError, match=r"J = 0.0 .* is a mass or inertia and must "
                                                 r"be > 0.*positive=False"):
            Parameter(J, 0.0, unit, "a typo")
    # a negative inertia is refused even with nonnegative=False; positive=False means it
    with pytest.raises(ParameterError, match="must be > 0"):
        Parameter(J, -1.0, "kg*m^2", "x", nonnegative=False)
    assert Parameter(J, -1.0, "kg*m^2", "meant", nonnegative=False, positive=False).value == -1
    # a zero friction or spring is physical
    assert Parameter(sp.Symbol("f_c"), 0.0, "N*m", "no friction").value == 0.0


def test_a_campaign_drawing_a_zero_inertia_is_refused_before_the_runs():
    from adaug.paper import run_campaign

    with pytest.raises(ParameterError, match=r"draws J3 = 0 <= 0 \(factor 0\)"):
        run_campaign("torsional-bottom", "tracking", samples=2,
                     spreads=["J3=uniform(0,0)"], t_final=0.1)


def test_a_model_with_non_finite_coefficients_is_refused():
    from adaug.errors import DimensionError
    from adaug.modeling import LinearNormalForm

    with pytest.raises(DimensionError, match="a has non-finite entries"):
        LinearNormalForm(a=[float("nan"), 1.0], b=1.0, F0=np.zeros((0, 0)),
                         G0=np.zeros((0, 2)), h0=np.zeros(0))


def test_a_bad_horizon_or_an_improper_transfer_function_is_an_adaug_error():
    import control

    from adaug.errors import DimensionError, RelativeDegreeError
    from adaug.modeling import LinearNormalForm
    from adaug.paper import design_for_case, get_case
    from adaug.sim import simulate_design

    with pytest.raises(RelativeDegreeError, match="not strictly proper"):
        LinearNormalForm.from_transfer_function(control.tf([1, 2, 3], [1, 1]))
    design, plant = design_for_case("torsional-bottom"), get_case("torsional-bottom").truth
    for t_final, needle in ((float("nan"), "t_final must be a finite number of seconds"),
                            (-1.0, "is before t0"), (1e300, "needs 5.96e+295 GiB")):
        with pytest.raises(DimensionError, match=re.escape(needle)):
            simulate_design(design, plant, t_final=t_final)
