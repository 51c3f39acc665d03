"""Monte-Carlo campaigns: determinism, the table, and bad input."""

import csv
import json

import pytest

from adaug.cli import main
from adaug.errors import ParameterError
from adaug.sim.montecarlo import parse_spread, run_campaign

KW = dict(samples=5, seed=11, spreads=["J3=normal(1,0.1)", "f_c3=uniform(0.5,2)"],
          t_final=3.0)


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
    with pytest.raises(ParameterError, match="unknown truth-model parameter.*J9"):
        run_campaign("torsional-bottom", "tracking", samples=1, spreads=["J9=normal(1,0.1)"])
    with pytest.raises(ParameterError, match="< 0.*narrow the spread"):
        run_campaign("torsional-bottom", "tracking", samples=3,
                     spreads=["B=uniform(-2,-1)"], t_final=0.1)


def test_command_json(tmp_path, capsys):
    out = tmp_path / "mc.csv"
    assert main(["montecarlo", "cart-pendulum", "regulation", "--samples", "3", "--param",
                 "M=normal(1,0.05)", "--t-final", "9.0", "--out", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["samples"] == 3 and d["table"] == str(out) and out.exists()


def test_dask_cluster_gives_the_same_table(campaign):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        remote = run_campaign("torsional-bottom", "tracking", workers=1, batch=2,
                              scheduler=cluster.scheduler_address, **KW)
    assert remote.to_csv() == campaign.to_csv()
