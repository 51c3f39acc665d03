"""FMUs and C code of the paper's built-in cases (``adaug export-fmu CASE``, ``adaug codegen
CASE``): the design of :func:`~adaug.paper.design_for_case` on the case's truth model, with the
case's RK4 sub-steps."""

from __future__ import annotations

import os

from adaug.export.c_code import ControllerCode, controller_code
from adaug.export.fmu import FmuExport, FmuModel, export_fmu, fmu_model
from adaug.paper.cases import case_substeps, get_case
from adaug.paper.designs import design_for_case
from adaug.paper.faults import encoder_quanta
from adaug.paper.parameters import CHOICES
from adaug.paper.scenarios import get_scenario, scenario_names
from adaug.sim.design_loop import design_closed_loop


def case_fmu_model(case: str, what: str = "closed-loop") -> FmuModel:
    """:func:`adaug.export.fmu_model` of a built-in case: the model an FMU of it is built from.

    Parameters
    ----------
    case : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`), with its default design.
    what : {"closed-loop", "controller"}, default "closed-loop"
        The sampled closed loop (the truth plant with the controller) or the controller
        alone.

    Returns
    -------
    FmuModel
        The FMU before any C is generated, named ``case``, with the case's RK4 sub-steps.

    Raises
    ------
    UnknownNameError
        An unknown case or kind.
    """
    return fmu_model(design_for_case(case), get_case(case).truth, what, name=case,
                     substeps=case_substeps(case), **_run_defaults(case))


def export_case_fmu(case: str, path: str | os.PathLike, *, what: str = "closed-loop",
                    fmi: int = 2, compiler: str | None = None) -> FmuExport:
    """:func:`adaug.export.export_fmu` of a built-in case (``adaug export-fmu CASE``).

    Parameters
    ----------
    case : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`), with its default design on its
        truth model.
    path : str or os.PathLike
        The ``.fmu`` file to write (atomically).
    what : {"closed-loop", "controller"}, default "closed-loop"
        The sampled closed loop or the controller alone.
    fmi : {2, 3}, default 2
        The FMI version (Co-Simulation).
    compiler : str, optional
        C compiler command (default ``$CC``, gcc, cc).

    Returns
    -------
    FmuExport
        The written FMU: path, identifier, size and variables.

    Raises
    ------
    UnknownNameError
        An unknown case or kind.
    ExportError
        An unsupported FMI version, or a path that does not end in ``.fmu``.
    CompilationError
        No compiler, or it failed.
    """
    return export_fmu(design_for_case(case), path, plant=get_case(case).truth, what=what,
                      fmi=fmi, compiler=compiler, name=case, substeps=case_substeps(case),
                      **_run_defaults(case))


def _run_defaults(case: str) -> dict:
    """The start values of a case's closed-loop FMU that make it the loop of ``adaug run``:
    the encoders at their stated resolutions (one quantum, as the runs read them) and the
    scenarios' initial state."""
    x0 = {tuple(get_scenario(case, n).x0) for n in scenario_names(case)}
    if len(x0) != 1:  # every scenario of a case starts from one state (checked, not assumed)
        raise AssertionError(f"the scenarios of {case} start from different states: {x0}")
    q = CHOICES["simulation"]["fault_quantisation"].value * encoder_quanta(case)
    return {"quanta": q, "x0": next(iter(x0))}


def case_controller_code(case: str) -> ControllerCode:
    """:func:`adaug.export.controller_code` of a built-in case (``adaug codegen CASE``).

    Parameters
    ----------
    case : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`), with its default design.

    Returns
    -------
    ControllerCode
        The C code of the sampled adaptive controller, named ``case``.

    Raises
    ------
    UnknownNameError
        An unknown case.
    """
    return controller_code(design_for_case(case), get_case(case).truth, name=case)


def case_loop(case: str):
    """The sampled closed loop of a built-in case as its FMUs run it.

    The truth plant, the case's RK4 sub-steps and the adaptive controller with its tunable
    parameters (:func:`adaug.sim.design_loop.design_closed_loop` with ``tunable=True``).

    Parameters
    ----------
    case : str
        The built-in case (:data:`adaug.paper.CASE_NAMES`), with its default design.

    Returns
    -------
    sc : SampledController
        The sampled controller (its state layout and initial state).
    loop : ClosedLoop
        The closed loop (:func:`adaug.sim.plant_loop`).

    Raises
    ------
    UnknownNameError
        An unknown case.
    """
    return design_closed_loop(design_for_case(case), get_case(case).truth, "adaptive",
                              tunable=True, substeps=case_substeps(case))
