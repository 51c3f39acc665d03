"""The outcome of one verification check, as a small record that serialises to JSON."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from adaug.io import to_jsonable

STATUSES = ("holds", "violated", "inconclusive")


@dataclass(frozen=True)
class CheckResult:
    """The outcome of one check (an assumption, a certificate re-check, a test of a matrix).

    Every check of :mod:`adaug.verify` returns one; :class:`~adaug.verify.Verification`
    collects those of a design.

    Parameters
    ----------
    name : str
        What was checked (e.g. ``"assumption 2 (condition (17))"``).
    status : {"holds", "violated", "inconclusive"}
        ``"holds"`` only when the claim is proved to the stated margin (rigorous bound or
        re-checked certificate); ``"violated"`` only when a counterexample or a rigorous
        bound shows that it fails; otherwise ``"inconclusive"``.
    margin : float
        Signed distance to failure in the units of the checked quantity: positive means the
        claim holds by that much, negative that it fails by that much. NaN when no margin is
        defined (e.g. a bound that did not converge). Stored as a float.
    numbers : dict, optional
        The measured quantities (bounds, eigenvalues, boxes used, ...); default empty.
    method : str, optional
        How it was established (e.g. ``"interval branch-and-bound (arb balls)"``).
    detail : str, optional
        One or two sentences a reader can act on.

    Raises
    ------
    ValueError
        When ``status`` is not one of the three statuses.

    Examples
    --------
    >>> from adaug.verify import CheckResult
    >>> r = CheckResult(name="spectral radius below 1", status="holds", margin=0.25,
    ...                 numbers={"spectral_radius": 0.75})
    >>> r.holds
    True
    >>> r.to_json()["margin"], r.to_json()["numbers"]
    (0.25, {'spectral_radius': 0.75})
    >>> CheckResult("no margin", "inconclusive", float("nan")).to_json()["margin"] is None
    True
    >>> CheckResult("typo", "ok", 1.0)
    Traceback (most recent call last):
        ...
    ValueError: status must be one of holds, violated, inconclusive; got 'ok'
    """

    name: str
    status: str
    margin: float
    numbers: dict[str, Any] = field(default_factory=dict)
    method: str = ""
    detail: str = ""

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(
                f"status must be one of {', '.join(STATUSES)}; got {self.status!r}"
            )
        object.__setattr__(self, "margin", float(self.margin))

    @property
    def holds(self) -> bool:
        """Whether the status is ``"holds"`` (inconclusive counts as not holding)."""
        return self.status == "holds"

    def to_json(self) -> dict[str, Any]:
        """A JSON-serialisable dict (:func:`adaug.io.to_jsonable`: non-finite numbers None).

        Returns
        -------
        dict
            ``name``, ``status``, ``margin``, ``numbers``, ``method``, ``detail``; arrays as
            lists, complex numbers as ``{"re", "im"}``, NaN and infinities as None.

        Raises
        ------
        TypeError
            When ``numbers`` holds an object the encoder cannot write.
        """
        return to_jsonable({"name": self.name, "status": self.status, "margin": self.margin,
                            "numbers": self.numbers, "method": self.method,
                            "detail": self.detail})
