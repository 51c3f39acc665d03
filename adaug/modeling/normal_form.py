"""Normal form (eq. (1)): the coordinates ``(xi, z)``, internal and zero dynamics.

``xi = (y, y', ..., y^(r-1))`` follows from the Lie derivatives. The internal coordinates ``z``
must complete ``xi`` to a change of coordinates and make ``z'`` independent of ``u``
(``L_g z = 0``). They are constructed where a construction exists:

* state variables whose derivative does not involve ``u``;
* linear functions ``w^T x`` with ``w`` orthogonal to a constant input direction ``df/du``;
* for mechanical plants ``M(q) q'' = rhs``, the momenta ``b_perp^T M(q) q'`` conjugate to the
  unactuated directions (``b_perp^T B = 0``): ``L_g`` of those is ``b_perp^T M M^-1 B = 0``.

Otherwise the user passes ``z`` (as the paper does for the pendulum, eq. (43)), and it is
verified: ``z'`` must not depend on ``u`` and the Jacobian of ``(xi, z)`` must be non-singular.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from adaug.errors import DimensionError, NormalFormError
from adaug.modeling.linear import eigenvalue_allowance
from adaug.modeling.plant import SymbolicPlant
from adaug.modeling.relative_degree import RelativeDegree, relative_degree, time_derivative
from adaug.modeling.symbolic import MAX_OPS, is_identically_zero, tidy


def _numeric_jacobian(plant: SymbolicPlant, maps: Sequence[sp.Expr]):
    X = sp.Matrix(plant.states)
    J = sp.Matrix([plant.subs_values(m) for m in maps]).jacobian(X)
    return sp.lambdify(list(plant.states), J, modules="numpy")


def _probe_points(plant: SymbolicPlant, x0: np.ndarray, count: int = 3, seed: int = 1,
                  region: Mapping[str, tuple[float, float]] | None = None):
    """``x0`` and ``count`` random points near it; with ``region``, points of the region.

    Near ``x0``: ``x0 + U(-0.5, 0.5)`` in every state. With ``region`` (by state name), a
    state it names is drawn uniformly from its interval (and ``x0`` is kept only if it lies
    inside), so that maps valid on the region only (one branch of an inverse) are judged
    where they are meant to hold; a state it does not name is drawn near ``x0`` as before.
    """
    rng = np.random.default_rng(seed)
    if not region:
        return [x0] + [x0 + rng.uniform(-0.5, 0.5, plant.n) for _ in range(count)]
    names = [str(s) for s in plant.states]
    box = [tuple(float(v) for v in region[nm]) if nm in region else None for nm in names]
    inside = all(b is None or b[0] <= x <= b[1] for b, x in zip(box, x0, strict=True))
    pts = [x0] if inside else []
    while len(pts) < count + 1:
        pts.append(np.array([rng.uniform(*b) if b is not None else x + rng.uniform(-0.5, 0.5)
                             for b, x in zip(box, x0, strict=True)]))
    return pts


def _region_of(plant: SymbolicPlant, region) -> dict[str, tuple[float, float]] | None:
    """``region`` restricted to the plant's states (``u`` and others dropped), checked."""
    if region is None:
        return None
    names = {str(s) for s in plant.states}
    out = {}
    for k, v in dict(region).items():
        if k not in names:
            continue
        lo, hi = (float(t) for t in v)
        if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
            raise NormalFormError(f"region[{k!r}] = {v!r} is not an interval (lo, hi) of finite "
                                  "numbers with lo <= hi")
        out[k] = (lo, hi)
    return out or None


def _rank(mat: np.ndarray) -> int:
    s = np.linalg.svd(np.asarray(mat, dtype=float), compute_uv=False)
    return int(np.sum(s > 1e-9 * max(1.0, s[0])))


EPS = float(np.finfo(float).eps)


def _sym_number(v: float) -> sp.Expr:
    """A float as SymPy sees it best: an exact integer when it is one, else a Float."""
    return sp.Integer(int(v)) if float(v).is_integer() else sp.Float(v)


def _sym_matrix(M: np.ndarray) -> sp.Matrix:
    return sp.Matrix([[_sym_number(v) for v in row] for row in np.asarray(M, dtype=float)])


def _lg_free(plant: SymbolicPlant, phi: sp.Expr) -> bool:
    return is_identically_zero(sp.diff(time_derivative(plant, phi), plant.input))


