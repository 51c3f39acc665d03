"""FMI 2.0 / 3.0 Co-Simulation FMUs of the cart-pendulum case (the smallest controller).

The FMUs run the CasADi-generated C of the same sample function the native simulation
compiles (:func:`adaug.paper.exports.case_loop`), so their outputs are compared with
:meth:`Simulator.run` to 1e-9 (they agree to the last bit on x86-64: same operations in the
same order, no FMA contraction without ``-march``). The plant of the controller-FMU test is
the same RK4 flow evaluated by CasADi in Python.
"""

import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu
from numpy.testing import assert_allclose

from adaug.errors import UnknownNameError
from adaug.export.fmu import ExportError
from adaug.paper import get_case
from adaug.paper.exports import case_fmu_model, case_loop, export_case_fmu
from adaug.sim import Simulator, find_compiler, plant_function, rk4_step

CASE = "cart-pendulum"
TOL = 1e-9

#: a closed-loop FMU's start values that make it the plain loop of case_loop (exact sensors,
#: the origin as initial state); its defaults are the loop of adaug run
PLAIN = {"quantum[1]": 0.0, "quantum[2]": 0.0, "x_0": 0.0, "theta_0": 0.0}


def plain(md) -> dict:
    """:data:`PLAIN` for any closed-loop FMU: every quantum and initial state 0."""
    return {v.name: 0.0 for v in md.modelVariables if v.causality == "parameter"
            and (v.name.startswith("quantum") or v.variability == "fixed")}
KINDS = [(w, f) for w in ("closed-loop", "controller") for f in (2, 3)]

#: every test exports and compiles FMUs (module fixtures of 10-20 s on a loaded 2-core machine)
pytestmark = [pytest.mark.skipif(find_compiler() is None, reason="needs a C compiler"),
              pytest.mark.slow]


@pytest.fixture(scope="module")
def sc_loop():
    return case_loop(CASE)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fmus")
    return {(w, f): export_case_fmu(CASE, folder / f"{w}_{f}.fmu", what=w, fmi=f) for w, f in KINDS}


@pytest.fixture(scope="module")
def simulator(sc_loop, tmp_path_factory):
    _, loop = sc_loop
    return Simulator(loop, chunk=500, cache=tmp_path_factory.mktemp("cache"))


def _gains(sc):
    nn = sc.design.nn
    return np.array([nn.gamma_M, nn.gamma_N, nn.k])


def _native(simulator, sc, y_c, d, gate=None):
    """Native run with per-sample command, disturbance and adaptive switch."""
    y_c = np.asarray(y_c, dtype=float)
    n = y_c.size
    gate = np.ones(n) if gate is None else np.asarray(gate, dtype=float)
    w = np.column_stack([y_c, gate, np.tile(_gains(sc), (n, 1))])
    return simulator.run(np.zeros(simulator.loop.n_x), c0=sc.initial_state(), n_samples=n,
                         y_c=w, d=np.asarray(d, dtype=float).reshape(n, 1))


class Slave:
    """FMI 2 / FMI 3 slaves behind one small interface (names instead of references)."""

    def __init__(self, path, log=None, *, plain_loop=True, start=None, start_time=0.0):
        """``plain_loop``: a closed loop's exact sensors and zero initial state (the loop of
        :func:`case_loop`); ``start``: other start values."""
        md = read_model_description(str(path))
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.dir = extract(str(path))
        kw = dict(guid=md.guid, unzipDirectory=self.dir,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="test")
        self.v3 = md.fmiVersion.startswith("3")
        if self.v3:
            self.fmu = FMU3Slave(**kw)
            self.fmu.instantiate(logMessage=log)
            self.fmu.enterInitializationMode(startTime=start_time)
        else:
            self.fmu = FMU2Slave(**kw)
            self.fmu.instantiate()
            self.fmu.setupExperiment(startTime=start_time)
            self.fmu.enterInitializationMode()
        self.set(**(plain(md) if plain_loop else {}), **(start or {}))
        self.fmu.exitInitializationMode()
        self.t = start_time

    def set(self, **values):
        for name, v in values.items():
            if isinstance(v, bool):
                self.fmu.setBoolean([self.vr[name]], [v])
            elif self.v3:
                self.fmu.setFloat64([self.vr[name]], [float(v)])
            else:
                self.fmu.setReal([self.vr[name]], [float(v)])

    def get(self, *names):
        vrs = [self.vr[n] for n in names]
        return np.array(self.fmu.getFloat64(vrs) if self.v3 else self.fmu.getReal(vrs))

    def step(self, h):
        self.fmu.doStep(self.t, h)
        self.t += h

    def get_state(self):
        return self.fmu.getFMUState() if self.v3 else self.fmu.getFMUstate()

    def set_state(self, s):
        return self.fmu.setFMUState(s) if self.v3 else self.fmu.setFMUstate(s)

    def serialize(self, s):
        return self.fmu.serializeFMUState(s) if self.v3 else self.fmu.serializeFMUstate(s)

    def deserialize(self, b):
        return self.fmu.deserializeFMUState(b) if self.v3 else self.fmu.deSerializeFMUstate(b)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


