"""The linear baseline with integral action: what a linear engineer adds instead of adaptation.

The ablation ``"linear-integral"`` runs the design's own controller ``C(s)`` (7) with integral
action in series at the plant input::

    u = C_I(s) e,   C_I(s) = C(s) (s + omega_i) / s,   i.e.   u = u_lc + omega_i * int u_lc dt

(a PI stage behind the controller, the classical way to remove the steady-state error a
constant input disturbance such as Coulomb friction leaves). The integral zero sits a factor
:data:`CROSSOVER_FACTOR` below the gain crossover ``omega_c`` of the loop ``L(s) = C(s) G(s)``
broken at the plant input (``G`` the design's model), where it adds about
``atan(1 / CROSSOVER_FACTOR)`` = 11 degrees of phase lag at ``omega_c``: the closed-loop
bandwidth stays that of the design. If the loop with the model is not Hurwitz with that zero,
``omega_i`` is halved until it is. A controller that already integrates (a pole of ``C`` at
``s = 0``) is run as it is (``omega_i = 0``).

Since the reference model ``y_l`` is the design's (model and ``C``), the baseline is measured
against the same ``y_l`` as every other mode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from adaug.errors import DesignInfeasible

#: ``omega_c / omega_i``: the integral zero this factor below the gain crossover (the
#: textbook PI placement, e.g. Astrom & Murray, Feedback Systems, sec. 11.3: a zero well
#: below crossover keeps its phase margin)
CROSSOVER_FACTOR = 5.0

#: halvings of ``omega_i`` tried before the baseline is declared impossible
_MAX_HALVINGS = 40


@dataclass(frozen=True)
class IntegralBaseline:
    """The integral action added by the ``"linear-integral"`` ablation.

    Made by :func:`integral_baseline`.

    Parameters
    ----------
    omega_i : float
        ``omega_i`` of ``C(s) (s + omega_i) / s``, rad/s; 0 when the controller already
        integrates.
    omega_c : float
        The gain crossover of ``L = C G`` at the plant input used to place it, rad/s (NaN
        when the controller already integrates).
    eigenvalues : ndarray, shape (m + n_c + 1,)
        The continuous closed loop of the model under ``C_I`` (1/s); the controller's own
        loop when ``omega_i = 0``.
    reason : str
        How ``omega_i`` was chosen.
    """

    omega_i: float
    omega_c: float
    eigenvalues: np.ndarray
    reason: str


def _loop_gain(design, w: np.ndarray) -> np.ndarray:
    """``|L(j w)|``, ``L = C(s) G(s)`` at the plant input (scalar: ``C`` is 1 x p)."""
    A, B, Cm = design.model.A, design.model.B[:, :1], design.C_meas
    ctl = design.controller
    n, nc = A.shape[0], ctl.n_c
    out = np.empty(w.size)
    for i, wi in enumerate(w):
        G = Cm @ np.linalg.solve(1j * wi * np.eye(n) - A, B)
        Cs = ctl.d_c.reshape(1, -1).astype(complex)
        if nc:
            Cs = Cs + ctl.c_c.reshape(1, -1) @ np.linalg.solve(1j * wi * np.eye(nc) - ctl.A_c,
                                                               ctl.b_c)
        out[i] = abs((Cs @ G).item())
    return out


def _closed_loop(design, omega_i: float) -> np.ndarray:
    """The closed loop of the model, controller and ``x_i' = omega_i u_lc``, ``u = u_lc +
    x_i`` (``y_c = 0``), as one matrix on ``(x, x_c, x_i)``."""
    A, b, Cm = design.model.A, design.model.B[:, 0], design.C_meas
    ctl = design.controller
    n, nc = A.shape[0], ctl.n_c
    # u_lc = c_c x_c - d_c C x
    ulc = np.concatenate([-(ctl.d_c.reshape(1, -1) @ Cm).ravel(), ctl.c_c.ravel(), [0.0]])
    M = np.zeros((n + nc + 1, n + nc + 1))
    M[:n, :n] = A
    M[:n] += np.outer(b, ulc)
    M[:n, -1] += b
    M[n:n + nc, :n] = -ctl.b_c @ Cm
    M[n:n + nc, n:n + nc] = ctl.A_c
    M[-1] = omega_i * ulc
    return M


def integral_baseline(design) -> IntegralBaseline:
    """The integral action of the ``"linear-integral"`` ablation for ``design`` (module text).

    Parameters
    ----------
    design : AugmentedDesign
        Its model (``G``) and linear controller (``C``).

    Returns
    -------
    IntegralBaseline
        ``omega_i`` (rad/s), the crossover it was placed from and the closed loop's poles.

    Raises
    ------
    DesignInfeasible
        When no ``omega_i > 0`` down to ``omega_c / (5 * 2^40)`` keeps the model's loop
        Hurwitz (the controller's own loop is then not Hurwitz either).

    Examples
    --------
    A lead controller on ``1/s^2``: the integral zero sits a fifth of the crossover, and the
    loop with it stays stable:

    >>> import control
    >>> import numpy as np
    >>> from adaug.modeling import LinearNormalForm
    >>> from adaug.synthesis import (LinearController, NNSettings, augmented_design,
    ...                              integral_baseline)
    >>> model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
    >>> ctl = LinearController.pole_placement(model, model.C, [-1, -2], [-5, -6])
    >>> d = augmented_design(model, ctl, nn=NNSettings(n_hidden=3), observer_poles=[-20, -25])
    >>> ib = integral_baseline(d)
    >>> bool(np.isclose(ib.omega_i, ib.omega_c / 5)), bool(np.all(ib.eigenvalues.real < 0))
    (True, True)
    """
    ctl = design.controller
    if ctl.n_c:
        lam = np.linalg.eigvals(ctl.A_c)
        scale = max(1.0, float(np.abs(ctl.A_c).max()))
        if np.any(np.abs(lam) <= 1e-9 * scale):
            return IntegralBaseline(0.0, math.nan, np.linalg.eigvals(_closed_loop(design, 0.0)),
                                    "the controller already integrates (a pole at s = 0): "
                                    "run as it is")
    lam_ref = np.abs(np.linalg.eigvals(design.reference.Abar))
    lam_ref = lam_ref[lam_ref > 0]
    lo = float(lam_ref.min()) if lam_ref.size else 1.0
    hi = float(lam_ref.max()) if lam_ref.size else 1.0
    w = np.logspace(math.log10(lo) - 3, math.log10(hi) + 2, 2000)
    mag = _loop_gain(design, w)
    cross = np.flatnonzero((mag[:-1] >= 1.0) & (mag[1:] < 1.0))
    if cross.size:
        i = int(cross[0])
        # log-linear interpolation of |L| = 1 between the two grid points
        a, b = math.log(mag[i]), math.log(mag[i + 1])
        wc = float(w[i] * (w[i + 1] / w[i]) ** (a / (a - b)))
        how = f"a factor {CROSSOVER_FACTOR:g} below the gain crossover {wc:.4g} rad/s of C G"
    else:
        wc = lo
        how = (f"a factor {CROSSOVER_FACTOR:g} below the slowest reference-model pole "
               f"{wc:.4g} rad/s (|C G| does not cross 1)")
    wi = wc / CROSSOVER_FACTOR
    for halvings in range(_MAX_HALVINGS + 1):
        eig = np.linalg.eigvals(_closed_loop(design, wi))
        if np.all(eig.real < 0):
            note = "" if halvings == 0 else f", halved {halvings} time(s) to keep it Hurwitz"
            return IntegralBaseline(wi, wc, eig, f"omega_i = {wi:.4g} rad/s, {how}{note}")
        wi /= 2.0
    raise DesignInfeasible(
        f"no integral action C(s) (s + omega_i)/s with omega_i down to {wi:.3g} rad/s keeps "
        "the model's loop Hurwitz; the linear-integral ablation needs a controller whose own "
        "loop with the model is stable")
