"""Closed-loop benchmark: the same augmented loop through adaug and its peers.

``python -m benchmarks.closed_loop [--seconds 60] [--peer-seconds 5] [--repeat 5] [--json]``

The loop is torsional-bottom / tracking, adaptive (truth model, 1 kHz controller, the case's
RK4 sub-steps, ``CHOICES["simulation"]["torsional_substeps"]``). It runs through

* adaug's engine: the CasADi C of one sample and a C driver loop in one cached library
  (:mod:`adaug.sim.native`), behind :meth:`adaug.sim.Simulator.run`;
* CasADi's own batching of the same step: compiled ``mapaccum`` chunks (the whole horizon);
* the same loop written as a python-control user would: a discrete ``NonlinearIOSystem`` for
  the plant (one RK4 sample per update) and one for the controller, joined by
  ``interconnect`` and run by ``input_output_response``;
* a plain NumPy loop (the NumPy reference controller and an RK4 plant step);
* FMPy stepping the exported co-simulation FMU.

The peers are slow, so they run ``--peer-seconds`` of the same trajectory; every peer's output
is compared with adaug's over that span (max |dy|), and times are compared per step, all
measured in the same run. The floor of one step is a lower bound from its CasADi
instructions: the larger of its arithmetic at a stated rate (2 scalar operations per cycle of
the reported clock) and its C library calls (exp, tanh) at their best throughput, measured in
the same run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time

import numpy as np

from adaug.paper import case_substeps, design_for_case, get_case
from adaug.sim.augmented import controller_step_numpy
from adaug.sim.design_loop import design_simulator

CASE = "torsional-bottom"
SUBSTEPS = case_substeps(CASE)  # RK4 steps per sample, as adaug run simulates the case


def flop_rate() -> float:
    """Stated peak for the floor: 2 scalar floating-point operations per cycle at the clock
    this machine reports (two FP ports, no SIMD: CasADi's generated code is scalar)."""
    try:
        with open("/proc/cpuinfo") as fh:
            mhz = max(float(line.split(":")[1]) for line in fh if line.startswith("cpu MHz"))
        return 2.0 * mhz * 1e6
    except (OSError, ValueError):
        return 5.0e9


FLOP_RATE = flop_rate()

#: CasADi operations that are C library calls (timed by :func:`libm_seconds`)
LIBRARY_CALLS = ("OP_EXP", "OP_TANH", "OP_SIN", "OP_COS")
#: CasADi operations that move data rather than compute (inputs, outputs, constants)
DATA_MOVES = ("OP_INPUT", "OP_OUTPUT", "OP_CONST")


def op_counts(f) -> dict[str, int]:
    """CasADi instruction counts of an SX function by operation name."""
    import casadi

    names = {getattr(casadi, k): k for k in dir(casadi) if k.startswith("OP_")}
    out: dict[str, int] = {}
    for k in range(f.n_instructions()):
        nm = names.get(f.instruction_id(k), "?")
        out[nm] = out.get(nm, 0) + 1
    return out


_LIBM_BENCH = r"""
#include <math.h>
#include <time.h>
static double now(void) {
  struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec;
}
/* Best time per call (s) of exp, tanh, sin, cos (which = 0..3) over n independent arguments
   spread over [-lim, lim] (throughput: the calls overlap in the pipeline), best of reps. */
double adaug_libm_seconds(int which, int n, int reps, double lim) {
  static double a[4096], b[4096];
  double best = 1e9, sink = 0;
  if (n > 4096) n = 4096;
  for (int i = 0; i < n; ++i) a[i] = -lim + 2 * lim * i / n;
  for (int r = 0; r < reps; ++r) {
    double t0 = now();
    if (which == 0) for (int i = 0; i < n; ++i) b[i] = exp(a[i]);
    else if (which == 1) for (int i = 0; i < n; ++i) b[i] = tanh(a[i]);
    else if (which == 2) for (int i = 0; i < n; ++i) b[i] = sin(a[i]);
    else for (int i = 0; i < n; ++i) b[i] = cos(a[i]);
    double t = (now() - t0) / n;
    if (t < best) best = t;
    sink += b[n / 3];
  }
  return sink == 12345.678 ? 0 : best;
}
"""


def libm_seconds(reps: int = 300) -> dict[str, float]:
    """Measured time of one ``exp``, ``tanh``, ``sin``, ``cos`` call of the C library, s, by
    CasADi operation name (throughput of independent calls in a compiled loop over arguments
    in [-3, 3]: a lower bound for the calls inside a step)."""
    import ctypes

    from adaug.sim.compile import compile_source

    with tempfile.TemporaryDirectory() as tmp:
        lib = ctypes.CDLL(str(compile_source("libm_bench", _LIBM_BENCH, cache=tmp,
                                             flags=("-O2", "-fno-builtin"))))
    fn = lib.adaug_libm_seconds
    fn.restype = ctypes.c_double
    fn.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_double]
    # best of three passes: a pass that a noisy neighbour slowed down must not raise the floor
    return {op: min(fn(i, 1024, reps, 3.0) for _ in range(3))
            for i, op in enumerate(("OP_EXP", "OP_TANH", "OP_SIN", "OP_COS"))}


