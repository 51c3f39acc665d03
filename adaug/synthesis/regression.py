"""The regression law of the network: least squares on a disturbance-observer estimate of Delta_1.

``NNSettings(law="regression")`` replaces the gradient law (22) (measured in
``docs/learning.md``: at the gains its edge allows it tracks the current value of ``Delta_1``
like an integrator, and does not fit it as a function of ``eta``). Every sample ``k``:

1. **A disturbance observer on the error dynamics.** The reduced error dynamics (33) with the
   whole of ``u_ad`` known and ``Delta_1`` as an unknown constant input::

       [e; d]+ = Pa [e; d] + [Bd; 0] (u_l - u_lc + u_ad) + K (e_1 - Ca [e; d]),
       Pa = [[Ad, Bd], [0, 1]],  Ca = [c_m^T, 0],

   ``K`` placing ``eig(Pa - K Ca)`` at the design's error-observer eigenvalues and
   ``exp(-dob_bandwidth T)``. Since ``e' = A_m e + b_m (u_l - u_lc + u_ad - Delta_1)``,
   ``Delta_hat = -d_hat`` estimates ``Delta_1`` through a filter ``Q(z)`` of unit DC gain.
2. **The network fitted by least squares.** ``u_nn = M^T phi`` with fixed features ``phi =
   sigma(N_0^T eta)``; the regressor passed through the same filter, ``phi_f = Q(z) phi``
   (``phi``'s increments run through the observer's own error dynamics ``Pa - K Ca``), so that
   a lagged target is fitted with equally lagged features; ``M`` by recursive least squares
   with forgetting ``lambda = 1 - T / rls_time`` on ``M^T phi_f ~ Delta_hat``.
3. **Control.** ``u_ad = u_nn + (Delta_hat - M^T phi_f)``: the network's prediction, without
   lag, plus the observer's estimate of what it does not explain (an exogenous load, say).

With ``M`` frozen at ``M_0 = 0`` (the ``"nn-frozen"`` ablation) the element is the linear
disturbance observer alone, ``u_ad = Delta_hat``; so is the network's first-order model (the
``"nn-linearised"`` ablation: features fixed at their value at rest make ``u_nn`` and
``M^T phi_f`` equal). The loop's linear part, plant, controller, reference model and this
observer with ``u_ad = Delta_hat``, is what :func:`disturbance_observer_loop` assembles for
the stability check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from adaug.errors import ParameterError
from adaug.synthesis.adaptive_loop import linear_plant
from adaug.synthesis.poles import place_observer
from adaug.synthesis.sampled import zoh


@dataclass(frozen=True)
class DisturbanceObserver:
    """The disturbance observer of the regression law (module docstring, step 1).

    Made by :func:`disturbance_observer`.

    Parameters
    ----------
    Pa : ndarray, shape (m + 1, m + 1)
        ``[[Ad, Bd], [0, 1]]``.
    Ba : ndarray, shape (m + 1,)
        ``[Bd; 0]``: where the known input enters.
    Ca : ndarray, shape (m + 1,)
        ``[c_m^T, 0]``: the measured error ``e_1 = y_l - y``.
    K : ndarray, shape (m + 1,)
        The observer gain.
    bandwidth : float
        The extra pole's magnitude, 1/s.
    """

    Pa: np.ndarray
    Ba: np.ndarray
    Ca: np.ndarray
    K: np.ndarray
    bandwidth: float

    @property
    def error_matrix(self) -> np.ndarray:
        """``Pa - K Ca``: the observer's error dynamics, also the filter of the regressor."""
        return self.Pa - np.outer(self.K, self.Ca)

    @property
    def n(self) -> int:
        """``m + 1``."""
        return self.Pa.shape[0]

    def update(self, o: np.ndarray, e1: float, known: float) -> np.ndarray:
        """One sample: ``o+ = Pa o + Ba known + K (e1 - Ca o)``.

        Parameters
        ----------
        o : ndarray, shape (m + 1,)
            ``(e_hat, d_hat)``.
        e1 : float
            ``y_l - y`` (unit of the regulated output).
        known : float
            ``u_l - u_lc + u_ad`` (unit of ``u``).

        Returns
        -------
        ndarray, shape (m + 1,)
        """
        return self.Pa @ o + self.Ba * known + self.K * (e1 - self.Ca @ o)


