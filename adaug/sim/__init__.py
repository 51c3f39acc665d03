"""Simulation engine: SymPy -> CasADi, RK4 under zero-order hold, compiled sampled-data loops.

Pipeline: a :class:`~adaug.modeling.plant.SymbolicPlant` becomes a CasADi function
(:func:`plant_function`), a sample of it an RK4 flow (:func:`rk4_step`); with a discrete
controller (any CasADi function ``ctrl(c, y, y_c) -> (u, c_next, record)``) it forms a
:class:`ClosedLoop`, run by a :class:`Simulator` (its step compiled to C with a driver loop and
cached, :func:`native_loop`; CasADi's virtual machine without a compiler) into a
:class:`SimResult`. The paper's experiments are
:class:`Scenario` objects (:func:`get_scenario`, :func:`run_scenario`), checked as
:class:`Claim` numbers.
"""

from adaug.sim.compile import (
    CompilationError,
    cache_dir,
    compile_function,
    find_compiler,
    generate_c,
)
from adaug.sim.design_loop import case_substeps, design_simulator, simulate_design
from adaug.sim.integrator import rk4_step
from adaug.sim.loop import (
    ClosedLoop,
    Simulator,
    closed_loop,
    input_sequence_controller,
    plant_loop,
    simulate,
)
from adaug.sim.metrics import Claim
from adaug.sim.montecarlo import Campaign, monte_carlo, run_campaign
from adaug.sim.native import NativeLoop, NativeRun, native_loop
from adaug.sim.result import SimResult
from adaug.sim.scenarios import (
    Run,
    Scenario,
    ScenarioResult,
    all_scenarios,
    get_scenario,
    run_scenario,
    scenario_names,
)
from adaug.sim.sympy_casadi import output_function, plant_function, to_casadi

__all__ = [
    "Campaign",
    "Claim",
    "NativeLoop",
    "NativeRun",
    "ClosedLoop",
    "CompilationError",
    "Run",
    "Scenario",
    "ScenarioResult",
    "SimResult",
    "Simulator",
    "all_scenarios",
    "cache_dir",
    "case_substeps",
    "closed_loop",
    "compile_function",
    "design_simulator",
    "find_compiler",
    "generate_c",
    "get_scenario",
    "input_sequence_controller",
    "monte_carlo",
    "native_loop",
    "output_function",
    "plant_function",
    "plant_loop",
    "rk4_step",
    "run_campaign",
    "run_scenario",
    "scenario_names",
    "simulate",
    "simulate_design",
    "to_casadi",
]
