"""``adaug verify CASE``: every check of a built-in design, a thin wrapper of
:func:`adaug.verify.verify_design` with the case's plant, region and assumed constants."""

from __future__ import annotations

import numpy as np

from adaug.paper.cases import get_case
from adaug.paper.designs import LINEAR_PHYSICS, design_for_case
from adaug.paper.experiments import scenario_names
from adaug.paper.parameters import CHOICES, STATED
from adaug.paper.scenarios import get_scenario
from adaug.sim.truth_check import start_truth_edge_check
from adaug.verify.design_checks import Verification, verify_design


def scenario_runs(name: str) -> dict[str, dict]:
    """The case's experiments as keyword arguments of :func:`adaug.sim.simulate_design` on its
    truth model (outputs exact, no encoders): command, disturbance, initial state, start
    time, the scenario's bounds, and a horizon that ends where the adaptive element is
    switched off (the cart's regulation: the claim there is that it then falls).

    Parameters
    ----------
    name : str
        The built-in case.

    Returns
    -------
    dict of str to dict
        By scenario name.
    """
    runs = {}
    for s in scenario_names(name):
        scn = get_scenario(name, s)
        end = scn.t_final if scn.gate_off is None else scn.gate_off - 1e-9
        runs[s] = {"y_c": scn.command, "d": scn.disturbance, "x0": np.asarray(scn.x0),
                   "t0": scn.t0, "t_final": end, "bounds": dict(scn.bounds)}
    return runs


def verify_case(name: str, design=None, *, simulate: bool = True) -> Verification:
    """Every check of a built-in case's design: ``adaug verify CASE``.

    :func:`~adaug.verify.verify_design` of the case's design with its uncertainties (5), (6)
    and region ``Omega`` (Assumptions 1-3, condition (17), the relative degree on
    ``Omega``), the sampled adaptive loop on the linear physics too, and the ultimate bound
    with the constants of ``CHOICES["verification"]`` and the largest command of the
    experiments.

    Parameters
    ----------
    name : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`).
    design : AugmentedDesign, optional
        Another design for that plant (a variant, a redesign); default
        :func:`~adaug.paper.design_for_case` of ``name``.
    simulate : bool, default True
        Also run the case's experiments (:func:`scenario_runs`) on the truth model at 1, 1.5
        and 2 times the design's adaptation gain (:func:`adaug.sim.truth_check.
        truth_edge_check`, required): a design whose own experiment diverges does not verify.

    Returns
    -------
    Verification
        Each check with whether it is required; ``all_required_hold`` is the verdict.

    Raises
    ------
    UnknownNameError
        An unknown case.

    Examples
    --------
    The bottom disk: ``Abar`` of (9) is Hurwitz (by design, text after eq. (10)); condition
    (17) of Assumption 2, ``|dh/du| / 2 < |b|``, fails on the paper's own numbers:
    ``dh/du = K_a = 40.46`` of (28) against ``b = 13.49`` of (31), a margin of
    ``13.49 - 40.46 / 2 = -6.74``.

    >>> from adaug.paper import verify_case
    >>> checks = verify_case("torsional-bottom").by_name()
    >>> checks["Abar Hurwitz (9)"].status
    'holds'
    >>> a2 = checks["assumption 2 (condition (17))"]
    >>> a2.status, round(a2.margin, 2)
    ('violated', -6.74)
    >>> round(checks["relative degree r = 2 on Omega"].numbers["dh_du"], 2)
    40.46
    """
    case = get_case(name)
    design = design_for_case(name) if design is None else design
    # the simulated runs go on in other threads (the compiled loops release the GIL) while
    # this one derives the uncertainties and runs the symbolic checks
    pending = start_truth_edge_check(design, case.truth, scenario_runs(name)) if simulate \
        else None
    ver, exp = CHOICES["verification"], STATED["experiments"]
    y_c_max = (exp["cart_square_amplitude"].value if name == "cart-pendulum"
               else np.deg2rad(exp["torsional_square_amplitude"].value))
    res = verify_design(design, uncertainties=case.uncertainties, region=case.region,
                        plants={LINEAR_PHYSICS: case.physics_linear},
                        ultimate={"M_bar": ver["M_bar"].value, "eps_star": ver["eps_star"].value,
                                  "y_c_max": float(y_c_max)},
                        name=design.name)
    if pending is None:
        return res
    return Verification(res.name, res.checks + (pending.result(),), res.required + (True,))
