"""Messages and exit codes (issue 24, point 8), and the bounds of the CLI and PlantSetup
(point 3).

- the ultimate-bound advice says what can help when lambda_min(Q) <= 2 ||P B|| gamma_1 (giving
  ultimate={...} cannot: the condition does not involve its constants);
- verify_design's docstring and its verdict agree on what "all required checks hold" says;
- ``adaug run cart-pendulum regulation`` exits 0 when every claim passes, the claimed
  divergence after the NN is switched off included (it exited 1);
- ``adaug verify`` exits 0 on an inconclusive required check (the README's plant-file block
  stopped there) and 1 on a violated one, and its ``--help`` says so.
"""

import dataclasses
import json
import textwrap
from pathlib import Path

import pytest

from adaug.cli import main
from adaug.errors import PlantFileError
from adaug.paper import design_for_case
from adaug.plant_file import load_setup
from adaug.verify import Verification, ultimate_bound, verify_design
from adaug.verify.design_checks import advice_for

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = f"{ROOT / 'examples' / 'two_mass_drive.py'}:setup"


def _run(capsys, argv, status):
    assert main(argv) == status
    return capsys.readouterr()


def _one_line(capsys, argv) -> str:
    err = _run(capsys, argv, 2).err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err


# ------------------------------------------------------------------------ (a) the advice
@pytest.mark.slow  # verifies a design
def test_the_ultimate_bound_advice_says_what_can_help():
    d = design_for_case("cart-pendulum")  # its model has internal dynamics: ||P B|| = 75.7
    ub0 = ultimate_bound(d, M_bar=1.0, eps_star=0.0, y_c_max=1.0)
    lam_Q, PB = ub0.numbers["lambda_min_Q"], ub0.numbers["norm_P_B"]
    assert PB > 0
    # gamma_1 past lambda_min(Q) / (2 ||P B||): no bound, whatever M_bar, eps* and y_c_max
    g1 = 2.0 * lam_Q / (2.0 * PB)
    for m_bar in (1.0, 1e-3, 1e3):
        ub = ultimate_bound(d, M_bar=m_bar, eps_star=0.0, y_c_max=1.0, gamma1=g1)
        assert ub.status == "inconclusive" and ub.margin < 0
    advice = advice_for(ub)
    assert "give ultimate=" not in advice
    for what in ("whatever ultimate={...} gives", "lower gamma_1", "shrink Omega",
                 "make the reference model faster", "the scale of Q does not help"):
        assert what in advice, what
    text = Verification("demo", (ub,), (False,)).text()
    assert "(info) ultimate bound (Lyapunov, sigma-modification): no finite bound" in text


@pytest.mark.slow  # verifies a design at several scales
def test_the_scale_of_q_does_not_change_whether_a_bound_exists():
    """What the advice says: P scales with Q, so lambda_min(Q) / ||P B|| does not change."""
    from adaug.synthesis import augmented_design

    d = design_for_case("cart-pendulum")
    ratios = []
    for f in (1.0, 4.0):
        dq = augmented_design(d.model, d.controller, d.C_meas, nn=d.nn,
                              observer_poles=d.observer.requested, Q=d.Q_shape,
                              Q_coordinates=d.Q_coordinates, q_scale=f * d.q_scale, T=d.T,
                              observer=d.observer.kind,
                              u_dc=None if d.compensator is None else d.compensator.weights)
        n = ultimate_bound(dq, M_bar=1.0, eps_star=0.0, y_c_max=1.0).numbers
        ratios.append(n["lambda_min_Q"] / n["norm_P_B"])
    assert ratios[1] == pytest.approx(ratios[0], rel=1e-9)


