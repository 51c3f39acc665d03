"""The sampled adaptive loop with the NN linearised, and the largest stable adaptation gain.

Every sample the controller updates the weights by one Euler step of (22). About the initial
weights ``M_0 = 0``, ``N_0`` the network output is ``u_nn = sigma_0^T dM`` to first order
(``sigma_0 = sigma(N_0^T eta_0)``, ``eta_0`` the input (19) at rest: the bias entry alone),
and the laws (22) become::

    dM_(k+1) = dM_k - T Gamma_M (s_0 w_k + k dM_k),     s_0 = sigma_0 - sigma_0' N_0^T eta_0,
    w_k = E_hat_a,k^T P b_error                            (the adaptation signal of (22)),

while ``dN`` decays on its own (``N' = -Gamma_N k N`` to first order, since ``M_0 = 0``). So
the NN acts as a leaky integrator of the adaptation signal, with gain
``Gamma_M sigma_0^T s_0`` and leak ``Gamma_M k``, closed around the loop it augments: the
sampled plant (the model, or any linear plant given), the controller (7), the reference model
(8), the discrete error observer, ``u_dc`` and the NN. The loop is linear;
:func:`adaptive_loop_matrix` assembles its one-sample matrix from the design's sampled
matrices and the spectral radius decides its stability. Since ``P`` is linear in ``Q``, the
gain of ``w`` is proportional to the scale of ``Q``: :func:`adaptation_edge` scans that scale
(or ``Gamma_M``) and bisects for the edge where the spectral radius reaches 1. Past it, the
weights grow exponentially from any error the model does not describe, until the nonlinear
terms take over (tests/test_synthesis_adaptive_loop.py checks the prediction against
simulation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from adaug.errors import DimensionError, ParameterError
from adaug.modeling.linear import LinearSystem
from adaug.synthesis.nn import linearised_network
from adaug.synthesis.sampled import sample_compensator, zoh

PARAMETERS = ("q_scale", "gamma_M")


def linear_plant(plant, p: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C)`` of a linear plant: its first input is ``u`` (then its disturbances), its
    ``p`` outputs are the design's measured outputs, in the order of ``C_meas``.

    Parameters
    ----------
    plant : LinearSystem or control.StateSpace, continuous time
    p : int
        Number of measured outputs of the design.
    """
    if isinstance(plant, LinearSystem):
        A, B, C = plant.A, plant.B, plant.C
    elif isinstance(plant, control.StateSpace):
        if plant.dt not in (None, 0):
            raise DimensionError(f"the plant must be continuous-time; found dt = {plant.dt}")
        A, B, C = (np.asarray(plant.A, float), np.asarray(plant.B, float),
                   np.asarray(plant.C, float))
    else:
        raise DimensionError(f"expected a LinearSystem or control.StateSpace plant; found "
                             f"{type(plant).__name__}")
    if C.shape[0] != p:
        raise DimensionError(f"the design reads {p} measured output(s) but the plant has "
                             f"{C.shape[0]}; give it exactly the design's outputs, regulated "
                             "output first")
    return A, B, C


def adaptive_loop_matrix(design, *, plant=None, q_scale: float | None = None,
                         gamma_M: float | None = None) -> np.ndarray:
    """The one-sample matrix of the sampled adaptive loop with the NN linearised.

    State ``(x_p, x_c, x_l, o, x_dc, dM)``: plant, controller, reference model, observer,
    ``u_dc`` and output weights (module docstring), at ``y_c = 0`` and gate ``g = 1``.

    Parameters
    ----------
    design : AugmentedDesign
    plant : LinearSystem or control.StateSpace, optional
        The plant in the loop (default the design's model): first input ``u``, outputs the
        design's measured outputs.
    q_scale, gamma_M : float, optional
        Evaluate at another scale of ``Q`` (``P`` scales with it) or another ``Gamma_M``.

    Returns
    -------
    ndarray, shape (n_s, n_s)
    """
    return adaptive_loop_system(design, plant=plant, q_scale=q_scale, gamma_M=gamma_M).A


