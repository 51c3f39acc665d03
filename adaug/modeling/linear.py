"""Linear systems: linearisation of a symbolic plant, python-control interop, transfer functions."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla
import sympy as sp

from adaug.arrays import as_matrix
from adaug.errors import DimensionError, ModelError, RelativeDegreeError
from adaug.modeling.parameters import ParameterSet
from adaug.modeling.plant import SymbolicPlant
from adaug.modeling.symbolic import tidy

#: a Markov parameter above this fraction of its rounding scale is non-zero (``markov_gain``)
MARKOV_NONZERO = 1e-8
#: ... and below this fraction (times ``r n``) it is rounding: zero
MARKOV_ZERO = 10 * float(np.finfo(float).eps)
#: a transfer-function coefficient below this fraction of its rounding scale is rounding: zero
#: (:meth:`LinearSystem.transfer_function`; about 4500 eps, room for the eigenvalues' condition)
TF_ROUNDING = 1e-12


def balanced(A, B, C) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(D^-1 A D, D^-1 B, C D)`` with ``D`` diagonal (powers of 2) balancing ``A``.

    The similarity changes no transfer function, rank or Markov parameter; it equalises the
    row and column norms of ``A`` (``scipy.linalg.matrix_balance``, no permutation), so that
    a test relative to ``||A||`` compares quantities of the same size. A companion form with
    ``||A|| = 1e4`` balances to about the size of its largest pole.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, k)
    C : array_like, shape (p, n)

    Returns
    -------
    tuple of ndarray
        The balanced ``A`` (n, n), ``B`` (n, k) and ``C`` (p, n).
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    C = np.asarray(C, dtype=float).reshape(-1, A.shape[0])
    scale = balancing_scale(A)
    return (A / scale[:, None]) * scale[None, :], B / scale[:, None], C * scale[None, :]


def balancing_scale(A) -> np.ndarray:
    """The diagonal ``d`` (powers of 2) of the balancing similarity ``D^-1 A D``, ``D = diag(d)``.

    Parameters
    ----------
    A : array_like, shape (n, n)

    Returns
    -------
    ndarray, shape (n,)
        ``scipy.linalg.matrix_balance``'s scaling (no permutation); empty for ``n = 0``.
    """
    A = np.asarray(A, dtype=float)
    if A.size == 0:
        return np.ones(A.shape[0])
    _, (scale, _) = sla.matrix_balance(A, permute=False, separate=True)
    return scale


_EPS = float(np.finfo(float).eps)


def kalman_certifies(A: np.ndarray, B: np.ndarray) -> bool:
    """Whether ``[B, A B, ..., A^(n-1) B]`` has full rank beyond its rounding (a proof).

    The blocks ``A^k B`` are formed in floating point with an error of at most about
    ``(k + 1) n eps |A|^k |B|`` (element-wise absolute values); rows and columns are scaled
    to unit norm (the rank does not change). When the smallest of the ``n`` largest singular
    values exceeds twice the Frobenius norm of the scaled error bound, the exact matrix has
    full rank: ``(A, B)`` is controllable. A companion pair ``(A_m^T, c_m)``, whose matrix is
    the identity, is certified whatever the size of ``A``'s coefficients. Not certified does
    not mean uncontrollable (the PBH test then decides).

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, k)

    Returns
    -------
    bool
        True when full rank is certified.

    Examples
    --------
    The companion form of ``s^4 + 2 s^3 + 7500 s^2 + 1e4 s - 9e-13`` (a rounding-size
    constant) with ``c = e_1``: its observability matrix is the identity.

    >>> import numpy as np
    >>> from adaug.modeling.linear import kalman_certifies
    >>> A = np.eye(4, k=1)
    >>> A[-1] = [9e-13, -1e4, -7500.0, -2.0]
    >>> kalman_certifies(A.T, np.eye(4)[:, :1])
    True
    >>> kalman_certifies(np.diag([-1.0, -2.0]), np.array([[1.0], [0.0]]))
    False
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, -1)
    if n == 0:
        return True
    if B.shape[1] == 0:
        return False
    with np.errstate(all="ignore"):
        blocks, bounds = [B], [np.abs(B)]
        for _ in range(n - 1):
            blocks.append(A @ blocks[-1])
            bounds.append(np.abs(A) @ bounds[-1])
        K = np.hstack(blocks)
        E = np.hstack([(k + 1) * n * _EPS * b for k, b in enumerate(bounds)])
        if not (np.all(np.isfinite(K)) and np.all(np.isfinite(E))):
            return False
        col = np.linalg.norm(K, axis=0)
        keep = col > 0
        if not keep.any():
            return False
        K, E = K[:, keep] / col[keep], E[:, keep] / col[keep]
        row = np.linalg.norm(K, axis=1)
        if np.any(row == 0):
            return False
        K, E = K / row[:, None], E / row[:, None]
        if K.shape[1] < n:
            return False
        s = np.linalg.svd(K, compute_uv=False)
    return bool(s[n - 1] > 2.0 * np.linalg.norm(E))


