"""Campaigns that survive (issue 27, R1, R3, R4, R9): SIGTERM and SIGHUP handled as Ctrl-C
(the finished rows written, one line, exit 143 / 129), ``--resume`` that runs only the
missing runs and writes the uninterrupted table byte for byte (after SIGTERM, SIGHUP or
SIGKILL at random times, with threads and on a Dask cluster), a table of another campaign
refused in one line naming what differs, and Dask failures (a server that is not Dask, a
lost scheduler, no worker left) reported in one line within their stated timeouts.
"""

import os
import random
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from adaug.errors import AdaugError
from adaug.sim import monte_carlo
from adaug.synthesis import NNSettings, augmented_design

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = f"{ROOT / 'examples' / 'two_mass_drive.py'}:setup"
#: a campaign of the plant file on two threads: 5-10 s of runs on a shared 2-core machine
USER = ["montecarlo", EXAMPLE, "step", "--samples", "2000", "--t-final", "15", "--param",
        "J_l=uniform(0.5,2)", "--workers", "2"]
#: the paper's bottom disk with spreads and sensor noise (every run differs)
PAPER = ["montecarlo", "torsional-bottom", "tracking", "--samples", "480", "--t-final", "11",
         "--param", "J3=normal(1,0.05)", "--fault", "noise=1", "--batch", "8"]


def _command(argv, **constants):
    """The command line of ``adaug argv`` in a fresh process, module constants set first
    (``{"adaug.paper.campaigns.CONNECT_TIMEOUT": 0.5}``)."""
    sets = "; ".join(f"import {k.rsplit('.', 1)[0]} as _m; _m.{k.rsplit('.', 1)[1]} = {v!r}"
                     for k, v in constants.items())
    code = "; ".join(["import sys", *([sets] if sets else []), "from adaug.cli import main",
                      "sys.exit(main(sys.argv[1:]))"])
    return [sys.executable, "-c", code, *map(str, argv)]


def _lines(err: str) -> list[str]:
    """stderr as lines, a progress bar's redraws (``\\r``) each a line of its own."""
    return [x for x in err.replace("\r", "\n").splitlines() if x.strip()]


def _message(err: str) -> list[str]:
    """The lines of stderr that are not a progress bar's."""
    return [x for x in _lines(err) if not x.startswith("[")]


