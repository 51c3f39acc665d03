"""The digital implementation of a design: zero-order-hold discretisations at the sample time T.

The controller runs every ``T`` seconds and holds its output over the sample, so at the sample
instants the plant model (3) is exactly::

    x_(k+1) = Ad x_k + Bd u_k,        Ad = exp(A T),  Bd = int_0^T exp(A s) ds B.

The linear controller (7) runs as the zero-order-hold discretisation of its own equations (its
input ``e = r - y`` held over the sample, as a digital controller holds it)::

    x_c,(k+1) = Phi_c x_c,k + Gam_c e_k + Gam_r y_c,k,   u_lc,k = c_c^T x_c,k + d_c e_k + d_r y_c,k

(``Gam_r``, ``d_r``: the command's own input of a two-degree-of-freedom controller, zero for
(7)). The reference model (8) is the sampled loop of the two, ``x_l,(k+1) = Abar_d x_l,k +
bbar_r,d y_c,k`` with::

    Abar_d = [[Ad - Bd d_c^T C_meas,  Bd c_c^T],
              [-Gam_c C_meas,          Phi_c   ]],
    bbar_r,d = [Bd (d_c1 + d_r); Gam_c[:, 0] + Gam_r],

so that a plant equal to its model, with the adaptive element off, gives ``y = y_l`` at every
sample exactly (``E = 0``): the error (13) is then caused only by what the model does not
describe. The error dynamics (14) become ``E_(k+1) = Abar_d E_k + bbar_d (u_ad,k - ...)`` with
``bbar_d = [Bd; 0]``, and the error observers of :mod:`adaug.synthesis.observer` are designed
on these matrices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from adaug.errors import DimensionError
from adaug.synthesis.reference_model import ReferenceModel


def zoh(A, B, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation ``x+ = Phi x + Gamma v`` of ``x' = A x + B v``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Continuous-time matrix (1/s).
    B : array_like, shape (n, k) or (n,)
        Input matrix.
    T : float
        Sample time (s), finite and > 0.

    Returns
    -------
    Phi : ndarray, shape (n, n)
    Gamma : ndarray, shape (n, k)
    """
    if not (math.isfinite(T) and T > 0):
        raise DimensionError(f"the sample time T must be finite and > 0 s; found {T}")
    A = np.asarray(A, dtype=float)
    n = A.shape[0] if A.ndim == 2 else int(A.size > 0)
    A = A.reshape(n, n)
    B = np.asarray(B, dtype=float)
    k = (B.shape[1] if B.ndim == 2 else 1) if n == 0 else B.size // n
    B = B.reshape(n, k)
    big = np.zeros((n + k, n + k))
    big[:n, :n] = A
    big[:n, n:] = B
    E = sla.expm(big * T)
    return E[:n, :n], E[:n, n:]


@dataclass(frozen=True)
class SampledReference:
    """The model, the controller and the reference model sampled at ``T`` (module docstring).

    Made by :func:`sample_reference`; the matrices the error observers are designed on.

    Parameters
    ----------
    T : float
        Sample time (s).
    Ad : ndarray, shape (m, m)
        ``exp(A T)``: the plant model (3) under zero-order hold.
    Bd : ndarray, shape (m,)
        ``int_0^T exp(A s) ds B``: its input vector.
    Phi_c : ndarray, shape (n_c, n_c)
        ``exp(A_c T)``: the controller (7) under zero-order hold of ``e``.
    Gam_c : ndarray, shape (n_c, p)
        The controller's sampled error input.
    Abar_d : ndarray, shape (m + n_c, m + n_c)
        The sampled reference model (8) (module docstring; not ``exp(Abar T)``).
    bbar_r_d : ndarray, shape (m + n_c,)
        Its command input.
    bbar_d : ndarray, shape (m + n_c,)
        ``[Bd; 0]``: where ``u_ad`` (held over the sample) enters the sampled error dynamics.
    Gam_r : ndarray, shape (n_c,), optional
        The controller's sampled command input ``b_r`` (two degrees of freedom); zeros by
        default.
    """

    T: float
    Ad: np.ndarray
    Bd: np.ndarray
    Phi_c: np.ndarray
    Gam_c: np.ndarray
    Abar_d: np.ndarray
    bbar_r_d: np.ndarray
    bbar_d: np.ndarray
    Gam_r: np.ndarray | None = None

    @property
    def spectral_radius(self) -> float:
        """``max |eig(Abar_d)|`` (< 1: the sampled reference model is stable)."""
        return float(np.abs(np.linalg.eigvals(self.Abar_d)).max(initial=0.0))


def sample_reference(reference: ReferenceModel, T: float) -> SampledReference:
    """Sample the model, the controller and the reference model of ``reference`` at ``T`` (s).

    Parameters
    ----------
    reference : ReferenceModel
        The continuous reference model (8) with its model and controller.
    T : float
        Sample time (s), finite and > 0.

    Returns
    -------
    SampledReference
        The zero-order-hold matrices (module docstring), read-only.

    Raises
    ------
    DimensionError
        When ``T`` is not finite and positive.
    """
    mdl, ctl, C = reference.model, reference.controller, reference.C_meas
    Ad, Bd = zoh(mdl.A, mdl.B, T)
    Phi_c, Gam_c = zoh(ctl.A_c, ctl.b_c, T)
    Bd = Bd[:, 0]
    Abar_d = np.block([[Ad - np.outer(Bd, ctl.d_c) @ C, np.outer(Bd, ctl.c_c)],
                       [-Gam_c @ C, Phi_c]])
    Gam_r = zoh(ctl.A_c, ctl.b_r.reshape(-1, 1), T)[1][:, 0]
    bbar_r_d = np.concatenate([Bd * (ctl.d_c[0] + ctl.d_r), Gam_c[:, 0] + Gam_r])
    bbar_d = np.concatenate([Bd, np.zeros(ctl.n_c)])
    for a in (Ad, Bd, Phi_c, Gam_c, Abar_d, bbar_r_d, bbar_d, Gam_r):
        a.setflags(write=False)
    return SampledReference(float(T), Ad, Bd, Phi_c, Gam_c, Abar_d, bbar_r_d, bbar_d, Gam_r)


def sample_compensator(compensator, T: float) -> tuple[np.ndarray, np.ndarray]:
    """``(Phi_dc, Gam_dc)``: the compensator (24) under zero-order hold of ``z`` at ``T``.

    Parameters
    ----------
    compensator : ErrorCompensator
        The additional controller ``u_dc`` (24).
    T : float
        Sample time (s), finite and > 0.

    Returns
    -------
    Phi_dc : ndarray, shape (n_dc, n_dc)
        ``exp(A_dc T)``.
    Gam_dc : ndarray, shape (n_dc, p + n_c)
        The sampled input matrix of ``z``.

    Raises
    ------
    DimensionError
        When ``T`` is not finite and positive.
    """
    return zoh(compensator.A_dc, compensator.B_dc, T)
