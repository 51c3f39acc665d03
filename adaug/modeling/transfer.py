"""Transfer functions in the paper's factored form (eqs. (28), (30), (36), (38))."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from adaug.errors import DimensionError, ModelError


@dataclass(frozen=True)
class Factors:
    """``K prod(s^2 + 2 zeta w s + w^2) prod(s + c) / (s^k prod(...) prod(...))``.

    A SISO transfer function in the factored form of eqs. (28), (36) and (38), as
    :func:`factor` returns it and :func:`from_factors` takes it.

    Parameters
    ----------
    gain : float
        Ratio of the leading coefficients (``K_a`` of eq. (28)).
    integrators : int
        Number of poles at the origin (``k``).
    zero_pairs : tuple of (float, float)
        Complex zero pairs ``(zeta, omega)``, factors ``s^2 + 2 zeta omega s + omega^2``
        (``omega`` in rad/s), sorted by ``omega``.
    pole_pairs : tuple of (float, float)
        Complex pole pairs ``(zeta, omega)``, likewise.
    zero_reals : tuple of float
        Real zeros written as factors ``(s + c)`` (so ``c = -root``, 1/s), sorted.
    pole_reals : tuple of float
        Real poles other than the integrators, written as ``(s + c)``, sorted.
    """

    gain: float
    integrators: int
    zero_pairs: tuple[tuple[float, float], ...]
    pole_pairs: tuple[tuple[float, float], ...]
    zero_reals: tuple[float, ...]
    pole_reals: tuple[float, ...]

    def as_dict(self) -> dict:
        """The factors as a JSON-friendly dict.

        Returns
        -------
        dict
            Keys ``gain``, ``integrators``, ``zero_pairs`` and ``pole_pairs`` (lists of
            ``{"zeta", "omega"}``), ``zero_reals`` and ``pole_reals`` (lists).
        """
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

    Roots are found with ``numpy.roots``; a root counts as complex when its imaginary part
    exceeds ``1e-9`` times its magnitude.

    Parameters
    ----------
    tf : control.TransferFunction
        A SISO transfer function.
    origin_tol : float, default 1e-7
        Poles with ``abs(p) <= origin_tol`` (rad/s) count as integrators.

    Returns
    -------
    Factors
        Gain (ratio of the leading coefficients), integrators, pairs and real roots.

    Raises
    ------
    DimensionError
        When ``tf`` is not SISO.
    ModelError
        When ``tf`` is zero or has a zero at the origin.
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
    """Build ``K prod(zeros) / (s^k prod(poles))`` from the paper's parameters.

    The inverse of :func:`factor` (see :class:`Factors` for the factors' form).

    Parameters
    ----------
    gain : float
        ``K``, the ratio of the leading coefficients (``K_a`` of eq. (28)).
    integrators : int, default 0
        Number of poles at the origin.
    zero_pairs : sequence of (float, float), default ()
        ``(zeta, omega)`` of the complex zero pairs (``omega`` in rad/s).
    pole_pairs : sequence of (float, float), default ()
        ``(zeta, omega)`` of the complex pole pairs.
    zero_reals : sequence of float, default ()
        ``c`` of real zero factors ``(s + c)`` (1/s).
    pole_reals : sequence of float, default ()
        ``c`` of real pole factors ``(s + c)``.

    Returns
    -------
    control.TransferFunction
        The transfer function with monic factors times ``gain``.
    """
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
    """``lim_{s->0} s^k G(s)`` with ``k`` the number of integrators.

    Parameters
    ----------
    tf : control.TransferFunction
        A SISO transfer function.
    origin_tol : float, default 1e-7
        Poles with ``abs(p) <= origin_tol`` (rad/s) count as integrators.

    Returns
    -------
    float
        The low-frequency gain (units of the output per unit input per s^k).

    Raises
    ------
    DimensionError, ModelError
        As :func:`factor`.
    """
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

    A linear plant model for eq. (3) (``r = 2``, no zero dynamics) from a plant's transfer
    function, for :meth:`LinearNormalForm.from_transfer_function`.

    ``c`` is the real pole of ``tf`` next to its integrator and ``K = c * lim s G(s)``, so that
    ``K / (s (s + c))`` and ``G`` have the same asymptote ``lim s G(s) / s`` for ``s -> 0``.
    With several real poles, ``c`` is the smallest (the slowest). The paper's model (30) is
    determined in this spirit: its low-frequency gain matches that of (28).

    Parameters
    ----------
    tf : control.TransferFunction
        The plant's SISO transfer function ``G`` (e.g. from
        :meth:`LinearSystem.transfer_function`).

    Returns
    -------
    control.TransferFunction
        ``K / (s^2 + c s)``.

    Raises
    ------
    ModelError
        Unless ``tf`` has exactly one integrator and at least one real pole.

    Examples
    --------
    ``G = 2 / (s (s + 0.5) (s^2 + 2 s + 100))`` has ``lim s G(s) = 2 / (0.5 * 100) = 0.04``,
    so the model keeps ``c = 0.5`` and takes ``K = 0.5 * 0.04 = 0.02``:

    >>> import control
    >>> import numpy as np
    >>> from adaug.modeling import rigid_body_model
    >>> G = control.tf([2.0], np.polymul([1, 0.5, 0], [1, 2, 100]))
    >>> model = rigid_body_model(G)
    >>> model.num[0][0], model.den[0][0]
    (array([0.02]), array([1. , 0.5, 0. ]))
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
