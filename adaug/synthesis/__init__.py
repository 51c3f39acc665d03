"""Synthesis: linear controller (7), reference model (8)-(15), P (16), error observers (21) and
(33)/(34), the NN (18)-(22), the optional u_dc (23)-(26), and the complete design.

Pipeline: :class:`LinearController` -> :class:`ReferenceModel` -> :func:`solve_lyapunov` ->
:func:`reduced_observer` / :func:`full_order_observer` -> :class:`NNSettings` ->
:func:`lqg_compensator` -> :func:`augmented_design` (a user's plant) or
:func:`design_for_case` (the paper's three).
"""

from adaug.synthesis.adaptation import adaptation_dc_gain, sign_preserving_weight
from adaug.synthesis.cases import DESIGN_NUMBERS, DesignNumber
from adaug.synthesis.compensator import (
    ErrorCompensator,
    LQGWeights,
    error_dynamics_matrix,
    lqg_compensator,
)
from adaug.synthesis.controller import LinearController
from adaug.synthesis.design import AugmentedDesign, augmented_design, design_for_case
from adaug.synthesis.lyapunov import LyapunovSolution, lyapunov_residual, solve_lyapunov
from adaug.synthesis.nn import (
    ControlSolution,
    NNSettings,
    eta,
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
from adaug.synthesis.poles import UnassignableSpectrumError
from adaug.synthesis.reference_model import ReferenceModel, measurement_matrix
from adaug.synthesis.report import design_dict, design_report, design_text

__all__ = [
    "DESIGN_NUMBERS", "AugmentedDesign", "ControlSolution", "DesignNumber", "ErrorCompensator",
    "ErrorObserver", "LQGWeights", "LinearController", "LyapunovSolution", "NNSettings",
    "PoleRegion", "ReferenceModel", "UnassignableSpectrumError", "adaptation_dc_gain",
    "augmented_design", "design_dict", "design_for_case", "design_report", "design_text",
    "error_dynamics_matrix", "eta", "full_order_observer", "lmi_observer_gain",
    "lqg_compensator", "lyapunov_residual", "measurement_matrix", "nn_output",
    "reduced_observer", "sigmoid", "sigmoid_derivative", "sign_preserving_weight",
    "solve_control", "solve_lyapunov", "weight_derivatives",
]