# ------------------------------------------------------------------------ (b) the docstring
def test_the_verdict_and_the_docstring_agree_on_the_ultimate_bound():
    doc = " ".join(verify_design.__doc__.split())
    assert "then bounds the error" not in doc
    assert ('"All required checks hold" therefore does not say that the error is ultimately '
            "bounded: that is the informational ultimate-bound check") in doc
    # and the verdict is indeed given without it: the bound is informational
    ver = verify_design(design_for_case("torsional-bottom"))
    info = {c.name: req for c, req in ver}
    assert info["ultimate bound (Lyapunov, sigma-modification)"] is False


# ------------------------------------------------------------------------ (c) adaug run
@pytest.mark.slow  # 52 s of the cart
def test_run_exits_0_when_every_claim_passes_a_claimed_divergence_included(capsys, tmp_path):
    out = _run(capsys, ["run", "cart-pendulum", "regulation", "--mode", "adaptive", "--out",
                        str(tmp_path), "--json"], 0).out
    d = json.loads(out)
    assert d["metrics"]["adaptive"]["diverged"] is True  # after the NN is switched off
    # Figs. 10 and 11 (peak |x|, |theta| until the NN is off) and the divergence after it
    assert [c["passed"] for c in d["claims"]] == [True, True, True]
    stated = [c for c in d["claims"] if c["diverges"]]
    assert [c["diverges"] for c in stated] == [["adaptive"]]
    assert stated[0]["measured"] >= 44.6


def test_a_divergence_no_claim_states_is_a_failure():
    from adaug.paper.scenarios import CLAIMS

    stating = {spec.figure: spec.diverges for spec in CLAIMS if spec.diverges}
    assert stating == {"Figs. 10-11": ("adaptive",), "text before eq. (47)": ("linear",)}


# ------------------------------------------------------------------------ (d) adaug verify
def test_verify_help_documents_the_exit_codes(capsys):
    out = _run(capsys, ["verify", "--help"], 0).out
    text = " ".join(out.split())
    assert ("exit status: 0 no required check is violated: all hold, or some are inconclusive "
            "(neither shown to hold nor to fail; reported as such, with what to try); 1 a "
            "required check is violated; 2 bad input") in text


_VIOLATED = """\
    import sympy as sp

    from adaug import (LinearController, LinearNormalForm, NNSettings, Parameter,
                       ParameterSet, PlantSetup, augmented_design, from_mechanical,
                       normal_form)

    def setup():
        x, v, a, u, m = sp.symbols("x v a u m")
        cart = from_mechanical(
            "cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - u], input=u,
            input_unit="N", q_units=("m",), outputs=[("x", x)], regulated="x",
            parameters=ParameterSet.of([Parameter(m, 1.0, "kg", "a 1 kg cart")]))
        model = LinearNormalForm.from_normal_form(normal_form(cart))
        ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-10, -11])
        design = augmented_design(model, ctl, observer_poles=[-30 + 30j, -30 - 30j],
                                  nn=NNSettings(n_hidden=3, n_u=1, n_y=2, gamma_M=0.5,
                                                gamma_N=0.5, k=1.0))
        omega = {"x": (-1, 1), "v": (-5, 5), "u": (-10, 10)}
        return PlantSetup(cart.with_values(m=0.4), design, region=omega)
"""


@pytest.mark.slow  # the interval checks of two setups
def test_verify_exits_0_on_inconclusive_and_1_on_violated(capsys, tmp_path):
    d = json.loads(_run(capsys, ["verify", EXAMPLE, "--json"], 0).out)
    assert d["violated"] == [] and d["exit_status"] == 0
    assert d["inconclusive"] == ["assumption 1 (unmodelled dynamics z2' = f2(0, z2, 0))"]
    text = _run(capsys, ["verify", EXAMPLE], 0).out
    assert ("no required check is violated (exit 0); inconclusive, neither shown to hold nor "
            "to fail: assumption 1") in text
    f = tmp_path / "light_cart.py"
    f.write_text(textwrap.dedent(_VIOLATED))
    d = json.loads(_run(capsys, ["verify", f"{f}:setup", "--json"], 1).out)
    assert "assumption 2 (condition (17))" in d["violated"] and d["exit_status"] == 1
    assert "required checks violated (exit 1): " in _run(capsys, ["verify", f"{f}:setup"],
                                                        1).out


