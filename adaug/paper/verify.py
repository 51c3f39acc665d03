"""``adaug verify CASE``: every check of a built-in design, a thin wrapper of
:func:`adaug.verify.verify_design` with the case's plant, region and assumed constants."""

from __future__ import annotations

import numpy as np

from adaug.paper.cases import get_case
from adaug.paper.designs import LINEAR_PHYSICS, design_for_case
from adaug.paper.parameters import CHOICES, STATED
from adaug.verify.design_checks import Verification, verify_design


def verify_case(name: str, design=None) -> Verification:
    """:func:`~adaug.verify.verify_design` of the built-in design of ``name`` (or of another
    ``design`` for that plant): its uncertainties and region ``Omega``, the sampled adaptive
    loop on the linear physics too, and the ultimate bound with ``CHOICES["verification"]``."""
    case = get_case(name)
    design = design_for_case(name) if design is None else design
    ver, exp = CHOICES["verification"], STATED["experiments"]
    y_c_max = (exp["cart_square_amplitude"].value if name == "cart-pendulum"
               else np.deg2rad(exp["torsional_square_amplitude"].value))
    return verify_design(design, uncertainties=case.uncertainties, region=case.region,
                         plants={LINEAR_PHYSICS: case.physics_linear},
                         ultimate={"M_bar": ver["M_bar"].value, "eps_star": ver["eps_star"].value,
                                   "y_c_max": float(y_c_max)},
                         name=design.name)
