"""FMUs and C code of the paper's built-in cases (``adaug export-fmu CASE``, ``adaug codegen
CASE``): the design of :func:`~adaug.paper.design_for_case` on the case's truth model, with the
case's RK4 sub-steps."""

from __future__ import annotations

import os

from adaug.export.c_code import ControllerCode, controller_code
from adaug.export.fmu import FmuExport, FmuModel, export_fmu, fmu_model
from adaug.paper.cases import case_substeps, get_case
from adaug.paper.designs import design_for_case
from adaug.sim.design_loop import design_closed_loop


def case_fmu_model(case: str, what: str = "closed-loop") -> FmuModel:
    """:func:`adaug.export.fmu_model` of a built-in case."""
    return fmu_model(design_for_case(case), get_case(case).truth, what, name=case,
                     substeps=case_substeps(case))


def export_case_fmu(case: str, path: str | os.PathLike, *, what: str = "closed-loop",
                    fmi: int = 2, compiler: str | None = None) -> FmuExport:
    """:func:`adaug.export.export_fmu` of a built-in case."""
    return export_fmu(design_for_case(case), path, plant=get_case(case).truth, what=what,
                      fmi=fmi, compiler=compiler, name=case, substeps=case_substeps(case))


def case_controller_code(case: str) -> ControllerCode:
    """:func:`adaug.export.controller_code` of a built-in case."""
    return controller_code(design_for_case(case), get_case(case).truth, name=case)


def case_loop(case: str):
    """``(sc, loop)``: the sampled closed loop of a built-in case as its FMUs run it (truth
    plant, the case's RK4 sub-steps, the tunable adaptive controller)."""
    return design_closed_loop(design_for_case(case), get_case(case).truth, "adaptive",
                              tunable=True, substeps=case_substeps(case))
