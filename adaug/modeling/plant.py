"""Symbolic plants: first-order ODEs ``dx/dt = f(x, u, d)`` with named outputs.

A plant is described once, symbolically, with its parameters (value, unit, source); every other
object of the toolkit (normal form, uncertainties, linearisation, generated code) is derived
from it. The theory of the paper is single-input (``u`` in eq. (1) is scalar); disturbances
``d`` are extra, exogenous inputs that the design does not use (``V_d`` of eq. (27)).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import sympy as sp

from adaug.errors import DimensionError, ModelError
from adaug.modeling.parameters import ParameterSet


@dataclass(frozen=True)
class MechanicalStructure:
    """What a plant built from second-order equations knows about its mechanics.

    ``mass_matrix @ qdd = rhs(q, qd, u, d)``; ``input_vector = d rhs / d u`` are the generalized
    forces per unit input. Used to construct internal coordinates (conjugate momenta of the
    unactuated directions, :func:`adaug.modeling.normal_form.construct_internal_coordinates`).
    """

    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    mass_matrix: sp.ImmutableMatrix
    input_vector: sp.ImmutableMatrix


@dataclass(frozen=True)
class SymbolicPlant:
    """A nonlinear plant ``dx/dt = f(x, u, d)``, measured outputs and one regulated output.

    Attributes
    ----------
    name : str
        Short identifier.
    states : tuple of sympy.Symbol, length n
        State variables, in the order of ``dynamics``.
    state_units : tuple of str, length n
        SI unit of each state (``"rad"``, ``"rad/s"``, ``"m"``, ...).
    input : sympy.Symbol
        The control input ``u`` (eq. (1)); scalar as in the paper.
    input_unit : str
        Its unit (``"V"`` for the paper's plants).
    dynamics : sympy.ImmutableMatrix, shape (n, 1)
        ``f(x, u, d)``, expressed in states, input, disturbances and parameter symbols.
    outputs : tuple of (str, sympy.Expr)
        Measured outputs, by name; they are what an output-feedback controller sees.
    regulated : str
        Name (one of ``outputs``) of the regulated output ``y`` of eq. (1).
    parameters : ParameterSet
        Every parameter symbol used by ``dynamics`` and ``outputs``, with its value.
    disturbances : tuple of sympy.Symbol
        Exogenous inputs (not used by the design).
    disturbance_units : tuple of str
    mechanical : MechanicalStructure or None
        Present when the plant came from second-order mechanical equations.
    description : str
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

    # ------------------------------------------------------------------ basic properties
    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.states)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.outputs)

    def output(self, name: str | None = None) -> sp.Expr:
        """Expression of a measured output (default: the regulated one)."""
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
        """Substitute the numeric parameter values into ``expr``."""
        sub = {s: sp.Float(v) for s, v in self.parameters.values().items()}
        if isinstance(expr, list | tuple):
            return [sp.sympify(e).xreplace(sub) for e in expr]
        return sp.sympify(expr).xreplace(sub)

    def with_values(self, source: str = "override", **overrides: float) -> SymbolicPlant:
        """A copy with some parameter values replaced (e.g. friction set to zero)."""
        return replace(self, parameters=self.parameters.replace(overrides, source=source),
                       _cache={})

    def with_outputs(self, outputs: Sequence[tuple[str, sp.Expr]], regulated: str) -> SymbolicPlant:
        """A copy with other measured/regulated outputs (same dynamics)."""
        return replace(self, outputs=tuple(outputs), regulated=regulated, _cache={})

    # ------------------------------------------------------------------ numerics
    def numeric_dynamics(self) -> Callable[[np.ndarray, float, np.ndarray | None], np.ndarray]:
        """``f(x, u, d) -> dx/dt`` as a NumPy function with the parameter values substituted.

        Shapes: ``x`` (n,), ``u`` scalar, ``d`` (n_d,) or None (zeros); returns (n,).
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
        """``x -> [outputs]`` in the order of :attr:`output_names`."""
        if "h" not in self._cache:
            fn = sp.lambdify(list(self.states), [self.subs_values(e) for _, e in self.outputs],
                             modules="numpy")
            self._cache["h"] = lambda x: np.array(fn(*np.asarray(x, dtype=float)), dtype=float)
        return self._cache["h"]

    def check_equilibrium(self, x0=None, u0: float = 0.0, *, atol: float = 1e-9) -> None:
        """Raise :class:`ModelError` unless ``f(x0, u0, 0) = 0``."""
        x0 = np.zeros(self.n) if x0 is None else np.asarray(x0, dtype=float)
        r = self.numeric_dynamics()(x0, u0)
        if not np.all(np.abs(r) <= atol):
            i = int(np.argmax(np.abs(r)))
            raise ModelError(
                f"plant {self.name!r}: (x0, u0) is not an equilibrium: d{self.states[i]}/dt = "
                f"{r[i]:.3g}; linearise about a point where f(x0, u0, 0) = 0"
            )
