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
the NN itself adds), ``"linear"`` (``u = u_lc``, weights frozen) and ``"open"`` (``u = 0``); in
every mode the reference model and the observer run, so ``y_l`` is recorded.
The command input of the controller is ``w = (y_c, g)``; with ``tunable=True`` it is
``w = (y_c, g, Gamma_M, Gamma_N, k)`` so that the adaptation gains and the sigma-modification
are run-time parameters (FMU parameters ``Gamma_M``, ``Gamma_N``, ``k_sigma``).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi
import numpy as np

from adaug.errors import DimensionError, UnknownNameError
from adaug.synthesis.design import AugmentedDesign
from adaug.synthesis.nn import nn_output, solve_control, weight_derivatives
from adaug.synthesis.sampled import sample_compensator

MODES = ("adaptive", "nn-frozen", "linear", "open")

#: names (and widths, filled in per design) of what the controller records each sample
RECORD = ("u_lc", "u_ad", "u_nn", "u_dc", "y_l", "norm_M", "norm_N", "w", "fp_step")


@dataclass(frozen=True)
class SampledController:
    """The discrete-time matrices and state layout of a design's augmented controller.

    Attributes
    ----------
    design : AugmentedDesign
    Phi_l, Gam_l : sampled reference model (8): ``x_l+ = Phi_l x_l + Gam_l y_c``
    Phi_c, Gam_c : controller (7): ``x_c+ = Phi_c x_c + Gam_c (r - y)``
    Phi_o, Gam_o : observer: ``o+ = Phi_o o + Gam_o (known, measured error)`` with
        ``Phi_o = Phi - K C_o`` and ``Gam_o = [Gamma, K]`` of the discrete design
    Phi_dc, Gam_dc : compensator (24): ``x_dc+ = Phi_dc x_dc + Gam_dc z``
    D : int
        NN delay ``d`` in samples.
    layout : tuple of (str, int)
        The controller state ``c``: ``x_l, x_c, obs, x_dc, M, N, ubuf, ybuf``.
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

    @property
    def T(self) -> float:
        return self.design.T

    @property
    def n_state(self) -> int:
        return sum(w for _, w in self.layout)

    @property
    def record_layout(self) -> tuple[tuple[str, int], ...]:
        p = self.design.reference.p
        return tuple((k, p if k == "y_l" else 1) for k in RECORD)

    def slices(self) -> dict[str, slice]:
        out, i = {}, 0
        for k, w in self.layout:
            out[k] = slice(i, i + w)
            i += w
        return out

    def initial_state(self, x_l0=None) -> np.ndarray:
        """Zero linear states and buffers, the NN's initial weights."""
        c = np.zeros(self.n_state)
        s = self.slices()
        M0, N0 = self.design.nn.initial_weights()
        c[s["M"]] = M0
        c[s["N"]] = N0.reshape(-1, order="F")
        if x_l0 is not None:
            c[s["x_l"]] = np.asarray(x_l0, dtype=float)
        return c


def sampled_controller(design: AugmentedDesign) -> SampledController:
    """Discretise a design at its sample time ``design.T``."""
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
    layout = (("x_l", ref.n), ("x_c", ctl.n_c), ("obs", obs.n), ("x_dc", Phi_dc.shape[0]),
              ("M", nn.n_hidden), ("N", nn.n_eta * nn.n_hidden), ("ubuf", n_u_buf),
              ("ybuf", n_y_buf))
    return SampledController(design, Phi_l, Gam_l, Phi_c, Gam_c, Phi_o, Gam_o, Phi_dc, Gam_dc,
                             D, layout)


def check_mode(mode: str) -> None:
    if mode not in MODES:
        raise UnknownNameError(f"unknown mode {mode!r}; use one of {', '.join(MODES)}")