def adaptive_loop_system(design, *, plant=None, q_scale: float | None = None,
                         gamma_M: float | None = None) -> control.StateSpace:
    """The sampled adaptive loop with the NN linearised, as a discrete ``control.StateSpace``.

    State as :func:`adaptive_loop_matrix`; inputs: the plant's inputs after ``u`` (its
    disturbances, held over the sample; none for the model); outputs: the plant's measured
    outputs ``y`` and ``u``. ``dt = T``.

    Parameters
    ----------
    design : AugmentedDesign
        A design with ``P`` (a Hurwitz ``Abar``) and ``M_0 = 0``.
    plant : LinearSystem or control.StateSpace, optional
        The plant in the loop (continuous time; first input ``u``, outputs the design's
        measured outputs in the order of ``C_meas``); default the design's model.
    q_scale : float, optional
        Evaluate at another scale of ``Q`` (``P`` scales with it); default the design's.
    gamma_M : float, optional
        Evaluate at another ``Gamma_M``; default the design's.

    Returns
    -------
    control.StateSpace
        Discrete time (``dt = T``), state ``(x_p, x_c, x_l, o, x_dc, dM)`` of size ``n_s``.

    Raises
    ------
    ParameterError
        When the design has no ``P`` or starts from ``M_0 != 0``.
    DimensionError
        When the plant is not continuous-time linear or has the wrong number of outputs.
    """
    if design.P is None:
        raise ParameterError("the design has no P (Abar not Hurwitz): there is no adaptive "
                             "loop to check")
    ref, smp, obs, comp, nn, T = (design.reference, design.sampled, design.observer,
                                  design.compensator, design.nn, design.T)
    if plant is None:
        Ap, Bp, Cp = design.model.A, design.model.B, design.C_meas
    else:
        Ap, Bp, Cp = linear_plant(plant, ref.p)
    Ad_p, Bd_all = zoh(Ap, Bp, T)
    Bd_p, Bd_w = Bd_all[:, 0], Bd_all[:, 1:]
    ctl = design.controller
    m, n, n_p, n_c = design.model.m, ref.n, Ap.shape[0], ctl.n_c
    n_dc = comp.n_dc if comp else 0
    if comp:
        Phi_dc, Gam_dc = sample_compensator(comp, T)
    scale = 1.0 if q_scale is None else q_scale / design.q_scale
    v = scale * design.adaptation_vector
    gM = nn.gamma_M if gamma_M is None else gamma_M
    sig0, s0 = linearised_network(nn)
    n_h = nn.n_hidden
    sizes = (n_p, n_c, n, obs.n, n_dc, n_h)
    cuts = np.cumsum((0,) + sizes)
    n_s = int(cuts[-1])

    def step(s: np.ndarray, dist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xp, xc, xl, o, xdc, dM = (s[cuts[i]:cuts[i + 1]] for i in range(6))
        y = Cp @ xp
        e = -y
        u_lc = ctl.c_c @ xc + ctl.d_c @ e
        y_l = design.C_meas @ xl[:m]
        x_cl = xl[m:]
        u_l = ctl.c_c @ x_cl + ctl.d_c @ (-y_l)
        z = np.concatenate([y_l - y, x_cl - xc])
        u_dc = (comp.c_dc @ xdc + comp.d_dc @ z) if comp else 0.0
        if obs.kind == "reduced-order":
            E_hat = np.concatenate([o, x_cl - xc])
            o_next = obs.update(o, y_l - y, u_l - u_lc + u_dc)
        else:
            E_hat = o
            o_next = obs.update(o, z, u_dc)
        w = np.concatenate([E_hat, xdc]) @ v
        u = u_lc - (sig0 @ dM + u_dc)
        nxt = np.concatenate([
            Ad_p @ xp + Bd_p * u + Bd_w @ dist, smp.Phi_c @ xc + smp.Gam_c @ e,
            smp.Abar_d @ xl, o_next, (Phi_dc @ xdc + Gam_dc @ z) if comp else xdc,
            dM - T * gM * (s0 * w + nn.k * dM)])
        return nxt, np.concatenate([y, [u]])

    n_w = Bd_w.shape[1]
    zs, zw = np.zeros(n_s), np.zeros(n_w)
    cols = [step(col, zw) for col in np.eye(n_s)]
    dcols = [step(zs, col) for col in np.eye(n_w)]
    A = np.column_stack([c[0] for c in cols])
    C = np.vstack([c[1] for c in cols]).T
    B = np.column_stack([c[0] for c in dcols]) if n_w else np.zeros((n_s, 0))
    D = np.column_stack([c[1] for c in dcols]) if n_w else np.zeros((ref.p + 1, 0))
    return control.ss(A, B, C, D, T)


def spectral_radius(A: np.ndarray) -> float:
    """``max |eig(A)|``."""
    return float(np.abs(np.linalg.eigvals(A)).max(initial=0.0))


@dataclass(frozen=True)
class AdaptationEdge:
    """Where the sampled adaptive loop (NN linearised) loses stability along one gain.

    Made by :func:`adaptation_edge`.

    Parameters
    ----------
    parameter : {"q_scale", "gamma_M"}
        The gain scanned.
    value : float
        The design's value of the parameter.
    rho : float
        Spectral radius of the loop at ``value`` (< 1: stable).
    lower : float
        Smallest stable value of the stable interval containing ``value`` (or of the first
        stable interval when ``value`` is unstable); 0 when stable down to the search limit.
    edge : float
        Its upper end: the largest stable value (bisected to ``rtol``); ``inf`` when stable up
        to the search limit, 0 when no value searched is stable.
    searched_to : float
        The largest value searched.
    plant : str
        The plant in the loop (``"model"`` or the plant's description).
    rho_curve : tuple of (float, float), default ()
        ``(value, rho)`` on the scan grid.
    """

    parameter: str
    value: float
    rho: float
    lower: float
    edge: float
    searched_to: float
    plant: str
    rho_curve: tuple[tuple[float, float], ...] = ()

    @property
    def stable(self) -> bool:
        """Whether the loop is stable at the design's value (``rho < 1``)."""
        return self.rho < 1.0

    @property
    def margin(self) -> float:
        """``edge / value`` (> 1: the design's value is below the edge)."""
        return self.edge / self.value if self.value > 0 else math.nan

    @property
    def detail(self) -> str:
        """One sentence on the stable interval, the design's value and the margin."""
        where = f"on the {self.plant}"
        if self.edge == 0:
            return (f"unstable at every {self.parameter} from {self.lower:.3g} to "
                    f"{self.searched_to:.3g} {where} (spectral radius at the design's "
                    f"{self.value:.4g}: {self.rho:.6f})")
        top = ("beyond the largest value searched" if math.isinf(self.edge)
               else f"up to {self.edge:.4g}")
        low = f" from {self.lower:.4g}" if self.lower > 0 else ""
        return (f"stable{low} {top} {where}; the design's {self.parameter} = {self.value:.4g} "
                f"(spectral radius {self.rho:.6f}, edge / value = {self.margin:.3g})")

    def to_json(self) -> dict:
        """A JSON-friendly summary (without the scan curve).

        Returns
        -------
        dict
            The fields but ``rho_curve``, plus ``margin`` and ``stable``.
        """
        return {"parameter": self.parameter, "value": self.value, "rho": self.rho,
                "lower": self.lower, "edge": self.edge, "searched_to": self.searched_to,
                "plant": self.plant, "margin": self.margin, "stable": self.stable}


#: how far (decades around the design's value) :func:`adaptation_edge` extends its scan
_DECADE_LIMIT = (-30.0, 30.0)


def adaptation_edge(design, *, parameter: str = "q_scale", plant=None,
                    plant_name: str | None = None, decades: tuple[float, float] = (-6.0, 6.0),
                    per_decade: int = 10, rtol: float = 1e-3) -> AdaptationEdge:
    """The stable interval of ``parameter`` around the design's value, and its upper edge.

    ``rho`` is evaluated on a logarithmic grid of ``parameter`` from ``10^decades[0]`` to
    ``10^decades[1]`` times the design's value (the loop matrix is affine in either gain); the
    crossings of ``rho = 1`` that bound the stable interval are bisected to ``rtol``.

    Parameters
    ----------
    design : AugmentedDesign
        A design with ``P`` (a Hurwitz ``Abar``) and ``M_0 = 0``.
    parameter : {"q_scale", "gamma_M"}, default "q_scale"
        The gain to scan: the scale of ``Q`` (i.e. of ``P``, the gain of the adaptation
        signal) or ``Gamma_M``.
    plant : LinearSystem or control.StateSpace, optional
        The plant in the loop (default the model).
    plant_name : str, optional
        How to name the plant in the result; default ``"model"`` or ``"given plant"``.
    decades : (float, float), default (-6.0, 6.0)
        The scan runs from ``10^decades[0]`` to ``10^decades[1]`` times the design's value,
        extended by six decades at a time (to ``10^-30`` and ``10^30``) while no stable value
        is found although the loop is stable with the NN's gain at zero, or while the loop
        is still stable at the top: the edge of a plant with a large high-frequency gain
        ``b`` can lie many decades below a unit ``Q``.
    per_decade : int, default 10
        Grid points per decade.
    rtol : float, default 1e-3
        Relative accuracy of the bisected edges.

    Returns
    -------
    AdaptationEdge
        The spectral radius at the design's value, the stable interval (``lower``, ``edge``)
        and the scan.

    Raises
    ------
    ParameterError
        Unknown parameter; a design without P or with M_0 != 0.
    DimensionError
        As :func:`adaptive_loop_system` for ``plant``.

    Examples
    --------
    For a design whose ``q_scale`` was left to its default, half the largest stable one,
    the margin ``edge / value`` is 2. Along ``Gamma_M`` the edge lies below
    ``2 / (T k)``, where one Euler step of the sigma-modification leak ``-k M`` of (22)
    alone, ``dM <- (1 - T Gamma_M k) dM``, becomes unstable:

    >>> import control
    >>> from adaug.modeling import LinearNormalForm
    >>> from adaug.synthesis import (LinearController, NNSettings, adaptation_edge,
    ...                              augmented_design)
    >>> model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
    >>> ctl = LinearController.pole_placement(model, model.C, [-1, -2], [-5, -6])
    >>> d = augmented_design(model, ctl, nn=NNSettings(n_hidden=3), observer_poles=[-20, -25])
    >>> edge = adaptation_edge(d)
    >>> edge.parameter, edge.stable, edge.lower, round(edge.margin, 2)
    ('q_scale', True, 0.0, 2.0)
    >>> g = adaptation_edge(d, parameter="gamma_M")
    >>> g.stable, g.value < g.edge < 2 / (d.T * d.nn.k)
    (True, True)
    """
    if parameter not in PARAMETERS:
        raise ParameterError(f"unknown parameter {parameter!r}; use one of "
                             f"{', '.join(PARAMETERS)}")
    x0 = float(design.q_scale if parameter == "q_scale" else design.nn.gamma_M)

    def at(x: float) -> np.ndarray:
        return adaptive_loop_matrix(design, plant=plant, **{parameter: x})

    A0, A1 = at(0.0), at(x0)
    D = A1 - A0

    def rho(x: float) -> float:
        return spectral_radius(A0 + (x / x0) * D)

    lo_dec, hi_dec = decades
    rho_zero = spectral_radius(A0)
    while True:
        grid = x0 * np.logspace(lo_dec, hi_dec, int(round((hi_dec - lo_dec) * per_decade)) + 1)
        grid = np.unique(np.append(grid, x0))
        r = np.array([rho(x) for x in grid])
        ok = r < 1.0
        # the scan follows the loop's own scale: with the NN's gain at zero the loop is
        # stable, so a stable interval exists below any unstable value; look further out
        # while it has not been found, or while the loop is still stable at the top
        if not ok.any() and rho_zero < 1.0 and lo_dec > _DECADE_LIMIT[0]:
            lo_dec -= 6.0
        elif ok[-1] and hi_dec < _DECADE_LIMIT[1]:
            hi_dec += 6.0
        else:
            break
    i0 = int(np.flatnonzero(grid == x0)[0])
    rho0 = float(r[i0])
    if ok[i0]:
        idx = i0
    else:
        stable = np.flatnonzero(ok)
        idx = int(stable[0]) if stable.size else -1
    name = plant_name or ("model" if plant is None else "given plant")
    curve = tuple((float(a), float(b)) for a, b in zip(grid, r, strict=True))
    if idx < 0:
        return AdaptationEdge(parameter, x0, rho0, float(grid[0]), 0.0, float(grid[-1]), name,
                              curve)

    def bisect(a: float, b: float) -> float:  # rho(a) < 1 <= rho(b) or the reverse
        sa = rho(a) < 1.0
        while b / a > 1 + rtol:
            mid = math.sqrt(a * b)
            if (rho(mid) < 1.0) == sa:
                a = mid
            else:
                b = mid
        return a if sa else b

    j = idx
    while j + 1 < grid.size and ok[j + 1]:
        j += 1
    edge = math.inf if j + 1 == grid.size else bisect(float(grid[j]), float(grid[j + 1]))
    i = idx
    while i - 1 >= 0 and ok[i - 1]:
        i -= 1
    lower = 0.0 if i == 0 else bisect(float(grid[i - 1]), float(grid[i]))
    return AdaptationEdge(parameter, x0, rho0, lower, edge, float(grid[-1]), name, curve)
