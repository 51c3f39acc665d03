"""The reference model (8)-(10): the plant model (3) regulated by the linear controller (7).

With ``x_l = [xi_l; z_l; x_cl]`` (m + n_c) and measured outputs ``y_meas = C_meas [xi; z]``::

    Abar = [[A - B d_c^T C_meas,  B c_c^T],
            [-b_c C_meas,          A_c    ]]

generalises (9) to several measured outputs and to any ``G0`` (the paper's
``G0 = g0 c_m^T``); for ``C_meas = [c_m^T 0]`` it is (9) block by block. The error dynamics (14)
use ``bbar = [b_m; 0; 0]`` (eq. (12)), ``B = [0; I; 0]`` and ``Cbar = [[C_meas, 0], [0, I]]``
(eq. (15), generalised).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from adaug.arrays import as_matrix
from adaug.errors import DimensionError, ModelError
from adaug.modeling.linear_normal_form import LinearNormalForm
from adaug.synthesis.controller import LinearController
from adaug.synthesis.poles import check_hurwitz, eigenvalues


def measurement_matrix(model: LinearNormalForm, C_meas=None) -> np.ndarray:
    """``C_meas`` (p, m) checked against the model; default ``[c_m^T 0]`` (p = 1).

    Parameters
    ----------
    model : LinearNormalForm
        The plant model (3), order ``m``.
    C_meas : array_like, shape (p, m), optional
        Measured outputs in the model's normal coordinates ``(xi, z)``; a single row may be
        given as a vector. Default (None): the regulated output alone, ``model.C``.

    Returns
    -------
    ndarray, shape (p, m)
        The checked matrix (read-only), first row ``[c_m^T 0]``.

    Raises
    ------
    DimensionError
        Wrong number of columns.
    ModelError
        When the first row is not the regulated output ``[c_m^T 0]`` (the command ``y_c``
        enters the first measured channel only).
    """
    if C_meas is None:
        return as_matrix("C_meas", model.C, (1, model.m))
    C = as_matrix("C_meas", np.atleast_2d(np.asarray(C_meas, dtype=float)), (None, model.m))
    if not np.allclose(C[0], model.C[0], rtol=0.0, atol=1e-12):
        raise ModelError(f"the first row of C_meas must be the regulated output "
                         f"[c_m^T 0] = {model.C[0]}; found {C[0]}. Put the regulated output "
                         "first: the command y_c enters only the first measured channel")
    return C


@dataclass(frozen=True)
class ReferenceModel:
    """Reference model (8) ``x_l' = Abar x_l + bbar_r y_c``, ``y_l = cbar_y^T x_l``.

    Parameters
    ----------
    model : LinearNormalForm
        The plant model (3), order ``m``.
    controller : LinearController
        Eq. (7), order ``n_c``, reading ``p`` measured outputs.
    C_meas : array_like, shape (p, m) or None
        Measured outputs in the model's normal coordinates ``(xi, z)``; first row
        ``[c_m^T 0]``; None for that row alone (:func:`measurement_matrix`).
    allow_unstable : bool, default False
        Keep a non-Hurwitz ``Abar`` (to report it, e.g. the as-printed controller (40));
        by default it is refused.

    Attributes
    ----------
    Abar : ndarray, shape (m + n_c, m + n_c)
        Eq. (9), generalised (see module docstring).
    bbar_r : ndarray, shape (m + n_c,)
        ``[B d_c1; b_c[:, 0]]``: the command input of (8).
    cbar_y : ndarray, shape (m + n_c,)
        ``[c_m; 0; 0]``: ``y_l = cbar_y^T x_l``.
    bbar : ndarray, shape (m + n_c,)
        ``[b_m; 0; 0]`` (eq. (12)): where ``u_ad - Delta_1`` enters the error dynamics (14).
    B_unmatched : ndarray, shape (m + n_c, m - r)
        ``B = [0; I; 0]`` of eq. (14): where ``Delta_2`` enters.
    Cbar : ndarray, shape (p + n_c, m + n_c)
        Eq. (15) generalised: ``z = [y_meas_l - y_meas; x_cl - x_c] = Cbar E``.
    eigenvalues : ndarray of complex, sorted
        Of ``Abar``.

    Raises
    ------
    NotHurwitzError
        When ``Abar`` has eigenvalues with non-negative real part and ``allow_unstable`` is
        False; the message names them.
    DimensionError
        When the controller reads a different number of outputs than ``C_meas`` has rows.
    """

    model: LinearNormalForm
    controller: LinearController
    C_meas: np.ndarray
    allow_unstable: bool = False
    Abar: np.ndarray = field(init=False, repr=False)
    bbar_r: np.ndarray = field(init=False, repr=False)
    cbar_y: np.ndarray = field(init=False, repr=False)
    bbar: np.ndarray = field(init=False, repr=False)
    B_unmatched: np.ndarray = field(init=False, repr=False)
    Cbar: np.ndarray = field(init=False, repr=False)
    eigenvalues: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        mdl, ctl = self.model, self.controller
        C = measurement_matrix(mdl, self.C_meas)
        if ctl.p != C.shape[0]:
            raise DimensionError(f"the controller reads {ctl.p} measured output(s) but C_meas "
                                 f"has {C.shape[0]} row(s); they must agree")
        m, r, n_c, p = mdl.m, mdl.r, ctl.n_c, C.shape[0]
        A, B = mdl.A, mdl.B
        Abar = np.block([[A - B @ ctl.d_c.reshape(1, -1) @ C, B @ ctl.c_c.reshape(1, -1)],
                         [-ctl.b_c @ C, ctl.A_c]])
        b_cmd, d_cmd = ctl.command_input
        bbar_r = np.concatenate([B[:, 0] * d_cmd, b_cmd])
        cbar_y = np.concatenate([mdl.C[0], np.zeros(n_c)])
        bbar = np.concatenate([B[:, 0], np.zeros(n_c)])
        Bu = np.zeros((m + n_c, m - r))
        Bu[r:m, :] = np.eye(m - r)
        Cbar = np.block([[C, np.zeros((p, n_c))], [np.zeros((n_c, m)), np.eye(n_c)]])
        for name, val in (("C_meas", C), ("Abar", Abar), ("bbar_r", bbar_r), ("cbar_y", cbar_y),
                          ("bbar", bbar), ("B_unmatched", Bu), ("Cbar", Cbar)):
            val.setflags(write=False)
            object.__setattr__(self, name, val)
        if self.allow_unstable:
            w = eigenvalues(Abar)
        else:
            w = check_hurwitz(
                "the reference-model matrix Abar (eq. (9))", Abar,
                "the linear controller does not stabilise the plant model. Check the sign "
                "convention of (7) (u_lc = +c_c^T x_c + d_c (r - y), e = r - y), redesign the "
                "controller, or pass allow_unstable=True to inspect this Abar")
        object.__setattr__(self, "eigenvalues", w)

    @property
    def n(self) -> int:
        """Dimension ``m + n_c`` of ``x_l`` and of the error ``E`` (13)."""
        return self.Abar.shape[0]

    @property
    def p(self) -> int:
        """Number of measured outputs."""
        return self.C_meas.shape[0]

    @property
    def hurwitz(self) -> bool:
        """Whether ``Abar`` is Hurwitz (every eigenvalue has a negative real part)."""
        return bool(np.all(self.eigenvalues.real < 0.0))

    def dc_gain(self) -> float:
        """Steady-state ``y_l / y_c`` (``-cbar_y^T Abar^-1 bbar_r``).

        Returns
        -------
        float
            The DC gain of the reference model (8) (1 when it tracks a constant command
            without steady-state error); meaningful only when ``Abar`` is Hurwitz.

        Raises
        ------
        numpy.linalg.LinAlgError
            When ``Abar`` is singular.
        """
        return float(-self.cbar_y @ np.linalg.solve(self.Abar, self.bbar_r))
