"""One error contract for the command line: 2 and one line for every bad input or environment
problem, 3 and one line for an internal error, 130 for Ctrl-C; checked before any run.

Each case of the reliability issue is a probe here; a hypothesis test drives the numeric
options with arbitrary text.
"""

import errno
import json
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import adaug.cli as cli
from adaug.cli import main

MC = ["montecarlo", "torsional-bottom", "tracking"]


def _one_line(capsys, argv, status=2) -> str:
    got = main(argv)  # usage errors too return 2 (not SystemExit)
    err = capsys.readouterr().err
    assert got == status, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("extra, needle", [
    (["--samples", "2", "--seed", "-1"], "--seed: '-1' is not an integer >= 0"),
    (["--samples", "2", "--param", "J3=normal(1.2.3,0.1)"], "'1.2.3' is not a finite number"),
    (["--samples", "2", "--param", "J3=uniform(-1e999,1e999)"],
     "'-1e999' is not a finite number"),
    (["--samples", "2", "--spec", "rms_u<=1.2.3"], "'1.2.3' is not a number"),
    (["--samples", "2", "--t-final", "1e300"], "needs 5.96e+295 GiB"),
    (["--samples", "2", "--t-final", "nan"], "not a positive, finite number of seconds"),
    (["--samples", "1000000000"], "a campaign of 1000000000 runs needs"),
    (["--samples", "0"], "--samples: '0' is not a positive integer"),
    (["--samples", "2", "--scheduler", "bogus://x"], "unknown address scheme 'bogus'"),
    (["--samples", "2", "--scheduler", "nothing"], "give the scheduler's address as tcp://"),
    (["--samples", "2", "--param", "J3=uniform(0.9,1.1)", "--param", "J3=normal(1,0.1)"],
     "J3 spread more than once"),
    (["--samples", "2", "--spec", "rms_x<=1"], "no column 'rms_x' in the table"),
])
def test_montecarlo_bad_input_is_one_line_before_any_run(capsys, tmp_path, extra, needle):
    err = _one_line(capsys, [*MC, *extra, "--out", str(tmp_path / "mc.csv")])
    assert needle in err, err
    assert not (tmp_path / "mc.csv").exists()


@pytest.mark.slow  # waits out the 10 s connect timeout
def test_an_unreachable_scheduler_gives_up_after_the_stated_timeout(tmp_path):
    """In a process of its own, as the command runs (distributed keeps per-process state
    that earlier tests of this session may have touched)."""
    pytest.importorskip("distributed")
    code = ("import sys, adaug.paper.campaigns as c; from adaug.cli import main; "
            "c.CONNECT_TIMEOUT = 0.5; sys.exit(main(sys.argv[1:]))")
    res = subprocess.run([sys.executable, "-c", code, *MC, "--samples", "2", "--scheduler",
                          "tcp://127.0.0.1:9", "--out", str(tmp_path / "mc.csv")],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert "no Dask scheduler answered within 0.5 s" in res.stderr


def test_out_onto_an_existing_folder_is_refused_before_the_runs(capsys, tmp_path):
    (tmp_path / "d.csv").mkdir()
    err = _one_line(capsys, [*MC, "--samples", "2", "--out", str(tmp_path / "d.csv")])
    assert "is a folder; name the table's file" in err


@pytest.mark.parametrize("exc, status, needle", [
    (OSError(errno.ENOSPC, "No space left on device", "results/x.npz"), 2,
     "results/x.npz: No space left on device; free some space or write elsewhere"),
    (OSError(errno.EACCES, "Permission denied", "/x"), 2, "choose a path you may write"),
    (MemoryError(), 2, "out of memory"),
    (ZeroDivisionError("division by zero"), 3,
     "internal error: ZeroDivisionError: division by zero; rerun with --debug"),
])
def test_errors_that_reach_the_top_are_one_line(capsys, monkeypatch, exc, status, needle):
    def boom(args):
        raise exc

    monkeypatch.setattr(cli, "_cases", boom)
    err = _one_line(capsys, ["cases"], status=status)
    assert err.startswith("adaug cases: ") and needle in err, err


def test_ctrl_c_exits_130_with_one_line(capsys, monkeypatch):
    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "_cases", interrupted)
    assert _one_line(capsys, ["cases"], status=130) == "adaug cases: interrupted\n"


