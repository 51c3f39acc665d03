"""Verification: rigorous bounds, re-checked certificates and the paper's assumptions.

* :mod:`~adaug.verify.interval` -- arb-ball enclosures and branch-and-bound maxima;
* :mod:`~adaug.verify.lyapunov` -- Lyapunov certificates (16), Hurwitz / Schur /
  observability tests, the bounded-real ``gamma_1``;
* :mod:`~adaug.verify.spectrum` -- rigorous eigenvalue enclosures (ball arithmetic);
* :mod:`~adaug.verify.design_checks` -- the checks of a design, among them the sampled
  adaptive loop with the NN linearised;
* :mod:`~adaug.verify.assumptions` -- Assumption 1, condition (17), Assumption 3.

Every check returns a :class:`CheckResult`; solver answers are re-checked, never trusted.
"""

from adaug.verify.assumptions import (
    assumption1,
    assumption2,
    assumption3,
    condition17,
    contraction_multi_input,
    contraction_over_box,
    in_original_coordinates,
    minimum_phase,
    unmatched_bound,
)
from adaug.verify.design_checks import (
    Verification,
    design_checks,
    gamma1_tolerance,
    reference_step,
    relative_degree_on_region,
    sampled_adaptive_loop,
    tracks_command,
    verify_design,
)
from adaug.verify.interval import Bound, compile_enclosure, enclose, maximize, minimize
from adaug.verify.lyapunov import (
    Gamma1Result,
    LyapunovSolutions,
    check_lyapunov_certificate,
    common_lyapunov,
    hinf_norm,
    hurwitz,
    lyapunov_lmi,
    max_gamma1_bounded_real,
    observable,
    schur,
)
from adaug.verify.result import CheckResult
from adaug.verify.spectrum import SpectrumEnclosure, enclose_eigenvalues
from adaug.verify.ultimate import reference_state_gain, ultimate_bound

__all__ = [
    "Bound", "CheckResult", "Gamma1Result", "LyapunovSolutions", "SpectrumEnclosure",
    "Verification", "assumption1", "assumption2", "assumption3", "check_lyapunov_certificate",
    "common_lyapunov", "compile_enclosure", "condition17", "contraction_multi_input",
    "contraction_over_box", "design_checks", "enclose", "enclose_eigenvalues",
    "gamma1_tolerance", "hinf_norm", "hurwitz", "in_original_coordinates", "lyapunov_lmi",
    "max_gamma1_bounded_real", "maximize", "minimize", "minimum_phase", "observable",
    "reference_state_gain", "reference_step", "relative_degree_on_region",
    "sampled_adaptive_loop", "schur", "tracks_command", "ultimate_bound", "unmatched_bound",
    "verify_design",
]
