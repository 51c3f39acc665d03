"""The 3-disk torsional pendulum (eq. (27)) and its two linear plant models ((30), (38)).

Disks 1 (top), 2 (middle) and 3 (bottom, driven) on a flexible shaft; ``u`` is the motor
voltage, ``V_d`` the disturbance-drive voltage on the top disk.
"""

from __future__ import annotations

import sympy as sp

from adaug.modeling.friction import stribeck
from adaug.modeling.mechanical import from_mechanical
from adaug.modeling.parameters import Parameter, ParameterSet
from adaug.modeling.plant import SymbolicPlant
from adaug.paper.parameters import identify_torsional, torsional_values

FRICTION = ("f_c1", "f_c2", "f_c3", "f_s1", "f_s2", "f_s3")


def _psym(name: str) -> sp.Symbol:
    return sp.Symbol(name, positive=True)


def torsional_plant(config: str, output: int) -> SymbolicPlant:
    """The truth model (27) with Stribeck friction on each disk.

    Parameters
    ----------
    config : ``"bottom"`` or ``"middle"``
        Inertias: three equal (bottom-disk experiments) or with the added masses (middle).
    output : 1, 2 or 3
        The measured and regulated disk angle ``theta_output`` (rad).
    """
    vals = torsional_values(config)
    P = {k: _psym(k) for k in vals}
    params = ParameterSet.of(Parameter(P[k], v, unit, src) for k, (v, unit, src) in vals.items())
    th = sp.symbols("theta1:4", real=True)
    w = sp.symbols("omega1:4", real=True)
    a = sp.symbols("alpha1:4", real=True)
    u = sp.Symbol("u", real=True)
    Vd = sp.Symbol("V_d", real=True)
    J = [P["J1"], P["J2"], P["J3"]]
    B, K = P["B"], P["K"]
    fr = [stribeck(w[i], P[f"f_c{i + 1}"], P[f"f_s{i + 1}"], P["v_s"], P["v_eps"])
          for i in range(3)]
    eqs = [
        J[0] * a[0] + B * w[0] + K * (th[0] - th[1]) + fr[0] - P["K_d"] * Vd,
        J[1] * a[1] + B * w[1] - K * th[0] + 2 * K * th[1] - K * th[2] + fr[1],
        J[2] * a[2] + B * w[2] - K * (th[1] - th[2]) + fr[2] - P["K_vt"] * u,
    ]
    name = f"theta{output}"
    return from_mechanical(
        f"torsional-{config}", q=th, qd=w, qdd=a, equations=eqs, input=u, input_unit="V",
        q_units=("rad",) * 3, outputs=[(name, th[output - 1])], regulated=name,
        parameters=params, disturbances=(Vd,), disturbance_units=("V",),
        description=f"3-disk torsional pendulum, eq. (27), {config}-disk inertias, "
                    f"output {name}, Stribeck friction on every disk",
    )


def _model_params() -> ParameterSet:
    ident = identify_torsional()
    src = "identified from eq. (28) (parameters.identify_torsional)"
    return ParameterSet.of([
        Parameter(_psym("J"), ident.J, "kg*m^2", src + "; all inertias equal"),
        Parameter(_psym("B"), ident.B, "N*m*s/rad", src),
        Parameter(_psym("K"), ident.K, "N*m/rad", src),
        Parameter(_psym("K_vt"), ident.K_vt, "N*m/V", "text after eq. (27)"),
    ])


def rigid_model() -> SymbolicPlant:
    """Plant model (30): the chain with every shaft rigid, ``3 J theta'' + 3 B theta' = K_vt u``.

    Its transfer function is ``K/(s(s + c))`` with ``K = K_vt/(3 J)``, ``c = B/J``: the
    low-frequency asymptote of (28), which is how the paper says (30) was obtained.
    """
    p = _model_params()
    J, B, Kvt = (p[k].symbol for k in ("J", "B", "K_vt"))
    th, w, a = sp.symbols("theta3 omega3 alpha3", real=True)
    u = sp.Symbol("u", real=True)
    return from_mechanical(
        "torsional-bottom-model", q=(th,), qd=(w,), qdd=(a,),
        equations=[3 * J * a + 3 * B * w - Kvt * u], input=u, input_unit="V",
        q_units=("rad",), outputs=[("theta3", th)], regulated="theta3",
        parameters=ParameterSet.of([p["J"], p["B"], p["K_vt"]]),
        description="plant model (30)/(31): all three disks rigidly coupled",
    )


def two_disk_model() -> SymbolicPlant:
    """Plant model (38)/(39): top-middle shaft rigid, equal inertias ``J``; output ``theta2``.

    ``2 J theta2'' + 2 B theta2' + K (theta2 - theta3) = 0``,
    ``J theta3'' + B theta3' + K (theta3 - theta2) = K_vt u``; states as in (39).
    """
    p = _model_params()
    J, B, K, Kvt = (p[k].symbol for k in ("J", "B", "K", "K_vt"))
    th2, th3, w2, w3, a2, a3 = sp.symbols("theta2 theta3 omega2 omega3 alpha2 alpha3", real=True)
    u = sp.Symbol("u", real=True)
    return from_mechanical(
        "torsional-middle-model", q=(th2, th3), qd=(w2, w3), qdd=(a2, a3),
        equations=[2 * J * a2 + 2 * B * w2 + K * (th2 - th3),
                   J * a3 + B * w3 + K * (th3 - th2) - Kvt * u],
        input=u, input_unit="V", q_units=("rad", "rad"), outputs=[("theta2", th2)],
        regulated="theta2", parameters=p,
        description="plant model (38)/(39): top and middle disks rigidly coupled, equal inertias",
    )
