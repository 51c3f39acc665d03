"""Bench plant 2 (velocity-dependent): a servo drive with Stribeck friction.

A rotary drive (motor and load on one stiff shaft, inertia ``J``, kg*m^2) driven through a
voltage-controlled amplifier of gain ``k_a`` (N*m/V, amplifier and torque constant; input
``u`` in V), with viscous friction ``b`` (N*m*s/rad) and the static Stribeck curve of
:func:`adaug.modeling.stribeck`: breakaway torque ``T_s`` at rest decaying to the Coulomb
level ``T_c`` above the Stribeck velocity ``v_s`` (rad/s), smoothed by ``tanh(omega/v_eps)``.
A load torque ``T_L`` (N*m) acts on the shaft. The shaft angle ``theta`` (rad) is measured
and regulated; relative degree 2::

    J theta'' = k_a u - b omega - (T_c + (T_s - T_c) exp(-(omega/v_s)^2)) tanh(omega/v_eps)
                - T_L

The friction is what a linear element cannot cancel: it is a function of the velocity that
changes sign at every reversal and falls by 43 % between rest and 2 v_s. The design's model
is the rigid-body model of the frictionless drive, ``(k_a/J) / (s (s + b/J))``; the plant
integrates, so the pole-placement controller has no integrator of its own.

The friction law is the static part of Armstrong-Helouvry, Dupont and Canudas de Wit,
"A survey of models, analysis tools and compensation methods for the control of machines
with friction", Automatica 30(7), 1994; the values are assumed, of the size of a small geared
servo axis (breakaway 3.5 % of the peak torque of 10 N*m, Stribeck velocity 0.1 rad/s). The
smoothing velocity 5 mrad/s keeps the friction's slope at rest (T_s / (J v_eps) = 1400 1/s)
inside the RK4 stability limit at the simulator's 0.25 ms substep. Try::

    adaug derive examples/bench/stribeck.py:setup
    adaug verify examples/bench/stribeck.py:setup
    adaug run examples/bench/stribeck.py:setup wide --out /tmp/bench_stribeck
"""

import numpy as np
import sympy as sp

from adaug import (
    LinearController,
    LinearNormalForm,
    NNSettings,
    Parameter,
    ParameterSet,
    PlantSetup,
    augmented_design,
    from_mechanical,
    linearize,
    rigid_body_model,
)
from adaug.modeling import stribeck, symbolic_linearization
from adaug.sim import pulse

#: amplitude of the "wide" sweep, rad
WIDE = 0.5
#: frequency of the sweep at its start and its end, Hz (peak speed 0.16 to 1.6 rad/s)
SWEEP_F0, SWEEP_F1 = 0.05, 0.5
#: horizon of the "wide" sweep, s
WIDE_T = 30.0
#: command of the "load" scenario, rad, and the load torque, N*m
LOAD_COMMAND, LOAD_TORQUE = 0.3, 0.5


def plant():
    """The drive's equation of motion (input: amplifier voltage u, V; load torque T_L, N*m)."""
    th, w, al, u, T_L = sp.symbols("theta omega alpha u T_L")
    J, b, k_a, T_c, T_s, v_s, v_eps = sp.symbols("J b k_a T_c T_s v_s v_eps", positive=True)
    par = ParameterSet.of([
        Parameter(J, 0.05, "kg*m^2", "assumed: motor and load of a geared servo axis"),
        Parameter(b, 0.1, "N*m*s/rad", "assumed: viscous friction of bearings and gear"),
        Parameter(k_a, 1.0, "N*m/V", "assumed: amplifier gain times torque constant"),
        Parameter(T_c, 0.2, "N*m", "assumed: Coulomb (kinetic) friction, 2 % of peak torque"),
        Parameter(T_s, 0.35, "N*m", "assumed: breakaway torque (Armstrong-Helouvry 1994 form)"),
        Parameter(v_s, 0.1, "rad/s", "assumed: Stribeck velocity"),
        Parameter(v_eps, 0.005, "rad/s", "smoothing of sign(omega), well below v_s"),
    ])
    return from_mechanical(
        "stribeck", q=(th,), qd=(w,), qdd=(al,), input=u, input_unit="V",
        equations=[J * al + b * w + stribeck(w, T_c, T_s, v_s, v_eps) - k_a * u + T_L],
        q_units=("rad",), outputs=[("theta", th)], regulated="theta", parameters=par,
        disturbances=(T_L,), disturbance_units=("N*m",),
        description="servo drive with Stribeck friction (stiction, Coulomb, viscous)")


def linear_plant():
    """The drive without its nonlinearity: no Coulomb or static friction (viscous b kept)."""
    return symbolic_linearization(plant().with_values(T_c=0.0, T_s=0.0))


def sweep(amplitude, f0, f1, horizon):
    """``amplitude sin(phase)``, frequency rising linearly from f0 to f1 Hz over ``horizon``."""
    rate = (f1 - f0) / horizon

    def y_c(t):
        t = np.asarray(t)
        return amplitude * np.sin(2 * np.pi * (f0 * t + 0.5 * rate * t ** 2))

    return y_c


def setup():
    """The plant, its augmented design (model: rigid body without friction), region, scenarios."""
    p = plant()
    model = LinearNormalForm.from_transfer_function(
        rigid_body_model(linearize(linear_plant()).transfer_function()))
    # real regulator poles and a fast observer: the stiffest 1-DOF loop whose reference step
    # overshoots by no more than 13 % (the lead (32) with its zero on the model's pole gives a
    # clean step but a static stiffness of 0.25 N*m/rad, below the breakaway torque per rad)
    ctl = LinearController.pole_placement(model, model.C, [-10, -11.5], [-80, -88])
    # the toolkit's default network gains (no per-plant tuning); plant=p: the default
    # adaptation gain is also stable on the plant's own linearisation at rest
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=8, n_u=2, n_y=3), plant=p,
                              observer_poles=[-150 + 150j, -150 - 150j], name="stribeck")
    region = {"theta": (-1.0, 1.0), "omega": (-4.0, 4.0), "u": (-10.0, 10.0)}
    scenarios = {
        # 0.5 rad sine, 0.05 -> 0.5 Hz: the speed passes through the Stribeck region at every
        # reversal and sweeps 0.16 -> 1.6 rad/s at the crossings
        "wide": {"y_c": sweep(WIDE, SWEEP_F0, SWEEP_F1, WIDE_T), "t_final": WIDE_T},
        # 0.3 rad step, 0.5 N*m of load torque from 3 s to 7 s
        "load": {"y_c": LOAD_COMMAND, "d": pulse(3.0, LOAD_TORQUE, t_off=7.0), "t_final": 10.0},
    }
    return PlantSetup(p, design, region=region, scenarios=scenarios, command=WIDE,
                      t_final=10.0, name="stribeck")
