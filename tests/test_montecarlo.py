"""Monte-Carlo campaigns: determinism, the table, and bad input."""

import csv
import json
import re

import numpy as np
import pytest

from adaug.cli import main
from adaug.errors import DimensionError, ParameterError
from adaug.paper.campaigns import run_campaign
from adaug.sim.montecarlo import parse_spec, parse_spread

# 11 s: the first level's settled window (5-10 s) is inside the horizon, so the metrics are
# numbers, not NaN
KW = dict(samples=5, seed=11, spreads=["J3=normal(1,0.1)", "f_c3=uniform(0.5,2)"],
          t_final=11.0)


@pytest.fixture(scope="module")
def campaign():
    return run_campaign("torsional-bottom", "tracking", workers=1, batch=5, **KW)


def test_same_seed_same_table_whatever_the_threads_and_batches(campaign):
    other = run_campaign("torsional-bottom", "tracking", workers=2, batch=2, **KW)
    assert other.to_csv() == campaign.to_csv()


def test_each_run_equals_its_own_single_run(campaign):
    # the batch does not mix runs: run 3 alone, from its own seed, gives its row
    alone = run_campaign("torsional-bottom", "tracking", workers=1, batch=1, **KW)
    assert alone.rows[3] == campaign.rows[3]


@pytest.mark.parametrize("lanes", [1, None])
def test_a_run_is_the_scenario_run_of_adaug_run(lanes):
    """Factor 1 on every parameter: the row's metrics are those of the scenario's own run
    (same loop, same encoders), so a campaign perturbs exactly what adaug run simulates:
    bit for bit on the scalar path (lanes=1); in SIMD lanes up to the last-ulp differences
    of the vector libm, which this loop does not amplify (measured 1.2e-11 relative at most
    on 8 runs with noise, 2026-12-16; tolerance 1e-9)."""
    from adaug.paper.scenarios import get_scenario, run_metrics, simulate_run

    scn = get_scenario("torsional-bottom", "tracking")
    run = {r.key: r for r in scn.runs}["adaptive"]
    ref = run_metrics(scn, simulate_run(scn, run, t_final=11.0))
    camp = run_campaign("torsional-bottom", "tracking", samples=1, t_final=11.0,
                        spreads=["J3=uniform(1,1)"], lanes=lanes)
    row = camp.rows[0]
    assert row["factor_J3"] == 1.0
    assert np.isfinite(ref["rms_error"])
    assert row["diverged"] is False and row["divergence_time"] is None  # empty in the table
    for k, v in ref.items():
        if np.isscalar(v) and k != "divergence_time":
            if lanes == 1 or isinstance(v, bool | str):
                assert row[k] == v, k
            else:
                assert row[k] == pytest.approx(v, rel=1e-9, abs=1e-15), k


def test_sensor_noise_is_a_new_realisation_per_run_and_reproducible():
    kw = dict(samples=3, seed=5, faults=["noise=2"], t_final=11.0)
    a = run_campaign("torsional-bottom", "tracking", **kw)
    b = run_campaign("torsional-bottom", "tracking", workers=2, batch=1, **kw)
    assert a.to_csv() == b.to_csv()
    assert a.faults == ("quantisation=1", "noise=2")
    rms = [r["rms_error"] for r in a.rows]
    assert len(set(rms)) == 3  # no spread on parameters: only the noise differs
    quiet = run_campaign("torsional-bottom", "tracking", samples=2, seed=5, t_final=11.0)
    assert quiet.rows[0]["rms_error"] == quiet.rows[1]["rms_error"]


