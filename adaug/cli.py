"""The ``adaug`` command.

Each verb is a function ``(args) -> (data, text)``: ``--json`` prints ``data`` as one JSON
object, otherwise ``text`` is printed. Each verb imports what it needs inside its function, so
that ``adaug --help``, every verb's ``--help`` and ``adaug cases`` start without loading NumPy,
SymPy, python-control, SciPy, CasADi, cvxpy or matplotlib (``tests/test_cli_startup.py``;
``python -m benchmarks.startup`` times them).
Exit status: 0 done; 1 done, but a required check is violated (``verify``; an inconclusive
one is reported, exit 0), a claim failed or the design's run diverged where no passing claim
says it diverges (``run``); 2 bad input or an environment problem (an :class:`AdaugError`, an
unwritable path, a full disk, memory), as one line on stderr naming it and the fix; 3 an
internal error (one line; ``--debug`` shows the traceback, which is a bug to report); 130
interrupted (Ctrl-C), 143 terminated (SIGTERM), 129 hung up (SIGHUP): the two signals are
handled as Ctrl-C is (a campaign writes its finished runs, and ``--resume`` runs the rest).
``--debug`` shows the traceback of every error instead of the line. Warnings are one line, and
every message starts on a line of its own (after a progress bar's). With ``--json`` stdout holds
the JSON object only: what a plant file prints goes to stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import signal
import sys
import traceback
from collections.abc import Callable
from pathlib import Path

from adaug import __version__
from adaug.errors import AdaugError, Terminated

Handler = Callable[[argparse.Namespace], tuple[object, str]]

#: ``adaug.sim.augmented.MODES``, spelled here so that ``--help`` does not import CasADi
#: (tests/test_cli.py checks that the two agree)
RUN_MODES = ("adaptive", "nn-frozen", "nn-linearised", "linear", "linear-integral", "open")

#: each built-in case's ``(title, section)``, as ``adaug.paper.get_case(name)`` has them,
#: spelled here so that ``adaug cases`` does not build the cases (SymPy, python-control:
#: seconds); tests/test_cli_startup.py checks that the two agree
CASE_TITLES = {
    "torsional-bottom": ("3-disk torsional pendulum, bottom disk (collocated)",
                         "Bottom Disk Control - a Collocated Control Problem"),
    "torsional-middle": ("3-disk torsional pendulum, middle disk (non-collocated)",
                         "Middle Disk Control - a Non-collocated Control Problem"),
    "cart-pendulum": ("Cart inverted pendulum (non-minimum phase)",
                      "Experimental Results with an Inverted Pendulum"),
}


def __getattr__(name: str):
    # ``write_atomic`` is re-exported for scripts, loaded on first use (adaug.io needs NumPy)
    if name == "write_atomic":
        from adaug.io import write_atomic

        return write_atomic
    raise AttributeError(f"module 'adaug.cli' has no attribute {name!r}")


# ----------------------------------------------------------------------------- verbs
def _cases(args: argparse.Namespace) -> tuple[object, str]:
    from adaug.paper import CASE_NAMES

    rows = [{"name": n, "title": CASE_TITLES[n][0], "section": CASE_TITLES[n][1]}
            for n in CASE_NAMES]
    text = "\n".join(f"{r['name']:18s} {r['title']}" for r in rows)
    return {"cases": rows}, text


def _check_out(args: argparse.Namespace) -> None:
    """Every output path checked before any work: an empty one (it would write into the
    current folder), a folder where a file is written or a file where a folder is, a
    folder that cannot be written."""
    def check_writable_dir(path: Path) -> None:  # adaug.io (NumPy) only for a verb that writes
        from adaug.io import check_writable_dir

        check_writable_dir(path)

    for name in ("out", "output"):
        if getattr(args, name, None) is not None and not str(getattr(args, name)).strip():
            raise AdaugError(f"--{name if name == 'out' else 'output'} is empty; name the "
                             "output (a folder, or a file where the verb writes one)")
    verb = getattr(args, "verb", None)
    if verb in ("run", "reproduce"):
        check_writable_dir(Path(args.out))
    elif verb == "codegen":
        check_writable_dir(Path(args.output))
    elif verb == "export-fmu":
        out = Path(args.output)
        if out.is_dir():
            raise AdaugError(f"-o {out}: is a folder; name the FMU's file (e.g. {out}/x.fmu)")
        check_writable_dir(out.parent)
    elif verb == "montecarlo":
        _campaign_out(args)


def _setup(args: argparse.Namespace, *paper_only: str):
    """The user's :class:`~adaug.PlantSetup` when CASE is a plant file, else None."""
    from adaug.plant_file import is_plant_file, load_setup

    if not is_plant_file(args.case):
        return None
    given = [o for o in paper_only if getattr(args, o.lstrip("-").replace("-", "_"), None)]
    if given:
        raise AdaugError(f"{', '.join(given)}: only for the paper's cases, not for a plant "
                         f"file ({args.case})")
    return load_setup(args.case)


