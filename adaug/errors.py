"""The exceptions adaug raises.

Every message names what was expected, what was found and what to do about it. The classes
subclass the builtin that fits (``ValueError`` for bad input) so that callers who do not know
adaug can still catch them, and all of them subclass :class:`AdaugError` so that the command
line can turn them into one readable line.
"""

from __future__ import annotations

__all__ = ["AdaugError", "DimensionError", "ParameterError", "ModelError", "RelativeDegreeError",
           "NormalFormError", "NotHurwitzError", "UnobservableError", "UnassignableSpectrumError",
           "DesignInfeasible", "CompilationError", "ExportError", "AssumptionViolated",
           "SimulationDiverged", "UnknownNameError", "PlantFileError",
           "CacheError", "CacheWarning", "ClusterError", "Terminated"]


class AdaugError(Exception):
    """Base class of every error adaug raises on purpose."""


class DimensionError(AdaugError, ValueError):
    """An array or list has the wrong shape or length."""


class ParameterError(AdaugError, ValueError):
    """A physical parameter is missing, not finite, of the wrong sign or unknown."""


class ModelError(AdaugError, ValueError):
    """A plant description is inconsistent (unknown symbols, equations not solvable)."""


class RelativeDegreeError(AdaugError, ValueError):
    """The relative degree is not defined, or not defined on the requested region."""


class NormalFormError(AdaugError, ValueError):
    """The coordinates offered for a normal form are not a valid change of coordinates."""


class NotHurwitzError(AdaugError, ValueError):
    """A matrix that must be Hurwitz has eigenvalues with non-negative real part."""


class UnobservableError(AdaugError, ValueError):
    """A pair (A, C) that must be observable is not."""


class UnassignableSpectrumError(AdaugError, ValueError):
    """A requested spectrum cannot be assigned (uncontrollable mode, multiplicity > rank(B),
    spectrum not closed under conjugation, or an infeasible pole region)."""


class DesignInfeasible(AdaugError, ValueError):
    """A design problem (an LMI) has no solution for the given data; the message says which
    data to change."""


class CompilationError(AdaugError, RuntimeError):
    """The C compiler failed on generated code (a bug to report, with the compiler output)."""

class CacheError(CompilationError):
    """The compile cache is not safe to load code from (owner, permissions, tampering)."""


class CacheWarning(UserWarning):
    """A cached compiled library failed its checks and is rebuilt."""


class ClusterError(AdaugError, RuntimeError):
    """A Dask cluster failed during a campaign (scheduler or every worker lost); the message
    says how many runs finished, where they are and how to resume."""


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, handled by the command line as Ctrl-C is (a ``KeyboardInterrupt``:
    a campaign writes its finished runs and says where).

    Parameters
    ----------
    signum : int
        The signal (the exit status is 128 + ``signum``).
    """

    def __init__(self, signum: int):
        import signal  # only when a campaign is interrupted: errors.py stays import-light

        super().__init__(f"interrupted by {signal.Signals(signum).name}")
        self.signum = signum


class ExportError(AdaugError, ValueError):
    """An FMU or C export cannot be made as asked (unknown kind, version, missing headers)."""


class AssumptionViolated(AdaugError):
    """A standing assumption of the paper (Assumptions 1-3) does not hold."""


class SimulationDiverged(AdaugError):
    """A simulation left its stated bounds; carries the time and the signal.

    Parameters
    ----------
    message : str
        What diverged, when, and what to do about it.
    time : float
        Simulated time (s) at which the bound was first exceeded.
    signal : str
        Name of the signal that left its bound (a state, ``u`` or ``y``).
    """

    def __init__(self, message: str, *, time: float, signal: str):
        super().__init__(message)
        self.time = time
        self.signal = signal


class UnknownNameError(AdaugError, KeyError):
    """An unknown case, scenario or option name."""

    def __str__(self) -> str:  # KeyError would repr() the message
        return str(self.args[0]) if self.args else ""


class PlantFileError(AdaugError, ValueError):
    """A plant file (``path/to/file.py:NAME``) cannot be loaded, or ``NAME`` failed in it."""