_VECTOR_BENCH_HEAD = r"""
#include <math.h>
#include <time.h>
typedef double vd __attribute__((vector_size(W * 8)));
static double now(void) {
  struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec;
}
"""

_LIBMVEC_BENCH = r"""
extern vd PREFIX(exp)(vd);
extern vd PREFIX(tanh)(vd);
extern vd PREFIX(sin)(vd);
extern vd PREFIX(cos)(vd);
/* Best time per call (s) of libmvec's W-lane exp, tanh, sin, cos (which = 0..3) over n
   independent vectors spread over [-lim, lim], best of reps (as adaug_libm_seconds). */
double adaug_libmvec_seconds(int which, int n, int reps, double lim) {
  static vd a[512], b[512];
  double best = 1e9, sink = 0;
  if (n > 512) n = 512;
  for (int i = 0; i < n; ++i)
    for (int l = 0; l < W; ++l) a[i][l] = -lim + 2 * lim * (i * W + l) / (n * W);
  for (int r = 0; r < reps; ++r) {
    double t0 = now();
    if (which == 0) for (int i = 0; i < n; ++i) b[i] = PREFIX(exp)(a[i]);
    else if (which == 1) for (int i = 0; i < n; ++i) b[i] = PREFIX(tanh)(a[i]);
    else if (which == 2) for (int i = 0; i < n; ++i) b[i] = PREFIX(sin)(a[i]);
    else for (int i = 0; i < n; ++i) b[i] = PREFIX(cos)(a[i]);
    double t = (now() - t0) / n;
    if (t < best) best = t;
    sink += b[n / 3][0];
  }
  return sink == 12345.678 ? 0 : best;
}
"""

_DIV_BENCH = r"""
/* Best time per division (s) of independent W-lane divisions (W = 1: scalar). */
double adaug_div_seconds(int n, int reps) {
  static vd a[512], b[512];
  double best = 1e9, sink = 0;
  if (n > 512) n = 512;
  for (int i = 0; i < n; ++i)
    for (int l = 0; l < W; ++l) { a[i][l] = 1.0 + i + l; b[i][l] = 3.0 + l; }
  for (int r = 0; r < reps; ++r) {
    double t0 = now();
    for (int i = 0; i < n; ++i) a[i] = b[i] / a[i];
    double t = (now() - t0) / n;
    if (t < best) best = t;
    sink += a[n / 2][0];
  }
  return sink == 12345.678 ? 0 : best;
}
"""


def libmvec_seconds(width: int, reps: int = 300) -> dict[str, float]:
    """Measured time of one ``width``-lane libmvec call (exp, tanh, sin, cos) and of one
    ``width``-lane division, s, by CasADi operation name (``OP_DIV``): throughput of
    independent calls, best of three passes; ``width`` 1 measures the scalar division."""
    import ctypes

    from adaug.sim.compile import compile_source
    from adaug.sim.lanes import WIDTHS

    flags, prefix = WIDTHS.get(width, ((), ""))
    src = (f"#define W {width}\n#define PREFIX(f) {prefix}v_##f\n" + _VECTOR_BENCH_HEAD
           + (_LIBMVEC_BENCH if width > 1 else "") + _DIV_BENCH)
    with tempfile.TemporaryDirectory() as tmp:
        lib = ctypes.CDLL(str(compile_source(
            f"libmvec_bench{width}", src, cache=tmp,
            flags=("-O2", "-fno-builtin", "-ffp-contract=off", *flags),
            libraries=("-lmvec",) if width > 1 else ())))
    div = lib.adaug_div_seconds
    div.restype, div.argtypes = ctypes.c_double, [ctypes.c_int, ctypes.c_int]
    out = {"OP_DIV": min(div(512, reps) for _ in range(3))}
    if width > 1:
        fn = lib.adaug_libmvec_seconds
        fn.restype = ctypes.c_double
        fn.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_double]
        out |= {op: min(fn(i, 256, reps, 3.0) for _ in range(3))
                for i, op in enumerate(("OP_EXP", "OP_TANH", "OP_SIN", "OP_COS"))}
    return out