# ------------------------------------------------------------------------ bounds: CLI, setup
def test_plant_setup_bounds_are_checked_and_merged():
    s = load_setup(EXAMPLE)
    with pytest.raises(PlantFileError, match=r"PlantSetup.bounds: unknown signal 'thta_m' "
                                             r"of two-mass; use one of x, y, u, theta_m"):
        dataclasses.replace(s, bounds={"thta_m": 1.0})
    with pytest.raises(PlantFileError, match=r"PlantSetup.bounds\['u'\] = -1: a bound must "
                                             r"be a positive, finite number"):
        dataclasses.replace(s, bounds={"u": -1})
    own = dataclasses.replace(s, bounds={"u": 15.0, "theta_l": (-3, 2)})
    b = own.run_bounds(None, {"u": 12.0})
    assert b["theta_m"] == (-2.0, 2.0) and b["omega_m"] == (-40.0, 40.0)  # twice Omega
    assert b["theta_l"] == (-3.0, 2.0) and b["u"] == (-12.0, 12.0)
    assert b.reasons["theta_l"] == "PlantSetup.bounds"
    assert b.reasons["u"] == "given with --bounds"
    assert b.reasons["theta_m"] == "2 times the verified region [-1, 1] about its centre"


@pytest.mark.parametrize(("argv", "match"), [
    (["--bounds", "theta_m"], "--bounds 'theta_m': write NAME=VALUE (|NAME| <= VALUE) or "
                              "NAME=LO:HI"),
    (["--bounds", "u=big"], "--bounds 'u=big': write NAME=VALUE"),
    (["--bounds", "thta=1"], "--bounds: unknown signal 'thta' of two-mass; use one of x, y, "
                             "u, theta_m"),
    (["--bounds", "u=0"], "--bounds['u'] = 0.0: a bound must be a positive, finite number"),
    (["--bounds", "u=3:-3"], "--bounds['u'] = (3.0, -3.0): need finite lo < hi"),
    (["--bounds", "u=inf"], "--bounds['u'] = inf: a bound must be a positive, finite number"),
])
def test_bad_bounds_on_the_command_line_are_one_line(capsys, tmp_path, argv, match):
    err = _one_line(capsys, ["run", EXAMPLE, "step", "--t-final", "1", "--out",
                             str(tmp_path), *argv])
    assert match in err


def test_bounds_are_refused_for_a_paper_case(capsys, tmp_path):
    for verb in (["run", "torsional-bottom", "tracking"],
                 ["montecarlo", "torsional-bottom", "tracking", "--samples", "1"]):
        err = _one_line(capsys, [*verb, "--bounds", "u=1", "--out",
                                 str(tmp_path / ("x.csv" if verb[0] == "montecarlo" else ""))])
        assert "--bounds: sets the divergence bounds of a plant file's runs" in err


@pytest.mark.slow  # compiled runs of every mode
def test_bounds_on_the_command_line_flag_the_run(capsys, tmp_path):
    out = _run(capsys, ["run", EXAMPLE, "step", "--t-final", "2", "--out", str(tmp_path),
                        "--bounds", "theta_m=0.2,omega_m=30", "--bounds", "u=-12:12"], 1).out
    assert ("adaptive: two_mass: x[theta_m] = 0.20" in out
            and "left its bounds [-0.2, 0.2] (given with --bounds)" in out)
    mc = tmp_path / "mc.csv"
    s = json.loads(_run(capsys, ["montecarlo", EXAMPLE, "step", "--samples", "2", "--t-final",
                                 "2", "--out", str(mc), "--bounds", "theta_m=0.2",
                                 "--spec", "rms_error<=1", "--json"], 0).out)
    assert s["fraction_within_bounds"] == 0.0 and s["fraction_meeting_spec"] == 0.0