def eigenvalue_allowance(A, rtol: float) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of ``A`` and how far entry errors of relative size ``rtol`` can move them.

    To first order an eigenvalue moves by at most ``kappa_i ||dA||_2`` (``kappa_i = 1 / |y_i^H
    x_i|``, unit left and right eigenvectors); with ``||dA||_2 <= rtol ||A||_2`` the allowance
    is ``rtol ||A||_2 kappa_i``. A verdict on an eigenvalue closer than that to its bound
    (Hurwitz near the imaginary axis, a zero near the origin) is decided by rounding, not by
    the system.

    Parameters
    ----------
    A : array_like, shape (n, n)
    rtol : float
        The relative accuracy of ``A``'s entries (a few ``eps`` for data computed from
        parameters).

    Returns
    -------
    (ndarray of complex, ndarray of float), each shape (n,)
        The eigenvalues and their allowances (``inf`` for a defective eigenvalue).

    Examples
    --------
    >>> import numpy as np
    >>> from adaug.modeling.linear import eigenvalue_allowance
    >>> w, d = eigenvalue_allowance(np.diag([-1.0, -1e-17]), 1e-15)
    >>> bool(abs(w[1].real) < d[1])     # -1e-17 is within the rounding of the data
    True
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    if n == 0:
        return np.zeros(0, dtype=complex), np.zeros(0)
    w, vl, vr = sla.eig(A, left=True, right=True)
    vl = vl / np.linalg.norm(vl, axis=0)
    vr = vr / np.linalg.norm(vr, axis=0)
    dots = np.abs(np.sum(np.conj(vl) * vr, axis=0))
    with np.errstate(divide="ignore"):
        kappa = np.where(dots > 0, 1.0 / dots, np.inf)
    return w, float(rtol) * float(np.linalg.norm(A, 2)) * kappa


