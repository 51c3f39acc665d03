"""Simulation engine: SymPy -> CasADi, RK4 under zero-order hold, compiled sampled-data loops.

Pipeline: a :class:`~adaug.modeling.plant.SymbolicPlant` becomes a CasADi function
(:func:`plant_function`), a sample of it an RK4 flow (:func:`rk4_step`); with a discrete
controller (any CasADi function ``ctrl(c, y, y_c) -> (u, c_next, record)``; the augmented
controller of a design is :func:`sampled_controller` and :func:`controller_function`) it forms
a :class:`ClosedLoop`, run by a :class:`Simulator` (its step compiled to C with a driver loop
and cached, :func:`native_loop`; CasADi's virtual machine without a compiler) into a
:class:`SimResult`. :func:`simulate_design` runs a design on a plant; :func:`monte_carlo`
runs it on many perturbed plants (sensors and actuator faults: :mod:`adaug.sim.sensors`);
:func:`ablation` runs it once per controller mode (linear alone, NN frozen, adaptive).
Campaigns run their runs W at a time in the CPU's SIMD lanes (:func:`lane_loop`, C over
vector types generated from the same CasADi step; W = 8 with AVX-512, 4 with AVX2,
:func:`lane_width`; :meth:`Simulator.run_group`).
The paper's experiments are :mod:`adaug.paper`.
"""

from adaug.sim.ablation import COMPARED_MODES, Ablation, ablation
from adaug.sim.augmented import (
    MODES,
    SampledController,
    controller_function,
    sampled_controller,
)
from adaug.sim.bounds import (
    DIVERGENCE_BOUND_FACTOR,
    DivergenceBounds,
    check_bounds,
    region_bounds,
)
from adaug.sim.compile import (
    CompilationError,
    cache_dir,
    compile_function,
    find_compiler,
    generate_c,
)
from adaug.sim.design_loop import (
    DEFAULT_SUBSTEPS,
    design_closed_loop,
    design_simulator,
    divergence_bounds,
    linear_response_peak,
    simulate_design,
)
from adaug.sim.integrator import rk4_flow, rk4_step
from adaug.sim.lanes import LaneLoop, best_width, lane_loop, lane_width
from adaug.sim.loop import (
    DIVERGENCE_FACTOR,
    ClosedLoop,
    Simulator,
    closed_loop,
    default_bounds,
    input_sequence_controller,
    plant_loop,
)
from adaug.sim.montecarlo import (
    Campaign,
    Spread,
    design_metrics,
    monte_carlo,
    parquet_available,
    parse_spec,
    parse_spread,
)
from adaug.sim.native import NativeLoop, NativeRun, native_loop
from adaug.sim.result import SimResult
from adaug.sim.sensors import (
    design_gains,
    fault_controller,
    fault_inputs,
    fault_loop,
    fault_state,
)
from adaug.sim.signals import pulse, staircase
from adaug.sim.sympy_casadi import output_function, plant_function, to_casadi

__all__ = [
    "Ablation", "COMPARED_MODES", "Campaign", "ClosedLoop", "CompilationError", "DEFAULT_SUBSTEPS",
    "DIVERGENCE_BOUND_FACTOR", "DIVERGENCE_FACTOR", "DivergenceBounds", "LaneLoop", "MODES",
    "NativeLoop", "NativeRun", "SampledController", "SimResult", "Simulator", "Spread", "ablation",
    "best_width", "cache_dir", "check_bounds", "closed_loop", "compile_function",
    "controller_function", "default_bounds", "design_closed_loop", "design_gains",
    "design_metrics", "design_simulator", "divergence_bounds", "fault_controller", "fault_inputs",
    "fault_loop", "fault_state", "find_compiler", "generate_c", "input_sequence_controller",
    "lane_loop", "lane_width", "linear_response_peak", "monte_carlo", "native_loop",
    "output_function", "parquet_available", "parse_spec", "parse_spread", "plant_function",
    "plant_loop", "pulse", "region_bounds", "rk4_flow", "rk4_step", "sampled_controller",
    "simulate_design", "staircase", "to_casadi",
]
