"""The paper's three cases (torsional bottom and middle disk, cart pendulum)."""

from adaug.modeling.cases.parameters import (
    CHOICES,
    DECISIONS,
    STATED,
    identify_torsional,
)
from adaug.modeling.cases.registry import CASE_NAMES, ModelingCase, get_case

__all__ = ["CASE_NAMES", "CHOICES", "DECISIONS", "STATED", "ModelingCase", "get_case",
           "identify_torsional"]