@dataclass(frozen=True)
class LinearSystem:
    """A continuous-time state-space system ``dx = A x + B w``, ``y = C x + D w``.

    What :func:`linearize` returns, with named signals; the SISO channels give transfer
    functions, zeros and the relative degree (python-control interop both ways). The arrays
    are stored as read-only float copies; a 1-D ``B``, ``C`` or ``D`` is accepted where the
    shape has a dimension 1.

    Parameters
    ----------
    A : array_like, shape (n, n)
        System matrix (1/s).
    B : array_like, shape (n, k)
        Input matrix; columns: the control input first, then disturbances (as in
        :class:`SymbolicPlant`).
    C : array_like, shape (p, n)
        Output matrix.
    D : array_like, shape (p, k)
        Feedthrough (zero for the paper's strictly proper plants).
    state_names : tuple of str, length n
        Names of the states.
    input_names : tuple of str, length k
        Names of the inputs.
    output_names : tuple of str, length p
        Names of the outputs.

    Raises
    ------
    DimensionError
        When the shapes and the numbers of names disagree, or an entry is not finite.

    Examples
    --------
    A mass-spring-damper ``x'' + 2 x' + 5 x = u`` with position and velocity measured:

    >>> from adaug.modeling import LinearSystem
    >>> msd = LinearSystem(A=[[0, 1], [-5, -2]], B=[[0], [1]], C=[[1, 0], [0, 1]],
    ...                    D=[[0], [0]], state_names=("x", "v"), input_names=("u",),
    ...                    output_names=("x", "v"))
    >>> msd.poles()                     # the roots of s^2 + 2 s + 5
    array([-1.-2.j, -1.+2.j])
    >>> msd.markov_gain(output="x"), msd.markov_gain(output="v")    # (r, C A^(r-1) B)
    ((2, 1.0), (1, 1.0))
    >>> abs(msd.zeros(output="v")) < 1e-9     # v / u = s / (s^2 + 2 s + 5): a zero at 0
    array([ True])
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]

    def __post_init__(self) -> None:
        n = np.asarray(self.A).shape[0] if np.ndim(self.A) == 2 else -1
        k = len(self.input_names)
        p = len(self.output_names)
        if len(self.state_names) != n:
            raise DimensionError(
                f"{len(self.state_names)} state names for an A of shape {np.shape(self.A)}"
            )
        object.__setattr__(self, "A", as_matrix("A", self.A, (n, n), vector_ok=True))
        object.__setattr__(self, "B", as_matrix("B", self.B, (n, k), vector_ok=True))
        object.__setattr__(self, "C", as_matrix("C", self.C, (p, n), vector_ok=True))
        object.__setattr__(self, "D", as_matrix("D", self.D, (p, k), vector_ok=True))

    @property
    def n(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A``, sorted by real part then imaginary part.

        Returns
        -------
        ndarray of complex, shape (n,)
            The poles (1/s).
        """
        return _sorted(np.linalg.eigvals(self.A))

    def _index(self, names: tuple[str, ...], key: int | str, what: str) -> int:
        if isinstance(key, str):
            if key not in names:
                raise ModelError(f"no {what} named {key!r}; the {what}s are {names}")
            return names.index(key)
        if not 0 <= key < len(names):
            raise DimensionError(f"{what} index {key} out of range 0..{len(names) - 1}")
        return key

    def siso(self, input: int | str = 0, output: int | str = 0) -> LinearSystem:
        """The single-input single-output subsystem from ``input`` to ``output``.

        Parameters
        ----------
        input : int or str, default 0
            The input, by index or name.
        output : int or str, default 0
            The output, by index or name.

        Returns
        -------
        LinearSystem
            Same ``A`` and states, one input and one output.

        Raises
        ------
        ModelError
            When a name is unknown.
        DimensionError
            When an index is out of range.
        """
        i = self._index(self.input_names, input, "input")
        o = self._index(self.output_names, output, "output")
        return LinearSystem(self.A, self.B[:, [i]], self.C[[o], :], self.D[[o]][:, [i]],
                            self.state_names, (self.input_names[i],), (self.output_names[o],))

    @classmethod
    def from_control(cls, sys: control.StateSpace) -> LinearSystem:
        """A continuous-time ``control.StateSpace`` (its signal names kept).

        Parameters
        ----------
        sys : control.StateSpace
            A continuous-time system.

        Returns
        -------
        LinearSystem
            The same matrices, with the state, input and output labels of ``sys`` as names.

        Raises
        ------
        DimensionError
            When ``sys`` is not a ``control.StateSpace`` or is discrete-time.
        """
        if not isinstance(sys, control.StateSpace):
            raise DimensionError(f"expected a control.StateSpace; found {type(sys).__name__}")
        if sys.dt not in (None, 0):
            raise DimensionError(f"the system must be continuous-time; found dt = {sys.dt}")
        return cls(np.asarray(sys.A, float), np.asarray(sys.B, float),
                   np.asarray(sys.C, float), np.asarray(sys.D, float),
                   tuple(sys.state_labels), tuple(sys.input_labels), tuple(sys.output_labels))

    def to_plant(self, name: str = "linear", *, units: str = "1") -> SymbolicPlant:
        """The system as a :class:`SymbolicPlant` (numbers, no parameters) to simulate a
        design on, e.g. an identified model of the real plant.

        The first input is the control ``u``, the others are disturbances; every output is
        measured and the first is regulated. ``D`` must be zero (the paper's plants are
        strictly proper).

        Parameters
        ----------
        name : str, default "linear"
            Name of the plant.
        units : str, default "1"
            The unit given to every state, the input and the disturbances (the system carries
            none).

        Returns
        -------
        SymbolicPlant
            Dynamics ``A x + B w`` and outputs ``C x`` with numeric coefficients and no
            parameters; states, input and outputs named as in the system.

        Raises
        ------
        ModelError
            When ``D`` is not zero.
        DimensionError
            When the system has no input or no output.
        """
        if np.any(self.D != 0):
            raise ModelError("to_plant needs D = 0 (a strictly proper plant); this system "
                             "feeds its inputs through to its outputs")
        if not self.input_names or not self.output_names:
            raise DimensionError("to_plant needs at least one input (u) and one output")
        xs = tuple(sp.Symbol(n, real=True) for n in self.state_names)
        ins = [sp.Symbol(n, real=True) for n in self.input_names]
        X, W = sp.Matrix(xs), sp.Matrix(ins)
        dyn = sp.Matrix(self.A.tolist()) * X + sp.Matrix(self.B.tolist()) * W
        outs = tuple((nm, (sp.Matrix([self.C[i].tolist()]) * X)[0])
                     for i, nm in enumerate(self.output_names))
        return SymbolicPlant(name=name, states=xs, state_units=(units,) * self.n,
                             input=ins[0], input_unit=units,
                             dynamics=sp.ImmutableMatrix(dyn), outputs=outs,
                             regulated=self.output_names[0], parameters=ParameterSet.of([]),
                             disturbances=tuple(ins[1:]), disturbance_units=(units,) * (
                                 len(ins) - 1), description="from a LinearSystem")

    def to_control(self) -> control.StateSpace:
        """As a ``control.StateSpace`` with the signal names.

        Returns
        -------
        control.StateSpace
            Continuous time, the same matrices, states, inputs and outputs labelled.
        """
        return control.ss(self.A, self.B, self.C, self.D, states=list(self.state_names),
                          inputs=list(self.input_names), outputs=list(self.output_names))

    def zeros(self, input: int | str = 0, output: int | str = 0) -> np.ndarray:
        """Finite invariant zeros of the SISO channel (generalized eigenvalues of the pencil).

        Parameters
        ----------
        input : int or str, default 0
            The input, by index or name.
        output : int or str, default 0
            The output, by index or name.

        Returns
        -------
        ndarray of complex
            The finite zeros (1/s) of ``[[A, B], [C, D]]`` against ``diag(I, 0)``, sorted;
            at most ``n - r`` of them.

        Raises
        ------
        ModelError, DimensionError
            As :meth:`siso`.
        """
        s = self.siso(input, output)
        n = s.n
        big = np.block([[s.A, s.B], [s.C, s.D]])
        e = np.zeros((n + 1, n + 1))
        e[:n, :n] = np.eye(n)
        w = sla.eigvals(big, e)
        w = w[np.isfinite(w) & (np.abs(w) < 1e12)]
        return _sorted(w)

    def markov_gain(self, input: int | str = 0, output: int | str = 0) -> tuple[int, float]:
        """Relative degree ``r`` and the first non-zero Markov parameter ``C A^(r-1) B``.

        Decided in balanced coordinates (:func:`balanced`; the Markov parameters do not
        change, their scale does) against the scale that bounds their rounding,
        ``|C| |A|^(r-1) |B|`` (element-wise absolute values): ``C A^(r-1) B`` is non-zero above
        ``MARKOV_NONZERO`` times it, zero below ``r n MARKOV_ZERO`` times it; in between the
        verdict is inconclusive.

        Parameters
        ----------
        input : int or str, default 0
            The input, by index or name.
        output : int or str, default 0
            The output, by index or name.

        Returns
        -------
        r : int
            Relative degree of the channel (0 when ``D != 0``).
        gain : float
            ``C A^(r-1) B`` (or ``D``): the high-frequency gain, ``b`` of eq. (3) for a model
            in normal form.

        Raises
        ------
        ModelError
            When every Markov parameter vanishes (the transfer function is zero); or as
            :meth:`siso`.
        RelativeDegreeError
            When a Markov parameter is neither clearly zero nor clearly non-zero.
        """
        s = self.siso(input, output)
        if s.D[0, 0] != 0:
            return 0, float(s.D[0, 0])
        A, B, C = balanced(s.A, s.B, s.C)
        # C A^(r-1) B is compared with |C| |A|^(r-1) |B| (element-wise absolute values), the
        # scale its floating-point rounding is bounded by: exact zeros of the structure stay
        # zero, and no norm bound |A|^(r-1) (loose by 1e9 when one pole dominates |A|) decides
        v, v_abs = B[:, 0], np.abs(B[:, 0])
        n = s.n
        for r in range(1, n + 1):
            g = float(C[0] @ v)
            scale = float(np.abs(C[0]) @ v_abs)
            size = abs(g) / scale if scale > 0 else 0.0
            if size > MARKOV_NONZERO:
                return r, g
            if size > MARKOV_ZERO * r * n:
                raise RelativeDegreeError(
                    f"the relative degree of {s.output_names[0]!r} from {s.input_names[0]!r} "
                    f"is inconclusive: C A^{r - 1} B = {g:.3e} is {size:.1e} of its rounding "
                    f"scale |C| |A|^{r - 1} |B| (balanced coordinates), between rounding and a "
                    f"clear non-zero ({MARKOV_NONZERO:.0e}); give the model in better-scaled "
                    "units or as a transfer function")
            v, v_abs = A @ v, np.abs(A) @ v_abs
        # every Markov parameter looked like rounding; in dense coordinates of a stiff system
        # |C| |A|^k |B| overstates the rounding by many orders, so ask the transfer function
        # itself before calling it zero
        for w in (0.1, 1.0, 10.0, 100.0, 1000.0):
            x = np.linalg.solve(1j * w * np.eye(n) - A, B[:, 0])
            gw = complex(C[0] @ x)
            if abs(gw) > MARKOV_NONZERO * float(np.abs(C[0]) @ np.abs(x)):
                raise RelativeDegreeError(
                    f"the relative degree of {s.output_names[0]!r} from {s.input_names[0]!r} "
                    f"is inconclusive: every Markov parameter C A^k B is below the rounding "
                    f"of these coordinates, but the transfer function is not zero (G({w:g}j) "
                    f"= {gw:.3e}); give the model in coordinates with physical units or as a "
                    "transfer function (LinearNormalForm.from_transfer_function)")
        raise ModelError(
            f"the output {s.output_names[0]!r} does not depend on input {s.input_names[0]!r} "
            "(all Markov parameters vanish): the transfer function is zero"
        )

    def transfer_function(self, input: int | str = 0, output: int | str = 0
                          ) -> control.TransferFunction:
        """SISO transfer function, built from gain, zeros and poles.

        ``G(s) = C A^(r-1) B * prod(s - z_i) / prod(s - p_i)``; this avoids the spurious tiny
        leading numerator coefficients of a direct ``ss2tf``.

        Coefficients that are rounding are set to zero (:func:`strip_rounding`): the
        eigenvalues carry errors of the order of ``eps ||A||``, so an exact integrator's pole
        comes out near ``1e-13`` and leaves a constant like ``-9e-13`` in the denominator,
        which would make the model's companion form look unobservable or an integrator
        unstable. A coefficient is rounding when it is below ``TF_ROUNDING`` times the size
        its rounding can reach, ``n rho e_(k-1)(|lambda|)`` (times the leading coefficient),
        with ``rho`` the size of ``A`` in balanced coordinates and ``e_k`` the elementary
        symmetric functions of the roots' moduli (how much a coefficient moves when every
        root moves by ``rho``).

        Parameters
        ----------
        input : int or str, default 0
            The input, by index or name.
        output : int or str, default 0
            The output, by index or name.

        Returns
        -------
        control.TransferFunction
            Continuous time; the denominator is monic with all ``n`` eigenvalues of ``A`` as
            roots (no pole-zero cancellation is made), rounding-size coefficients zero.

        Raises
        ------
        ModelError, DimensionError
            As :meth:`markov_gain`.

        Examples
        --------
        A two-mass drive measured at the load, ``k / (s^2 (s^2 + w^2))`` with ``w^2 = 7500``
        (no damping): the computed poles at the origin are not exactly zero, the coefficients
        of ``s^3``, ``s`` and ``1`` are; they come out zero.

        >>> import numpy as np
        >>> from adaug.modeling import LinearSystem
        >>> A = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-2500, 2500, 0, 0], [5000, -5000, 0, 0.]])
        >>> sys = LinearSystem(A, [[0], [0], [50], [0]], [[0, 1, 0, 0]], [[0]],
        ...                    ("t_m", "t_l", "w_m", "w_l"), ("u",), ("t_l",))
        >>> G = sys.transfer_function()
        >>> G.num[0][0].tolist(), G.den[0][0].tolist()
        ([250000.0], [1.0, 0.0, 7500.0, 0.0, 0.0])
        """
        r, g = self.markov_gain(input, output)
        z = self.zeros(input, output)
        p = self.poles()
        s = self.siso(input, output)
        Ab, _, _ = balanced(s.A, s.B, s.C)
        rho = float(np.linalg.norm(Ab, 2)) if s.n else 0.0
        num = (strip_rounding(g * np.real(np.poly(z)), z, max(rho, np.abs(z).max()))
               if len(z) else np.array([g]))
        den = strip_rounding(np.real(np.poly(p)), p, rho)
        return control.tf(num, den)