def lane_run(ctx, seconds: float, repeat: int):
    """Seconds per run and sample of the design loop in SIMD lanes (one group of W copies of
    the benchmark's run through the lane library, every record written), and W."""
    sim = ctx["sim"]
    lanes = sim.lanes
    if lanes is None:
        return float("nan"), 1
    W, T = lanes.width, ctx["design"].T
    n = int(round(seconds / T)) + 1
    YC, D = command(np.arange(n) * T), np.zeros((n, 1))
    x0, c0 = np.zeros((W, ctx["plant"].n)), np.tile(ctx["sc"].initial_state(), (W, 1))
    recs = [np.empty((lanes.n_r, n)) for _ in range(W)]
    wall = median_time(lambda: lanes.run(x0, c0, [YC] * W, [D] * W, records=recs), repeat)
    return wall / (W * n), W


def lane_run_without_calls(ctx, seconds: float, repeat: int) -> float:
    """Seconds per run and sample of the same lane loop with every libmvec call replaced by
    ``x / (1 + x x)`` (bounded, so the run stays finite; its values are not the loop's): what
    the step costs apart from its library calls. With the calls' measured throughput it
    tells whether the calls cost in place what they cost alone."""
    import re

    from adaug.sim.compile import DEFAULT_FLAGS, compile_source
    from adaug.sim.lanes import LANE_FLAGS, WIDTHS, LaneLoop, lane_source

    lanes = ctx["sim"].lanes
    if lanes is None:
        return float("nan")
    W, T, step = lanes.width, ctx["design"].T, ctx["step"]
    prefix = WIDTHS[W][1]
    src = re.sub(rf"{prefix}v_\w+\((w\d+)\)", r"(\1 / (ONE + \1 * \1))",
                 lane_source(step, W))
    if re.search(rf"= {prefix}v+_", src):
        return float("nan")  # a call of two arguments: not replaced
    src = re.sub(rf"extern vd {prefix}v+_\w+\([^)]*\);\n", "", src)
    n = int(round(seconds / T)) + 1
    YC, D = command(np.arange(n) * T), np.zeros((n, 1))
    x0, c0 = np.zeros((W, ctx["plant"].n)), np.tile(ctx["sc"].initial_state(), (W, 1))
    with tempfile.TemporaryDirectory() as cache:
        lib = compile_source(f"{step.name()}_nocalls{W}", src, cache=cache,
                             flags=(*DEFAULT_FLAGS, *LANE_FLAGS, *WIDTHS[W][0]))
        bare = LaneLoop(step, lib, W)
        recs = [np.empty((bare.n_r, n)) for _ in range(W)]
        runs = bare.run(x0, c0, [YC] * W, [D] * W, records=recs)
        if any(r.violation is not None for r in runs):
            return float("nan")  # stopped early: the time would not be that of n samples
        wall = median_time(lambda: bare.run(x0, c0, [YC] * W, [D] * W, records=recs), repeat)
    return wall / (W * n)


def command(t):
    A = np.deg2rad(20.0)
    return np.stack([A * ((np.asarray(t) % 20.0) < 10.0), np.ones_like(np.asarray(t))], axis=1)


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def adaug_run(seconds: float, repeat: int):
    design, plant = design_for_case(CASE), get_case(CASE).truth
    with tempfile.TemporaryDirectory() as cache:
        t0 = time.perf_counter()
        sc, sim = design_simulator(design, plant, "adaptive", cache=cache, substeps=SUBSTEPS)
        compile_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        design_simulator(design, plant, "adaptive", cache=cache, substeps=SUBSTEPS)
        cached_s = time.perf_counter() - t0
    c0 = sc.initial_state()

    def run():
        return sim.run(np.zeros(plant.n), c0=c0, t_final=seconds, y_c=command, d=0.0)

    res = run()
    wall = median_time(run, repeat)
    t = np.arange(len(res.t)) * design.T
    YC, D = command(t), np.zeros((len(t), 1))
    native_s = (median_time(lambda: sim.native.run(np.zeros(plant.n), c0, YC, D), repeat)
                if sim.native is not None else float("nan"))
    step = sim.loop.step
    n_instr = step.n_instructions() if hasattr(step, "n_instructions") else float("nan")
    return {"result": res, "wall_s": wall, "native_s": native_s, "compile_s": compile_s,
            "sim": sim,
            "cached_compile_s": cached_s,
            "n_steps": len(res.t), "instructions_per_step": n_instr, "design": design,
            "plant": plant, "sc": sc, "step": step, "step_loop": sim.loop}


