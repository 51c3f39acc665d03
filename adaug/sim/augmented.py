"""The augmented controller of a design, sampled: reference model, controller, observer, NN.

Every sample ``k`` (period ``T``), with the measured outputs ``y_k`` and the command::

    y_l     = C_meas x_l,m                 reference-model outputs (8)
    u_lc    = c_c^T x_c + d_c (r - y_k)    linear controller (7), r = (y_c, 0, ...)
    z       = (y_l - y_k, x_cl - x_c)      available error signals (15)
    E_hat   = (e_hat, x_cl - x_c)          reduced observer (34), or the full one (21)
    u_dc    = c_dc^T x_dc + d_dc z         optional compensator (24)
    eta     = (1, u(t), u(t - d), ..., y(t), y(t - d), ...)       (19)
    u_nn    = M^T sigma(N^T eta)           (20)
    u       = u_lc - g (u_nn + u_dc)       (11), (23); g = 1 while the adaptive element is on
    w       = (E_hat, x_dc)^T P b_error    the adaptation signal of (22) (P of L with u_dc)

then the reference model, the controller and u_dc advance by the sampled matrices of the
design (:mod:`adaug.synthesis.sampled`: the reference model is the sampled loop of the model
and the controller, so a plant equal to its model gives ``y = y_l`` at the samples), the error
observer exactly as designed in discrete time (:mod:`adaug.synthesis.observer`), and the
weights by one forward-Euler step of the corrected law (22) (``T Gamma k`` is at most 0.18 for
the paper's settings, far inside Euler's stability limit of 2). The buffers of (19) keep every
sample, so ``u(t - j d)`` is ``u_(k - j D)`` with ``D = d / T``; ``u(t)`` itself is the
previous sample's input
(``u_in_eta = "previous"``) or the converged fixed point (``"fixed-point"``, unrolled
``fixed_point_maxiter`` times; the last step is recorded and checked after the run).

Modes: ``"adaptive"`` (as above), ``"nn-frozen"`` (the same controller with the weights frozen
at their initial values: ``u = u_lc - g (u_nn(M_0, N_0) + u_dc)``, the ablation that shows what
adaptation adds), ``"nn-linearised"`` (the network replaced by its first-order model about the
initial weights, :func:`adaug.synthesis.linearised_network`: ``u_nn = sigma_0^T M`` and
``M+ = M - T g Gamma_M (s_0 w + k M)``, ``N`` frozen; the leaky integrator the edge check
analyses, the ablation that shows what the network's nonlinearity adds), ``"linear"``
(``u = u_lc``, weights frozen), ``"linear-integral"`` (the same controller with integral action
in series, ``u = u_lc + x_i``, ``x_i+ = x_i + T omega_i u_lc``,
:func:`adaug.synthesis.integral_baseline`: the competent linear baseline) and ``"open"``
(``u = 0``); in every mode the reference model and the observer run, so ``y_l`` is recorded.
The command input of the controller is ``w = (y_c, g)``; with ``tunable=True`` it is
``w = (y_c, g, Gamma_M, Gamma_N, k)`` so that the adaptation gains and the sigma-modification
are run-time parameters (FMU parameters ``Gamma_M``, ``Gamma_N``, ``k_sigma``).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi
import numpy as np

from adaug.errors import DesignInfeasible, DimensionError, ParameterError, UnknownNameError
from adaug.synthesis.design import AugmentedDesign
from adaug.synthesis.integral_baseline import integral_baseline
from adaug.synthesis.nn import linearised_network, nn_output, solve_control, weight_derivatives
from adaug.synthesis.regression import DisturbanceObserver, disturbance_observer
from adaug.synthesis.sampled import sample_compensator

#: the controller modes of :func:`controller_function` (and of ``simulate_design(mode=...)``):
#: the design adapting (law (22)), the network frozen at its initial weights, the network
#: replaced by its first-order model, the linear controller alone (``u = u_lc``), the linear
#: controller with integral action in series, and the open loop (``u = 0``); the reference
#: model and the observer run in every mode
MODES = ("adaptive", "nn-frozen", "nn-linearised", "linear", "linear-integral", "open")

#: the modes in which the adaptive element (gated by ``g``) acts on ``u``
_GATED = ("adaptive", "nn-frozen", "nn-linearised")

#: names (and widths, filled in per design) of what the controller records each sample
RECORD = ("u_lc", "u_ad", "u_nn", "u_dc", "y_l", "norm_M", "norm_N", "w", "fp_step")


@dataclass(frozen=True)
class SampledController:
    """The discrete-time matrices and state layout of a design's augmented controller.

    Built by :func:`sampled_controller`; :func:`controller_function` turns it into the CasADi
    function of one sample. ``n = m + n_c`` is the size of the reference model (8), ``p`` the
    number of measured outputs, ``n_o`` the size of the observer state.

    Parameters
    ----------
    design : AugmentedDesign
        The design it samples (its sample time ``T``, network and gains).
    Phi_l, Gam_l : numpy.ndarray, shapes (n, n) and (n, 1)
        The sampled reference model (8): ``x_l+ = Phi_l x_l + Gam_l y_c``.
    Phi_c, Gam_c : numpy.ndarray, shapes (n_c, n_c) and (n_c, p)
        The sampled controller (7): ``x_c+ = Phi_c x_c + Gam_c (r - y)``.
    Phi_o, Gam_o : numpy.ndarray, shapes (n_o, n_o) and (n_o, 1 + n_meas)
        The error observer, designed in discrete time: ``o+ = Phi_o o + Gam_o (known,
        measured error)`` with ``Phi_o = Phi - K C_o`` and ``Gam_o = [Gamma, K]``. Reduced
        order ((33)-(34)): ``n_o = m``, the measured error is ``y_l - y`` (``n_meas = p``);
        full order ((21)): ``n_o = n``, it is ``z`` of (15) (``n_meas = p + n_c``).
    Phi_dc, Gam_dc : numpy.ndarray, shapes (n_dc, n_dc) and (n_dc, p + n_c)
        The sampled compensator (24): ``x_dc+ = Phi_dc x_dc + Gam_dc z``; ``n_dc = 0`` when
        the design has none.
    D : int
        The NN delay ``d`` of (19) in samples, ``d / T``.
    layout : tuple of (str, int)
        The controller state ``c`` as (name, width) in order: ``x_l``, ``x_c``, ``obs``,
        ``x_dc``, ``x_i`` (the integral of the ``"linear-integral"`` mode, 1), ``M``, ``N``
        (column-major), ``ubuf`` (past inputs, newest first), ``ybuf`` (past outputs of
        ``eta``, newest first per output).
    sigma_0, s_0 : numpy.ndarray, shape (n_h,)
        The network's first-order model of the ``"nn-linearised"`` mode
        (:func:`adaug.synthesis.linearised_network`); NaN when ``M_0 != 0``.
    dob : DisturbanceObserver, optional
        The disturbance observer of ``law="regression"``
        (:func:`adaug.synthesis.disturbance_observer`); its state ``dob``, the previous
        features ``phi_prev``, the regressor filter ``Xf`` ((m + 1) x n_h, column-major) and the
        least-squares covariance ``Pr`` (n_h x n_h) are the last four parts of ``layout``
        (width 0 with the gradient law).
    """

    design: AugmentedDesign
    Phi_l: np.ndarray
    Gam_l: np.ndarray
    Phi_c: np.ndarray
    Gam_c: np.ndarray
    Phi_o: np.ndarray
    Gam_o: np.ndarray
    Phi_dc: np.ndarray
    Gam_dc: np.ndarray
    D: int
    layout: tuple[tuple[str, int], ...]
    sigma_0: np.ndarray
    s_0: np.ndarray
    dob: DisturbanceObserver | None = None

    @property
    def T(self) -> float:
        """The sample time ``design.T``, s."""
        return self.design.T

    @property
    def n_state(self) -> int:
        """The length of the controller state ``c``: the sum of the widths of ``layout``."""
        return sum(w for _, w in self.layout)

    @property
    def record_layout(self) -> tuple[tuple[str, int], ...]:
        """What the controller records each sample, as (name, width) in order.

        ``u_lc``, ``u_ad``, ``u_nn``, ``u_dc`` (units of the plant input), ``y_l`` (width
        ``p``), ``norm_M``, ``norm_N`` (after the sample), ``w`` (the adaptation signal of
        (22)) and ``fp_step`` (last step of the fixed-point iteration, 0 without it).
        """
        p = self.design.reference.p
        return tuple((k, p if k == "y_l" else 1) for k in RECORD)

    def slices(self) -> dict[str, slice]:
        """Where each part of ``layout`` sits in the controller state.

        Returns
        -------
        dict of str to slice
            ``{name: slice}`` into a vector of length :attr:`n_state`.
        """
        out, i = {}, 0
        for k, w in self.layout:
            out[k] = slice(i, i + w)
            i += w
        return out

    def initial_state(self, x_l0=None) -> np.ndarray:
        """The controller state at the start of a run.

        Zero linear states, observer, compensator and buffers; the network's initial weights
        (``design.nn.initial_weights()``).

        Parameters
        ----------
        x_l0 : array_like, shape (n,), optional
            Initial reference-model state (default zero).

        Returns
        -------
        numpy.ndarray, shape (n_state,)
            The state ``c`` in the order of ``layout``.
        """
        c = np.zeros(self.n_state)
        s = self.slices()
        M0, N0 = self.design.nn.initial_weights()
        c[s["M"]] = M0
        c[s["N"]] = N0.reshape(-1, order="F")
        if self.dob is not None:  # the least squares start from P_0 = rls_p0 I
            nn = self.design.nn
            c[s["Pr"]] = (nn.rls_p0 * np.eye(nn.n_hidden)).reshape(-1)
            c[s["phi_prev"]] = self.sigma_0
        if x_l0 is not None:
            c[s["x_l"]] = np.asarray(x_l0, dtype=float)
        return c


def sampled_controller(design: AugmentedDesign) -> SampledController:
    """Discretise a design at its sample time ``design.T``.

    The reference model and the controller are the sampled matrices of the design
    (:mod:`adaug.synthesis.sampled`), the observer is the design's discrete-time one, the
    compensator (24) is sampled by zero-order hold; the buffers of (19) keep every sample.

    Parameters
    ----------
    design : AugmentedDesign
        The augmented design.

    Returns
    -------
    SampledController
        Its matrices and the layout of the controller state.
    """
    ref, obs, nn, T, smp = design.reference, design.observer, design.nn, design.T, design.sampled
    ctl = design.controller
    Phi_l, Gam_l = smp.Abar_d, smp.bbar_r_d.reshape(-1, 1)
    Phi_c, Gam_c = smp.Phi_c, smp.Gam_c
    Phi_o, Gam_o = obs.error_matrix, np.hstack([obs.Gamma.reshape(-1, 1), obs.K])
    comp = design.compensator
    if comp is not None:
        Phi_dc, Gam_dc = sample_compensator(comp, T)
    else:
        Phi_dc, Gam_dc = np.zeros((0, 0)), np.zeros((0, ref.Cbar.shape[0]))
    D = nn.delay_steps(T)
    n_u_buf = max(1, (nn.n_u - 1) * D)
    n_y_buf = max(0, (nn.n_y - 1) * D) * len(nn.outputs)
    dob = disturbance_observer(design) if nn.law == "regression" else None
    n_a, n_h = (dob.n, nn.n_hidden) if dob else (0, 0)
    layout = (("x_l", ref.n), ("x_c", ctl.n_c), ("obs", obs.n), ("x_dc", Phi_dc.shape[0]),
              ("x_i", 1), ("M", nn.n_hidden), ("N", nn.n_eta * nn.n_hidden),
              ("ubuf", n_u_buf), ("ybuf", n_y_buf), ("dob", n_a), ("phi_prev", n_h),
              ("Xf", n_a * n_h), ("Pr", n_h * n_h))
    try:
        sig0, s0 = linearised_network(nn)
    except ParameterError:  # M_0 != 0: the nn-linearised mode refuses it (controller_function)
        sig0 = s0 = np.full(nn.n_hidden, np.nan)
    return SampledController(design, Phi_l, Gam_l, Phi_c, Gam_c, Phi_o, Gam_o, Phi_dc, Gam_dc,
                             D, layout, sig0, s0, dob)


def check_mode(mode: str) -> None:
    """Raise :class:`~adaug.errors.UnknownNameError` unless ``mode`` is one of :data:`MODES`."""
    if mode not in MODES:
        raise UnknownNameError(f"unknown mode {mode!r}; use one of {', '.join(MODES)}")


# --------------------------------------------------------------------------- CasADi
def controller_function(sc: SampledController, mode: str = "adaptive", *,
                        tunable: bool = False) -> casadi.Function:
    """The augmented controller's sample as a CasADi function ``ctrl(c, y, w)``.

    One sample of the module description: the linear controller (7) and the reference model
    (8), the error observer (reduced, (33)-(34), or full, (21)), the optional compensator
    (24), the network (19)-(20) and ``u = u_lc - g (u_nn + u_dc)`` of (11) and (23); then
    the linear states and buffers advance by one sample and the weights by one forward-Euler
    step of the corrected law (22), in ``"adaptive"`` mode only and scaled by ``g``.

    Parameters
    ----------
    sc : SampledController
        The discretised design (:func:`sampled_controller`).
    mode : str, default "adaptive"
        One of :data:`MODES`. ``"adaptive"``: as above; ``"nn-frozen"``: the same ``u`` with
        the weights kept at their values in ``c``; ``"nn-linearised"``: the network's
        first-order model (module docstring); ``"linear"``: ``u = u_lc`` (weights kept);
        ``"linear-integral"``: ``u = u_lc + x_i`` with integral action in series; ``"open"``:
        ``u = 0``. The reference model and the observer run in every mode.
    tunable : bool, default False
        False: the command input is ``w = (y_c, g)`` and the gains of (22) are those of
        ``sc.design.nn``. True: ``w = (y_c, g, Gamma_M, Gamma_N, k)``, the adaptation gains
        and the sigma-modification constant as run-time inputs.

    Returns
    -------
    casadi.Function
        The SX function ``adaug_ctrl_<mode>`` (``-`` written ``_``) with inputs ``c``
        (``sc.n_state``, the state of ``sc.layout``), ``y`` (``p`` measured outputs, their
        units) and ``w`` (2 or 5 entries; ``y_c`` in the unit of the regulated output, the
        gate ``g``: 1 adaptive element on, 0 off), and outputs ``u`` (1, unit of the plant
        input, to hold over the sample), ``c_next`` (``sc.n_state``) and ``record`` (the
        signals of ``sc.record_layout``).

    Raises
    ------
    UnknownNameError
        ``mode`` is not one of :data:`MODES`.
    """
    check_mode(mode)
    if mode == "nn-linearised":
        _check_linearised(sc)
    # the frequency sweep of integral_baseline (about 0.1 s) only for the mode that uses it
    omega_i = _omega_i(sc.design) if mode == "linear-integral" else 0.0
    SX = casadi.SX
    c, y = SX.sym("c", sc.n_state), SX.sym("y", sc.design.reference.p)
    w = SX.sym("w", 5 if tunable else 2)
    s = _split_state(sc, c)
    lin = _linear_signals(sc, s, y, w[0])
    g = w[1] if mode in _GATED else 0.0 * w[1]
    learn = 1.0 if mode in ("adaptive", "nn-linearised") else 0.0
    ulc = lin["ulc"]
    if sc.dob is not None:  # law="regression" (adaug.synthesis.regression)
        unn, uad, M_next, reg_next = _regression(sc, s, y, lin, g, learn, mode)
        N_next, ws, fp_step = s["N"], _adaptation_signal(sc, s, lin), SX(0)
    else:
        if mode == "nn-linearised":
            unn, net, fp_step = casadi.dot(SX(sc.sigma_0), s["M"]), None, SX(0)
        else:
            unn, net, fp_step = _network_output(sc, s, y, ulc, lin["udc"], g)
        uad = g * (unn + lin["udc"])
        nn = sc.design.nn
        gains = (w[2], w[3], w[4]) if tunable else (nn.gamma_M, nn.gamma_N, nn.k)
        M_next, N_next, ws = _weights_next(sc, s, lin, net, g, learn, gains)
        reg_next = (s["dob"], s["phi_prev"], s["Xf"], s["Pr"])  # empty with this law
    u = {"linear": ulc, "linear-integral": ulc + s["x_i"], "open": SX(0)}.get(mode, ulc - uad)
    x_i_next = s["x_i"] + (sc.T * omega_i * ulc if mode == "linear-integral" else 0)
    c_next = casadi.vertcat(*_linear_states_next(sc, s, lin, w[0], g), x_i_next, M_next,
                            casadi.reshape(N_next, -1, 1), *_buffers_next(sc, s, y, u),
                            *reg_next)
    rec = casadi.vertcat(ulc, uad, unn, lin["udc"], lin["yl"], casadi.norm_2(M_next),
                         casadi.norm_fro(N_next), ws, fp_step)
    return casadi.Function(f"adaug_ctrl_{mode.replace('-', '_')}", [c, y, w], [u, c_next, rec],
                           ["c", "y", "w"], ["u", "c_next", "record"])


def _adaptation_signal(sc: SampledController, s: dict, lin: dict) -> casadi.SX:
    """``w = (E_hat, x_dc)^T P b_error``, the adaptation signal of (22) (0 without ``P``)."""
    d = sc.design
    Pb = casadi.SX(d.adaptation_vector) if d.P is not None else casadi.SX.zeros(d.n_error, 1)
    return casadi.dot(casadi.vertcat(lin["E_hat"], s["x_dc"]), Pb)


def _regression(sc: SampledController, s: dict, y: casadi.SX, lin: dict, g, learn: float,
                mode: str) -> tuple:
    """One sample of ``law="regression"`` (:mod:`adaug.synthesis.regression`):
    ``(u_nn, u_ad, M_next, (dob, phi_prev, Xf, Pr) next)``."""
    SX, mt = casadi.SX, casadi.mtimes
    d, dob = sc.design, sc.dob
    nn, m1 = d.nn, dob.n
    n_h = nn.n_hidden
    if mode == "nn-linearised":  # the features at rest: u_nn and M^T phi_f coincide
        phi = SX(sc.sigma_0)
    else:
        et = _eta(sc, s, y, s["ubuf"][0])
        phi = 1.0 / (1.0 + casadi.exp(-nn.slope * mt(s["N"].T, et)))
    M, phi_prev = s["M"], s["phi_prev"]
    Xf = casadi.reshape(s["Xf"], m1, n_h)
    Pr = casadi.reshape(s["Pr"], n_h, n_h)
    phif_prev = phi_prev - Xf[m1 - 1, :].T
    Xf_next = mt(SX(dob.error_matrix), Xf)
    Xf_next[m1 - 1, :] = Xf_next[m1 - 1, :] + (phi - phi_prev).T
    phif = phi - Xf_next[m1 - 1, :].T
    delta_hat = -s["dob"][m1 - 1]
    unn = casadi.dot(M, phi)
    uad = g * (unn + delta_hat - casadi.dot(M, phif_prev))
    lam = 1.0 - d.T / nn.rls_time
    Pphi = mt(Pr, phif)
    gain = Pphi / (lam + casadi.dot(phif, Pphi))
    lg = learn * g  # learn only in the learning modes and while the element is on
    M_next = M - lg * gain * (casadi.dot(M, phif) - delta_hat)
    Pr_next = Pr + lg * ((Pr - mt(gain, mt(phif.T, Pr))) / lam - Pr)
    e1 = lin["yl"][0] - y[0]
    known = lin["ulc_l"] - lin["ulc"] + uad
    dob_next = (mt(SX(dob.Pa), s["dob"]) + SX(dob.Ba) * known
                + SX(dob.K) * (e1 - casadi.dot(SX(dob.Ca), s["dob"])))
    return unn, uad, M_next, (dob_next, phi, casadi.reshape(Xf_next, -1, 1),
                              casadi.reshape(Pr_next, -1, 1))


def _omega_i(design) -> float:
    """``omega_i`` of the ``"linear-integral"`` mode (:func:`adaug.synthesis.integral_baseline`;
    0 without a Hurwitz ``Abar``), or :class:`DesignInfeasible` naming the mode."""
    if not design.reference.hurwitz:
        return 0.0
    try:
        return integral_baseline(design).omega_i
    except DesignInfeasible:
        raise DesignInfeasible("the linear-integral mode adds integral action C(s) (s + "
                               "omega_i)/s to the design's controller, and no omega_i > 0 keeps "
                               "its loop with the model Hurwitz (integral_baseline); compare "
                               "with the other modes only") from None


def _check_linearised(sc: SampledController) -> None:
    """Refuse the ``"nn-linearised"`` mode for a design the linearisation does not apply to."""
    if not np.all(np.isfinite(sc.sigma_0)):
        raise ParameterError("the nn-linearised mode replaces the network by its first-order "
                             "model about M_0 = 0; this design starts from M_0 != 0. Give "
                             "M0=None (zeros) in NNSettings to run it")


def _split_state(sc: SampledController, c: casadi.SX) -> dict[str, casadi.SX]:
    """The parts of the controller state ``c`` by name (``sc.layout``), ``N`` as a matrix."""
    nn = sc.design.nn
    parts = {k: c[sl] for k, sl in sc.slices().items()}
    parts["N"] = casadi.reshape(parts["N"], nn.n_eta, nn.n_hidden)
    return parts


def _linear_signals(sc: SampledController, s: dict, y: casadi.SX, yc: casadi.SX
                    ) -> dict[str, casadi.SX]:
    """The linear part of a sample: (7), (8), the error signals (15), the observer's inputs
    and ``u_dc`` of (24)."""
    d = sc.design
    p, m, ctl = d.reference.p, d.model.m, d.controller
    SX = casadi.SX
    r = casadi.vertcat(yc, SX.zeros(p - 1, 1))
    cc, dc = SX(ctl.c_c.reshape(1, -1)), SX(ctl.d_c.reshape(1, -1))
    yl = casadi.mtimes(SX(d.C_meas), s["x_l"][:m])
    xcl = s["x_l"][m:]
    ff = ctl.d_r * yc if ctl.d_r else 0.0  # the command feed-forward (two degrees of freedom)
    ulc_l = casadi.mtimes(cc, xcl) + casadi.mtimes(dc, r - yl) + ff
    e = r - y
    ulc = casadi.mtimes(cc, s["x_c"]) + casadi.mtimes(dc, e) + ff
    z = casadi.vertcat(yl - y, xcl - s["x_c"])
    if d.observer.kind == "reduced-order":
        E_hat, meas = casadi.vertcat(s["obs"], xcl - s["x_c"]), yl - y
    else:
        E_hat, meas = s["obs"], z
    comp = d.compensator
    udc = (casadi.mtimes(SX(comp.c_dc.reshape(1, -1)), s["x_dc"])
           + casadi.mtimes(SX(np.asarray(comp.d_dc).reshape(1, -1)), z)) if comp else SX(0)
    return {"yl": yl, "ulc_l": ulc_l, "e": e, "ulc": ulc, "z": z, "E_hat": E_hat,
            "meas": meas, "udc": udc}


def _eta(sc: SampledController, s: dict, y: casadi.SX, u_now: casadi.SX) -> casadi.SX:
    """The network input (19) from the buffers, with ``u(t) = u_now``."""
    nn, D = sc.design.nn, sc.D
    ubuf, ybuf = s["ubuf"], s["ybuf"]
    parts = [casadi.SX(1)] if nn.bias else []
    if nn.n_u:
        parts += [u_now] + [ubuf[j * D - 1] for j in range(1, nn.n_u)]
    ny_buf = (nn.n_y - 1) * D
    for i, oi in enumerate(nn.outputs):
        if nn.n_y:
            parts += [y[oi]] + [ybuf[i * ny_buf + j * D - 1] for j in range(1, nn.n_y)]
    scale = nn.eta_scale
    return casadi.vertcat(*(p if v == 1.0 else p / v for p, v in zip(parts, scale, strict=True)))


def _network(sc: SampledController, s: dict, y: casadi.SX, u_now: casadi.SX) -> tuple:
    """``(u_nn, eta, N^T eta, sigma)`` of (20) with ``u(t) = u_now`` in ``eta``."""
    et = _eta(sc, s, y, u_now)
    sN = casadi.mtimes(s["N"].T, et)
    sig = 1.0 / (1.0 + casadi.exp(-sc.design.nn.slope * sN))
    return casadi.dot(s["M"], sig), et, sN, sig


def _network_output(sc: SampledController, s: dict, y: casadi.SX, ulc: casadi.SX,
                    udc: casadi.SX, g) -> tuple:
    """``(u_nn, (eta, N^T eta, sigma), fp_step)``: ``u(t)`` in ``eta`` is the previous
    sample's input, or the fixed point of ``u -> u_lc - g (u_dc + u_nn(u))`` unrolled
    ``fixed_point_maxiter`` times (``fp_step``: the last step; 0 otherwise)."""
    nn = sc.design.nn
    u_prev = s["ubuf"][0]
    if nn.u_in_eta == "fixed-point" and nn.n_u:
        u_it, step = u_prev, casadi.SX(0)
        for _ in range(nn.fixed_point_maxiter):
            unn, *_ = _network(sc, s, y, u_it)
            u_new = ulc - g * (udc + unn)
            step = casadi.fabs(u_new - u_it)
            u_it = u_new
        unn, et, sN, sig = _network(sc, s, y, u_it)
        return unn, (et, sN, sig), step
    unn, et, sN, sig = _network(sc, s, y, u_prev)
    return unn, (et, sN, sig), casadi.SX(0)


def _weights_next(sc: SampledController, s: dict, lin: dict, net: tuple, g, learn: float,
                  gains: tuple) -> tuple:
    """``(M_next, N_next, w)``: one forward-Euler step of the corrected law (22), driven by
    ``w = (E_hat, x_dc)^T P b_error``; of its first-order model when ``net`` is None."""
    d = sc.design
    Mv, Nm = s["M"], s["N"]
    SX = casadi.SX
    ws = _adaptation_signal(sc, s, lin)
    gM, gN, ks = gains
    if net is None:  # the network's first-order model (nn-linearised): N stays, M integrates
        Mdot = -gM * (SX(sc.s_0) * ws + ks * Mv)
        return Mv + d.T * learn * g * Mdot, Nm, ws
    et, sN, sig = net
    dsig = d.nn.slope * sig * (1 - sig)
    if d.nn.leak == "initial":  # sigma-modification towards the initial weights
        M0, N0 = d.nn.initial_weights()
        dM, dN = Mv - SX(M0), Nm - SX(N0)
    else:
        dM, dN = Mv, Nm
    Mdot = -gM * ((sig - dsig * sN) * ws + ks * dM)
    Ndot = -gN * (casadi.mtimes(et, (dsig * Mv).T) * ws + ks * dN)
    return Mv + d.T * learn * g * Mdot, Nm + d.T * learn * g * Ndot, ws


def _linear_states_next(sc: SampledController, s: dict, lin: dict, yc: casadi.SX, g) -> tuple:
    """``(x_l, x_c, obs, x_dc)`` at the next sample: the sampled (8), (7), observer, (24)."""
    SX, mt = casadi.SX, casadi.mtimes
    reduced = sc.design.observer.kind == "reduced-order"
    known = (lin["ulc_l"] - lin["ulc"] + g * lin["udc"]) if reduced else g * lin["udc"]
    xl_next = mt(SX(sc.Phi_l), s["x_l"]) + SX(sc.Gam_l) * yc
    xc_next = mt(SX(sc.Phi_c), s["x_c"]) + mt(SX(sc.Gam_c), lin["e"])
    if sc.design.controller.two_dof:  # the command's own input (two degrees of freedom)
        xc_next = xc_next + SX(sc.design.sampled.Gam_r) * yc
    o_next = mt(SX(sc.Phi_o), s["obs"]) + mt(SX(sc.Gam_o), casadi.vertcat(known, lin["meas"]))
    xdc_next = (mt(SX(sc.Phi_dc), s["x_dc"]) + mt(SX(sc.Gam_dc), lin["z"])
                if sc.design.compensator else s["x_dc"])
    return xl_next, xc_next, o_next, xdc_next


def _buffers_next(sc: SampledController, s: dict, y: casadi.SX, u: casadi.SX) -> tuple:
    """``(ubuf, ybuf)`` at the next sample: ``u`` and the outputs of ``eta`` pushed in."""
    nn = sc.design.nn
    ubuf, ybuf = s["ubuf"], s["ybuf"]
    ubuf_next = casadi.vertcat(u, ubuf[:-1]) if ubuf.numel() > 1 else u
    yb = []
    ny_buf = (nn.n_y - 1) * sc.D
    for i, oi in enumerate(nn.outputs):
        if ny_buf:
            seg = ybuf[i * ny_buf:(i + 1) * ny_buf]
            yb.append(casadi.vertcat(y[oi], seg[:-1]) if ny_buf > 1 else y[oi])
    return ubuf_next, (casadi.vertcat(*yb) if yb else ybuf)


# --------------------------------------------------------------------------- NumPy reference
def controller_step_numpy(sc: SampledController, c, y, w, mode: str = "adaptive"
                          ) -> tuple[float, np.ndarray, np.ndarray]:
    """The same sample as :func:`controller_function`, written with the synthesis NumPy code.

    An independent implementation for the tests: it uses
    :func:`adaug.synthesis.nn.solve_control`, :func:`~adaug.synthesis.nn.nn_output` and
    :func:`~adaug.synthesis.nn.weight_derivatives` rather than the CasADi expressions.
    """
    check_mode(mode)
    d = sc.design
    ref, nn, obs, ctl = d.reference, d.nn, d.observer, d.controller
    p, m = ref.p, d.model.m
    c = np.asarray(c, dtype=float)
    y = np.asarray(y, dtype=float).reshape(p)
    if c.shape != (sc.n_state,):
        raise DimensionError(f"controller state must have shape ({sc.n_state},), got {c.shape}")
    s = sc.slices()
    xl, xc, o, xdc = c[s["x_l"]], c[s["x_c"]], c[s["obs"]], c[s["x_dc"]]
    M = c[s["M"]]
    N = c[s["N"]].reshape(nn.n_eta, nn.n_hidden, order="F")
    ubuf, ybuf = c[s["ubuf"]], c[s["ybuf"]]
    x_i = float(c[s["x_i"]][0])
    yc, gate = float(w[0]), float(w[1])
    g = gate if mode in _GATED else 0.0
    learn = 1.0 if mode in ("adaptive", "nn-linearised") else 0.0
    r = np.zeros(p)
    r[0] = yc
    yl = d.C_meas @ xl[:m]
    xcl = xl[m:]
    ulc_l = float(ctl.c_c @ xcl + ctl.d_c @ (r - yl) + ctl.d_r * yc)
    e = r - y
    ulc = float(ctl.c_c @ xc + ctl.d_c @ e + ctl.d_r * yc)
    z = np.concatenate([yl - y, xcl - xc])
    E_hat = np.concatenate([o, xcl - xc]) if obs.kind == "reduced-order" else o
    meas = yl - y if obs.kind == "reduced-order" else z
    comp = d.compensator
    udc = float(comp.c_dc @ xdc + np.asarray(comp.d_dc).reshape(-1) @ z) if comp else 0.0
    D = sc.D
    u_past = np.array([ubuf[j * D - 1] for j in range(1, nn.n_u)])
    ny_buf = (nn.n_y - 1) * D
    Y = np.zeros((nn.n_y, len(nn.outputs)))
    for i, oi in enumerate(nn.outputs):
        Y[0, i] = y[oi]
        for j in range(1, nn.n_y):
            Y[j, i] = ybuf[i * ny_buf + j * D - 1]
    sol = solve_control(ulc, g * udc, M, N, u_past, Y, nn, u_previous=float(ubuf[0]))
    E_a = np.concatenate([E_hat, xdc])
    ws = float(E_a @ d.adaptation_vector) if d.P is not None else 0.0
    if mode == "nn-linearised":
        sig0, s0 = linearised_network(nn)
        unn = float(sig0 @ M)
        Md, Nd = -nn.gamma_M * (s0 * ws + nn.k * M), np.zeros_like(N)
    else:
        unn = nn_output(M, N, sol.eta, nn.slope)
        if d.P is not None:
            Md, Nd = weight_derivatives(M, N, sol.eta, E_a, d.P, d.b_error, nn)
        else:
            Md, Nd = np.zeros_like(M), np.zeros_like(N)
    uad = g * (unn + udc)
    M2, N2 = M + d.T * learn * g * Md, N + d.T * learn * g * Nd
    if sc.dob is not None:  # law="regression", written out from the module's equations
        unn, uad, M2, reg = _regression_numpy(sc, c, s, sol.eta, N, M, yl, y, ulc_l, ulc, g,
                                              learn, mode)
        N2 = N
    u = {"linear": ulc, "linear-integral": ulc + x_i, "open": 0.0}.get(mode, ulc - uad)
    omega_i = integral_baseline(d).omega_i if mode == "linear-integral" and ref.hurwitz else 0.0
    known = (ulc_l - ulc + g * udc) if obs.kind == "reduced-order" else g * udc
    c2 = np.empty_like(c)
    c2[s["x_l"]] = d.sampled.Abar_d @ xl + d.sampled.bbar_r_d * yc
    c2[s["x_c"]] = d.sampled.Phi_c @ xc + d.sampled.Gam_c @ e + d.sampled.Gam_r * yc
    c2[s["obs"]] = obs.update(o, meas, known)
    c2[s["x_dc"]] = sc.Phi_dc @ xdc + sc.Gam_dc @ z if comp else xdc
    c2[s["x_i"]] = x_i + d.T * omega_i * ulc
    c2[s["M"]] = M2
    c2[s["N"]] = N2.reshape(-1, order="F")
    c2[s["ubuf"]] = np.concatenate([[u], ubuf[:-1]])
    yb = [np.concatenate([[y[oi]], ybuf[i * ny_buf:(i + 1) * ny_buf][:-1]])
          for i, oi in enumerate(nn.outputs) if ny_buf]
    c2[s["ybuf"]] = np.concatenate(yb) if yb else ybuf
    if sc.dob is not None:
        for k, v in zip(("dob", "phi_prev", "Xf", "Pr"), reg, strict=True):
            c2[s[k]] = v
    rec = np.concatenate([[ulc, uad, unn, udc], yl, [np.linalg.norm(M2), np.linalg.norm(N2),
                                                     ws, 0.0]])
    return u, c2, rec


def _regression_numpy(sc, c, s, eta_vec, N, M, yl, y, ulc_l, ulc, g, learn, mode):
    """The regression law's sample in NumPy (:mod:`adaug.synthesis.regression`), for the
    tests: the features, the filtered regressor, the least squares and the observer."""
    d, dob = sc.design, sc.dob
    nn, m1 = d.nn, dob.n
    n_h = nn.n_hidden
    phi = (linearised_network(nn)[0] if mode == "nn-linearised"
           else 1.0 / (1.0 + np.exp(-nn.slope * (N.T @ eta_vec))))
    o, phi_prev = c[s["dob"]], c[s["phi_prev"]]
    Xf = c[s["Xf"]].reshape(m1, n_h, order="F")
    Pr = c[s["Pr"]].reshape(n_h, n_h, order="F")
    phif_prev = phi_prev - Xf[-1]
    Xf2 = dob.error_matrix @ Xf
    Xf2[-1] += phi - phi_prev
    phif = phi - Xf2[-1]
    delta_hat = -o[-1]
    unn = float(M @ phi)
    uad = g * (unn + delta_hat - float(M @ phif_prev))
    lam = 1.0 - d.T / nn.rls_time
    if learn * g:
        k = Pr @ phif / (lam + phif @ Pr @ phif)
        M = M - k * (M @ phif - delta_hat)
        Pr = (Pr - np.outer(k, phif @ Pr)) / lam
    o2 = dob.update(o, float(yl[0] - y[0]), ulc_l - ulc + uad)
    return unn, uad, M, (o2, phi, Xf2.reshape(-1, order="F"), Pr.reshape(-1, order="F"))
