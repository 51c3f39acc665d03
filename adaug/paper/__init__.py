"""Everything that is the paper's: its numbers, plants, designs, experiments and claims.

* :mod:`~adaug.paper.parameters` -- **the one table**: every number the paper prints
  (``STATED``), every value derived from them, every choice it leaves open (``CHOICES``,
  ``DECISIONS``), each with its source;
* :mod:`~adaug.paper.cases` -- the three plants (3-disk torsional pendulum, bottom and middle
  disk; cart inverted pendulum) with their models, normal forms and uncertainties;
* :mod:`~adaug.paper.designs` -- the three designs (:func:`design_for_case`);
* :mod:`~adaug.paper.experiments`, :mod:`~adaug.paper.scenarios` -- the experiments of
  Figs. 4-13 and their claims (:func:`run_scenario`);
* :mod:`~adaug.paper.faults`, :mod:`~adaug.paper.campaigns` -- fault tables and Monte-Carlo
  campaigns of those experiments;
* :mod:`~adaug.paper.audit` -- every stated number derived again (:func:`paper_check`);
* :mod:`~adaug.paper.verify` -- :func:`verify_case`; :mod:`~adaug.paper.reproduction` -- the
  report of ``adaug reproduce``.

Nothing in ``adaug.modeling``, ``adaug.synthesis``, ``adaug.verify``, ``adaug.sim`` or
``adaug.export`` imports this package.
"""

import importlib

#: the built-in cases (:func:`get_case`; spelled here so that the CLI's parser needs no SymPy)
CASE_NAMES: tuple[str, ...] = ("torsional-bottom", "torsional-middle", "cart-pendulum")

# The tables below are defined elsewhere; these annotations carry their documentation (Sphinx
# reads the ``#:`` comments of this module for the names it documents here).

#: Every number the paper prints for its plants and experiments, as printed:
#: ``STATED[group][name]`` is a ``Stated(value, unit, where)`` (:mod:`adaug.paper.parameters`).
STATED: dict

#: Every choice the paper leaves open, with its reason: ``CHOICES[group][name]`` is a
#: ``Choice(value, unit, reason)``, groups ``torsional``, ``cart``, ``verification`` and
#: ``simulation`` (:mod:`adaug.paper.parameters`).
CHOICES: dict

#: The parameter decisions: where the paper's numbers are not used as printed (or are not
#: given), what is used instead and why; each a dict with ``"id"``, ``"stated"``, ``"used"``
#: and ``"why"`` (:mod:`adaug.paper.parameters`).
DECISIONS: tuple

#: Every design number of the three designs with its unit and source:
#: ``DESIGN_NUMBERS[case][name]`` is a :class:`DesignNumber` (:mod:`adaug.paper.designs`).
DESIGN_NUMBERS: dict

#: names loaded on first use, so that ``import adaug.paper`` (the CLI's case list and every
#: verb's ``--help``) imports neither NumPy nor SymPy, python-control, CasADi, cvxpy and
#: matplotlib
_LAZY = {
    "CHOICES": "parameters", "DECISIONS": "parameters", "STATED": "parameters",
    "identify_torsional": "parameters",
    "ModelingCase": "cases", "case_substeps": "cases", "get_case": "cases",
    "DESIGN_NUMBERS": "designs", "DesignNumber": "designs", "LINEAR_PHYSICS": "designs",
    "design_for_case": "designs", "design_report": "designs",
    "Run": "experiments", "Scenario": "experiments", "all_scenarios": "experiments",
    "get_scenario": "experiments", "scenario_names": "experiments",
    "ExperimentClaim": "scenarios", "ScenarioResult": "scenarios", "run_scenario": "scenarios",
    "run_metrics": "scenarios", "simulation_report": "scenarios",
    "plot_scenario": "plots", "scenario_figure": "plots",
    "Fault": "faults", "fault_table": "faults", "simulate_faults": "faults",
    "simulate_faults_group": "faults",
    "encoder_quanta": "faults",
    "run_campaign": "campaigns",
    "AuditClaim": "audit", "paper_check": "audit",
    "verify_case": "verify",
    "reproduce": "reproduction",
    "export_case_fmu": "exports", "case_controller_code": "exports", "case_loop": "exports",
    "case_fmu_model": "exports",
    "derive": "derivation",
}


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(f"adaug.paper.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'adaug.paper' has no attribute {name!r}")


__all__ = ["CASE_NAMES", *_LAZY]