def _interrupt(argv, out: Path, sig: int, delay: float, **constants):
    """Start ``adaug argv --out out``, send ``sig`` ``delay`` s after its table first appears
    (the campaign runs then), and return the finished process and its stderr."""
    def stamp():
        return out.stat().st_mtime_ns if out.exists() else None

    before = stamp()  # a resumed campaign's table is there already: wait for its rewrite
    proc = subprocess.Popen(_command([*argv, "--out", out], **constants),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while stamp() in (None, before) and proc.poll() is None and time.monotonic() - t0 < 120:
        time.sleep(0.02)
    time.sleep(delay)
    if proc.poll() is None:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


def _check_interrupted(rc, err, sig, out):
    """The process ended by ``sig`` (or finished first): its table and its one line."""
    if rc in (0, -sig):  # the campaign ended before the signal (or handed back before it
        return              # came, and Python's own handler ended the process): the table
    #                         is whole, as _finish checks
    assert rc == 128 + sig, err
    (line,) = _message(err)
    name = signal.Signals(sig).name
    assert line.startswith(f"adaug montecarlo: interrupted by {name} after "), line
    assert "the same command with --resume runs the rest" in line or " after 0 of " in line


def _finish(argv, out: Path, **constants) -> str:
    res = subprocess.run(_command([*argv, "--out", out, "--resume"], **constants),
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    return res.stdout


@pytest.fixture(scope="module")
def user_reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "mc.csv"
    res = subprocess.run(_command([*USER, "--out", out]), capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    return out


def _same_table(out: Path, ref: Path) -> None:
    assert out.read_bytes() == ref.read_bytes()
    side = Path(f"{out}-metadata.json")
    assert side.read_bytes() == Path(f"{ref}-metadata.json").read_bytes()


@pytest.mark.slow  # three campaigns and a reference one
def test_sigterm_then_sighup_then_resume_gives_the_uninterrupted_table(tmp_path,
                                                                      user_reference):
    out = tmp_path / "mc.csv"
    rc, err = _interrupt(USER, out, signal.SIGTERM, 1.0)
    _check_interrupted(rc, err, signal.SIGTERM, out)
    assert rc == 143, err  # the campaign takes longer than 1 s: the signal came in its runs
    kept = len(out.read_text().splitlines()) - 1
    assert 0 < kept < 2000
    # the same campaign resumed, then hung up: it keeps the first rows and its own
    rc, err = _interrupt([*USER, "--resume"], out, signal.SIGHUP, 0.3)
    _check_interrupted(rc, err, signal.SIGHUP, out)
    assert len(out.read_text().splitlines()) - 1 >= kept
    _finish(USER, out)
    _same_table(out, user_reference)


@pytest.mark.slow  # ten interrupted campaigns: about 3 minutes
def test_ten_random_interrupts_then_resume_give_the_uninterrupted_table(tmp_path,
                                                                       user_reference):
    rng = random.Random(27)
    for k in range(10):
        out = tmp_path / f"mc{k}.csv"
        for _ in range(rng.randint(1, 2)):  # once or twice before the resume
            sig = rng.choice([signal.SIGTERM, signal.SIGHUP, signal.SIGKILL])
            argv = [*USER, "--resume"] if out.exists() else USER
            rc, err = _interrupt(argv, out, sig, rng.uniform(0.0, 3.0))
            _check_interrupted(rc, err, sig, out)
        _finish(USER, out)
        _same_table(out, user_reference)


# ------------------------------------------------------------------ in-process resume
KW = dict(samples=30, t_final=0.5, y_c=0.5, spreads=["m=uniform(0.8,1.25)"], seed=4)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_resume_runs_only_the_missing_runs(force_cart, tmp_path, suffix, monkeypatch):
    """A table cut as SIGKILL leaves it (rows of a lane group missing, a group half
    written): resumed, only the missing runs run and the bytes are the whole campaign's."""
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")
    import adaug.sim.montecarlo as mc

    plant, design = force_cart
    whole = tmp_path / f"whole{suffix}"
    monte_carlo(design, plant, out=whole, **KW)
    part = tmp_path / f"part{suffix}"
    camp = monte_carlo(design, plant, out=part, **KW)
    kept = [r for r in camp.rows if r["run"] not in (3, 17, 18, 29)]
    mc.Campaign(**{f: getattr(camp, f) for f in ("case", "scenario", "mode", "seed",
                                                 "spreads", "faults", "lanes", "identity")},
                rows=tuple(kept)).save(part)
    ran = []
    real = mc.design_metrics
    monkeypatch.setattr(mc, "design_metrics", lambda res: ran.append(1) or real(res))
    again = monte_carlo(design, plant, out=part, resume=True, **KW)
    # the groups of the missing runs only (lanes of W runs: 3; 17 and 18; 29)
    assert 4 <= len(ran) < 30
    assert part.read_bytes() == whole.read_bytes()
    assert [r["run"] for r in again.rows] == list(range(30))


@pytest.mark.parametrize("change, needle", [
    (dict(seed=5), "the seed (--seed) is 4 there, 5 here"),
    (dict(t_final=0.6), "the horizon, s (--t-final) is 0.5 there, 0.6 here"),
    (dict(spreads=["m=uniform(0.8,1.3)"]), "the spreads (--param) is m=uniform(0.8,1.25) "
                                           "there, m=uniform(0.8,1.3) here"),
    (dict(y_c=0.4), "the command, disturbance, initial state, bounds and sensors is"),
    (dict(lanes=1), "the SIMD lane width (--lanes) is"),
    (dict(mode="nn-frozen"), "the mode is adaptive there, nn-frozen here"),
])
def test_resume_refuses_the_table_of_another_campaign(force_cart, tmp_path, change, needle):
    plant, design = force_cart
    out = tmp_path / "mc.csv"
    monte_carlo(design, plant, out=out, **KW)
    before = out.read_bytes()
    with pytest.raises(AdaugError) as info:
        monte_carlo(design, plant, out=out, resume=True, **(KW | change))
    msg = str(info.value)
    assert needle in msg and "run without --resume to start it over" in msg, msg
    assert "\n" not in msg and out.read_bytes() == before  # refused before any run


def test_resume_refuses_another_design_and_a_table_without_metadata(force_cart, tmp_path):
    plant, design = force_cart
    out = tmp_path / "mc.csv"
    monte_carlo(design, plant, out=out, **KW)
    other = augmented_design(design.model, design.controller,
                             nn=NNSettings(n_hidden=4, n_y=2), observer_poles=[-30, -31])
    with pytest.raises(AdaugError, match=r"the design and plant \(the fingerprint of their "
                                         r"loop\) is [0-9a-f]{16} there"):
        monte_carlo(other, plant, out=out, resume=True, **KW)
    Path(f"{out}-metadata.json").unlink()
    with pytest.raises(AdaugError, match=r"has no campaign metadata \(mc.csv-metadata.json "
                                         r"is missing\)"):
        monte_carlo(design, plant, out=out, resume=True, **KW)


def test_resume_without_a_table_starts_the_campaign(force_cart, tmp_path):
    plant, design = force_cart
    out = tmp_path / "new.csv"
    camp = monte_carlo(design, plant, out=out, resume=True, **KW)
    assert len(camp.rows) == 30 and out.read_bytes().decode() == camp.to_csv()


def test_the_command_line_refuses_a_foreign_table_in_one_line(tmp_path, capsys):
    from adaug.cli import main

    out = tmp_path / "mc.csv"
    argv = ["montecarlo", "torsional-bottom", "tracking", "--samples", "3", "--t-final",
            "0.3", "--out", str(out)]
    assert main(argv) == 0
    capsys.readouterr()
    assert main([*argv, "--seed", "2", "--resume"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert "is the table of another campaign: the seed (--seed) is 0 there, 2 here" in err


# ------------------------------------------------------------------ messages on their line
def test_interrupt_and_disk_full_messages_start_on_their_own_line(tmp_path, capsys,
                                                                 monkeypatch):
    """R9: the progress bar's line is ended before the message (it was glued to it)."""
    import adaug.sim.montecarlo as mc
    from adaug.cli import main

    calls, real = [], mc.design_metrics

    def stop_at_4(res):
        calls.append(1)
        if len(calls) > 4:
            raise KeyboardInterrupt
        return real(res)

    monkeypatch.setattr(mc, "design_metrics", stop_at_4)
    argv = ["montecarlo", EXAMPLE, "step", "--samples", "20", "--t-final", "0.2",
            "--workers", "1", "--lanes", "1", "--out", str(tmp_path / "mc.csv")]
    assert main(argv) == 130
    err = capsys.readouterr().err
    assert "\nadaug montecarlo: interrupted after 4 of 20 runs" in err, repr(err)
    assert all(not x.startswith("[") or "adaug" not in x for x in _lines(err)), repr(err)

    monkeypatch.setattr(mc, "design_metrics", real)
    saves = []

    def full(path, data):
        saves.append(path)
        if len(saves) > 4:  # the metadata, then the table after each of three runs
            raise AdaugError(f"cannot write {path}: No space left on device; choose a "
                             "writable output directory or free some space")
        return real_write(path, data)

    real_write = mc.write_atomic
    monkeypatch.setattr(mc, "write_atomic", full)
    monkeypatch.setattr(mc, "CHECKPOINT_INTERVAL", 0.0)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "\nadaug montecarlo: error: cannot write " in err, repr(err)
    assert "No space left on device" in _message(err)[-1]


# ------------------------------------------------------------------ Dask
def _distributed():
    return pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def paper_reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "mc.csv"
    res = subprocess.run(_command([*PAPER, "--out", out]), capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    return out


def _serve(mode: str):
    """A TCP server on a free port that is not Dask: ``silent`` accepts and says nothing,
    ``http`` answers like a web server. Returns ``(address, stop)``."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    conns, stop = [], threading.Event()

    def run():
        srv.settimeout(0.2)
        while not stop.is_set():
            try:
                c, _ = srv.accept()
            except OSError:
                continue
            conns.append(c)
            if mode == "http":
                c.sendall(b"HTTP/1.0 200 OK\r\nContent-Type: text/html\r\n\r\n<p>hi</p>" * 8)

    threading.Thread(target=run, daemon=True).start()

    def close():
        stop.set()
        for c in conns:
            c.close()
        srv.close()
    return f"tcp://127.0.0.1:{srv.getsockname()[1]}", close


@pytest.mark.slow  # waits out a Dask timeout
@pytest.mark.parametrize("mode, needle", [
    ("silent", "did not answer as a Dask scheduler within 1.5 s"),
    ("http", "does not speak Dask's protocol"),
])
def test_a_server_that_is_not_dask_is_one_line_within_the_timeout(tmp_path, mode, needle):
    _distributed()
    address, close = _serve(mode)
    try:
        t0 = time.monotonic()
        res = subprocess.run(_command(["montecarlo", "torsional-bottom", "tracking",
                                       "--samples", "2", "--scheduler", address, "--out",
                                       tmp_path / "mc.csv"],
                                      **{"adaug.paper.campaigns.CONNECT_TIMEOUT": 0.5,
                                         "adaug.paper.campaigns.CONNECT_GRACE": 1.0}),
                             capture_output=True, text=True, timeout=120)
        took = time.monotonic() - t0
    finally:
        close()
    assert res.returncode == 2, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert needle in res.stderr, res.stderr
    assert took < 60  # it hung for more than 120 s


def _scheduler(tmp_path, workers: int = 1):
    """A Dask scheduler (and ``workers`` workers without nannies, so that a killed one stays
    dead) in processes of their own; returns ``(address, scheduler, [workers])``."""
    file = tmp_path / "scheduler.json"
    sched = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                              "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                              "--scheduler-file", str(file)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t0 = time.monotonic()
    while not file.exists() and time.monotonic() - t0 < 60:
        time.sleep(0.1)
    import json

    time.sleep(0.2)
    address = json.loads(file.read_text())["address"]
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                               "--no-nanny", "--nthreads", "1", "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for _ in range(workers)]
    with _distributed().Client(address, timeout="30s") as c:
        c.wait_for_workers(workers, timeout=60)
    return address, sched, procs


def _stop(*procs):
    for p in procs:
        if p.poll() is None:
            p.kill()
        p.wait()


@pytest.mark.slow  # a Dask cluster started and lost
@pytest.mark.parametrize("what", ["scheduler", "worker"])
def test_a_lost_scheduler_or_worker_is_one_line_and_resumable(tmp_path, paper_reference,
                                                             what):
    """R3, R4: the scheduler killed mid-campaign (it printed 31 lines of tracebacks), or
    its only worker killed (it waited until Ctrl-C): one line within the heartbeat or
    no-worker timeout, the finished rows kept, and --resume on this machine's threads
    finishes the same table."""
    _distributed()
    address, sched, workers = _scheduler(tmp_path)
    out = tmp_path / "mc.csv"
    # a heartbeat long enough that a loaded machine's scheduler still answers in time (at
    # 3 s, with the tests' other processes on both cores, it missed before the kill)
    constants = {"adaug.paper.campaigns.HEARTBEAT_TIMEOUT": 15.0,
                 "adaug.paper.campaigns.NO_WORKER_TIMEOUT": 3.0}
    try:
        proc = subprocess.Popen(_command([*PAPER, "--scheduler", address, "--out", out],
                                         **constants),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        t0 = time.monotonic()
        while not out.exists() and proc.poll() is None and time.monotonic() - t0 < 120:
            time.sleep(0.05)
        _stop(sched if what == "scheduler" else workers[0])
        t_kill = time.monotonic()
        _, err = proc.communicate(timeout=120)
        took = time.monotonic() - t_kill
    finally:
        _stop(sched, *workers)
    if proc.returncode == 0:
        pytest.skip("the campaign finished before the kill")
    assert proc.returncode == 2, err
    (line,) = _message(err)
    assert "Traceback" not in err
    if what == "scheduler":
        # which one depends on what the client was doing at the kill: asking for the
        # workers, waiting for a batch, or fetching a finished one
        assert ("the Dask scheduler stopped answering" in line
                or "the Dask scheduler dropped a batch" in line
                or "the connection to the Dask cluster broke while fetching a batch" in line), line
    else:
        assert "no Dask worker has been connected for 3 s" in line, line
    assert took < 30, took
    _finish(PAPER, out)
    _same_table(out, paper_reference)


#: random interrupts of the Dask campaign below (ADAUG_DASK_INTERRUPTS=10 on demand: the
#: issue's ten; each costs a cluster campaign, so the test run takes three)
DASK_INTERRUPTS = int(os.environ.get("ADAUG_DASK_INTERRUPTS", "3"))


@pytest.mark.slow  # a Dask cluster and DASK_INTERRUPTS interrupted campaigns
def test_random_interrupts_of_a_dask_campaign_then_resume_give_the_uninterrupted_table(
        tmp_path, paper_reference):
    cluster = _distributed().LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                          protocol="tcp", host="127.0.0.1",
                                          dashboard_address=None)
    rng = random.Random(127)
    try:
        argv = [*PAPER, "--scheduler", cluster.scheduler_address]
        for k in range(DASK_INTERRUPTS):
            out = tmp_path / f"mc{k}.csv"
            sig = rng.choice([signal.SIGTERM, signal.SIGHUP, signal.SIGKILL])
            rc, err = _interrupt(argv, out, sig, rng.uniform(0.0, 2.0))
            _check_interrupted(rc, err, sig, out)
            _finish(argv, out)
            _same_table(out, paper_reference)
    finally:
        cluster.close()


@pytest.mark.slow  # a Dask cluster and three campaigns
def test_sigterm_of_a_dask_campaign_then_resume_on_the_cluster(tmp_path, paper_reference):
    cluster = _distributed().LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                          protocol="tcp", host="127.0.0.1",
                                          dashboard_address=None)
    try:
        out = tmp_path / "mc.csv"
        argv = [*PAPER, "--scheduler", cluster.scheduler_address]
        rc, err = _interrupt(argv, out, signal.SIGTERM, 0.5)
        _check_interrupted(rc, err, signal.SIGTERM, out)
        _finish(argv, out)
    finally:
        cluster.close()
    _same_table(out, paper_reference)
