"""The single-hidden-layer network (18)-(20) and its adaptive laws (22): a NumPy reference.

Network input (19), sampled every ``d`` seconds::

    eta = [1, u(t), u(t - d), ..., u(t - (n_u - 1) d), y(t), ..., y(t - (n_y - 1) d)]

(the bias entry only when ``bias`` is set; with several outputs feeding ``eta`` the samples of
each output follow one another). Output (20): ``u_nn = M^T sigma(N^T eta)`` with
``sigma(s) = 1/(1 + exp(-a s))`` element-wise, ``M`` (n_h,), ``N`` (n_eta, n_h).

Adaptive laws, eq. (22) as it must read (``w = E_hat^T P bbar``, a scalar)::

    M' = -Gamma_M [(sigma_hat - sigma_hat' N^T eta) w + k M]
    N' = -Gamma_N [eta w M^T sigma_hat' + k N]

with ``sigma_hat = sigma(N^T eta)`` and ``sigma_hat' = diag(sigma'(N^T eta))`` the Jacobian.
Typos of the printed (22) corrected here: (i) the text below (22) defines
``sigma_hat = sigma(N_hat eta)``, which is dimensionally wrong for ``N`` (n_eta, n_h): it is
``sigma(N_hat^T eta)`` as in (18) and (20); (ii) the ``N`` law prints ``eta E_hat P bbar``,
a missing transpose: ``E_hat^T P bbar`` as in the ``M`` law. ``N'`` is then exactly
``-Gamma_N [d(w u_nn)/dN + k N]``.

With the reduced-order observer (33), ``E_hat = [e_hat; x_cl - x_c]`` (34).

The algebraic loop: ``eta`` contains ``u(t)``, and ``u = u_lc - u_ad`` with ``u_ad`` a function
of ``eta``. ``u_in_eta = "previous"`` uses the previous sample's ``u`` for ``u(t)``;
``"fixed-point"`` iterates ``u <- u_lc - u_dc - u_nn(eta(u))``, which converges when the
map is a contraction (Assumption 2 for the network) and raises otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from adaug.arrays import as_matrix, as_vector
from adaug.errors import AssumptionViolated, DimensionError, ParameterError, UnknownNameError

UInEta = Literal["previous", "fixed-point"]
_U_IN_ETA = ("previous", "fixed-point")
_LEAKS = ("zero", "initial")
#: the learning laws of the output weights (:class:`NNSettings` ``law``)
LAWS = ("gradient", "regression")


@dataclass(frozen=True)
class NNSettings:
    """Settings of the network (18)-(22).

    The network input (19), its size, the adaptation gains and sigma-modification of (22),
    the initial weights and how the algebraic loop through ``u(t)`` is resolved (module
    docstring). Passed as ``nn=`` to :func:`~adaug.synthesis.augmented_design`.

    Parameters
    ----------
    n_hidden : int
        Hidden neurons ``n_h`` (>= 1).
    slope : float, default 1.0
        ``a`` of ``sigma(s) = 1/(1 + exp(-a s))`` (1 per unit of ``N^T eta``), > 0.
    delay : float, default 0.01
        Sample spacing ``d`` of (19) (s), > 0; a positive integer multiple of the design's
        sample time ``T``.
    n_u : int, default 1
        Number of samples ``u(t), ..., u(t - (n_u - 1) d)`` in ``eta`` (0: none).
    n_y : int, default 1
        Number of samples ``y(t), ..., y(t - (n_y - 1) d)`` of each output in ``outputs``.
    outputs : tuple of int, default (0,)
        Indices of the measured outputs (rows of ``C_meas``) that feed ``eta``; distinct.
    bias : bool, default True
        Leading ``1`` in ``eta`` (eq. (19)).
    gamma_M : float, default 1.0
        Adaptation gain ``Gamma_M = gamma_M I`` of (22), > 0.
    gamma_N : float, default 1.0
        Adaptation gain ``Gamma_N = gamma_N I`` of (22), > 0.
    k : float, default 1.0
        sigma-modification constant of (22), > 0.
    u_in_eta : {"previous", "fixed-point"}, default "previous"
        How the algebraic loop through ``u(t)`` is resolved: the previous sample's ``u``, or
        a fixed-point iteration (module docstring).
    init_scale : float, default 0.0
        Initial ``N`` drawn uniformly in ``[-init_scale, init_scale]`` (seeded); ``M`` zero.
    seed : int, default 0
        Seed of that draw.
    M0 : array_like, shape (n_h,), optional
        Explicit initial output weights; default zeros.
    N0 : array_like, shape (n_eta, n_h), optional
        Explicit initial input weights; overrides ``init_scale``.
    fixed_point_tol : float, default 1e-10
        Convergence tolerance of the fixed-point iteration (relative to ``max(1, abs(u))``,
        units of ``u``).
    fixed_point_maxiter : int, default 50
        Iteration limit of the fixed-point iteration.
    u_scale : float, default 1.0
        The samples of ``u`` enter ``eta`` divided by it (units of ``u``), > 0: the size of
        ``u`` over the operating range, so that ``N^T eta`` spans the sigmoids' curved
        range there rather than a sliver of it.
    y_scale : tuple of float, default ()
        Likewise for each output of ``outputs`` (its unit), > 0; ``()``: all 1.
    law : {"gradient", "regression"}, default "gradient"
        How the output weights learn. ``"gradient"``: the law (22) of the paper, driven by
        ``E_hat^T P bbar``. ``"regression"``: ``M`` fitted by recursive least squares over
        fixed random features ``sigma(N_0^T eta)`` (``N`` does not adapt) to an estimate of
        ``Delta_1`` from a disturbance observer on the error dynamics, the regressor filtered
        like the estimate; ``u_ad = u_nn + (Delta_1 estimate - the network's filtered
        prediction)`` (:mod:`adaug.synthesis.regression`). ``Gamma_M``, ``Gamma_N`` and
        ``k`` are not used then.
    dob_bandwidth : float, optional
        The disturbance observer's extra pole ``-dob_bandwidth`` (1/s) of ``law =
        "regression"``; default half the slowest error-observer pole.
    rls_time : float, default 100.0
        Forgetting time of the least squares (s): data older than this weigh ``1/e``.
    rls_p0 : float, default 100.0
        Initial covariance ``P_0 = rls_p0 I`` of the least squares (per unit of feature
        squared; large: the first data decide).
    leak : {"zero", "initial"}, default "zero"
        Where the sigma-modification of (22) pulls the weights: ``k M``, ``k N`` as printed
        (``"zero"``), or ``k (M - M_0)``, ``k (N - N_0)`` (``"initial"``: the initial input
        weights, the features the network starts from, are kept rather than decaying to
        ``N = 0``, where every neuron is the same function).

    Raises
    ------
    DimensionError
        When a count is not an integer in range, a gain, slope, delay or tolerance is not
        finite and positive, ``init_scale < 0``, ``outputs`` repeat or are negative,
        ``eta`` would be empty, or ``M0``, ``N0`` have the wrong shape.
    UnknownNameError
        When ``u_in_eta`` is not one of the two options.

    Examples
    --------
    The network of the bottom-disk design: 5 hidden neurons, 3 samples of ``u`` and 5 of
    ``y``, ``Gamma_M = Gamma_N = 0.5 I``, ``k = 1.3``. With the bias entry, ``eta`` has
    ``1 + 3 + 5 = 9`` entries, and the delay ``d = 0.01 s`` is 10 samples at ``T = 1 ms``:

    >>> from adaug.synthesis import NNSettings
    >>> nn = NNSettings(n_hidden=5, n_u=3, n_y=5, gamma_M=0.5, gamma_N=0.5, k=1.3)
    >>> nn.n_eta, nn.delay_steps(1e-3)
    (9, 10)
    >>> M0, N0 = nn.initial_weights()
    >>> M0.shape, N0.shape
    ((5,), (9, 5))

    The inverted pendulum's ``eta = [x_1, x_1(t - d), z_1, z_1(t - d), u]`` (two measured
    outputs, no bias) with 6 neurons and the gains of (47):

    >>> NNSettings(n_hidden=6, n_u=1, n_y=2, outputs=(0, 1), bias=False, gamma_M=150.0,
    ...            gamma_N=150.0, k=1.2).n_eta
    5
    """

    n_hidden: int
    slope: float = 1.0
    delay: float = 0.01
    n_u: int = 1
    n_y: int = 1
    outputs: tuple[int, ...] = (0,)
    bias: bool = True
    gamma_M: float = 1.0
    gamma_N: float = 1.0
    k: float = 1.0
    u_in_eta: str = "previous"
    init_scale: float = 0.0
    seed: int = 0
    M0: np.ndarray | None = field(default=None, repr=False)
    N0: np.ndarray | None = field(default=None, repr=False)
    fixed_point_tol: float = 1e-10
    fixed_point_maxiter: int = 50
    u_scale: float = 1.0
    y_scale: tuple[float, ...] = ()
    leak: str = "zero"
    law: str = "gradient"
    dob_bandwidth: float | None = None
    rls_time: float = 100.0
    rls_p0: float = 100.0

    def __post_init__(self) -> None:
        ints = {"n_hidden": (self.n_hidden, 1), "n_u": (self.n_u, 0), "n_y": (self.n_y, 0),
                "fixed_point_maxiter": (self.fixed_point_maxiter, 1)}
        for name, (v, lo) in ints.items():
            if not isinstance(v, int | np.integer) or v < lo:
                raise DimensionError(f"{name} must be an integer >= {lo}; found {v!r}")
        pos = {"slope": self.slope, "delay": self.delay, "gamma_M": self.gamma_M,
               "gamma_N": self.gamma_N, "k": self.k, "fixed_point_tol": self.fixed_point_tol,
               "u_scale": self.u_scale, "rls_time": self.rls_time, "rls_p0": self.rls_p0}
        for name, v in pos.items():
            if not (math.isfinite(float(v)) and float(v) > 0.0):
                raise DimensionError(f"{name} must be finite and > 0; found {v!r}")
        if not (math.isfinite(self.init_scale) and self.init_scale >= 0.0):
            raise DimensionError(f"init_scale must be >= 0; found {self.init_scale}")
        outs = tuple(int(i) for i in self.outputs)
        if any(i < 0 for i in outs) or len(set(outs)) != len(outs):
            raise DimensionError(f"outputs must be distinct indices >= 0; found {self.outputs}")
        object.__setattr__(self, "outputs", outs)
        ys = tuple(float(v) for v in self.y_scale)
        if ys and len(ys) != len(outs):
            raise DimensionError(f"y_scale needs one scale per output in outputs {outs}; found "
                                 f"{len(ys)}")
        if not all(math.isfinite(v) and v > 0 for v in ys):
            raise DimensionError(f"y_scale entries must be finite and > 0; found {self.y_scale}")
        object.__setattr__(self, "y_scale", ys)
        if self.leak not in _LEAKS:
            raise UnknownNameError(f"unknown leak {self.leak!r}; use one of {', '.join(_LEAKS)}")
        if self.law not in LAWS:
            raise UnknownNameError(f"unknown law {self.law!r}; use one of {', '.join(LAWS)}")
        if self.dob_bandwidth is not None and not (
                math.isfinite(float(self.dob_bandwidth)) and float(self.dob_bandwidth) > 0):
            raise DimensionError(f"dob_bandwidth must be finite and > 0 (1/s); found "
                                 f"{self.dob_bandwidth!r}")
        if self.law == "regression" and self.u_in_eta != "previous":
            raise DimensionError("law='regression' reads u(t) in eta as the previous sample's "
                                 "input; use u_in_eta='previous'")
        if self.law == "regression" and self.init_scale == 0.0 and self.N0 is None:
            raise DimensionError("law='regression' fits M over fixed random features "
                                 "sigma(N_0^T eta); with N_0 = 0 every feature is the same "
                                 "constant: give init_scale > 0 (e.g. 4, with eta scaled to "
                                 "its operating range by u_scale / y_scale) or N0")
        if self.u_in_eta not in _U_IN_ETA:
            raise UnknownNameError(f"unknown u_in_eta {self.u_in_eta!r}; use one of "
                                   f"{', '.join(_U_IN_ETA)}")
        if self.n_eta == 0:
            raise DimensionError("eta is empty: give bias=True or samples of u or y")
        if self.M0 is not None:
            object.__setattr__(self, "M0", as_vector("M0", self.M0, self.n_hidden))
        if self.N0 is not None:
            object.__setattr__(self, "N0", as_matrix("N0", self.N0, (self.n_eta, self.n_hidden)))

    @property
    def n_eta(self) -> int:
        """Length of ``eta``: ``bias + n_u + n_y * len(outputs)``."""
        return int(self.bias) + self.n_u + self.n_y * len(self.outputs)

    @property
    def eta_scale(self) -> np.ndarray:
        """What each entry of ``eta`` is divided by, shape (n_eta,): 1 for the bias, ``u_scale``
        for the ``u`` samples, ``y_scale`` for each output's samples."""
        ys = self.y_scale or (1.0,) * len(self.outputs)
        parts = ([1.0] if self.bias else []) + [self.u_scale] * self.n_u
        for v in ys:
            parts += [v] * self.n_y
        return np.asarray(parts, dtype=float)

    def initial_weights(self) -> tuple[np.ndarray, np.ndarray]:
        """``(M0, N0)``: the explicit ones, or ``M = 0`` and seeded uniform ``N``.

        Returns
        -------
        M0 : ndarray, shape (n_h,)
            Initial output weights (a copy).
        N0 : ndarray, shape (n_eta, n_h)
            Initial input weights (a copy, or a fresh seeded draw: the same every call).
        """
        M = np.zeros(self.n_hidden) if self.M0 is None else np.array(self.M0)
        if self.N0 is not None:
            return M, np.array(self.N0)
        rng = np.random.default_rng(self.seed)
        N = rng.uniform(-self.init_scale, self.init_scale, (self.n_eta, self.n_hidden))
        return M, N

    def delay_steps(self, T: float) -> int:
        """``d / T`` as an integer number of samples of period ``T`` (s).

        Parameters
        ----------
        T : float
            Sample time (s).

        Returns
        -------
        int
            ``d / T``, >= 1.

        Raises
        ------
        DimensionError
            When ``d`` is not a positive integer multiple of ``T``.
        """
        q = self.delay / T
        if round(q) < 1 or abs(q - round(q)) > 1e-9 * max(1.0, q):
            raise DimensionError(f"the NN delay d = {self.delay} s must be a positive integer "
                                 f"multiple of the sample time T = {T} s; found d/T = {q:g}")
        return int(round(q))

    def as_dict(self) -> dict:
        """JSON-friendly settings (initial weights summarised).

        Returns
        -------
        dict
            Every setting but ``M0`` and ``N0``, plus ``n_eta`` and
            ``explicit_initial_weights`` (whether ``M0`` or ``N0`` was given).
        """
        return {"n_hidden": self.n_hidden, "slope": self.slope, "delay": self.delay,
                "n_u": self.n_u, "n_y": self.n_y, "outputs": list(self.outputs),
                "bias": self.bias, "n_eta": self.n_eta, "gamma_M": self.gamma_M,
                "gamma_N": self.gamma_N, "k": self.k, "u_in_eta": self.u_in_eta,
                "init_scale": self.init_scale, "seed": self.seed, "u_scale": self.u_scale,
                "y_scale": list(self.y_scale), "leak": self.leak, "law": self.law,
                "dob_bandwidth": self.dob_bandwidth, "rls_time": self.rls_time,
                "rls_p0": self.rls_p0,
                "explicit_initial_weights": self.M0 is not None or self.N0 is not None}


