"""adaug: adaptive output-feedback augmentation of linear controllers.

The pipeline reads top to bottom: :mod:`adaug.modeling` (SymPy plants, relative degree, normal
form, uncertainties) -> :mod:`adaug.synthesis` (linear controller, reference model, sampled
observer, NN, the design) -> :mod:`adaug.verify` (certificates, assumptions) and
:mod:`adaug.sim` (compiled closed loops, Monte-Carlo) -> :mod:`adaug.export` (FMUs, C code).
:mod:`adaug.paper` holds the paper's three cases, built with the same calls.

The main names of that workflow are importable from ``adaug`` itself::

    from adaug import (from_mechanical, normal_form, LinearNormalForm, LinearController,
                       NNSettings, augmented_design, verify_design, simulate_design,
                       monte_carlo, export_fmu)

(they are loaded on first use, so ``import adaug`` stays light).
"""

import importlib

__version__ = "0.1.0"

#: public name -> the subpackage that defines it
_EXPORTS = {
    # modeling
    "SymbolicPlant": "modeling", "Parameter": "modeling", "ParameterSet": "modeling",
    "from_mechanical": "modeling", "relative_degree": "modeling", "normal_form": "modeling",
    "linearize": "modeling", "LinearSystem": "modeling", "LinearNormalForm": "modeling",
    "rigid_body_model": "modeling", "uncertainties": "modeling",
    # synthesis
    "LinearController": "synthesis", "NNSettings": "synthesis", "LQGWeights": "synthesis",
    "PoleRegion": "synthesis", "AugmentedDesign": "synthesis",
    "augmented_design": "synthesis", "adaptation_edge": "synthesis",
    # verify
    "verify_design": "verify", "design_checks": "verify", "Verification": "verify",
    "CheckResult": "verify",
    # sim
    "simulate_design": "sim", "monte_carlo": "sim", "SimResult": "sim",
    "Simulator": "sim", "Campaign": "sim",
    # export
    "export_fmu": "export", "controller_code": "export",
    # your own plant for the command line
    "PlantSetup": "plant_file",
    # the paper
    "get_case": "paper", "design_for_case": "paper", "get_scenario": "paper",
    "run_scenario": "paper", "verify_case": "paper",
}


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f"adaug.{_EXPORTS[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'adaug' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


__all__ = ["__version__", *_EXPORTS]
