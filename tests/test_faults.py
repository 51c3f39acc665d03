"""Faults: each one does what it says to the loop, the table, the CLI option, determinism."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from adaug.cli import main
from adaug.errors import ParameterError, UnknownNameError
from adaug.paper import CHOICES
from adaug.paper.faults import (
    FAULT_NAMES,
    Fault,
    default_value,
    encoder_quanta,
    fault_table,
    fault_table_markdown,
    parse_fault,
    simulate_faults,
)

CASE, SCN = "torsional-bottom", "tracking"
T_END = 6.5  # covers the event at 5 s and the dropout / gate windows after it
SIM = CHOICES["simulation"]
T = SIM["T"].value
T_EVENT = SIM["fault_event_time"].value


@pytest.fixture(scope="module")
def runs():
    faults = {"nominal": (), "noise": ("noise=2",), "quantisation": ("quantisation=10",),
              "saturation": ("saturation=0.1",), "rate-limit": ("rate-limit=5",),
              "delay": ("delay",), "jitter": ("jitter",), "dropout": ("dropout=0.2",),
              "mass-step": ("mass-step=50",), "nn-init": ("nn-init",), "gate": ("gate=0.5",)}
    return {k: simulate_faults(CASE, SCN, f, t_final=T_END) for k, f in faults.items()}


def _win(t, start, length):
    return (t >= start - 1e-12) & (t < start + length - 1e-12)


def test_parse_fault():
    assert parse_fault("noise", CASE) == Fault("noise", SIM["fault_noise_quanta"].value)
    assert parse_fault(" saturation = 3.5 ", CASE) == Fault("saturation", 3.5)
    assert default_value("saturation", "cart-pendulum") == SIM["cart_u_max"].value
    assert default_value("saturation", CASE) == SIM["torsional_u_max"].value
    assert set(FAULT_NAMES) == {"noise", "quantisation", "saturation", "rate-limit", "delay",
                                "jitter", "dropout", "mass-step", "nn-init", "gate"}


@pytest.mark.parametrize("text, exc, pattern", [
    ("wind", UnknownNameError, r"unknown fault 'wind'; use one of noise, quantisation"),
    ("noise=abc", ParameterError, r"cannot read the value 'abc' as a number; write noise="),
    ("noise=nan", ParameterError, r"finite number"),
    ("saturation=-1", ParameterError, r"saturation: the value must be > 0 V, found -1"),
    ("jitter=1", ParameterError, r"in \[0, 1\)"),
    ("delay=2", ParameterError, r"must be 1 \(one sample"),
    ("", ParameterError, r"NAME or NAME=VALUE"),
])
def test_parse_fault_errors(text, exc, pattern):
    with pytest.raises(exc, match=pattern):
        parse_fault(text, CASE)


def test_repeated_fault_and_bad_seed():
    with pytest.raises(ParameterError, match="noise given more than once"):
        simulate_faults(CASE, SCN, ("noise", "noise=2"), t_final=0.1)
    with pytest.raises(ParameterError, match="seed must be an integer >= 0"):
        simulate_faults(CASE, SCN, (), t_final=0.1, seed=-1)
    with pytest.raises(ParameterError, match="t_final must be finite"):
        simulate_faults(CASE, SCN, (), t_final=math.nan)


def test_encoder_quanta_are_the_stated_resolutions():
    np.testing.assert_allclose(encoder_quanta("cart-pendulum"), [5e-5, math.radians(0.09)])
    np.testing.assert_allclose(encoder_quanta(CASE), [2 * math.pi / 16000])


def test_fault_free_wrapper_is_the_plain_loop(runs):
    from adaug.paper.scenarios import get_scenario, simulate_run

    scn = get_scenario(CASE, SCN)
    plain = simulate_run(scn, scn.runs[0], t_final=T_END, encoders=False)
    nom = runs["nominal"]
    np.testing.assert_allclose(nom["y"], plain["y"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(nom["u"], plain["u"], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(nom["u"], nom["u_cmd"])


def test_measurement_faults(runs):
    q = encoder_quanta(CASE)[0]
    n = runs["noise"]
    err = n["y_meas"] - n["y"]
    assert abs(np.std(err) / (2 * q) - 1) < 0.05 and abs(np.mean(err)) < 0.1 * q
    qq = runs["quantisation"]["y_meas"] / (10 * q)
    np.testing.assert_allclose(qq, np.round(qq), atol=1e-9)
    d = runs["dropout"]
    w = _win(d.t, T_EVENT, 0.2)
    k0 = int(np.flatnonzero(w)[0])
    assert np.all(d["y_meas"][w] == d["y_meas"][k0 - 1])
    assert np.ptp(d["y"][w]) > 0  # the plant moves while the sensor is frozen


def test_actuator_faults(runs):
    s = runs["saturation"]
    assert np.max(np.abs(s["u"])) <= 0.1 + 1e-12 and np.max(np.abs(s["u_cmd"])) > 0.1
    r = runs["rate-limit"]
    assert np.max(np.abs(np.diff(r["u"]))) <= 5 * T * (1 + 1e-9)
    assert abs(r["u_cmd"][0]) > 5 * T  # the limit is active
    dl = runs["delay"]
    np.testing.assert_allclose(dl["u"][1:], dl["u_cmd"][:-1], rtol=0, atol=1e-12)
    assert dl["u"][0] == 0.0
    j = runs["jitter"]
    lo = np.minimum(j["u_cmd"][1:], j["u_cmd"][:-1]) - 1e-12
    hi = np.maximum(j["u_cmd"][1:], j["u_cmd"][:-1]) + 1e-12
    assert np.all((j["u"][1:] >= lo) & (j["u"][1:] <= hi))
    assert np.any(j["u"] != j["u_cmd"])


def test_plant_and_adaptation_faults(runs):
    nom, ms = runs["nominal"], runs["mass-step"]
    before = ms.t < T_EVENT - 1e-12
    np.testing.assert_array_equal(ms["y"][before], nom["y"][before])
    # bit-identical before the event, so what differs after it is the step's doing (the disk is
    # at rest on its 20 deg level then, and the adaptive loop holds it: 1e-7 rad, not more)
    assert np.max(np.abs(ms["x"][~before] - nom["x"][~before])) > 1e-9
    g = runs["gate"]
    off = _win(g.t, T_EVENT, 0.5)
    assert np.all(g["u_ad"][off] == 0) and np.any(g["u_ad"][~off] != 0)
    ni = runs["nn-init"]
    assert ni.metadata["initial_weight_norm"] > nom.metadata["initial_weight_norm"]
    assert ni["norm_M"][0] > 0 and nom["norm_M"][0] < 1e-3


def test_same_seed_bit_identical():
    faults = ("noise", "jitter", "nn-init")
    a = simulate_faults(CASE, SCN, faults, t_final=1.0, seed=7)
    b = simulate_faults(CASE, SCN, faults, t_final=1.0, seed=7)
    c = simulate_faults(CASE, SCN, faults, t_final=1.0, seed=8)
    for k in a.signals:
        np.testing.assert_array_equal(a[k], b[k])
    assert not np.array_equal(a["y_meas"], c["y_meas"])


def test_fault_table_rows():
    rows = fault_table("cart-pendulum", "regulation", ["noise", "saturation", "gate"],
                       t_final=7.8 + 6.0)
    assert [r.fault for r in rows] == ["none", "noise", "saturation", "gate"]
    for r in rows:
        assert isinstance(r.passed, bool)
        assert set(r.to_json()) >= {"fault", "value", "criterion", "measured", "passed"}
    assert rows[0].passed and not rows[0].diverged
    for r in rows[1:]:
        assert r.passed == (not r.diverged and r.peak_error <= r.error_bound
                            and r.peak_weights <= r.weight_bound)
    md = fault_table_markdown("cart-pendulum", "regulation", rows)
    assert md[0].startswith("#### cart-pendulum / regulation") and len(md) == 4 + len(rows) + 1


@pytest.mark.slow  # adaug run with faults
def test_cli_run_with_faults(tmp_path, capsys):
    out = tmp_path / "sim"
    assert main(["run", CASE, SCN, "--mode", "adaptive", "--fault", "saturation=5",
                 "--fault", "quantisation", "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["scenario"] == "tracking+saturation=5+quantisation=1"
    assert all(p.startswith(str(out)) for p in data["files"].values())
    assert data["claims"] == []  # the Fig. 4 claims need the linear run too


def test_reproduce_fault_section():
    from adaug.paper.reproduction import FAULT_RUNS, _fault_section

    md, rows = _fault_section(False)
    assert md[0] == "## Faults (adaug.paper.faults)"
    assert set(rows) == {f"{c}/{s}" for c, s in FAULT_RUNS}
    for r in rows.values():
        assert [x.fault for x in r] == ["none", *FAULT_NAMES] and r[0].passed
    assert sum(line.startswith("#### ") for line in md) == len(FAULT_RUNS)


@pytest.mark.slow  # adaug run with faults, twice
def test_cli_seed_of_the_fault_sequences(tmp_path, capsys):
    def metrics(seed):
        args = ["run", CASE, SCN, "--mode", "adaptive", "--fault", "noise", "--out",
                str(tmp_path / f"s{seed}"), "--json"] + (["--seed", str(seed)] if seed else [])
        assert main(args) == 0
        return json.loads(capsys.readouterr().out)["metrics"]["adaptive"]

    a, b, c = metrics(7), metrics(7), metrics(8)
    assert a == b and a != c
    res = subprocess.run([sys.executable, "-m", "adaug.cli", "run", CASE, SCN, "--seed", "3",
                          "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert res.returncode == 2 and "takes no seed" in res.stderr


def test_a_scenario_with_another_design():
    """design=: the paper's experiment with a redesigned controller. The case's own design
    passed explicitly gives the run of the default; a design reading other outputs is refused
    with the reason."""
    from adaug.errors import DimensionError
    from adaug.paper import design_for_case
    from adaug.paper.faults import simulate_faults

    own = simulate_faults("torsional-bottom", "tracking", ["quantisation"], t_final=2.0)
    again = simulate_faults("torsional-bottom", "tracking", ["quantisation"], t_final=2.0,
                            design=design_for_case("torsional-bottom"))
    np.testing.assert_array_equal(own["y"], again["y"])
    with pytest.raises(DimensionError, match="the design reads 2 measured output.*has 1"):
        simulate_faults("torsional-bottom", "tracking", t_final=0.1,
                        design=design_for_case("cart-pendulum"))


@pytest.mark.slow  # adaug run with faults, twice
def test_two_seeds_in_one_folder_keep_both_runs(tmp_path, capsys):
    out = tmp_path / "sim"
    for seed in (1, 2):
        assert main(["run", CASE, SCN, "--mode", "adaptive", "--fault", "noise", "--seed",
                     str(seed), "--out", str(out), "--json"]) == 0
        files = json.loads(capsys.readouterr().out)["files"]
        assert f"-seed{seed}-" in files["adaptive"] and f"-seed{seed}-" in files["metrics"]
    # per seed its two adaptive runs (the design, and its variant without u_dc)
    assert sorted(p.name for p in out.glob("*.npz")) == sorted(
        f"tracking+noise=1-seed{s}-{k}.npz" for s in (1, 2)
        for k in ("adaptive", "adaptive-no-u_dc"))
    # a deterministic fault takes no seed and keeps the plain names
    assert main(["run", CASE, SCN, "--mode", "adaptive", "--fault", "saturation=5", "--out",
                 str(out), "--json"]) == 0
    assert "-seed" not in json.loads(capsys.readouterr().out)["files"]["adaptive"]


def test_an_absurd_nn_init_is_refused():
    from adaug.errors import ParameterError
    from adaug.paper.faults import Fault

    with pytest.raises(ParameterError, match=r"nn-init: the value must be <= 1000"):
        Fault("nn-init", 1e300)