def construct_internal_coordinates(plant: SymbolicPlant, rd: RelativeDegree | None = None,
                                   x0=None) -> tuple[sp.Expr, ...]:
    """Construct ``n - r`` internal coordinates with ``L_g z = 0`` (see module docstring).

    Candidates are tried in order (the states, then linear functions orthogonal to a constant
    input direction, then the conjugate momenta of a mechanical plant); one is kept when its
    derivative is free of ``u`` and it keeps the Jacobian of ``(xi, z)`` of full rank at
    ``x0`` and three nearby points.

    Parameters
    ----------
    plant : SymbolicPlant
        The plant.
    rd : RelativeDegree, optional
        Its relative degree for the output of interest; default that of the regulated output
        (computed).
    x0 : array_like, shape (n,), optional
        The operating point about which the rank is checked; default the origin.

    Returns
    -------
    tuple of sympy.Expr, length n - r
        The internal coordinates ``z`` as functions of the states (empty when ``r = n``).

    Raises
    ------
    NormalFormError
        When the constructions above do not give ``n - r`` independent coordinates; pass
        ``z=...`` to :func:`normal_form` then.
    """
    rd = relative_degree(plant) if rd is None else rd
    x0 = np.zeros(plant.n) if x0 is None else np.asarray(x0, dtype=float)
    need = plant.n - rd.r
    if need == 0:
        return ()
    candidates: list[sp.Expr] = [s for s in plant.states]
    g = plant.dynamics.diff(plant.input)
    gnum = plant.subs_values(g)
    if not (gnum.free_symbols - {plant.input}):  # constant input direction
        w = sp.Matrix(gnum.T).nullspace()
        candidates += [sp.nsimplify((v.T * sp.Matrix(plant.states))[0]) for v in w]
    mech = plant.mechanical
    if mech is not None:
        B = mech.input_vector
        if not (plant.subs_values(B).free_symbols - {plant.input}):
            for v in sp.Matrix(B.T).nullspace():
                candidates.append(sp.expand((v.T * mech.mass_matrix * sp.Matrix(mech.qd))[0]))
    chosen: list[sp.Expr] = []
    points = _probe_points(plant, x0)
    base = list(rd.derivatives)
    for c in candidates:
        trial = base + chosen + [c]
        jac = _numeric_jacobian(plant, trial)
        if all(_rank(jac(*p)) == len(trial) for p in points) and _lg_free(plant, c):
            chosen.append(c)
            if len(chosen) == need:
                return tuple(chosen)
    raise NormalFormError(
        f"plant {plant.name!r}: could construct only {len(chosen)} of the {need} internal "
        f"coordinates with L_g z = 0 ({chosen}); the input direction is not constant. Pass "
        "z=[...] to normal_form (functions of the states whose derivatives do not involve u)"
    )


def _solve_inverse(plant: SymbolicPlant, new_syms: Sequence[sp.Symbol],
                   maps: Sequence[sp.Expr]) -> list[tuple[sp.Expr, ...]]:
    """Solve ``new = maps(x)`` for ``x``: first by a triangular sweep of equations linear in
    one remaining unknown, then by ``sympy.solve`` on whatever is left.

    Returns every branch SymPy finds (a list of ``x(xi, z)``, one tuple per branch), an empty
    list when it finds none; :func:`normal_form` keeps the branch that inverts the map on the
    points it probes.
    """
    eqs = [sp.sympify(m) - s for m, s in zip(maps, new_syms, strict=True)]
    known: dict[sp.Symbol, sp.Expr] = {}
    unknown = set(plant.states)
    progress = True
    while unknown and progress:
        progress = False
        for i, e in enumerate(eqs):
            if e is None:
                continue
            e2 = e.xreplace(known) if known else e
            todo = e2.free_symbols & unknown
            if len(todo) != 1:
                continue
            (v,) = todo
            if sp.diff(e2, v, 2) != 0:
                continue
            a = sp.diff(e2, v)
            sol = tidy(-(e2 - a * v).subs(v, 0) / a)
            known = {k: val.xreplace({v: sol}) for k, val in known.items()}
            known[v] = sol
            unknown.discard(v)
            eqs[i] = None
            progress = True
    branches = [known]
    if unknown:
        rest = [e.xreplace(known) for e in eqs if e is not None]
        try:
            sols = sp.solve(rest, sorted(unknown, key=str), dict=True)
        except (NotImplementedError, ValueError):
            return []
        branches = [{k: v.xreplace(sol) for k, v in known.items()} | sol for sol in sols]
    return [tuple(tidy(b[s]) for s in plant.states) for b in branches
            if set(b) == set(plant.states)]