def strip_rounding(coeffs, roots, rho: float) -> np.ndarray:
    """Polynomial coefficients with the rounding-size ones set to zero.

    ``coeffs`` (highest power first) are ``lead prod(s - lambda_i)`` formed from computed
    roots ``lambda_i`` whose errors are at most of the order of ``eps rho``. The coefficient
    of ``s^(n-k)``, ``lead (-1)^k e_k(lambda)``, then moves by up to ``lead n rho
    e_(k-1)(|lambda|)`` times that error factor; it is zero when below ``TF_ROUNDING`` times
    ``lead n rho e_(k-1)(|lambda|)``. The leading coefficient is kept.

    Parameters
    ----------
    coeffs : array_like, shape (n + 1,)
        The coefficients, highest power first (``numpy.poly`` order, times ``lead``).
    roots : array_like, shape (n,)
        The roots they were formed from.
    rho : float
        The scale of the roots' errors (over ``eps``): the size of the matrix they are the
        eigenvalues of, in balanced coordinates, and at least the largest root.

    Returns
    -------
    ndarray, shape (n + 1,)
        A copy with the rounding-size coefficients zero.

    Raises
    ------
    DimensionError
        When ``coeffs`` has not ``len(roots) + 1`` entries.

    Examples
    --------
    ``s (s + 1)`` formed from the computed roots ``-1`` and ``3e-16``:

    >>> import numpy as np
    >>> from adaug.modeling.linear import strip_rounding
    >>> roots = np.array([-1.0, 3e-16])
    >>> strip_rounding(np.poly(roots), roots, 1.0)
    array([1., 1., 0.])
    """
    c = np.array(coeffs, dtype=float).reshape(-1)
    w = np.asarray(roots, dtype=complex).reshape(-1)
    n = w.size
    if c.size != n + 1:
        raise DimensionError(f"{c.size} coefficients for {n} roots; expected {n + 1}")
    if n == 0:
        return c
    rho = max(float(rho), float(np.abs(w).max()), np.finfo(float).tiny)
    e_abs = np.real(np.poly(-np.abs(w)))  # e_k(|lambda|), k = 0..n
    lead = abs(c[0])
    for k in range(1, n + 1):
        if abs(c[k]) <= TF_ROUNDING * lead * n * rho * e_abs[k - 1]:
            c[k] = 0.0
    return c