# ------------------------------------------------------------------------------ (18)-(20)
def sigmoid(s, slope: float = 1.0) -> np.ndarray:
    """``1/(1 + exp(-a s))`` element-wise (numerically stable for large ``abs(s)``).

    The squashing function ``sigma`` of (18) and (20).

    Parameters
    ----------
    s : array_like
        Arguments (``N^T eta``).
    slope : float, default 1.0
        ``a``.

    Returns
    -------
    ndarray, shape of ``s``
        Values in (0, 1).
    """
    s = np.asarray(s, dtype=float)
    x = slope * s
    out = np.empty_like(x)
    pos = x >= 0
    out[pos] = 1.0 / (1.0 + np.exp(-x[pos]))
    ex = np.exp(x[~pos])
    out[~pos] = ex / (1.0 + ex)
    return out


def sigmoid_derivative(s, slope: float = 1.0) -> np.ndarray:
    """``d sigma/ds = a sigma (1 - sigma)`` element-wise (the diagonal of ``sigma_hat'``).

    Parameters
    ----------
    s : array_like
        Arguments (``N^T eta``).
    slope : float, default 1.0
        ``a``.

    Returns
    -------
    ndarray, shape of ``s``
        Values in (0, ``a / 4``].
    """
    sg = sigmoid(s, slope)
    return slope * sg * (1.0 - sg)