def _cached(compute: Handler) -> Handler:
    """``compute`` answered from the results cache when it holds the result
    (:mod:`adaug.results_cache`; ``--no-cache`` bypasses it)."""
    def handler(args: argparse.Namespace) -> tuple[object, str]:
        from adaug.results_cache import cached_verb

        return cached_verb(args, compute)

    handler.__name__ = handler.__qualname__ = compute.__name__
    handler.__doc__ = compute.__doc__
    return handler


def _derive(args: argparse.Namespace) -> tuple[object, str]:
    setup = _setup(args)
    if setup is not None:
        from adaug.modeling import derivation_dict, derivation_text

        d = derivation_dict(setup.plant, setup.design.model)
        return d, derivation_text(d)
    from adaug.paper.derivation import derive, derive_text

    d = derive(args.case)
    return d, derive_text(d)


def _design(args: argparse.Namespace) -> tuple[object, str]:
    from adaug.synthesis.report import design_text

    setup = _setup(args, "--variant")
    if setup is not None:
        from adaug.modeling import linearize
        from adaug.synthesis.report import adaptive_loop_summary, design_dict

        d = design_dict(setup.design)
        if setup.design.usable:
            where = f"{setup.plant.name} linearised at the origin"
            try:
                lin = linearize(setup.plant)
            except AdaugError:
                lin = None
            if lin is not None:
                d["sampled_adaptive_loop"][where] = adaptive_loop_summary(
                    setup.design, plant=lin, name=where)
        return d, design_text(d)
    from adaug.paper.designs import design_report

    d = design_report(args.case, args.variant)
    return d, design_text(d)


def _verify(args: argparse.Namespace) -> tuple[object, str]:
    setup = _setup(args, "--variant")
    if setup is not None:
        checks = setup.verify()
        data = {"case": args.case} | checks.to_json()
    else:
        from adaug.paper.designs import design_for_case
        from adaug.paper.verify import verify_case

        checks = verify_case(args.case, design_for_case(args.case, args.variant))
        data = {"case": args.case, "variant": args.variant} | checks.to_json()
    # exit 1 only when a required check fails; an inconclusive one is reported as such
    violated = [c.name for c, req in checks if req and c.status == "violated"]
    inconclusive = [c.name for c, req in checks if req and c.status == "inconclusive"]
    args.exit_status = 1 if violated else 0
    data |= {"violated": violated, "inconclusive": inconclusive,
             "exit_status": args.exit_status}
    verdict = (f"required checks violated (exit 1): {'; '.join(violated)}" if violated else
               "no required check is violated (exit 0)")
    if inconclusive:
        verdict += ("; inconclusive, neither shown to hold nor to fail: "
                    + "; ".join(inconclusive))
    return data, checks.text() + "\n" + verdict


