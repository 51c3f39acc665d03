"""Bench plant 3 (input nonlinearity): a servo whose torque constant saturates with current.

A rotary axis (inertia ``J``, kg*m^2; viscous friction ``b``, N*m*s/rad) driven by a
permanent-magnet motor from a current amplifier (input ``u``: the current, A). Above its rated
current the motor's iron saturates and the torque per ampere falls: the torque is
``k_t i_s tanh(u / i_s)`` (N*m), the rated torque constant ``k_t`` at small currents and
flattening around the saturation current ``i_s``. A load torque ``T_L`` (N*m) acts on the
axis. The axis angle ``theta`` (rad) is measured and regulated; relative degree 2::

    J theta'' = k_t i_s tanh(u / i_s) - b omega - T_L

The input nonlinearity is what a linear element cannot cancel: the loop gain falls to 76 %
at ``u = i_s`` and to 48 % at ``2 i_s``, so large steps see a slower plant than small ones.
The design's model is the linearisation at rest, ``(k_t/J) / (s (s + b/J))`` (the plant
integrates: the pole-placement controller has no integrator of its own).

Values assumed, of the size of a 200 W servo motor on a small indexing table: rated torque
constant 0.5 N*m/A, the torque-current curve of such motors bends past about twice the rated
current of 1 A (manufacturers' overload curves), modelled here by the smooth ``tanh``. Try::

    adaug derive examples/bench/saturating_actuator.py:setup
    adaug verify examples/bench/saturating_actuator.py:setup
    adaug run examples/bench/saturating_actuator.py:setup wide --out /tmp/bench_saturating
"""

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
)
from adaug.modeling import symbolic_linearization
from adaug.sim import pulse, staircase

#: amplitude of the "wide" staircase, rad
WIDE = 1.0
#: command of the "load" scenario, rad, and the load torque, N*m
LOAD_COMMAND, LOAD_TORQUE = 0.3, 0.05


def plant():
    """The axis' equation of motion (input: motor current u, A; load torque T_L, N*m)."""
    th, w, al, u, T_L = sp.symbols("theta omega alpha u T_L")
    J, b, k_t, i_s = sp.symbols("J b k_t i_s", positive=True)
    par = ParameterSet.of([
        Parameter(J, 0.02, "kg*m^2", "assumed: motor rotor and indexing table"),
        Parameter(b, 0.04, "N*m*s/rad", "assumed: viscous friction of the bearings"),
        Parameter(k_t, 0.5, "N*m/A", "assumed: rated torque constant (200 W servo size)"),
        Parameter(i_s, 2.0, "A", "assumed: saturation current, twice the rated 1 A"),
    ])
    return from_mechanical(
        "saturating_actuator", q=(th,), qd=(w,), qdd=(al,), input=u, input_unit="A",
        equations=[J * al + b * w - k_t * i_s * sp.tanh(u / i_s) + T_L],
        q_units=("rad",), outputs=[("theta", th)], regulated="theta", parameters=par,
        disturbances=(T_L,), disturbance_units=("N*m",),
        description="servo axis whose motor torque saturates with current (tanh)")


def linear_plant():
    """The axis without its nonlinearity: the linearisation at rest (torque k_t u)."""
    return symbolic_linearization(plant())


def setup():
    """The plant, its augmented design (model: the linearisation at rest), region, scenarios."""
    p = plant()
    model = LinearNormalForm.from_transfer_function(
        linearize(linear_plant()).transfer_function())
    # a slow observer (twice the regulator poles) keeps the controller's kick on a step near
    # its static gain (1.9 A against 1.7 A per rad), so a 2 rad step asks for 3.7 A, not 24 A
    ctl = LinearController.pole_placement(model, model.C, [-6, -7], [-12, -13.2])
    # the toolkit's default network gains (no per-plant tuning); plant=p: the default
    # adaptation gain is also stable on the plant's own linearisation at rest
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=8, n_u=2, n_y=3), plant=p,
                              observer_poles=[-60 + 60j, -60 - 60j],
                              name="saturating_actuator")
    region = {"theta": (-1.5, 1.5), "omega": (-10.0, 10.0), "u": (-6.0, 6.0)}
    scenarios = {
        # steps of 1 to 2 rad, each level held 4 s: the current peaks at 1.9 to 3.7 A, where
        # the torque per ampere is 85 % to 51 % of k_t
        "wide": {"y_c": staircase([WIDE, -WIDE, WIDE / 2, -WIDE / 2, WIDE, 0.0, -WIDE, 0.0],
                                  4.0), "t_final": 32.0},
        # 0.3 rad step, 0.05 N*m of load torque (5 % of the peak torque) from 3 s to 7 s
        "load": {"y_c": LOAD_COMMAND, "d": pulse(3.0, LOAD_TORQUE, t_off=7.0), "t_final": 10.0},
    }
    return PlantSetup(p, design, region=region, scenarios=scenarios, command=WIDE,
                      t_final=10.0, name="saturating_actuator")