def test_parquet_table_equals_the_rows(campaign, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    path = campaign.save(tmp_path / "t.parquet")
    table = pq.read_table(path)
    assert table.column_names == campaign.columns
    assert table.to_pylist() == [{c: r.get(c) for c in campaign.columns} for r in campaign.rows]
    assert str(table.schema.field("divergence_time").type) == "double"  # all null here
    meta = {k.decode(): v.decode() for k, v in table.schema.metadata.items()}
    assert meta["adaug.case"] == "torsional-bottom" and meta["adaug.seed"] == "11"
    assert meta["adaug.spreads"] == "J3=normal(1,0.1);f_c3=uniform(0.5,2)"


def test_parquet_without_pyarrow_names_the_extra(campaign, monkeypatch, tmp_path):
    import sys

    from adaug.errors import ExportError

    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow raises ImportError
    with pytest.raises(ExportError, match=r"pip install 'adaug\[parquet\]'"):
        campaign.save(tmp_path / "t.parquet")
    assert not (tmp_path / "t.parquet").exists()


@pytest.mark.parametrize("params, pattern", [
    ({"J9": 1.0}, "unknown truth-model parameter 'J9'"),
    ({"J3": float("nan")}, "J3 = nan is not a finite number"),
])
def test_bad_parameter_overrides_of_a_run(params, pattern):
    from adaug.paper.faults import simulate_faults

    with pytest.raises(ParameterError, match=pattern):
        simulate_faults("torsional-bottom", "tracking", t_final=0.1, parameters=params)


def test_summary_with_a_specification(campaign):
    rms = sorted(r["rms_error"] for r in campaign.rows)
    limit = (rms[2] + rms[3]) / 2  # three of the five runs meet it
    summ = campaign.summary(spec=[f"rms_error<={limit!r}", "rms_u>=0"])
    assert summ["fraction_meeting_spec"] == pytest.approx(3 / 5)
    assert summ["spec"][1] == "rms_u>=0"
    assert summ["worst"][0]["rms_error"] == rms[-1]
    assert campaign.summary()["fraction_meeting_spec"] == 1.0  # no spec: within bounds
    with pytest.raises(ParameterError, match="no column 'rms_z'.*it has run, factor_J3"):
        campaign.summary(spec=["rms_z<=1"])


@pytest.mark.parametrize("text", ["rms_u=<1", "rms_u<=", "<=1", "rms_u<=one"])
def test_bad_specifications(text):
    with pytest.raises(ParameterError, match="cannot read the specification"):
        parse_spec(text)


def test_progress_is_reported_per_run():
    calls = []
    run_campaign("torsional-bottom", "tracking", samples=5, batch=2, t_final=0.5,
                 progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1, 5), (2, 5), (3, 5), (4, 5), (5, 5)]


def test_table_rows_and_factors(campaign, tmp_path):
    rows = list(csv.DictReader(open(campaign.save(tmp_path / "t.csv"))))
    assert [int(r["run"]) for r in rows] == list(range(5))
    f = [float(r["factor_f_c3"]) for r in rows]
    assert all(0.5 <= v <= 2 for v in f) and len(set(f)) == 5
    assert campaign.summary()["fraction_within_bounds"] == 1.0


@pytest.mark.parametrize("text, pattern", [
    ("J3=gauss(1,0.1)", "cannot read the parameter spread"),
    ("J3=normal(1,-0.1)", "standard deviation must be >= 0"),
    ("J3=uniform(2,1)", "need lo <= hi"),
])
def test_bad_spreads(text, pattern):
    with pytest.raises(ParameterError, match=pattern):
        parse_spread(text)


def test_unknown_parameter_and_negative_draw():
    with pytest.raises(ParameterError, match=r"unknown parameter\(s\) J9 of torsional-bottom"):
        run_campaign("torsional-bottom", "tracking", samples=1, spreads=["J9=normal(1,0.1)"])
    with pytest.raises(ParameterError, match="< 0.*narrow the spread"):
        run_campaign("torsional-bottom", "tracking", samples=3,
                     spreads=["B=uniform(-2,-1)"], t_final=0.1)


@pytest.mark.parametrize("args, pattern", [
    (["--out", "x.xlsx"], "written as .csv or .parquet"),
    (["--fault", "wobble=1"], "unknown fault"),
    (["--batch", "0"], "--batch: '0' is not a positive integer"),
    (["--spec", "rms_u=<1"], "cannot read the specification"),
])
def test_command_bad_input(args, pattern, tmp_path, capsys):
    argv = ["montecarlo", "torsional-bottom", "tracking", "--samples", "2", "--t-final",
            "0.2", *args]
    if "--out" not in args:
        argv += ["--out", str(tmp_path / "t.csv")]
    assert main(argv) == 2
    assert re.search(pattern, capsys.readouterr().err)


def test_command_without_pyarrow_names_the_extra(tmp_path, capsys, monkeypatch):
    import adaug.sim.montecarlo as mc

    monkeypatch.setattr(mc, "parquet_available", lambda: False)
    assert main(["montecarlo", "torsional-bottom", "tracking", "--samples", "1", "--out",
                 str(tmp_path / "t.parquet")]) == 2
    assert "pip install 'adaug[parquet]'" in capsys.readouterr().err


