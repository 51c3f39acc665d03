"""The one place for the numbers of the paper's three cases.

``STATED`` holds every number the paper prints for the plants, as printed, with where it is
printed. The values the toolkit *uses* are derived from them below, and every choice the paper
leaves open is made here once, with its reason (``DECISIONS``). Nothing else in adaug types a
physical number of the paper's plants.

Torsional pendulum
------------------
The stated physical parameters (``J_i = 0.103 kg m^2``, ``B = 0.0018``, ``K = 2.2625``,
``K_vt = 0.42``, text after eq. (27)) do not reproduce the experimentally identified transfer
function (28): with them ``K_vt/J_3 = 4.08`` (eq. (28): ``K_a = 40.46``), ``B/J = 0.0175``
(``c = 0.1786``) and ``sqrt(K/J) = 4.69 rad/s`` (``omega_p1 = 16``). The three ratios that a
three-equal-disk chain can show, ``K/J``, ``B/J`` and ``K_vt/J``, are instead fitted to all ten
numbers of (28) by least squares in logarithms (:func:`identify_torsional`), and the absolute
scale is fixed by the stated ``K_vt = 0.42 N m/V``. This gives ``J ~ 0.0104`` (so the printed
0.103 is a misplaced decimal point), ``B ~ 0.00185`` (stated 0.0018 agrees) and ``K ~ 2.66``
(stated 2.2625 does not). The same values reproduce the middle-disk transfer function (36) from
the stated inertias of that section and the model (38)/(39), which is the independent evidence
that the identification is right (see ``adaug paper-check``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Stated:
    """A number as the paper prints it."""

    value: float
    unit: str
    where: str


# --------------------------------------------------------------------- as printed in the paper
STATED: dict[str, dict[str, Stated]] = {
    "torsional": {
        "J": Stated(0.103, "kg*m^2", "text after eq. (27), J_i, i = 1, 2, 3"),
        "B": Stated(0.0018, "N*m*s/rad", "text after eq. (27)"),
        "K": Stated(2.2625, "N*m/rad", "text after eq. (27)"),
        "K_d": Stated(0.05, "N*m/V", "text after eq. (27)"),
        "K_vt": Stated(0.42, "N*m/V", "text after eq. (27)"),
    },
    "tf28": {  # theta3/u, bottom disk, experimentally determined
        "K_a": Stated(40.46, "rad/(V*s^2)", "eq. (28)"),
        "zeta_z1": Stated(0.009, "1", "eq. (28)"), "omega_z1": Stated(9.87, "rad/s", "eq. (28)"),
        "zeta_z2": Stated(0.0035, "1", "eq. (28)"), "omega_z2": Stated(25.8, "rad/s", "eq. (28)"),
        "c": Stated(0.1786, "1/s", "eq. (28)"),
        "zeta_p1": Stated(0.00559, "1", "eq. (28)"), "omega_p1": Stated(16.0, "rad/s", "eq. (28)"),
        "zeta_p2": Stated(0.00323, "1", "eq. (28)"), "omega_p2": Stated(27.7, "rad/s", "eq. (28)"),
    },
    "zeros29": {"eigenvalues": Stated(float("nan"), "1/s",
                                      "text after eq. (29): -0.089 +- 15.97i, -0.893 +- 27.66i")},
    "tf30": {"K": Stated(13.49, "rad/(V*s^2)", "eq. (30)"), "c": Stated(0.18, "1/s", "eq. (30)")},
    "lead32": {"K1": Stated(0.67, "V/rad", "eq. (32)"), "a1": Stated(4.8, "1/s", "eq. (32)"),
               "b1": Stated(0.1786, "1/s", "eq. (32)")},
    "middle_inertias": {
        "J1": Stated(0.0078, "kg*m^2", "text before eq. (36)"),
        "J2": Stated(0.0078, "kg*m^2", "text before eq. (36)"),
        "J3": Stated(0.0138, "kg*m^2", "text before eq. (36)"),
    },
    "tf36": {  # theta2/u, middle disk
        "K_a": Stated(10170.0, "rad/(V*s^4)", "eq. (36)"),
        "zeta_z1": Stated(0.0064, "1", "eq. (36)"), "omega_z1": Stated(18.4, "rad/s", "eq. (36)"),
        "c": Stated(0.1877, "1/s", "eq. (36)"),
        "zeta_p1": Stated(0.0059, "1", "eq. (36)"), "omega_p1": Stated(16.0, "rad/s", "eq. (36)"),
        "zeta_p2": Stated(0.0037, "1", "eq. (36)"), "omega_p2": Stated(30.7, "rad/s", "eq. (36)"),
    },
    "tf38": {
        "K": Stated(5159.0, "rad/(V*s^4)", "eq. (38)"), "c": Stated(0.18, "1/s", "eq. (38)"),
        "zeta_n": Stated(0.0046, "1", "eq. (38)"), "omega_n": Stated(19.6, "rad/s", "eq. (38)"),
    },
    "cart": {
        "M": Stated(0.815, "kg", "text after eq. (42)"),
        "m": Stated(0.21, "kg", "text after eq. (42)"),
        "l_p": Stated(0.305, "m", "text after eq. (42)"),
        "g": Stated(9.8, "m/s^2", "text after eq. (42)"),
        "a1": Stated(2.33, "N/V", "eq. (42) and text after it"),
        "a2": Stated(10.42, "N*s/m", "eq. (42) and text after it"),
    },
    "experiments": {  # the scenarios of Figs. 4-13
        "torsional_square_amplitude": Stated(20.0, "deg", "text before Fig. 4 ('20 deg')"),
        "cart_square_amplitude": Stated(0.15, "m", "text before Fig. 12"),
        "cart_square_frequency": Stated(0.01, "Hz", "text before Fig. 12"),
        "cart_controller_on": Stated(7.8, "s", "text after Fig. 10"),
        "cart_nn_off": Stated(44.6, "s", "text after Fig. 11"),
        "cart_x_bound": Stated(0.05, "m", "text after Fig. 10 ('within +-0.05 m')"),
        "cart_theta_bound": Stated(1.0, "deg", "text after Fig. 10 ('and +-1 deg')"),
    },
    "disturbance35": {  # V_d(t) = sum a_i sin(w_i t), eq. (35)
        "a1": Stated(0.5, "V", "eq. (35)"), "w1": Stated(1.0, "rad/s", "eq. (35)"),
        "a2": Stated(0.3, "V", "eq. (35)"), "w2": Stated(2.0, "rad/s", "eq. (35)"),
        "a3": Stated(0.2, "V", "eq. (35)"), "w3": Stated(10.0, "rad/s", "eq. (35)"),
        "a4": Stated(0.2, "V", "eq. (35)"), "w4": Stated(15.7, "rad/s", "eq. (35)"),
        "a5": Stated(0.2, "V", "eq. (35)"), "w5": Stated(27.7, "rad/s", "eq. (35)"),
    },
}

# matrices printed in the paper (kept as printed, for the audit)
STATED_MATRICES: dict[str, tuple[np.ndarray, str]] = {
    "A_m39": (np.array([[0, 1, 0, 0], [-127.5, -0.1786, 127.5, 0], [0, 0, 0, 1],
                        [255, 0, -255, -0.1786]]), "eq. (39)"),
    "b_m39": (np.array([0, 0, 0, 40.47]), "eq. (39)"),
    "A_m31": (np.array([[0, 1], [0, -0.18]]), "eq. (31)"),
    "b_m31": (np.array([0, 13.49]), "eq. (31)"),
    "A_c40": (np.array([[-1.5, 1, 0, 0], [-128.7, -0.2, 128.7, 0], [-1.5, 0, 0, 1],
                        [992.6, -22.8, -1016.9, -133.8]]), "eq. (40)"),
    "b_c40": (np.array([-1.55, -1.20, -1.54, -1.19]), "eq. (40)"),
    "c_c40": (np.array([-18.26, 0.56, 18.83, 3.30]), "eq. (40)"),
    "d_c40": (np.array([0.0]), "eq. (40)"),
}

# eigenvalue sets printed in the paper (complex numbers as printed)
STATED_SPECTRA: dict[str, tuple[tuple[complex, ...], str]] = {
    "zeros29": ((-0.089 + 15.97j, -0.089 - 15.97j, -0.893 + 27.66j, -0.893 - 27.66j),
                "text after eq. (29)"),
    "zeros37": ((-0.089 + 15.97j, -0.089 - 15.97j), "text after eq. (37)"),
    "observer_bottom": ((-46.2 + 46.2j, -46.2 - 46.2j), "text after eq. (33)"),
    "observer_middle": ((-182.3 + 440.5j, -182.3 - 440.5j, -440.1 + 182.5j, -440.1 - 182.5j),
                        "text after eq. (40)"),
    "abar_pendulum": ((-0.3, -4.9 + 1.3j, -4.9 - 1.3j, -8.2 + 5.9j, -8.2 - 5.9j, -10.3 + 2.4j,
                       -10.3 - 2.4j, -31.6), "text after eq. (46) (printed '-10.3 +- 2.4')"),
    "observer_pendulum": ((-1.0, -99.9, -26.5 + 24.0j, -26.5 - 24.0j), "text after eq. (46)"),
}

# other printed design numbers used by the audit
STATED_DESIGN: dict[str, Stated] = {
    "lead_omega_n": Stated(3.0, "rad/s", "text before eq. (32)"),
    "lead_zeta": Stated(0.8, "1", "text before eq. (32)"),
}


def stated(group: str, name: str) -> float:
    """A stated value (raises ``KeyError`` with the known names when absent)."""
    return STATED[group][name].value


# --------------------------------------------------------------------- torsional identification
def _tf28_vector() -> np.ndarray:
    s = STATED["tf28"]
    keys = ["K_a", "c", "zeta_z1", "omega_z1", "zeta_z2", "omega_z2", "zeta_p1", "omega_p1",
            "zeta_p2", "omega_p2"]
    return np.array([s[k].value for k in keys])


def chain_tf_coefficients(J: tuple[float, float, float], B: float, K: float, K_vt: float,
                          output: int) -> dict[str, float]:
    """Factored transfer function ``theta_output/u`` of the linear, friction-free disk chain (27).

    A purely numerical evaluation (NumPy eigenvalues), independent of the SymPy pipeline, so
    that the identification does not depend on the code it is used to test.
    ``output`` is 1, 2 or 3 (disk index). Returns gain, real pole ``c`` and the (zeta, omega)
    of each complex zero and pole pair, sorted by omega.
    """
    Jd = np.asarray(J, dtype=float)
    Kmat = K * np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 1]])
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[3:, :3] = -Kmat / Jd[:, None]
    A[3:, 3:] = -np.diag(B / Jd)
    b = np.zeros(6)
    b[5] = K_vt / Jd[2]
    c = np.zeros(6)
    c[output - 1] = 1.0
    # zeros: generalized eigenvalues of the Rosenbrock pencil
    import scipy.linalg as sla  # SciPy is loaded only when the chain is evaluated

    big = np.block([[A, b[:, None]], [c[None, :], np.zeros((1, 1))]])
    E = np.zeros((7, 7))
    E[:6, :6] = np.eye(6)
    z = sla.eigvals(big, E)
    z = z[np.isfinite(z) & (np.abs(z) < 1e9)]
    p = np.linalg.eigvals(A)
    v = b.copy()
    r = 0
    for r in range(1, 7):
        if abs(c @ v) > 1e-12 * np.abs(v).max():
            break
        v = A @ v
    gain = float(c @ v)

    def pairs(roots):
        cpx = sorted((r for r in roots if r.imag > 1e-9), key=abs)
        return [(float(-r.real / abs(r)), float(abs(r))) for r in cpx]

    reals = sorted(float(-x.real) for x in p if abs(x.imag) < 1e-9 and abs(x) > 1e-9)
    out = {"K_a": gain, "c": reals[0] if reals else float("nan"), "relative_degree": r}
    for i, (zeta, w) in enumerate(pairs(z), 1):
        out[f"zeta_z{i}"], out[f"omega_z{i}"] = zeta, w
    for i, (zeta, w) in enumerate(pairs(p), 1):
        out[f"zeta_p{i}"], out[f"omega_p{i}"] = zeta, w
    return out


@dataclass(frozen=True)
class TorsionalIdentification:
    """Result of fitting the equal-disk chain (27) to the identified transfer function (28)."""

    J: float
    B: float
    K: float
    K_vt: float
    relative_residuals: dict[str, float]


@functools.cache
def identify_torsional() -> TorsionalIdentification:
    """Fit ``K/J``, ``B/J``, ``K_vt/J`` to all ten numbers of eq. (28); scale by ``K_vt``.

    Least squares on the logarithms of ``(K_a, c, zeta_z1, omega_z1, ..., omega_p2)``; the
    model is :func:`chain_tf_coefficients` with three equal inertias (the configuration the
    paper gives for the bottom-disk experiments). ``K_vt`` keeps its stated value.
    """
    from scipy.optimize import least_squares  # only for the (cached) identification

    keys = ["K_a", "c", "zeta_z1", "omega_z1", "zeta_z2", "omega_z2", "zeta_p1", "omega_p1",
            "zeta_p2", "omega_p2"]
    target = np.log(_tf28_vector())
    K_vt = stated("torsional", "K_vt")

    def coeffs(theta):
        k_j, b_j, kvt_j = np.exp(theta)
        J = K_vt / kvt_j
        return chain_tf_coefficients((J, J, J), b_j * J, k_j * J, K_vt, output=3)

    def resid(theta):
        c = coeffs(theta)
        return np.log([c[k] for k in keys]) - target

    s = STATED["tf28"]
    theta0 = np.log([s["omega_p1"].value ** 2, s["c"].value, s["K_a"].value])
    sol = least_squares(resid, theta0, xtol=1e-14, ftol=1e-14, gtol=1e-14)
    k_j, b_j, kvt_j = np.exp(sol.x)
    J = K_vt / kvt_j
    fitted = coeffs(sol.x)
    rel = {k: float(fitted[k] / s[k].value - 1.0) for k in keys}
    return TorsionalIdentification(J=float(J), B=float(b_j * J), K=float(k_j * J), K_vt=K_vt,
                                   relative_residuals=rel)


# ------------------------------------------------------------ choices the paper leaves open
@dataclass(frozen=True)
class Choice:
    """A value the paper does not give, chosen once for all scenarios of a plant."""

    value: float
    unit: str
    reason: str


CHOICES: dict[str, dict[str, Choice]] = {
    "torsional": {
        # Friction of eq. (27) (f_ci): the paper names Coulomb friction and stiction, no values.
        "f_c3": Choice(1.0e-3, "N*m", "kinetic friction of the driven (bottom) disk: "
                       "motor bearings; 0.24% of the stall torque of 0.42 N*m at 1 V"),
        "f_s3": Choice(1.5e-3, "N*m", "breakaway (static) friction, 1.5 x kinetic"),
        "f_c12": Choice(0.5e-3, "N*m", "kinetic friction of disks 1 and 2 (bearings only,"
                        " no motor), half that of the driven disk"),
        "f_s12": Choice(0.75e-3, "N*m", "static friction of disks 1 and 2, 1.5 x kinetic"),
        "v_s": Choice(0.05, "rad/s", "Stribeck velocity (3 deg/s)"),
        "v_eps": Choice(2.0e-3, "rad/s", "smoothing velocity of tanh(v/v_eps); far below the "
                        "velocities of the experiments (> 0.1 rad/s), and the friction slope "
                        "f_s/v_eps/J ~ 70 1/s stays far inside RK4's stability at 1 kHz"),
    },
    "cart": {
        "c_M": Choice(4.3, "N*s/m", "cart viscous damping, the order of the equivalent "
                      "viscous damping quoted for Quanser IP02-class carts; the paper gives none"),
        "c_m": Choice(0.0024, "N*m*s/rad", "pendulum pivot damping, the order quoted for "
                      "Quanser pendulum pivots; the paper gives none"),
        "f_c": Choice(0.5, "N", "Coulomb friction of the cart (Psi of eq. (41))"),
        "f_s": Choice(0.8, "N", "breakaway friction of the cart (stiction in Psi)"),
        "v_s": Choice(0.01, "m/s", "Stribeck velocity of the cart"),
        "v_eps": Choice(1.0e-3, "m/s", "smoothing velocity of tanh(v/v_eps); friction slope "
                        "f_s/v_eps/(M+m) ~ 780 1/s, inside RK4's stability at 0.25 ms sub-steps"),
        "f_r": Choice(0.05, "N", "amplitude of the rack-and-pinion mesh ripple "
                      "(position dependence of Psi)"),
        "pitch": Choice(3.0e-3, "m", "rack tooth pitch of the ripple"),
    },
    "verification": {
        "M_bar": Choice(1.0, "V", "assumed bound of the ideal NN output weights of Theorem 1 "
                        "(they exist, their size is not known); used only by the ultimate-bound "
                        "estimate of adaug verify"),
        "eps_star": Choice(0.1, "V", "assumed NN reconstruction error bound of Theorem 1; "
                           "used only by the ultimate-bound estimate"),
    },
    "simulation": {
        "T": Choice(1.0e-3, "s", "controller sample time: 1 kHz, well above 10x the fastest "
                    "observer pole (about 476 rad/s = 76 Hz, middle disk)"),
        # The built-in cases: the fewest RK4 steps per sample whose integration error (the
        # outputs without encoders against 32 steps per sample, every closed-loop run of the
        # case's scenarios, tests/test_sim_scenarios.py) stays below 0.1 encoder quantum.
        "torsional_substeps": Choice(2, "1", "RK4 steps per sample (0.5 ms) of the torsional "
                                     "truth models: error <= 0.024 quantum in every closed-loop "
                                     "run (1 step: 0.14; 4 steps: 0.006; measured 2026-12-16); "
                                     "the open-loop run under "
                                     "V_d, which no encoder reads, 0.48 quantum = 1.9e-4 rad; "
                                     "h*lambda <= 0.04 (friction slope ~72 1/s, flexible modes "
                                     "<= 31 rad/s)"),
        "cart_substeps": Choice(4, "1", "RK4 steps per sample (0.25 ms) of the cart truth "
                                "model: error <= 0.095 quantum in every closed-loop run, the "
                                "worst the adaptive square-wave run 6 s after the command "
                                "falls (2 steps: 0.33 there; measured 2026-12-16 with the "
                                "sampled-data observer); h*lambda <= 0.2 for the friction "
                                "slope ~780 1/s"),
        "torsional_square_period": Choice(20.0, "s", "the paper's '20 Hz' square wave cannot be "
                                          "right for a 3 rad/s loop (it would not move); read "
                                          "as a 20 s period, 10 s per level, several settling "
                                          "times of the dominant mode (1/(zeta w_n) = 0.42 s)"),
        "torsional_encoder": Choice(2 * 3.141592653589793 / 16000, "rad",
                                    "assumed encoder quantum, 16000 counts/rev (ECP-class "
                                    "torsional plants); the paper gives none"),
        "cart_encoder": Choice(5.0e-5, "m", "stated: 0.05 mm cart encoder resolution"),
        "pendulum_encoder": Choice(0.09 * 3.141592653589793 / 180, "rad",
                                   "stated: 0.09 deg pendulum encoder resolution"),
        "torsional_u_max": Choice(10.0, "V", "DAC/amplifier limit of the motor voltage"),
        "cart_u_max": Choice(6.0, "V", "motor voltage limit of the cart amplifier"),
        "track_half_length": Choice(0.4, "m", "usable half-length of the cart track"),
        # faults (adaug.paper.faults): defaults of `adaug run ... --fault NAME`, and pass criteria
        "fault_seed": Choice(0, "1", "seed of the pseudo-random fault sequences (noise, "
                             "jitter, random initial weights): reruns are bit-identical"),
        "fault_noise_quanta": Choice(1.0, "1", "white sensor noise std in encoder quanta of "
                                     "each output: noise of the order of the resolution"),
        "fault_quantisation": Choice(1.0, "1", "encoder quantum as a multiple of the stated "
                                     "resolutions (1: the encoders of the paper)"),
        "fault_rate_limit": Choice(200.0, "V/s", "slew-rate limit of the amplifier output: "
                                   "full scale (10 V) in 50 ms, slower than the 1 ms sample"),
        "fault_delay": Choice(1, "samples", "one sample of computation delay: u_k is applied "
                              "at t_(k+1)"),
        "fault_jitter": Choice(0.5, "1", "largest extra delay of the input update, as a "
                               "fraction of T (uniform in [0, value] per sample)"),
        "fault_dropout": Choice(0.1, "s", "length of a sensor dropout (last value held): 100 "
                                "samples, a few % of the dominant time constant"),
        "fault_mass_step": Choice(20.0, "%", "step in the driven mass: bottom disk inertia J3 "
                                  "(torsional) or cart mass M (cart) +20 %, e.g. a load added"),
        "fault_nn_init": Choice(0.1, "1", "std of normally distributed initial NN weights M and "
                                "N (the designs start from M = 0, N uniform in +-0.1)"),
        "fault_gate_off": Choice(1.0, "s", "the adaptive element switched off (g = 0) for 1 s "
                                 "and back on"),
        "fault_event_time": Choice(5.0, "s", "time after the controller starts at which a "
                                   "dropout, mass step or gate switch happens"),
        "fault_torsional_horizon": Choice(12.0, "s", "fault runs of torsional tracking: the "
                                          "first level, its fall at 10 s and 2 s after it"),
        "fault_cart_horizon": Choice(12.0, "s", "fault runs of cart regulation: 12 s after the "
                                     "controller starts, before the NN is switched off"),
        "fault_error_factor": Choice(2.0, "1", "pass criterion: peak |y - y_l| under a fault "
                                     "<= 2 x the fault-free peak + 5 encoder quanta"),
        "fault_error_quanta": Choice(5.0, "1", "encoder quanta allowed on top of 2 x the "
                                     "fault-free peak error (what quantisation alone adds)"),
        "fault_weight_factor": Choice(3.0, "1", "pass criterion: peak ||M|| + ||N||_F <= 3 x "
                                      "max(fault-free peak, initial norm): sigma-modification "
                                      "keeps the weights in a bounded set"),
        "torsional_square_low": Choice(0.0, "deg", "the 20 deg square wave read as levels 0 and "
                                       "20 deg (a step of 20 deg from rest), not +-20 deg: the "
                                       "paper says '20 deg' and Fig. 4 starts from rest"),
        "torsional_tracking_horizon": Choice(40.0, "s", "two periods of the 20 s square wave: "
                                             "two rising and two falling steps"),
        "torsional_disturbance_horizon": Choice(40.0, "s", "about 6 periods of the slowest "
                                                "sinusoid of (35) (1 rad/s)"),
        "torsional_disturbance_settle": Choice(10.0, "s", "disturbance RMS taken over t >= 10 s, "
                                               "after the start-up transient of the 1 rad/s "
                                               "component and of the weights"),
        "level_settled_fraction": Choice(0.5, "1", "'after the transient' for a square wave: "
                                         "the last half of every level (5 s of each 10 s level, "
                                         "> 10 time constants of the reference model)"),
        "level_end_window": Choice(0.5, "s", "the steady-state error of a level is the mean of "
                                   "y - y_l over its last 0.5 s (averages out encoder-size "
                                   "ripple)"),
        "torsional_angle_bound": Choice(6.283185307179586, "rad", "a run is called divergent "
                                        "when a disk turns more than one revolution (the "
                                        "commands are 20 deg)"),
        "cart_theta0": Choice(1.0, "deg", "initial pendulum angle when the controller starts "
                              "(swung up 'by hand'; the paper gives none): the +-1 deg band of "
                              "Fig. 11, cart at rest at the track centre"),
        "cart_regulation_horizon": Choice(60.0, "s", "end of the regulation run (absolute time): "
                                          "15.4 s after the NN is switched off"),
        "cart_settle": Choice(5.0, "s", "'after the transient' for the cart: from 5 s after the "
                              "controller starts (several times the slowest closed-loop pole "
                              "pair's time constant, 1/4.9 s)"),
        "cart_square_low": Choice(0.0, "m", "the 0.15 m square wave read as levels 0 and 0.15 m "
                                  "(as the torsional one), inside the +-0.4 m track"),
        "theta_bound": Choice(1.5707963267948966, "rad", "the pendulum has fallen at |theta| > "
                              "pi/2 (divergence)"),
    },
    # the design neighbourhood over which adaug reproduce reports every claim's range
    # (adaug.paper.sensitivity)
    "sensitivity": {
        "gamma_M": Choice(0.2, "1", "Gamma_M x (1 -+ 0.2), Gamma_N and k kept: the paper's "
                          "0.5 (bottom disk) is one round number, its neighbours as plausible"),
        "q_edge_low": Choice(0.4, "1", "q_scale at 0.4 of the stability edge instead of half of "
                             "it: gain margins 2.5 and (next entry) 1.67 around the chosen 2"),
        "q_edge_high": Choice(0.6, "1", "q_scale at 0.6 of the edge"),
        "observer": Choice(0.1, "1", "every error-observer pole x (1 -+ 0.1), q_scale kept: the "
                           "paper's poles are round numbers of no stated origin"),
        "truth_draws": Choice(4, "1", "truth models drawn per case, each parameter times its "
                              "own uniform factor (next two entries)"),
        "mechanical": Choice(0.05, "1", "inertias, masses, lengths, stiffness, motor and "
                             "amplifier constants x U(0.95, 1.05): an identification's accuracy "
                             "(the identified (28) fits the paper's transfer function to "
                             "< 1 %); g and the rack pitch kept"),
        "friction": Choice(0.3, "1", "friction and damping (f_c*, f_s*, v_s, v_eps, B, c_M, c_m, "
                           "f_r) x U(0.7, 1.3): the paper gives no friction values, the chosen "
                           "ones are assumptions of their order of magnitude"),
        "seed": Choice(0, "1", "seed of the truth draws (numpy SeedSequence)"),
    },
}


DECISIONS: tuple[dict[str, str], ...] = (
    {
        "id": "torsional-physics",
        "stated": "J_i = 0.103 kg m^2, B = 0.0018 N m s/rad, K = 2.2625 N m/rad, K_vt = 0.42 N m/V",
        "used": "J, B, K identified from eq. (28) (identify_torsional), K_vt = 0.42 as stated",
        "why": "the stated values give K_vt/J = 4.08, B/J = 0.0175, sqrt(K/J) = 4.69 against "
               "40.46, 0.1786, 16 in the identified eq. (28); the identified values reproduce "
               "(28), (36) and (38)/(39) to about 2 %",
    },
    {
        "id": "torsional-models",
        "stated": "eq. (30) K = 13.49, c = 0.18; eq. (38) K = 5159, c = 0.18, zeta = 0.0046, "
                  "omega = 19.6; eq. (39) matrices",
        "used": "derived from the physics: (30) as the rigid-body chain (all shafts rigid), (38) "
                "with the top-middle shaft rigid and equal inertias J",
        "why": "never copy a number that can be derived; the derived models agree with the "
               "stated ones within the printed precision or 2 % (adaug paper-check)",
    },
    {
        "id": "torsional-zero-dynamics",
        "stated": "zero dynamics (29): eigenvalues -0.089 +- 15.97i and -0.893 +- 27.66i",
        "used": "the zeros of the derived (28): about -0.089 +- 9.87i and -0.089 +- 25.84i",
        "why": "the stated values are the flexible poles of (28) (-zeta w +- i w sqrt(1 - zeta^2) "
               "= -0.0894 +- 15.997i, -0.0895 +- 27.70i), with -0.893 a misplaced decimal "
               "point; the zeros of (28) are at 9.87 and 25.8 rad/s as (28) itself states",
    },
    {
        "id": "cart-typos",
        "stated": "eq. (43): -c_m/(m l_p) thetadot and (3/4) c_m thetadot cos(theta); eq. (44): "
                  "3 c_m/(4 m l_p)",
        "used": "the normal form derived from (41) by SymPy: c_m/(m l_p^2) and "
                "3 c_m cos(theta)/(4 l_p)",
        "why": "dimensional analysis: c_m thetadot is a torque (N m), so dividing by m l_p "
               "gives m/s^2 where eq. (43) needs 1/s^2 and N where it needs N/l_p",
    },
    {
        "id": "friction",
        "stated": "f_ci (eq. (27)) and Psi, c_M, c_m (eq. (41)) are named but not quantified",
        "used": "smooth Stribeck friction and a mesh ripple with the values of CHOICES",
        "why": "the experiments' friction is the point of Figs. 4 and 7; chosen once per plant "
               "and never per scenario",
    },
)


def torsional_values(config: str) -> dict[str, tuple[float, str, str]]:
    """``{name: (value, unit, source)}`` of the torsional truth model for a configuration.

    ``config`` is ``"bottom"`` (three equal inertias) or ``"middle"`` (the inertias with the
    added masses, text before eq. (36)).
    """
    ident = identify_torsional()
    src = "identified from eq. (28) (parameters.identify_torsional)"
    if config == "bottom":
        Js = {f"J{i}": (ident.J, "kg*m^2", src) for i in (1, 2, 3)}
    elif config == "middle":
        mi = STATED["middle_inertias"]
        Js = {k: (v.value, v.unit, v.where) for k, v in mi.items()}
    else:
        raise ValueError(f"unknown torsional configuration {config!r}; use 'bottom' or 'middle'")
    tc = CHOICES["torsional"]
    ch = {k: (c.value, c.unit, "assumed: " + c.reason) for k, c in tc.items()}
    vals = {
        **Js,
        "B": (ident.B, "N*m*s/rad", src),
        "K": (ident.K, "N*m/rad", src),
        "K_vt": (ident.K_vt, "N*m/V", STATED["torsional"]["K_vt"].where),
        "K_d": (stated("torsional", "K_d"), "N*m/V", STATED["torsional"]["K_d"].where),
        "f_c1": ch["f_c12"], "f_c2": ch["f_c12"], "f_c3": ch["f_c3"],
        "f_s1": ch["f_s12"], "f_s2": ch["f_s12"], "f_s3": ch["f_s3"],
        "v_s": ch["v_s"], "v_eps": ch["v_eps"],
    }
    return vals


def cart_values() -> dict[str, tuple[float, str, str]]:
    """``{name: (value, unit, source)}`` of the cart-pendulum truth model."""
    st = {k: (v.value, v.unit, v.where) for k, v in STATED["cart"].items()}
    ch = {k: (c.value, c.unit, "assumed: " + c.reason) for k, c in CHOICES["cart"].items()}
    return {**st, **ch}
