"""The linear controller (7) that the adaptive element augments.

Convention (eq. (7), generalised to ``p`` measured outputs)::

    x_c' = A_c x_c + b_c (r - y_meas),    u_lc = c_c^T x_c + d_c (r - y_meas),

with ``r = [y_c, 0, ..., 0]``: the command enters only the first measured channel, which is the
regulated output ``y = c_m^T xi``. The controller maps the error ``e = r - y_meas`` (p,) to the
control ``u_lc`` (scalar, the plant input's units).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import control
import numpy as np

from adaug.arrays import as_matrix, as_vector
from adaug.errors import DimensionError, UnknownNameError
from adaug.modeling.linear_normal_form import LinearNormalForm
from adaug.synthesis.poles import eigenvalues, place, place_observer

Sign = Literal["negative-error", "positive-feedback"]
_SIGNS = ("negative-error", "positive-feedback")


@dataclass(frozen=True)
class LinearController:
    """A linear output-feedback controller in the form (7).

    ``x_c' = A_c x_c + b_c (r - y_meas) + b_r y_c``, ``u_lc = c_c^T x_c + d_c (r - y_meas) +
    d_r y_c`` with ``r = [y_c, 0, ..., 0]`` (module docstring): the controller the adaptive
    element augments. ``b_r = 0``, ``d_r = 0`` (the default) is the one-degree-of-freedom form
    (7) of the paper; a command input of its own (two degrees of freedom) lets the command
    enter without the zeros the error feedback puts into the reference model.
    Build it from its matrices, from python-control (:meth:`from_control`) or with the
    constructors :meth:`lead` (eq. (32)), :meth:`pole_placement`, :meth:`lqg` and
    :meth:`observer_based`. The arrays are stored as read-only float copies.

    Parameters
    ----------
    A_c : array_like, shape (n_c, n_c)
        Controller dynamics (1/s); ``n_c = 0`` (a static gain) is allowed.
    b_c : array_like, shape (n_c, p)
        Error input matrix; column ``j`` multiplies ``r_j - y_meas_j``. A vector of length
        ``n_c`` is accepted when ``p = 1``.
    c_c : array_like, shape (n_c,)
        Output vector: ``u_lc = c_c^T x_c + ...`` (units of ``u`` per unit of ``x_c``).
    d_c : array_like, shape (p,)
        Feedthrough of the error (units of ``u`` per unit of ``y_meas``); its length sets
        ``p``.
    description : str, default ""
        Where the controller comes from (paper equation, design method).
    T : array_like, shape (n_c, n_c), optional
        ``x_c = T x_c,own``: the map from the coordinates the controller was given in (its own
        states; for an observer-based controller, estimates of the model's coordinates ``x``)
        to those it is stored in; None: the same. The weight ``Q`` of (16) is chosen in the
        controller's own coordinates.
    b_r : array_like, shape (n_c,), optional
        Command input of the state, beside the error's (units of ``x_c'`` per unit of
        ``y_c``); default zeros.
    d_r : float, default 0.0
        Command feedthrough (units of ``u`` per unit of ``y_c``).

    Raises
    ------
    DimensionError
        When the shapes disagree, an entry is not finite, or ``T`` is singular.

    Examples
    --------
    The lead compensator (32) of the bottom disk, ``K1 (s + b1) / (s + a1)``, is
    ``K1 + K1 (b1 - a1) / (s + a1)``:

    >>> import control
    >>> from adaug.modeling import LinearNormalForm
    >>> from adaug.synthesis import LinearController, ReferenceModel
    >>> lead = LinearController.lead(K1=0.67, a1=4.8, b1=0.1786)
    >>> lead.A_c, lead.b_c, lead.c_c, lead.d_c      # -a1, 1, K1 (b1 - a1), K1
    (array([[-4.8]]), array([[1.]]), array([-3.096338]), array([0.67]))

    An observer-based pole placement for the double integrator ``1/s^2``: by the separation
    principle the reference model (8) has exactly the regulator and observer poles.

    >>> model = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
    >>> ctl = LinearController.pole_placement(model, model.C, [-1, -2], [-5, -6])
    >>> ctl.n_c, ctl.p
    (2, 1)
    >>> ReferenceModel(model, ctl, model.C).eigenvalues
    array([-6.+0.j, -5.+0.j, -2.+0.j, -1.+0.j])
    """

    A_c: np.ndarray
    b_c: np.ndarray
    c_c: np.ndarray
    d_c: np.ndarray
    description: str = ""
    T: np.ndarray | None = None
    b_r: np.ndarray | None = None
    d_r: float = 0.0

    def __post_init__(self) -> None:
        A_c = np.asarray(self.A_c, dtype=float)
        n_c = A_c.shape[0] if A_c.ndim == 2 else -1
        A_c = as_matrix("A_c", A_c, (n_c, n_c))
        d_c = as_vector("d_c", self.d_c, None)
        p = d_c.size
        b_raw = np.asarray(self.b_c, dtype=float)
        if b_raw.ndim == 1 and p == 1:
            b_raw = b_raw.reshape(-1, 1)
        b_c = as_matrix("b_c", b_raw, (n_c, p))
        c_c = as_vector("c_c", self.c_c, n_c)
        b_r = np.zeros(n_c) if self.b_r is None else as_vector("b_r", self.b_r, n_c)
        d_r = float(self.d_r)
        if not np.isfinite(d_r):
            raise DimensionError(f"d_r must be a finite number; found {self.d_r!r}")
        b_r.setflags(write=False)
        object.__setattr__(self, "b_r", b_r)
        object.__setattr__(self, "d_r", d_r)
        object.__setattr__(self, "A_c", A_c)
        object.__setattr__(self, "b_c", b_c)
        object.__setattr__(self, "c_c", c_c)
        object.__setattr__(self, "d_c", d_c)
        if self.T is not None:
            T = as_matrix("T", self.T, (n_c, n_c))
            if n_c and np.linalg.matrix_rank(T) < n_c:
                raise DimensionError("the controller's T must be an invertible change of "
                                     "coordinates x_c = T x_c,own")
            object.__setattr__(self, "T", T)

    @property
    def coordinates(self) -> np.ndarray:
        """``T`` of ``x_c = T x_c,own`` (the identity when None)."""
        return np.eye(self.n_c) if self.T is None else self.T

    @property
    def command_input(self) -> tuple[np.ndarray, float]:
        """``(b_c[:, 0] + b_r, d_c[0] + d_r)``: how ``y_c`` enters the state and ``u_lc``."""
        return self.b_c[:, 0] + self.b_r, float(self.d_c[0] + self.d_r)

    @property
    def two_dof(self) -> bool:
        """Whether the command has an input of its own (``b_r`` or ``d_r`` nonzero)."""
        return bool(np.any(self.b_r != 0) or self.d_r != 0)

    @property
    def n_c(self) -> int:
        """Controller order."""
        return self.A_c.shape[0]

    @property
    def p(self) -> int:
        """Number of measured outputs the controller reads."""
        return self.d_c.size

    def eigenvalues(self) -> np.ndarray:
        """Sorted eigenvalues of ``A_c``.

        Returns
        -------
        ndarray of complex, shape (n_c,)
            The controller's poles (1/s), sorted by real part, then imaginary part.
        """
        return eigenvalues(self.A_c)

    def transformed(self, T) -> LinearController:
        """The same controller in state coordinates ``x_c_new = T x_c`` (same transfer function).

        ``A_c -> T A_c T^-1``, ``b_c -> T b_c``, ``c_c -> T^-T c_c``.

        Parameters
        ----------
        T : array_like, shape (n_c, n_c)
            Invertible change of coordinates.

        Returns
        -------
        LinearController
            The transformed controller; its :attr:`coordinates` become ``T`` times the old
            ones, so the controller's own coordinates are kept.

        Raises
        ------
        DimensionError
            When ``T`` has the wrong shape.
        """
        T = as_matrix("T", T, (self.n_c, self.n_c))
        Ti = np.linalg.inv(T)
        return LinearController(T @ self.A_c @ Ti, T @ self.b_c, Ti.T @ self.c_c, self.d_c,
                                self.description + " (state coordinates transformed)",
                                T @ self.coordinates, T @ self.b_r, self.d_r)

    def with_description(self, description: str) -> LinearController:
        """The same controller with another description.

        Parameters
        ----------
        description : str
            The new description.

        Returns
        -------
        LinearController
            Same matrices and coordinates.
        """
        return LinearController(self.A_c, self.b_c, self.c_c, self.d_c, description, self.T,
                                self.b_r, self.d_r)

    # python-control -----------------------------------------------------------------------
    def to_control(self, sign: Sign = "negative-error") -> control.StateSpace:
        """As a ``control.StateSpace`` with ``p`` inputs and one output.

        ``sign="negative-error"``: the map ``e = r - y_meas -> u`` of eq. (7);
        ``sign="positive-feedback"``: the map ``y_meas -> u`` with ``u = G y`` (at ``r = 0``),
        i.e. the negative of the former. :meth:`from_control` with the same ``sign`` inverts it.

        Parameters
        ----------
        sign : {"negative-error", "positive-feedback"}, default "negative-error"
            The sign convention of the result.

        Returns
        -------
        control.StateSpace
            Continuous time, states ``x_c``, ``p`` inputs and one output ``u_lc``.

        Raises
        ------
        UnknownNameError
            When ``sign`` is not one of the two conventions.
        """
        s = _sign_factor(sign)
        return control.ss(self.A_c, self.b_c, s * self.c_c.reshape(1, -1),
                          s * self.d_c.reshape(1, -1))

    def transfer_function(self, sign: Sign = "negative-error") -> control.TransferFunction:
        """The controller's transfer function (``control.ss2tf`` of :meth:`to_control`).

        Parameters
        ----------
        sign : {"negative-error", "positive-feedback"}, default "negative-error"
            The sign convention, as in :meth:`to_control`.

        Returns
        -------
        control.TransferFunction
            From the ``p`` controller inputs to ``u_lc``.

        Raises
        ------
        UnknownNameError
            When ``sign`` is not one of the two conventions.
        """
        return control.ss2tf(self.to_control(sign))

    # constructors -------------------------------------------------------------------------
    @classmethod
    def from_control(cls, sys, *, sign: Sign = "negative-error",
                     description: str = "user controller") -> LinearController:
        """A user's ``control.StateSpace`` or ``control.TransferFunction`` as (7).

        Parameters
        ----------
        sys : control.StateSpace or control.TransferFunction, continuous time
            One output (``u``), ``p`` inputs (the measured outputs, regulated output first).
        sign : {"negative-error", "positive-feedback"}, default "negative-error"
            ``"negative-error"``: ``sys`` maps ``e = r - y_meas`` to ``u`` (the convention of
            (7), e.g. a lead ``K1 (s + b1)/(s + a1)``). ``"positive-feedback"``: ``sys`` maps
            ``y_meas`` to ``u`` and is applied as ``u = sys y_meas``; a compensator written as
            ``u = -K y`` is ``sys = -K`` in this convention. It is negated to obtain (7).
        description : str, default "user controller"
            The controller's description.

        Returns
        -------
        LinearController
            The controller (7); a transfer function is realised by ``control.tf2ss``.

        Raises
        ------
        DimensionError
            When ``sys`` is not a python-control system, has more than one output, is
            discrete-time or improper.
        UnknownNameError
            When ``sign`` is not one of the two conventions.
        """
        s = _sign_factor(sign)
        if isinstance(sys, control.TransferFunction):
            if sys.dt not in (None, 0):
                raise DimensionError(f"the controller must be continuous-time; found dt = {sys.dt}")
            for i in range(sys.noutputs):
                for j in range(sys.ninputs):
                    num = np.trim_zeros(np.asarray(sys.num[i][j]), "f")
                    den = np.trim_zeros(np.asarray(sys.den[i][j]), "f")
                    if num.size > den.size:
                        raise DimensionError("the controller transfer function is improper "
                                             f"(entry ({i}, {j})); add roll-off poles")
            ss = control.tf2ss(sys)
        elif isinstance(sys, control.StateSpace):
            ss = sys
        else:
            raise DimensionError(f"expected a control.StateSpace or control.TransferFunction; "
                                 f"found {type(sys).__name__}")
        if ss.dt not in (None, 0):
            raise DimensionError(f"the controller must be continuous-time; found dt = {ss.dt}")
        if ss.noutputs != 1:
            raise DimensionError(f"the controller must have one output (u); found "
                                 f"{ss.noutputs}")
        A = np.asarray(ss.A, dtype=float)
        if A.size == 0:
            A = np.zeros((0, 0))
        B = np.asarray(ss.B, dtype=float).reshape(A.shape[0], ss.ninputs)
        C = np.asarray(ss.C, dtype=float).reshape(A.shape[0])
        D = np.asarray(ss.D, dtype=float).reshape(ss.ninputs)
        return cls(A, B, s * C, s * D, description)

    @classmethod
    def lead(cls, K1: float, a1: float, b1: float) -> LinearController:
        """The lead compensator (32), ``u = K1 (s + b1)/(s + a1) e``.

        ``K1 (s + b1)/(s + a1) = K1 + K1 (b1 - a1)/(s + a1)``: ``A_c = -a1``, ``b_c = 1``,
        ``c_c = K1 (b1 - a1)``, ``d_c = K1``.

        Parameters
        ----------
        K1 : float
            Gain, in units of ``u`` per unit of ``y`` (0.67 in the paper).
        a1 : float
            Pole (1/s): the compensator's pole is at ``-a1`` (4.8 in the paper).
        b1 : float
            Zero (1/s), at ``-b1`` (0.1786 in the paper).

        Returns
        -------
        LinearController
            Order ``n_c = 1``, one measured output.
        """
        K1, a1, b1 = float(K1), float(a1), float(b1)
        return cls([[-a1]], [[1.0]], [K1 * (b1 - a1)], [K1],
                   f"lead (32): {K1:g} (s + {b1:g})/(s + {a1:g})")

    @classmethod
    def observer_based(cls, model: LinearNormalForm, K, L, C_meas, *,
                       description: str = "observer-based", k_i: float | None = None,
                       two_dof: bool = False) -> LinearController:
        """State feedback ``u = -K x_hat`` on a full-order observer of the model.

        ``x_hat' = A x_hat + B u + L (y_meas - C_meas x_hat)``; with ``e = r - y_meas`` and
        ``r = 0`` this is (7) with ``A_c = A - B K - L C_meas``, ``b_c = -L``, ``c_c = -K``,
        ``d_c = 0``. Feeding ``e = r - y_meas`` instead of ``-y_meas`` also serves tracking here
        because the models have an integrator in ``y`` (a constant ``y = y_c`` is an
        equilibrium of the model with ``u = 0``), so the loop has no steady-state error for a
        step ``y_c``; without such an integrator the reference would need a feed-forward gain.

        Parameters
        ----------
        model : LinearNormalForm
            The plant model (3), order ``m``.
        K : array_like, shape (m,) or (1, m)
            State-feedback gain in the model's normal coordinates (units of ``u`` per unit of
            each coordinate).
        L : array_like, shape (m, p)
            Observer gain.
        C_meas : array_like, shape (p, m)
            Measured outputs in the model's normal coordinates (regulated output first).
        description : str, default "observer-based"
            The controller's description.
        k_i : float, optional
            Integral action: a state ``x_i' = e_1 = y_c - y`` and ``u = -K x_hat - k_i x_i``
            (units of ``u`` per unit of ``y`` s). With it the reference model tracks a constant
            ``y_c`` without steady-state error whatever the plant's DC gain (at equilibrium
            ``x_i' = 0`` forces ``y = y_c``); ``K`` and ``k_i`` come from the augmented plant
            ``[[A, 0], [-c_m^T, 0]]``, ``[B; 0]`` (:meth:`pole_placement`, :meth:`lqg` with
            ``integral=True``).
        two_dof : bool, default False
            The observer reads the measured outputs, not the error, so the command enters the
            loop only where it should: through the integral of the error (with ``k_i``) or a
            feed-forward ``u = -K (x_hat - N_x y_c) + N_u y_c`` to the equilibrium ``(N_x,
            N_u)`` of ``y = y_c`` (without). The reference model's zeros are then the plant
            model's alone: no zero of the observer-controller overshoots its step. (With
            ``False``, the one-degree-of-freedom form (7): ``x_hat`` is fed ``e = r - y``.)

        Returns
        -------
        LinearController
            Order ``n_c = m`` (``m + 1`` with ``k_i``); its :attr:`coordinates` are the model's
            ``T`` (the controller state estimates the model's coordinates), and 1 for ``x_i``.

        Raises
        ------
        DimensionError
            When the shapes disagree.
        """
        m = model.m
        C = as_matrix("C_meas", np.atleast_2d(np.asarray(C_meas, dtype=float)), (None, m))
        p = C.shape[0]
        K = as_vector("K", np.asarray(K, dtype=float).reshape(-1), m)
        L = np.asarray(L, dtype=float)
        L = as_matrix("L", L.reshape(m, p) if (L.ndim == 1 and L.size == m * p) else L, (m, p))
        A_c = model.A - model.B @ K.reshape(1, -1) - L @ C
        # with two_dof the observer term L (y - C x_hat) = L (r - C x_hat) - L e sees y_c
        # through L r: b_r cancels the -L e part of y_c (and adds B d_r for a feed-forward)
        d_r = 0.0
        if two_dof and k_i is None:
            d_r = float(_feedforward(model, K))
        b_r = (L[:, 0] + model.B[:, 0] * d_r) if two_dof else np.zeros(m)
        if two_dof:
            description += ", two degrees of freedom"
        # x_c estimates the model's normal coordinates; its own coordinates are the model's x
        if k_i is None:
            return cls(A_c, -L, -K, np.zeros(p), description, model.T, b_r, d_r)
        k_i = float(k_i)
        if not np.isfinite(k_i):
            raise DimensionError(f"k_i must be a finite number; found {k_i}")
        A_c = np.block([[A_c, -model.B * k_i], [np.zeros((1, m + 1))]])
        e1 = np.zeros((1, p))
        e1[0, 0] = 1.0
        T = None if model.T is None else np.block([[model.T, np.zeros((m, 1))],
                                                   [np.zeros((1, m)), np.ones((1, 1))]])
        return cls(A_c, np.vstack([-L, e1]), np.concatenate([-K, [-k_i]]), np.zeros(p),
                   description + ", with integral action", T, np.concatenate([b_r, [0.0]]),
                   0.0)

    @classmethod
    def lqg(cls, model: LinearNormalForm, C_meas, Q, R, W, V, *, integral: bool = False,
            two_dof: bool = False) -> LinearController:
        """LQG controller (``control.lqr`` + ``control.lqe``) of the model, as (7).

        The design is in the model's normal coordinates; the result is
        :meth:`observer_based` with the LQR gain and the Kalman gain.

        Parameters
        ----------
        model : LinearNormalForm
            The plant model (3), order ``m``.
        C_meas : array_like, shape (p, m)
            Measured outputs in the model's normal coordinates (regulated output first).
        Q : array_like, shape (m, m), or (m + 1, m + 1) with ``integral``
            State weight of the LQR (with ``integral``, the last row and column weigh the
            integral of the tracking error).
        R : array_like, shape (1, 1)
            Input weight (a scalar is accepted).
        W : array_like, shape (m, m)
            Process-noise intensity (noise enters every state).
        V : array_like, shape (p, p)
            Measurement-noise intensity (a scalar is accepted when ``p = 1``).
        integral : bool, default False
            Add integral action on the tracking error (:meth:`observer_based` ``k_i``), so
            that the reference model has DC gain 1 for a plant model without an integrator.
        two_dof : bool, default False
            The command enters as a second degree of freedom (:meth:`observer_based`).

        Returns
        -------
        LinearController
            Order ``n_c = m`` (``m + 1`` with ``integral``), description ``"LQG
            (control.lqr + control.lqe)"``.

        Raises
        ------
        DimensionError
            When the shapes disagree.
        """
        m = model.m
        C = as_matrix("C_meas", np.atleast_2d(np.asarray(C_meas, dtype=float)), (None, m))
        p = C.shape[0]
        n_k = m + 1 if integral else m
        Q = as_matrix("Q", Q, (n_k, n_k))
        R = as_matrix("R", np.atleast_2d(R), (1, 1))
        W = as_matrix("W", W, (m, m))
        V = as_matrix("V", np.atleast_2d(V), (p, p))
        A_k, B_k = _with_integrator(model) if integral else (model.A, model.B)
        K, _, _ = control.lqr(A_k, B_k, Q, R)
        K = np.asarray(K).reshape(-1)
        L, _, _ = control.lqe(model.A, np.eye(m), C, W, V)
        return cls.observer_based(model, K[:m], np.asarray(L), C,
                                  description="LQG (control.lqr + control.lqe)",
                                  k_i=float(K[m]) if integral else None, two_dof=two_dof)

    @classmethod
    def pole_placement(cls, model: LinearNormalForm, C_meas, regulator_poles,
                       observer_poles, *, integral: bool = False, two_dof: bool = False
                       ) -> LinearController:
        """Observer-based controller with ``eig(A - B K)`` and ``eig(A - L C_meas)`` assigned.

        By the separation principle the reference-model matrix (9) then has exactly the union
        of the two spectra.

        Parameters
        ----------
        model : LinearNormalForm
            The plant model (3), order ``m``.
        C_meas : array_like, shape (p, m)
            Measured outputs in the model's normal coordinates (regulated output first).
        regulator_poles : sequence of complex, length m (m + 1 with ``integral``)
            ``eig(A - B K)`` (1/s), closed under conjugation; with ``integral``, the
            eigenvalues of the plant augmented with the integral of the tracking error.
        observer_poles : sequence of complex, length m
            ``eig(A - L C_meas)`` (1/s), closed under conjugation.
        integral : bool, default False
            Add integral action on the tracking error (:meth:`observer_based` ``k_i``): the
            reference model then has DC gain 1 for a plant model without an integrator.
        two_dof : bool, default False
            The command enters as a second degree of freedom (:meth:`observer_based`): the
            reference model's zeros are then the plant model's alone.

        Returns
        -------
        LinearController
            Order ``n_c = m`` (``m + 1`` with ``integral``), as :meth:`observer_based`.

        Raises
        ------
        UnassignableSpectrumError
            Uncontrollable pair, a pole repeated more than rank times, wrong count.
        UnobservableError
            ``(A, C_meas)`` not observable.
        """
        m = model.m
        C = as_matrix("C_meas", np.atleast_2d(np.asarray(C_meas, dtype=float)), (None, m))
        A_k, B_k = _with_integrator(model) if integral else (model.A, model.B)
        K = np.asarray(place(A_k, B_k, regulator_poles, name="regulator poles")).reshape(-1)
        L = place_observer(model.A, C, observer_poles, name="controller observer poles")
        return cls.observer_based(model, K[:m], L, C,
                                  description="observer-based pole placement",
                                  k_i=float(K[m]) if integral else None, two_dof=two_dof)

    def with_integrator(self, k_i: float) -> LinearController:
        """This controller with integral action on the tracking error added.

        A state ``x_i' = e_1 = y_c - y`` and ``u = c_c^T x_c + d_c e + k_i x_i``: for a
        controller of your own (:meth:`from_control`) on a plant model without an integrator,
        so that the reference model tracks a constant ``y_c`` without steady-state error.
        ``k_i`` is yours to choose: :func:`~adaug.synthesis.augmented_design` then checks that
        the reference model is still Hurwitz (``Abar`` of (9)) and the design check "reference
        model tracks y_c" that its DC gain is 1.

        Parameters
        ----------
        k_i : float
            Integral gain (units of ``u`` per unit of ``y`` s), of the sign of the
            controller's proportional action (positive for a controller with positive DC gain
            from ``e`` to ``u``).

        Returns
        -------
        LinearController
            Order ``n_c + 1``; ``x_i`` is its last state.

        Raises
        ------
        DimensionError
            When ``k_i`` is not finite.

        Examples
        --------
        A proportional controller ``u = 2 e`` (no state) becomes the PI ``2 + 3/s``:

        >>> import numpy as np
        >>> from adaug.synthesis import LinearController
        >>> p = LinearController(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros(0), [2.0])
        >>> pi = p.with_integrator(3.0)
        >>> pi.n_c, pi.A_c.tolist(), pi.b_c.tolist(), pi.c_c.tolist(), pi.d_c.tolist()
        (1, [[0.0]], [[1.0]], [3.0], [2.0])
        """
        k_i = float(k_i)
        if not np.isfinite(k_i):
            raise DimensionError(f"k_i must be a finite number; found {k_i}")
        n, p = self.n_c, self.p
        A = np.block([[self.A_c, np.zeros((n, 1))], [np.zeros((1, n + 1))]])
        e1 = np.zeros((1, p))
        e1[0, 0] = 1.0
        T = None if self.T is None else np.block([[self.T, np.zeros((n, 1))],
                                                  [np.zeros((1, n)), np.ones((1, 1))]])
        return LinearController(A, np.vstack([self.b_c, e1]), np.concatenate([self.c_c, [k_i]]),
                                self.d_c, self.description + f", with integrator k_i = {k_i:g}",
                                T, np.concatenate([self.b_r, [0.0]]), self.d_r)


def _feedforward(model: LinearNormalForm, K: np.ndarray) -> float:
    """``K N_x + N_u``: the command feed-forward of ``u = -K (x - N_x y_c) + N_u y_c``, with
    ``(N_x, N_u)`` the model's equilibrium at ``y = y_c = 1`` (``A N_x + B N_u = 0``,
    ``c_m^T N_x = 1``)."""
    m = model.m
    M = np.block([[model.A, model.B[:, :1]], [model.C[:1], np.zeros((1, 1))]])
    rhs = np.zeros(m + 1)
    rhs[-1] = 1.0
    try:
        sol = np.linalg.solve(M, rhs)
    except np.linalg.LinAlgError:
        raise DimensionError("two_dof without integral action needs an equilibrium y = y_c of "
                             "the model (a zero at s = 0 blocks it); use integral=True") from None
    return float(K @ sol[:m] + sol[m])


def _with_integrator(model: LinearNormalForm) -> tuple[np.ndarray, np.ndarray]:
    """The model augmented with ``x_i' = -y`` (the tracking error's integral at ``y_c = 0``)."""
    m = model.m
    A = np.block([[model.A, np.zeros((m, 1))], [-model.C, np.zeros((1, 1))]])
    return A, np.vstack([model.B, np.zeros((1, 1))])


def _sign_factor(sign: str) -> float:
    if sign not in _SIGNS:
        raise UnknownNameError(f"unknown sign convention {sign!r}; use one of "
                               f"{', '.join(_SIGNS)}")
    return 1.0 if sign == "negative-error" else -1.0