def test_command_draws_a_progress_bar_and_writes_parquet(tmp_path, capsys):
    pytest.importorskip("pyarrow")
    out = tmp_path / "mc.parquet"
    assert main(["montecarlo", "torsional-bottom", "tracking", "--samples", "3", "--batch",
                 "2", "--fault", "noise=1", "--t-final", "0.5", "--out", str(out)]) == 0
    cap = capsys.readouterr()
    assert "] 2/3 runs" in cap.err and cap.err.rstrip().endswith("] 3/3 runs")
    assert "faults quantisation=1, noise=1 (encoders on; " in cap.out and out.exists()
    assert main(["montecarlo", "torsional-bottom", "tracking", "--samples", "2", "--t-final",
                 "11", "--spec", "rms_u<=1e9", "--spec", "rms_u<0", "--out",
                 str(tmp_path / "t.csv")]) == 0
    assert "meeting rms_u<=1e+09 and rms_u<0: 0.0%" in capsys.readouterr().out


def test_command_json(tmp_path, capsys):
    out = tmp_path / "mc.csv"
    assert main(["montecarlo", "cart-pendulum", "regulation", "--samples", "3", "--param",
                 "M=normal(1,0.05)", "--t-final", "9.0", "--out", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["samples"] == 3 and d["table"] == str(out) and out.exists()


@pytest.mark.slow  # starts a Dask cluster
def test_dask_cluster_gives_the_same_table(campaign):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        remote = run_campaign("torsional-bottom", "tracking", workers=1, batch=2,
                              scheduler=cluster.scheduler_address, **KW)
    assert remote.to_csv() == campaign.to_csv()


# ------------------------------------------------------------------ a user's design
@pytest.fixture(scope="module")
def two_mass():
    """The README quickstart's plant and design (the README code itself, run once)."""
    import contextlib
    import io
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    code = re.search(r"## Quickstart.*?```python\n(.*?)```", readme, re.S).group(1)
    ns: dict = {}
    with contextlib.redirect_stdout(io.StringIO()):
        exec(code, ns)
    return ns["design"], ns["plant"]


def test_user_campaign_row_equals_its_own_simulation(two_mass):
    """Factor 1, no noise: the row's metrics are those of simulate_design's run of the same
    plant (the fault wrapper is transparent up to the rounding of u_last + (u - u_last))."""
    from adaug.sim import monte_carlo, simulate_design
    from adaug.sim.montecarlo import design_metrics

    design, plant = two_mass
    camp = monte_carlo(design, plant, samples=1, t_final=3.0, y_c=0.5,
                       spreads=["J_l=uniform(1,1)"])
    ref = design_metrics(simulate_design(design, plant, t_final=3.0, y_c=0.5))
    row = camp.rows[0]
    assert camp.scenario == "custom" and camp.case == "two-mass" and not row["diverged"]
    for k, v in ref.items():
        assert row[k] == pytest.approx(v, rel=1e-9), k


def test_user_campaign_is_reproducible_and_spreads_act(two_mass):
    from adaug.sim import monte_carlo

    design, plant = two_mass
    kw = dict(samples=6, t_final=3.0, y_c=0.5, spreads=["J_l=uniform(0.5,2)"], noise_std=1e-4,
              quanta=2 * np.pi / 4096, seed=3)
    a = monte_carlo(design, plant, workers=1, **kw)
    b = monte_carlo(design, plant, workers=2, **kw)
    assert a.to_csv() == b.to_csv()
    assert a.faults == ("noise_std=0.0001", f"quanta={2 * np.pi / 4096:g}")
    heavy = max(a.rows, key=lambda r: r["factor_J_l"])
    light = min(a.rows, key=lambda r: r["factor_J_l"])
    assert heavy["rms_error"] > light["rms_error"]  # a heavier load tracks its model worse


@pytest.mark.parametrize("kw, pattern", [
    (dict(noise_std=[1e-4, 1e-4]), r"noise_std: expected one finite value >= 0 per measured "
                                   r"output"),
    (dict(quanta=-1.0), r"quanta: expected one finite value >= 0"),
    (dict(spreads=["J_x=normal(1,0.1)"]), r"unknown parameter\(s\) J_x of two-mass; known: J_m"),
    (dict(samples=0), r"samples must be a positive integer"),
])
def test_user_campaign_bad_input(two_mass, kw, pattern):
    from adaug.sim import monte_carlo

    design, plant = two_mass
    args = dict(samples=2, t_final=0.1) | kw
    with pytest.raises((ParameterError, DimensionError), match=pattern):
        monte_carlo(design, plant, **args)


def test_campaign_to_json_and_to_pandas(campaign):
    import json

    d = json.loads(json.dumps(campaign.to_json()))
    assert len(d["rows"]) == len(campaign.rows) and d["case"] == campaign.case
    try:
        import pandas  # noqa: F401
    except ImportError:
        from adaug.errors import ExportError

        with pytest.raises(ExportError, match="Campaign.to_pandas needs pandas: pip install"):
            campaign.to_pandas()
    else:
        df = campaign.to_pandas()
        assert list(df.columns) == campaign.columns and len(df) == len(campaign.rows)


def test_lanes_table_does_not_depend_on_threads_or_batches_and_says_its_width():
    """11 noisy runs: two groups of lanes (one padded); one thread and batch 11, two threads
    and batch 3 (Dask's batching), the same table bit for bit; the table names the width."""
    from adaug.sim.lanes import best_width

    kw = dict(samples=11, seed=2, faults=["noise=1"], spreads=["J3=normal(1,0.05)"],
              t_final=11.0)
    a = run_campaign("torsional-bottom", "tracking", workers=1, batch=11, **kw)
    b = run_campaign("torsional-bottom", "tracking", workers=2, batch=3, **kw)
    assert a.to_csv() == b.to_csv()
    assert a.lanes == best_width() and a.summary()["lanes"] == a.lanes
    assert a.to_json()["lanes"] == a.lanes
    scalar = run_campaign("torsional-bottom", "tracking", workers=2, lanes=1, **kw)
    assert scalar.lanes == 1
    # the scalar path and the lanes differ by the vector libm's last-ulp differences, which
    # this loop does not amplify (measured at most 4e-11 relative, 2026-12-16)
    for ra, rb in zip(a.rows, scalar.rows, strict=True):
        for k, v in rb.items():
            if isinstance(v, float) and np.isfinite(v):
                assert ra[k] == pytest.approx(v, rel=1e-9, abs=1e-15), k
            else:
                assert ra[k] == v or (v != v and ra[k] != ra[k]), k


def test_user_campaign_in_lanes_matches_the_scalar_path(two_mass):
    from adaug.sim import monte_carlo

    design, plant = two_mass
    kw = dict(samples=9, t_final=3.0, y_c=0.5, spreads=["J_l=uniform(0.5,2)"], seed=4,
              quanta=2 * np.pi / 4096)
    lanes = monte_carlo(design, plant, **kw)
    scalar = monte_carlo(design, plant, lanes=1, **kw)
    assert scalar.lanes == 1
    for ra, rb in zip(lanes.rows, scalar.rows, strict=True):
        assert ra["diverged"] == rb["diverged"]
        for k in ("rms_error", "peak_error", "rms_u", "peak_u", "peak_u_ad"):
            assert ra[k] == pytest.approx(rb[k], rel=1e-9, abs=1e-15), k


def test_a_bad_lane_width_is_refused_before_any_run(tmp_path, capsys):
    with pytest.raises(ParameterError, match="lanes = 3"):
        run_campaign("torsional-bottom", "tracking", samples=2, lanes=3)
    assert main(["montecarlo", "torsional-bottom", "tracking", "--samples", "2",
                 "--lanes", "3", "--out", str(tmp_path / "t.csv")]) == 2
    assert "--lanes" in capsys.readouterr().err


def test_command_names_the_lanes(tmp_path, capsys):
    assert main(["montecarlo", "torsional-bottom", "tracking", "--samples", "2", "--lanes",
                 "1", "--t-final", "1.0", "--out", str(tmp_path / "t.csv")]) == 0
    assert "scalar path" in capsys.readouterr().out


def test_a_run_longer_than_the_scenario_extends_its_windows():
    """The tracking scenario ends at 40 s; a 55 s campaign run gets the windows of its own
    horizon (the square wave's levels up to 55 s), not an index error."""
    from adaug.paper.scenarios import get_scenario

    scn = get_scenario("torsional-bottom", "tracking")
    long = run_campaign("torsional-bottom", "tracking", samples=1, t_final=scn.t0 + 55.0)
    full = run_campaign("torsional-bottom", "tracking", samples=1)
    assert long.rows[0]["window_complete"] and not long.rows[0]["diverged"]
    assert np.isfinite(long.rows[0]["rms_error"])
    assert long.rows[0]["rms_error"] != full.rows[0]["rms_error"]  # more samples in it
