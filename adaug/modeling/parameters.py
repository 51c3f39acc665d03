"""Physical parameters with units and provenance."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import sympy as sp

from adaug.errors import ParameterError

#: units of masses and inertias (spaces removed, ``**`` written ``^``): such a parameter must
#: be > 0 unless it says ``positive=False``
MASS_UNITS = frozenset({"kg", "g", "kg*m^2", "kgm^2", "kg.m^2", "kg·m^2", "kg*m²", "kg·m²",
                        "g*cm^2"})


def _unit_key(unit: str) -> str:
    return str(unit).replace(" ", "").replace("**", "^")


@dataclass(frozen=True)
class Parameter:
    """One physical parameter: a symbol with its value, unit and provenance.

    The equations of a :class:`~adaug.modeling.SymbolicPlant` use the symbol; the value is
    substituted only where numbers are needed (linearisation, numeric callables, code).

    Parameters
    ----------
    symbol : sympy.Symbol
        The symbol the equations use; its name is the parameter's name.
    value : float
        Numeric value in the unit ``unit`` (SI units throughout the package); anything
        ``float()`` accepts, stored as a float.
    unit : str
        Unit of ``value``, e.g. ``"kg*m^2"``; ``"1"`` for dimensionless.
    source : str
        Where the value comes from: a paper equation (``"eq. (27)"``), a derivation
        (``"identified from eq. (28)"``) or an assumption (``"assumed: ..."``).
    nonnegative : bool, default True
        Whether a negative value is physically meaningless (masses, inertias, friction);
        such a value is then refused.
    positive : bool, optional
        Whether zero is meaningless too. Default: True for a mass or an inertia (``unit`` one
        of :data:`MASS_UNITS`), whose zero makes the equations of motion singular (and then
        ``nonnegative`` cannot switch the check off); False otherwise. Give
        ``positive=False`` where you mean a zero or negative one.

    Raises
    ------
    ParameterError
        When ``symbol`` is not a ``sympy.Symbol``, ``value`` is not a finite number, it is
        negative while ``nonnegative`` is True, or not positive while ``positive`` is.

    Examples
    --------
    >>> import sympy as sp
    >>> from adaug.modeling import Parameter
    >>> J = Parameter(sp.Symbol("J", positive=True), 0.103, "kg*m^2", "eq. (27)")
    >>> J.name, J.value, J.unit
    ('J', 0.103, 'kg*m^2')
    >>> Parameter(sp.Symbol("m"), -1.0, "kg", "a typo")
    Traceback (most recent call last):
    ...
    adaug.errors.ParameterError: parameter m = -1.0 kg is a mass or inertia and must be > 0 ...
    >>> Parameter(sp.Symbol("c"), -1.0, "N*s/m", "a typo")
    Traceback (most recent call last):
    ...
    adaug.errors.ParameterError: parameter c = -1.0 N*s/m is negative, ...
    """

    symbol: sp.Symbol
    value: float
    unit: str
    source: str
    nonnegative: bool = True
    positive: bool | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.symbol, sp.Symbol):
            raise ParameterError(
                f"parameter symbol must be a sympy.Symbol, got {type(self.symbol).__name__}"
            )
        try:
            value = float(self.value)
        except (TypeError, ValueError):
            raise ParameterError(
                f"parameter {self.symbol} = {self.value!r} is not a number; give a float in "
                f"{self.unit}"
            ) from None
        if not math.isfinite(value):
            raise ParameterError(
                f"parameter {self.symbol} = {value} is not finite; give a finite value in "
                f"{self.unit}"
            )
        if self.positive is None:
            object.__setattr__(self, "positive", _unit_key(self.unit) in MASS_UNITS)
        if self.positive and not value > 0:
            raise ParameterError(
                f"parameter {self.symbol} = {value} {self.unit} is a mass or inertia and must "
                "be > 0 (a zero one makes the equations of motion singular); give "
                "positive=False if you mean it")
        if self.nonnegative and value < 0:
            raise ParameterError(
                f"parameter {self.symbol} = {value} {self.unit} is negative, but it is a "
                "physical magnitude that must be >= 0"
            )
        object.__setattr__(self, "value", value)

    @property
    def name(self) -> str:
        """The symbol's name (how the parameter is addressed in a :class:`ParameterSet`)."""
        return self.symbol.name


