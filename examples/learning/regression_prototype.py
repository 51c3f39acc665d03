"""A NumPy prototype of a candidate learning law, measured on the bench (issue 23).

Not adaug's law: a reference implementation, in plain NumPy and one sample at a time, of what
the measurements in ``docs/learning.md`` point to, kept so that its numbers can be rerun. It
reuses a bench file's design (reference model, linear controller, the error observer's poles,
sample time) and replaces the adaptive element:

1. **A disturbance observer on the error dynamics.** The reduced-order error observer (33)
   augmented with a constant input disturbance ``d``: ``e+ = Ad e + Bd (u_l - u_lc + u_ad +
   d)``, ``d+ = d``, measured ``e_1 = y_l - y``; gains by pole placement at the design's
   observer poles and one more pole at ``-DOB_BANDWIDTH`` (mapped by ``exp(lambda T)``).
   Since ``e' = A_m e + b_m (u_l - u_lc + u_ad - Delta_1)``, ``-d_hat`` estimates
   ``Delta_1`` through a low-pass filter ``Q(z)`` of unit DC gain.
2. **The network fitted by least squares.** ``u_nn = M^T phi(eta)`` with fixed random
   features ``phi = sigma(N_0^T eta)`` (``N_0`` uniform in ``[-4, 4]``, seeded) of the scaled
   output samples ``eta = (1, y/y_s, y(t-d)/y_s, y(t-2d)/y_s)`` (``y_s`` the half-width of the
   regulated output's range in the setup's region), and ``M`` by recursive least squares on
   the regression ``M^T phi_f ~ -d_hat`` (forgetting time 100 s). ``phi_f = Q(z) phi`` is the
   regressor passed through the same filter as the target (run through the observer's own
   error dynamics), so that a lagged target is not fitted with current features.
3. **Control.** ``"nn"``: ``u_ad = u_nn(eta)``; ``"nn+dob"``: ``u_ad = u_nn(eta) + (-d_hat -
   M^T phi_f)``, the network's prediction plus the observer's estimate of what it does not
   explain; ``"dob"``: ``u_ad = -d_hat`` (a linear disturbance observer, no network);
   ``"linear"``: ``u_ad = 0`` (the same numbers as adaug's linear run: a check of this file).

Run ``python examples/learning/regression_prototype.py`` for the table of ``docs/learning.md``
(about 2 minutes: the loop is Python), or ``... hardening_spring wide nn+dob`` for one run.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import sympy as sp

from adaug.plant_file import load_setup
from adaug.synthesis.poles import place_observer
from adaug.synthesis.sampled import zoh

HERE = Path(__file__).resolve().parents[1] / "bench"
PLANTS = ("hardening_spring", "stribeck", "saturating_actuator", "arm_rd3", "zero_dynamics")
MODES = ("linear", "dob", "nn", "nn+dob")
#: the observer's extra pole for d, rad/s
DOB_BANDWIDTH = 60.0
#: hidden neurons, the half-width of the uniform N_0, RLS initial covariance and forgetting (s)
N_HIDDEN, INIT, P0, TAU = 16, 4.0, 100.0, 100.0


def run(plant_name: str, scenario: str, mode: str, seed: int = 0) -> dict:
    """One run of ``mode`` on a bench plant's scenario; RMS(y - y_l) over it and its 2nd half.

    Parameters
    ----------
    plant_name : str
        A bench file's stem (one of :data:`PLANTS`).
    scenario : str
        ``"wide"`` or ``"load"``.
    mode : str
        One of :data:`MODES`.
    seed : int, default 0
        Seed of ``N_0``.

    Returns
    -------
    dict
        ``rms``, ``rms_second_half`` (units of the regulated output) and ``diverged_at``
        (s, or None).
    """
    st = load_setup(f"{HERE / (plant_name + '.py')}:setup")
    sc = st.scenario(scenario)
    d, pl = st.design, st.plant
    T = d.T
    n = int(round(sc["t_final"] / T)) + 1
    t = np.arange(n) * T
    yc = sc["y_c"](t) if callable(sc["y_c"]) else np.full(n, float(sc["y_c"]))
    dist = sc["d"](t) if callable(sc["d"]) else np.full(n, float(sc["d"]))
    values = {q.symbol: q.value for q in pl.parameters.items_}
    dsym = list(pl.disturbances) or [sp.Symbol("_no_disturbance")]
    f = sp.lambdify([list(pl.states), pl.input, dsym], list(pl.dynamics.subs(values)), "numpy")
    h = sp.lambdify([list(pl.states)], [e.subs(values) for _, e in pl.outputs], "numpy")
    smp, ctl, m = d.sampled, d.controller, d.model.m
    Cm = d.C_meas
    Ad, Bd = zoh(d.model.A, d.model.B[:, :1], T)
    Pa = np.block([[Ad, Bd], [np.zeros((1, m)), np.ones((1, 1))]])
    Ca = np.hstack([Cm[:1], [[0.0]]])
    K = place_observer(Pa, Ca, list(d.observer.eigenvalues) + [np.exp(-DOB_BANDWIDTH * T)])
    Ao = Pa - K @ Ca
    lo, hi = st.region[str(pl.regulated)]
    ys = (hi - lo) / 2
    D = d.nn.delay_steps(T)
    N0 = np.random.default_rng(seed).uniform(-INIT, INIT, (4, N_HIDDEN))
    M, Pr = np.zeros(N_HIDDEN), np.eye(N_HIDDEN) * P0
    lam = 1.0 - T / TAU
    Xf, phi_prev, phif = np.zeros((m + 1, N_HIDDEN)), None, np.zeros(N_HIDDEN)
    x, xl, xc, o = np.zeros(pl.n), np.zeros(d.reference.n), np.zeros(ctl.n_c), np.zeros(m + 1)
    ybuf = np.zeros(2 * D)
    err = np.zeros(n)
    div = None

    def rhs(x, u, dv):
        return np.asarray(f(x, u, [dv]), float).ravel()

    for k in range(n):
        ym = np.asarray(h(x), float).ravel()
        y = float(ym[0])
        ylm = Cm @ xl[:m]
        r = np.zeros(Cm.shape[0])
        r[0] = yc[k]
        ulc_l = float(ctl.c_c @ xl[m:] + ctl.d_c @ (r - ylm))
        ulc = float(ctl.c_c @ xc + ctl.d_c @ (r - ym))
        eta = np.array([1.0, y / ys, ybuf[D - 1] / ys, ybuf[2 * D - 1] / ys])
        phi = 1.0 / (1.0 + np.exp(-(N0.T @ eta)))
        if phi_prev is None:
            phi_prev = phi
        delta_hat = -o[m]
        unn = float(M @ phi)
        uad = {"linear": 0.0, "dob": delta_hat, "nn": unn,
               "nn+dob": unn + delta_hat - float(M @ phif)}[mode]
        # the filtered regressor: phi through the observer's own error dynamics
        Xf = Ao @ Xf
        Xf[m] += phi - phi_prev
        phi_prev = phi
        phif = phi - Xf[m]
        if mode.startswith("nn"):
            g = Pr @ phif / (lam + phif @ Pr @ phif)
            M = M - g * (float(M @ phif) - delta_hat)
            Pr = (Pr - np.outer(g, phif @ Pr)) / lam
        u = ulc - uad
        e1 = float(ylm[0]) - y
        o = Pa @ o + np.concatenate([Bd[:, 0] * (ulc_l - ulc + uad), [0.0]]) + K[:, 0] * (
            e1 - float((Ca @ o)[0]))
        err[k] = -e1
        xl = smp.Abar_d @ xl + smp.bbar_r_d * yc[k]
        xc = smp.Phi_c @ xc + smp.Gam_c @ (r - ym)
        hs = T / 4
        for _ in range(4):  # RK4, 4 steps per sample, u and d held: as adaug's runs
            k1 = rhs(x, u, dist[k])
            k2 = rhs(x + hs / 2 * k1, u, dist[k])
            k3 = rhs(x + hs / 2 * k2, u, dist[k])
            k4 = rhs(x + hs * k3, u, dist[k])
            x = x + hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        ybuf = np.concatenate([[y], ybuf[:-1]])
        if not (np.all(np.isfinite(x)) and abs(y) <= 2 * max(abs(lo), abs(hi))):
            div, err = float(t[k]), err[:k + 1]
            break
    return {"rms": float(np.sqrt(np.mean(err ** 2))),
            "rms_second_half": float(np.sqrt(np.mean(err[len(err) // 2:] ** 2))),
            "diverged_at": div}


def main(argv: list[str]) -> None:
    if argv:
        print(run(*argv))
        return
    print(f"{'plant':20s} {'scenario':8s} " + " ".join(f"{m:>10s}" for m in MODES))
    for p in PLANTS:
        for s in ("wide", "load"):
            cells = []
            for m in MODES:
                r = run(p, s, m)
                cells.append("DIVERGED" if r["diverged_at"] is not None else f"{r['rms']:.3g}")
            print(f"{p:20s} {s:8s} " + " ".join(f"{c:>10s}" for c in cells), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
