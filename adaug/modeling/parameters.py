"""Physical parameters with units and provenance."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import sympy as sp

from adaug.errors import ParameterError


@dataclass(frozen=True)
class Parameter:
    """One physical parameter.

    Attributes
    ----------
    symbol : sympy.Symbol
        The symbol the equations use.
    value : float
        Numeric value in SI units (``unit``).
    unit : str
        Unit, e.g. ``"kg*m^2"``; ``"1"`` for dimensionless.
    source : str
        Where the value comes from: a paper equation (``"eq. (27)"``), a derivation
        (``"identified from eq. (28)"``) or an assumption (``"assumed: ..."``).
    nonnegative : bool
        Whether a negative value is physically meaningless (masses, inertias, friction).
    """

    symbol: sp.Symbol
    value: float
    unit: str
    source: str
    nonnegative: bool = True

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
        if self.nonnegative and value < 0:
            raise ParameterError(
                f"parameter {self.symbol} = {value} {self.unit} is negative, but it is a "
                "physical magnitude that must be >= 0"
            )
        object.__setattr__(self, "value", value)

    @property
    def name(self) -> str:
        return self.symbol.name


@dataclass(frozen=True)
class ParameterSet(Mapping):
    """An immutable, ordered collection of :class:`Parameter`, addressable by name or symbol."""

    items_: tuple[Parameter, ...] = field(default=())

    def __post_init__(self) -> None:
        names = [p.name for p in self.items_]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ParameterError(f"parameters defined twice: {', '.join(dup)}")

    @classmethod
    def of(cls, params: Iterable[Parameter]) -> ParameterSet:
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
        return tuple(p.symbol for p in self.items_)

    def values(self) -> dict[sp.Symbol, float]:  # type: ignore[override]
        """Substitution dictionary ``{symbol: value}``."""
        return {p.symbol: p.value for p in self.items_}

    def replace(self, overrides: Mapping[str, float], *, source: str = "override") -> ParameterSet:
        """Return a copy with some values changed (by name); unknown names are an error."""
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
                    Parameter(p.symbol, overrides[p.name], p.unit, source, p.nonnegative)
                )
            else:
                out.append(p)
        return ParameterSet(tuple(out))

    def table(self) -> list[dict[str, object]]:
        """Rows ``{name, value, unit, source}`` for reports and ``--json``."""
        return [
            {"name": p.name, "value": p.value, "unit": p.unit, "source": p.source}
            for p in self.items_
        ]