def test_debug_shows_the_traceback_of_an_internal_error(capsys, monkeypatch):
    def boom(args):
        raise ZeroDivisionError("x")

    monkeypatch.setattr(cli, "_cases", boom)
    assert main(["--debug", "cases"]) == 3
    assert "Traceback" in capsys.readouterr().err


def test_json_output_never_holds_nan(capsys, monkeypatch):
    monkeypatch.setattr(cli, "_cases", lambda args: ({"x": float("nan"), "y": [float("inf")]},
                                                     ""))
    assert main(["cases", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"x": None, "y": [None]}


def _invalid(parse, text: str) -> bool:
    try:
        parse(text)
    except Exception:  # noqa: BLE001  (any rejection: that is what the strategy wants)
        return True
    return False


@pytest.mark.slow  # many generated command lines
@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(option=st.sampled_from(["--samples", "--seed", "--workers", "--batch", "--t-final"]),
       text=st.text(min_size=1, max_size=12))
def test_numeric_options_reject_any_bad_text_in_one_line(capsys, option, text):
    parse = {"--samples": cli._positive_int, "--seed": cli._seed,
             "--workers": cli._positive_int, "--batch": cli._positive_int,
             "--t-final": cli._seconds}[option]
    assume(_invalid(parse, text))  # a valid value would start a campaign
    argv = [*MC, "--samples", "2", f"{option}={text}", "--out", "/nonexistent/x.csv"]
    err = _one_line(capsys, argv)
    assert "error:" in err


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.text(max_size=30))
def test_spread_and_spec_text_is_rejected_in_one_line_or_read(capsys, text):
    from adaug.errors import ParameterError
    from adaug.sim import parse_spec, parse_spread

    for parse in (parse_spread, parse_spec):
        try:
            parse(text)
        except ParameterError as exc:
            assert "\n" not in str(exc)


@pytest.mark.parametrize("argv", [["run", "torsional-bottom", "tracking", "--out", ""],
                                  ["codegen", "torsional-bottom", "-o", " "]])
def test_an_empty_output_is_refused(capsys, argv):
    assert "is empty; name the output" in _one_line(capsys, argv)


# ------------------------------------------------------------------ issue 27, R5 and R10
def test_reproduce_onto_a_file_is_refused_before_any_work(capsys, tmp_path):
    """R10: it ran derive, audit, verify and a simulation (16-19 s) first."""
    import time

    f = tmp_path / "report.txt"
    f.write_text("mine")
    t0 = time.monotonic()
    err = _one_line(capsys, ["reproduce", "--out", str(f)])
    assert time.monotonic() - t0 < 2.0
    assert f"cannot write to the output directory {f}: it is a file, not a directory" in err
    assert f.read_text() == "mine"


@pytest.mark.parametrize("argv, needle", [
    (["codegen", "torsional-bottom", "-o", "{file}"], "it is a file, not a directory"),
    (["export-fmu", "torsional-bottom", "-o", "{dir}"], "is a folder; name the FMU's file"),
    (["run", "torsional-bottom", "tracking", "--out", "{file}"], "it is a file, not a "
                                                                  "directory"),
])
def test_every_verbs_output_is_checked_before_any_work(capsys, tmp_path, argv, needle):
    f = tmp_path / "a_file"
    f.write_text("x")
    argv = [a.format(file=f, dir=tmp_path) for a in argv]
    assert needle in _one_line(capsys, argv)


_PRINTING = """\
import os
import runpy

print("hello from the plant file")
_example = runpy.run_path({example!r})


def setup():
    print("hello from setup()")
    os.system("echo hello from a subprocess")
    return _example["setup"]()
"""


def test_json_output_is_not_corrupted_by_a_plant_files_prints(capfd, tmp_path):
    """R5: the file's print (and a subprocess's output) go to stderr, stdout is the JSON."""
    from pathlib import Path

    example = Path(__file__).resolve().parents[1] / "examples" / "two_mass_drive.py"
    plant = tmp_path / "printing.py"
    plant.write_text(_PRINTING.format(example=str(example)))
    assert main(["derive", f"{plant}:setup", "--json"]) == 0
    out, err = capfd.readouterr()
    assert json.loads(out)["relative_degree"]["r"] == 2
    for line in ("hello from the plant file", "hello from setup()", "hello from a subprocess"):
        assert line in err and line not in out