def linearised_network(settings: NNSettings) -> tuple[np.ndarray, np.ndarray]:
    """The network's first-order model about its initial weights at rest: ``(sigma_0, s_0)``.

    About ``M_0 = 0`` and ``N_0``, with ``eta_0`` the input (19) at rest (the bias entry
    alone), ``u_nn = sigma_0^T dM`` to first order and the law (22) becomes
    ``dM' = -Gamma_M (s_0 w + k dM)`` (``dN`` enters only at second order since
    ``M_0 = 0``): a leaky integrator of the adaptation signal ``w`` with gain
    ``Gamma_M sigma_0^T s_0``. This is the model the adaptive loop's edge
    (:func:`~adaug.synthesis.adaptation_edge`) analyses and the ``"nn-linearised"``
    ablation runs.

    Parameters
    ----------
    settings : NNSettings
        The network (its initial weights, slope and bias flag).

    Returns
    -------
    sigma_0 : ndarray, shape (n_h,)
        ``sigma(N_0^T eta_0)``.
    s_0 : ndarray, shape (n_h,)
        ``sigma_0 - sigma_0' N_0^T eta_0``, the regressor of the ``M`` law at rest.

    Raises
    ------
    ParameterError
        When the design starts from ``M_0 != 0`` (the origin is then no equilibrium of the
        network's output).

    Examples
    --------
    With ``N_0 = 0`` every neuron sits at ``sigma(0) = 1/2``:

    >>> from adaug.synthesis import NNSettings, linearised_network
    >>> sig0, s0 = linearised_network(NNSettings(n_hidden=2))
    >>> sig0.tolist(), s0.tolist()
    ([0.5, 0.5], [0.5, 0.5])
    """
    M0, N0 = settings.initial_weights()
    if np.any(M0 != 0):
        raise ParameterError("the network is linearised about M_0 = 0 (u_nn = 0, the origin an "
                             "equilibrium); this design starts from M_0 != 0. Use M0=None "
                             "(zeros) for the edge check and the nn-linearised ablation")
    eta0 = np.zeros(settings.n_eta)
    if settings.bias:
        eta0[0] = 1.0
    s = N0.T @ eta0
    sig = sigmoid(s, settings.slope)
    return sig, sig - settings.slope * sig * (1 - sig) * s


