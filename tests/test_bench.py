"""The bench of nonlinear plant files (``examples/bench``, issue 23).

For every bench file: the setup loads through the plant-file loader, its design uses the
toolkit's default network (no per-plant tuning), every required check of ``verify_design``
holds over its region, its reference model is a sensible one, and the linear controller alone
neither diverges nor stays near the reference model on either scenario: on the plant without
its nonlinearity (``linear_plant()``, the physics the design's model is) it follows the
reference model to rounding, on the plant itself the "wide" scenario leaves a model-following
error of at least :data:`MATTERS` of the command's amplitude. So the error the adaptive
element has to remove is the nonlinearity's, and it is not small.
"""

import importlib.util
import sys
from pathlib import Path

import control
import numpy as np
import pytest

from adaug import NNSettings
from adaug.plant_file import load_setup
from adaug.sim import simulate_design

BENCH = Path(__file__).resolve().parents[1] / "examples" / "bench"
FILES = sorted(p.stem for p in BENCH.glob("*.py") if p.stem != "table")

#: the least RMS(y - y_l) of the linear run on "wide", as a fraction of max |y_c|
MATTERS = 0.02
#: the largest RMS(y - y_l) of the linear run on "wide" on the plant without its nonlinearity,
#: as a fraction of the same on the plant (the model is that plant's exact linearisation)
EXACT = 1e-6
#: the reference model's step response: largest overshoot, and no undershoot below -UNDERSHOOT
OVERSHOOT, UNDERSHOOT = 0.15, 0.01
#: the longest scenario, s (a run costs well under a second compiled)
LONGEST = 40.0
#: the network every bench file uses: the toolkit's defaults, no per-plant tuning
DEFAULT_NN = NNSettings(n_hidden=8, n_u=2, n_y=3)


def _module(name: str):
    spec = importlib.util.spec_from_file_location(f"bench_{name}", BENCH / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _table():
    sys.path.insert(0, str(BENCH))
    try:
        return _module("table")
    finally:
        sys.path.remove(str(BENCH))


def _error(res) -> np.ndarray:
    n = len(res.t)
    return (np.asarray(res["y"]).reshape(n, -1)[:, 0]
            - np.asarray(res["y_l"]).reshape(n, -1)[:, 0])


def _amplitude(kw: dict, t: np.ndarray) -> float:
    yc = kw["y_c"](t) if callable(kw["y_c"]) else np.broadcast_to(kw["y_c"], t.shape)
    return float(np.max(np.abs(yc)))


def test_the_bench_has_the_five_kinds_and_the_table_lists_them():
    assert len(FILES) >= 5
    assert set(_table().PLANTS) == set(FILES)


@pytest.mark.slow  # designs, verifies and runs each bench plant: seconds each
@pytest.mark.parametrize("name", FILES)
def test_bench_plant(name):
    setup = load_setup(f"{BENCH / name}.py:setup")
    design, plant = setup.design, setup.plant
    assert design.nn == DEFAULT_NN
    assert {"wide", "load"} <= set(setup.scenarios)
    assert plant.disturbances, "the load scenario needs a disturbance input"

    checks = setup.verify()
    assert checks.all_required_hold, [c.name for c in checks.failed]

    ref = design.reference
    step = control.step_response(
        control.ss(ref.Abar, ref.bbar_r.reshape(-1, 1), ref.cbar_y.reshape(1, -1), 0),
        np.linspace(0.0, 10.0, 20001))
    y = np.asarray(np.squeeze(step.outputs), dtype=float)
    assert abs(y[-1] - 1.0) < 1e-3
    assert y.max() <= 1.0 + OVERSHOOT and y.min() >= -UNDERSHOOT

    rms, amp = {}, {}
    for scenario in ("wide", "load"):
        kw = setup.scenario(scenario)
        assert kw["t_final"] <= LONGEST
        res = simulate_design(design, plant, mode="linear", **kw)
        assert not res.diverged, (scenario, res.metadata.get("divergence_signal"))
        e = _error(res)
        amp[scenario] = _amplitude(kw, np.asarray(res.t))
        rms[scenario] = float(np.sqrt(np.mean(e ** 2)))
        # bounded: the model-following error stays below twice the command's amplitude
        assert np.all(np.isfinite(e)) and np.abs(e).max() < 2.0 * amp[scenario], scenario
    assert rms["wide"] >= MATTERS * amp["wide"], (rms, amp)
    assert rms["load"] > 0.0
    wide = setup.scenario("wide")

    # the same run on the plant without its nonlinearity follows the reference model
    linear = _module(name).linear_plant()
    res = simulate_design(design, linear, mode="linear", **wide)
    assert not res.diverged
    assert float(np.sqrt(np.mean(_error(res) ** 2))) <= EXACT * rms["wide"]


def test_table_text_marks_diverged_runs_and_gives_ratios_to_adaptive():
    table = _table()
    ok = {"rms_error": 0.2, "settled": 0.1, "settled_key": "rms_error_second_half",
          "diverged": False}
    rows = [{"plant": "p", "scenario": "wide", "unit": "rad", "amplitude": 1.0, "seconds": 0.0,
             "modes": ["linear", "nn-frozen", "adaptive"],
             "metrics": {"linear": ok | {"ratio": 4.0},
                         "nn-frozen": {"diverged": True, "divergence_time": 1.5,
                                       "rms_error": float("nan"), "settled": float("nan"),
                                       "settled_key": "rms_error_second_half",
                                       "ratio": float("nan")},
                         "adaptive": ok | {"rms_error": 0.05, "ratio": 1.0}}}]
    line = table.text(rows).splitlines()[3]
    assert "DIVERGED t=1.5s" in line and "4.00" in line and "0.05" in line