def _bounds_given(args: argparse.Namespace) -> dict[str, object]:
    """``--bounds NAME=VALUE[,NAME=VALUE]`` (repeatable) as ``{name: b or (lo, hi)}``.

    The syntax is checked here; names and values by :func:`adaug.sim.bounds.check_bounds`
    (through :meth:`adaug.PlantSetup.run_bounds`), against the plant.
    """
    out: dict[str, object] = {}
    for text in getattr(args, "bounds", None) or ():
        for item in filter(None, (x.strip() for x in text.split(","))):
            name, sep, value = (x.strip() for x in item.partition("="))
            lo, colon, hi = value.partition(":")
            try:
                parsed = (float(lo), float(hi)) if colon else float(value)
            except ValueError:
                parsed = None
            if not (sep and name and value) or parsed is None:
                raise AdaugError(f"--bounds {item!r}: write NAME=VALUE (|NAME| <= VALUE) or "
                                 "NAME=LO:HI, several separated by commas, e.g. "
                                 "--bounds theta_m=2,u=-12:12")
            out[name] = parsed
    return out


def _no_bounds(args: argparse.Namespace) -> None:
    """``--bounds`` is refused for a paper case (its scenarios have their own bounds)."""
    if getattr(args, "bounds", None):
        raise AdaugError("--bounds: sets the divergence bounds of a plant file's runs; the "
                         "paper's scenarios have their own (a disk past one revolution or "
                         "twice its reference envelope, the cart past its track or "
                         "|theta| > pi/2: adaug.paper.experiments.scenario_bounds)")


def _cores() -> int:
    """The CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class _Line:
    """Whether a progress bar's line is open on stderr (drawn without its newline)."""

    open = False


def _end_line() -> str:
    """The newline that ends an open progress bar's line ("" when none is open), so that the
    next message starts on a line of its own."""
    was, _Line.open = _Line.open, False
    return "\n" if was else ""


def _progress_bar(what: str, width: int = 30) -> Callable[[int, int], None]:
    """``progress(done, total)`` drawing ``[#####.....] done/total what`` on stderr."""
    def progress(done: int, total: int) -> None:
        n = width * done // max(total, 1)
        end = "\n" if done >= total else ""
        print(f"\r[{'#' * n}{'.' * (width - n)}] {done}/{total} {what}", end=end,
              file=sys.stderr, flush=True)
        _Line.open = done < total
    return progress


def _campaign_out(args: argparse.Namespace) -> Path:
    """``--out`` checked before any run: a .csv or .parquet file in a writable folder."""
    from adaug.io import check_writable_dir
    from adaug.sim.montecarlo import require_parquet

    out = Path(args.out)
    if out.is_dir():
        raise AdaugError(f"--out {out}: is a folder; name the table's file (.csv or .parquet)")
    if out.suffix.lower() not in (".csv", ".parquet"):
        raise AdaugError(f"--out {out}: the table is written as .csv or .parquet; name the "
                         "file with one of these suffixes")
    if out.suffix.lower() == ".parquet":
        require_parquet()  # before the runs, not after
    check_writable_dir(out.parent)
    return out


def _user_campaign(args: argparse.Namespace, setup):
    from adaug.sim import monte_carlo

    sc = setup.scenario(args.scenario, args.t_final)
    camp = monte_carlo(setup.design, setup.plant, samples=args.samples, t_final=sc["t_final"],
                       spreads=args.param or (), y_c=sc["y_c"], d=sc["d"], x0=sc["x0"],
                       bounds=setup.run_bounds(sc["x0"], _bounds_given(args)),
                       mode=args.mode, seed=args.seed, workers=args.workers, name=setup.name,
                       progress=None if args.json else _progress_bar("runs"),
                       spec=args.spec or (), out=args.out, scenario=args.scenario,
                       lanes=args.lanes, resume=args.resume)
    return camp, "no sensor model"