@dataclass(frozen=True)
class NormalForm:
    """The normal form (1) of a plant about an operating point.

    Made by :func:`normal_form`: the coordinates ``xi = (y, y', ..., y^(r-1))`` and ``z``,
    the maps between them and the states ``x``, and the dynamics in the new coordinates,
    ``z' = f_o(z, xi)`` and ``xi_r' = h_o(z, xi, u)``. Expressions keep the parameters
    symbolic; the numeric methods substitute their values.

    Parameters
    ----------
    plant : SymbolicPlant
        The plant in its original coordinates.
    rd : RelativeDegree
        The relative degree of the output the normal form is built for.
    xi_symbols : tuple of sympy.Symbol, length r
        New coordinates ``xi`` (``xi_1 = y``).
    z_symbols : tuple of sympy.Symbol, length n - r
        Internal coordinates ``z``.
    xi_map : tuple of sympy.Expr, length r
        ``xi(x)``: the output and its first ``r - 1`` derivatives.
    z_map : tuple of sympy.Expr, length n - r
        ``z(x)``.
    inverse : tuple of sympy.Expr, length n
        ``x(xi, z)``.
    internal : sympy.ImmutableMatrix, shape (n - r, 1)
        ``z' = f_o(z, xi)`` (first line of eq. (1)); free of ``u``.
    h : sympy.Expr
        ``xi_r' = h_o(z, xi, u)``.
    jacobian_det : sympy.Expr
        ``det d(xi, z)/dx``; the map is a local diffeomorphism where it is non-zero.
    """

    plant: SymbolicPlant
    rd: RelativeDegree
    xi_symbols: tuple[sp.Symbol, ...]
    z_symbols: tuple[sp.Symbol, ...]
    xi_map: tuple[sp.Expr, ...]
    z_map: tuple[sp.Expr, ...]
    inverse: tuple[sp.Expr, ...]
    internal: sp.ImmutableMatrix
    h: sp.Expr
    jacobian_det: sp.Expr

    @property
    def r(self) -> int:
        """Relative degree ``r`` of the output (the length of ``xi``)."""
        return self.rd.r

    @property
    def coordinates(self) -> tuple[sp.Symbol, ...]:
        """``(xi..., z...)``."""
        return self.xi_symbols + self.z_symbols

    @property
    def zero_dynamics(self) -> sp.ImmutableMatrix:
        """``z' = f_o(z, 0)``: the internal dynamics with the output held at zero."""
        return sp.ImmutableMatrix(self.internal.xreplace({s: 0 for s in self.xi_symbols}))

    def zero_dynamics_jacobian(self, z0=None) -> np.ndarray:
        """Jacobian of the zero dynamics at ``z0``, with the parameter values.

        Parameters
        ----------
        z0 : array_like, shape (n - r,), optional
            The point of the internal coordinates; default the origin.

        Returns
        -------
        ndarray, shape (n - r, n - r)
            ``d f_o(z, 0) / dz`` at ``z0`` (1/s); empty (0, 0) when ``r = n``.
        """
        if not self.z_symbols:
            return np.zeros((0, 0))
        z0 = np.zeros(len(self.z_symbols)) if z0 is None else np.asarray(z0, dtype=float)
        J = self.plant.subs_values(self.zero_dynamics.jacobian(sp.Matrix(self.z_symbols)))
        pt = {s: sp.Float(v) for s, v in zip(self.z_symbols, z0, strict=True)}
        return np.array(J.xreplace(pt).evalf(), dtype=float)

    def zero_dynamics_eigenvalues(self, z0=None) -> np.ndarray:
        """Eigenvalues of the linearised zero dynamics, sorted.

        For a plant that is linear they are the zeros of its transfer function (the
        eigenvalues the paper lists after eqs. (29) and (37), and finds positive in (44)).

        Parameters
        ----------
        z0 : array_like, shape (n - r,), optional
            The point to linearise at; default the origin.

        Returns
        -------
        ndarray of complex, shape (n - r,)
            Eigenvalues of :meth:`zero_dynamics_jacobian` (1/s), sorted by real part, then
            imaginary part.
        """
        J = self.zero_dynamics_jacobian(z0)
        w = np.linalg.eigvals(J) if J.size else np.zeros(0, dtype=complex)
        return w[np.lexsort((w.imag, np.round(w.real, 12)))]

    def is_minimum_phase(self, z0=None, *, margin: float = 0.0) -> bool:
        """Whether the linearised zero dynamics are exponentially stable (minimum phase).

        Parameters
        ----------
        z0 : array_like, shape (n - r,), optional
            The point to linearise at; default the origin.
        margin : float, default 0.0
            Required decay rate (1/s).

        Returns
        -------
        bool
            True when every zero-dynamics eigenvalue has real part < ``-margin`` by more than
            rounding can move it (entries accurate to ``16 eps`` per state,
            :func:`~adaug.modeling.linear.eigenvalue_allowance`: an integrator computed as
            ``-1e-17`` is not minimum phase); also True when there are no zero dynamics.
        """
        J = self.zero_dynamics_jacobian(z0)
        if J.size == 0:
            return True
        w, allow = eigenvalue_allowance(J, 16 * EPS * J.shape[0])
        return bool(np.all(w.real < -margin - allow))

    def check_region(self, bounds: dict[str, tuple[float, float]], *, samples: int = 2000,
                     seed: int = 0) -> tuple[float, float]:
        """Sampled range of ``det d(xi, z)/dx`` over a box of states; raise if it can vanish.

        A sign change or a zero means the map is not a diffeomorphism on the region. Sampling
        is evidence, not proof.

        Parameters
        ----------
        bounds : dict of str to (float, float)
            ``(lo, hi)`` by state name, in the state units; states not named are held at 0.
        samples : int, default 2000
            Number of uniform random points in the box.
        seed : int, default 0
            Seed of the random generator.

        Returns
        -------
        lo, hi : float
            Smallest and largest sampled determinant, both of one sign.

        Raises
        ------
        NormalFormError
            When ``bounds`` names an unknown state, or the sampled determinant takes both
            signs or (numerically) zero.
        """
        names = [str(s) for s in self.plant.states]
        unknown = sorted(set(bounds) - set(names))
        if unknown:
            raise NormalFormError(f"bounds name unknown states {unknown}; states are {names}")
        fn = sp.lambdify(list(self.plant.states), self.plant.subs_values(self.jacobian_det),
                         "numpy")
        rng = np.random.default_rng(seed)
        cols = [rng.uniform(*bounds.get(nm, (0.0, 0.0)), samples) for nm in names]
        det = np.broadcast_to(np.asarray(fn(*cols), dtype=float), (samples,))
        lo, hi = float(det.min()), float(det.max())
        scale = max(abs(lo), abs(hi))
        if not (lo > 1e-12 * scale or hi < -1e-12 * scale) or scale == 0:
            raise NormalFormError(
                f"the coordinate map of {self.plant.name!r} is not a diffeomorphism on "
                f"{dict(bounds)}: det d(xi, z)/dx = {self.jacobian_det} ranges over "
                f"[{lo:.3g}, {hi:.3g}]; shrink the region or choose other internal coordinates"
            )
        return lo, hi

    def with_internal_coordinates(self, W, V, z_names: Sequence[str] | None = None
                                  ) -> NormalForm:
        """The same normal form in the internal coordinates ``z~ = W xi + V z``.

        A linear change of the internal coordinates (``xi`` are the output's derivatives and
        stay): the form of the plant in which its internal coordinates are those of a linear
        model (:func:`~adaug.modeling.uncertainties` pairs them so). ``z~'`` stays free of
        ``u`` because ``W`` has no ``xi_r`` column: ``z~' = W_(:, :r-1) (xi_2, ..., xi_r) +
        V f_o``.

        Parameters
        ----------
        W : array_like, shape (n - r, r)
            Weights of ``xi``; its last column (``xi_r``, whose derivative involves ``u``) must
            be zero.
        V : array_like, shape (n - r, n - r)
            Weights of ``z``; invertible.
        z_names : sequence of str, length n - r, optional
            Names of the new coordinates; default those of ``z``.

        Returns
        -------
        NormalForm
            ``z_map``, ``inverse``, ``internal``, ``h`` and ``jacobian_det`` (times
            ``det V``) in the new coordinates; ``self`` when there are no internal coordinates.

        Raises
        ------
        NormalFormError
            When ``V`` is singular (to working precision) or ``W`` has a non-zero last column.
        DimensionError
            When the shapes or the number of names disagree, or a name is one of ``xi``.
        """
        r, q = self.r, len(self.z_symbols)
        if q == 0:
            return self
        W = np.asarray(W, dtype=float)
        V = np.asarray(V, dtype=float)
        if W.shape != (q, r) or V.shape != (q, q):
            raise DimensionError(f"W must have shape ({q}, {r}) and V ({q}, {q}); found "
                                 f"{W.shape} and {V.shape}")
        if np.any(W[:, r - 1] != 0):
            raise NormalFormError(
                f"W has a non-zero xi_{r} column {W[:, r - 1]}: the new coordinates' "
                f"derivative would involve the input through xi_{r}' = h_o; set it to zero")
        sv = np.linalg.svd(V, compute_uv=False)
        if not sv[-1] > 1e3 * q * EPS * sv[0]:
            raise NormalFormError(f"V is singular (singular values {sv}): z~ = W xi + V z is "
                                  "not a change of the internal coordinates")
        names = [str(s) for s in self.z_symbols] if z_names is None else list(z_names)
        if len(names) != q or set(names) & {str(s) for s in self.xi_symbols}:
            raise DimensionError(f"z_names must be {q} names other than the xi's; found "
                                 f"{names}")
        new = sp.Matrix([sp.Symbol(nm, real=True) for nm in names])
        xi = sp.Matrix(self.xi_symbols)
        Ws, Vs, Vis = (_sym_matrix(M) for M in (W, V, np.linalg.inv(V)))
        old = Vis * (new - Ws * xi)
        sub = dict(zip(self.z_symbols, old, strict=True))

        def post(e):
            return tidy(sp.expand(e), max_ops=MAX_OPS)

        xi_rates = sp.Matrix(list(self.xi_symbols[1:]) + [0])  # xi_j' = xi_(j+1); W[:, -1] = 0
        internal = Ws * xi_rates + Vs * self.internal.xreplace(sub)
        z_map = Ws * sp.Matrix(self.xi_map) + Vs * sp.Matrix(self.z_map)
        return NormalForm(
            plant=self.plant, rd=self.rd, xi_symbols=self.xi_symbols,
            z_symbols=tuple(new), xi_map=self.xi_map, z_map=tuple(post(e) for e in z_map),
            inverse=tuple(post(e.xreplace(sub)) for e in self.inverse),
            internal=sp.ImmutableMatrix([post(e) for e in internal]),
            h=post(self.h.xreplace(sub)),
            jacobian_det=self.jacobian_det * _sym_number(float(np.linalg.det(V))))

    # numeric maps -------------------------------------------------------------------------
    def to_normal(self, x) -> np.ndarray:
        """Map a state to the normal coordinates, ``x -> (xi, z)``.

        Parameters
        ----------
        x : array_like, shape (n,)
            The plant state, in the state units.

        Returns
        -------
        ndarray, shape (n,)
            ``(xi_1, ..., xi_r, z_1, ..., z_(n-r))`` with the parameter values.
        """
        fn = sp.lambdify(list(self.plant.states),
                         [self.plant.subs_values(m) for m in self.xi_map + self.z_map], "numpy")
        return np.array(fn(*np.asarray(x, dtype=float)), dtype=float)

    def from_normal(self, coords) -> np.ndarray:
        """Map normal coordinates back to the state, ``(xi, z) -> x``.

        Parameters
        ----------
        coords : array_like, shape (n,)
            ``(xi_1, ..., xi_r, z_1, ..., z_(n-r))``.

        Returns
        -------
        ndarray, shape (n,)
            The plant state ``x`` (the inverse map, with the parameter values).
        """
        fn = sp.lambdify(list(self.coordinates), [self.plant.subs_values(e) for e in self.inverse],
                         "numpy")
        return np.array(fn(*np.asarray(coords, dtype=float)), dtype=float)


