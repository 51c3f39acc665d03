"""The FMUs' time, calling sequence, state and parameters as the FMI standards say (issue 27,
F1-F6).

Each test steps the cart-pendulum FMUs (the smallest controller) through FMPy, or through a
small C master compiled here (:data:`MASTER_C`, after the Reference-FMUs importer's calling
sequence) where FMPy's own bookkeeping would hide the behaviour: a master that keeps its time
as ``tc += h``. The reference of every run is the loop ``adaug run`` simulates
(:func:`adaug.sim.sensors.fault_loop` of the case, its FMU's defaults as the run's inputs),
compared bit for bit.
"""

import os
import shutil
import struct
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from adaug.paper import get_case
from adaug.paper.cases import case_substeps
from adaug.paper.designs import design_for_case
from adaug.paper.exports import case_fmu_model, export_case_fmu
from adaug.sim import Simulator, find_compiler
from adaug.sim.sensors import (
    design_gains,
    fault_closed_loop,
    fault_controller,
    fault_inputs,
    fault_state,
    parameter_vector,
)

CASE = "cart-pendulum"
EPOCH = 1.7e9  # an epoch start time: one unit in the last place is 2.4e-7 s there

#: every test exports and compiles FMUs (module fixtures of 10-20 s on a loaded 2-core machine)
pytestmark = [pytest.mark.skipif(find_compiler() is None, reason="needs a C compiler"),
              pytest.mark.slow]

