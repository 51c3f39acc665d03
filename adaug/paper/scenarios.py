"""The paper's experiments run on the truth models: metrics, the claims as numbers, the report.

:func:`run_scenario` simulates every run of a :class:`~adaug.paper.experiments.Scenario` on the
case's truth model (sampled-data loop, controller at ``T``, the encoders of
``CHOICES["simulation"]``, any faults of :mod:`adaug.paper.faults`), computes the metrics
(:mod:`adaug.sim.metrics`) and checks the paper's claims (:class:`ExperimentClaim`). A
divergent run is a result (``on_divergence="record"``), not an error. The truth models are
those of :func:`~adaug.paper.get_case`, one per plant, never changed per scenario.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from adaug.errors import AdaugError, ParameterError
from adaug.io import to_jsonable, write_atomic
from adaug.paper.cases import case_substeps, get_case
from adaug.paper.designs import LINEAR_PHYSICS, design_for_case
from adaug.paper.experiments import (
    SCENARIO_NAMES,
    Run,
    Scenario,
    all_scenarios,
    disturbance_35,
    get_scenario,
    scenario_names,
    square_wave,
)
from adaug.paper.faults import Fault, check_faults, simulate_faults
from adaug.paper.parameters import CHOICES, STATED
from adaug.sim import metrics as mt
from adaug.sim.design_loop import design_simulator
from adaug.sim.result import SimResult
from adaug.synthesis.adaptive_loop import adaptation_edge, adaptive_loop_system

__all__ = ["SCENARIO_NAMES", "ExperimentClaim", "Run", "Scenario", "ScenarioResult",
           "all_scenarios", "check_claims", "disturbance_35", "get_scenario",
           "linear_truth_abscissa", "run_metrics", "run_scenario", "run_summary_metric",
           "scenario_names", "scenario_text", "simulate_run", "simulation_report",
           "square_wave"]

_SIM = CHOICES["simulation"]
_EXP = STATED["experiments"]


def _c(name: str) -> float:
    return _SIM[name].value


def _e(name: str) -> float:
    return _EXP[name].value


@dataclass(frozen=True)
class ExperimentClaim:
    """One claim of the paper's experiments checked against a simulation (the audit of the
    paper's printed numbers has :class:`adaug.paper.audit.AuditClaim`).

    Attributes
    ----------
    claim : str
        What the paper says, as a checkable statement.
    measured : float
        The measured number (units in ``claim``); ``nan`` when it cannot be measured.
    required : str
        The condition on ``measured`` that reproduces the claim (e.g. ``">= 5"``).
    passed : bool
    reason : str
        Why the claim does not reproduce (empty when it does).
    kind : ``"paper"`` or ``"ablation"``
        A claim the paper makes, or the ablation that shows what the NN itself adds (the same
        run with the NN frozen at its initial weights).
    """

    claim: str
    measured: float
    required: str
    passed: bool
    reason: str = ""
    kind: str = "paper"

    def to_json(self) -> dict:
        return {"claim": self.claim, "measured": to_jsonable(self.measured),
                "required": self.required, "passed": bool(self.passed), "reason": self.reason,
                "kind": self.kind}



def linear_truth_abscissa(case: str, design) -> float:
    """Largest real part (1/s) of the linear controller on the case's frictionless truth.

    The continuous loop of :attr:`ModelingCase.physics_linear` (the truth without friction and
    mechanism, linearised at the origin) with the design's controller (7).
    """
    sys_ = get_case(case).physics_linear
    A, B, C = sys_.A, sys_.B[:, :1], sys_.C
    ctl = design.controller
    dc = ctl.d_c.reshape(1, -1)
    Acl = np.block([[A - B @ dc @ C, B @ ctl.c_c.reshape(1, -1)], [-ctl.b_c @ C, ctl.A_c]])
    return float(np.max(np.linalg.eigvals(Acl).real))


# ------------------------------------------------------------------------ running
@functools.cache
def _simulator(case: str, variant: str | None, mode: str):
    return design_simulator(design_for_case(case, variant), get_case(case).truth, mode,
                            substeps=case_substeps(case))


def simulate_run(scn: Scenario, run: Run, *, t_final: float | None = None,
                 encoders: bool = True, faults: Sequence[Fault | str] = (),
                 seed: int | None = None) -> SimResult:
    """Simulate one run of a scenario (up to ``t_final``, default the scenario's horizon).

    ``encoders=True`` (the default): the controller reads the outputs quantised at the
    encoder resolutions of ``CHOICES["simulation"]`` (the truth model's sensors; the
    ``quantisation`` fault of :mod:`adaug.paper.faults` at one quantum, unless ``faults``
    give another); ``False``: exact outputs (no faults then). ``faults`` and ``seed``: as
    :func:`adaug.paper.faults.simulate_faults`.
    """
    t_end = scn.t_final if t_final is None else t_final
    fs = check_faults(faults, scn.case)
    meta_run = dict(case=scn.case, scenario=scn.name, run=run.key, mode=run.mode,
                    variant=run.variant, label=run.label)
    if encoders:
        if "quantisation" not in [f.name for f in fs]:
            fs = (*check_faults(["quantisation"], scn.case), *fs)
        res = simulate_faults(scn.case, scn, fs, t_final=t_end, mode=run.mode,
                              variant=run.variant, seed=seed)
        return SimResult(res.t, dict(res.signals), dict(res.metadata, **meta_run))
    if fs:
        raise ParameterError("simulate_run: faults need the sensor wrapper; use encoders=True "
                             "(give quantisation=0 as a fault for exact outputs)")
    sc, sim = _simulator(scn.case, run.variant, run.mode)
    res = sim.run(np.asarray(scn.x0), c0=sc.initial_state(), t0=scn.t0, t_final=t_end,
                  y_c=scn.controller_input, d=lambda t: scn.disturbance(t)[:, None],
                  bounds=dict(scn.bounds), on_divergence="record")
    return SimResult(res.t, dict(res.signals), dict(res.metadata, **meta_run))


@dataclass(frozen=True, eq=False)
class ScenarioResult:
    """The runs of a scenario, their metrics and the claims checked on them."""

    scenario: Scenario
    results: Mapping[str, SimResult]
    metrics: Mapping[str, dict]
    claims: tuple[ExperimentClaim, ...] = field(default=())

    def to_json(self) -> dict:
        return {"case": self.scenario.case, "scenario": self.scenario.name,
                "metrics": to_jsonable({k: dict(v) for k, v in self.metrics.items()}),
                "claims": [c.to_json() for c in self.claims]}

    def plot(self):
        """The figure of the runs (a ``matplotlib.figure.Figure``, styled like the paper's)."""
        from adaug.paper.plots import scenario_figure  # matplotlib is imported only to draw

        return scenario_figure(self)

    def save(self, out: str | Path, *, figure: bool = True) -> dict[str, Path]:
        """Write ``<scenario>-<run>.npz`` per run, ``<scenario>-metrics.json`` and the figure."""
        out = Path(out)
        try:
            files = {k: r.save(out, f"{self.scenario.name}-{k}")
                     for k, r in self.results.items()}
        except OSError as exc:
            raise AdaugError(f"cannot write {out}: {exc.strerror or exc}; choose a writable "
                             "output directory") from exc
        stem = f"{self.scenario.name}-{'-'.join(self.results)}"
        mpath = out / f"{stem}-metrics.json"
        write_atomic(mpath, json.dumps(self.to_json(), indent=2))
        files["metrics"] = mpath
        if figure:
            from adaug.paper.plots import plot_scenario  # matplotlib only when drawing

            files["figure"] = plot_scenario(self, out / f"{self.scenario.case}-{stem}.png")
        return files


def _window(scn: Scenario, t: np.ndarray):
    if scn.square_period is not None:
        settled, ends = mt.level_windows(t, scn.t0, scn.square_period,
                                         _c("level_settled_fraction"), _c("level_end_window"))
        return settled & (t >= scn.settle), ends
    end = scn.gate_off if scn.gate_off is not None else math.inf
    return (t >= scn.settle) & (t < end), []


def run_metrics(scn: Scenario, res: SimResult) -> dict:
    """The metrics of one run (windows of the full horizon; a shorter run has fewer samples)."""
    t = scn.t0 + _SIM["T"].value * np.arange(int(round((scn.t_final - scn.t0) / _c("T"))) + 1)
    window, ends = _window(scn, t)
    m = mt.common_metrics(res, window)
    m.update(mt.tracking_metrics(res, window, ends))  # the schema of every campaign table
    if scn.case == "cart-pendulum":
        m.update(mt.cart_metrics(res, window))
    if scn.square_period is not None:
        m["dominant_error_frequency"] = mt.dominant_frequency(res, window)
    m["window_complete"] = mt.window_complete(res, window)
    m["diverged"] = res.diverged
    return m


def run_scenario(scn: Scenario, modes: str | None = None, *, faults: Sequence[Fault | str] = (),
                 seed: int | None = None, t_final: float | None = None) -> ScenarioResult:
    """Simulate the runs of ``scn`` (those of ``modes`` only, when given) and check its claims.

    ``faults`` (:mod:`adaug.paper.faults`) are injected into every run, on top of the
    encoders; the result's scenario is then named ``<name>+<fault>...`` so that its files do
    not overwrite the fault-free ones. ``t_final`` shortens the horizon (tests); claims are
    checked on what was simulated.
    """
    runs = scn.runs_for(modes)
    fs = check_faults(faults, scn.case)
    if t_final is not None:
        scn = dataclasses.replace(scn, t_final=float(t_final))
    results = {r.key: simulate_run(scn, r, faults=fs, seed=seed) for r in runs}
    mets = {k: run_metrics(scn, r) for k, r in results.items()}
    claims = tuple(check_claims(scn, mets))
    if fs:
        tag = "+".join(f.label for f in fs)
        scn = dataclasses.replace(scn, name=f"{scn.name}+{tag}",
                                  description=f"{scn.description}; faults: {tag}")
    return ScenarioResult(scn, results, mets, claims)


# ------------------------------------------------------------------------ claims
def _claim(text: str, measured: float, required: str, ok: bool, why_not: str,
           kind: str = "paper") -> ExperimentClaim:
    passed = bool(ok) and math.isfinite(measured)
    return ExperimentClaim(text, float(measured), required, passed, "" if passed else why_not, kind)


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 and math.isfinite(a) and math.isfinite(b) else math.nan


def _div(m: dict) -> str:
    return (f"the run diverged at t = {m['divergence_time']:.3f} s" if m["diverged"]
            else "")


def _design(case: str, variant: str | None = None):
    return design_for_case(case, variant)


#: the largest settled RMS error of the adaptive run, as a fraction of the NN-frozen run's,
#: for "the NN itself helps" (the issue's "clear margin")
NN_FROZEN_RATIO = 0.67


def _ablation(scn: Scenario, a: dict | None, frz: dict | None) -> list[ExperimentClaim]:
    """Adaptive against the same design with the NN frozen at its initial weights."""
    if not (a and frz):
        return []
    r = _ratio(a["rms_error"], frz["rms_error"])
    return [_claim(f"ablation ({scn.figure}): settled RMS(y - y_l), adaptive / NN frozen "
                   "(u_dc kept)", r, f"<= {NN_FROZEN_RATIO:g}", r <= NN_FROZEN_RATIO,
                   _div(a) or _div(frz) or f"the NN changes it to {r:.2f}x of the frozen run",
                   kind="ablation")]


def _disturbance_mechanism(case: str, measured: float, target: float) -> str:
    """Why the attenuation stops where it does: the linearised adaptive loop under (35)."""
    d = _design(case)
    plant = get_case(case).physics_linear
    s = STATED["disturbance35"]
    amp = np.array([s[f"a{i}"].value for i in range(1, 6)])
    w = np.array([s[f"w{i}"].value for i in range(1, 6)])

    def rms(q: float) -> float:
        sysd = adaptive_loop_system(d, plant=plant, q_scale=q)
        g = np.array([abs(complex(sysd(np.exp(1j * wi * d.T))[0, 0])) for wi in w])
        return float(np.sqrt(np.sum((amp * g) ** 2) / 2))

    edge = adaptation_edge(d, plant=plant, plant_name=LINEAR_PHYSICS).edge
    base = rms(1e-9 * d.q_scale)
    pred = rms(d.q_scale) / base
    ratios = {f: rms(f * edge) / base for f in np.linspace(0.05, 0.999, 60)}
    need = next((f for f, r in ratios.items() if r <= target), None)
    tail = (f"it reaches {target:g} only at {need:.2f} of the edge, a gain margin of "
            f"{1 / need:.2f}" if need is not None else
            f"no stable scale reaches {target:g} (best {min(ratios.values()):.2f})")
    return (f"the adaptive element reduces it to {measured:.2f}x. Mechanism: to first order the "
            "NN is a leaky integral feedback of E_hat^T P bbar, and its attenuation is bounded "
            "by the stability edge of that loop. The sampled adaptive loop with the NN "
            "linearised, on the linear physics, predicts {:.2f}x for V_d of (35) at the "
            "design's Q scale ({:.3g}, half its edge {:.3g}); ".format(pred, d.q_scale, edge)
            + tail)


def check_claims(scn: Scenario, mets: Mapping[str, dict]) -> list[ExperimentClaim]:
    """The paper's claims for ``scn`` that the simulated runs in ``mets`` allow to check, and
    the NN ablation where the NN-frozen run is there."""
    out: list[ExperimentClaim] = []
    deg = math.degrees
    a, lin, opn = mets.get("adaptive"), mets.get("linear"), mets.get("open")
    frz = mets.get("nn-frozen")
    key = (scn.case, scn.name)
    if key == ("torsional-bottom", "tracking") and a and lin:
        r = _ratio(lin["rms_error"], a["rms_error"])
        out.append(_claim("Fig. 4: RMS(y - y_l) after the transient (last half of each level),"
                          " linear-only / adaptive", r, ">= 5", r >= 5,
                          _div(a) or f"the adaptive element reduces it {r:.2f}x, not 5x; "
                          "the remaining error rings at "
                          f"{a['dominant_error_frequency']:.3g} rad/s"))
        r = _ratio(a["steady_state_error"], lin["steady_state_error"])
        out.append(_claim("Fig. 4: steady-state error (worst level end) removed: adaptive / "
                          f"linear-only (linear-only {deg(lin['steady_state_error']):.3f} deg)",
                          r, "<= 0.1", r <= 0.1,
                          _div(a) or f"adaptive keeps {deg(a['steady_state_error']):.3f} deg"))
    if key == ("torsional-middle", "tracking") and a and lin:
        step = math.radians(_e("torsional_square_amplitude") - _c("torsional_square_low"))
        ss = lin["steady_state_error"]
        out.append(_claim("Fig. 7: linear-only stuck by stiction: its steady-state error / "
                          "step (20 deg)", _ratio(ss, step), ">= 0.05",
                          _ratio(ss, step) >= 0.05,
                          _div(lin) or f"linear-only settles within {deg(ss):.3f} deg"))
        r = _ratio(a["steady_state_error"], ss)
        out.append(_claim("Fig. 7: adaptive removes the steady-state error: adaptive / "
                          "linear-only", r, "<= 0.1", r <= 0.1,
                          _div(a) or f"adaptive keeps {deg(a['steady_state_error']):.3f} deg"))
    if scn.name == "disturbance" and a and lin:
        if scn.case == "torsional-bottom" and opn:
            r = _ratio(a["rms_y"], lin["rms_y"])
            out.append(_claim("Fig. 5: RMS(y) under V_d of (35), adaptive / linear-only", r,
                              "<= 0.25", r <= 0.25,
                              _div(a) or (_disturbance_mechanism(scn.case, r, 0.25)
                                          if math.isfinite(r) else "not measured")))
            r = _ratio(lin["rms_y"], opn["rms_y"])
            out.append(_claim("Fig. 5: RMS(y), linear-only / open loop", r, "< 1", r < 1,
                              _div(lin) or "the linear controller does not reduce it"))
        if scn.case == "torsional-middle":
            r = _ratio(lin["rms_y"], a["rms_y"])
            out.append(_claim("Fig. 8: RMS(y) under V_d of (35), linear-only / adaptive", r,
                              ">= 2", r >= 2,
                              _div(a) or f"the adaptive element reduces it {r:.2f}x, not 2x"))
    if scn.case.startswith("torsional"):
        out += _ablation(scn, a, frz)
    if key == ("cart-pendulum", "regulation"):
        xb, thb = _e("cart_x_bound"), math.radians(_e("cart_theta_bound"))
        if a:
            ok = a["window_complete"]
            why = (f"the augmented loop diverged at t = {a['divergence_time']:.3f} s, before the "
                   f"NN is switched off at {scn.gate_off:g} s") if not ok else ""
            out.append(_claim(f"Fig. 10: augmented, peak |x| [m] from t = {scn.settle:g} s to "
                              "NN off", a["peak_x"], f"<= {xb:g}", ok and a["peak_x"] <= xb,
                              why or f"peak |x| = {a['peak_x']:.3f} m"))
            out.append(_claim(f"Fig. 11: augmented, peak |theta| [deg] from t = {scn.settle:g} s"
                              " to NN off", deg(a["peak_theta"]), f"<= {deg(thb):g}",
                              ok and a["peak_theta"] <= thb,
                              why or f"peak |theta| = {deg(a['peak_theta']):.2f} deg"))
            t_div = a["divergence_time"]
            ok2 = a["diverged"] and t_div >= scn.gate_off
            out.append(_claim("Figs. 10-11: switching the NN off makes the loop unstable: "
                              "divergence time [s] (NN off at "
                              f"{scn.gate_off:g} s)", t_div,
                              f">= {scn.gate_off:g} (diverges after NN off)", ok2,
                              "the loop diverged before the NN was switched off" if a["diverged"]
                              else "the loop stays within its bounds after the NN is off"))
        if lin:
            out.append(_claim("text before eq. (47): the low-bandwidth LQG alone does not "
                              "stabilise the truth model: divergence time [s]",
                              lin["divergence_time"], "diverges within the horizon",
                              lin["diverged"], "the low-bandwidth loop stays within its bounds"))
        hb = mets.get("linear-high-bandwidth")
        hb_v = next((r.variant for r in scn.runs if r.key == "linear-high-bandwidth"), None)
        if hb:
            out.append(_claim("text before eq. (47): the high-bandwidth LQG alone stabilises "
                              "the truth model: peak |theta| [deg] after the transient",
                              deg(hb["peak_theta"]) if not hb["diverged"] else math.nan,
                              "no divergence over the horizon", not hb["diverged"],
                              _div(hb) + "; the high-bandwidth controller on the frictionless "
                              "linearised truth has an eigenvalue with real part "
                              f"{linear_truth_abscissa(scn.case, _design(scn.case, hb_v)):+.3g}"
                              " 1/s (stable on model (45)): the unmodelled rod inertia and "
                              "damping destabilise it"))
    if key == ("cart-pendulum", "square-wave") and a:
        thb = math.radians(_e("cart_theta_bound"))
        ok = a["window_complete"]
        out.append(_claim("Figs. 12-13: y_l tracked with bounded error, pendulum stabilised: "
                          "peak |theta| [deg] after the transient", deg(a["peak_theta"]),
                          f"<= {deg(thb):g} (the bound of Fig. 11) and no divergence",
                          ok and a["peak_theta"] <= thb,
                          _div(a) or f"peak |theta| = {deg(a['peak_theta']):.2f} deg"))
    return out


def scenario_text(sr: ScenarioResult, files: Mapping[str, Path] | None = None) -> str:
    """A short human-readable summary: metrics per run, the claims, the files written."""
    scn = sr.scenario
    lines = [f"{scn.case} / {scn.name} ({scn.figure}): {scn.description}"]
    for k, m in sr.metrics.items():
        shown = ", ".join(f"{n} = {v:.4g}" for n, v in m.items()
                          if isinstance(v, float) and math.isfinite(v))
        state = (f"diverged at t = {m['divergence_time']:.3f} s" if m["diverged"]
                 else "bounded")
        lines.append(f"  {k}: {state}; {shown}")
    for c in sr.claims:
        lines.append(f"  [{'pass' if c.passed else 'FAIL'}] {c.claim}: measured "
                     f"{c.measured:.4g}, required {c.required}"
                     + (f" ({c.reason})" if c.reason else ""))
    for k, f in (files or {}).items():
        lines.append(f"  wrote {f}")
    return "\n".join(lines)


def simulation_report(out: str | Path, *, progress: bool = True) -> tuple[list[str], dict]:
    """Run every scenario, save its files under ``out/sim/<case>/`` and describe it in Markdown.

    Returns the Markdown lines (figures relative to ``out``, the claims table with the reason
    of each failure) and a JSON-able summary ``{"passed", "total", "scenarios": [...]}``.
    """
    out = Path(out)
    scns = all_scenarios()
    md = ["## Simulation of the experiments (Figs. 4-13)", "",
          "Every scenario runs on the case's truth model (friction, flexible modes, mechanism) "
          f"as a sampled-data loop (controller at T = {_c('T') * 1e3:g} ms, RK4 with "
          f"{case_substeps('torsional-bottom')} (torsional) or {case_substeps('cart-pendulum')} "
          "(cart) sub-steps under zero-order hold). A run that leaves its "
          "bounds (cart past the track ends, |theta| > pi/2, a disk beyond one revolution, a "
          "non-finite value) is recorded as divergent at that time; the truth models are never "
          "changed per scenario. The controller reads the outputs through encoders quantised at "
          "the resolutions of CHOICES['simulation'] (cart 0.05 mm, pendulum 0.09 deg, disks "
          "2 pi/16000 rad); voltage limits and the other faults are in the fault tables below "
          "(adaug.paper.faults).",
          ""]
    rows, summary = [], []
    for i, scn in enumerate(scns, 1):
        if progress:
            print(f"[sim {i}/{len(scns)}] {scn.case} / {scn.name} ...", file=sys.stderr,
                  flush=True)
        t_start = time.perf_counter()
        sr = run_scenario(scn)
        files = sr.save(out / "sim" / scn.case)
        summary.append({**sr.to_json(), "seconds": time.perf_counter() - t_start})
        md += [f"### {scn.case} / {scn.name} ({scn.figure})", "", scn.description + ".", "",
               f"![{scn.case} {scn.name}]({files['figure'].relative_to(out).as_posix()})", ""]
        name, unit, scale = run_summary_metric(scn)
        md += [f"| run | outcome | {name} [{unit}] |", "|---|---|---|"]
        for k, m in sr.metrics.items():
            state = (f"diverged at t = {m['divergence_time']:.3f} s" if m["diverged"]
                     else "stays within its bounds")
            v = m.get(name, math.nan)
            md.append(f"| {k} | {state} | {v * scale:.4g} |" if math.isfinite(v) else
                      f"| {k} | {state} | - |")
        md.append("")
        rows += [(scn, c) for c in sr.claims]
    n_pass = sum(c.passed for _, c in rows)
    md += ["### Claims", "", f"{n_pass} of {len(rows)} claims reproduce (paper's claims and the "
           "NN ablations).", "",
           "| scenario | claim | measured | required | result | why not |",
           "|---|---|---|---|---|---|"]
    for scn, c in rows:
        meas = f"{c.measured:.4g}" if math.isfinite(c.measured) else "n/a"
        cells = [f"{scn.case} / {scn.name}", c.claim, meas, c.required,
                 "pass" if c.passed else "**fail**", c.reason]
        md.append("| " + " | ".join(x.replace("|", "\\|") for x in cells) + " |")
    kinds = {k: [c for _, c in rows if c.kind == k] for k in ("paper", "ablation")}
    counts = {f"{k}_{w}": (sum(c.passed for c in v) if w == "passed" else len(v))
              for k, v in kinds.items() for w in ("passed", "total")}
    return md + [""], {"passed": n_pass, "total": len(rows), **counts, "scenarios": summary}


def run_summary_metric(scn: Scenario) -> tuple[str, str, float]:
    """``(metric, unit, scale)`` that compares the runs of a scenario in the report: the
    settled RMS of ``y - y_l`` (deg for the disks, m for the cart), or RMS(y) under the
    disturbance (``y_l = 0`` there)."""
    if scn.case == "cart-pendulum":
        return ("rms_x_error", "m", 1.0) if scn.name == "regulation" else (
            "rms_error", "m", 1.0)
    key = "rms_y" if scn.name == "disturbance" else "rms_error"
    return key, "deg", math.degrees(1.0)
