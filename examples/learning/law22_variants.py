"""Law (22) with its settings changed, on one bench scenario: the rows of docs/learning.md.

Each variant is the bench file's design with ``NNSettings`` fields replaced
(``dataclasses.replace``; ``P`` and the observer unchanged), run in the modes nn-linearised
and adaptive. Run ``python examples/learning/law22_variants.py`` (hardening spring, "wide"), or
give a bench stem and a scenario.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from adaug.plant_file import load_setup
from adaug.sim import ablation

HERE = Path(__file__).resolve().parents[1] / "bench"

#: name -> NNSettings fields replaced (the hardening spring's operating range: 15 mm, 2.5 A)
VARIANTS = {
    "as designed": {},
    "eta scaled": {"u_scale": 2.5, "y_scale": (0.015,)},
    "scaled, N_0 spread 1": {"u_scale": 2.5, "y_scale": (0.015,), "init_scale": 1.0},
    "scaled, spread 1, leak to N_0": {"u_scale": 2.5, "y_scale": (0.015,), "init_scale": 1.0,
                                      "leak": "initial"},
    "scaled, spread 2, leak to N_0": {"u_scale": 2.5, "y_scale": (0.015,), "init_scale": 2.0,
                                      "leak": "initial"},
    "as designed, Gamma_N 100": {"gamma_N": 100.0},
    "scaled, spread 1, leak to N_0, Gamma_N 1000": {
        "u_scale": 2.5, "y_scale": (0.015,), "init_scale": 1.0, "leak": "initial",
        "gamma_N": 1000.0},
}


def main(plant: str = "hardening_spring", scenario: str = "wide") -> None:
    st = load_setup(f"{HERE / (plant + '.py')}:setup")
    sc = st.scenario(scenario)
    for name, kw in VARIANTS.items():
        d = dataclasses.replace(st.design, nn=dataclasses.replace(st.design.nn, **kw))
        ab = ablation(d, st.plant, modes=("nn-linearised", "adaptive"), **sc)
        cells = [f"DIVERGED at {v['divergence_time']:.3g} s" if v["diverged"]
                 else f"{v['rms_error']:.3g}" for v in ab.metrics.values()]
        print(f"{name:45s} nn-linearised {cells[0]:>10s}  adaptive {cells[1]:>10s}",
              flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
