"""Export of a design: FMI 2.0/3.0 co-simulation FMUs (closed loop or controller alone) and
heap-free C code of the controller step.

* :func:`export_fmu` / :func:`fmu_model` -- the FMU of a design and its plant;
* :func:`controller_code` / :func:`write_controller_code` -- ``adaug_<name>.c/.h``.

The paper's cases: :func:`adaug.paper.export_case_fmu`, :func:`adaug.paper.case_controller_code`.
"""

from adaug.export.c_code import ControllerCode, controller_code, write_controller_code
from adaug.export.fmu import FmuExport, FmuModel, export_fmu, fmu_bytes, fmu_model

__all__ = ["ControllerCode", "FmuExport", "FmuModel", "controller_code", "export_fmu",
           "fmu_bytes", "fmu_model", "write_controller_code"]
