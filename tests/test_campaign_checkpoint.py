"""No finished work lost: a campaign writes its table as runs finish, and Ctrl-C, a crash or
a full disk keep every finished run; files get the user's umask and no temporary file stays.
"""

import csv
import errno
import os
import stat

import pytest

import adaug.sim.montecarlo as mc
from adaug.errors import AdaugError
from adaug.io import write_atomic
from adaug.sim import monte_carlo


def _failing_at(k: int, exc: BaseException):
    calls, base = [], mc.design_metrics  # the real one, before any monkeypatch

    def metrics(res):
        calls.append(1)
        if len(calls) > k:
            raise exc
        return base(res)
    return metrics


def _rows(path):
    return list(csv.DictReader(path.open()))


@pytest.mark.parametrize("workers", [1, 2])
def test_ctrl_c_keeps_the_finished_runs(force_cart, tmp_path, workers):
    plant, design = force_cart
    out = tmp_path / "mc.csv"
    with pytest.raises(mc.CampaignInterrupted) as info:
        monte_carlo(design, plant, samples=40, t_final=0.5, y_c=0.5, workers=workers,
                    spreads=["m=uniform(0.8,1.25)"], out=out,
                    metrics=_failing_at(5, KeyboardInterrupt()))
    e = info.value
    assert isinstance(e, KeyboardInterrupt) and e.total == 40 and e.path == out
    rows = _rows(out)
    assert len(rows) == e.done >= 5 - (workers - 1)
    assert len({r["run"] for r in rows}) == len(rows)          # every run once, in order
    assert [int(r["run"]) for r in rows] == sorted(int(r["run"]) for r in rows)
    assert f"interrupted after {e.done} of 40 runs; the {e.done} finished runs are in " \
           f"{out}" == str(e)


def test_a_crash_keeps_the_finished_runs_and_propagates(force_cart, tmp_path):
    plant, design = force_cart
    out = tmp_path / "mc.csv"
    with pytest.raises(RuntimeError, match="boom"):
        monte_carlo(design, plant, samples=10, t_final=0.5, y_c=0.5, out=out,
                    metrics=_failing_at(3, RuntimeError("boom")))
    assert [r["run"] for r in _rows(out)] == ["0", "1", "2"]


def test_the_finished_table_is_the_returned_one(force_cart, tmp_path):
    plant, design = force_cart
    out = tmp_path / "mc.csv"
    camp = monte_carlo(design, plant, samples=6, t_final=0.5, y_c=0.5, workers=2,
                       spreads=["m=uniform(0.8,1.25)"], out=out)
    assert out.read_bytes().decode() == camp.to_csv()


def test_the_command_line_says_how_many_runs_were_kept(tmp_path, capsys, monkeypatch):
    from adaug.cli import main

    example = os.path.join(os.path.dirname(__file__), "..", "examples",
                           "two_mass_drive.py") + ":setup"
    monkeypatch.setattr(mc, "design_metrics", _failing_at(3, KeyboardInterrupt()))
    out = tmp_path / "mc.csv"
    assert main(["montecarlo", example, "step", "--samples", "10", "--t-final", "0.2",
                 "--out", str(out), "--json"]) == 130
    err = capsys.readouterr().err
    assert err == f"adaug montecarlo: interrupted after 3 of 10 runs; the 3 finished runs " \
                  f"are in {out}; the same command with --resume runs the rest\n"
    assert len(_rows(out)) == 3


def test_a_failed_write_leaves_no_temporary_file(tmp_path, monkeypatch):
    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(AdaugError, match=r"No space left on device; choose a writable output "
                                         r"directory or free some space"):
        write_atomic(tmp_path / "t.csv", "a,b\n")
    assert list(tmp_path.iterdir()) == []


def test_files_get_the_users_umask(tmp_path):
    old = os.umask(0o027)
    try:
        write_atomic(tmp_path / "t.csv", "a\n")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "t.csv").st_mode) == 0o640