def normal_form(plant: SymbolicPlant, z: Sequence[sp.Expr] | None = None, *,
                z_names: Sequence[str] | None = None, inverse: Sequence[sp.Expr] | None = None,
                branch: int | None = None, region: Mapping[str, tuple[float, float]] | None = None,
                output: str | None = None, x0=None, simplify: bool = True) -> NormalForm:
    """Transform a plant to the normal form (1).

    ``xi`` are the output and its derivatives up to ``y^(r-1)``; the internal coordinates
    ``z`` are given or constructed (:func:`construct_internal_coordinates`). The map
    ``x -> (xi, z)`` is checked to be a change of coordinates (full-rank Jacobian at ``x0``
    and three nearby points, or at points of ``region`` when given) with ``z'`` free of
    ``u``, inverted, and the inverse verified by composition at sample points (of
    ``region`` when given). When SymPy finds several inverses (branches, e.g. ``asin`` and
    ``pi - asin``), the one that inverts the map at those points is kept; ``branch`` chooses
    one instead. Arguments not given are taken from the plant's
    :attr:`~SymbolicPlant.coordinate_hints` (:meth:`SymbolicPlant.with_normal_form`) when
    ``output`` is the regulated one.

    Parameters
    ----------
    plant : SymbolicPlant
        The plant.
    z : sequence of sympy.Expr, length n - r, optional
        Internal coordinates as functions of the states; constructed when omitted.
    z_names : sequence of str, length n - r, optional
        Names of the internal coordinate symbols; default ``z1, z2, ...``.
    inverse : sequence of sympy.Expr, length n, optional
        ``x(xi, z)`` when SymPy cannot invert the map, in the symbols ``xi1, ...`` and
        ``z_names``; it is verified by composition (on ``region`` when given), so it needs to
        hold there only (one branch, no ``Abs``).
    branch : int, optional
        Index (0-based) of the inverse to use when SymPy finds several; default the one that
        inverts the map at the probe points.
    region : mapping of str to (lo, hi), optional
        Where the map is meant to be a change of coordinates, by state name (other keys, such
        as ``u``, are ignored): the rank and the inverse are checked at ``x0`` (when inside)
        and random points of it instead of near ``x0``.
    output : str, optional
        The output; default (None) the regulated one.
    x0 : array_like, shape (n,), optional
        The operating point (state units); default the origin.
    simplify : bool, default True
        Cancel common factors in the transformed dynamics (skipped for very large
        expressions); False keeps them as substituted.

    Returns
    -------
    NormalForm
        The coordinates, the maps both ways and the dynamics ``z' = f_o(z, xi)``,
        ``xi_r' = h_o(z, xi, u)``.

    Raises
    ------
    RelativeDegreeError
        When the relative degree of the output is not defined at ``x0``.
    NormalFormError
        When ``z`` has the wrong length, ``z'`` depends on ``u``, the Jacobian is singular, the
        internal coordinates cannot be constructed, the inverse cannot be found, does not
        invert the map, or ``branch`` is out of range or inverts it nowhere on the probe
        points; when ``region`` is not a set of intervals.
    DimensionError
        When ``z_names`` has the wrong length.

    Examples
    --------
    A two-mass drive measured at the motor (``r = 2``) with a damped shaft
    ``k_s (theta_m - theta_l) + c_s (omega_m - omega_l)``. The internal coordinates
    constructed are the load's angle and speed; with the motor held at rest they obey
    ``J_l theta_l'' + c_s theta_l' + k_s theta_l = 0``, so the zero-dynamics eigenvalues are
    the roots of ``J_l s^2 + c_s s + k_s = s^2 + 2 s + 5``: ``-1 +- 2i``.

    >>> import numpy as np
    >>> import sympy as sp
    >>> from adaug.modeling import Parameter, ParameterSet, from_mechanical, normal_form
    >>> tm, tl, wm, wl, am, al, u = sp.symbols("theta_m theta_l omega_m omega_l a_m a_l u")
    >>> J_m, J_l, k_s, c_s = sp.symbols("J_m J_l k_s c_s", positive=True)
    >>> par = ParameterSet.of([Parameter(J_m, 2.0, "kg*m^2", "assumed"),
    ...                        Parameter(J_l, 1.0, "kg*m^2", "assumed"),
    ...                        Parameter(k_s, 5.0, "N*m/rad", "assumed"),
    ...                        Parameter(c_s, 2.0, "N*m*s/rad", "assumed")])
    >>> shaft = k_s * (tm - tl) + c_s * (wm - wl)
    >>> drive = from_mechanical(
    ...     "two-mass", q=(tm, tl), qd=(wm, wl), qdd=(am, al), input=u, input_unit="N*m",
    ...     equations=[J_m * am + shaft - u, J_l * al - shaft], q_units=("rad", "rad"),
    ...     outputs=[("motor", tm)], regulated="motor", parameters=par)
    >>> nf = normal_form(drive)
    >>> nf.r, nf.xi_map, nf.z_map
    (2, (theta_m, omega_m), (theta_l, omega_l))
    >>> np.round(nf.zero_dynamics_eigenvalues(), 6)
    array([-1.-2.j, -1.+2.j])
    >>> nf.is_minimum_phase()
    True

    A pendulum whose bob is measured horizontally, ``y = L sin(theta)``: SymPy finds two
    inverses, ``theta = asin(y / L)`` and ``pi - asin(y / L)``; the first is the one that
    inverts the map about ``theta = 0``:

    >>> th, om, al, tau = sp.symbols("theta omega alpha tau")
    >>> L, g = sp.symbols("L g", positive=True)
    >>> bob = from_mechanical(
    ...     "bob", q=(th,), qd=(om,), qdd=(al,), input=tau, input_unit="N*m",
    ...     equations=[L**2 * al + g * L * sp.sin(th) - tau], q_units=("rad",),
    ...     outputs=[("x", L * sp.sin(th))], regulated="x",
    ...     parameters=ParameterSet.of([Parameter(L, 0.5, "m", "assumed"),
    ...                                 Parameter(g, 9.81, "m/s^2", "assumed")]))
    >>> normal_form(bob).inverse[0]
    asin(xi1/L)

    A hand-written inverse needs to hold only where the plant operates: this one (``cos``
    written as a square root, so ``|theta| < pi/2``) is refused about ``theta = 1.3`` with
    the default probes (up to 0.5 rad away), and accepted on the region it is meant for.

    >>> hand = [sp.asin(sp.Symbol("xi1", real=True) / L),
    ...         sp.Symbol("xi2", real=True) / sp.sqrt(L**2 - sp.Symbol("xi1", real=True)**2)]
    >>> normal_form(bob, inverse=hand, x0=[1.3, 0.0])
    Traceback (most recent call last):
    ...
    adaug.errors.NormalFormError: plant 'bob': the inverse map does not invert x -> (xi, z) ...
    >>> nf = normal_form(bob, inverse=hand, x0=[1.3, 0.0],
    ...                  region={"theta": (1.0, 1.5), "omega": (-2, 2), "tau": (-5, 5)})
    >>> nf.r, len(nf.z_symbols)
    (2, 0)
    """
    x0 = np.zeros(plant.n) if x0 is None else np.asarray(x0, dtype=float)
    rd = relative_degree(plant, output, x0=x0)
    hints = plant.coordinate_hints
    if hints is not None and (output is None or output == plant.regulated):
        given = hints.as_kwargs()
        z = given.get("z") if z is None else z
        z_names = given.get("z_names") if z_names is None else z_names
        if inverse is None and branch is None:
            inverse, branch = given.get("inverse"), given.get("branch")
        region = given.get("region") if region is None else region
    region = _region_of(plant, region)
    need = plant.n - rd.r
    if z is None:
        z = construct_internal_coordinates(plant, rd, x0)
    z = tuple(sp.sympify(e) for e in z)
    if len(z) != need:
        raise NormalFormError(
            f"plant {plant.name!r} has n = {plant.n} states and relative degree r = {rd.r}, so "
            f"the normal form needs n - r = {need} internal coordinates; got {len(z)}"
        )
    for j, zj in enumerate(z):
        if not _lg_free(plant, zj):
            raise NormalFormError(
                f"internal coordinate z{j + 1} = {zj} has a derivative that depends on the input "
                f"{plant.input} (L_g z != 0), so z' would not be free of u as eq. (1) requires; "
                "choose coordinates whose derivatives do not involve u"
            )
    names = [f"z{j + 1}" for j in range(need)] if z_names is None else list(z_names)
    if len(names) != need:
        raise DimensionError(f"z_names has {len(names)} names for {need} internal coordinates")
    xi_syms = tuple(sp.Symbol(f"xi{i + 1}", real=True) for i in range(rd.r))
    z_syms = tuple(sp.Symbol(nm, real=True) for nm in names)
    maps = list(rd.derivatives) + list(z)
    Jsym = sp.Matrix(maps).jacobian(sp.Matrix(plant.states))
    jac = _numeric_jacobian(plant, maps)
    where = f"on the region {region}" if region else f"near x0 = {x0.tolist()}"
    for p in _probe_points(plant, x0, region=region):
        if _rank(jac(*p)) < plant.n:
            raise NormalFormError(
                f"plant {plant.name!r}: the map x -> (xi, z) with z = {list(z)} has a singular "
                f"Jacobian at x = {np.round(p, 4).tolist()}; it is not a change of coordinates "
                "there. Choose internal coordinates independent of y, y', ..., y^(r-1)"
                + (", or a region where the map is one" if region else "")
            )
    new = xi_syms + z_syms
    if inverse is not None:
        inv = tuple(sp.sympify(e) for e in inverse)
        if len(inv) != plant.n:
            raise NormalFormError(f"inverse must have {plant.n} entries, got {len(inv)}")
    else:
        inv = _pick_branch(plant, maps, new, _solve_inverse(plant, new, maps), branch, x0,
                           region, where)
    _check_inverse(plant, maps, new, inv, x0, region)
    sub = dict(zip(plant.states, inv, strict=True))
    post = (lambda e: tidy(e, max_ops=MAX_OPS)) if simplify else (lambda e: e)
    internal = sp.ImmutableMatrix([post(time_derivative(plant, zj).xreplace(sub)) for zj in z])
    h = post(rd.h.xreplace(sub))
    return NormalForm(plant=plant, rd=rd, xi_symbols=xi_syms, z_symbols=z_syms,
                      xi_map=tuple(rd.derivatives), z_map=z, inverse=inv, internal=internal,
                      h=h, jacobian_det=post(Jsym.det()))


