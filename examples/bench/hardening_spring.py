"""Bench plant 1 (position-dependent): a voice-coil stage on a hardening flexure.

A moving mass ``m`` (coil and carriage, kg) on a leaf-spring flexure whose restoring force
hardens with the stroke (a Duffing spring: ``k1 x + k3 x^3``, N), with viscous damping ``c``
(N*s/m), driven by a voice coil of force constant ``k_f`` (N/A) from a current amplifier
(input ``u``: coil current, A). An external force ``F_d`` (N) pushes on the carriage. The
carriage position ``x`` (m) is measured and regulated; relative degree 2::

    m x'' + c x' + k1 x + k3 x^3 = k_f u + F_d

The cubic term is what a linear element cannot cancel: at 15 mm of stroke it is 2.25 times
the linear spring force (the tangent stiffness 7.75 times k1), so the stage's stiffness and
its resonance move with position.
The design's model is the linearisation at rest (``k3`` gone: ``k_f / (m s^2 + c s + k1)``);
the plant has no integrator, so the pole-placement controller integrates the tracking error.

Parameter values are assumed, of the size of a small voice-coil flexure stage (a 0.5 kg
carriage, a 10 N/A coil, a 31.6 rad/s first flexure mode); the cubic stiffness is chosen to
double the spring force at 10 mm (large-deflection beam theory gives a cubic term of this
kind for a clamped-clamped leaf spring). Try::

    adaug derive examples/bench/hardening_spring.py:setup
    adaug verify examples/bench/hardening_spring.py:setup
    adaug run examples/bench/hardening_spring.py:setup wide --out /tmp/bench_hardening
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

#: amplitude of the "wide" staircase, m (the stroke the hardening term is exercised over)
WIDE = 0.015
#: command of the "load" scenario, m, and the force step on the carriage, N
LOAD_COMMAND, LOAD_FORCE = 0.005, 4.0


def plant():
    """The stage's equation of motion (input: coil current u, A; disturbance F_d, N)."""
    x, v, a, u, F_d = sp.symbols("x v a u F_d")
    m, c, k1, k3, k_f = sp.symbols("m c k1 k3 k_f", positive=True)
    par = ParameterSet.of([
        Parameter(m, 0.5, "kg", "assumed: coil and carriage of a small flexure stage"),
        Parameter(c, 5.0, "N*s/m", "assumed: flexure and eddy-current damping (zeta 0.16)"),
        Parameter(k1, 500.0, "N/m", "assumed: flexure stiffness at rest (mode at 31.6 rad/s)"),
        Parameter(k3, 5.0e6, "N/m^3", "assumed: hardening, doubles the force at 10 mm"),
        Parameter(k_f, 10.0, "N/A", "assumed: voice-coil force constant (datasheet size)"),
    ])
    return from_mechanical(
        "hardening_spring", q=(x,), qd=(v,), qdd=(a,), input=u, input_unit="A",
        equations=[m * a + c * v + k1 * x + k3 * x ** 3 - k_f * u - F_d],
        q_units=("m",), outputs=[("x", x)], regulated="x", parameters=par,
        disturbances=(F_d,), disturbance_units=("N",),
        description="voice-coil stage on a hardening (Duffing) flexure")


def linear_plant():
    """The stage without its nonlinearity: the linearisation at rest (k3 gone)."""
    return symbolic_linearization(plant())


def setup():
    """The plant, its augmented design (model: the linearisation at rest), region, scenarios."""
    p = plant()
    model = LinearNormalForm.from_transfer_function(
        linearize(linear_plant()).transfer_function())
    # reference step: no overshoot (0.8 %), 90 % at 0.2 s, a 13 % dip on the way up (the
    # observer-based 1-DOF controller's zeros)
    ctl = LinearController.pole_placement(model, model.C, [-21 + 21j, -21 - 21j, -30],
                                          [-100, -110], integral=True)
    # the toolkit's default network gains (no per-plant tuning); plant=p: the default
    # adaptation gain is also stable on the plant's own linearisation at rest
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=8, n_u=2, n_y=3), plant=p,
                              observer_poles=[-200 + 200j, -200 - 200j],
                              name="hardening_spring")
    region = {"x": (-0.025, 0.025), "v": (-1.0, 1.0), "u": (-5.0, 5.0)}
    scenarios = {
        # +-15 mm and back, each level held 4 s: at 15 mm the secant stiffness is 3.25x and
        # the tangent stiffness 7.75x the linear k1
        "wide": {"y_c": staircase([WIDE, -WIDE, WIDE / 2, -WIDE / 2, WIDE, 0.0, -WIDE, 0.0],
                                  4.0), "t_final": 32.0},
        # 5 mm step, then a 4 N push on the carriage at 5 s
        "load": {"y_c": LOAD_COMMAND, "d": pulse(5.0, LOAD_FORCE), "t_final": 12.0},
    }
    return PlantSetup(p, design, region=region, scenarios=scenarios, command=WIDE,
                      t_final=16.0, name="hardening_spring")
