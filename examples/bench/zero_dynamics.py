"""Bench plant 5 (nonlinear zero dynamics): a series-elastic actuator lifting a pendulum arm.

A motor (rotor and gear reflected to the output, inertia ``J_m``, kg*m^2; viscous friction
``b_m``, N*m*s/rad) driven by a current amplifier (gain ``k_a``, N*m/V from the amplifier's
input ``u``, V) turns the arm through a soft torsion spring (stiffness ``k_s``, N*m/rad;
damping ``c_s``, N*m*s/rad): a series-elastic joint. The arm (inertia ``J_l`` about the axis,
kg*m^2; bearing friction ``b_l``) carries its centre of mass ``m`` (kg) at ``l`` (m) from the
axis; ``g`` = 9.81 m/s^2; a load torque ``T_L`` (N*m) acts on it. The motor angle
``theta_m`` (rad) is measured and regulated (collocated control, as the motor encoder of such
a joint is): relative degree 2, the arm is the internal dynamics::

    J_m theta_m'' + b_m omega_m + k_s (theta_m - theta_l) + c_s (omega_m - omega_l) = k_a u
    J_l theta_l'' + b_l omega_l - k_s (theta_m - theta_l) - c_s (omega_m - omega_l)
        + m g l sin(theta_l) = -T_L

With the motor held (``theta_m`` constant, the zero dynamics) the arm is a pendulum on a
spring whose gravity term ``m g l sin(theta_l)`` is half the spring's stiffness at rest; at
1.2 rad of arm angle (where the "wide" steps take it) the gravity stiffness
``m g l cos(theta_l)`` has fallen to 36 % of that.
The nonlinearity sits in the zero dynamics, where the controller sees it only through the
spring's torque on the motor. The design's model is the linearisation at rest (fourth order,
the zero dynamics linearised), so the pole-placement controller integrates the tracking
error (the plant has no integrator: gravity and the spring hold it).

The model is Spong's flexible-joint arm (M. W. Spong, "Modeling and control of elastic joint
robots", ASME J. Dyn. Syst. Meas. Control 109(4), 1987); the values are assumed, of the size
of a series-elastic actuator with a soft spring (2 N*m/rad) on a 0.5 kg arm with its centre
of mass at 0.2 m. Try::

    adaug derive examples/bench/zero_dynamics.py:setup
    adaug verify examples/bench/zero_dynamics.py:setup
    adaug run examples/bench/zero_dynamics.py:setup wide --out /tmp/bench_zero_dynamics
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
    normal_form,
)
from adaug.modeling import symbolic_linearization
from adaug.sim import pulse, staircase

#: amplitude of the "wide" staircase (motor angle), rad
WIDE = 1.5
#: command of the "load" scenario, rad, and the load torque on the arm, N*m
LOAD_COMMAND, LOAD_TORQUE = 0.4, 0.3


def plant():
    """The joint's equations of motion (input: amplifier voltage u, V; load torque T_L, N*m)."""
    tm, tl, wm, wl, am, al, u, T_L = sp.symbols(
        "theta_m theta_l omega_m omega_l alpha_m alpha_l u T_L")
    J_m, J_l, b_m, b_l, k_s, c_s, k_a, m, l, g = sp.symbols(
        "J_m J_l b_m b_l k_s c_s k_a m l g", positive=True)
    par = ParameterSet.of([
        Parameter(J_m, 0.01, "kg*m^2", "assumed: rotor and gear reflected to the output"),
        Parameter(J_l, 0.03, "kg*m^2", "assumed: arm about its axis (0.5 kg at 0.2 m, link)"),
        Parameter(b_m, 0.05, "N*m*s/rad", "assumed: motor and gear viscous friction"),
        Parameter(b_l, 0.02, "N*m*s/rad", "assumed: arm bearing friction"),
        Parameter(k_s, 2.0, "N*m/rad", "assumed: series-elastic spring (Spong 1987 model)"),
        Parameter(c_s, 0.05, "N*m*s/rad", "assumed: spring damping"),
        Parameter(k_a, 1.0, "N*m/V", "assumed: current amplifier and torque constant"),
        Parameter(m, 0.5, "kg", "assumed: arm mass"),
        Parameter(l, 0.2, "m", "assumed: axis to the arm's centre of mass"),
        Parameter(g, 9.81, "m/s^2", "standard gravity"),
    ])
    spring = k_s * (tm - tl) + c_s * (wm - wl)
    return from_mechanical(
        "zero_dynamics", q=(tm, tl), qd=(wm, wl), qdd=(am, al), input=u, input_unit="V",
        equations=[J_m * am + b_m * wm + spring - k_a * u,
                   J_l * al + b_l * wl - spring + m * g * l * sp.sin(tl) + T_L],
        q_units=("rad", "rad"), outputs=[("theta_m", tm)], regulated="theta_m",
        parameters=par, disturbances=(T_L,), disturbance_units=("N*m",),
        description="series-elastic joint lifting a pendulum arm, measured at the motor")


def linear_plant():
    """The joint without its nonlinearity: the linearisation at rest (sin(theta_l) -> theta_l)."""
    return symbolic_linearization(plant())


def setup():
    """The plant, its augmented design (model: the linearisation at rest), region, scenarios."""
    p = plant()
    # the linearisation in the plant's own coordinates (z = the arm's angle and speed), so
    # that Delta2 is exactly the nonlinear part of gravity, m g l (sin(theta_l) - theta_l)/J_l
    model = LinearNormalForm.from_normal_form(normal_form(linear_plant()))
    # a regulator pair near the arm's antiresonance (the plant's zeros, -1.2 +- 9.9j), better
    # damped: the reference step then has no overshoot and a dip of 4 %
    ctl = LinearController.pole_placement(model, model.C, [-5, -6, -7, -3 + 9.5j, -3 - 9.5j],
                                          [-20, -22, -10 + 10j, -10 - 10j], integral=True)
    # the toolkit's default network gains (no per-plant tuning); plant=p: the default
    # adaptation gain is also stable on the plant's own linearisation at rest
    design = augmented_design(model, ctl, nn=NNSettings(n_hidden=8, n_u=2, n_y=3), plant=p,
                              observer_poles=[-60 + 60j, -60 - 60j, -80, -90],
                              name="zero_dynamics")
    region = {"theta_m": (-2.0, 2.0), "theta_l": (-2.0, 2.0), "omega_m": (-15.0, 15.0),
              "omega_l": (-10.0, 10.0), "u": (-10.0, 10.0)}
    scenarios = {
        # motor steps of 0.75 to 3 rad, each level held 4 s: the arm swings to 1.2 rad
        "wide": {"y_c": staircase([WIDE, -WIDE, WIDE / 2, -WIDE / 2, WIDE, 0.0, -WIDE, 0.0],
                                  4.0), "t_final": 32.0},
        # 0.4 rad step, 0.3 N*m on the arm from 3 s to 7 s
        "load": {"y_c": LOAD_COMMAND, "d": pulse(3.0, LOAD_TORQUE, t_off=7.0), "t_final": 10.0},
    }
    return PlantSetup(p, design, region=region, scenarios=scenarios, command=WIDE,
                      t_final=10.0, name="zero_dynamics")