# --------------------------------------------------------------------------- structure
@pytest.mark.parametrize("what,fmi", KINDS)
def test_validate_fmu_finds_no_problem(fmus, what, fmi):
    assert validate_fmu(str(fmus[what, fmi].path)) == []


@pytest.mark.parametrize("what,fmi", KINDS)
def test_model_description_keeps_the_contract(fmus, sc_loop, what, fmi):
    md = read_model_description(str(fmus[what, fmi].path))
    by = {v.name: v for v in md.modelVariables}
    params = ["Gamma_M", "Gamma_N", "k_sigma", "adaptive"]
    if what == "closed-loop":
        params += ["quantum[1]", "quantum[2]", "u_max", "rate_limit", "x_0", "theta_0",
                   "xdot_0", "thetadot_0", *map(str, get_case(CASE).truth.parameters.symbols)]
        ins, outs = ["y_c", "d"], ["y[1]", "y[2]", "y_l[1]", "y_l[2]", "u", "u_ad", "norm_M",
                                   "norm_N"]
    else:
        ins, outs = ["x", "theta", "y_c"], ["u"]
    assert sorted(n for n, v in by.items() if v.causality == "input") == sorted(ins)
    assert sorted(n for n, v in by.items() if v.causality == "output") == sorted(outs)
    assert sorted(n for n, v in by.items() if v.causality == "parameter") == sorted(params)
    # the initial state is fixed once initialised; every other parameter is tunable
    assert all(by[p].variability == ("fixed" if p.endswith("_0") else "tunable")
               for p in params)
    assert by["adaptive"].type == "Boolean" and by["adaptive"].start in ("true", True)
    assert float(md.defaultExperiment.stepSize) == sc_loop[0].T
    cs = md.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    files = zipfile.ZipFile(fmus[what, fmi].path).namelist()
    platform = "linux64" if fmi == 2 else "x86_64-linux"
    assert f"binaries/{platform}/{cs.modelIdentifier}.so" in files
    sources = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    # one unity C file that includes the others (every non-FMI function static)
    assert sources == [f"{cs.modelIdentifier}.c"] and f"sources/{sources[0]}" in files


def test_direct_dependencies_are_structural():
    """Declared dependencies follow the feedthrough ``d_c`` of the linear controller (7)."""
    cl = case_fmu_model(CASE, "closed-loop")
    vr = {v.name: v.vr for v in cl.reals}
    # y and y_l are functions of the state; the cart controller is strictly proper (d_c = 0),
    # so the command reaches u only one sample later (through x_c and the reference model)
    assert cl.dependencies[vr["y[1]"]] == () and cl.dependencies[vr["y_l[2]"]] == ()
    assert cl.dependencies[vr["u"]] == ()
    ctl = case_fmu_model(CASE, "controller")
    vr = {v.name: v.vr for v in ctl.reals}
    assert ctl.dependencies[vr["u"]] == (vr["x"], vr["theta"])  # through the NN input eta
    tb = case_fmu_model("torsional-bottom", "closed-loop")  # d_c = 0.67: y_c reaches u at once
    vr = {v.name: v.vr for v in tb.reals}
    assert tb.dependencies[vr["u"]] == (vr["y_c"],) and tb.dependencies[vr["y"]] == ()


def test_unknown_kind_version_or_name_is_refused(tmp_path):
    with pytest.raises(UnknownNameError, match="closed-loop, controller"):
        export_case_fmu(CASE, tmp_path / "a.fmu", what="plant")
    with pytest.raises(ExportError, match="use 2 or 3"):
        export_case_fmu(CASE, tmp_path / "a.fmu", fmi=1)
    with pytest.raises(ExportError, match=r"must end in \.fmu"):
        export_case_fmu(CASE, tmp_path / "a.zip")
    assert not list(tmp_path.iterdir())


