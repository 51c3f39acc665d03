"""Bench plant 4 (relative degree 3): a gear-motor swinging a pendulum arm against gravity.

A DC gear-motor (torque and back-EMF constant ``k_m``, N*m/A = V*s/rad; gear ratio ``N``;
armature resistance ``R``, ohm, and inductance ``L``, H) driven by a voltage amplifier
(input ``u``, V) swings an arm (inertia at the output shaft ``J`` including the reflected
rotor, kg*m^2; viscous gear friction ``b``, N*m*s/rad) whose centre of mass ``m`` (kg) sits
``l`` (m) from the axis; ``g`` = 9.81 m/s^2. A load torque ``T_L`` (N*m) acts on the arm. The
arm angle ``theta`` (rad, 0 hanging down) is measured and regulated. The voltage reaches the
angle through the armature current ``i`` (A), the speed and the angle: relative degree 3::

    theta' = omega
    J omega' = N k_m i - b omega - m g l sin(theta) - T_L
    L i' = u - R i - N k_m omega

Gravity is what a linear element cannot cancel: at 1.5 rad (86 degrees) the torque
``m g l sin(theta)`` is 33 % below its linearisation ``m g l theta``, and the arm's pendulum
frequency ``sqrt(m g l cos(theta) / J)`` falls from 5.4 rad/s at rest to 1.4 rad/s there.
The design's model is the linearisation at rest (sin(theta) -> theta; third order, no
integrator), so the pole-placement controller integrates the tracking error.

Values assumed, of the size of a 12 V hobby gear-motor (k_m 30 mN*m/A, 2 ohm, 20 mH, 20:1
gear) and a 0.3 kg arm with its centre of mass at 0.2 m. Try::

    adaug derive examples/bench/arm_rd3.py:setup
    adaug verify examples/bench/arm_rd3.py:setup
    adaug run examples/bench/arm_rd3.py:setup wide --out /tmp/bench_arm
"""

import sympy as sp

from adaug import (
    LinearController,
    LinearNormalForm,
    NNSettings,
    Parameter,
    ParameterSet,
    PlantSetup,
    SymbolicPlant,
    augmented_design,
    linearize,
)
from adaug.modeling import symbolic_linearization
from adaug.sim import pulse, staircase

#: amplitude of the "wide" staircase, rad
WIDE = 1.5
#: command of the "load" scenario, rad, and the load torque, N*m
LOAD_COMMAND, LOAD_TORQUE = 0.4, 0.2


def plant():
    """The arm's equations (input: armature voltage u, V; load torque T_L, N*m)."""
    th, w, i, u, T_L = sp.symbols("theta omega i u T_L")
    J, b, m, l, g, N, k_m, R, L = sp.symbols("J b m l g N k_m R L", positive=True)
    par = ParameterSet.of([
        Parameter(J, 0.02, "kg*m^2", "assumed: arm (0.3 kg, CoM at 0.2 m) and reflected rotor"),
        Parameter(b, 0.01, "N*m*s/rad", "assumed: viscous friction of the gear"),
        Parameter(m, 0.3, "kg", "assumed: arm mass"),
        Parameter(l, 0.2, "m", "assumed: axis to the arm's centre of mass"),
        Parameter(g, 9.81, "m/s^2", "standard gravity"),
        Parameter(N, 20.0, "1", "assumed: gear ratio"),
        Parameter(k_m, 0.03, "N*m/A", "assumed: motor torque (= back-EMF) constant, 12 V size"),
        Parameter(R, 2.0, "ohm", "assumed: armature resistance"),
        Parameter(L, 0.02, "H", "assumed: armature inductance (electrical pole near 100 1/s)"),
    ])
    return SymbolicPlant(
        name="arm_rd3", states=(th, w, i), state_units=("rad", "rad/s", "A"), input=u,
        input_unit="V",
        dynamics=[w, (N * k_m * i - b * w - m * g * l * sp.sin(th) - T_L) / J,
                  (u - R * i - N * k_m * w) / L],
        outputs=[("theta", th)], regulated="theta", parameters=par,
        disturbances=(T_L,), disturbance_units=("N*m",),
        description="DC gear-motor with armature inductance swinging a pendulum arm")


def linear_plant():
    """The arm without its nonlinearity: the linearisation at rest (sin(theta) -> theta)."""
    return symbolic_linearization(plant())


def setup():
    """The plant, its augmented design (model: the linearisation at rest), region, scenarios."""
    p = plant()
    model = LinearNormalForm.from_transfer_function(
        linearize(linear_plant()).transfer_function())
    # the fast (electrical) regulator pole stays at its open-loop place, -90 1/s: moving it
    # costs a voltage kick on every step (10 V per rad of step at -100 1/s, 2.9 V here)
    ctl = LinearController.pole_placement(model, model.C, [-5, -6, -7, -90],
                                          [-15, -17, -120], integral=True)
    # the toolkit's default network gains (no per-plant tuning); plant=p: the default
    # adaptation gain is also stable on the plant's own linearisation at rest
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=8, n_u=2, n_y=3), plant=p,
                              observer_poles=[-60 + 60j, -60 - 60j, -200], name="arm_rd3")
    region = {"theta": (-2.0, 2.0), "omega": (-10.0, 10.0), "i": (-6.0, 6.0),
              "u": (-12.0, 12.0)}
    scenarios = {
        # swings of 0.75 to 3 rad (to 86 degrees either side), each level held 4 s
        "wide": {"y_c": staircase([WIDE, -WIDE, WIDE / 2, -WIDE / 2, WIDE, 0.0, -WIDE, 0.0],
                                  4.0), "t_final": 32.0},
        # 0.4 rad step, 0.2 N*m of load torque (a third of m g l) from 3 s to 7 s
        "load": {"y_c": LOAD_COMMAND, "d": pulse(3.0, LOAD_TORQUE, t_off=7.0), "t_final": 10.0},
    }
    return PlantSetup(p, design, region=region, scenarios=scenarios, command=WIDE,
                      t_final=10.0, name="arm_rd3")
