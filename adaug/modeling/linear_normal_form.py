"""The linear plant model in normal form (eq. (3)) and its matrices (eq. (10))."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla
import sympy as sp

from adaug.arrays import as_matrix
from adaug.errors import DimensionError, ModelError, NormalFormError, RelativeDegreeError
from adaug.modeling.linear import LinearSystem
from adaug.modeling.normal_form import NormalForm
from adaug.modeling.symbolic import is_identically_zero, tidy


@dataclass(frozen=True)
class LinearNormalForm:
    """A linear SISO plant model in the normal form (3).

    ``xi' = A_m xi + B_z z + b_m u``, ``z' = F0 z + G0 xi``, ``y = c_m^T xi`` (eq. (2)), with
    ``A_m`` the companion matrix of ``a`` (eq. (10)) and ``B_z`` zero but for the last row
    ``h0^T``. The paper writes ``G0 = g0 c_m^T`` (internal dynamics driven by ``y`` only);
    :meth:`canonical` brings any model to that form. Build one from a transfer function, a
    state-space model or a linear symbolic normal form (the ``from_*`` constructors).

    Parameters
    ----------
    a : array_like, shape (r,)
        ``a_1 ... a_r`` of the last line of eq. (3) (``a_i`` in 1/s^(r-i+1)); ``r >= 1``.
    b : float
        High-frequency gain ``b`` (units of ``y^(r)`` per unit input), finite and non-zero.
    F0 : array_like, shape (m - r, m - r)
        Zero dynamics matrix of eq. (3) (1/s); its eigenvalues are the model's zeros.
    G0 : array_like, shape (m - r, r)
        How ``xi`` drives the internal states (``g0 c_m^T`` in the paper's form).
    h0 : array_like, shape (m - r,)
        How the internal states enter ``xi_r'`` (eq. (3)).
    T : array_like, shape (m, m), optional
        ``(xi, z) = T x`` from the coordinates ``x`` the model was given in (a plant's own
        states: angles, velocities, ...), if any; None when the normal coordinates are the only
        ones the model has (a transfer function). The weight ``Q`` of (16) is chosen in the
        coordinates ``x`` (:func:`adaug.synthesis.augmented_design`).
    x_names : tuple of str, default ()
        Names of the coordinates ``x`` (empty when ``T`` is None).

    Raises
    ------
    DimensionError
        When the shapes disagree, or ``x_names`` is given without ``T`` or with the wrong
        length.
    RelativeDegreeError
        When ``b`` is zero or not finite.
    NormalFormError
        When ``T`` is singular.

    Examples
    --------
    The rigid-body model ``K / (s (s + c))`` of eq. (30) with ``K = 13.49``, ``c = 0.18``
    has ``r = 2``, no zero dynamics, and the matrices of eq. (31):

    >>> import control
    >>> from adaug.modeling import LinearNormalForm
    >>> model = LinearNormalForm.from_transfer_function(control.tf([13.49], [1, 0.18, 0]))
    >>> model.r, model.m
    (2, 2)
    >>> model.A_m
    array([[ 0.  ,  1.  ],
           [ 0.  , -0.18]])
    >>> model.b_m
    array([ 0.  , 13.49])

    A zero at ``-3`` becomes one internal state whose dynamics ``F0`` have that eigenvalue:

    >>> with_zero = LinearNormalForm.from_transfer_function(
    ...     control.tf([1, 3], [1, 2, 5, 0]))           # (s + 3) / (s (s^2 + 2 s + 5))
    >>> with_zero.r, with_zero.m, with_zero.zero_dynamics_eigenvalues()
    (2, 3, array([-3.]))
    """

    a: np.ndarray
    b: float
    F0: np.ndarray
    G0: np.ndarray
    h0: np.ndarray
    T: np.ndarray | None = None
    x_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        a = np.asarray(self.a, dtype=float).reshape(-1)
        r = a.size
        if r < 1:
            raise DimensionError("a needs at least one coefficient (r >= 1)")
        if not np.all(np.isfinite(a)):
            raise DimensionError(f"a has non-finite entries: {a}; give the r coefficients of "
                                 "xi_r' = a xi + ... as finite numbers")
        F0 = np.asarray(self.F0, dtype=float)
        q = F0.shape[0] if F0.ndim == 2 else (0 if F0.size == 0 else -1)
        F0 = as_matrix("F0", F0.reshape(q, q) if F0.size == 0 else F0, (q, q))
        G0 = as_matrix("G0", np.asarray(self.G0, dtype=float).reshape(q, r), (q, r))
        h0 = as_matrix("h0", np.asarray(self.h0, dtype=float).reshape(q, 1), (q, 1)).reshape(q)
        b = float(self.b)
        if not np.isfinite(b) or b == 0.0:
            raise RelativeDegreeError(
                f"the high-frequency gain b = {b} must be finite and non-zero (it is "
                "C A^(r-1) B of the model); a zero b means the model's relative degree is not r"
            )
        a.setflags(write=False)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "F0", F0)
        object.__setattr__(self, "G0", G0)
        object.__setattr__(self, "h0", h0)
        m = r + q
        names = tuple(str(x) for x in self.x_names)
        if self.T is not None:
            T = as_matrix("T", self.T, (m, m))
            if np.linalg.matrix_rank(T) < m:
                raise NormalFormError("T must be an invertible change of coordinates "
                                      f"(xi, z) = T x; found rank {np.linalg.matrix_rank(T)} < {m}")
            object.__setattr__(self, "T", T)
            if names and len(names) != m:
                raise DimensionError(f"x_names must name the {m} coordinates of x; found "
                                     f"{len(names)}")
        elif names:
            raise DimensionError("x_names given without T: name coordinates only together with "
                                 "the map (xi, z) = T x")
        object.__setattr__(self, "x_names", names)

    # dimensions ---------------------------------------------------------------------------
    @property
    def r(self) -> int:
        """Relative degree."""
        return self.a.size

    @property
    def m(self) -> int:
        """Model order."""
        return self.r + self.F0.shape[0]

    # eq. (10) -----------------------------------------------------------------------------
    @property
    def A_m(self) -> np.ndarray:
        """Companion matrix (r, r): ones on the superdiagonal, ``a`` in the last row."""
        A = np.eye(self.r, k=1)
        A[-1, :] = self.a
        return A

    @property
    def b_m(self) -> np.ndarray:
        """``(0, ..., 0, b)``, shape (r,)."""
        v = np.zeros(self.r)
        v[-1] = self.b
        return v

    @property
    def c_m(self) -> np.ndarray:
        """``(1, 0, ..., 0)``, shape (r,): ``y = c_m^T xi`` (eq. (2))."""
        v = np.zeros(self.r)
        v[0] = 1.0
        return v

    @property
    def B_z(self) -> np.ndarray:
        """Shape (r, m - r), zero but the last row ``h0^T``."""
        Bz = np.zeros((self.r, self.m - self.r))
        Bz[-1, :] = self.h0
        return Bz

    @property
    def A(self) -> np.ndarray:
        """The model matrix in coordinates ``(xi, z)``, shape (m, m)."""
        return np.block([[self.A_m, self.B_z], [self.G0, self.F0]])

    @property
    def B(self) -> np.ndarray:
        """Input matrix ``[b_m; 0]`` in coordinates ``(xi, z)``, shape (m, 1)."""
        return np.concatenate([self.b_m, np.zeros(self.m - self.r)]).reshape(-1, 1)

    @property
    def C(self) -> np.ndarray:
        """Output matrix ``[c_m^T 0]`` (``y = xi_1``), shape (1, m)."""
        return np.concatenate([self.c_m, np.zeros(self.m - self.r)]).reshape(1, -1)

    @property
    def coordinates(self) -> np.ndarray:
        """``T`` of ``(xi, z) = T x``, the identity when the model has no other coordinates."""
        return np.eye(self.m) if self.T is None else self.T

    def to_linear_system(self) -> LinearSystem:
        """The model as a :class:`LinearSystem` in normal coordinates.

        Returns
        -------
        LinearSystem
            ``(A, B, C, 0)`` with states ``xi1, ..., z1, ...``, input ``u`` and output ``y``.
        """
        names = tuple(f"xi{i + 1}" for i in range(self.r)) + tuple(
            f"z{j + 1}" for j in range(self.m - self.r))
        return LinearSystem(self.A, self.B, self.C, np.zeros((1, 1)), names, ("u",), ("y",))

    def to_control(self) -> control.StateSpace:
        """As a ``control.StateSpace`` in normal coordinates.

        Returns
        -------
        control.StateSpace
            Continuous time, states ``xi1, ..., z1, ...``, input ``u``, output ``y``.
        """
        return self.to_linear_system().to_control()

    def transfer_function(self) -> control.TransferFunction:
        """The model's transfer function ``y / u``.

        Returns
        -------
        control.TransferFunction
            Built from gain, zeros and poles (:meth:`LinearSystem.transfer_function`).
        """
        return self.to_linear_system().transfer_function()

    def zero_dynamics_eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``F0`` (the model's zeros).

        Returns
        -------
        ndarray of complex, shape (m - r,)
            The eigenvalues (1/s), unsorted; empty when the model has no zero dynamics.
        """
        return np.linalg.eigvals(self.F0) if self.F0.size else np.zeros(0, dtype=complex)

    # conversions --------------------------------------------------------------------------
    def canonical(self) -> LinearNormalForm:
        """Same model with internal coordinates ``z~ = z + S xi`` such that ``G0 = g0 c_m^T``.

        With ``S = [S_1 ... S_r]``, ``S_r = 0`` and ``S_(j-1) = F0 S_j - G0_j`` for
        ``j = r .. 2``, ``z~' = F0 z~ + (G0_1 - F0 S_1) xi_1`` (the form the paper writes).

        Returns
        -------
        LinearNormalForm
            The same transfer function with ``G0`` zero but its first column; ``T`` updated
            to map the original coordinates to the new ones (``x_names`` default ``x0, x1,
            ...``). The model itself when it has no zero dynamics.
        """
        q, r = self.F0.shape[0], self.r
        if q == 0:
            return self
        S = np.zeros((q, r))
        for j in range(r - 1, 0, -1):
            S[:, j - 1] = self.F0 @ S[:, j] - self.G0[:, j]
        m = self.m
        Tn = np.eye(m)
        Tn[r:, :r] = S
        Ad = Tn @ self.A @ np.linalg.inv(Tn)
        new = _from_normal_matrices(Ad, Tn @ self.B[:, 0], r)
        T = Tn if self.T is None else Tn @ self.T
        return LinearNormalForm(new.a, new.b, new.F0, new.G0, new.h0, T,
                                self.x_names or tuple(f"x{i}" for i in range(m)))

    @classmethod
    def from_statespace(cls, A, b, c, *, z_rows=None, canonical: bool = True
                        ) -> LinearNormalForm:
        """Normal form of ``x' = A x + b u``, ``y = c x``.

        The normal coordinates are ``xi = (c x, c A x, ..., c A^(r-1) x)`` and ``z = N x``.

        Parameters
        ----------
        A : array_like, shape (m, m)
            System matrix (1/s).
        b : array_like, shape (m,)
            Input vector.
        c : array_like, shape (m,)
            Output row (``y = c x``).
        z_rows : array_like, shape (m - r, m), optional
            Internal coordinates ``z = N x`` (must satisfy ``N b = 0``); constructed when
            omitted as an orthonormal basis orthogonal to ``b`` and to ``c A^i``, i < r - 1.
        canonical : bool, default True
            Apply :meth:`canonical` (only when ``z_rows`` is not given).

        Returns
        -------
        LinearNormalForm
            The model, with ``T`` the map from ``x`` to the normal coordinates and
            ``x_names`` ``x0, x1, ...``.

        Raises
        ------
        NormalFormError
            When ``z_rows @ b != 0`` or the rows do not complete a change of coordinates.
        DimensionError
            When the shapes disagree.
        ModelError
            When the transfer function ``c (sI - A)^-1 b`` is zero.
        """
        A = np.asarray(A, dtype=float)
        m = A.shape[0]
        A = as_matrix("A", A, (m, m))
        b = as_matrix("b", np.asarray(b, dtype=float).reshape(-1, 1), (m, 1))[:, 0]
        c = as_matrix("c", np.asarray(c, dtype=float).reshape(1, -1), (1, m))[0]
        sys = LinearSystem(A, b.reshape(-1, 1), c.reshape(1, -1), np.zeros((1, 1)),
                           tuple(f"x{i}" for i in range(m)), ("u",), ("y",))
        r, _ = sys.markov_gain()
        rows = [c]
        for _ in range(r - 1):
            rows.append(rows[-1] @ A)
        T1 = np.array(rows)
        if z_rows is None:
            N = sla.null_space(np.vstack([b, T1[: r - 1]])).T if r < m else np.zeros((0, m))
        else:
            N = as_matrix("z_rows", z_rows, (m - r, m))
            if np.linalg.norm(N @ b) > 1e-10 * (1 + np.linalg.norm(N) * np.linalg.norm(b)):
                raise NormalFormError(
                    f"z_rows @ b = {N @ b} is not zero: those internal coordinates would see the "
                    "input directly; choose rows orthogonal to b"
                )
        T = np.vstack([T1, N])
        # rows c A^k grow like |A|^k: decide the rank on unit rows (the rank is the same)
        norms = np.linalg.norm(T, axis=1)
        if np.any(norms == 0) or np.linalg.matrix_rank(T / norms[:, None]) < m:
            raise NormalFormError(
                "the rows (c, cA, ..., cA^(r-1), z_rows) are not independent; the internal "
                "coordinates do not complete the output derivatives to a change of coordinates"
            )
        Ti = np.linalg.inv(T)
        new = _from_normal_matrices(T @ A @ Ti, T @ b, r)
        out = cls(new.a, new.b, new.F0, new.G0, new.h0, T, tuple(f"x{i}" for i in range(m)))
        return out.canonical() if (canonical and z_rows is None) else out

    @classmethod
    def from_transfer_function(cls, tf: control.TransferFunction) -> LinearNormalForm:
        """Normal form of a strictly proper SISO ``control.TransferFunction``.

        Computed from the polynomials, without a state-space realisation: with ``den = Qr num
        + R`` (polynomial division of the monic polynomials), ``Qr(s) y = b u - (R/num) y``,
        so ``a`` holds the coefficients of ``-Qr``, ``F0`` is the companion matrix of ``num``
        (its eigenvalues the zeros), ``G0 = e_last e_1^T`` and ``h0 = -R``. No tolerance
        decides anything: the relative degree is the difference of the degrees. The form
        itself is ill-conditioned when a zero lies near the fastest poles while others are
        slow (``|Qr| |num| + |R|`` then exceeds ``|den|`` by many orders, and the form's
        coefficients carry that many fewer digits); a model with physical coordinates
        (:meth:`from_statespace`, :meth:`from_normal_form`) does not have that problem.

        A transfer function has no state coordinates of its own (``tf2ss``'s realisation is not
        physical), so the result keeps ``T = None``: its normal coordinates are its coordinates.

        Parameters
        ----------
        tf : control.TransferFunction
            A strictly proper SISO transfer function ``y / u``.

        Returns
        -------
        LinearNormalForm
            The model in normal form (canonical, :meth:`canonical`), ``T = None``.

        Raises
        ------
        DimensionError
            When ``tf`` is not SISO or not continuous-time.
        RelativeDegreeError
            When ``tf`` is not strictly proper.
        ModelError
            When ``tf`` is zero.
        """
        if tf.ninputs != 1 or tf.noutputs != 1:
            raise DimensionError(f"need a SISO transfer function, got {tf.noutputs}x{tf.ninputs}")
        if tf.dt not in (None, 0):
            raise DimensionError(f"need a continuous-time transfer function; found dt = {tf.dt}")
        num = np.trim_zeros(np.asarray(tf.num[0][0], dtype=float), "f")
        den = np.trim_zeros(np.asarray(tf.den[0][0], dtype=float), "f")
        if num.size == 0:
            raise ModelError("the transfer function is zero: it has no relative degree")
        r = den.size - num.size
        if r < 1:
            raise RelativeDegreeError(
                f"the transfer function is not strictly proper (numerator degree "
                f"{num.size - 1}, denominator degree {den.size - 1}): relative degree {r} < 1")
        # Straight from the polynomials, no state-space detour (a companion realisation of a
        # plant with poles over 1-1e3 rad/s has ||A|| near 1e12): D = Qr N + R gives
        # Qr(s) y = b u - (R/N) y, i.e. xi_r' = a xi + h0 z + b u with z the state of R/N
        # driven by y (controllable canonical form of N: F0 has the zeros as eigenvalues).
        b = float(num[0] / den[0])
        N, D = num / num[0], den / den[0]
        Qr, R = np.polydiv(D, N)
        q = N.size - 1
        a = 0.0 - Qr[::-1][:r]  # 0.0 - x: no negative zeros in the coefficients
        F0 = np.zeros((q, q))
        if q:
            F0[:-1, 1:] = np.eye(q - 1)
            F0[-1, :] = 0.0 - N[::-1][:q]
        G0 = np.zeros((q, r))
        if q:
            G0[-1, 0] = 1.0
        Rfull = np.concatenate([np.zeros(max(q - R.size, 0)), R])[-q:] if q else np.zeros(0)
        h0 = 0.0 - Rfull[::-1]
        return cls(a, b, F0, G0, h0)

    @classmethod
    def from_normal_form(cls, nf: NormalForm) -> LinearNormalForm:
        """Coefficients of a symbolic normal form that is linear (parameter values used).

        Parameters
        ----------
        nf : NormalForm
            The normal form of a linear plant (e.g. of :func:`symbolic_linearization`).

        Returns
        -------
        LinearNormalForm
            ``a, b, F0, G0, h0`` with the parameter values, ``T`` the Jacobian of
            ``x -> (xi, z)`` at the origin and ``x_names`` the plant's states.

        Raises
        ------
        NormalFormError
            When the normal form is not linear.
        """
        coeffs = linear_coefficients(nf)
        num = {k: np.array(nf.plant.subs_values(sp.Matrix(v)).evalf(), dtype=float)
               for k, v in coeffs.items()}
        r = nf.r
        q = len(nf.z_symbols)
        states = list(nf.plant.states)
        maps = sp.Matrix([nf.plant.subs_values(e) for e in (*nf.xi_map, *nf.z_map)])
        J = maps.jacobian(sp.Matrix(states))
        T = np.array(J.xreplace({x: 0 for x in states}).evalf(), dtype=float)
        return cls(num["a"].reshape(r), float(num["b"].reshape(())), num["F0"].reshape(q, q),
                   num["G0"].reshape(q, r), num["h0"].reshape(q), T,
                   tuple(str(x) for x in states))


def _from_normal_matrices(A: np.ndarray, bvec: np.ndarray, r: int) -> LinearNormalForm:
    m = A.shape[0]
    scale = max(1.0, np.abs(A).max())
    shift = np.eye(r, k=1)
    if r > 1 and not np.allclose(A[: r - 1, :r], shift[: r - 1], atol=1e-9 * scale):
        raise NormalFormError("internal error: the transformed model is not in normal form")
    if np.abs(bvec[: r - 1]).max(initial=0) > 1e-9 * abs(bvec[r - 1]) or (
            m > r and np.abs(bvec[r:]).max() > 1e-9 * abs(bvec[r - 1])):
        raise NormalFormError("internal error: the input enters outside the last row of xi")
    return LinearNormalForm(a=A[r - 1, :r], b=bvec[r - 1], F0=A[r:, r:], G0=A[r:, :r],
                            h0=A[r - 1, r:])


def linear_coefficients(nf: NormalForm) -> dict[str, sp.Matrix]:
    """Symbolic ``a, b, h0, F0, G0`` of a normal form that is linear in ``(xi, z, u)``.

    The coefficients of eq. (3), as expressions of the plant's parameters.

    Parameters
    ----------
    nf : NormalForm
        A normal form whose ``h`` and internal dynamics are linear in ``(xi, z, u)``.

    Returns
    -------
    dict of str to sympy.Matrix
        ``"a"`` (r, 1), ``"b"`` (1, 1), ``"h0"`` (m - r, 1), ``"F0"`` (m - r, m - r) and
        ``"G0"`` (m - r, r).

    Raises
    ------
    NormalFormError
        When the normal form is not linear (a second derivative does not vanish).
    """
    xi = sp.Matrix(nf.xi_symbols)
    z = sp.Matrix(nf.z_symbols)
    u = nf.plant.input
    allv = list(nf.xi_symbols) + list(nf.z_symbols) + [u]
    exprs = [nf.h, *nf.internal]
    for e in exprs:
        for v in allv:
            for w in allv:
                if not is_identically_zero(sp.diff(e, v, w)):
                    raise NormalFormError(
                        f"the normal form of {nf.plant.name!r} is not linear ({e} is nonlinear "
                        f"in {v}, {w}); a linear plant model (eq. (3)) must be linear"
                    )
    h = sp.Matrix([nf.h])
    f0 = sp.Matrix(nf.internal)
    zero = {v: 0 for v in allv}

    def jac(m, v):
        return m.jacobian(v).xreplace(zero).applyfunc(tidy) if len(v) else sp.zeros(
            m.shape[0], 0)

    return {
        "a": jac(h, xi).T, "b": h.jacobian(sp.Matrix([u])).applyfunc(tidy),
        "h0": jac(h, z).T, "F0": jac(f0, z) if len(z) else sp.zeros(0, 0),
        "G0": jac(f0, xi) if len(z) else sp.zeros(0, len(xi)),
    }
