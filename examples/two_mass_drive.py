"""A two-mass drive as a plant file for the ``adaug`` command.

A motor (inertia J_m, viscous bearing b_m, torque constant k_t) drives a load (J_l, Coulomb
friction f_c) through a flexible shaft (k_s, c_s); the motor angle is measured and regulated.
The design's model is the rigid-body model of the frictionless plant; notebook 04 derives
every step of it. Try::

    adaug derive examples/two_mass_drive.py:setup
    adaug verify examples/two_mass_drive.py:setup
    adaug run examples/two_mass_drive.py:setup square-wave
    adaug export-fmu examples/two_mass_drive.py:setup -o two_mass.fmu
    adaug montecarlo examples/two_mass_drive.py:setup step --samples 20 \
        --param 'J_l=uniform(0.8,1.25)'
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
    rigid_body_model,
)


def plant():
    """The two-mass drive's equations of motion (input: amplifier voltage u, V)."""
    tm, tl, wm, wl, am, al, u = sp.symbols("theta_m theta_l omega_m omega_l alpha_m alpha_l u")
    J_m, J_l, k_s, c_s, b_m, k_t, f_c = sp.symbols("J_m J_l k_s c_s b_m k_t f_c",
                                                   positive=True)
    par = ParameterSet.of([
        Parameter(J_m, 2e-3, "kg*m^2", "motor datasheet"),
        Parameter(J_l, 1e-3, "kg*m^2", "CAD model of the load"),
        Parameter(k_s, 5.0, "N*m/rad", "shaft stiffness, measured"),
        Parameter(c_s, 2e-3, "N*m*s/rad", "shaft damping, measured"),
        Parameter(b_m, 4e-3, "N*m*s/rad", "motor bearing damping"),
        Parameter(k_t, 0.1, "N*m/V", "amplifier and motor datasheet"),
        Parameter(f_c, 5e-3, "N*m", "assumed load Coulomb friction"),
    ])
    shaft = k_s * (tm - tl) + c_s * (wm - wl)
    # tanh(omega_l / 1 mrad/s): smooth friction, so the normal form and the code are defined
    return from_mechanical(
        "two-mass", q=(tm, tl), qd=(wm, wl), qdd=(am, al), input=u, input_unit="V",
        equations=[J_m * am + b_m * wm + shaft - k_t * u,
                   J_l * al - shaft + f_c * sp.tanh(wl / 1e-3)],
        q_units=("rad", "rad"), outputs=[("theta_m", tm)], regulated="theta_m",
        parameters=par, description="two-mass drive: motor, flexible shaft, load with friction")


def setup():
    """The plant, its augmented design and the region the loop operates in."""
    p = plant()
    model = LinearNormalForm.from_transfer_function(
        rigid_body_model(linearize(p.with_values(f_c=0.0)).transfer_function()))
    ctl = LinearController.pole_placement(model, model.C, [-3 + 2j, -3 - 2j], [-15, -16])
    # plant=p: the default adaptation gain is also stable on the plant's own linearisation
    design = augmented_design(model, ctl, observer_poles=[-40 + 40j, -40 - 40j], plant=p,
                              nn=NNSettings(n_hidden=5, n_u=2, n_y=3, gamma_M=0.5,
                                            gamma_N=0.5, k=1.0))
    region = {"theta_m": (-1, 1), "theta_l": (-1, 1), "omega_m": (-20, 20),
              "omega_l": (-20, 20), "u": (-10, 10)}
    return PlantSetup(p, design, region=region, command=0.5, t_final=16.0,
                      name="two_mass_drive")
