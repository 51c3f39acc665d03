"""Synthesis: linear controller (7), reference model (8)-(15), P (16), error observers (21) and
(33)/(34), the NN (18)-(22), the optional u_dc (23)-(26), and the complete design.

Pipeline: :class:`LinearController` -> :class:`ReferenceModel` -> :func:`sample_reference`
(the digital implementation at ``T``) -> :func:`reduced_observer` / :func:`full_order_observer`
(designed in discrete time) -> :class:`NNSettings` -> :func:`lqg_compensator` ->
:func:`solve_lyapunov` -> :func:`augmented_design`. :func:`adaptation_edge` gives the largest
stable adaptation gain of the sampled loop with the NN linearised. (The paper's three designs
are :func:`adaug.paper.design_for_case`.)
"""

from adaug.synthesis.adaptive_loop import (
    AdaptationEdge,
    adaptation_edge,
    adaptive_loop_matrix,
    adaptive_loop_system,
)
from adaug.synthesis.compensator import (
    ErrorCompensator,
    LQGWeights,
    error_dynamics_matrix,
    lqg_compensator,
)
from adaug.synthesis.controller import LinearController
from adaug.synthesis.design import AugmentedDesign, augmented_design, error_coordinates
from adaug.synthesis.integral_baseline import IntegralBaseline, integral_baseline
from adaug.synthesis.lyapunov import LyapunovSolution, lyapunov_residual, solve_lyapunov
from adaug.synthesis.nn import (
    ControlSolution,
    NNSettings,
    eta,
    linearised_network,
    nn_output,
    sigmoid,
    sigmoid_derivative,
    solve_control,
    weight_derivatives,
)
from adaug.synthesis.observer import (
    ErrorObserver,
    PoleRegion,
    full_order_observer,
    lmi_observer_gain,
    reduced_observer,
)
from adaug.synthesis.poles import UnassignableSpectrumError, place, place_observer
from adaug.synthesis.reference_model import ReferenceModel, measurement_matrix
from adaug.synthesis.regression import (
    DisturbanceObserver,
    disturbance_observer,
    disturbance_observer_loop,
)
from adaug.synthesis.report import design_dict, design_text
from adaug.synthesis.sampled import SampledReference, sample_compensator, sample_reference, zoh

__all__ = [
    "AdaptationEdge", "AugmentedDesign", "ControlSolution", "DisturbanceObserver",
    "ErrorCompensator", "ErrorObserver", "IntegralBaseline", "LQGWeights", "LinearController",
    "LyapunovSolution", "NNSettings", "PoleRegion", "ReferenceModel", "SampledReference",
    "UnassignableSpectrumError", "adaptation_edge", "adaptive_loop_matrix", "adaptive_loop_system",
    "augmented_design", "design_dict", "design_text", "disturbance_observer",
    "disturbance_observer_loop", "error_coordinates", "error_dynamics_matrix", "eta",
    "full_order_observer", "integral_baseline", "linearised_network", "lmi_observer_gain",
    "lqg_compensator", "lyapunov_residual", "measurement_matrix", "nn_output", "place",
    "place_observer", "reduced_observer", "sample_compensator", "sample_reference", "sigmoid",
    "sigmoid_derivative", "solve_control", "solve_lyapunov", "weight_derivatives", "zoh",
]
