"""Transfer functions in the paper's factored form (eqs. (28), (30), (36), (38))."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from adaug.errors import DimensionError, ModelError


@dataclass(frozen=True)
class Factors:
    """``K prod(s^2 + 2 zeta w s + w^2) prod(s + c) / (s^k prod(...) prod(...))``.

    Attributes
    ----------
    gain : float
        Ratio of the leading coefficients (``K_a`` of eq. (28)).
    integrators : int
        Number of poles at the origin (``k``).
    zero_pairs, pole_pairs : tuple of (zeta, omega)
        Complex pairs (``omega`` in rad/s), sorted by ``omega``.
    zero_reals, pole_reals : tuple of float
        Real roots ``c`` written as factors ``(s + c)`` (so ``c = -root``), sorted.
    """

    gain: float
    integrators: int
    zero_pairs: tuple[tuple[float, float], ...]
    pole_pairs: tuple[tuple[float, float], ...]
    zero_reals: tuple[float, ...]
    pole_reals: tuple[float, ...]

    def as_dict(self) -> dict:
        return {
            "gain": self.gain, "integrators": self.integrators,
            "zero_pairs": [{"zeta": z, "omega": w} for z, w in self.zero_pairs],
            "pole_pairs": [{"zeta": z, "omega": w} for z, w in self.pole_pairs],
            "zero_reals": list(self.zero_reals), "pole_reals": list(self.pole_reals),
        }


def _siso(tf: control.TransferFunction) -> tuple[np.ndarray, np.ndarray]:
    if tf.ninputs != 1 or tf.noutputs != 1:
        raise DimensionError(f"need a SISO transfer function, got {tf.noutputs}x{tf.ninputs}")
    num = np.trim_zeros(np.atleast_1d(np.asarray(tf.num[0][0], dtype=float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(tf.den[0][0], dtype=float)), "f")
    if num.size == 0:
        raise ModelError("the transfer function is zero")
    return num, den


def _split(roots: np.ndarray, origin_tol: float):
    pairs, reals, k = [], [], 0
    for p in roots:
        if abs(p) <= origin_tol:
            k += 1
        elif abs(p.imag) > 1e-9 * abs(p):
            if p.imag > 0:
                w = abs(p)
                pairs.append((float(-p.real / w), float(w)))
        else:
            reals.append(float(-p.real))
    return sorted(pairs, key=lambda t: t[1]), sorted(reals), k


def factor(tf: control.TransferFunction, *, origin_tol: float = 1e-7) -> Factors:
    """Factor a SISO transfer function as the paper writes it.

    Poles with ``|p| <= origin_tol`` (rad/s) count as integrators.
    """
    num, den = _siso(tf)
    zp, zr, zk = _split(np.roots(num), origin_tol)
    pp, pr, pk = _split(np.roots(den), origin_tol)
    if zk:
        raise ModelError(f"the transfer function has {zk} zero(s) at the origin")
    return Factors(gain=float(num[0] / den[0]), integrators=pk, zero_pairs=tuple(zp),
                   pole_pairs=tuple(pp), zero_reals=tuple(zr), pole_reals=tuple(pr))


def from_factors(gain: float, *, integrators: int = 0, zero_pairs=(), pole_pairs=(),
                 zero_reals=(), pole_reals=()) -> control.TransferFunction:
    """Build ``K prod(zeros) / (s^k prod(poles))`` from the paper's parameters."""
    def poly(pairs, reals, k=0):
        p = np.array([1.0])
        for z, w in pairs:
            p = np.polymul(p, [1.0, 2 * z * w, w * w])
        for c in reals:
            p = np.polymul(p, [1.0, c])
        return np.polymul(p, np.r_[1.0, np.zeros(k)])
    return control.tf(gain * poly(zero_pairs, zero_reals), poly(pole_pairs, pole_reals,
                                                                   integrators))


def low_frequency_gain(tf: control.TransferFunction, *, origin_tol: float = 1e-7) -> float:
    """``lim_{s->0} s^k G(s)`` with ``k`` the number of integrators."""
    num, den = _siso(tf)
    f = factor(tf, origin_tol=origin_tol)
    k = f.integrators
    # remove the k smallest-magnitude roots of the denominator (the integrators)
    roots = np.roots(den)
    keep = roots[np.argsort(np.abs(roots))][k:]
    den_red = den[0] * np.real(np.poly(keep))
    return float(np.polyval(num, 0.0) / np.polyval(den_red, 0.0))


def rigid_body_model(tf: control.TransferFunction) -> control.TransferFunction:
    """The model ``K / (s (s + c))`` of eq. (30) that matches the low-frequency behaviour.

    ``c`` is the real pole of ``tf`` next to its integrator and ``K = c * lim s G(s)``, so that
    ``K / (s (s + c))`` and ``G`` have the same asymptote ``lim s G(s) / s`` for ``s -> 0``.

    Raises
    ------
    ModelError
        Unless ``tf`` has exactly one integrator and at least one real pole.
    """
    f = factor(tf)
    if f.integrators != 1 or not f.pole_reals:
        raise ModelError(
            "a rigid-body model K/(s(s+c)) needs a transfer function with one integrator and a "
            f"real pole; this one has {f.integrators} integrator(s), real poles {f.pole_reals}"
        )
    c = min(f.pole_reals)
    K = c * low_frequency_gain(tf)
    return control.tf([K], [1.0, c, 0.0])