def _montecarlo(args: argparse.Namespace) -> tuple[object, str]:
    from adaug.sim.montecarlo import parse_spec

    specs = [parse_spec(x) for x in args.spec or ()]  # bad text fails before the runs
    setup = _setup(args, "--fault", "--scheduler")
    out = _campaign_out(args)
    if setup is not None:
        camp, sensors = _user_campaign(args, setup)
    else:
        _no_bounds(args)
        from adaug.paper.campaigns import run_campaign

        camp = run_campaign(args.case, args.scenario, samples=args.samples, seed=args.seed,
                            spreads=args.param or (), faults=args.fault or (), mode=args.mode,
                            workers=args.workers, batch=args.batch, t_final=args.t_final,
                            scheduler=args.scheduler, spec=args.spec or (), out=out,
                            lanes=args.lanes, resume=args.resume,
                            progress=None if args.json else _progress_bar("runs"))
        sensors = "encoders on"
    path = out
    summ = camp.summary(spec=specs) | {"table": str(path)}
    text = (f"{camp.case} / {camp.scenario} ({camp.mode}): {summ['samples']} runs, seed "
            f"{camp.seed}, spreads {', '.join(summ['spreads']) or 'none'}, faults "
            f"{', '.join(camp.faults) or 'none'} ({sensors}; "
            f"{'scalar path' if camp.lanes == 1 else f'{camp.lanes} SIMD lanes'})\n"
            f"within bounds: {summ['fraction_within_bounds']:.1%}"
            + (f"; meeting {' and '.join(summ['spec'])}: {summ['fraction_meeting_spec']:.1%}"
               if summ["spec"] else "")
            + f"; worst by {summ['metric']}: "
            + ", ".join(f"run {w['run']}" + (" (diverged)" if w["diverged"] else
                                             f" {w.get(summ['metric'], float('nan')):.4g}")
                        for w in summ["worst"]) + f"\ntable: {path}")
    return summ, text


def _paper_check(args: argparse.Namespace) -> tuple[object, str]:
    from adaug.paper.audit import paper_check, paper_check_text

    claims = paper_check()
    return [c.to_json() for c in claims], paper_check_text(claims)


def _user_run(args: argparse.Namespace, setup) -> tuple[object, str]:
    from adaug.sim import COMPARED_MODES, ablation

    sc = setup.scenario(args.scenario, args.t_final)
    modes = (args.mode,) if args.mode else COMPARED_MODES
    ab = ablation(setup.design, setup.plant, modes=modes, name=f"{setup.name} {args.scenario}",
                  bounds=setup.run_bounds(sc["x0"], _bounds_given(args)), **sc)
    files = ab.save(Path(args.out))
    # the run fails when the design's own run (adaptive, or the one mode asked) diverged
    args.exit_status = 1 if modes[-1] in ab.diverged else 0
    data = ab.to_json() | {"files": {k: str(v) for k, v in files.items()}}
    why = [f"  {m}: {r.metadata['divergence_message']}" for m, r in ab.runs.items()
           if r.diverged and "divergence_message" in r.metadata]
    return data, "\n".join([ab.text(), *why, "files: " + ", ".join(map(str, files.values()))])


def _run(args: argparse.Namespace) -> tuple[object, str]:
    from adaug.io import check_writable_dir

    setup = _setup(args, "--fault", "--seed")
    check_writable_dir(Path(args.out))  # (checked before any work too: _check_out)
    if setup is not None:
        return _user_run(args, setup)
    from adaug.paper.faults import check_faults
    from adaug.paper.scenarios import get_scenario, run_scenario, scenario_text

    if args.t_final is not None:
        raise AdaugError("--t-final: the paper's scenarios have the horizons of its figures; "
                         "it sets the horizon of a plant file's scenario")
    _no_bounds(args)
    scn = get_scenario(args.case, args.scenario)
    faults = check_faults(args.fault or (), args.case)
    if args.seed is not None and not faults:
        raise AdaugError("--seed sets the random sequences of --fault (noise, jitter, "
                         "nn-init); without a fault the run is deterministic and takes no "
                         "seed")
    sr = run_scenario(scn, args.mode, faults=faults, seed=args.seed)
    # 1 when a claim fails or the design's own (adaptive) run diverged where no claim says
    # it diverges; a divergence a passing claim states (the cart after the NN is switched
    # off, the linear loop falling where the paper says it falls) is no failure
    adaptive = sr.metrics.get("adaptive", {})
    claimed = {k for c in sr.claims if c.passed for k in c.diverges}
    args.exit_status = int(any(not c.passed for c in sr.claims)
                           or (bool(adaptive.get("diverged", False))
                               and "adaptive" not in claimed))
    from adaug.paper.faults import SEEDED_FAULTS

    seeded = any(f.name in SEEDED_FAULTS for f in faults)
    seed = next(iter(sr.results.values())).metadata["seed"]  # the one the runs used
    files = sr.save(Path(args.out), tag=f"-seed{int(seed)}" if seeded else "")
    data = sr.to_json()
    data["files"] = {k: str(v) for k, v in files.items()}
    return data, scenario_text(sr, files)