MASTER_C = r"""
/* A minimal FMI co-simulation master for adaug's FMU tests, after the calling sequence of
 * the Reference-FMUs importer: instantiate, set up the experiment at t0, set the start
 * values in initialization mode, then N * m steps of h = T / m with the master's time
 * accumulated as tc += h (as most masters keep it). At every m-th step, the sample instant
 * k = j / m, it sets y_c = amp * ((k / period) % 2), reads the outputs and writes them
 * (doubles, native order) to the output file. Exit status 0, or 1 and a line on stderr.
 *
 * usage: fmi_master FMI SO TOKEN T0 T M N OUT NSET [VR VALUE]... VR_YC AMP PERIOD NOUT VR...
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                    fmi2String category, fmi2String message, ...) {
    (void)env;
    (void)name;
    (void)category;
    if (status != fmi2OK) fprintf(stderr, "FMU: %s\n", message);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                    fmi3String message) {
    (void)env;
    (void)category;
    if (status != fmi3OK) fprintf(stderr, "FMU: %s\n", message);
}

static void *sym(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "missing %s\n", name);
        exit(1);
    }
    return f;
}

#define CHECK(call)                                              \
    do {                                                         \
        if ((call) != 0) {                                       \
            fprintf(stderr, "%s failed at step %lld\n", #call, j); \
            return 1;                                            \
        }                                                        \
    } while (0)

int main(int argc, char **argv) {
    int fmi, a = 1, nset, nout, i;
    const char *so, *token, *outpath;
    double t0, T, h, tc, amp, yc;
    long long m, N, j, k, period;
    unsigned vr_set[64], vr_yc, vr_out[64];
    double val_set[64], out[64];
    void *lib;
    FILE *fo;
    if (argc < 13) {
        fprintf(stderr, "usage: see the file's comment\n");
        return 1;
    }
    fmi = atoi(argv[a++]);
    so = argv[a++];
    token = argv[a++];
    t0 = strtod(argv[a++], NULL);
    T = strtod(argv[a++], NULL);
    m = atoll(argv[a++]);
    N = atoll(argv[a++]);
    outpath = argv[a++];
    nset = atoi(argv[a++]);
    for (i = 0; i < nset; i++) {
        vr_set[i] = (unsigned)atoi(argv[a++]);
        val_set[i] = strtod(argv[a++], NULL);
    }
    vr_yc = (unsigned)atoi(argv[a++]);
    amp = strtod(argv[a++], NULL);
    period = atoll(argv[a++]);
    nout = atoi(argv[a++]);
    for (i = 0; i < nout; i++) vr_out[i] = (unsigned)atoi(argv[a++]);
    h = T / (double)m;
    lib = dlopen(so, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 1;
    }
    fo = fopen(outpath, "wb");
    if (!fo) return 1;
    j = -1;
    if (fmi == 2) {
        fmi2CallbackFunctions cb = {logger2, calloc, free, NULL, NULL};
        fmi2InstantiateTYPE *inst = (fmi2InstantiateTYPE *)sym(lib, "fmi2Instantiate");
        fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)sym(lib, "fmi2SetupExperiment");
        fmi2EnterInitializationModeTYPE *enter =
            (fmi2EnterInitializationModeTYPE *)sym(lib, "fmi2EnterInitializationMode");
        fmi2ExitInitializationModeTYPE *exit_ =
            (fmi2ExitInitializationModeTYPE *)sym(lib, "fmi2ExitInitializationMode");
        fmi2SetRealTYPE *setr = (fmi2SetRealTYPE *)sym(lib, "fmi2SetReal");
        fmi2GetRealTYPE *getr = (fmi2GetRealTYPE *)sym(lib, "fmi2GetReal");
        fmi2DoStepTYPE *step = (fmi2DoStepTYPE *)sym(lib, "fmi2DoStep");
        fmi2TerminateTYPE *term = (fmi2TerminateTYPE *)sym(lib, "fmi2Terminate");
        fmi2FreeInstanceTYPE *freei = (fmi2FreeInstanceTYPE *)sym(lib, "fmi2FreeInstance");
        fmi2Component c = inst("master", fmi2CoSimulation, token, "", &cb, fmi2False, fmi2False);
        if (!c) return 1;
        CHECK(setup(c, fmi2False, 0.0, t0, fmi2False, 0.0));
        CHECK(enter(c));
        if (nset) CHECK(setr(c, vr_set, (size_t)nset, val_set));
        CHECK(exit_(c));
        tc = t0;
        for (j = 0; j < N * m; j++) {
            if (j % m == 0) {
                k = j / m;
                yc = amp * (double)((k / period) % 2);
                CHECK(setr(c, &vr_yc, 1, &yc));
                CHECK(getr(c, vr_out, (size_t)nout, out));
                fwrite(out, sizeof(double), (size_t)nout, fo);
            }
            CHECK(step(c, tc, h, fmi2True));
            tc += h;
        }
        CHECK(term(c));
        freei(c);
    } else {
        fmi3InstantiateCoSimulationTYPE *inst =
            (fmi3InstantiateCoSimulationTYPE *)sym(lib, "fmi3InstantiateCoSimulation");
        fmi3EnterInitializationModeTYPE *enter =
            (fmi3EnterInitializationModeTYPE *)sym(lib, "fmi3EnterInitializationMode");
        fmi3ExitInitializationModeTYPE *exit_ =
            (fmi3ExitInitializationModeTYPE *)sym(lib, "fmi3ExitInitializationMode");
        fmi3SetFloat64TYPE *setr = (fmi3SetFloat64TYPE *)sym(lib, "fmi3SetFloat64");
        fmi3GetFloat64TYPE *getr = (fmi3GetFloat64TYPE *)sym(lib, "fmi3GetFloat64");
        fmi3DoStepTYPE *step = (fmi3DoStepTYPE *)sym(lib, "fmi3DoStep");
        fmi3TerminateTYPE *term = (fmi3TerminateTYPE *)sym(lib, "fmi3Terminate");
        fmi3FreeInstanceTYPE *freei = (fmi3FreeInstanceTYPE *)sym(lib, "fmi3FreeInstance");
        fmi3Boolean ev, ts, er;
        fmi3Float64 last;
        fmi3Instance c = inst("master", token, "", fmi3False, fmi3False, fmi3False, fmi3False,
                              NULL, 0, NULL, logger3, NULL);
        if (!c) return 1;
        CHECK(enter(c, fmi3False, 0.0, t0, fmi3False, 0.0));
        if (nset) CHECK(setr(c, vr_set, (size_t)nset, val_set, (size_t)nset));
        CHECK(exit_(c));
        tc = t0;
        for (j = 0; j < N * m; j++) {
            if (j % m == 0) {
                k = j / m;
                yc = amp * (double)((k / period) % 2);
                CHECK(setr(c, &vr_yc, 1, &yc, 1));
                CHECK(getr(c, vr_out, (size_t)nout, out, (size_t)nout));
                fwrite(out, sizeof(double), (size_t)nout, fo);
            }
            CHECK(step(c, tc, h, fmi3True, &ev, &ts, &er, &last));
            tc += h;
        }
        CHECK(term(c));
        freei(c);
    }
    fclose(fo);
    return 0;
}
"""


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fmus")
    return {(w, f): export_case_fmu(CASE, folder / f"{w}_{f}.fmu", what=w, fmi=f)
            for w in ("closed-loop", "controller") for f in (2, 3)}