def _pick_branch(plant, maps, new, branches, branch, x0, region, where):
    """The inverse among SymPy's ``branches``: ``branch`` if given, else the one that inverts
    the map at every probe point (the first when several agree there)."""
    syms = ", ".join(f"{s}(xi, z)" for s in plant.states)
    if not branches:
        raise NormalFormError(
            f"plant {plant.name!r}: SymPy could not invert the coordinate map; pass "
            f"inverse=[{syms}] (to normal_form, SymbolicPlant.with_normal_form or "
            "PlantSetup(inverse=...)); it is checked on region= when one is given, so it needs "
            "to hold there only")
    if branch is not None:
        if not 0 <= branch < len(branches):
            raise NormalFormError(
                f"plant {plant.name!r}: branch = {branch} but SymPy finds {len(branches)} "
                f"inverse(s): {[list(b) for b in branches]}; choose an index below "
                f"{len(branches)}")
        return branches[branch]
    good = []
    for b in branches:
        try:
            _check_inverse(plant, maps, new, b, x0, region)
        except NormalFormError:
            continue
        good.append(b)
    if not good:
        raise NormalFormError(
            f"plant {plant.name!r}: SymPy finds {len(branches)} inverse(s) of the coordinate "
            f"map, {[list(b) for b in branches]}, and none inverts it at every point {where}; "
            f"pass inverse=[{syms}] valid there, or a region= where one branch holds")
    return good[0]


def _check_inverse(plant, maps, new, inv, x0, region=None) -> None:
    fwd = sp.lambdify(list(plant.states), [plant.subs_values(m) for m in maps], "numpy")
    bwd = sp.lambdify(list(new), [plant.subs_values(e) for e in inv], "numpy")
    for p in _probe_points(plant, x0, count=6 if region else 3, seed=7, region=region):
        with np.errstate(all="ignore"):
            try:
                back = np.array(bwd(*np.array(fwd(*p), dtype=float)), dtype=complex)
            except (ValueError, ZeroDivisionError, OverflowError):  # outside the branch
                back = np.full(plant.n, np.nan, dtype=complex)
        if not (np.all(np.isfinite(back)) and np.allclose(back, p, rtol=1e-9, atol=1e-9)):
            where = f"on the region {region}" if region else "near the operating point"
            raise NormalFormError(
                f"plant {plant.name!r}: the inverse map does not invert x -> (xi, z) at "
                f"x = {np.round(p, 4).tolist()} (got {np.round(back.real, 4).tolist()}), "
                f"a point {where}; give an inverse valid there"
                + ("" if region else ", or region= where it holds (then it is checked there "
                   "only)"))