def _sorted(w: np.ndarray) -> np.ndarray:
    w = np.asarray(w, dtype=complex)
    return w[np.lexsort((w.imag, np.round(w.real, 12)))]


def linearize(plant: SymbolicPlant, x0=None, u0: float = 0.0, d0=None, *,
              check_equilibrium: bool = True) -> LinearSystem:
    """Jacobian linearisation of a plant about an equilibrium.

    ``A = df/dx``, ``B = df/d(u, d)``, ``C = dh/dx`` at ``(x0, u0, d0)`` with the parameter
    values substituted, and ``D = 0``; the linear plant from which a model (3) can be made
    (:meth:`LinearNormalForm.from_statespace`, or via :meth:`LinearSystem.transfer_function`
    and :func:`rigid_body_model`).

    Parameters
    ----------
    plant : SymbolicPlant
        The plant.
    x0 : array_like, shape (n,), optional
        Equilibrium state (state units); default the origin.
    u0 : float, default 0.0
        Equilibrium input.
    d0 : array_like, shape (n_d,), optional
        Disturbance value; default zero.
    check_equilibrium : bool, default True
        Refuse a point that is not an equilibrium, ``f(x0, u0, 0) != 0``
        (:meth:`SymbolicPlant.check_equilibrium`); False linearises anywhere.

    Returns
    -------
    LinearSystem
        Inputs ``(u, d...)``, outputs the plant's measured outputs, states the plant's.

    Raises
    ------
    DimensionError
        When ``x0`` has the wrong shape.
    ModelError
        When ``check_equilibrium`` and ``(x0, u0)`` is not an equilibrium.

    Examples
    --------
    A mass-spring-damper ``m x'' + c x' + k x = u`` with ``m = 1``, ``c = 2``, ``k = 5``
    has the transfer function ``1 / (m s^2 + c s + k) = 1 / (s^2 + 2 s + 5)``:

    >>> import numpy as np
    >>> import sympy as sp
    >>> from adaug.modeling import Parameter, ParameterSet, from_mechanical, linearize
    >>> x, v, a, u = sp.symbols("x v a u")
    >>> m, c, k = sp.symbols("m c k", positive=True)
    >>> par = ParameterSet.of([Parameter(m, 1.0, "kg", "assumed"),
    ...                        Parameter(c, 2.0, "N*s/m", "assumed"),
    ...                        Parameter(k, 5.0, "N/m", "assumed")])
    >>> plant = from_mechanical("msd", q=(x,), qd=(v,), qdd=(a,),
    ...                         equations=[m * a + c * v + k * x - u], input=u,
    ...                         input_unit="N", q_units=("m",), outputs=[("x", x)],
    ...                         regulated="x", parameters=par)
    >>> lin = linearize(plant)
    >>> lin.A, lin.B
    (array([[ 0.,  1.],
           [-5., -2.]]), array([[0.],
           [1.]]))
    >>> G = lin.transfer_function()
    >>> G.num[0][0], G.den[0][0]
    (array([1.]), array([1., 2., 5.]))
    """
    x0 = np.zeros(plant.n) if x0 is None else np.asarray(x0, dtype=float)
    if x0.shape != (plant.n,):
        raise DimensionError(f"x0 must have shape ({plant.n},), got {x0.shape}")
    nd = len(plant.disturbances)
    d0 = np.zeros(nd) if d0 is None else np.asarray(d0, dtype=float)
    if check_equilibrium:
        plant.check_equilibrium(x0, u0)
    f = plant.subs_values(plant.dynamics)
    ins = [plant.input, *plant.disturbances]
    point = dict(zip(plant.states, x0, strict=True))
    point.update({plant.input: u0, **dict(zip(plant.disturbances, d0, strict=True))})
    point = {k: sp.Float(v) for k, v in point.items()}
    X = sp.Matrix(plant.states)
    ys = sp.Matrix([plant.subs_values(e) for _, e in plant.outputs])

    def ev(m):
        return np.array(m.xreplace(point).evalf(), dtype=float)

    return LinearSystem(
        A=ev(f.jacobian(X)), B=ev(f.jacobian(sp.Matrix(ins))), C=ev(ys.jacobian(X)),
        D=np.zeros((len(plant.outputs), len(ins))),
        state_names=tuple(map(str, plant.states)), input_names=tuple(map(str, ins)),
        output_names=plant.output_names,
    )