@pytest.fixture(scope="module")
def master(tmp_path_factory):
    """The C master, compiled against the FMI headers FMPy ships."""
    import fmpy

    folder = tmp_path_factory.mktemp("master")
    (folder / "fmi_master.c").write_text(MASTER_C)
    exe = folder / "fmi_master"
    headers = os.path.join(os.path.dirname(fmpy.__file__), "c-code")
    subprocess.run([find_compiler(), "-O1", "-std=c99", f"-I{headers}", "-o", str(exe),
                    str(folder / "fmi_master.c"), "-ldl"], check=True, capture_output=True)
    return exe


@pytest.fixture(scope="module")
def reference():
    """``run(n, amp, period, starts)``: ``adaug run``'s loop of the case (the fault wrapper of
    :func:`fault_closed_loop`, parameters as inputs) with the command of the C master (period
    None: a constant ``amp``), from the FMU's start values; ``y`` and ``u`` per sample."""
    truth = get_case(CASE).truth
    sc, loop = fault_closed_loop(design_for_case(CASE), truth, "adaptive",
                                 substeps=case_substeps(CASE))
    sim = Simulator(loop)

    def run(n, amp, period, starts):
        k = np.arange(n)
        yc = np.full(n, amp) if period is None else amp * ((k // period) % 2)
        p = sc.design.reference.p
        quanta = [starts[f"quantum[{i + 1}]"] for i in range(p)]
        W = fault_inputs(yc, np.ones(n), p, gains=design_gains(sc), quanta=quanta)
        x0 = np.array([starts[f"{s}_0"] for s in map(str, truth.states)])
        _, s = sim.run(x0, c0=fault_state(sc, truth, x0), n_samples=n, y_c=W,
                       d=np.zeros((n, len(truth.disturbances))), p=parameter_vector(truth))
        return np.column_stack([s["y"], s["u"]])

    return run


def _starts(md) -> dict:
    return {v.name: float(v.start) for v in md.modelVariables
            if v.causality == "parameter" and v.type != "Boolean"}


def _run_master(master, export, tmp_path, *, t0, m, n, amp=0.05, period=700):
    """The C master's outputs y[1], y[2], u at the n sample instants (n, 3)."""
    md = read_model_description(str(export.path))
    d = extract(str(export.path))
    platform = "linux64" if export.fmi == 2 else "x86_64-linux"
    so = os.path.join(d, "binaries", platform, f"{export.identifier}.so")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    out = tmp_path / f"out_{export.fmi}_{m}_{n}.bin"
    token = md.guid if export.fmi == 2 else md.instantiationToken
    T = float(md.defaultExperiment.stepSize)
    args = [str(master), str(export.fmi), so, token, repr(t0), repr(T), str(m), str(n), str(out),
            "0", str(vr["y_c"]), repr(amp), str(period), "3", str(vr["y[1]"]),
            str(vr["y[2]"]), str(vr["u"])]
    res = subprocess.run(args, capture_output=True, text=True, timeout=600)
    shutil.rmtree(d, ignore_errors=True)
    assert res.returncode == 0, res.stderr[-2000:]
    return np.fromfile(out, dtype=np.float64).reshape(n, 3), md


def _open(export, *, log=None, start_time=0.0, starts=None, init=True):
    """An FMPy slave of the export, initialised with ``starts`` (names -> values)."""
    md = read_model_description(str(export.path))
    d = extract(str(export.path))
    kw = dict(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
              instanceName="t")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    if export.fmi == 3:
        fmu = FMU3Slave(**kw)
        fmu.instantiate(logMessage=log)
    else:
        fmu = FMU2Slave(**kw)
        fmu.instantiate()
    fmu.vr, fmu.v3, fmu.dir = vr, export.fmi == 3, d
    if init:
        _initialise(fmu, start_time, starts)
    return fmu


def _initialise(fmu, start_time=0.0, starts=None):
    if fmu.v3:
        fmu.enterInitializationMode(startTime=start_time)
    else:
        fmu.setupExperiment(startTime=start_time)
        fmu.enterInitializationMode()
    for name, v in (starts or {}).items():
        _set(fmu, name, v)
    fmu.exitInitializationMode()


def _set(fmu, name, v):
    return (fmu.setFloat64 if fmu.v3 else fmu.setReal)([fmu.vr[name]], [float(v)])


def _get(fmu, *names):
    return np.array((fmu.getFloat64 if fmu.v3 else fmu.getReal)([fmu.vr[n] for n in names]))


def _step(fmu, t, h):
    return fmu.doStep(t, h)


def _close(fmu):
    fmu.freeInstance()
    shutil.rmtree(fmu.dir, ignore_errors=True)


def _fails(call, *args, **kw):
    """``call`` returns fmiError (status 3), which FMPy raises."""
    with pytest.raises(FMICallException) as exc:
        call(*args, **kw)
    assert exc.value.status == 3


def _messages():
    messages = []

    def log(env, status, category, message):
        messages.append(message.decode())

    return messages, log


def _text(messages, capsys) -> str:
    """What the FMU logged: FMI 3 through the callback, FMI 2 through FMPy's printer."""
    return " ".join(messages) + capsys.readouterr().out


# --------------------------------------------------------------------------- F1: time
@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("m", [1, 3])
def test_a_tc_plus_h_master_at_an_epoch_start_time_equals_adaug_run(fmus, master, reference,
                                                                    tmp_path, fmi, m):
    """startTime 1.7e9 s, the master's time ``tc += h`` (h = T, T/3): the FMU counts its
    samples, so the outputs at the 5001 instants are ``adaug run``'s bit for bit (before: the
    1e-6 T tolerance is 0.004 units in the last place of 1.7e9, and 1,520 samples differed)."""
    n = 5001
    got, md = _run_master(master, fmus["closed-loop", fmi], tmp_path, t0=EPOCH, m=m, n=n)
    ref = reference(n, 0.05, 700, _starts(md))
    assert np.ptp(ref[:, 2]) > 0.1  # the loop moved
    assert np.array_equal(got, ref), f"{np.sum(np.any(got != ref, axis=1))} of {n} differ"


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmpy_at_an_epoch_start_time_equals_adaug_run(fmus, reference, fmi):
    """FMPy's own master from startTime 1.7e9 s: its points t0 + n T are rounded to the
    2.4e-7 s there, so its steps h = next - t are T +- 2.4e-7 s, each matched to one sample.
    (FMPy stops within its relative tolerance 1e-9 of the stop time, 1.7 s there: the stop
    time is 5 s after the start for the 2001 samples compared.)"""
    path = str(fmus["closed-loop", fmi].path)
    md = read_model_description(path)
    T, n = float(md.defaultExperiment.stepSize), 2001
    res = simulate_fmu(path, start_time=EPOCH, stop_time=EPOCH + 5.0, output_interval=T,
                       start_values={"y_c": 0.05}, output=["y[1]", "y[2]", "u"])
    assert res.size > n and np.ptp(np.diff(res["time"][:n])) > 1e-7  # uneven steps
    ref = reference(n, 0.05, None, _starts(md))
    got = np.column_stack([res["y[1]"], res["y[2]"], res["u"]])[:n]
    # FMPy reads u after each step, before it sets the next input: u has no direct
    # dependency on y_c in this case, so every column is the run's
    assert np.array_equal(got, ref), f"{np.sum(np.any(got != ref, axis=1))} of {n} differ"


@pytest.mark.slow  # a million samples per case
@pytest.mark.parametrize("t0, m", [(0.0, 1), (0.0, 3), (EPOCH, 1)])
def test_a_million_samples_with_tc_plus_h_equal_adaug_run(fmus, master, reference, tmp_path,
                                                          t0, m):
    """Issue 27's done-when: 1e6 samples with ``tc += h`` (before: from 334.6 s at h = T,
    184 s at h = T/3, the FMU returned the previous sample's outputs). About 6 s each: the C
    master runs the FMU at about 2 us per sample."""
    n = 1_000_000
    got, md = _run_master(master, fmus["closed-loop", 2], tmp_path, t0=t0, m=m, n=n,
                          period=20_000)
    ref = reference(n, 0.05, 20_000, _starts(md))
    assert np.array_equal(got, ref), f"{np.sum(np.any(got != ref, axis=1))} of {n} differ"


def test_a_tc_plus_h_master_drifts_past_the_old_tolerance(fmus):
    """Why the sample count: ``tc += h`` at h = 1 ms is off k T by more than 1e-6 T after
    about 3e5 steps (the old rule's tolerance), and at 1.7e9 s after the first."""
    T = float(read_model_description(str(fmus["closed-loop", 2].path)).defaultExperiment
              .stepSize)
    tc, worst = 0.0, 0.0
    for k in range(1, 400_001):
        tc += T
        worst = max(worst, abs(tc - k * T))
    assert worst > 1e-6 * T
    assert abs((EPOCH + T) - EPOCH - T) > 1e-6 * T


# --------------------------------------------------------------------------- F2: jumps
@pytest.mark.parametrize("fmi", [2, 3])
def test_a_jump_of_the_communication_point_is_an_error(fmus, capsys, fmi):
    messages, log = _messages()
    e = fmus["closed-loop", fmi]
    fmu = _open(e, log=log)
    T = 1e-3
    try:
        _set(fmu, "y_c", 0.05)
        t = 0.0
        for _ in range(100):
            _step(fmu, t, T)
            t += T
        state = fmu.getFMUState() if fmu.v3 else fmu.getFMUstate()
        before = _get(fmu, "y[1]", "u")
        for bad in (t + 5 * T, 0.0, t - T):  # ahead, a restart at 0, one sample back
            with pytest.raises(FMICallException) as exc:
                _step(fmu, bad, T)
            assert exc.value.status == 3  # Error
        _fails(_step, fmu, t, 1e7)  # 1e10 samples in one call: refused, not hung
        assert np.array_equal(_get(fmu, "y[1]", "u"), before)  # nothing ran
        assert _get(fmu, "time")[0] == t
        for _ in range(50):
            _step(fmu, t, T)
            t += T
        # going back is restoring a state saved there
        (fmu.setFMUState if fmu.v3 else fmu.setFMUstate)(state)
        _step(fmu, 100 * T, T)
        fmu.terminate()
    finally:
        _close(fmu)
    text = _text(messages, capsys)
    assert "currentCommunicationPoint = 0 s, but the FMU is at" in text
    assert "0.10000000000000007 s" in text  # the FMU's own time, named
    assert "restore an FMU state" in text
    assert "runs 10000000000 samples of 0.001 s, more than 1000000000 in one call" in text


# --------------------------------------------------------------------------- F3: modes
@pytest.mark.parametrize("fmi", [2, 3])
def test_the_state_machine_is_enforced_in_every_mode(fmus, capsys, fmi):
    messages, log = _messages()
    e = fmus["closed-loop", fmi]
    fmu = _open(e, log=log, init=False)
    try:
        # Instantiated: no step, no exit, no terminate; FMI 2 reads no values yet
        _fails(_step, fmu, 0.0, 1e-3)
        _fails(fmu.exitInitializationMode)
        _fails(fmu.terminate)
        if not fmu.v3:
            _fails(_get, fmu, "y[1]")
        # Initialization Mode: no step, no second entry, no setup (FMI 2)
        if fmu.v3:
            fmu.enterInitializationMode(startTime=0.0)
            _fails(fmu.enterInitializationMode, startTime=5.0)
        else:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            _fails(fmu.setupExperiment, startTime=5.0)
            _fails(fmu.enterInitializationMode)
        _fails(_step, fmu, 0.0, 1e-3)
        _fails(fmu.terminate)
        fmu.exitInitializationMode()
        # Step Mode: no initialization calls; setupExperiment(5.0) no longer resets the time
        _set(fmu, "y_c", 0.05)
        for j in range(20):
            _step(fmu, j * 1e-3, 1e-3)
        y = _get(fmu, "y[1]", "u")
        if fmu.v3:
            _fails(fmu.enterInitializationMode, startTime=5.0)
        else:
            _fails(fmu.setupExperiment, startTime=5.0)
            _fails(fmu.enterInitializationMode)
        _fails(fmu.exitInitializationMode)
        assert _get(fmu, "time")[0] == pytest.approx(0.02, abs=1e-15)
        assert np.array_equal(_get(fmu, "y[1]", "u"), y)
        _step(fmu, 0.02, 1e-3)  # and it steps on
        # Terminated: values may be read, not set; no step; reset goes back to Instantiated
        fmu.terminate()
        _get(fmu, "y[1]")
        _fails(_step, fmu, 0.021, 1e-3)
        _fails(_set, fmu, "y_c", 0.1)
        _fails(fmu.terminate)
        _fails(fmu.exitInitializationMode)
        fmu.reset()
        _fails(_step, fmu, 0.0, 1e-3)
        _initialise(fmu)
        _set(fmu, "y_c", 0.05)
        for j in range(20):
            _step(fmu, j * 1e-3, 1e-3)
        assert np.array_equal(_get(fmu, "y[1]", "u"), y)  # the same run again
    finally:
        _close(fmu)
    text = _text(messages, capsys)
    step = "Step Mode" if fmi == 3 else "Step Complete"
    assert f"EnterInitializationMode is not allowed in {step}" in text
    assert f"DoStep is not allowed in Initialization Mode (the standard's state machine " \
           f"allows it in: {step})" in text
    if fmi == 2:
        assert "fmi2SetupExperiment is not allowed in Step Complete" in text


# --------------------------------------------------------------------------- F4: init
@pytest.mark.parametrize("fmi", [2, 3])
def test_outputs_in_initialization_mode_follow_the_values_just_set(fmus, fmi):
    """theta_0 = 0.1 set in Initialization Mode: y and u read there are those of that state
    (before: y read 0.0 until the exit)."""
    fmu = _open(fmus["closed-loop", fmi], init=False)
    try:
        if fmu.v3:
            fmu.enterInitializationMode(startTime=0.0)
        else:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
        _set(fmu, "quantum[2]", 0.0)
        assert _get(fmu, "y[2]")[0] == _get(fmu, "theta_0")[0] != 0.1  # the default x0
        _set(fmu, "theta_0", 0.1)
        during = _get(fmu, "y[1]", "y[2]", "y_l[1]", "u")
        assert during[1] == 0.1
        _set(fmu, "theta_0", 0.05)
        assert _get(fmu, "y[2]")[0] == 0.05  # the latest value, not the first read
        _set(fmu, "theta_0", 0.1)
        fmu.exitInitializationMode()
        assert np.array_equal(_get(fmu, "y[1]", "y[2]", "y_l[1]", "u"), during)
    finally:
        _close(fmu)


# --------------------------------------------------------------------------- F5: states
def _fnv1a(data: bytes) -> int:
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def _layout(what="closed-loop"):
    """Byte offsets of the serialized state (adaug_fmu_core.h's adaug_data)."""
    model = case_fmu_model(CASE, what)
    ns, nr = model.eval.numel_in(0), len(model.reals)
    ni = len(model.inputs) + 1 + len(model.parameters)
    doubles = 40 + 8 * (ns + nr + ni + 3)
    return {"checksum": 32, "s": 40, "k": doubles, "tau": doubles - 8}


def _restamp(blob: bytes) -> bytes:
    return blob[:32] + struct.pack("<Q", _fnv1a(blob[40:])) + blob[40:]


@pytest.fixture(scope="module")
def other(tmp_path_factory):
    """FMUs of the same case under another name: the same state layout, another design."""
    from adaug.export import export_fmu

    folder = tmp_path_factory.mktemp("other")
    return {f: export_fmu(design_for_case(CASE), folder / f"other{f}.fmu",
                          plant=get_case(CASE).truth, name="other", fmi=f,
                          substeps=case_substeps(CASE)) for f in (2, 3)}


def _blob(export, steps=30):
    fmu = _open(export)
    try:
        _set(fmu, "y_c", 0.05)
        for j in range(steps):
            _step(fmu, j * 1e-3, 1e-3)
        st = fmu.getFMUState() if fmu.v3 else fmu.getFMUstate()
        return bytes(fmu.serializeFMUState(st) if fmu.v3 else fmu.serializeFMUstate(st))
    finally:
        _close(fmu)


@pytest.mark.slow  # exports two more FMUs
@pytest.mark.parametrize("fmi", [2, 3])
def test_a_foreign_malformed_or_out_of_range_state_is_refused(fmus, other, capsys, fmi):
    messages, log = _messages()
    e = fmus["closed-loop", fmi]
    good = _blob(e)
    lay = _layout()
    k_neg = bytearray(good)
    k_neg[lay["k"]:lay["k"] + 8] = struct.pack("<q", -2 ** 62)
    flipped = bytearray(good)
    flipped[lay["s"] + 3] ^= 0x10
    tau_bad = bytearray(good)
    tau_bad[lay["tau"]:lay["tau"] + 8] = struct.pack("<d", -1.0)
    cases = {"k < 0": _restamp(bytes(k_neg)), "corrupted": bytes(flipped),
             "tau < 0": _restamp(bytes(tau_bad)), "other design": _blob(other[fmi]),
             "other FMI version": _blob(fmus["closed-loop", 5 - fmi]),
             "truncated": good[:-8], "controller's": _blob(fmus["controller", fmi])}
    fmu = _open(e, log=log)
    try:
        deser = fmu.deserializeFMUState if fmu.v3 else fmu.deSerializeFMUstate
        for label, blob in cases.items():
            with pytest.raises(FMICallException):
                deser(blob)
        # the FMU still works, and a state it saved is accepted
        (fmu.setFMUState if fmu.v3 else fmu.setFMUstate)(deser(good))
        _step(fmu, 0.03, 1e-3)
    finally:
        _close(fmu)
    text = _text(messages, capsys)
    assert "out of range (the sample count k: k = -4611686018427387904" in text
    assert "out of range (the time since the last instant" in text
    assert "corrupted (checksum" in text
    assert "belongs to another design" in text
    assert f"saved by the FMI {5 - fmi} interface of an FMU; this is its FMI {fmi}" in text
    assert "bytes, expected" in text


# --------------------------------------------------------------------------- F6: ranges
@pytest.mark.parametrize("fmi", [2, 3])
def test_parameters_are_validated_when_set(fmus, capsys, fmi):
    messages, log = _messages()
    e = fmus["closed-loop", fmi]
    md = read_model_description(str(e.path))
    by = {v.name: v for v in md.modelVariables}
    for name in ("quantum[1]", "u_max", "rate_limit", "Gamma_M", "Gamma_N", "k_sigma", "M"):
        assert float(by[name].min) == 0.0, name  # declared, and enforced below
    bad = {"quantum[1]": -1e-3, "u_max": -1.0, "rate_limit": -2.0, "Gamma_M": -0.1,
           "k_sigma": -1.0, "M": 0.0, "theta_0": float("inf"), "y_c": float("nan")}
    for mode in ("instantiated", "step"):
        fmu = _open(e, log=log, init=mode == "step")
        try:
            for name, v in bad.items():
                if mode == "step" and name == "theta_0":
                    continue  # fixed after initialisation anyway
                before = (_get(fmu, name)[0] if fmu.v3 or mode == "step"
                          else float(by[name].start))
                _fails(_set, fmu, name, v)
                if fmu.v3 or mode == "step":
                    assert _get(fmu, name)[0] == before  # not stored
            _set(fmu, "u_max", 0.0)  # the edge of each range is accepted
            _set(fmu, "quantum[1]", 0.0)
        finally:
            _close(fmu)
    text = _text(messages, capsys)
    assert "quantum[1] = -0.001 rejected: it must be >= 0 (encoder quantum of x" in text
    assert "u_max = -1 rejected: it must be >= 0" in text
    assert "rate_limit = -2 rejected" in text and "Gamma_M = -0.10000000000000001 rejected" in text
    assert "M = 0 rejected: it must be > 0 (plant parameter M" in text
    assert "theta_0 = inf rejected: inputs and parameters must be finite" in text


def test_the_export_refuses_negative_start_quanta(tmp_path):
    from adaug.errors import ExportError
    from adaug.export import fmu_model

    with pytest.raises(ExportError, match=r"encoder quanta \[-0.001, 0.0\] refused: each "
                                          r"must be a finite number >= 0"):
        fmu_model(design_for_case(CASE), get_case(CASE).truth, quanta=[-1e-3, 0.0])


# --------------------------------------------------------------------------- layout
def test_one_layout_serves_the_wrapper_the_numeric_inputs_and_the_fmu():
    """:class:`FaultInputLayout` places every field: the rows :func:`fault_inputs` fills, the
    controller :func:`fault_controller` reads them with and the vector an FMU packs agree."""
    import casadi

    from adaug.sim import sampled_controller
    from adaug.sim.sensors import FaultInputLayout

    design = design_for_case(CASE)
    sc = sampled_controller(design)
    p = sc.design.reference.p
    lay = FaultInputLayout(p)
    W = fault_inputs(np.array([0.05]), np.array([1.0]), p, gains=design_gains(sc),
                     quanta=[1e-3, 2e-3], noise=np.array([[1e-4, -2e-4]]))
    assert W.shape == (1, lay.width) and lay.width == 9 + 2 * p
    f = lay.split(W[0])
    assert f["y_c"] == 0.05 and list(f["quantum"]) == [1e-3, 2e-3]
    assert list(f["noise"]) == [1e-4, -2e-4] and f["u_max"] == f["rate"] == 1e12
    packed = lay.pack(y_c=0.05, g=1.0, gains=casadi.SX(design_gains(sc)),
                      noise=casadi.SX([1e-4, -2e-4]), quantum=casadi.SX([1e-3, 2e-3]))
    assert np.array_equal(np.array(casadi.DM(casadi.evalf(packed))).ravel(), W[0])
    ctrl = fault_controller(sc)
    c0 = np.r_[sc.initial_state(), [0.01, -0.02], 0.0]
    a = ctrl(c0, [0.011, -0.019], W[0])
    b = ctrl(c0, [0.011, -0.019], np.array(casadi.evalf(packed)).ravel())
    assert all(np.array_equal(np.array(x), np.array(y)) for x, y in zip(a, b))
    with pytest.raises(Exception, match="integer >= 1"):
        FaultInputLayout(0)