def _reproduce(args: argparse.Namespace) -> tuple[object, str]:
    from adaug.paper.reproduction import reproduce

    summary, text = reproduce(Path(args.out), progress=not args.json, quick=args.quick)
    # 1 when a claim fails at the design (a fragile one is named, and passes)
    args.exit_status = int(bool(summary["failed_claims"]))
    return summary, text


def _export_fmu(args: argparse.Namespace) -> tuple[object, str]:
    setup = _setup(args)
    if setup is not None:
        from adaug.export import export_fmu

        e = export_fmu(setup.design, Path(args.output), plant=setup.plant, what=args.what,
                       fmi=args.fmi, name=setup.name)
    else:
        from adaug.paper.exports import export_case_fmu

        e = export_case_fmu(args.case, Path(args.output), what=args.what, fmi=args.fmi)
    text = (f"wrote {e.path} ({e.size} bytes): FMI {e.fmi}.0 Co-Simulation, {e.what} of "
            f"{e.case}, model identifier {e.identifier}\n"
            + "  " + ", ".join(f"{n} (vr {vr})" for n, vr in e.variables.items()))
    return e.to_json(), text


def _codegen(args: argparse.Namespace) -> tuple[object, str]:
    from adaug.export.c_code import write_controller_code

    setup = _setup(args)
    if setup is not None:
        from adaug.export import controller_code

        code = controller_code(setup.design, setup.plant, name=setup.name)
    else:
        from adaug.paper.exports import case_controller_code

        code = case_controller_code(args.case)
    paths = write_controller_code(code, Path(args.output))
    data = code.to_json() | {"paths": [str(p) for p in paths]}
    text = (f"wrote {', '.join(str(p) for p in paths)}: {code.prefix}_init/_step/_reset, "
            f"T = {code.T:g} s, measured outputs {', '.join(code.output_names)}")
    return data, text