def symbolic_linearization(plant: SymbolicPlant, x0=None, u0: float = 0.0, *,
                           name: str | None = None) -> SymbolicPlant:
    """The Jacobian linearisation as a :class:`SymbolicPlant`, parameters kept symbolic.

    ``dx = A(p) (x - x0) + B(p) (w - w0)`` with the same states, input, disturbances and
    outputs (outputs linearised too). Use it to derive a linear plant model (eq. (3)) from the
    physics, so that its coefficients stay expressions of the parameters.

    Parameters
    ----------
    plant : SymbolicPlant
        The plant.
    x0 : array_like, shape (n,), optional
        The point to linearise about (state units); default the origin. It is not checked to
        be an equilibrium.
    u0 : float, default 0.0
        The input there (disturbances are taken at zero).
    name : str, optional
        Name of the result; default ``"<plant name>-linear"``.

    Returns
    -------
    SymbolicPlant
        The linearisation, with the plant's parameters (symbolic) and without its
        :class:`MechanicalStructure`.
    """
    x0 = np.zeros(plant.n) if x0 is None else np.asarray(x0, dtype=float)
    X = sp.Matrix(plant.states)
    ins = sp.Matrix([plant.input, *plant.disturbances])
    point = {**{s: sp.nsimplify(v) for s, v in zip(plant.states, x0, strict=True)},
             plant.input: sp.nsimplify(u0), **{d: 0 for d in plant.disturbances}}
    f = plant.dynamics
    A = f.jacobian(X).xreplace(point).applyfunc(tidy)
    B = f.jacobian(ins).xreplace(point).applyfunc(tidy)
    dx = X - sp.Matrix([point[s] for s in plant.states])
    dw = ins - sp.Matrix([point[s] for s in ins])
    dyn = (A * dx + B * dw).applyfunc(sp.expand)
    outs = []
    for k, e in plant.outputs:
        c = sp.Matrix([e]).jacobian(X).xreplace(point)
        outs.append((k, sp.expand((c * dx)[0] + sp.sympify(e).xreplace(point))))
    return SymbolicPlant(
        name=name or f"{plant.name}-linear", states=plant.states, state_units=plant.state_units,
        input=plant.input, input_unit=plant.input_unit, dynamics=dyn, outputs=tuple(outs),
        regulated=plant.regulated, parameters=plant.parameters,
        disturbances=plant.disturbances, disturbance_units=plant.disturbance_units,
        description=f"linearisation of {plant.name} about x0={x0.tolist()}, u0={u0}",
    )