def mapaccum_run(ctx, seconds: float, repeat: int):
    """The same loop through CasADi's own batching: the compiled ``mapaccum`` chunks that
    :class:`adaug.sim.Simulator` runs without the native driver."""
    from adaug.sim.loop import Simulator

    with tempfile.TemporaryDirectory() as cache:
        sim = Simulator(ctx["step_loop"], native=False, cache=cache)
        sim.chunk_function  # compiled here, loaded before the cache folder goes
    c0 = ctx["sc"].initial_state()

    def run():
        return sim.run(np.zeros(ctx["plant"].n), c0=c0, t_final=seconds, y_c=command, d=0.0)

    res = run()
    return median_time(run, repeat) / len(res.t), np.asarray(res["y"]).reshape(-1)


def numpy_run(ctx, seconds: float):
    design, plant, sc = ctx["design"], ctx["plant"], ctx["sc"]
    f = plant.numeric_dynamics()
    h = plant.numeric_outputs()
    T, m = design.T, SUBSTEPS
    hs = T / m
    x, c = np.zeros(plant.n), sc.initial_state()
    n = int(round(seconds / T)) + 1
    ys = np.empty(n)
    t0 = time.perf_counter()
    for k in range(n):
        y = h(x)
        ys[k] = y[0]
        u, c, _ = controller_step_numpy(sc, c, y, command(np.array([k * T]))[0], "adaptive")
        for _ in range(m):
            k1 = f(x, u)
            k2 = f(x + hs / 2 * k1, u)
            k3 = f(x + hs / 2 * k2, u)
            k4 = f(x + hs * k3, u)
            x = x + hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return time.perf_counter() - t0, ys


def python_control_run(ctx, seconds: float):
    import control

    design, plant, sc = ctx["design"], ctx["plant"], ctx["sc"]
    f, h = plant.numeric_dynamics(), plant.numeric_outputs()
    T, m = design.T, SUBSTEPS
    hs = T / m

    def plant_update(t, x, u, params):
        for _ in range(m):
            k1 = f(x, u[0])
            k2 = f(x + hs / 2 * k1, u[0])
            k3 = f(x + hs / 2 * k2, u[0])
            k4 = f(x + hs * k3, u[0])
            x = x + hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return x

    P = control.nlsys(plant_update, lambda t, x, u, params: h(x), dt=T, inputs=["u"],
                      outputs=["y"], states=plant.n, name="plant")

    def ctrl_update(t, c, inp, params):
        return controller_step_numpy(sc, c, inp[:1], inp[1:], "adaptive")[1]

    def ctrl_output(t, c, inp, params):
        return [controller_step_numpy(sc, c, inp[:1], inp[1:], "adaptive")[0]]

    C = control.nlsys(ctrl_update, ctrl_output, dt=T, inputs=["y", "y_c", "g"],
                      outputs=["u"], states=sc.n_state, name="ctrl")
    loop = control.interconnect([P, C], inplist=["ctrl.y_c", "ctrl.g"], outlist=["plant.y"],
                                connections=[["plant.u", "ctrl.u"], ["ctrl.y", "plant.y"]])
    n = int(round(seconds / T)) + 1
    t = np.arange(n) * T
    U = command(t).T
    X0 = np.concatenate([np.zeros(plant.n), sc.initial_state()])
    t0 = time.perf_counter()
    resp = control.input_output_response(loop, t, U, X0)
    return time.perf_counter() - t0, np.asarray(resp.outputs).ravel()


