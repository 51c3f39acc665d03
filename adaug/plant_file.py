"""Your own plant for the ``adaug`` command: a Python file with a function returning it.

Every verb that takes a built-in CASE also takes ``path/to/file.py:NAME``. ``NAME`` is a
function of the file, called with no arguments, that returns a :class:`PlantSetup` (or a
mapping of its fields, or the pair ``(plant, design)``)::

    # myplant.py
    from adaug import PlantSetup, from_mechanical, augmented_design, ...

    def setup():
        plant = from_mechanical(...)
        design = augmented_design(...)
        return PlantSetup(plant, design, region={"theta": (-1, 1), ...})

then ``adaug verify myplant.py:setup``, ``adaug run myplant.py:setup step --t-final 10``,
``adaug export-fmu myplant.py:setup -o loop.fmu``, ``adaug montecarlo myplant.py:setup step
--samples 50 --param J=uniform(0.8,1.2)``. An error in the file (when it is imported or
``NAME`` runs) is reported as one line naming the file, the line and the error.
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
import sys
import traceback
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from adaug.errors import AdaugError, PlantFileError, UnknownNameError

__all__ = ["BUILTIN_SCENARIOS", "SCENARIO_KEYS", "PlantSetup", "is_plant_file", "load_setup"]

#: the keyword arguments of :func:`adaug.sim.simulate_design` a scenario may give
SCENARIO_KEYS = ("y_c", "d", "x0", "t_final", "gate")

#: the scenarios every plant file has (unless it defines its own of that name)
BUILTIN_SCENARIOS = ("step", "square-wave")


@dataclass(frozen=True)
class PlantSetup:
    """A user's plant and design, and what the ``adaug`` verbs need to know about them.

    Parameters
    ----------
    plant : SymbolicPlant
        The plant's equations (the truth model the simulations and checks use).
    design : AugmentedDesign
        The augmented design for it.
    region : mapping of str to (lo, hi), optional
        ``Omega`` of the assumption checks (``adaug verify``), by plant state name and ``u``,
        in their units; without it the assumptions are reported as not checked.
    scenarios : mapping of str to mapping, default {}
        Named runs: keyword arguments of :func:`adaug.sim.simulate_design` (``y_c``, ``d``,
        ``x0``, ``t_final``, ``gate``). ``"step"`` (``y_c = command``) and ``"square-wave"``
        (amplitude ``command``, two periods per run) exist unless given here.
    command : float, default 1.0
        Amplitude of the built-in scenarios, unit of the regulated output.
    t_final : float, default 10.0
        Horizon of a scenario that gives none, s.
    tracking : bool, default True
        Whether the design must track ``y_c`` (``verify_design(tracking=...)``).
    ultimate : mapping of str to float, optional
        ``M_bar``, ``eps_star``, ``y_c_max`` of the ultimate bound (``verify_design``).
    name : str, optional
        Label of files, FMUs and C identifiers (default the plant's name).
    bounds : mapping of str to float or (lo, hi), optional
        Divergence bounds of the runs (``adaug run``, ``adaug montecarlo``): ``{name: b}``
        (``|value| <= b``) or ``{name: (lo, hi)}`` by state, output or signal name (``x``,
        ``y``, ``u``, a controller signal; :func:`adaug.sim.bounds.bound_names`). They
        replace the defaults of the signals they name (:meth:`run_bounds`).
    inverse : sequence of sympy.Expr, or int, optional
        For a plant whose normal-form coordinate map SymPy cannot invert uniquely: ``x(xi,
        z)`` (symbols ``xi1, ...`` and ``z1, ...``), or the index of the branch to use among
        those SymPy finds; checked on ``region`` only. Applied to ``plant``
        (:meth:`~adaug.modeling.SymbolicPlant.with_normal_form`), so every verb uses it.

    Raises
    ------
    PlantFileError
        A field of the wrong type, a scenario with an unknown key or a bad horizon, or a
        bound that names no signal of the plant's runs or whose value is not a positive
        finite number or a finite pair ``lo < hi``.

    Examples
    --------
    A plant file's function returns one (here a 1 kg cart and a design on its model):

    >>> import sympy as sp
    >>> from adaug import (LinearController, LinearNormalForm, NNSettings, Parameter,
    ...                    ParameterSet, PlantSetup, augmented_design, from_mechanical,
    ...                    normal_form)
    >>> x, v, a, F, m = sp.symbols("x v a F m")
    >>> cart = from_mechanical("cart", q=(x,), qd=(v,), qdd=(a,), equations=[m * a - F],
    ...                        input=F, input_unit="N", q_units=("m",), outputs=[("x", x)],
    ...                        regulated="x",
    ...                        parameters=ParameterSet.of([Parameter(m, 1.0, "kg", "assumed")]))
    >>> model = LinearNormalForm.from_normal_form(normal_form(cart))
    >>> ctl = LinearController.pole_placement(model, model.C, [-2 + 1j, -2 - 1j], [-30, -31])
    >>> design = augmented_design(model, ctl, nn=NNSettings(n_hidden=3, n_y=2),
    ...                           observer_poles=[-30, -31])
    >>> setup = PlantSetup(cart, design, region={"x": (-1, 1), "v": (-5, 5), "u": (-10, 10)},
    ...                    command=0.2, scenarios={"push": {"d": 0.0, "t_final": 3.0}})
    >>> setup.scenario_names
    ('step', 'square-wave', 'push')
    >>> setup.scenario("step")
    {'y_c': 0.2, 'd': 0.0, 'x0': None, 't_final': 10.0}
    >>> setup.verify().all_required_hold
    True
    """

    plant: object
    design: object
    region: Mapping[str, tuple[float, float]] | None = None
    scenarios: Mapping[str, Mapping] = field(default_factory=dict)
    command: float = 1.0
    t_final: float = 10.0
    tracking: bool = True
    ultimate: Mapping[str, float] | None = None
    name: str | None = None
    bounds: Mapping[str, float | tuple[float, float]] | None = None
    inverse: object = None

    def __post_init__(self) -> None:
        # here, not at the top: the CLI's parser reads is_plant_file without SymPy or CasADi
        from adaug.modeling import SymbolicPlant
        from adaug.synthesis import AugmentedDesign  # (the same reason)

        for what, value, cls in (("plant", self.plant, SymbolicPlant),
                                 ("design", self.design, AugmentedDesign)):
            if not isinstance(value, cls):
                raise PlantFileError(f"PlantSetup.{what} must be a {cls.__name__}, got "
                                     f"{type(value).__name__}")
        for what in ("command", "t_final"):
            v = getattr(self, what)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise PlantFileError(f"PlantSetup.{what} must be a finite number, got {v!r}")
        if not self.t_final > 0:
            raise PlantFileError(f"PlantSetup.t_final must be positive, got {self.t_final!r}")
        if not isinstance(self.scenarios, Mapping):
            raise PlantFileError("PlantSetup.scenarios must map names to keyword arguments "
                                 "of simulate_design")
        for name, sc in self.scenarios.items():
            if not isinstance(sc, Mapping):
                raise PlantFileError(f"scenario {name!r} must be a mapping of keyword "
                                     f"arguments ({', '.join(SCENARIO_KEYS)})")
            bad = sorted(set(sc) - set(SCENARIO_KEYS))
            if bad:
                raise PlantFileError(f"scenario {name!r}: unknown key(s) {bad}; a scenario "
                                     f"gives {', '.join(SCENARIO_KEYS)}")
        from adaug.sim.bounds import check_bounds  # (the same reason)

        try:
            check_bounds(self.bounds, self.plant, what="PlantSetup.bounds")
        except AdaugError as exc:
            raise PlantFileError(str(exc)) from None
        if self.name is None:
            object.__setattr__(self, "name", self.plant.name)
        if self.inverse is not None:
            branch = isinstance(self.inverse, int) and not isinstance(self.inverse, bool)
            from adaug.modeling import normal_form  # (the same reason)

            try:
                plant = self.plant.with_normal_form(
                    region=self.region, **({"branch": self.inverse} if branch else
                                           {"inverse": list(self.inverse)}))
                normal_form(plant)  # checked here: one line naming the setup, not in a verb
            except (AdaugError, TypeError) as exc:
                raise PlantFileError(f"PlantSetup.inverse: {exc}; give x(xi, z) as a list of "
                                     "expressions or a branch index") from None
            object.__setattr__(self, "plant", plant)

    @property
    def scenario_names(self) -> tuple[str, ...]:
        """The built-in scenarios and the file's own, in that order."""
        return tuple(dict.fromkeys([*BUILTIN_SCENARIOS, *self.scenarios]))

    def scenario(self, name: str, t_final: float | None = None) -> dict:
        """The keyword arguments of :func:`adaug.sim.simulate_design` of a scenario.

        Parameters
        ----------
        name : str
            One of :attr:`scenario_names`.
        t_final : float, optional
            Horizon, s: overrides the scenario's.

        Returns
        -------
        dict
            ``y_c``, ``d``, ``x0``, ``t_final`` (and ``gate`` when the scenario gives it).

        Raises
        ------
        UnknownNameError
            An unknown scenario.
        PlantFileError
            A horizon that is not a positive finite number of seconds.
        """
        if name in self.scenarios:
            kw = dict(self.scenarios[name])
        elif name == "step":
            kw = {"y_c": float(self.command)}
        elif name == "square-wave":
            horizon = float(t_final if t_final is not None else self.t_final)
            period, amp = horizon / 2.0, float(self.command)
            kw = {"y_c": lambda t: amp * ((np.asarray(t) % period) < period / 2.0)}
        else:
            raise UnknownNameError(f"unknown scenario {name!r} of {self.name}; choose from "
                                   f"{', '.join(self.scenario_names)}")
        if t_final is not None:
            kw["t_final"] = t_final
        kw.setdefault("t_final", self.t_final)
        tf = kw["t_final"]
        if isinstance(tf, bool) or not isinstance(tf, int | float) or not (
                math.isfinite(tf) and tf > 0):
            raise PlantFileError(f"scenario {name!r}: t_final must be a positive number of "
                                 f"seconds, got {tf!r}")
        kw["t_final"] = float(tf)
        return {"y_c": 0.0, "d": 0.0, "x0": None} | kw

    def run_bounds(self, x0=None, extra=None):
        """The bounds a scenario's runs get, on top of the defaults of
        :func:`adaug.sim.divergence_bounds` (twice the reference model's envelope on ``y``).

        Parameters
        ----------
        x0 : array_like, optional
            The scenario's initial state (a state that starts outside ``region`` gets that
            distance from its centre).
        extra : mapping, optional
            More bounds that win over the setup's (``adaug run --bounds``).

        Returns
        -------
        DivergenceBounds
            Twice ``region`` about its centre (:func:`adaug.sim.region_bounds`), then
            :attr:`bounds`, then ``extra``, each with where it comes from.

        Raises
        ------
        ParameterError
            A bound of ``extra`` that names no signal of the plant's runs or has a bad value.
        """
        # here, not at the top: the CLI's parser reads this module without CasADi
        from adaug.sim.bounds import DivergenceBounds, check_bounds, merged, region_bounds

        region = region_bounds(self.region or {}, x0, self.plant.states)
        own = check_bounds(self.bounds, self.plant, what="PlantSetup.bounds")
        more = check_bounds(extra, self.plant, what="--bounds")
        return merged(region, DivergenceBounds(own, dict.fromkeys(own, "PlantSetup.bounds")),
                      DivergenceBounds(more, dict.fromkeys(more, "given with --bounds")))

    def verify(self, *, simulate: bool = True):
        """:func:`adaug.verify.verify_design` of the design on the plant, over ``region``, and
        the design's scenarios simulated on the plant at its adaptation gain and above it.

        The check :func:`adaug.sim.truth_check.truth_edge_check` (required) runs every
        scenario of :attr:`scenario_names` in adaptive mode at 1, 1.5 and 2 times the
        design's gain: a design whose own scenario diverges does not verify. With a range of
        the regulated output in ``region``, :func:`adaug.sim.truth_check.amplitude_check`
        (informational) runs them again with the command scaled to its edge.

        Parameters
        ----------
        simulate : bool, default True
            Run the simulated check (False: the checks of :func:`verify_design` only).

        Returns
        -------
        Verification
            Every check, each required or informational, with what to try.
        """
        from adaug.sim.truth_check import (  # CasADi only when verified
            amplitude_check,
            truth_edge_check,
        )
        from adaug.verify import Verification, verify_design  # (cvxpy: the same reason)

        ver = verify_design(self.design, self.plant, region=self.region,
                            ultimate=self.ultimate, name=self.name, tracking=self.tracking)
        if not simulate:
            return ver
        runs = {}
        for n in self.scenario_names:
            sc = self.scenario(n)
            runs[n] = sc | {"bounds": self.run_bounds(sc["x0"])}  # what adaug run flags
        check = truth_edge_check(self.design, self.plant, runs, region=self.region)
        amp = amplitude_check(self.design, self.plant, runs, self.region)
        extra = (check,) + ((amp,) if amp is not None else ())
        return Verification(ver.name, ver.checks + extra,
                            ver.required + (True,) + ((False,) if amp is not None else ()))


def is_plant_file(text: str) -> bool:
    """Whether a CASE argument names a plant file (``path/to/file.py:NAME``).

    Parameters
    ----------
    text : str
        The argument.

    Returns
    -------
    bool
        True for ``<something>.py:<NAME>`` (the file need not exist yet).
    """
    path, sep, name = text.rpartition(":")
    return bool(sep) and path.endswith(".py") and bool(name)


def _user_line(exc: BaseException, path: Path) -> str:
    """``file:line`` of the innermost frame of ``exc`` in the user's file."""
    if isinstance(exc, SyntaxError) and exc.filename and Path(exc.filename) == path:
        return f"{path}:{exc.lineno}"
    frames = [f for f in traceback.extract_tb(exc.__traceback__)
              if Path(f.filename).resolve() == path]
    return f"{path}:{frames[-1].lineno}" if frames else str(path)


def _fail(exc: BaseException, path: Path, when: str) -> PlantFileError:
    msg = exc.msg if isinstance(exc, SyntaxError) else str(exc)
    return PlantFileError(f"{_user_line(exc, path)}: {type(exc).__name__} {when}: {msg}")


def _as_setup(value, where: str) -> PlantSetup:
    if isinstance(value, PlantSetup):
        return value
    if isinstance(value, Mapping):
        known = {f.name for f in fields(PlantSetup)}
        bad = sorted(set(value) - known)
        if bad or not {"plant", "design"} <= set(value):
            raise PlantFileError(f"{where} returned a mapping with keys {sorted(value)}; it "
                                 f"needs 'plant' and 'design' (and optionally "
                                 f"{', '.join(sorted(known - {'plant', 'design'}))})")
        return PlantSetup(**value)
    if isinstance(value, tuple) and len(value) == 2:
        return PlantSetup(*value)
    raise PlantFileError(f"{where} returned {type(value).__name__}; return "
                         "adaug.PlantSetup(plant, design, ...), a dict of its fields, or the "
                         "pair (plant, design)")


def load_setup(spec: str) -> PlantSetup:
    """Import ``path/to/file.py`` and call its function ``NAME`` (``spec = "file.py:NAME"``).

    The file is imported as a fresh module (its folder first on ``sys.path`` while it runs,
    so it can import modules beside it), then ``NAME()`` is called.

    Parameters
    ----------
    spec : str
        ``path/to/file.py:NAME``.

    Returns
    -------
    PlantSetup
        What ``NAME`` returned, as a :class:`PlantSetup`.

    Raises
    ------
    PlantFileError
        The file is missing or is not Python, ``NAME`` is not a function of it, it raised
        (one line: ``file:line: ExceptionType while ...: message``), or it returned
        something else than a plant setup.
    """
    text, _, name = spec.rpartition(":")
    if not is_plant_file(spec):
        raise PlantFileError(f"{spec!r}: name a plant file as path/to/file.py:NAME")
    path = Path(text).expanduser().resolve()
    if not path.is_file():
        raise PlantFileError(f"{text}: no such file (a plant file is path/to/file.py:NAME)")
    modname = "adaug_plant_file_" + hashlib.sha256(str(path).encode()).hexdigest()[:12]
    module_spec = importlib.util.spec_from_file_location(modname, path)
    module = importlib.util.module_from_spec(module_spec)
    sys.path.insert(0, str(path.parent))
    sys.modules[modname] = module  # dataclasses and pickling look the module up
    try:
        try:
            module_spec.loader.exec_module(module)
        except (Exception, SystemExit) as exc:
            raise _fail(exc, path, "while importing the file") from exc
        fn = getattr(module, name, None)
        if not callable(fn):
            found = sorted(k for k, v in vars(module).items()
                           if callable(v) and getattr(v, "__module__", None) == modname)
            raise PlantFileError(f"{path}: has no function {name!r} (functions defined there: "
                                 f"{', '.join(found) or 'none'})")
        try:
            value = fn()
        except (Exception, SystemExit) as exc:
            raise _fail(exc, path, f"in {name}()") from exc
        try:
            return _as_setup(value, f"{path}:{name}()")
        except AdaugError:
            raise
        except TypeError as exc:
            raise PlantFileError(f"{path}:{name}(): {exc}") from exc
    finally:
        sys.path.remove(str(path.parent))