# ----------------------------------------------------------------------------- parser
class _Parser(argparse.ArgumentParser):
    """Usage errors as one line (and exit status 2), like every other error."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _integer(minimum: int, what: str) -> Callable[[str], int]:
    """An argparse type: an integer >= ``minimum``, else a usage error saying ``what``."""
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            v = minimum - 1
        if v < minimum:
            raise argparse.ArgumentTypeError(f"{text!r} is not {what}")
        return v
    return parse


_positive_int = _integer(1, "a positive integer")
_seed = _integer(0, "an integer >= 0")


def _seconds(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = float("nan")
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive, finite number of "
                                         "seconds")
    return v


def _add(sub, name: str, handler: Handler, help: str, *, json_flag: bool = True):
    p = sub.add_parser(name, help=help, description=help)
    if json_flag:
        p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(handler=handler)
    return p


def _bounds_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--bounds", action="append", metavar="NAME=VALUE[,NAME=VALUE]",
                   help="divergence bounds of a plant file's runs: |NAME| <= VALUE (or "
                        "NAME=LO:HI) for a state, output or signal (x, y, u, u_ad, ...), "
                        "over the defaults (y within twice the reference model's envelope, "
                        "the states and u within twice the file's region) and its "
                        "PlantSetup(bounds=...); repeatable")


def _no_cache_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-cache", action="store_true", dest="no_cache",
                   help="compute the result again instead of answering from the results "
                        "cache (a result is cached by the plant or plant file and the modules "
                        "it imports from its folder, the options and adaug's version; "
                        "ADAUG_RESULTS_CACHE=0 turns the cache off)")


def _case_or_plant_file(text: str) -> str:
    from adaug.paper import CASE_NAMES
    from adaug.plant_file import is_plant_file

    if text in CASE_NAMES or is_plant_file(text):
        return text
    raise argparse.ArgumentTypeError(
        f"invalid choice: {text!r} (choose from {', '.join(CASE_NAMES)}, or give your own "
        "plant as path/to/file.py:NAME)")


def _case_argument(p: argparse.ArgumentParser) -> None:
    from adaug.paper import CASE_NAMES

    p.add_argument("case", type=_case_or_plant_file, metavar="CASE",
                   help=f"one of {', '.join(CASE_NAMES)}, or path/to/file.py:NAME: a "
                        "function NAME of that file returning an adaug.PlantSetup (your "
                        "plant and design; see the README)")


def build_parser() -> argparse.ArgumentParser:

    parser = _Parser(
        prog="adaug",
        description="Adaptive output-feedback augmentation of linear controllers: derive, "
                    "design, verify, simulate and export the paper's cases or your own plant.",
    )
    parser.add_argument("--version", action="version", version=f"adaug {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the full traceback of an error instead of one line")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    sub.required = True
    _add(sub, "cases", _cases, "list the built-in cases")
    p = _add(sub, "derive", _cached(_derive),
             "derive a case: relative degree, normal form, zero dynamics, Delta1, Delta2, "
             "transfer functions")
    _case_argument(p)
    _no_cache_option(p)
    p = _add(sub, "design", _cached(_design),
             "the augmented design of a case: controller, Abar, P, observer, NN, u_dc")
    _case_argument(p)
    p.add_argument("--variant", default=None,
                   help="'printed-A_c' (torsional-middle: controller (40) with the printed "
                        "A_c[2,3] = 128.7), 'as-printed' (torsional-middle: (40) entirely as "
                        "printed), 'high-bandwidth' (cart-pendulum) or 'no-u_dc' "
                        "(torsional-bottom: the design without u_dc)")
    _no_cache_option(p)
    p = _add(sub, "verify", _cached(_verify),
             "check every assumption and certificate of a case's design (exit 1 when a "
             "required check is violated)")
    p.epilog = ("exit status: 0 no required check is violated: all hold, or some are "
                "inconclusive (neither shown to hold nor to fail; reported as such, with what "
                "to try); 1 a required check is violated; 2 bad input or an environment "
                "problem (one line on stderr); 3 an internal error")
    _case_argument(p)
    p.add_argument("--variant", default=None, help="design variant (see adaug design)")
    _no_cache_option(p)
    p = _add(sub, "montecarlo", _montecarlo,
             "run a scenario over random spreads of truth-model parameters (fixed design)")
    _case_argument(p)
    p.add_argument("scenario", metavar="SCENARIO",
                   help="a scenario of the case or plant file (adaug run)")
    p.add_argument("--samples", type=_positive_int, required=True, help="number of runs")
    p.add_argument("--seed", type=_seed, default=0, help="seed of the campaign (default 0)")
    p.add_argument("--param", action="append", metavar="NAME=DIST",
                   help="factor on a truth parameter: NAME=normal(m,s) or NAME=uniform(a,b); "
                        "repeatable")
    p.add_argument("--fault", action="append", metavar="NAME[=VALUE]",
                   help="a fault of adaug run in every run, e.g. noise=1 (sensor noise of one "
                        "encoder quantum, a new realisation per run); repeatable")
    p.add_argument("--workers", type=_positive_int, default=_cores(),
                   help="threads (default: every core this process may use); results do "
                        "not depend on it")
    p.add_argument("--batch", type=_positive_int, default=16,
                   help="runs per Dask task (with --scheduler); results do not depend on it")
    p.add_argument("--lanes", default=None, choices=("auto", "1", "4", "8"),
                   help="runs per SIMD group (default $ADAUG_LANES, else auto: 8 with "
                        "AVX-512, 4 with AVX2); 1: the scalar path, each run exactly as adaug "
                        "run simulates it; a row differs between widths only by the last-ulp "
                        "differences of the vector libm")
    p.add_argument("--spec", action="append", metavar="METRIC<=VALUE",
                   help="a condition a run must meet (>=, <, > too), e.g. "
                        "rms_error<=0.005; the summary gives the fraction of runs "
                        "within bounds that meet all of them; repeatable")
    p.add_argument("--mode", default="adaptive", help="the scenario's run to perturb")
    _bounds_option(p)
    p.add_argument("--t-final", type=_seconds, default=None, dest="t_final",
                   help="shorter horizon (s, absolute time)")
    p.add_argument("--out", default="results/montecarlo.csv",
                   help="the table: .csv, or .parquet (needs pyarrow: adaug[parquet])")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the batches on a Dask distributed cluster (tcp://host:port; "
                        "pip install 'adaug[cluster]'); a scheduler that does not answer "
                        "within 10 s, stops answering for 10 s or has no worker for 30 s "
                        "ends the campaign in one line, its finished runs kept")
    p.add_argument("--resume", action="store_true",
                   help="continue the campaign whose table is at --out (interrupted, or "
                        "stopped by a lost cluster): only its missing runs run, and the table "
                        "is the one an uninterrupted campaign writes; refused for the table "
                        "of another campaign (its metadata: design, spreads, seed, horizon, "
                        "...); no table there: the campaign starts")
    _add(sub, "paper-check", _paper_check,
         "audit the paper: derive every stated number again and say where it disagrees")
    p = _add(sub, "run", _run,
             "simulate a scenario of the paper on the truth model (sampled-data loop) and "
             "check its claims")
    _case_argument(p)
    p.add_argument("scenario", metavar="SCENARIO",
                   help="tracking, disturbance (torsional cases); regulation, square-wave "
                        "(cart-pendulum); for a plant file: step, square-wave or one of its "
                        "own")
    p.add_argument("--mode", choices=RUN_MODES, default=None,
                   help="run only this controller mode (default: every mode the scenario "
                        "compares; for a plant file linear, linear-integral, nn-frozen, "
                        "nn-linearised and adaptive)")
    p.add_argument("--t-final", type=_seconds, default=None, dest="t_final",
                   help="horizon of a plant file's scenario (s)")
    _bounds_option(p)
    p.add_argument("--out", default="results/sim",
                   help="output directory for the .npz, metrics JSON and figure "
                        "(default: results/sim)")
    p.add_argument("--seed", type=_seed, default=None,
                   help="seed of the fault's random sequences (default "
                        "CHOICES['simulation']['fault_seed'])")
    p.add_argument("--fault", action="append", default=[], metavar="NAME[=VALUE]",
                   help="inject a fault (repeatable): noise, quantisation, saturation, "
                        "rate-limit, delay, jitter, dropout, mass-step, nn-init, gate; the "
                        "default value is CHOICES['simulation']['fault_*'] (see "
                        "adaug.paper.faults)")
    p = _add(sub, "export-fmu", _export_fmu,
             "export a case as an FMI 2.0/3.0 Co-Simulation FMU (closed loop or controller), "
             "with its C sources")
    _case_argument(p)
    p.add_argument("--what", choices=("closed-loop", "controller"), default="closed-loop",
                   help="closed-loop: truth plant and controller (inputs y_c, d); controller: "
                        "the controller alone (inputs the measured outputs and y_c)")
    p.add_argument("--fmi", type=int, choices=(2, 3), default=2, help="FMI version (default 2)")
    p.add_argument("-o", "--output", required=True, metavar="FILE.fmu", help="the FMU to write")
    p = _add(sub, "codegen", _codegen,
             "write the controller of a case as plain C: adaug_<case>.c/.h (init, step, reset) "
             "and a README")
    _case_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output directory")
    p = _add(sub, "reproduce", _reproduce,
             "the main job: reproduce the paper's cases and write a report")
    p.add_argument("--out", default="results", help="output directory (default: results)")
    p.add_argument("--quick", action="store_true",
                   help="skip the claims' ranges over the design neighbourhood "
                        "(adaug.paper.sensitivity; about a minute less)")
    return parser


#: what to do about an OSError, by errno name (the default: check the path)
_OS_FIX = {"ENOSPC": "free some space or write elsewhere (--out / -o)",
           "EDQUOT": "free some space or write elsewhere (--out / -o)",
           "EACCES": "choose a path you may write (--out / -o)",
           "EPERM": "choose a path you may write (--out / -o)",
           "EROFS": "the file system is read-only: write elsewhere (--out / -o)"}


def _one_line(exc: BaseException) -> tuple[int, str]:
    """Exit status and the line of an exception that reached the top (module docstring)."""
    if isinstance(exc, AdaugError):
        return 2, f"error: {exc}"
    if isinstance(exc, OSError):
        import errno

        name = errno.errorcode.get(exc.errno or 0, "")
        where = f"{exc.filename}: " if exc.filename else ""
        fix = _OS_FIX.get(name, "check the path and its permissions")
        return 2, f"error: {where}{exc.strerror or exc}; {fix}"
    if isinstance(exc, MemoryError):
        return 2, ("error: out of memory; use a shorter --t-final, fewer --samples or fewer "
                   "--workers")
    return 3, (f"internal error: {type(exc).__name__}: {exc}; rerun with --debug for the "
               "traceback, and report it")


def _warning_line(message, category, filename, lineno, line=None) -> str:
    return f"{_end_line()}adaug: warning: {message}\n"


class _Signals:
    """SIGTERM and SIGHUP raise :class:`~adaug.errors.Terminated` (a ``KeyboardInterrupt``)
    in the main thread, as Ctrl-C raises ``KeyboardInterrupt``: whatever runs stops the way
    it stops on Ctrl-C (a campaign writes its finished runs). A second signal while the
    first is handled is ignored, so that the table is written in full."""

    SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))

    def __init__(self):
        self.saved, self.fired = {}, False

    def _raise(self, signum, frame):
        if not self.fired:
            self.fired = True
            raise Terminated(signum)

    def __enter__(self):
        for s in self.SIGNALS:
            try:
                self.saved[s] = signal.signal(s, self._raise)
            except ValueError:  # not the main thread (main() called from a thread)
                break
        return self

    def __exit__(self, *exc):
        for s, h in self.saved.items():
            signal.signal(s, h)
        return False


@contextlib.contextmanager
def _stdout_to_stderr():
    """While the verb runs, stdout goes to stderr (Python's ``print`` and file descriptor
    1, the C libraries' and subprocesses'), so that ``--json`` prints nothing but its
    object: a plant file's own output cannot corrupt it."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # no descriptor 1 (a closed stdout): Python's stdout only
        saved = None
    if saved is not None:
        os.dup2(2, 1)
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        sys.stdout.flush()
        if saved is not None:
            os.dup2(saved, 1)
            os.close(saved)