def eta(u_samples, y_samples, settings: NNSettings) -> np.ndarray:
    """The network input (19).

    Parameters
    ----------
    u_samples : array_like, shape (n_u,)
        ``u(t), u(t - d), ...`` (units of ``u``).
    y_samples : array_like, shape (n_y, len(outputs))
        Row ``i``: the outputs in ``settings.outputs`` at ``t - i d``.
    settings : NNSettings
        Sizes and the bias flag.

    Returns
    -------
    ndarray, shape (n_eta,)
        ``[1?, u samples, output 0 samples, output 1 samples, ...]``.
    """
    u = as_vector("u_samples", u_samples, settings.n_u) if settings.n_u else np.zeros(0)
    Y = np.asarray(y_samples, dtype=float)
    if settings.n_y:
        Y = as_matrix("y_samples", Y.reshape(settings.n_y, -1) if Y.ndim < 2 else Y,
                      (settings.n_y, len(settings.outputs)))
    else:
        Y = np.zeros((0, len(settings.outputs)))
    parts = ([np.ones(1)] if settings.bias else []) + [u, Y.T.reshape(-1)]
    return np.concatenate(parts) / settings.eta_scale


def _check_weights(M, N, eta_vec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    N = np.asarray(N, dtype=float)
    if N.ndim != 2:
        raise DimensionError(f"N must be a matrix (n_eta, n_hidden); found shape {N.shape}")
    n_eta, n_h = N.shape
    M = as_vector("M", M, n_h)
    e = as_vector("eta", eta_vec, n_eta)
    return M, N, e


def nn_output(M, N, eta_vec, slope: float = 1.0) -> float:
    """``u_nn = M^T sigma(N^T eta)`` (eq. (20)).

    Parameters
    ----------
    M : array_like, shape (n_h,)
        Output weights.
    N : array_like, shape (n_eta, n_h)
        Input weights.
    eta_vec : array_like, shape (n_eta,)
        The network input (19).
    slope : float, default 1.0
        ``a`` of the sigmoid.

    Returns
    -------
    float
        ``u_nn`` (units of ``u``).

    Raises
    ------
    DimensionError
        When the shapes disagree.
    """
    M, N, e = _check_weights(M, N, eta_vec)
    return float(M @ sigmoid(N.T @ e, slope))


def weight_derivatives(M, N, eta_vec, E_hat, P, bbar, settings: NNSettings
                       ) -> tuple[np.ndarray, np.ndarray]:
    """``(M', N')`` of the corrected eq. (22) (see the module docstring).

    Parameters
    ----------
    M : array_like, shape (n_h,)
        Output weights.
    N : array_like, shape (n_eta, n_h)
        Input weights.
    eta_vec : array_like, shape (n_eta,)
        The network input (19).
    E_hat : array_like, shape (n_E,)
        Error estimate (21) or (34) (with ``x_dc`` appended when ``u_dc`` is used).
    P : array_like, shape (n_E, n_E)
        Lyapunov matrix of (16).
    bbar : array_like, shape (n_E,)
        ``[b_m; 0; 0]`` of (12).
    settings : NNSettings
        Gains ``gamma_M``, ``gamma_N``, ``k`` and the sigmoid slope.

    Returns
    -------
    Mdot : ndarray, shape (n_h,)
        ``dM/dt`` (per second).
    Ndot : ndarray, shape (n_eta, n_h)
        ``dN/dt`` (per second).

    Raises
    ------
    DimensionError
        When the shapes disagree.
    """
    M, N, e = _check_weights(M, N, eta_vec)
    nE = np.asarray(E_hat).size
    E = as_vector("E_hat", E_hat, nE)
    P = as_matrix("P", P, (nE, nE))
    b = as_vector("bbar", bbar, nE)
    s = N.T @ e
    sig = sigmoid(s, settings.slope)
    dsig = sigmoid_derivative(s, settings.slope)
    w = float(E @ P @ b)
    M0, N0 = (settings.initial_weights() if settings.leak == "initial"
              else (np.zeros_like(M), np.zeros_like(N)))
    Mdot = -settings.gamma_M * ((sig - dsig * s) * w + settings.k * (M - M0))
    Ndot = -settings.gamma_N * (np.outer(e, dsig * M) * w + settings.k * (N - N0))
    return Mdot, Ndot


# ------------------------------------------------------------------------- algebraic loop
@dataclass(frozen=True)
class ControlSolution:
    """Result of :func:`solve_control`.

    Parameters
    ----------
    u : float
        Plant input ``u = u_lc - u_nn - u_dc`` (eqs. (11), (23)).
    u_nn : float
        Network output with ``eta`` built from ``u_eta``.
    eta : ndarray, shape (n_eta,)
        The network input used.
    u_eta : float
        The ``u(t)`` entry used in ``eta``.
    iterations : int
        Fixed-point iterations (0 for ``"previous"``).
    """

    u: float
    u_nn: float
    eta: np.ndarray
    u_eta: float
    iterations: int


def solve_control(u_lc: float, u_dc: float, M, N, u_past, y_samples,
                  settings: NNSettings, *, u_previous: float) -> ControlSolution:
    """Resolve the algebraic loop ``u = u_lc - u_dc - M^T sigma(N^T eta(u))``.

    The control law (11) with ``u_ad = u_nn + u_dc`` (eqs. (20), (23)) when ``eta`` contains
    ``u(t)`` itself (module docstring).

    Parameters
    ----------
    u_lc, u_dc : float
        Linear control (7) and the optional (24) (units of ``u``).
    M : array_like, shape (n_h,)
        Output weights.
    N : array_like, shape (n_eta, n_h)
        Input weights.
    u_past : array_like, shape (n_u - 1,)
        ``u(t - d), ..., u(t - (n_u - 1) d)``.
    y_samples : array_like, shape (n_y, len(outputs))
        The output samples of (19), as for :func:`eta`.
    settings : NNSettings
        The network and the choice ``u_in_eta``.
    u_previous : float
        ``u`` of the previous sample (used by ``"previous"`` and as the iteration's start).

    Returns
    -------
    ControlSolution
        ``u``, ``u_nn``, the ``eta`` used, its ``u(t)`` entry and the iteration count.

    Raises
    ------
    DimensionError
        When ``u_past`` or ``y_samples`` have the wrong size.
    AssumptionViolated
        ``"fixed-point"``: the iteration did not converge in ``fixed_point_maxiter`` steps
        (the map ``u -> u_nn`` is not a contraction here; Assumption 2).
    """
    past = np.asarray(u_past, dtype=float).reshape(-1)
    if settings.n_u and past.size != settings.n_u - 1:
        raise DimensionError(f"u_past must hold n_u - 1 = {settings.n_u - 1} samples; found "
                             f"{past.size}")

    def net(u_now: float) -> tuple[float, np.ndarray]:
        us = np.concatenate([[u_now], past]) if settings.n_u else np.zeros(0)
        e = eta(us, y_samples, settings)
        return nn_output(M, N, e, settings.slope), e

    if settings.u_in_eta == "previous" or settings.n_u == 0:
        unn, e = net(float(u_previous))
        return ControlSolution(u_lc - u_dc - unn, unn, e, float(u_previous), 0)
    u, step = float(u_previous), float("inf")
    for it in range(1, settings.fixed_point_maxiter + 1):
        unn, e = net(u)
        u_new = u_lc - u_dc - unn
        step = abs(u_new - u)
        if step <= settings.fixed_point_tol * max(1.0, abs(u_new)):
            unn, e = net(u_new)
            return ControlSolution(u_lc - u_dc - unn, unn, e, u_new, it)
        u = u_new
    raise AssumptionViolated(
        f"the fixed-point iteration for u(t) in eta did not converge in "
        f"{settings.fixed_point_maxiter} iterations (last step {step:.3g}, tolerance "
        f"{settings.fixed_point_tol:g}): u -> u_lc - u_nn(eta(u)) is not a contraction "
        "(Assumption 2 fails for the network); reduce the weights' gain on u(t) or use "
        "u_in_eta='previous'")
