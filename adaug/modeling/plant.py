"""Symbolic plants: first-order ODEs ``dx/dt = f(x, u, d)`` with named outputs.

A plant is described once, symbolically, with its parameters (value, unit, source); every other
object of the toolkit (normal form, uncertainties, linearisation, generated code) is derived
from it. The theory of the paper is single-input (``u`` in eq. (1) is scalar); disturbances
``d`` are extra, exogenous inputs that the design does not use (``V_d`` of eq. (27)).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import sympy as sp

from adaug.errors import DimensionError, ModelError
from adaug.modeling.parameters import ParameterSet


@dataclass(frozen=True)
class MechanicalStructure:
    """What a plant built from second-order equations knows about its mechanics.

    The equations of motion read ``mass_matrix @ qdd = rhs(q, qd, u, d)``. Made by
    :func:`~adaug.modeling.from_mechanical`; used to construct internal coordinates (the
    momenta conjugate to the unactuated directions,
    :func:`~adaug.modeling.construct_internal_coordinates`).

    Parameters
    ----------
    q : tuple of sympy.Symbol, length k
        Generalized coordinates (the first ``k`` states of the plant).
    qd : tuple of sympy.Symbol, length k
        Generalized velocities (the last ``k`` states).
    mass_matrix : sympy.ImmutableMatrix, shape (k, k)
        ``M(q)``, the coefficients of the accelerations in the equations of motion.
    input_vector : sympy.ImmutableMatrix, shape (k, 1)
        ``d rhs / d u``: the generalized forces per unit of the input.
    """

    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    mass_matrix: sp.ImmutableMatrix
    input_vector: sp.ImmutableMatrix


@dataclass(frozen=True)
class CoordinateHints:
    """How :func:`~adaug.modeling.normal_form` builds this plant's normal form by default.

    What a plant that SymPy cannot put in normal form unaided carries with it, so that every
    ``normal_form(plant)`` (the ``adaug`` verbs, :func:`~adaug.verify.verify_design`) uses
    it. Attached by :meth:`SymbolicPlant.with_normal_form`; each field is the keyword of
    :func:`~adaug.modeling.normal_form` of that name (None: not given).

    Parameters
    ----------
    z : tuple of sympy.Expr, optional
        Internal coordinates, functions of the states.
    z_names : tuple of str, optional
        Their names.
    inverse : tuple of sympy.Expr, optional
        ``x(xi, z)``, in the symbols ``xi1, ...`` and the ``z`` names.
    branch : int, optional
        Which of the inverses SymPy finds to use (0-based), when it finds several.
    region : tuple of (str, (float, float)), optional
        The region (by state name) on which the inverse and the rank of the map are checked.
    """

    z: tuple[sp.Expr, ...] | None = None
    z_names: tuple[str, ...] | None = None
    inverse: tuple[sp.Expr, ...] | None = None
    branch: int | None = None
    region: tuple[tuple[str, tuple[float, float]], ...] | None = None

    def as_kwargs(self) -> dict:
        """The hints as keyword arguments of :func:`~adaug.modeling.normal_form`.

        Returns
        -------
        dict
            The fields that are given (``region`` as a dict).
        """
        out = {k: getattr(self, k) for k in ("z", "z_names", "inverse", "branch")
               if getattr(self, k) is not None}
        if self.region is not None:
            out["region"] = dict(self.region)
        return out


@dataclass(frozen=True)
class SymbolicPlant:
    """A nonlinear plant ``dx/dt = f(x, u, d)``, measured outputs and one regulated output.

    The plant of eq. (1) before any change of coordinates: single input ``u``, a regulated
    output ``y`` among the measured outputs, and optional disturbances ``d`` that the design
    does not use (``V_d`` of eq. (27)). Every symbol in the equations must be a state, the
    input, a disturbance or a parameter. Second-order equations of motion are easier to give
    through :func:`~adaug.modeling.from_mechanical`.

    Parameters
    ----------
    name : str
        Short identifier, used in messages.
    states : sequence of sympy.Symbol, length n
        State variables ``x``, in the order of ``dynamics``; distinct, at least one.
    state_units : sequence of str, length n
        SI unit of each state (``"rad"``, ``"rad/s"``, ``"m"``, ...).
    input : sympy.Symbol
        The control input ``u`` (eq. (1)); scalar as in the paper.
    input_unit : str
        Its unit (``"V"`` for the paper's plants).
    dynamics : sympy matrix or sequence of sympy.Expr, shape (n, 1)
        ``f(x, u, d)``, one expression per state, in states, input, disturbances and
        parameter symbols; stored as a ``sympy.ImmutableMatrix``.
    outputs : sequence of (str, sympy.Expr)
        Measured outputs by name, functions of the states and parameters (not of ``u``: the
        relative degree must be at least 1); what an output-feedback controller sees.
    regulated : str
        Name (one of ``outputs``) of the regulated output ``y`` of eq. (1).
    parameters : ParameterSet
        Every parameter symbol used by ``dynamics`` and ``outputs``, with its value.
    disturbances : tuple of sympy.Symbol, default ()
        Exogenous inputs ``d`` (not used by the design).
    disturbance_units : tuple of str, default ()
        Their units, one per disturbance.
    mechanical : MechanicalStructure or None, default None
        Present when the plant came from second-order mechanical equations.
    description : str, default ""
        Free text (where the equations come from).
    coordinate_hints : CoordinateHints, optional
        How :func:`~adaug.modeling.normal_form` transforms the plant when called without
        coordinates (set by :meth:`with_normal_form`); None: it constructs everything.
    _cache : dict, optional
        Internal memo of the compiled numeric functions; leave it to its default (copies made
        by :meth:`with_values` and :meth:`with_outputs` start with an empty one).

    Raises
    ------
    DimensionError
        When there are no states, or ``dynamics``, ``state_units`` or ``disturbance_units``
        do not match the number of states or disturbances.
    ModelError
        When states repeat, ``input`` is not one symbol, ``regulated`` is not among the
        outputs, the equations use undeclared symbols, or an output depends on ``u``.

    Examples
    --------
    A mass-spring-damper ``m x'' + c x' + k x = u`` in first-order form:

    >>> import sympy as sp
    >>> from adaug.modeling import Parameter, ParameterSet, SymbolicPlant
    >>> x, v, u = sp.symbols("x v u")
    >>> m, c, k = sp.symbols("m c k", positive=True)
    >>> par = ParameterSet.of([Parameter(m, 2.0, "kg", "assumed"),
    ...                        Parameter(c, 0.5, "N*s/m", "assumed"),
    ...                        Parameter(k, 8.0, "N/m", "assumed")])
    >>> plant = SymbolicPlant(name="msd", states=(x, v), state_units=("m", "m/s"), input=u,
    ...                       input_unit="N", dynamics=[v, (u - c * v - k * x) / m],
    ...                       outputs=[("x", x)], regulated="x", parameters=par)
    >>> plant.n, plant.y
    (2, x)
    >>> f = plant.numeric_dynamics()
    >>> f([0.1, 0.0], 0.0)          # the spring alone: x'' = -k x / m = -0.4 m/s^2
    array([ 0. , -0.4])
    >>> f([0.1, 0.0], 2.0)          # plus u / m = 1 m/s^2
    array([0. , 0.6])
    """

    name: str
    states: tuple[sp.Symbol, ...]
    state_units: tuple[str, ...]
    input: sp.Symbol
    input_unit: str
    dynamics: sp.ImmutableMatrix
    outputs: tuple[tuple[str, sp.Expr], ...]
    regulated: str
    parameters: ParameterSet
    disturbances: tuple[sp.Symbol, ...] = ()
    disturbance_units: tuple[str, ...] = ()
    mechanical: MechanicalStructure | None = None
    description: str = ""
    coordinate_hints: CoordinateHints | None = None
    _cache: dict = field(default_factory=dict, compare=False, repr=False, hash=False)

    def __post_init__(self) -> None:
        states = tuple(self.states)
        object.__setattr__(self, "states", states)
        object.__setattr__(self, "dynamics", sp.ImmutableMatrix(self.dynamics))
        object.__setattr__(self, "outputs", tuple((str(k), sp.sympify(v)) for k, v in self.outputs))
        n = len(states)
        if n == 0:
            raise DimensionError("a plant needs at least one state")
        if len(set(states)) != n:
            raise ModelError(f"plant {self.name!r}: state symbols repeat: {states}")
        if self.dynamics.shape != (n, 1):
            raise DimensionError(
                f"plant {self.name!r}: dynamics must be a column of {n} expressions (one per "
                f"state), got shape {self.dynamics.shape}"
            )
        if len(self.state_units) != n:
            raise DimensionError(
                f"plant {self.name!r}: {n} states but {len(self.state_units)} state units"
            )
        if len(self.disturbance_units) != len(self.disturbances):
            raise DimensionError(
                f"plant {self.name!r}: {len(self.disturbances)} disturbances but "
                f"{len(self.disturbance_units)} disturbance units"
            )
        if not isinstance(self.input, sp.Symbol):
            raise ModelError(
                f"plant {self.name!r}: the input must be one sympy.Symbol (the theory is "
                f"single-input), got {self.input!r}"
            )
        names = [k for k, _ in self.outputs]
        if self.regulated not in names:
            raise ModelError(
                f"plant {self.name!r}: regulated output {self.regulated!r} is not among the "
                f"measured outputs {names}; add it to outputs"
            )
        known = set(states) | {self.input} | set(self.disturbances) | set(self.parameters.symbols)
        groups = (("dynamics", list(self.dynamics)), ("outputs", [e for _, e in self.outputs]))
        for label, exprs in groups:
            unknown = set().union(*(e.free_symbols for e in exprs)) - known
            if unknown:
                raise ModelError(
                    f"plant {self.name!r}: {label} use symbols that are neither states, input, "
                    f"disturbances nor parameters: {sorted(map(str, unknown))}; declare them as "
                    "parameters (with value, unit and source)"
                )
        for _, e in self.outputs:
            if self.input in e.free_symbols:
                raise ModelError(
                    f"plant {self.name!r}: an output depends directly on the input; the paper's "
                    "setting (eq. (1)) needs y = x_1 with relative degree >= 1"
                )
            if e.free_symbols & set(self.disturbances):
                raise ModelError(
                    f"plant {self.name!r}: an output depends on the disturbances "
                    f"{sorted(map(str, e.free_symbols & set(self.disturbances)))}; outputs are "
                    "functions of the states alone (y = h(x)): model sensor noise with the "
                    "fault wrappers of adaug.sim (noise, bias) instead"
                )

    # ------------------------------------------------------------------ basic properties
    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.states)

    @property
    def output_names(self) -> tuple[str, ...]:
        """Names of the measured outputs, in the order of ``outputs``."""
        return tuple(k for k, _ in self.outputs)

    def output(self, name: str | None = None) -> sp.Expr:
        """Expression of a measured output.

        Parameters
        ----------
        name : str, optional
            The output's name; default (None) the regulated output.

        Returns
        -------
        sympy.Expr
            The output as a function of the states (parameters symbolic).

        Raises
        ------
        ModelError
            When the plant has no output of that name.
        """
        name = self.regulated if name is None else name
        for k, e in self.outputs:
            if k == name:
                return e
        raise ModelError(f"plant {self.name!r} has no output {name!r}; it has {self.output_names}")

    @property
    def y(self) -> sp.Expr:
        """The regulated output ``y``."""
        return self.output(self.regulated)

    def subs_values(self, expr):
        """Substitute the numeric parameter values into ``expr``.

        Parameters
        ----------
        expr : sympy expression, matrix, or list or tuple of them
            Anything in the plant's symbols (a number or string is sympified first).

        Returns
        -------
        sympy.Expr or sympy matrix or list
            ``expr`` with every parameter symbol replaced by its value as a ``sympy.Float``;
            a list for a list or tuple input, an object like ``expr`` otherwise.
        """
        sub = {s: sp.Float(v) for s, v in self.parameters.values().items()}
        if isinstance(expr, list | tuple):
            return [sp.sympify(e).xreplace(sub) for e in expr]
        return sp.sympify(expr).xreplace(sub)

    def with_values(self, source: str = "override", **overrides: float) -> SymbolicPlant:
        """A copy with some parameter values replaced (e.g. friction set to zero).

        Parameters
        ----------
        source : str, default "override"
            The ``source`` recorded for the changed parameters.
        **overrides : float
            New values by parameter name, in each parameter's unit.

        Returns
        -------
        SymbolicPlant
            The same equations with the new values (and an empty numeric cache).

        Raises
        ------
        ParameterError
            When a name is not a parameter of the plant or a value is invalid.
        """
        return replace(self, parameters=self.parameters.replace(overrides, source=source),
                       _cache={})

    def with_outputs(self, outputs: Sequence[tuple[str, sp.Expr]], regulated: str) -> SymbolicPlant:
        """A copy with other measured/regulated outputs (same dynamics).

        Parameters
        ----------
        outputs : sequence of (str, sympy.Expr)
            The new measured outputs by name, functions of the states.
        regulated : str
            Which of them is the regulated output ``y``.

        Returns
        -------
        SymbolicPlant
            The plant with these outputs (and an empty numeric cache); its
            :attr:`coordinate_hints` are kept only when the regulated output is unchanged.

        Raises
        ------
        ModelError
            As the constructor: ``regulated`` not among ``outputs``, an output with
            undeclared symbols or depending on ``u``.
        """
        # the coordinate hints belong to the regulated output's normal form: kept only when
        # that output stays the same expression
        same = any(k == regulated and sp.sympify(e) == self.y for k, e in outputs)
        return replace(self, outputs=tuple(outputs), regulated=regulated,
                       coordinate_hints=self.coordinate_hints if same else None, _cache={})

    def with_normal_form(self, *, z: Sequence[sp.Expr] | None = None,
                         z_names: Sequence[str] | None = None,
                         inverse: Sequence[sp.Expr] | None = None, branch: int | None = None,
                         region: Mapping[str, tuple[float, float]] | None = None
                         ) -> SymbolicPlant:
        """A copy that :func:`~adaug.modeling.normal_form` transforms with these coordinates.

        For a plant whose coordinate map SymPy cannot invert uniquely (several branches, as
        ``theta = asin(y / L)`` and ``pi - asin(y / L)`` for a measured ``y = L sin(theta)``):
        give the inverse, or the branch, once; every later ``normal_form(plant)``, and so the
        ``adaug`` verbs and :func:`~adaug.verify.verify_design`, uses it. The hints are
        checked when the normal form is built, on the points of ``region`` when given.

        Parameters
        ----------
        z : sequence of sympy.Expr, optional
            Internal coordinates (``normal_form(z=...)``).
        z_names : sequence of str, optional
            Their names.
        inverse : sequence of sympy.Expr, length n, optional
            ``x(xi, z)`` in the symbols ``xi1, ...`` and the internal coordinates' names.
        branch : int, optional
            Index of the inverse to use among those SymPy finds.
        region : mapping of str to (lo, hi), optional
            Where the map must be a change of coordinates and the inverse must invert it, by
            state name (other keys, such as ``u``, are ignored); default near the operating
            point.

        Returns
        -------
        SymbolicPlant
            The same plant with :attr:`coordinate_hints` set (the previous hints replaced).

        Raises
        ------
        ModelError
            When ``branch`` is not a non-negative integer.
        """
        if branch is not None and (isinstance(branch, bool) or not isinstance(branch, int)
                                   or branch < 0):
            raise ModelError(f"branch must be a non-negative integer (the index of an inverse "
                             f"SymPy finds); found {branch!r}")
        reg = None if region is None else tuple(
            (str(k), (float(v[0]), float(v[1]))) for k, v in dict(region).items())
        hints = CoordinateHints(
            z=None if z is None else tuple(sp.sympify(e) for e in z),
            z_names=None if z_names is None else tuple(str(n) for n in z_names),
            inverse=None if inverse is None else tuple(sp.sympify(e) for e in inverse),
            branch=branch, region=reg)
        return replace(self, coordinate_hints=hints, _cache={})

    # ------------------------------------------------------------------ numerics
    def numeric_dynamics(self) -> Callable[[np.ndarray, float, np.ndarray | None], np.ndarray]:
        """``f(x, u, d) -> dx/dt`` as a NumPy function with the parameter values substituted.

        Compiled once (``sympy.lambdify``) and cached on the plant.

        Returns
        -------
        callable
            ``f(x, u, d=None)`` with ``x`` of shape (n,) in the state units, ``u`` a scalar in
            the input unit and ``d`` of shape (n_d,) or None (zeros); returns ``dx/dt``,
            shape (n,). It raises :class:`~adaug.errors.DimensionError` for a wrong shape
            of ``x``.
        """
        if "f" not in self._cache:
            args = [*self.states, self.input, *self.disturbances]
            fn = sp.lambdify(args, list(self.subs_values(self.dynamics)), modules="numpy")
            nd = len(self.disturbances)

            def f(x, u, d=None):
                x = np.asarray(x, dtype=float)
                if x.shape != (self.n,):
                    raise DimensionError(f"state must have shape ({self.n},), got {x.shape}")
                dd = np.zeros(nd) if d is None else np.asarray(d, dtype=float).reshape(nd)
                return np.array(fn(*x, float(u), *dd), dtype=float)

            self._cache["f"] = f
        return self._cache["f"]

    def numeric_outputs(self) -> Callable[[np.ndarray], np.ndarray]:
        """``x -> [outputs]`` in the order of :attr:`output_names`.

        Returns
        -------
        callable
            ``h(x)`` with ``x`` of shape (n,); returns the measured outputs, shape (p,), with
            the parameter values substituted (compiled once and cached).
        """
        if "h" not in self._cache:
            fn = sp.lambdify(list(self.states), [self.subs_values(e) for _, e in self.outputs],
                             modules="numpy")
            self._cache["h"] = lambda x: np.array(fn(*np.asarray(x, dtype=float)), dtype=float)
        return self._cache["h"]

    def check_equilibrium(self, x0=None, u0: float = 0.0, *, atol: float = 1e-9) -> None:
        """Raise :class:`~adaug.errors.ModelError` unless ``f(x0, u0, 0) = 0``.

        Parameters
        ----------
        x0 : array_like, shape (n,), optional
            The state to check, in the state units; default the origin.
        u0 : float, default 0.0
            The input, in its unit.
        atol : float, default 1e-9
            Tolerance on every entry of ``f`` (state units per second).

        Raises
        ------
        ModelError
            When some ``|f_i(x0, u0, 0)| > atol``; the message names the state.
        """
        x0 = np.zeros(self.n) if x0 is None else np.asarray(x0, dtype=float)
        r = self.numeric_dynamics()(x0, u0)
        if not np.all(np.abs(r) <= atol):
            i = int(np.argmax(np.abs(r)))
            raise ModelError(
                f"plant {self.name!r}: (x0, u0) is not an equilibrium: d{self.states[i]}/dt = "
                f"{r[i]:.3g}; linearise about a point where f(x0, u0, 0) = 0"
            )
