"""Modeling: symbolic plants, relative degree, normal form, linear models, uncertainties.

Pipeline: :class:`SymbolicPlant` (or :func:`from_mechanical`) -> :func:`relative_degree` ->
:func:`normal_form` -> :class:`LinearNormalForm` (eq. (3)) -> :func:`uncertainties`
(eqs. (5), (6)); :func:`linearize` and transfer functions for python-control.
"""

from adaug.modeling.friction import coulomb, stribeck, tooth_ripple
from adaug.modeling.linear import LinearSystem, balanced, linearize, symbolic_linearization
from adaug.modeling.linear_normal_form import LinearNormalForm, linear_coefficients
from adaug.modeling.mechanical import from_mechanical
from adaug.modeling.normal_form import NormalForm, construct_internal_coordinates, normal_form
from adaug.modeling.parameters import Parameter, ParameterSet
from adaug.modeling.plant import MechanicalStructure, SymbolicPlant
from adaug.modeling.relative_degree import RelativeDegree, relative_degree
from adaug.modeling.report import derivation_dict, derivation_text
from adaug.modeling.transfer import (
    Factors,
    factor,
    from_factors,
    low_frequency_gain,
    rigid_body_model,
)
from adaug.modeling.uncertainty import Uncertainties, uncertainties

__all__ = [
    "Factors", "LinearNormalForm", "LinearSystem", "MechanicalStructure", "NormalForm",
    "Parameter", "ParameterSet", "RelativeDegree", "SymbolicPlant", "Uncertainties",
    "balanced", "construct_internal_coordinates", "coulomb", "derivation_dict",
    "derivation_text", "factor", "from_factors",
    "from_mechanical",
    "linear_coefficients", "linearize", "low_frequency_gain", "normal_form", "relative_degree",
    "rigid_body_model", "stribeck", "symbolic_linearization", "tooth_ripple", "uncertainties",
]