# --------------------------------------------------------------------------- behaviour
@pytest.mark.parametrize("fmi", [2, 3])
def test_simulate_fmu_equals_native_simulation(fmus, simulator, sc_loop, fmi):
    sc, _ = sc_loop
    n, y_c, d = 1500, 0.1, 0.3
    ref = _native(simulator, sc, np.full(n, y_c), np.full(n, d))
    names = ["y[1]", "y[2]", "y_l[1]", "y_l[2]", "u", "u_ad", "norm_M", "norm_N"]
    res = simulate_fmu(str(fmus["closed-loop", fmi].path), stop_time=(n - 1) * sc.T,
                       output_interval=sc.T, start_values={"y_c": y_c, "d": d} | PLAIN,
                       output=names)
    assert res.size == n
    t, s = ref
    expect = {"y[1]": s["y"][:, 0], "y[2]": s["y"][:, 1], "y_l[1]": s["y_l"][:, 0],
              "y_l[2]": s["y_l"][:, 1], "u": s["u"], "u_ad": s["u_ad"], "norm_M": s["norm_M"],
              "norm_N": s["norm_N"]}
    assert_allclose(res["time"], t, rtol=0, atol=1e-12)
    for name in names:
        assert_allclose(res[name], expect[name], rtol=0, atol=TOL, err_msg=name)
    assert np.ptp(s["u_ad"]) > 1e-4  # the adaptive element acted