def fmpy_run(ctx, seconds: float):
    """The exported closed-loop co-simulation FMU (FMI 2.0) stepped by ``fmpy.simulate_fmu``,
    its encoder quanta set to 0 (exact outputs, the loop :func:`adaug_run` times)."""
    from fmpy import read_model_description, simulate_fmu

    from adaug.paper.exports import export_case_fmu

    T = ctx["design"].T
    n = int(round(seconds / T)) + 1
    t = np.arange(n) * T
    sig = np.zeros(n, dtype=[("time", float), ("y_c", float), ("d", float)])
    sig["time"], sig["y_c"] = t, command(t)[:, 0]
    with tempfile.TemporaryDirectory() as tmp:
        path = export_case_fmu(CASE, f"{tmp}/loop.fmu", what="closed-loop", fmi=2).path
        # the case's FMU reads encoders like adaug run; the loop timed here reads exact outputs
        exact = {v.name: 0.0 for v in read_model_description(str(path)).modelVariables
                 if v.name.startswith("quantum")}
        t0 = time.perf_counter()
        res = simulate_fmu(str(path), stop_time=(n - 1) * T, output_interval=T, input=sig,
                           output=["y"], start_values=exact)
        wall = time.perf_counter() - t0
    return wall / n, res["y"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.closed_loop", description=__doc__)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--peer-seconds", type=float, default=5.0)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    libm_before = libm_seconds()
    ctx = adaug_run(a.seconds, a.repeat)
    y_ref = ctx["result"]["y"].reshape(-1)
    per_step = ctx["wall_s"] / ctx["n_steps"]
    peers, dy = {}, {}
    peers["casadi-mapaccum"], y_ma = mapaccum_run(ctx, a.seconds, a.repeat)
    dy["casadi-mapaccum"] = float(np.max(np.abs(y_ma - y_ref)))
    t_np, y_np = numpy_run(ctx, a.peer_seconds)
    peers["numpy"] = t_np / len(y_np)  # seconds per step
    dy["numpy"] = float(np.max(np.abs(y_np - y_ref[:len(y_np)])))
    t_pc, y_pc = python_control_run(ctx, a.peer_seconds)
    peers["python-control"] = t_pc / len(y_pc)
    dy["python-control"] = float(np.max(np.abs(y_pc - y_ref[:len(y_pc)])))
    fm = fmpy_run(ctx, a.peer_seconds)
    peers["fmpy"] = fm[0]
    # simulate_fmu reads an output before it sets the next input: where y depends directly
    # on y_c (not so for y here), the samples at command jumps would differ by design
    dy["fmpy"] = float(np.max(np.abs(fm[1] - y_ref[:len(fm[1])])))
    counts = op_counts(ctx["step"])
    # the best of a measurement before and one after the runs: a slow spell of a shared
    # machine must not raise the floor
    libm = {k: min(v, libm_before[k]) for k, v in libm_seconds().items()}
    n_calls = {k: counts.get(k, 0) for k in LIBRARY_CALLS if counts.get(k, 0)}
    t_calls = sum(n * libm[k] for k, n in n_calls.items())
    n_moves = sum(counts.get(k, 0) for k in DATA_MOVES)
    n_basic = ctx["instructions_per_step"] - sum(n_calls.values()) - n_moves
    t_basic = n_basic / FLOP_RATE
    # a lower bound: the step can be no faster than its arithmetic at peak rate, nor than its
    # library calls at their best throughput (the two overlap in an out-of-order core, so
    # their sum is not a bound)
    div = libmvec_seconds(1)["OP_DIV"]
    t_div = counts.get("OP_DIV", 0) * div
    floor = max(t_basic, t_calls, t_div)
    # the same bound per run for a W-lane step: W runs per vector instruction at the same
    # instruction rate, libmvec's W-lane calls and divisions at their measured throughput
    lane_s, W = lane_run(ctx, a.seconds, a.repeat)
    lane = {}
    if W > 1:
        vec = libmvec_seconds(W)
        lane_calls = sum(n * vec[k] for k, n in n_calls.items()) / W
        lane_basic = t_basic / W
        lane_div = counts.get("OP_DIV", 0) * vec["OP_DIV"] / W
        lane_floor = max(lane_basic, lane_calls, lane_div)
        bare = lane_run_without_calls(ctx, a.seconds, a.repeat)
        lane = {"lanes": W, "lane_s_per_run_step": lane_s,
                "lane_s_per_run_step_without_calls": bare,
                "lane_calls_in_place_s": lane_s - bare,
                "lane_call_s_measured": vec, "lane_floor_arithmetic_s": lane_basic,
                "lane_floor_library_calls_s": lane_calls, "lane_floor_divisions_s": lane_div,
                "lane_floor_s_per_run_step": lane_floor, "lane_floor_ratio": lane_s / lane_floor,
                "lane_speedup_over_one_run": per_step / lane_s}
    out = {
        "case": CASE, "scenario": "tracking", "mode": "adaptive", "seconds": a.seconds,
        "substeps": SUBSTEPS, "steps": ctx["n_steps"], "wall_s": ctx["wall_s"],
        "steps_per_s": 1.0 / per_step, "native_loop_s_per_step": ctx["native_s"] / ctx["n_steps"],
        "ratios": {k: v / per_step for k, v in peers.items()},
        "max_abs_dy": max(dy.values()), "max_abs_dy_by_peer": dy,
        "instructions_per_step": ctx["instructions_per_step"], "flop_rate_assumed": FLOP_RATE,
        "arithmetic_ops_per_step": n_basic, "data_moves_per_step": n_moves,
        "library_calls_per_step": n_calls, "library_call_s_measured": libm,
        "floor_arithmetic_s": t_basic, "floor_library_calls_s": t_calls,
        "division_s_measured": div, "floor_divisions_s": t_div,
        "floor_s_per_step": floor, "floor_ratio": per_step / floor, **lane,
        "compile_s": ctx["compile_s"], "cached_compile_s": ctx["cached_compile_s"],
        "peer_seconds": a.peer_seconds,
    }
    if a.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{CASE} tracking, adaptive, {a.seconds:g} s at 1 kHz: {ctx['n_steps']} steps")
        print(f"  adaug compiled: {ctx['wall_s']:.4f} s (median of {a.repeat}), "
              f"{out['steps_per_s']:.3g} steps/s; compile {ctx['compile_s']:.2f} s, "
              f"cache hit {ctx['cached_compile_s']:.3f} s")
        for k, r in out["ratios"].items():
            print(f"  {k:15s} {peers[k] * 1e6:9.2f} us/step  {r:9.1f}x adaug's time   "
                  f"max|dy| {dy[k]:.2e}")
        calls = ", ".join(f"{n} {k[3:].lower()} at {libm[k] * 1e9:.1f} ns"
                          for k, n in n_calls.items())
        print(f"  of which the compiled loop itself: {out['native_loop_s_per_step'] * 1e9:.0f} "
              "ns/step (the rest: inputs, result arrays)")
        print(f"  one step: {ctx['instructions_per_step']} CasADi instructions = {n_basic} "
              f"arithmetic + {n_moves} data moves + {calls} (measured throughput)")
        print(f"  floor = max(arithmetic at {FLOP_RATE:.3g} flop/s (2 per cycle) = "
              f"{t_basic * 1e9:.0f} ns, library calls = {t_calls * 1e9:.0f} ns, "
              f"{counts.get('OP_DIV', 0)} divisions at {div * 1e9:.2f} ns = "
              f"{t_div * 1e9:.0f} ns) = {floor * 1e9:.0f} ns; adaug is "
              f"{out['floor_ratio']:.2f}x the floor")
        if lane:
            vec = lane["lane_call_s_measured"]
            calls = ", ".join(f"{k[3:].lower()} {vec[k] * 1e9:.1f} ns" for k in n_calls)
            print(f"  in {W} SIMD lanes: {lane_s * 1e9:.0f} ns per run and step "
                  f"({lane['lane_speedup_over_one_run']:.2f}x one run); floor per run = "
                  f"max(arithmetic {lane['lane_floor_arithmetic_s'] * 1e9:.0f} ns, libmvec "
                  f"calls {lane['lane_floor_library_calls_s'] * 1e9:.0f} ns ({W}-lane "
                  f"{calls}), divisions {lane['lane_floor_divisions_s'] * 1e9:.0f} ns "
                  f"({vec['OP_DIV'] * 1e9:.2f} ns each)) = "
                  f"{lane['lane_floor_s_per_run_step'] * 1e9:.0f} ns; "
                  f"{lane['lane_floor_ratio']:.2f}x the floor")
            print(f"  the same lanes with each libmvec call replaced by x/(1+x^2): "
                  f"{bare * 1e9:.0f} ns per run and step, so the calls cost "
                  f"{(lane_s - bare) * 1e9:.0f} ns in place (alone, at their throughput: "
                  f"{lane['lane_floor_library_calls_s'] * 1e9:.0f} ns)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