# --------------------------------------------------------------------------- CasADi
def controller_function(sc: SampledController, mode: str = "adaptive", *,
                        tunable: bool = False) -> casadi.Function:
    """``ctrl(c, y, w) -> (u, c_next, record)`` as a CasADi SX function (see module doc).

    ``tunable=True``: ``w = (y_c, g, Gamma_M, Gamma_N, k)`` instead of ``(y_c, g)``.
    """
    check_mode(mode)
    d = sc.design
    ref, nn, obs, ctl = d.reference, d.nn, d.observer, d.controller
    p, m = ref.p, d.model.m
    SX = casadi.SX
    c, y, w = SX.sym("c", sc.n_state), SX.sym("y", p), SX.sym("w", 5 if tunable else 2)
    s = sc.slices()
    xl, xc, o, xdc = c[s["x_l"]], c[s["x_c"]], c[s["obs"]], c[s["x_dc"]]
    Mv = c[s["M"]]
    Nm = casadi.reshape(c[s["N"]], nn.n_eta, nn.n_hidden)
    ubuf, ybuf = c[s["ubuf"]], c[s["ybuf"]]
    yc, gate = w[0], w[1]
    r = casadi.vertcat(yc, SX.zeros(p - 1, 1))
    C = SX(d.C_meas)
    cc, dc = SX(ctl.c_c.reshape(1, -1)), SX(ctl.d_c.reshape(1, -1))
    yl = casadi.mtimes(C, xl[:m])
    xcl = xl[m:]
    ulc_l = casadi.mtimes(cc, xcl) + casadi.mtimes(dc, r - yl)
    e = r - y
    ulc = casadi.mtimes(cc, xc) + casadi.mtimes(dc, e)
    z = casadi.vertcat(yl - y, xcl - xc)
    if obs.kind == "reduced-order":
        E_hat, meas = casadi.vertcat(o, xcl - xc), yl - y
    else:
        E_hat, meas = o, z
    comp = d.compensator
    udc = (casadi.mtimes(SX(comp.c_dc.reshape(1, -1)), xdc)
           + casadi.mtimes(SX(np.asarray(comp.d_dc).reshape(1, -1)), z)) if comp else SX(0)
    g = gate if mode in ("adaptive", "nn-frozen") else 0.0 * gate
    learn = 1.0 if mode == "adaptive" else 0.0
    D, a = sc.D, nn.slope

    def eta_of(u_now):
        parts = [SX(1)] if nn.bias else []
        if nn.n_u:
            parts += [u_now] + [ubuf[j * D - 1] for j in range(1, nn.n_u)]
        ny_buf = (nn.n_y - 1) * D
        for i, oi in enumerate(nn.outputs):
            if nn.n_y:
                parts += [y[oi]] + [ybuf[i * ny_buf + j * D - 1] for j in range(1, nn.n_y)]
        return casadi.vertcat(*parts)

    def net(u_now):
        et = eta_of(u_now)
        sN = casadi.mtimes(Nm.T, et)
        sig = 1.0 / (1.0 + casadi.exp(-a * sN))
        return casadi.dot(Mv, sig), et, sN, sig

    u_prev = ubuf[0]
    if nn.u_in_eta == "fixed-point" and nn.n_u:
        u_it, step = u_prev, SX(0)
        for _ in range(nn.fixed_point_maxiter):
            unn, *_ = net(u_it)
            u_new = ulc - g * (udc + unn)
            step = casadi.fabs(u_new - u_it)
            u_it = u_new
        unn, et, sN, sig = net(u_it)
        fp_step = step
    else:
        unn, et, sN, sig = net(u_prev)
        fp_step = SX(0)
    uad = g * (unn + udc)
    u = {"adaptive": ulc - uad, "nn-frozen": ulc - uad, "linear": ulc, "open": SX(0)}[mode]
    # corrected (22), one Euler step while the element is on and learning
    Pb = SX(d.adaptation_vector) if d.P is not None else SX.zeros(d.n_error, 1)
    ws = casadi.dot(casadi.vertcat(E_hat, xdc), Pb)
    dsig = a * sig * (1 - sig)
    gM, gN, ks = (w[2], w[3], w[4]) if tunable else (nn.gamma_M, nn.gamma_N, nn.k)
    Mdot = -gM * ((sig - dsig * sN) * ws + ks * Mv)
    Ndot = -gN * (casadi.mtimes(et, (dsig * Mv).T) * ws + ks * Nm)
    M_next = Mv + d.T * learn * g * Mdot
    N_next = Nm + d.T * learn * g * Ndot
    known = (ulc_l - ulc + g * udc) if obs.kind == "reduced-order" else g * udc
    xl_next = casadi.mtimes(SX(sc.Phi_l), xl) + SX(sc.Gam_l) * yc
    xc_next = casadi.mtimes(SX(sc.Phi_c), xc) + casadi.mtimes(SX(sc.Gam_c), e)
    o_next = casadi.mtimes(SX(sc.Phi_o), o) + casadi.mtimes(SX(sc.Gam_o),
                                                            casadi.vertcat(known, meas))
    xdc_next = (casadi.mtimes(SX(sc.Phi_dc), xdc) + casadi.mtimes(SX(sc.Gam_dc), z)
                if comp else xdc)
    ubuf_next = casadi.vertcat(u, ubuf[:-1]) if ubuf.numel() > 1 else u
    yb = []
    ny_buf = (nn.n_y - 1) * D
    for i, oi in enumerate(nn.outputs):
        if ny_buf:
            seg = ybuf[i * ny_buf:(i + 1) * ny_buf]
            yb.append(casadi.vertcat(y[oi], seg[:-1]) if ny_buf > 1 else y[oi])
    ybuf_next = casadi.vertcat(*yb) if yb else ybuf
    c_next = casadi.vertcat(xl_next, xc_next, o_next, xdc_next, M_next,
                            casadi.reshape(N_next, -1, 1), ubuf_next, ybuf_next)
    rec = casadi.vertcat(ulc, uad, unn, udc, yl, casadi.norm_2(M_next),
                         casadi.norm_fro(N_next), ws, fp_step)
    return casadi.Function(f"adaug_ctrl_{mode.replace('-', '_')}", [c, y, w], [u, c_next, rec],
                           ["c", "y", "w"], ["u", "c_next", "record"])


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
    yc, gate = float(w[0]), float(w[1])
    g = gate if mode in ("adaptive", "nn-frozen") else 0.0
    learn = 1.0 if mode == "adaptive" else 0.0
    r = np.zeros(p)
    r[0] = yc
    yl = d.C_meas @ xl[:m]
    xcl = xl[m:]
    ulc_l = float(ctl.c_c @ xcl + ctl.d_c @ (r - yl))
    e = r - y
    ulc = float(ctl.c_c @ xc + ctl.d_c @ e)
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
    unn = nn_output(M, N, sol.eta, nn.slope)
    uad = g * (unn + udc)
    u = {"adaptive": ulc - uad, "nn-frozen": ulc - uad, "linear": ulc, "open": 0.0}[mode]
    E_a = np.concatenate([E_hat, xdc])
    if d.P is not None:
        Md, Nd = weight_derivatives(M, N, sol.eta, E_a, d.P, d.b_error, nn)
    else:
        Md, Nd = np.zeros_like(M), np.zeros_like(N)
    M2, N2 = M + d.T * learn * g * Md, N + d.T * learn * g * Nd
    ws = float(E_a @ d.adaptation_vector) if d.P is not None else 0.0
    known = (ulc_l - ulc + g * udc) if obs.kind == "reduced-order" else g * udc
    c2 = np.empty_like(c)
    c2[s["x_l"]] = d.sampled.Abar_d @ xl + d.sampled.bbar_r_d * yc
    c2[s["x_c"]] = d.sampled.Phi_c @ xc + d.sampled.Gam_c @ e
    c2[s["obs"]] = obs.update(o, meas, known)
    c2[s["x_dc"]] = sc.Phi_dc @ xdc + sc.Gam_dc @ z if comp else xdc
    c2[s["M"]] = M2
    c2[s["N"]] = N2.reshape(-1, order="F")
    c2[s["ubuf"]] = np.concatenate([[u], ubuf[:-1]])
    yb = [np.concatenate([[y[oi]], ybuf[i * ny_buf:(i + 1) * ny_buf][:-1]])
          for i, oi in enumerate(nn.outputs) if ny_buf]
    c2[s["ybuf"]] = np.concatenate(yb) if yb else ybuf
    rec = np.concatenate([[ulc, uad, unn, udc], yl, [np.linalg.norm(M2), np.linalg.norm(N2),
                                                     ws, 0.0]])
    return u, c2, rec