@pytest.mark.parametrize("fmi", [2, 3])
def test_varying_inputs_multi_sample_steps_and_switching_off(fmus, simulator, sc_loop, fmi):
    """Inputs set at each communication point of 5 samples; adaptation off half way."""
    sc, _ = sc_loop
    m, n_comm = 5, 200
    rng = np.random.default_rng(3)
    yc_c = np.repeat(rng.uniform(-0.1, 0.1, n_comm // 20), 20)
    d_c = rng.uniform(-0.5, 0.5, n_comm)
    gate_c = np.r_[np.ones(n_comm // 2), np.zeros(n_comm - n_comm // 2)]
    ref = _native(simulator, sc, np.repeat(yc_c, m), np.repeat(d_c, m), np.repeat(gate_c, m))
    fmu = Slave(fmus["closed-loop", fmi].path)
    got = []
    try:
        for k in range(n_comm):
            fmu.set(y_c=yc_c[k], d=d_c[k], adaptive=bool(gate_c[k]))
            got.append(fmu.get("y[1]", "y[2]", "u", "u_ad", "norm_M"))
            fmu.step(m * sc.T)
    finally:
        fmu.close()
    got = np.array(got)
    _, s = ref
    expect = np.column_stack([s["y"], s["u"], s["u_ad"], s["norm_M"]])[::m]
    assert_allclose(got, expect, rtol=0, atol=TOL)
    assert np.all(got[n_comm // 2:, 3] == 0.0)  # u_ad is zero once the element is off


@pytest.mark.parametrize("fmi", [2, 3])
def test_controller_fmu_with_the_plant_in_python_reproduces_the_loop(fmus, simulator, sc_loop,
                                                                     fmi):
    sc, _ = sc_loop
    truth = get_case(CASE).truth
    phi = rk4_step(plant_function(truth), sc.T, simulator.loop.substeps)
    n = 800
    k = np.arange(n)
    y_c = 0.08 * (((k * sc.T) % 0.4) < 0.2)
    d = 0.2 * np.sin(2 * np.pi * k * sc.T)
    ref = _native(simulator, sc, y_c, d)
    fmu = Slave(fmus["controller", fmi].path)
    x = np.zeros(truth.n)
    names = [str(s) for s in truth.states]
    ys, us = [], []
    try:
        for j in range(n):
            y = x[[names.index("x"), names.index("theta")]]
            fmu.set(x=y[0], theta=y[1], y_c=y_c[j])
            u = float(fmu.get("u")[0])
            fmu.step(sc.T)
            ys.append(y)
            us.append(u)
            x = np.asarray(phi(x, u, d[j])).ravel()
    finally:
        fmu.close()
    _, s = ref
    assert_allclose(np.array(ys), s["y"], rtol=0, atol=TOL)
    assert_allclose(us, s["u"], rtol=0, atol=TOL)
    assert np.ptp(s["y"][:, 0]) > 0.02  # the cart moved


@pytest.mark.parametrize("what,fmi", KINDS)
def test_fmu_state_round_trips(fmus, what, fmi):
    fmu = Slave(fmus[what, fmi].path)
    out = ["u"] if what == "controller" else ["y[1]", "u", "norm_N"]
    inputs = {"y_c": 0.05} | ({"x": 0.01, "theta": -0.02} if what == "controller" else {"d": 0.1})
    try:
        fmu.set(**inputs)
        for _ in range(50):
            fmu.step(0.001)
        state = fmu.get_state()
        blob = fmu.serialize(state)
        t0 = fmu.t

        def run():
            vals = []
            for _ in range(30):
                fmu.step(0.002)
                vals.append(fmu.get(*out))
            return np.array(vals)

        first = run()
        fmu.set_state(state)
        fmu.t = t0
        second = run()
        fmu.set_state(fmu.deserialize(blob))
        fmu.t = t0
        third = run()
    finally:
        fmu.close()
    assert np.array_equal(first, second) and np.array_equal(first, third)
    assert np.ptp(first[:, 0]) > 0


def _status(exc) -> int:
    return exc.value.status


@pytest.mark.parametrize("what,fmi", KINDS)
def test_bad_calls_give_an_error_status_not_a_crash(fmus, capsys, what, fmi):
    messages = []

    def log(env, status, category, message):
        messages.append(message.decode())

    fmu = Slave(fmus[what, fmi].path, log=log)
    try:
        for h in (0.0, -1e-3, float("nan")):
            with pytest.raises(FMICallException) as e:
                fmu.fmu.doStep(0.0, h)
            assert _status(e) == 3  # Error
        with pytest.raises(FMICallException):
            fmu.fmu.getFloat64([999]) if fmu.v3 else fmu.fmu.getReal([999])
        with pytest.raises(FMICallException):
            fmu.set(y_c=float("nan"))
        vr_u = fmu.vr["u"]
        with pytest.raises(FMICallException):
            fmu.fmu.setFloat64([vr_u], [1.0]) if fmu.v3 else fmu.fmu.setReal([vr_u], [1.0])
        # the instance still works, the rejected NaN was not stored
        fmu.step(0.002)
        assert np.isfinite(fmu.get("u")).all() and fmu.get("y_c")[0] == 0.0
    finally:
        fmu.close()
    text = " ".join(messages) + capsys.readouterr().out
    assert "it must be a positive, finite number of seconds" in text
    assert "value reference 999" in text
    assert "must be finite" in text
    assert "is an output and cannot be set" in text


@pytest.mark.slow  # compiles each FMU again
@pytest.mark.skipif(shutil.which("cmake") is None, reason="fmpy compile needs cmake")
@pytest.mark.parametrize("fmi", [2, 3])
def test_fmpy_compile_rebuilds_the_binary_from_the_listed_sources(fmus, tmp_path, sc_loop,
                                                                  fmi):
    src = fmus["closed-loop", fmi].path
    dst = tmp_path / "rebuilt.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            if not item.filename.startswith("binaries/"):
                zout.writestr(item, zin.read(item.filename))
    proc = subprocess.run([sys.executable, "-m", "fmpy", "compile", str(dst)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert any(n.startswith("binaries/") and n.endswith(".so")
               for n in zipfile.ZipFile(dst).namelist())
    sc, _ = sc_loop
    kw = dict(stop_time=0.5, output_interval=sc.T, start_values={"y_c": 0.1, "d": -0.2},
              output=["y[1]", "u", "norm_N"])
    a, b = simulate_fmu(str(src), **kw), simulate_fmu(str(dst), **kw)
    for name in ("y[1]", "u", "norm_N"):
        assert_allclose(b[name], a[name], rtol=0, atol=TOL)


def test_direct_feedthrough_of_the_command_torsional_bottom(tmp_path):
    """torsional-bottom has d_c = 0.67: u at t_k sees the command set at t_k (FMI 2)."""
    sc, loop = case_loop("torsional-bottom")
    path = export_case_fmu("torsional-bottom", tmp_path / "tb.fmu", what="closed-loop", fmi=2).path
    assert validate_fmu(str(path)) == []
    n = 300
    k = np.arange(n)
    y_c = np.deg2rad(20.0) * ((k // 50) % 2)
    d = np.where(k > 150, 0.2, 0.0)
    ref = _native(Simulator(loop, chunk=300, cache=tmp_path / "cache"), sc, y_c, d)
    fmu = Slave(path)
    got = []
    try:
        for j in range(n):
            fmu.set(y_c=y_c[j], d=d[j])
            got.append(fmu.get("y", "u", "u_ad"))
            fmu.step(sc.T)
    finally:
        fmu.close()
    _, s = ref
    assert_allclose(np.array(got), np.column_stack([s["y"], s["u"], s["u_ad"]]), rtol=0,
                    atol=TOL)
    jumps = np.flatnonzero(np.diff(y_c)) + 1
    assert np.all(np.abs(np.diff(s["u"])[jumps - 1]) > 0.1)  # u jumps with the command


# --------------------------------------------------------------------------- any step size
def _at_instants(t, y, T):
    """The rows of ``y`` at sample instants, and their sample numbers."""
    k = np.round(t / T)
    on = np.abs(t - k * T) < 1e-9
    return k[on].astype(int), y[on]


@pytest.mark.parametrize("what,fmi", KINDS)
@pytest.mark.parametrize("interval, stop", [(0.5, 1.0), (1.5, 1.0), (1.0, 1.0005),
                                            (2.5, 1.0)])
def test_any_communication_step_gives_the_same_samples(fmus, sc_loop, what, fmi, interval,
                                                       stop):
    """FMPy shortens the last step to the stop time and steps at any output interval (as
    canHandleVariableCommunicationStepSize allows): at the instants k T the outputs are those
    of the run at steps of T, bit for bit."""
    sc, _ = sc_loop
    path = str(fmus[what, fmi].path)
    names = ["u"] if what == "controller" else ["y[1]", "y[2]", "u"]
    start = {"y_c": 0.1} | ({"d": 0.3} if what == "closed-loop" else {"x": 0.01,
                                                                        "theta": 0.002})
    ref = simulate_fmu(path, stop_time=1.0, output_interval=sc.T, start_values=start,
                       output=names)
    got = simulate_fmu(path, stop_time=stop, output_interval=interval * sc.T,
                       start_values=start, output=names)
    assert got["time"][-1] == pytest.approx(stop, abs=1e-12)
    y_ref = np.column_stack([ref[n] for n in names])
    k, y = _at_instants(got["time"], np.column_stack([got[n] for n in names]), sc.T)
    keep = k < len(y_ref)
    assert keep.sum() >= int(1.0 / (interval * sc.T)) // (2 if interval % 1 else 1) - 1
    assert np.array_equal(y[keep], y_ref[k[keep]])


@pytest.mark.parametrize("fmi", [2, 3])
def test_between_two_instants_the_plant_runs_and_an_input_waits_for_the_next(fmus, sc_loop,
                                                                             simulator, fmi):
    """Stop half-way through a sample: y is the plant integrated from the last instant with
    that sample's u held (an independent SciPy integration); a command set there reaches the
    controller at the next instant, so the samples equal a run whose command steps there."""
    from scipy.integrate import solve_ivp

    sc, loop = sc_loop
    T, n = sc.T, 300
    truth = get_case(CASE).truth
    f = plant_function(truth)
    fmu = Slave(fmus["closed-loop", fmi].path)
    try:
        fmu.set(y_c=0.1, d=0.3)
        fmu.step(100 * T)
        y_k = np.array(fmu.get("y[1]", "y[2]"))
        state = fmu.get_state()
        u_k = fmu.get("u")[0]
        fmu.step(0.5 * T)
        y_half = fmu.get("y[1]", "y[2]")
        assert fmu.get("u")[0] == u_k           # the controller's output is held
        fmu.set(y_c=0.2)                        # an input event between two instants
        assert fmu.get("u")[0] == u_k
        fmu.step(0.5 * T)
        for _ in range(n - 102):  # to the instant of the last native sample, n - 1
            fmu.step(T)
        last = fmu.get("y[1]", "y[2]", "u")
        fmu.set_state(state)
        assert np.array_equal(fmu.get("y[1]", "y[2]"), y_k)  # back at the instant
    finally:
        fmu.close()
    # the native run with the command stepping at sample 101
    y_c = np.r_[np.full(101, 0.1), np.full(n - 101, 0.2)]
    _, s = _native(simulator, sc, y_c, np.full(n, 0.3))
    assert_allclose(last, [s["y"][-1, 0], s["y"][-1, 1], s["u"][-1]], rtol=0, atol=TOL)
    # y half a sample after instant 100: SciPy from the native state at 100 with u held
    x100 = s["x"][100]
    sol = solve_ivp(lambda t, x: np.asarray(f(x, s["u"][100], 0.3)).ravel(), (0, 0.5 * T),
                    x100, rtol=1e-12, atol=1e-14)
    y_ref = [sol.y[0, -1], sol.y[1, -1]]  # the cart's outputs are x and theta
    assert_allclose(y_half, y_ref, rtol=0, atol=1e-10)


def test_only_the_fmi_functions_are_exported(fmus):
    nm = shutil.which("nm")
    if nm is None:
        pytest.skip("needs nm")
    for (what, fmi), e in fmus.items():
        d = extract(str(e.path))
        (lib,) = (p for p in zipfile.ZipFile(e.path).namelist() if p.endswith(".so"))
        out = subprocess.run([nm, "-D", "--defined-only", f"{d}/{lib}"], capture_output=True,
                             text=True, check=True).stdout
        names = [ln.split()[-1] for ln in out.splitlines() if ln.strip()]
        assert names and all(n.startswith(f"fmi{fmi}") for n in names), (what, fmi, names)


@pytest.mark.slow  # exports and compiles two FMUs
def test_two_fmus_loaded_globally_in_one_process_each_run_their_own_code(tmp_path):
    """With RTLD_GLOBAL, a second FMU's calls used to resolve to the first one's code."""
    script = f"""
import ctypes, os, sys
import numpy as np
from fmpy import simulate_fmu, extract
from adaug.paper.exports import export_case_fmu
a = export_case_fmu("cart-pendulum", {str(tmp_path / "a.fmu")!r})
b = export_case_fmu("torsional-bottom", {str(tmp_path / "b.fmu")!r})
for e in (a, b):  # load both binaries into the global scope first
    d = extract(str(e.path))
    ctypes.CDLL(os.path.join(d, "binaries", "linux64", e.identifier + ".so"),
                mode=ctypes.RTLD_GLOBAL)
ra = simulate_fmu(str(a.path), stop_time=0.2, start_values={{"y_c": 0.05}})
rb = simulate_fmu(str(b.path), stop_time=0.2, start_values={{"y_c": 0.05}})
print(len(ra), len(rb), float(rb["y"][-1]))
"""
    res = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    n_a, n_b, y_b = res.stdout.split()
    assert int(n_a) == int(n_b) == 201 and float(y_b) > 0


@pytest.mark.slow  # compiles and links two FMUs
def test_two_source_fmus_link_into_one_program_with_the_function_prefix(fmus, tmp_path):
    """The sources of two FMUs compiled with FMI2_FUNCTION_PREFIX link into one program:
    no symbol but the prefixed FMI functions is shared."""
    from adaug.paper.exports import export_case_fmu

    cc = find_compiler()
    other = export_case_fmu("torsional-bottom", tmp_path / "tb.fmu")
    objs, prefixes = [], []
    for e in (fmus["closed-loop", 2], other):
        d = extract(str(e.path))
        prefix = f"{e.identifier}_"
        obj = tmp_path / f"{e.identifier}.o"
        subprocess.run([cc, "-c", "-O1", f"-DFMI2_FUNCTION_PREFIX={prefix}", f"-I{d}/sources",
                        "-o", str(obj), f"{d}/sources/{e.identifier}.c"], check=True,
                       capture_output=True)
        objs.append(str(obj))
        prefixes.append(prefix)
    main_c = tmp_path / "main.c"
    main_c.write_text("#include <stdio.h>\n"
                      + "".join(f"const char *{p}fmi2GetVersion(void);\n" for p in prefixes)
                      + "int main(void) {\n"
                      + "".join(f'  printf("%s\\n", {p}fmi2GetVersion());\n'
                                for p in prefixes)
                      + "  return 0;\n}\n")
    exe = tmp_path / "both"
    res = subprocess.run([cc, "-o", str(exe), str(main_c), *objs, "-lm"], capture_output=True,
                         text=True)
    assert res.returncode == 0, res.stderr
    assert subprocess.run([str(exe)], capture_output=True, text=True,
                          check=True).stdout.split() == ["2.0", "2.0"]


@pytest.mark.parametrize("what,fmi", KINDS)
def test_log_categories_are_declared_and_terminate_freezes_the_parameters(fmus, what, fmi):
    md = read_model_description(str(fmus[what, fmi].path))
    declared = {c.name for c in md.logCategories} if hasattr(md, "logCategories") else None
    text = zipfile.ZipFile(fmus[what, fmi].path).read("modelDescription.xml").decode()
    for name in ("logStatusError", "logAll"):
        assert f'<Category name="{name}"' in text
        assert declared is None or name in declared
    fmu = Slave(fmus[what, fmi].path)
    try:
        fmu.step(0.01)
        fmu.fmu.terminate()
        with pytest.raises(FMICallException):
            fmu.fmu.setBoolean([fmu.vr["adaptive"]], [False])
    finally:
        fmu.fmu.freeInstance()


@pytest.mark.slow  # the six experiments, each run natively and stepped through its FMU
@pytest.mark.parametrize("case, scenario", [
    ("torsional-bottom", "tracking"), ("torsional-bottom", "disturbance"),
    ("torsional-middle", "tracking"), ("torsional-middle", "disturbance"),
    ("cart-pendulum", "regulation"), ("cart-pendulum", "square-wave")])
def test_the_closed_loop_fmu_reproduces_adaug_run(tmp_path, case, scenario):
    """With its defaults (encoders at the stated resolutions, the scenarios' initial state),
    a master that sets only what the scenario changes (the command, the disturbance, the
    adaptive switch) at each sample gets the y of ``adaug run``'s adaptive run."""
    from adaug.paper.scenarios import get_scenario, run_scenario

    scn = get_scenario(case, scenario)
    ref = run_scenario(scn, "adaptive").results["adaptive"]
    path = export_case_fmu(case, tmp_path / f"{case}.fmu").path
    fmu = Slave(path, plain_loop=False, start_time=scn.t0)
    t = np.asarray(ref.t)
    y_c, d, g = scn.command(t), scn.disturbance(t), scn.gate(t)
    names = [v.name for v in fmu.md.modelVariables if v.causality == "output"
             and v.name.startswith("y") and not v.name.startswith("y_l")]
    has_d = "d" in fmu.vr
    got = np.empty((len(t), len(names)))
    try:
        for k in range(len(t)):
            fmu.set(y_c=y_c[k], adaptive=bool(g[k]), **({"d": d[k]} if has_d else {}))
            got[k] = fmu.get(*names)
            fmu.step(float(t[1] - t[0]) if k + 1 < len(t) else 1e-3)
    finally:
        fmu.close()
    y_ref = np.asarray(ref["y"]).reshape(len(t), -1)
    assert np.max(np.abs(got - y_ref)) <= 1e-12


def test_a_second_importer_runs_the_fmu_as_fmpy_does(fmus):
    """libcosim (the Open Simulation Platform's co-simulation library, through libcosimpy)
    steps the closed-loop FMU at T: y and u after each step are FMPy's, bit for bit."""
    pytest.importorskip("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    path = str(fmus["closed-loop", 2].path)
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    T, n = float(md.defaultExperiment.stepSize), 500
    ex = CosimExecution.from_step_size(step_size=int(round(T * 1e9)))  # nanoseconds
    slave = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=path, instance_name="cl"))
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    ex.real_initial_value(slave_index=slave, variable_reference=vr["y_c"], value=0.1)
    names = ["y[1]", "y[2]", "u"]
    got = []
    for _ in range(n):
        assert ex.step()
        got.append(obs.last_real_values(slave_index=slave,
                                        variable_references=[vr[m] for m in names]))
    ref = simulate_fmu(path, stop_time=n * T, output_interval=T, start_values={"y_c": 0.1},
                       output=names)
    assert np.array_equal(np.array(got), np.column_stack([ref[m] for m in names])[1:])


def test_the_initial_state_is_fixed_once_initialised(fmus, capsys):
    messages = []
    fmu = Slave(fmus["closed-loop", 2].path,
                log=lambda env, status, cat, msg: messages.append(msg.decode()))
    try:
        with pytest.raises(FMICallException):
            fmu.set(theta_0=0.1)
        fmu.set(**{"quantum[2]": 0.0})  # a tunable parameter still can be set
    finally:
        fmu.close()
    text = " ".join(messages) + capsys.readouterr().out
    assert "theta_0 is fixed once the initialization mode is left" in text