@dataclass(frozen=True)
class ParameterSet(Mapping):
    """An immutable, ordered collection of :class:`Parameter`, addressable by name or symbol.

    A read-only mapping from parameter name to :class:`Parameter`: ``ps["J"]`` and
    ``ps[sympy.Symbol("J")]`` give the same entry, ``len``, ``in`` and iteration (over the
    names, in order) work as for a dict. Build one with :meth:`of`.

    Parameters
    ----------
    items_ : tuple of Parameter, default ()
        The parameters, in order; names must be unique.

    Raises
    ------
    ParameterError
        When two parameters have the same name; on look-up, when a name is unknown.

    Examples
    --------
    >>> import sympy as sp
    >>> from adaug.modeling import Parameter, ParameterSet
    >>> m, k = sp.symbols("m k", positive=True)
    >>> ps = ParameterSet.of([Parameter(m, 2.0, "kg", "assumed"),
    ...                       Parameter(k, 8.0, "N/m", "assumed")])
    >>> len(ps), list(ps), ps[k].value
    (2, ['m', 'k'], 8.0)
    >>> ps.values()
    {m: 2.0, k: 8.0}
    >>> softer = ps.replace({"k": 4.0}, source="softer spring")
    >>> softer["k"].value, softer["k"].source, ps["k"].value
    (4.0, 'softer spring', 8.0)
    """

    items_: tuple[Parameter, ...] = field(default=())

    def __post_init__(self) -> None:
        names = [p.name for p in self.items_]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ParameterError(f"parameters defined twice: {', '.join(dup)}")

    @classmethod
    def of(cls, params: Iterable[Parameter]) -> ParameterSet:
        """Collect parameters into a set.

        Parameters
        ----------
        params : iterable of Parameter
            The parameters, in the order the set keeps.

        Returns
        -------
        ParameterSet
            The set of ``params``.

        Raises
        ------
        ParameterError
            When two parameters have the same name.
        """
        return cls(tuple(params))

    def _key(self, key: str | sp.Symbol) -> str:
        return key.name if isinstance(key, sp.Symbol) else str(key)

    def __getitem__(self, key: str | sp.Symbol) -> Parameter:
        name = self._key(key)
        for p in self.items_:
            if p.name == name:
                return p
        raise ParameterError(
            f"unknown parameter {name!r}; known: {', '.join(p.name for p in self.items_)}"
        )

    def __contains__(self, key) -> bool:
        return self._key(key) in {p.name for p in self.items_}

    def __iter__(self):
        return (p.name for p in self.items_)

    def __len__(self) -> int:
        return len(self.items_)

    @property
    def symbols(self) -> tuple[sp.Symbol, ...]:
        """The parameters' symbols, in order."""
        return tuple(p.symbol for p in self.items_)

    def values(self) -> dict[sp.Symbol, float]:  # type: ignore[override]
        """Substitution dictionary ``{symbol: value}``.

        Returns
        -------
        dict of sympy.Symbol to float
            Every parameter's symbol and value (in its unit), in order; unlike
            ``Mapping.values`` it is keyed by symbol, ready for ``expr.xreplace``.
        """
        return {p.symbol: p.value for p in self.items_}

    def replace(self, overrides: Mapping[str, float], *, source: str = "override") -> ParameterSet:
        """Return a copy with some values changed (by name).

        Parameters
        ----------
        overrides : mapping of str to float
            New values by parameter name, in each parameter's own unit.
        source : str, default "override"
            The ``source`` recorded for the changed parameters.

        Returns
        -------
        ParameterSet
            The same parameters in the same order, those named in ``overrides`` with the new
            value and ``source`` (unit and ``nonnegative`` kept).

        Raises
        ------
        ParameterError
            When ``overrides`` names an unknown parameter, or a new value is invalid (see
            :class:`Parameter`).
        """
        names = set(self)
        unknown = sorted(set(overrides) - names)
        if unknown:
            raise ParameterError(
                f"cannot override unknown parameter(s) {', '.join(unknown)}; known: "
                f"{', '.join(self)}"
            )
        out = []
        for p in self.items_:
            if p.name in overrides:
                out.append(
                    Parameter(p.symbol, overrides[p.name], p.unit, source, p.nonnegative,
                              p.positive)
                )
            else:
                out.append(p)
        return ParameterSet(tuple(out))

    def table(self) -> list[dict[str, object]]:
        """Rows ``{name, value, unit, source}`` for reports and ``--json``.

        Returns
        -------
        list of dict
            One dict per parameter, in order, with the keys ``"name"``, ``"value"``,
            ``"unit"`` and ``"source"``.
        """
        return [
            {"name": p.name, "value": p.value, "unit": p.unit, "source": p.source}
            for p in self.items_
        ]