def main(argv: list[str] | None = None) -> int:
    """Run the ``adaug`` command (module docstring: exit statuses).

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status.
    """
    import warnings

    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # a usage error (one line, status 2), --help or --version (0)
        return exc.code if isinstance(exc.code, int) else 2
    saved = warnings.formatwarning
    warnings.formatwarning = _warning_line
    as_json = getattr(args, "json", False)
    _Line.open = False
    try:
        with _Signals(), (_stdout_to_stderr() if as_json else contextlib.nullcontext()):
            _check_out(args)
            data, text = args.handler(args)
        if as_json:
            from adaug.io import to_jsonable

            out = json.dumps(to_jsonable(data), indent=2, allow_nan=False)
        else:
            out = text
    except KeyboardInterrupt as exc:
        print(f"{_end_line()}adaug {args.verb}: {_interrupted(exc, args)}", file=sys.stderr)
        return 128 + int(getattr(exc, "signum", signal.SIGINT))
    except Exception as exc:  # noqa: BLE001  (the one place every error becomes a line)
        head = _end_line()
        if args.debug:
            traceback.print_exc()
        status, line = _one_line(exc)
        if not args.debug:
            print(f"{head}adaug {args.verb}: {line}", file=sys.stderr)
        return status
    finally:
        warnings.formatwarning = saved
    print(out)
    return int(getattr(args, "exit_status", 0))


def _interrupted(exc: KeyboardInterrupt, args: argparse.Namespace) -> str:
    """The line of an interruption; a campaign's says how to finish it."""
    line = str(exc) or "interrupted"
    if getattr(exc, "path", None) is not None and getattr(exc, "done", 0):
        line += "; the same command with --resume runs the rest"
    return line


if __name__ == "__main__":
    sys.exit(main())