def disturbance_observer(design) -> DisturbanceObserver:
    """The disturbance observer of ``design``'s regression law.

    Parameters
    ----------
    design : AugmentedDesign
        A design with the reduced-order error observer and no ``u_dc``.

    Returns
    -------
    DisturbanceObserver

    Raises
    ------
    ParameterError
        A full-order error observer or a ``u_dc`` compensator (the regression law is built on
        the reduced-order error dynamics (33) with ``u_ad`` known).

    Examples
    --------
    The observer's eigenvalues are the error observer's and ``exp(-bandwidth T)``:

    >>> import control
    >>> import numpy as np
    >>> from adaug.modeling import LinearNormalForm
    >>> from adaug.synthesis import (LinearController, NNSettings, augmented_design,
    ...                              disturbance_observer)
    >>> model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
    >>> ctl = LinearController.pole_placement(model, model.C, [-1, -2], [-5, -6])
    >>> nn = NNSettings(n_hidden=4, n_u=0, n_y=2, law="regression", init_scale=4.0)
    >>> d = augmented_design(model, ctl, nn=nn, observer_poles=[-20, -25])
    >>> dob = disturbance_observer(d)
    >>> dob.bandwidth                    # half the slowest error-observer pole
    10.0
    >>> z = np.sort(np.abs(np.linalg.eigvals(dob.error_matrix)))
    >>> bool(np.allclose(z, np.exp(-np.array([25.0, 20.0, 10.0]) * d.T)))
    True
    """
    if design.observer.kind != "reduced-order":
        raise ParameterError("law='regression' is built on the reduced-order error observer "
                             "(33); design with observer='reduced-order'")
    if design.compensator is not None:
        raise ParameterError("law='regression' has its own disturbance observer: design "
                             "without u_dc (u_dc=None)")
    m, T = design.model.m, design.T
    Ad, Bd = zoh(design.model.A, design.model.B[:, :1], T)
    Pa = np.block([[Ad, Bd], [np.zeros((1, m)), np.ones((1, 1))]])
    Ca = np.concatenate([design.C_meas[0], [0.0]])
    z_obs = np.asarray(design.observer.eigenvalues)
    bw = design.nn.dob_bandwidth
    if bw is None:
        bw = 0.5 * float(np.abs(np.log(z_obs.astype(complex)) / T).min())
    K = place_observer(Pa, Ca.reshape(1, -1), list(z_obs) + [np.exp(-float(bw) * T)],
                       name="disturbance-observer poles")[:, 0]
    for a in (Pa, Ca, K):
        a.setflags(write=False)
    Ba = np.concatenate([Bd[:, 0], [0.0]])
    Ba.setflags(write=False)
    return DisturbanceObserver(Pa, Ba, Ca, K, float(bw))


def disturbance_observer_loop(design, *, plant=None) -> np.ndarray:
    """The one-sample matrix of the linear part of the regression law's loop.

    Plant (the model, or a linear plant with first input ``u`` and the design's measured
    outputs), controller (7), reference model and the disturbance observer with ``u_ad =
    Delta_hat = -d_hat``, at ``y_c = 0``: the loop ``nn-frozen`` and ``nn-linearised`` run,
    and the one the network's prediction is added to.

    Parameters
    ----------
    design : AugmentedDesign
    plant : LinearSystem or control.StateSpace, optional

    Returns
    -------
    ndarray, shape (n_p + n_c + n + m + 1, n_p + n_c + n + m + 1)
    """
    dob = disturbance_observer(design)
    ctl, smp, m = design.controller, design.sampled, design.model.m
    if plant is None:
        Ap, Bp, Cp = design.model.A, design.model.B, design.C_meas
    else:
        Ap, Bp, Cp = linear_plant(plant, design.reference.p)
    Ad_p, Bd_p = zoh(Ap, Bp[:, :1], design.T)
    n_p, n_c, n = Ap.shape[0], ctl.n_c, design.reference.n
    sizes = (n_p, n_c, n, dob.n)
    cuts = np.cumsum((0,) + sizes)

    def step(s: np.ndarray) -> np.ndarray:
        xp, xc, xl, o = (s[cuts[i]:cuts[i + 1]] for i in range(4))
        y = Cp @ xp
        e = -y
        u_lc = ctl.c_c @ xc + ctl.d_c @ e
        y_l = design.C_meas @ xl[:m]
        u_l = ctl.c_c @ xl[m:] + ctl.d_c @ (-y_l)
        u_ad = -o[m]
        return np.concatenate([Ad_p @ xp + Bd_p[:, 0] * (u_lc - u_ad),
                               smp.Phi_c @ xc + smp.Gam_c @ e, smp.Abar_d @ xl,
                               dob.update(o, float((y_l - y)[0]), float(u_l - u_lc + u_ad))])

    return np.column_stack([step(c) for c in np.eye(int(cuts[-1]))])
