# ---------------------------------------------------------------------------
# Numeric engine (numpy only). symrail.codegen copies this file's text into
# every generated module, after the generated code; it uses the names that
# defines: MODEL, DOFS, PARAMETERS, UNITS, _NONNEGATIVE, STATES, INPUTS, OUTPUTS,
# INPUT_UNITS, OUTPUT_UNITS,
# _ORDERS (derivative orders in the outputs), _L (local -> model coordinates),
# _P (force-output selection), _YC (kinematic output maps), _TQ (q = _TQ y: the
# reduction's coordinates; 0 x 0 when y = q), _R, _DD, _SS (inertial, damped massless,
# undamped massless coordinates) and _local_raw(shape, *p), which
# evaluates every component's local M, C, K (the generated, CSE'd part).
# ---------------------------------------------------------------------------
import numpy as np  # again: compiled alone (symrail.loader), np is known as a module here too


def _mck_raw(shape, *p, local=None):
    """Global second-order matrices and output maps: ``L^T H L`` per matrix (``local``:
    the local matrices ``_local_raw(shape, *p)``, when already evaluated)."""
    HM, HC, HK = _local_raw(shape, *p) if local is None else local
    LT = _L.T
    M, C, K = (LT @ H @ _L for H in (HM, HC, HK))
    n = len(DOFS)
    Y0 = _YC[0] - _P @ HK @ _L
    Y1 = _YC[1] - _P @ HC @ _L
    Y2 = np.broadcast_to(_YC[2], Y0.shape)
    return (M[..., :n, :n], C[..., :n, :n], K[..., :n, :n], M[..., :n, n:], C[..., :n, n:],
            K[..., :n, n:], (Y0, Y1, Y2))


def _rows(mat, rows, cols):
    return mat[..., rows[:, None], cols[None, :]]


def _ss_raw(shape, *p, mck=None, full=True):
    """Proper state space ``A, B, C, D``, the displacement form ``Cp, Dp`` and the
    output coefficients of the input derivatives (zero for a proper model).

    The numeric twin of :func:`symrail.statespace.state_space`, in the coordinates
    ``y`` (``q = _TQ y``) where the mass matrix is ``diag(M_RR, 0)``: the massless
    coordinates ``_SS`` condensed through the undamped combinations of their equations
    (``rows_SS - C_SD C_DD^-1 rows_DD``; plainly ``K_SS`` when they carry no damping),
    the massless coordinates ``_DD`` one state each, and the input-derivative terms
    removed by ``z = w - G1 u``.
    """
    M, C, K, Mu, Cu, Ku, Y = _mck_raw(shape, *p) if mck is None else mck
    n, m = M.shape[-1], Ku.shape[-1]
    if _TQ.size:             # into y: T^T (C, K) T, T^T (Cu, Ku), Y T; M_RR is unchanged
        TT = _TQ.T
        C, K, Cu, Ku = TT @ C @ _TQ, TT @ K @ _TQ, TT @ Cu, TT @ Ku
        Y = tuple(np.concatenate([y[..., :n] @ _TQ, np.broadcast_to(
            y[..., n:], y.shape[:-1] + (m,))], axis=-1) for y in Y)
    R, DD, SS = _R, _DD, _SS
    X = np.concatenate([R, DD])
    allm, alln = np.arange(m), np.arange(n)
    Kx, Kux = _rows(K, X, X), _rows(Ku, X, allm)
    Cx, Cux = _rows(C, X, X), _rows(Cu, X, allm)
    try:
        if SS.size:
            Kst, Kust = _rows(K, SS, alln), _rows(Ku, SS, allm)
            Csd = _rows(C, SS, DD)
            if DD.size and np.any(Csd):   # damped SS: combine their rows with the DD rows
                Lam = np.swapaxes(np.linalg.solve(np.swapaxes(_rows(C, DD, DD), -1, -2),
                                                  np.swapaxes(Csd, -1, -2)), -1, -2)
                rest = _rows(C, SS, alln) - Lam @ _rows(C, DD, alln)   # zero: C is PSD
                if not np.all(np.abs(rest) <= 1e-9 * np.abs(C).max(axis=(-2, -1),
                                                                    keepdims=True)):
                    raise ValueError(f"{MODEL}: the damping among the massless dofs "
                                     f"{[DOFS[i] for i in np.concatenate([DD, SS])]} changes "
                                     f"rank with the parameter values, which this state space "
                                     f"does not support; frf(method='direct') still works")
                Kst = Kst - Lam @ _rows(K, DD, alln)
                Kust = Kust - Lam @ _rows(Ku, DD, allm)
            Kss = Kst[..., SS]
            S = -np.linalg.solve(Kss, Kst[..., X])
            Su = -np.linalg.solve(Kss, Kust)
            Kx = Kx + _rows(K, X, SS) @ S
            Kux = Kux + _rows(K, X, SS) @ Su
            Cxs = _rows(C, X, SS)
            if np.any(Cxs):
                Cx = Cx + Cxs @ S
                Cux = Cux + Cxs @ Su
        nr, nd = R.size, DD.size
        r, d = slice(0, nr), slice(nr, nr + nd)
        Mrr = _rows(M, R, R)
        Mi = np.linalg.inv(Mrr) if nr else np.zeros(shape + (0, 0))
        if nr and not np.all(np.abs(Mrr).sum(axis=-2).max(axis=-1)
                             * np.abs(Mi).sum(axis=-2).max(axis=-1) < 1e13):
            raise np.linalg.LinAlgError("the mass matrix of the inertial dofs")
        Xd = np.linalg.inv(Cx[..., d, d]) if nd else np.zeros(shape + (0, 0))
    except np.linalg.LinAlgError:
        nr = R.size
        sv = (np.linalg.svd(_rows(M, R, R).reshape((-1, nr, nr)), compute_uv=False)
              if nr else np.ones((1, 1)))
        if not np.all(sv[:, -1] > 1e-13 * sv[:, 0]):
            raise ValueError(f"{MODEL}: the mass matrix of the inertial coordinates "
                             f"{list(STATES[:nr])} is singular in double precision at these "
                             f"parameter values (its condition number is above 1e13: a mass "
                             f"or inertance of 0, or masses that far apart); frf(method='direct') "
                             f"solves the "
                             f"second-order equations instead") from None
        raise ValueError(f"{MODEL}: the reduction to a state space is singular at these "
                         f"parameter values (the stiffness or damping that holds the massless "
                         f"dofs {[DOFS[i] for i in np.concatenate([DD, SS])]} vanishes); "
                         f"frf(method='direct') solves the second-order equations instead"
                         ) from None
    CX = Cx[..., r, d] @ Xd
    ns = 2 * nr + nd
    A = np.zeros(shape + (ns, ns))
    G0, G1 = np.zeros(shape + (ns, m)), np.zeros(shape + (ns, m))
    v, w = slice(nr, 2 * nr), slice(2 * nr, ns)
    A[..., :nr, v] = np.eye(nr)
    A[..., v, :nr] = -Mi @ (Kx[..., r, r] - CX @ Kx[..., d, r])
    A[..., v, v] = -Mi @ (Cx[..., r, r] - CX @ Cx[..., d, r])
    A[..., v, w] = -Mi @ (Kx[..., r, d] - CX @ Kx[..., d, d])
    G0[..., v, :] = -Mi @ (Kux[..., r, :] - CX @ Kux[..., d, :])
    G1[..., v, :] = -Mi @ (Cux[..., r, :] - CX @ Cux[..., d, :])
    A[..., w, :nr] = -Xd @ Kx[..., d, r]
    A[..., w, v] = -Xd @ Cx[..., d, r]
    A[..., w, w] = -Xd @ Kx[..., d, d]
    G0[..., w, :] = -Xd @ Kux[..., d, :]
    G1[..., w, :] = -Xd @ Cux[..., d, :]
    B = G0 + A @ G1
    eye = np.broadcast_to(np.eye(ns), shape + (ns, ns))
    zero = np.zeros(shape + (ns, m))

    def level(k):
        """w^(k) as (T, [U0, U1, U2, U3]) for k = 0, 1, 2 (w = z + G1 u)."""
        if k == 0:
            return eye, [G1, zero, zero, zero]
        if k == 1:
            return A, [B, G1, zero, zero]
        return A @ A, [A @ B, B, G1, zero]

    def dofs(k):
        """Every dof's k-th time derivative as (T, [U0..U3])."""
        T = np.zeros(shape + (n, ns))
        U = [np.zeros(shape + (n, m)) for _ in range(4)]
        if nr:
            Tw, Uw = level(max(k - 1, 0))
            rows = slice(0, nr) if k == 0 else v
            T[..., R, :] = Tw[..., rows, :]
            for j in range(4):
                U[j][..., R, :] = Uw[j][..., rows, :]
        if nd:
            Tw, Uw = level(k)
            T[..., DD, :] = Tw[..., w, :]
            for j in range(4):
                U[j][..., DD, :] = Uw[j][..., w, :]
        if SS.size:
            T[..., SS, :] = S @ T[..., X, :]
            for j in range(4):
                U[j][..., SS, :] = S @ U[j][..., X, :] + (Su if j == k else 0.0)
        return T, U

    no = len(OUTPUTS)
    Cz, D = np.zeros(shape + (no, ns)), [np.zeros(shape + (no, m)) for _ in range(4)]
    levels = {k: dofs(k) for k in (sorted(set(_ORDERS) | {0}) if full else [0])}
    for k in _ORDERS if full else ():
        Yq, Yu = Y[k][..., :n], Y[k][..., n:]
        T, U = levels[k]
        Cz = Cz + Yq @ T
        for j in range(4):
            D[j] = D[j] + Yq @ U[j]
        D[k] = D[k] + Yu
    T0, U0 = levels[0]
    Cp = tuple(Y[k][..., :n] @ T0 if k in _ORDERS else None for k in range(3))
    Dp = tuple(Y[k][..., :n] @ U0[0] + Y[k][..., n:] if k in _ORDERS else None
               for k in range(3))
    return A, B, Cz, D[0], Cp, Dp, D[1:], G1


_INF = float("inf")
_TINY = 2.2250738585072014e-308      # the smallest normal double; below it fewer digits
_HUGE = 1.7976931348623157e308       # the largest double
_EPS = 2.220446049250313e-16         # double precision's unit roundoff (2^-52)
_ETA = 1e-320                        # absolute rounding of a subnormal result (generous)
_F_LIMIT = 2.1e153                   # [Hz] above this (2 pi f)^2 overflows
_WARN_ERROR, _MAX_ERROR = 1e-8, 1e-2  # estimated error of frf: warn above, refuse above
_SMALL_GRID = 24                     # up to this many frequencies auto solves at each one
_UNIT_BLOCKS = [(np.array([o for o in range(len(OUTPUTS)) if OUTPUT_UNITS[OUTPUTS[o]] == uo]
                           )[:, None],
                 np.array([i for i in range(len(INPUTS)) if INPUT_UNITS[INPUTS[i]] == ui]))
                for uo in sorted(set(OUTPUT_UNITS.values()))
                for ui in sorted(set(INPUT_UNITS.values()))]  # entries of one unit: (rows, cols)
_RATIOS = frozenset(n for n, u in UNITS.items()       # modal damping ratios [-]
                    if u == "-" and n.startswith("zeta_"))


def _user_level():
    """``stacklevel`` for a warning raised by this frame's caller that points at the user's
    line: the first frame outside this file and the symrail package."""
    import sys
    here, frame, level = sys._getframe(0).f_code.co_filename, sys._getframe(1), 1
    while frame.f_back is not None and (
            frame.f_back.f_code.co_filename == here
            or frame.f_back.f_globals.get("__name__", "").split(".")[0] == "symrail"):
        frame, level = frame.f_back, level + 1
    return level + 1


def _ratio_warning(name, v):
    import warnings
    warnings.warn(f"{MODEL}: parameter {name!r} [-] is a damping ratio and got {v!r} > 1 "
                  f"(more than critical); a percentage? 2 % is 0.02", UserWarning,
                  stacklevel=_user_level())


def _short(v, limit=80):
    text = repr(v)
    return text if len(text) <= limit else text[:limit - 3] + "..."


_KINDS = {"b": "booleans", "c": "complex numbers (the imaginary part would be dropped)",
          "M": "datetime64 values (dates are not numbers)",
          "m": "timedelta64 values (give the number in SI units as a float)",
          "U": "text", "S": "bytes", "V": "structured records", "O": "Python objects"}


def _real(what, v):
    """``v`` as a float array (0-d for a scalar), or a TypeError naming ``what``.

    Real numbers are Python ``int``, ``float``, ``fractions.Fraction`` and
    ``decimal.Decimal``, numpy integers and floats, and arrays, sequences and array-likes
    (pandas, xarray...) of them.  Refused: ``bool`` (also inside a sequence), ``complex``,
    ``datetime64``, ``timedelta64``, text, masked arrays (a masked entry has no value) and
    anything else; an integer beyond the double range is a ValueError.
    """
    if isinstance(v, (bool, np.bool_, str, bytes)):
        raise TypeError(f"{MODEL}: {what} must be a real number or an array of them, got "
                        f"{_short(v)} ({type(v).__name__})")
    import sys
    ma = sys.modules.get("numpy.ma")        # (no masked array exists unless it is imported)
    if ma is not None and isinstance(v, ma.MaskedArray):
        raise TypeError(f"{MODEL}: {what} must be a real number or an array of them, got a "
                        f"masked array (numpy.ma): masked entries have no value; pass "
                        f"v.filled(value) or v.compressed()")
    try:
        arr = np.asarray(v, dtype=object) if isinstance(v, (list, tuple)) else np.asarray(v)
    except (TypeError, ValueError):         # e.g. a ragged sequence
        raise TypeError(f"{MODEL}: {what} must be a real number or a regular array of them, "
                        f"got {_short(v)}") from None
    kind = arr.dtype.kind
    if kind in "iuf":
        return arr.astype(float, copy=False)
    if kind != "O":
        raise TypeError(f"{MODEL}: {what} must be a real number or an array of them, got "
                        f"{_KINDS.get(kind, arr.dtype.name)}: {_short(v)}")
    import decimal
    import numbers
    flat = arr.reshape(-1)
    out = np.empty(flat.size)
    for i, x in enumerate(flat):            # a sequence, or Python objects: each one checked
        if isinstance(x, (bool, np.bool_)) or not isinstance(
                x, (numbers.Real, decimal.Decimal, np.integer, np.floating)):
            at = _index(np.arange(flat.size).reshape(arr.shape) == i)
            raise TypeError(f"{MODEL}: {what} must be a real number or an array of them, got "
                            f"{_short(x)} ({type(x).__name__}){at}")
        try:
            out[i] = float(x)
        except OverflowError:
            at = _index(np.arange(flat.size).reshape(arr.shape) == i)
            raise ValueError(f"{MODEL}: {what} got an integer of {len(str(int(x)))} digits"
                             f"{at}, beyond double precision (largest {_HUGE:.4g})") from None
    return out.reshape(arr.shape)


def _index(mask):
    """`` at index (i, ...)`` of the first True in ``mask``, or "" for a 0-d mask."""
    if mask.ndim == 0:
        return ""
    return f" at index {tuple(int(i) for i in np.unravel_index(np.argmax(mask), mask.shape))}"


def _first(arr, mask):
    return float(arr[np.unravel_index(np.argmax(mask), mask.shape)] if arr.ndim else arr)


def _values(params, scalar=False):
    """Validated parameter arrays (defaults for missing ones) and the batch shape.

    A value is a real number or an array of them (see :func:`_real`), finite, > 0 (>= 0
    for ``_NONNEGATIVE``) and, unless zero, a normal double (>= 2.2e-308: a subnormal
    keeps fewer than 16 digits).  Errors name the parameter and, in an array, the index
    of the first offending entry.
    """
    unknown = sorted(set(params) - set(PARAMETERS))
    if unknown:
        raise ValueError(f"{MODEL}: unknown parameter(s) {unknown}; known parameters: "
                         f"{sorted(PARAMETERS)}")
    values = []
    for name, default in PARAMETERS.items():
        v = params.get(name, default)
        if type(v) is float and (_TINY <= v < _INF or (v == 0.0 and name in _NONNEGATIVE)):
            if v > 1.0 and name in _RATIOS and name in params:    # the caller's value
                _ratio_warning(name, v)
            values.append(v)
            continue
        if v is None:
            if name in params:
                raise TypeError(f"{MODEL}: parameter {name!r} [{UNITS[name]}] got None; "
                                f"expected a real number or array")
            raise ValueError(f"{MODEL}: parameter {name!r} [{UNITS[name]}] has no default; "
                             f"pass {name}=...")
        what = f"parameter {name!r} [{UNITS[name]}]"
        arr = _real(what, v)
        if arr.size == 0:
            raise ValueError(f"{MODEL}: {what} is an empty array; expected a real number or a "
                             f"non-empty array")
        bad = ~np.isfinite(arr)
        if np.any(bad):
            raise ValueError(f"{MODEL}: {what} must be finite (at most {_HUGE:.4g}), got "
                             f"{_first(arr, bad)!r}{_index(bad)}")
        bad = arr < 0 if name in _NONNEGATIVE else arr <= 0
        if np.any(bad):
            need = ">= 0" if name in _NONNEGATIVE else "> 0"
            shown = _short(v) if arr.ndim == 0 else repr(_first(arr, bad))
            raise ValueError(f"{MODEL}: {what} must be {need}, got {shown}{_index(bad)}")
        bad = (arr > 0) & (arr < _TINY)
        if np.any(bad):
            raise ValueError(f"{MODEL}: {what} got {_first(arr, bad)!r}{_index(bad)}, a "
                             f"subnormal double (below {_TINY:.4g}, it keeps fewer than 16 "
                             f"digits); expected {'0 or ' if name in _NONNEGATIVE else ''}"
                             f"a value >= {_TINY:.4g}")
        if name in _RATIOS and name in params and np.any(arr > 1.0):
            _ratio_warning(name, v)
        if scalar and arr.ndim:
            raise ValueError(f"{MODEL}: parameter {name!r} must be a scalar here (one system), "
                             f"got an array of shape {arr.shape}; loop over the sets or use frf")
        values.append(arr)
    if all(type(a) is float for a in values):
        return values, ()
    values = [np.asarray(a) for a in values]
    try:
        shape = np.broadcast_shapes(*(a.shape for a in values))
    except ValueError:
        shapes = {n: a.shape for n, a in zip(PARAMETERS, values) if a.ndim}
        raise ValueError(f"{MODEL}: parameter arrays do not broadcast together: "
                         f"{shapes}") from None
    return [np.broadcast_to(a, shape) for a in values], shape


def _frequencies(f_hz):
    """``f_hz`` [Hz] as a 1-D float array: real numbers (see :func:`_real`), finite, >= 0
    and below 2.1e153 Hz, where ``(2 pi f)^2`` overflows double precision."""
    f = _real("f_hz (frequencies [Hz])", f_hz)
    if f.ndim == 0:
        f = f.reshape(1)
    if f.ndim != 1 or f.size == 0:
        raise ValueError(f"{MODEL}: f_hz must be a non-empty 1-D array of frequencies [Hz], "
                         f"got shape {np.shape(f_hz)}")
    if f.min() >= 0 and f.max() < _F_LIMIT:    # all in range (a NaN fails both): done
        return f
    bad = ~np.isfinite(f) | (f < 0)
    if np.any(bad):
        raise ValueError(f"{MODEL}: f_hz must be finite and >= 0 [Hz], got "
                         f"{_first(f, bad)!r}{_index(bad)}")
    bad = f >= _F_LIMIT
    if np.any(bad):
        raise ValueError(f"{MODEL}: f_hz got {_first(f, bad)!r} Hz{_index(bad)}; above "
                         f"{_F_LIMIT:.2g} Hz (2 pi f)^2 overflows double precision")
    return f


def mck(**params):
    """Second-order matrices ``M, C, K, Mu, Cu, Ku`` (dict of arrays, batch dims first).

    ``M q'' + C q' + K q = -(Mu u'' + Cu u' + Ku u)``; units SI (modal dofs in
    modal units).  Parameters: see ``PARAMETERS`` (scalars or broadcastable arrays).
    """
    p, shape = _values(params)
    with np.errstate(all="ignore"):         # an overflow is checked for, per set
        M, C, K, Mu, Cu, Ku, Y = _mck(shape, p)
    _require_finite((M, C, K, Mu, Cu, Ku) + tuple(Y), p, shape, _mck_raw, "matrices")
    return {"M": M, "C": C, "K": K, "Mu": Mu, "Cu": Cu, "Ku": Ku}


def output_maps(**params):
    """Output maps ``Y0, Y1, Y2`` (``y = Y0 x + Y1 x' + Y2 x''``, ``x = [q; u]``)."""
    p, shape = _values(params)
    with np.errstate(all="ignore"):
        out = _mck(shape, p)
    _require_finite(out[:6] + tuple(out[6]), p, shape, _mck_raw, "matrices")
    return out[6]


def abcd(**params):
    """State-space matrices ``A, B, C, D`` (``z' = A z + B u``, ``y = C z + D u``).

    The states are named in ``STATES`` after the coordinates they are built on: a dof's
    displacement, its velocity (``<dof>_dot``), a damper node's displacement, or, where
    an inerter joins dofs that have no mass of their own, their relative displacement
    (``(n1-n2)``, ``(n1-n2)_dot``: the mass matrix is split into its range, which carries
    the states, and its null space, the massless coordinates).  Where damping joins a dof
    to an input, its state is shifted, ``z = w - G1 u`` (see :mod:`symrail.statespace`):
    e.g. the internal node of a damper whose dashpot is on a moving input is stored
    relative to that input (node - u), and a velocity state of a mass with a dashpot to
    an input is ``q' - (c/m) u``.  Set initial conditions with that in mind; outputs
    (``C``, ``D``) are always the physical quantities.

    Raises ``ValueError`` when an output needs an input derivative (no proper state
    space exists for it; ``frf`` still works), and, as :func:`frf` does, when the state
    space's response cannot be computed in double precision.

    Warns
    -----
    UserWarning
        When the estimated error of the state space's response exceeds 1e-8 of its
        largest value in each unit (refused above 1e-2): see :func:`_ss_precision`.
    """
    p, shape = _values(params)
    A, B, C, D, extra, mck = _ss_checked(shape, p)
    _require_proper(C, extra)
    _ss_precision(shape, p, (A, B, C, D), mck, None)
    return A, B, C, D


def _ss_checked(shape, p):
    """``A, B, C, D``, the input-derivative coefficients and the second-order matrices,
    every overflow refused per set."""
    with np.errstate(all="ignore"):         # an overflow is checked for, per set
        mck = _mck(shape, p)
        _require_finite(mck[:6] + tuple(mck[6]), p, shape, _mck_raw, "matrices")
        A, B, C, D, _, _, extra, G1 = _ss_raw(shape, *p, mck=mck)
    _require_finite((A, B, C, D, G1), p, shape, _ss_raw, "state-space matrices")
    return A, B, C, D, extra, mck


def state_shift(**params):
    """``G1`` (states x inputs): the physical quantities of the states are ``w = z + G1 u``
    (``z`` the states of :func:`abcd` / ``to_ss``); zero rows for unshifted states.  E.g.
    for a state at rest, ``z0 = w0 - G1 u0``."""
    p, shape = _values(params)
    with np.errstate(all="ignore"):
        mck = _mck(shape, p)
        _require_finite(mck[:6] + tuple(mck[6]), p, shape, _mck_raw, "matrices")
        out = _ss_raw(shape, *p, mck=mck)
    _require_finite((out[0], out[1], out[2], out[3], out[7]), p, shape, _ss_raw,
                    "state-space matrices")
    return out[7]


def _ss_frequencies(A):
    """[Hz] where the state space is checked: the ends and quartiles of the magnitudes of
    its poles (over the batch; poles at 0, the drift of a node held only by dashpots, left
    out), each 3 % above its pole; 1 Hz for a static model."""
    w = np.abs(np.linalg.eigvals(A)).reshape(-1) if A.shape[-1] else np.zeros(0)
    w = w[np.isfinite(w)]
    if w.size:               # (and below 1e-6 rad/s: no dynamics of a vehicle, but the
        w = w[(w > 1e-10 * np.median(w)) & (w > 1e-6)]    # rounding of a drift's 0)
    if not w.size:
        return np.array([1.0])
    w = np.sort(w)
    return w[_probe_index(w)] * (1.03 / (2 * np.pi))


_SCE_STEP = 2.0 ** -49               # relative size of the perturbations of _ss_error (8 eps)


def _ss_response(s, A, B, C, D):
    """``C (s I - A)^-1 B + D`` (*batch, o, i, f), each ``s I - A`` equilibrated by rows and
    columns before the solve (so that a pole far from the others, e.g. -kb/c of a very
    soft damper, does not spoil the solve: this measures the matrices, not the solver)."""
    ns = A.shape[-1]
    if not ns:                                  # a static model: y = D u at every s
        return np.broadcast_to(D[..., None], D.shape + (s.size,))
    Z = s[:, None, None] * np.eye(ns) - A[..., None, :, :]                 # (*b, f, ns, ns)
    r = 1.0 / np.maximum(np.abs(Z).max(axis=-1, keepdims=True), 1e-300)     # rows
    Z = Z * r
    c = 1.0 / np.maximum(np.abs(Z).max(axis=-2, keepdims=True), 1e-300)     # columns
    X = np.linalg.solve(Z * c, r * B[..., None, :, :])
    X = np.swapaxes(c, -1, -2) * X
    return np.moveaxis(C[..., None, :, :] @ X + D[..., None, :, :], -3, -1)


_SCE_CACHE = {}


def _sce_factors(shapes):
    """Two fixed samples of the factors ``1 + _SCE_STEP r``, ``r`` uniform in [-1, 1] (a
    seeded generator: the same every call), one array per matrix of ``shapes``."""
    key = tuple(shapes)
    if key not in _SCE_CACHE:
        rng = np.random.default_rng(20240613)
        _SCE_CACHE[key] = [[1.0 + _SCE_STEP * rng.uniform(-1.0, 1.0, sh) for sh in shapes]
                           for _ in range(2)]
    return _SCE_CACHE[key]


def _ss_error(abcd, mck, rows):
    """Per set, the estimated error of the state space's response relative to its largest
    value in each unit (outputs of one unit per input of one unit) at the frequencies of
    :func:`_ss_frequencies`, and those frequencies [Hz].

    A small-sample statistical condition estimate (Kenney and Laub, SIAM J. Sci. Comput.
    15(1), 1994): every entry of the second-order matrices and output maps is moved by a
    fixed pseudo-random relative amount up to ``_SCE_STEP``, the state space is made again
    from them, and the change of its response, scaled to a rounding of one unit roundoff
    per entry (``eps / _SCE_STEP``) and taken 4 times (two samples, the larger one, and a
    factor 2 for the directions they miss), is the estimate: what the reduction's
    rounding does to the response, including the cancellations of its Schur complements
    (a 1e20 N/m bushing in series with a damper: ``kb - c (1/c) kb``); and at least the
    precision bound of the direct solve there (:func:`_probe`, over all outputs: a state
    space made from the same matrices holds no more than they do, and abcd refuses where
    frf does; the estimate alone missed the floor outputs' error at kb = 1e20 N/m)."""
    A, B, C, D = abcd
    f = _ss_frequencies(A)
    s = 2j * np.pi * f
    shape = A.shape[:-2]
    with np.errstate(all="ignore"):
        try:
            H = _ss_response(s, A, B, C, D)
        except np.linalg.LinAlgError:
            return np.full(shape, _INF), f
        mag = np.abs(H).max(axis=-1)                                     # (*b, o, i)
        out_units = [OUTPUT_UNITS[OUTPUTS[r]] for r in rows]
        scale = np.empty_like(mag)
        for uo in set(out_units):
            orow = np.array([k for k, u in enumerate(out_units) if u == uo])[:, None]
            for ui in set(INPUT_UNITS.values()):
                icol = np.array([i for i in range(len(INPUTS)) if INPUT_UNITS[INPUTS[i]] == ui])
                scale[..., orow, icol] = mag[..., orow, icol].max(axis=(-2, -1),
                                                                   keepdims=True)
        scale = scale[..., None] + 1e-300
        *mats, Y = mck
        dev = np.zeros(shape)
        for sample in _sce_factors([a.shape[-2:] for a in (*mats, *Y)]):
            moved = [a * g for a, g in zip(mats, sample)]
            moved_y = tuple(y * g for y, g in zip(Y, sample[len(mats):]))
            try:
                A2, B2, C2, D2, _, _, _, _ = _ss_raw(shape, mck=(*moved, moved_y))
                H2 = _ss_response(s, A2, B2, C2[..., rows, :], D2[..., rows, :])
            except (ValueError, np.linalg.LinAlgError):
                return np.full(shape, _INF), f
            dev = np.maximum(dev, np.max(np.abs(H2 - H) / scale, axis=(-3, -2, -1)))
        err = 4.0 * dev * (_EPS / _SCE_STEP)
        try:                      # and frf's bound there: what the formulation itself holds
            err = np.maximum(err, np.max(_probe(s, mats, Y)[1], axis=-1))
        except np.linalg.LinAlgError:
            for j in range(s.size):
                try:
                    err = np.maximum(err, _probe(s[j:j + 1], mats, Y)[1][..., 0])
                except np.linalg.LinAlgError:
                    continue      # Z singular at this frequency: an undamped pole
    return np.where(np.isnan(err), _INF, err), f


def _ss_estimate(values, rows):
    """:func:`_ss_error` of one parameter set (inf where the state space cannot be made)."""
    with np.errstate(all="ignore"):
        try:
            mck = _mck_raw((), *values)
            A, B, C, D, _, _, _, _ = _ss_raw((), *values, mck=mck)
        except (OverflowError, ValueError, np.linalg.LinAlgError):
            return _INF
        if not all(np.all(np.isfinite(a)) for a in (A, B, C, D)):
            return _INF
        return float(_ss_error((A, B, C[rows], D[rows]), mck, rows)[0])


def _ss_precision(shape, p, abcd, mck, rows):
    """Warn (UserWarning, above 1e-8) or refuse (ValueError, above 1e-2) when the state
    space's response is not accurate in double precision: the thresholds of :func:`frf`.

    The estimate (:func:`_ss_error`) is checked at the ends and quartiles of the poles'
    magnitudes: the direct solve's precision bound (:func:`_probe`, the limit of the
    second-order formulation, which a state space derived from it cannot beat) plus the
    deviation of ``C (s I - A)^-1 B + D`` from it, relative to the largest response in
    each unit (what the reduction lost: e.g. a bushing of 1e20 N/m in series with a
    damper gives a pole at -kb/c and the matrices' scales spread by 1e16).  The message
    names the set and the parameters that cause it (:func:`_culprits`).
    """
    rows = list(range(len(OUTPUTS))) if rows is None else rows
    if not rows:
        return
    est, f = _ss_error(abcd, mck, rows)
    if np.all(est <= _WARN_ERROR):
        return
    flat = np.reshape(est, -1)
    at = _where(None, shape)
    if not np.all(flat <= _MAX_ERROR):
        k = int(np.argmax(~(flat <= _MAX_ERROR)))
        values = _set_values(p, shape, k)
        text = _culprits(values, lambda v: not _ss_estimate(v, rows) <= _MAX_ERROR)
        raise ValueError(f"{MODEL}: the state space cannot be computed in double precision "
                         f"for {_the_set(at, k)}: its response would be wrong by up to "
                         f"{float(flat[k]):.0e} of its largest value (estimated at f = "
                         f"{', '.join(dict.fromkeys(f'{x:.4g}' for x in np.sort(f)))} Hz; refused above "
                         f"{_MAX_ERROR:g}); {text}; an element that much stiffer or softer "
                         f"than those it meets is in effect rigid or absent: a value a few "
                         f"decades closer to the others can be computed")
    import warnings
    k = int(np.argmax(flat))
    values = _set_values(p, shape, k)
    text = _culprits(values, lambda v: not _ss_estimate(v, rows) <= _WARN_ERROR)
    many = int(np.sum(~(flat <= _WARN_ERROR)))
    sets = (f" ({many} of {flat.size} parameter sets; the worst{at(k)})" if shape else "")
    warnings.warn(f"{MODEL}: the state space's response is accurate only to about "
                  f"{float(flat[k]):.0e} of its largest value in each unit{sets}: in double "
                  f"precision the model's stiffness, damping and mass scales spread too far; "
                  f"{text}", UserWarning, stacklevel=_user_level())


def _outputs_index(outputs):
    if outputs is None:
        return list(range(len(OUTPUTS)))
    names = [outputs] if isinstance(outputs, str) else list(outputs)
    unknown = [n for n in names if n not in OUTPUTS]
    if unknown or not names:
        raise ValueError(f"{MODEL}: outputs={outputs!r}: unknown {unknown}; the outputs are "
                         f"{list(OUTPUTS)}")
    return [OUTPUTS.index(n) for n in names]


def _require_proper(C, extra, rows=None):
    """Raise unless every input-derivative coefficient is round-off of its own output row,
    naming every output that needs an input derivative (and which derivatives).

    The reference is per output row (outputs have different units): the row's largest
    state coefficient; a row with none must have no derivative terms at all.
    """
    rows = list(range(len(OUTPUTS))) if rows is None else rows
    ref = np.abs(C).max(axis=-1, initial=0.0)[..., :, None]
    needs = {}
    for j, Dj in enumerate(extra, start=1):
        bad = np.abs(Dj) > 1e-12 * ref
        bad = bad.reshape((-1,) + bad.shape[-2:]).any(axis=0)
        for o, i in zip(*np.nonzero(bad)):
            needs.setdefault(int(o), []).append(f"derivative {j} of input {INPUTS[i]!r}")
    if needs:
        improper = [OUTPUTS[rows[o]] for o in sorted(needs)]
        what = "; ".join(f"{OUTPUTS[rows[o]]!r} depends on {' and '.join(needs[o])}"
                         for o in sorted(needs))
        proper = [OUTPUTS[r] for k, r in enumerate(rows) if k not in needs]
        keep = (f"to_ss(outputs={proper!r}) leaves them out" if proper else
                "none of these outputs has a proper state space")
        raise ValueError(
            f"{MODEL}: {len(improper)} output(s) {improper} need input derivatives: "
            f"{what}; so the state space is not proper (e.g. a velocity or acceleration "
            f"of an input terminal, the acceleration of a mass with a dashpot to an input, "
            f"or the force of a dashpot attached to an input); frf() still gives their "
            f"frequency response, and {keep}")


def _dynamic(s, mats):
    """``Z = K + s C + s^2 M`` and ``R = -(Ku + s Cu + s^2 Mu)`` at ``s`` (f, 1, 1):
    shapes (*batch, f, n, n) and (*batch, f, n, m)."""
    M, C, K, Mu, Cu, Ku = mats
    s2 = s * s
    Z = K[..., None, :, :] + s * C[..., None, :, :] + s2 * M[..., None, :, :]
    R = -(Ku[..., None, :, :] + s * Cu[..., None, :, :] + s2 * Mu[..., None, :, :])
    return Z, R


def _direct(s, mats, Y, at=None):
    """Outputs per unit input by solving ``(K + s C + s^2 M) X = -(Ku + s Cu + s^2 Mu)``.

    ``at(k)`` names the k-th set of the batch in an error (default: none).
    """
    Ku = mats[5]
    sv = s[:, None, None]
    out = []
    for k in range(0, s.size, 256):
        sk = sv[k:k + 256]
        Z, R = _dynamic(sk, mats)
        try:                 # rows are not equilibrated: with a 1e12 N/m bushing that loses
            X, _ = _solve_refined(Z, R, abs(Z))    # a factor 9 (2e-9 -> 1.8e-8 vs mpmath)
        except np.linalg.LinAlgError:
            _singular(Z, s[k:k + 256], at)
        eye = np.broadcast_to(np.eye(Ku.shape[-1]), X.shape[:-2] + (Ku.shape[-1],) * 2)
        full = np.concatenate([X, eye], axis=-2)
        H = sum(sk ** p * (Y[p][..., None, :, :] @ full) for p in _ORDERS)
        out.append(H)
    H = np.concatenate(out, axis=-3)          # (*b, f, o, i)
    return np.moveaxis(H, -3, -1)             # (*b, o, i, f)


def _solve_refined(Z, R, aZ):
    """``Z^-1 R`` by LU (``np.linalg.solve``) with up to two steps of iterative refinement
    where its componentwise backward error ``max |R - Z X| / (|Z| |X| + |R|)`` exceeds 4
    eps (``aZ``: the magnitudes ``|Z|`` to measure it by).  Partial pivoting is backward
    stable only normwise: on rows of very different scales (a damper node's j w c of
    3e21 beside a carbody's 1e6, at c = 1e20 N s/m) it lost the small rows' digits, 4e-3
    of the floor response against mpmath; one refinement step in working precision makes
    LU componentwise backward stable (Skeel, Math. Comp. 35, 1980; Higham, *Accuracy and
    Stability of Numerical Algorithms*, 2nd ed., section 12.2).  Returns ``X`` and the
    backward error after refinement (per leading index)."""
    X = np.linalg.solve(Z, R)
    aR = abs(R)
    for _ in range(3):
        res = R - Z @ X
        omega = np.max(abs(res) / (aZ @ abs(X) + aR + 1e-300), axis=(-2, -1), initial=0.0)
        bad = (omega > 4 * _EPS) & np.isfinite(omega)    # (an overflow is reported later)
        if _ == 2 or not np.any(bad):
            return X, omega
        X[bad] += np.linalg.solve(Z[bad], res[bad])
    return X, omega


def _singular(Z, s, at=None):
    """Raise the error for the first singular matrix of ``Z`` (*b, f, n, n) at ``s``."""
    flat = Z.reshape((-1,) + Z.shape[-3:])
    for k in range(flat.shape[0]):
        try:
            np.linalg.inv(flat[k])
            continue
        except np.linalg.LinAlgError:
            pass
        for j in range(flat.shape[1]):
            try:
                np.linalg.inv(flat[k, j])
            except np.linalg.LinAlgError:
                f = s[j].imag / (2 * np.pi)
                why = ("at 0 Hz a dof held only through dampers or masses has no static "
                       "position; start f_hz above 0" if f == 0 else
                       "an undamped resonance or a free-floating dof; choose other "
                       "frequencies")
                raise ValueError(f"{MODEL}: the dynamic stiffness is singular at f = {f:g} Hz"
                                 f"{at(k) if at else ''} ({why})") from None
    raise ValueError(f"{MODEL}: the dynamic stiffness is singular at one of f = "
                     f"{[float(x.imag / (2 * np.pi)) for x in s]} Hz (an undamped resonance or a "
                     f"free-floating dof); choose other frequencies")


def _probe_index(f):
    """Indices of the frequencies the checks use: the ends and quartiles of the grid, its
    lowest, lowest positive and highest frequency."""
    n = f.size
    idx = [0, (n - 1) // 4, (n - 1) // 2, (3 * (n - 1)) // 4, n - 1]
    lo, hi = int(np.argmin(f)), int(np.argmax(f))
    idx += [lo, hi]
    if f[lo] == 0 and f[hi] > 0:
        idx.append(int(np.argmin(np.where(f > 0, f, _INF))))
    return np.unique(idx)


def _probe(s, mats, Y):
    """The direct solve at a few frequencies ``s`` and a bound on its relative error.

    First-order componentwise perturbation bound (Higham, *Accuracy and Stability of
    Numerical Algorithms*, 2nd ed., 2002, sections 7.1-7.2): every entry of the assembled
    ``[K Ku]``, ``[C Cu]``, ``[M Mu]`` and of the output maps ``Y`` carries a rounding
    error of one unit roundoff ``eps`` relative to itself (plus ``_ETA`` absolute, for
    subnormal results), so the solution of ``Z X = R`` moves by ``dX = -Z^-1 (dZ X -
    dR)`` and the outputs ``y = Yq X + Yu`` (``Yq = sum_p s^p Yq_p``) by up to
    ``eps (|Yq Z^-1| (|Z| |X| + |R|) + sum_p |s|^p (|Yq_p| |X| + |Yu_p|))``.  The
    outputs' map ``Yq Z^-1`` is formed before taking magnitudes, so an output that is a
    difference of dofs moving together (a suspension stroke over a stiff spring) keeps
    its cancellation.  (The rows are not equilibrated: with a 1e12 N/m bushing the scaled
    solve was 9 times further from an mpmath solve than the plain one, and the plain one
    is within 5e-16 of it for a 1e15-1e20 N s/m damper on the floor outputs.)  This is
    what double precision
    can hold: a stiffness far above the others it meets (a very stiff bushing in series
    with a damper), or a mass far above or below, makes ``|Yq Z^-1| |Z|`` large,
    whatever the solver.  The bound is taken relative to the largest response in the
    same units over ``s`` (all outputs of one unit, per input of one unit: the response
    as a whole, as ill-conditioning spoils it; an entry far below the others, such as
    the response of a point over one bogie to the other bogie at 0.001 Hz, or an output
    that is zero, such as the force of a spring on a massless node that it alone holds,
    is judged against them), and to at least 1e-6 of the terms an output sums.

    Returns the responses (*batch, o, i, f) and the bound (*batch, f): its largest value
    over the outputs and inputs, per frequency.
    """
    M, C, K, Mu, Cu, Ku = mats
    n = K.shape[-1]
    sv = s[:, None, None]
    a = abs(sv)
    Kf = np.concatenate((K, Ku), axis=-1)[..., None, :, :]
    Cf = np.concatenate((C, Cu), axis=-1)[..., None, :, :]
    Mf = np.concatenate((M, Mu), axis=-1)[..., None, :, :]
    s2, a2 = sv * sv, a * a
    Wc = Kf + sv * Cf + s2 * Mf                         # [Z, -R]
    Wa = abs(Kf) + a * abs(Cf) + a2 * abs(Mf)           # [|Z|, |R|] entry by entry
    Wa += _ETA
    Z = Wc[..., :n]
    X, omega = _solve_refined(Z, -Wc[..., n:], Wa[..., :n])
    aX = abs(X)
    Yq = Yu = T = None
    for p in _ORDERS:
        yq, yu = Y[p][..., None, :, :n], Y[p][..., None, :, n:]
        t = abs(yq) @ aX + abs(yu)                      # the terms each output sums
        if p:
            sp, ap = (sv, a) if p == 1 else (s2, a2)
            yq, yu, t = yq * sp, yu * sp, t * ap
        if Yq is None:
            Yq, Yu, T = yq, yu, t
        else:
            Yq, Yu, T = Yq + yq, Yu + yu, T + t
    H = Yq @ X + Yu
    YZ = np.swapaxes(np.linalg.solve(np.swapaxes(Z, -1, -2), np.swapaxes(Yq, -1, -2)), -1, -2)
    dH = abs(YZ) @ (Wa[..., :n] @ aX + Wa[..., n:])          # (YZ = Yq Z^-1, by Z^T)
    # the solve's own backward error, where refinement left it above eps, in place of eps
    dH *= np.fmax(omega / _EPS, 1.0)[..., None, None]
    dH += T
    # (*b, 1, o, i): the largest response in the entry's units over the probes (or 1e-6 of
    # the terms an output sums: one that cancels to zero, e.g. the force of a spring on a
    # node it alone holds, is zero to within the rounding of its terms)
    peak = np.maximum(abs(H), 1e-6 * T).max(axis=-3, keepdims=True)
    if len(_UNIT_BLOCKS) == 1:
        scale = peak.max(axis=(-2, -1), keepdims=True)
    else:
        scale = np.empty_like(peak)
        for rows, cols in _UNIT_BLOCKS:
            scale[..., rows, cols] = peak[..., rows, cols].max(axis=(-2, -1), keepdims=True)
    scale += 1e-300
    dH /= scale
    return np.moveaxis(H, -3, -1), _EPS * dH.max(axis=(-2, -1))


def _residue(s, A, B, Cp, Dp, chunk=None):
    """Outputs per unit input from one eigen-decomposition: ``sum_k R_k / (s - lam_k)``.

    ``A`` is real, so its eigenvalues come in conjugate pairs with conjugate
    residues; each pair (and each real eigenvalue, with weight 1/2) is summed as
    ``(alpha + j w beta) / ((a^2 + b^2 - w^2) + 2 j a w)`` for ``lam = -a + j b``
    with real ``alpha, beta``: half the terms of the plain sum, as real coefficients on
    one complex basis.
    Returns the response and the 1-norm condition of the eigenvector matrix (inf for a
    set whose ``A`` is not finite or whose eigenvectors are singular: its response is
    not to be used).  :func:`_eigen` then :func:`_residue_sum`.
    """
    eig, cond = _eigen(A, B)
    return _residue_sum(s, *eig, Cp, Dp, chunk=chunk), cond


def _eigen(A, B):
    """The eigenvalues of ``A`` with ``Im >= 0`` (one of each conjugate pair), their right
    eigenvectors ``V``, the input rows ``W = (V^-1 B)`` and weights (1 a pair, 1/2 a real
    eigenvalue), and the 1-norm condition of the eigenvector matrix (inf for a set whose
    ``A`` is not finite or whose eigenvectors are singular).

    Only the kept rows of ``V^-1`` are formed, by one solve with ``V^T`` (the other row of
    a pair is their conjugate, as ``A`` is real): ``||V^-1||_1``, the largest column sum
    of ``|V^-1|``, is ``max_j sum_k 2 weight_k |V^-1_kj|`` over them.  (A set of a batch
    with fewer eigenvalues with ``Im >= 0`` than the others is padded with ones with ``Im
    < 0`` at weight 0.)

    Returns ``((lam, V, W, weight), cond)``.
    """
    ok = np.all(np.isfinite(A), axis=(-2, -1))
    if not np.all(ok):                  # computed on zeros, flagged, never used
        A = np.where(ok[..., None, None], A, 0.0)
    lam, V = np.linalg.eig(A)
    low = lam.imag < 0
    if lam.ndim == 1:                   # one set: its eigenvalues with Im >= 0
        order = np.flatnonzero(~low)
    else:                               # Im >= 0 first; a set with fewer pads with Im < 0
        keep = int(np.max(np.sum(~low, axis=-1), initial=0))
        order = np.argsort(low, axis=-1, kind="stable")[..., :keep]
    ns = A.shape[-1]
    norm = np.abs(V).sum(axis=-2).max(axis=-1)                          # ||V||_1
    E = (np.arange(ns)[:, None] == order[..., None, :]).astype(float)   # (*b, n, k)
    Vt = np.swapaxes(V, -1, -2)
    try:                                # (V^-1)^T E: the kept rows of V^-1, transposed
        Ui = np.linalg.solve(Vt, E)
    except np.linalg.LinAlgError:       # a defective set: the others are still good
        Vf, Ef = Vt.reshape((-1, ns, ns)), E.reshape((-1,) + E.shape[-2:])
        Ui = np.empty(Ef.shape, V.dtype)
        sing = np.zeros(Vf.shape[0], bool)
        for k in range(Vf.shape[0]):
            try:
                Ui[k] = np.linalg.solve(Vf[k], Ef[k])
            except np.linalg.LinAlgError:
                Ui[k], sing[k] = Ef[k], True
        Ui = Ui.reshape(E.shape)
        ok = ok & ~sing.reshape(ok.shape)
    if lam.ndim == 1:
        lam, V = lam[order], V[:, order]
    else:
        lam = np.take_along_axis(lam, order, axis=-1)
        V = np.take_along_axis(V, order[..., None, :], axis=-1)
    W = np.swapaxes(Ui, -1, -2) @ B                                      # (*b, k, i)
    weight = 0.5 * np.sign(lam.imag) + 0.5                   # 1, 1/2 (real), 0 (padding)
    cond = norm * np.max(np.abs(Ui) @ (2 * weight)[..., :, None], axis=(-2, -1))
    return (lam, V, W, weight), np.where(ok, cond, _INF)


def _residue_plan():
    """The rows of the residue sum, fixed by the model: per order ``p`` of ``_ORDERS``, the
    outputs whose order-p map has any term (``_YC[p]``, and the force outputs ``_P`` for
    p < 2); every other output's ``Cp[p]`` and ``Dp[p]`` row is exactly zero.

    Returns ``(rows, plan, unset)``: ``rows`` indexes the outputs of the orders stacked
    (``p``-th block of ``len(OUTPUTS)``); ``plan`` holds per order ``(p, seg, dst,
    first)``: its rows' span in the stacked rows times inputs, where they go among the
    (output, input) entries (a slice when consecutive), and whether no earlier order
    wrote there; ``unset`` the entries that no order writes (zero).
    """
    no, ni = len(OUTPUTS), len(INPUTS)
    rows, plan, done, lo = [], [], np.zeros(no * ni, bool), 0
    for j, p in enumerate(_ORDERS):
        live = np.any(_YC[p] != 0, axis=1)
        if p < 2:
            live = live | np.any(_P != 0, axis=1)
        r = np.flatnonzero(live)
        rows.append(j * no + r)
        e = (r[:, None] * ni + np.arange(ni)).reshape(-1)
        dst = (slice(int(e[0]), int(e[-1]) + 1) if e.size and e[-1] - e[0] + 1 == e.size
               else e)
        plan.append((p, slice(lo, lo + e.size), dst, not np.any(done[e])))
        done[e] = True
        lo += e.size
    return np.concatenate(rows), plan, np.flatnonzero(~done)


_RESIDUE_ROWS, _RESIDUE_PLAN, _RESIDUE_UNSET = _residue_plan()


def _residue_sum(s, lam, V, W, weight, Cp, Dp, chunk=None):
    """The residue sum of :func:`_residue` over ``s`` from :func:`_eigen`'s parts.

    A pair's (or a real pole's, at weight 1/2) terms ``R / (s - lam) + conj(R) / (s -
    conj(lam))`` are ``(alpha + s beta) / z`` with ``z = (s - lam) (s - conj(lam)) = (a^2 +
    b^2 - w^2) + 2 j a w`` (``lam = -a + j b``, ``s = j w``) and real ``alpha = 2 Re(R (a +
    j b))``, ``beta = 2 Re(R)``: per pass, one complex reciprocal ``Q = 1 / z`` (poles x
    frequencies, with a row of ones for ``D``) and one real product ``[alpha D; beta 0] @
    Q`` on its real view gives ``sum alpha Q + D`` and ``sum beta Q``; then ``s^p (.. +
    s ..)`` per order.  Only the outputs of each order whose map has terms
    (``_RESIDUE_ROWS``) are summed.  A pass covers up to 2**16 (pole, frequency)
    elements: the whole grid of the reference vehicle, or runs of ``chunk`` frequencies
    for a group of sets (the count of numpy calls, not their size, is the cost of small
    products; the work arrays are reused across passes).
    """
    keep = lam.shape[-1]
    bshape = lam.shape[:-1]
    nb = int(np.prod(bshape)) if bshape else 1
    no, ni, nf = len(OUTPUTS), W.shape[-1], s.size
    rows = _RESIDUE_ROWS
    if len(_ORDERS) > 1:
        Cs = np.concatenate([Cp[p] for p in _ORDERS], axis=-2)[..., rows, :]
        Ds = np.concatenate([Dp[p] for p in _ORDERS], axis=-2)[..., rows, :]
    else:
        Cs, Ds = Cp[_ORDERS[0]][..., rows, :], Dp[_ORDERS[0]][..., rows, :]
    nl = rows.size
    nn = nl * ni                                    # rows of the sum: live outputs x inputs
    Wt = np.swapaxes(W, -1, -2)                     # (*b, i, k)
    Wf = np.concatenate([Wt * -lam.conj()[..., None, :], Wt], axis=-2)
    Wf *= 2 * weight[..., None, :]                  # (*b, 2 i, k): 2 w (a + j b) W, 2 w W
    G = np.empty((nb, 2, nl, ni, keep + 1))         # [alpha D; beta 0]
    G[..., :keep] = ((Cs @ V).reshape(nb, 1, nl, 1, keep)
                     * Wf.reshape(nb, 2, 1, ni, keep)).real
    G[:, 0, :, :, keep] = np.broadcast_to(Ds, bshape + (nl, ni)).reshape(nb, nl, ni)
    G[:, 1, :, :, keep] = 0.0
    G = G.reshape(nb, 2 * nn, keep + 1)
    mod2 = (lam.real * lam.real + lam.imag * lam.imag).reshape(nb, keep, 1)
    a2 = (-2 * lam.real).reshape(nb, keep, 1)
    w = s.imag
    ww = w * w
    nww = -ww
    budget = 2 ** 16                  # elements of the basis Q per pass
    if chunk is None:
        chunk = int(min(nf, max(256, budget // (keep + 1))))
    group = max(1, min(nb, budget // ((keep + 1) * chunk)))     # sets per pass
    out = np.empty((nb, no * ni, nf), complex)
    if _RESIDUE_UNSET.size:
        out[:, _RESIDUE_UNSET] = 0.0
    work = {}
    for g in range(0, nb, group):
        ng = min(group, nb - g)
        gm2, ga2, gG = mod2[g:g + ng], a2[g:g + ng], G[g:g + ng]
        for k in range(0, nf, chunk):
            wk, sk = w[k:k + chunk], s[k:k + chunk]
            n = wk.size
            if (ng, n) not in work:                     # reused by the passes of one size
                Q = np.empty((ng, keep + 1, n), complex)
                Q[:, keep] = 1.0
                work[ng, n] = Q, np.empty((ng, 2 * nn, 2 * n))
            Q, P = work[ng, n]
            z = Q[:, :keep]
            np.subtract(gm2, ww[k:k + chunk], out=z.real)   # (s - lam)(s - conj(lam))
            np.multiply(ga2, wk, out=z.imag)
            np.reciprocal(z, out=z)
            np.matmul(gG, Q.view(float), out=P)
            Pc = P.view(complex)
            A, Bs = Pc[:, :nn], Pc[:, nn:]          # sum alpha / z + D, sum beta / z
            Bs *= sk
            o = out[g:g + ng, :, k:k + n]
            for p, seg, dst, first in _RESIDUE_PLAN:    # s^p (A + s B) into its entries
                a, b = A[:, seg], Bs[:, seg]
                if first and type(dst) is slice:
                    if p == 0:
                        np.add(a, b, out=o[:, dst])
                    else:
                        a += b
                        np.multiply(a, sk if p == 1 else nww[k:k + chunk], out=o[:, dst])
                    continue
                a += b
                if p:
                    a *= sk if p == 1 else nww[k:k + chunk]
                if first:
                    o[:, dst] = a
                else:
                    o[:, dst] += a
    return out.reshape(bshape + (no, ni, nf))


_CONTROLLER = []


def _one_thread(libs):
    """The body of :func:`_one_blas_thread`'s context: the BLAS libraries ``libs``
    (threadpoolctl's controllers) at one thread inside, each restored to its own count
    after (a generator for ``contextlib.contextmanager``: one per use, so it nests)."""
    old = [lib.get_num_threads() for lib in libs]
    for lib, n in zip(libs, old):
        if n is not None and n != 1:
            lib.set_num_threads(1)
    try:
        yield
    finally:
        for lib, n in zip(libs, old):
            if n is not None and n != 1:
                lib.set_num_threads(n)


def _one_blas_thread():
    """Limit BLAS to one thread (threadpoolctl, when installed) around the FRF work.

    These products are small: with two OpenBLAS threads and the other core busy the
    residue sum was measured 15x slower than with one.  The BLAS libraries (a scan of the
    loaded libraries) are found once; each call then reads and sets their thread counts
    directly (3 us, where threadpoolctl's ``limit``, which reads every library's full
    description each time, took 7 us).
    """
    if not _CONTROLLER:
        import contextlib
        try:
            from threadpoolctl import ThreadpoolController
            libs = ThreadpoolController().select(user_api="blas").lib_controllers
        except ImportError:  # numpy alone: run as configured
            libs = []
        _CONTROLLER.append((list(libs), contextlib.contextmanager(_one_thread)))
    libs, limited = _CONTROLLER[0]
    return limited(libs)


def frf(f_hz, method="auto", **params):
    """Frequency response: outputs per unit input at ``f_hz`` [Hz].

    Parameters
    ----------
    f_hz : array_like
        [Hz] frequencies (1-D, real, >= 0, below 2.1e153 where ``(2 pi f)^2`` overflows).
    method : str
        ``"auto"`` (up to 100 states the residue sum, above them the condensed path where
        the model allows it; checked, with fallback), ``"residue"`` (the residue sum,
        checked the same way but raising instead of falling back), ``"condensed"`` (the
        bodies solved through their attachment coordinates, the components' internal dofs
        condensed at each frequency; raising where the model is not of that form or the
        check fails) or ``"direct"`` (batched solve of the second-order dynamic stiffness
        at every frequency: slower, accurate to rounding at every point).
    **params
        Parameter values (see ``PARAMETERS``), real numbers or arrays of them; arrays
        broadcast together and become the leading batch dimensions.

    Returns
    -------
    ndarray, complex
        Shape ``(*batch, n_outputs, n_inputs, n_f)`` (python-control's order),
        in the outputs' units (``OUTPUT_UNITS``) per unit of input (``INPUT_UNITS``: m of
        displacement, N of actuator force; e.g. [m/s^2 / m]).

    Raises
    ------
    TypeError
        A parameter or ``f_hz`` that is not real numbers: bool, complex, datetime64,
        timedelta64, text, a masked array, Python objects other than numbers.
    ValueError
        A value out of range (not finite, <= 0 (< 0 for ``_NONNEGATIVE``), a subnormal
        double below 2.2e-308, an integer beyond 1.8e308, a frequency < 0 or >= 2.1e153
        Hz), a singular dynamic stiffness (an undamped resonance; at 0 Hz a dof held only
        through dampers or masses), or a parameter set whose response double precision
        cannot give: its matrices or its response overflow, or its estimated error exceeds
        1e-2 of the largest response in its units.  In a batch the message names the set
        (``at batch index (i, ...)``) and the parameters that cause it (those whose default
        alone would clear it).

    Warns
    -----
    UserWarning
        When the estimated error of a set exceeds 1e-8 of the response (a stiffness,
        damping or mass far from the others it meets, e.g. a bushing of 1e15 N/m in
        series with a damper): the result is returned, the warning says to how many
        digits, for which set and because of which parameters.

    Notes
    -----
    ``"auto"``: one eigen-decomposition of ``A`` per parameter set and a residue
    sum over all frequencies (on a grid of up to 24 frequencies, the direct solve at
    each, which is cheaper there).  Each set is checked against the direct solve at
    five to eight frequencies (ends, quartiles, lowest, lowest positive, highest); a
    set whose eigenvectors are ill-conditioned, or whose error there exceeds 1e-10 of
    each entry's largest magnitude, is recomputed by the direct solve.  Accuracy is
    norm-wise: about 1e-10 of an entry's peak over the grid; near an anti-resonance,
    where an entry is many decades below its peak, its pointwise relative error can be
    larger (use ``method="direct"`` for pointwise accuracy there).

    Every method first bounds, at those frequencies, what double precision can give
    for each set (a first-order componentwise bound on the direct solve and the output
    maps: the rounding of every matrix entry magnified by ``|Z^-1| |Z|``; typically 3 to
    30 times the actual error); it is the limit of the second-order formulation itself,
    which ``"auto"`` and ``"direct"`` share.  It is relative to the largest response in
    the same units (outputs of one unit per input of one unit) at those frequencies.
    Above 1e-8 a warning, above 1e-2 a ValueError.
    """
    if isinstance(method, dict):
        raise TypeError(f"{MODEL}: frf's second argument is method; parameters are keywords: "
                        f"frf(f_hz, **{method!r}) or frf(f_hz, name=value)")
    if method not in ("auto", "condensed", "residue", "direct"):
        raise ValueError(f"{MODEL}: method must be 'auto', 'condensed', 'residue' or "
                         f"'direct', got {method!r}")
    f = _frequencies(f_hz)
    p, shape = _values(params)
    return _evaluate(f, p, shape, method)


def _evaluate(f, p, shape, method):
    """:func:`frf` of validated frequencies and parameters, with its precision warning."""
    with _one_blas_thread():
        H, est = _frf_batch(f, p, shape, method)
    if not np.all(est <= _WARN_ERROR):
        _precision_warning(f, p, shape, est)
    return H


def _frf_batch(f, p, shape, method, min_sets=8):
    """Split a large batch over the machine's cores (threads: numpy releases the GIL)."""
    n_sets = int(np.prod(shape)) if shape else 1
    if n_sets < 2 * min_sets:     # fewer than two workers' worth: no pool (one set: hot path)
        return _frf(f, p, shape, method)
    import os
    workers = min(os.cpu_count() or 1, 8, n_sets // min_sets)
    if workers < 2:
        return _frf(f, p, shape, method)
    from concurrent.futures import ThreadPoolExecutor
    flat = [np.broadcast_to(a, shape).reshape(-1) for a in p]
    parts = np.array_split(np.arange(n_sets), workers)
    with ThreadPoolExecutor(workers) as pool:
        futures = [pool.submit(_frf, f, [a[idx] for a in flat], (idx.size,), method, idx, shape)
                   for idx in parts]
        results = [fu.result() for fu in futures]
    H = np.concatenate([r[0] for r in results], axis=0)
    est = np.concatenate([r[1] for r in results], axis=0)
    return H.reshape(shape + H.shape[1:]), est.reshape(shape)


def _where(index=None, full=()):
    """``at(k)``: `` at batch index (i, ...)`` of the k-th set of a part of the batch
    (``index``: the part's flat indices in the batch of shape ``full``); "" for one set."""
    def at(k):
        if not full:
            return ""
        g = int(k if index is None else index[k])
        return f" at batch index {tuple(int(i) for i in np.unravel_index(g, full))}"
    return at


def _frf(f, p, shape, method="auto", index=None, full=None):
    """Response of the parameter sets ``p`` (batch ``shape``) at ``f`` [Hz] and each set's
    estimated relative error (:func:`_probe`); a ValueError, naming the set, where double
    precision cannot give it.  ``index``, ``full``: this part's place in the whole batch."""
    at = _where(index, shape if full is None else full)
    with np.errstate(all="ignore"):      # every overflow, x/0 and 0/0 is checked for below
        s = 2j * np.pi * f
        local = _local(shape, p)
        mck = _mck(shape, p, local)
        *mats, Y = mck
        every = method == "auto" and f.size <= _SMALL_GRID
        probe = np.arange(f.size) if every else _probe_index(f)
        try:
            ref, e = _probe(s[probe], mats, Y)
        except np.linalg.LinAlgError:
            Zp = _dynamic(s[probe][:, None, None], mats)[0]
            fin = np.isfinite(Zp).all(axis=(-2, -1))
            if not np.all(fin):                      # an overflow, not a singularity
                _refuse(f[probe], p, shape, np.where(fin, 0.0, _INF), mck, at)
            _singular(Zp, s[probe], at)
        est = np.max(e, axis=-1)
        if not np.all(est <= _MAX_ERROR):
            _refuse(f[probe], p, shape, e, mck, at)
        if every:     # a short grid: the direct solve at each frequency, bounded at each
            _require_finite_response(ref, f, p, shape, at)
            return ref, est
        if method == "direct":
            H = _direct(s, mats, Y, at)
            _require_finite_response(H, f, p, shape, at)
            return H, est
        wide = method == "condensed" or method == "auto" and len(STATES) > _CONDENSED_FROM
        st = _structure(local) if wide else None
        if isinstance(st, dict):
            H = _condensed_checked(s, local, mats, Y, st, at)
            bad = ~(_residue_error(H, ref, probe) < 1e-10)
            if not np.any(bad):
                return H, est
            if method == "condensed":
                k = int(np.argmax(np.reshape(bad, -1)))
                raise ValueError(f"{MODEL}: method='condensed' is not accurate for "
                                 f"{_the_set(at, k)} against the direct solve at f = "
                                 f"{[float(x) for x in f[probe]]} Hz (tolerance 1e-10); "
                                 f"method='auto' solves that set directly")
            H = _direct_sets(H, bad, s, mats, Y, at)
            _require_finite_response(H, f, p, shape, at)
            return H, est
        elif method == "condensed":
            raise ValueError(f"{MODEL}: method='condensed' needs bodies with diagonal "
                             f"matrices and a mass of their own, components whose internal "
                             f"dofs are not coupled to each other, acting on the bodies "
                             f"through at most {_MAX_ATTACH} attachment coordinates; here {st} "
                             f"(use 'auto')")
        try:
            A, B, _, _, Cp, Dp, _, _ = _ss_raw(shape, *p, mck=mck, full=False)
        except ValueError:
            if method == "residue":
                raise
            H = _direct(s, mats, Y, at)      # the reduction is singular; this is not
            _require_finite_response(H, f, p, shape, at)
            return H, est
        if A.shape[-1] == 0:  # a static model: no dynamics, outputs are D u for every s
            return sum(s ** k * Dp[k][..., None] for k in _ORDERS), est
        H, cond = _residue(s, A, B, Cp, Dp)
        err = _residue_error(H, ref, probe)
        finite = np.all(np.isfinite(H), axis=(-3, -2, -1))
        bad = (cond > _COND_MAX) | ~(err < 1e-10) | ~finite
        if not np.any(bad):
            return H, est
        if not np.all(finite):        # a pole on the grid: the direct solve names it
            k = int(np.argmin(np.reshape(finite, -1)))
            idx = np.unravel_index(k, shape) if shape else ()
            nf = ~np.all(np.isfinite(H[idx]), axis=(-3, -2))
            _direct(s[nf], [m_[idx] for m_ in mats], [y[idx] if y.ndim > 2 else y for y in Y],
                    lambda j: at(k))
        if method == "residue":
            k = int(np.argmax(np.reshape(bad, -1)))
            ek, ck = float(np.reshape(err, -1)[k]), float(np.reshape(cond, -1)[k])
            raise ValueError(f"{MODEL}: method='residue' is not accurate for "
                             f"{_the_set(at, k)}: against the direct solve its error is "
                             f"{ek:.1e} of the peak at f = {[float(x) for x in f[probe]]} Hz "
                             f"(tolerance 1e-10; eigenvector condition {ck:.1e}, accepted up "
                             f"to {_COND_MAX:.0e}); method='auto' falls back to another "
                             f"solve there")
        # the sets the residue sum cannot give: condensed where the model allows it and
        # the probes accept it (much cheaper than the direct solve), else directly
        st = _structure(local)
        if isinstance(st, dict):
            sub = np.nonzero(bad) if shape else ()
            Hc = _condensed_checked(s, [h[sub] for h in local], [m[sub] for m in mats],
                                    [y[sub] if y.ndim > 2 else y for y in Y], st,
                                    _subset(at, bad))
            H[sub] = Hc
            bad = bad & ~(_residue_error(H, ref, probe) < 1e-10)
        if np.any(bad):
            H = _direct_sets(H, bad, s, mats, Y, at)
        _require_finite_response(H, f, p, shape, at)
        return H, est


def _subset(at, mask):
    """``at`` for the sets ``mask`` selects (their k-th is the batch's flat index ...)."""
    flat = np.flatnonzero(mask)
    return (lambda k: at(int(flat[k]))) if np.ndim(mask) else at


def _direct_sets(H, bad, s, mats, Y, at):
    """``H`` with the sets the batch mask ``bad`` flags solved directly at every frequency
    (a single set: ``bad`` is a scalar)."""
    if not np.ndim(bad):
        return _direct(s, mats, Y, at)
    idx = np.nonzero(bad)
    H[idx] = _direct(s, [m[idx] for m in mats], [y[idx] if y.ndim > 2 else y for y in Y],
                     _subset(at, bad))
    return H


def _residue_error(H, ref, probe):
    """Per set, the largest deviation of ``H[..., probe]`` from the direct solve ``ref``,
    relative to each entry's largest magnitude over the probes (plus 1e-12 of the set's)."""
    mag = np.abs(ref)
    scale = (np.max(mag, axis=-1, keepdims=True)
             + 1e-12 * np.max(mag, axis=(-3, -2, -1), keepdims=True) + 1e-300)
    return np.max(np.abs(H[..., probe] - ref) / scale, axis=(-3, -2, -1))


# ---- the condensed path ---------------------------------------------------------------
# Bodies whose own matrices are diagonal (modal carbodies, rigid bodies) keep their dofs;
# every other dof belongs to a component (a damper's node, a spring's surge mass) and is
# condensed at each frequency, exactly and elementwise, as no two of them are coupled.
# What the components leave on the bodies is low rank: it acts through a few attachment
# coordinates a = U q_B (the distinct rows of L that the components see), so the bodies'
# dynamic stiffness D + U^T W(s) U is solved with the push-through form of the Woodbury
# identity, an r x r solve per frequency (r = 2 for the reference vehicle).  A first-order
# bound on the rounding of every step is carried along; at a frequency where it exceeds
# _BOUND (an undamped body mode at resonance, a near-singular pivot) the direct solve is used.

_MAX_ATTACH = 3          # attachment coordinates beyond which the model is not condensed
_BOUND = 1e-11           # error bound accepted at a frequency (the contract is 1e-10)
_COND_MAX = 1e5          # eigenvector condition above which a residue sum is not used: in
                         # random sets scaled 10^U(-4, 4) every residue sum off by more than
                         # 1e-10 between the probes (up to 2e-8) had a condition >= 1.4e5
_CONDENSED_FROM = 100    # auto condenses above this many states (measured, benchmarks/run.py
                         # section 2c: the residue sum wins at 36 and 52 states, they tie at
                         # 84, the condensed path is 1.4x faster at 148 and 3x at 420)
_STRUCTURES = {}         # pattern of the local matrices -> structure (or None)


def _blocks(pattern):
    """Groups of local coordinates coupled by the local matrices (a component's, a mode's)."""
    label = np.full(pattern.shape[0], -1)
    groups = []
    for i in range(pattern.shape[0]):
        if label[i] >= 0:
            continue
        label[i], stack, group = len(groups), [i], [i]
        while stack:
            for j in np.flatnonzero(pattern[stack.pop()]):
                if label[j] < 0:
                    label[j] = len(groups)
                    stack.append(j)
                    group.append(j)
        groups.append(np.sort(np.array(group)))
    return groups


def _structure_of(pattern, massive):
    """The condensed path's index maps for a pattern of the local matrices (``massive``:
    the local coordinates with a mass of their own), or why the model is not of its form
    (a str)."""
    n = len(DOFS)
    m = _L.shape[1] - n
    if n == 0:
        return "it has no dofs"
    pattern = pattern | pattern.T
    body_loc, body_dof, comp = [], [], []
    for g in _blocks(pattern):
        Lg = _L[g]
        dofs = np.argmax(Lg != 0, axis=1)
        one = (np.count_nonzero(Lg, axis=1) == 1) & (Lg[np.arange(g.size), dofs] == 1.0)
        diag = not np.any(pattern[np.ix_(g, g)] & ~np.eye(g.size, dtype=bool))
        if (diag and np.all(one) and np.all(dofs < n) and np.unique(dofs).size == g.size
                and np.all(massive[g])):      # a Node (no mass) is a component's dof
            body_loc += list(g)
            body_dof += list(dofs)
        else:
            comp.append(g)
    B = np.unique(np.array(body_dof, int))
    inner = np.setdiff1d(np.arange(n), B)
    if not comp:
        return "it has no components besides its bodies"
    cl = np.concatenate(comp)
    LB = _L[cl][:, B]
    U, cols = [], []
    for k in range(cl.size):
        row = LB[k]
        for j, u in enumerate(U):
            sign = 1.0 if np.array_equal(row, u) else -1.0 if np.array_equal(row, -u) else 0.0
            if sign:
                cols.append((j, sign))
                break
        else:
            if not np.any(row):
                cols.append(None)
                continue
            if len(U) == _MAX_ATTACH:
                return (f"its components act on its bodies through more than {_MAX_ATTACH} "
                        f"distinct attachment coordinates (points or combinations of dofs)")
            U.append(row.copy())
            cols.append((len(U) - 1, 1.0))
    r, nI = len(U), inner.size
    G = np.zeros((cl.size, r))
    for k, c in enumerate(cols):
        if c is not None:
            G[k, c[0]] = c[1]
    T = np.hstack([G, _L[cl][:, inner], _L[cl][:, n:]])
    pt = (abs(T).T @ pattern[np.ix_(cl, cl)] @ abs(T)) > 0      # pattern of T^T H T
    a_, i_, u_ = np.arange(r), r + np.arange(nI), r + nI + np.arange(m)
    coupled = pt[np.ix_(i_, i_)] & ~np.eye(nI, dtype=bool)
    if np.any(coupled):                      # not condensable elementwise
        i, j = (int(x[0]) for x in np.nonzero(coupled))
        return (f"its internal dofs {DOFS[inner[i]]!r} and {DOFS[inner[j]]!r} (dofs without a "
                f"body of their own) are coupled to each other")
    pa, pi = np.nonzero(pt[np.ix_(a_, i_)].T)[::-1]            # attachment-internal pairs
    qi, qu = np.nonzero(pt[np.ix_(i_, u_)])                     # internal-input pairs
    kinds = {}                   # internal dofs with the same pairs may be merged
    for i in range(nI):
        kinds.setdefault((tuple(pa[pi == i]), tuple(qu[qi == i])), []).append(i)
    sel = np.zeros((len(body_loc), B.size))
    sel[np.arange(len(body_loc)), np.searchsorted(B, body_dof)] = 1.0
    return {"B": B, "I": inner, "r": r, "m": m, "U": np.array(U).reshape(r, B.size),
            "T": T, "cl": cl, "body_loc": np.array(body_loc, int), "sel": sel,
            "pa": pa, "pi": pi, "qi": qi, "qu": qu,
            "kinds": [(np.array(v), np.flatnonzero(pi == v[0]), np.flatnonzero(qi == v[0]))
                      for v in kinds.values()],
            "pairs_of": [np.flatnonzero(pi == i) for i in range(nI)],
            "inputs_of": [np.flatnonzero(qi == i) for i in range(nI)], "reduced": {}}


def _structure(local):
    """:func:`_structure_of` for the local matrices ``local`` (any set's nonzero), cached."""
    nz = [np.any(h != 0, axis=tuple(range(h.ndim - 2))) if h.ndim > 2 else h != 0
          for h in local]
    pattern = nz[0] | nz[1] | nz[2]
    massive = np.diagonal(nz[0]).copy()
    key = np.packbits(pattern).tobytes() + np.packbits(massive).tobytes()
    if key not in _STRUCTURES:
        _STRUCTURES[key] = _structure_of(pattern, massive)
    return _STRUCTURES[key]


def _merge(st, cI, cA, cU):
    """Internal dofs that are copies (same pairs, same coefficients in every set: the four
    springs of a bogie) condensed once: each internal dof's representative and the index
    maps of the representatives' pairs, weighted by the copies (cached per partition)."""
    owner = np.arange(st["I"].size)
    for idx, pairs, inputs in st["kinds"]:
        if idx.size == 1:
            continue
        parts = [cI[..., idx]]
        parts += [cA[..., np.array([st["pairs_of"][i][j] for i in idx])]
                  for j in range(pairs.size)]
        parts += [cU[..., np.array([st["inputs_of"][i][j] for i in idx])]
                  for j in range(inputs.size)]
        sig = np.ascontiguousarray(np.concatenate([x.reshape(-1, idx.size) for x in parts]).T)
        seen = {}
        for k, i in enumerate(idx):
            owner[i] = seen.setdefault(sig[k].tobytes(), i)
    key = owner.tobytes()
    red = st["reduced"].get(key)
    if red is None:
        red = st["reduced"][key] = _reduced(st, owner)
    return red


def _reduced(st, owner):
    """The condensed path's pair maps for the representatives ``owner`` names."""
    r, m, pa, pi, qi, qu = st["r"], st["m"], st["pa"], st["pi"], st["qi"], st["qu"]
    rep = np.unique(owner)
    mult = np.array([np.count_nonzero(owner == i) for i in rep], float)
    where = {int(i): k for k, i in enumerate(rep)}
    P = np.array([p for i in rep for p in st["pairs_of"][i]], int)
    Q = np.array([q for i in rep for q in st["inputs_of"][i]], int)
    lp = np.array([where[int(pi[p])] for p in P], int)      # each pair's representative
    lq = np.array([where[int(qi[q])] for q in Q], int)
    pp = [(x, y) for x in range(P.size) for y in range(P.size) if lp[x] == lp[y]]
    pq = [(x, y) for x in range(P.size) for y in range(Q.size) if lp[x] == lq[y]]
    SW = np.zeros((r * r, len(pp)))
    for k, (x, y) in enumerate(pp):
        SW[pa[P[x]] * r + pa[P[y]], k] = mult[lp[x]]
    SG = np.zeros((r * m, len(pq)))
    for k, (x, y) in enumerate(pq):
        SG[pa[P[x]] * m + qu[Q[y]], k] = mult[lp[x]]
    SI = np.zeros((rep.size, P.size))
    SI[lp, np.arange(P.size)] = 1.0
    E = np.zeros((owner.size, rep.size))
    E[np.arange(owner.size), [where[int(i)] for i in owner]] = 1.0
    two = lambda pairs, k: np.array([t[k] for t in pairs], int)
    return {"rep": rep, "P": P, "Q": Q, "lp": lp, "lq": lq, "qu": qu[Q], "pa": pa[P],
            "pp1": two(pp, 0), "pp2": two(pp, 1), "pq1": two(pq, 0), "pq2": two(pq, 1),
            "SW": SW, "SG": SG, "SI": SI, "E": E}


def _inv(z, square=False):
    """``1 / z`` elementwise in real arithmetic (numpy's complex division is 4x slower);
    with ``square``, also ``1 / |z|^2``.  Where ``|z|^2`` is not a normal double (``|z|``
    beyond 1.3e154 or below 1.5e-154) both are NaN: flagged, solved directly."""
    d = z.real * z.real
    d += z.imag * z.imag
    if d.size and not (d.min() >= _TINY and d.max() <= _HUGE):
        d[~((d >= _TINY) & (d <= _HUGE))] = np.nan     # |z|^2 out of range: not a result
    np.reciprocal(d, out=d)
    out = np.empty_like(z)
    np.multiply(z.real, d, out=out.real)
    np.multiply(z.imag, d, out=out.imag)
    np.negative(out.imag, out=out.imag)
    return (out, d) if square else out


def _apply(S, X, axis):
    """``S`` (..., k, j) real applied to axis ``axis`` (negative, of length j) of complex
    ``X``, the trailing axes after it flattened into one real BLAS product."""
    X = np.ascontiguousarray(X)
    cut = X.ndim + axis
    tail, lead = X.shape[cut + 1:], X.shape[:cut]
    if X.size == 0:                         # no pairs: nothing to add
        return np.zeros(np.broadcast_shapes(S.shape[:-2], lead) + (S.shape[-2],) + tail,
                        complex)
    out = (S @ X.reshape(lead + (X.shape[cut], -1)).view(np.float64)).view(np.complex128)
    return out.reshape(out.shape[:-2] + (S.shape[-2],) + tail)


def _zc(c, w, w2):
    """``k + j w c - w^2 m`` for coefficients ``c`` (3, ..., j) [K, C, M] at w (f,)."""
    out = np.empty(c.shape[1:] + w.shape, complex)
    np.multiply(c[2][..., None], w2, out=out.real)
    np.subtract(c[0][..., None], out.real, out=out.real)
    np.multiply(c[1][..., None], w, out=out.imag)
    return out


def _zct(c, w, w2):
    """:func:`_zc` and :func:`_zt` of a diagonal sharing their products (its entries are
    >= 0, as the diagonal of a positive semidefinite matrix is; otherwise computed apart)."""
    if np.any(c < 0):
        return _zc(c, w, w2), _zt(c, w, w2)
    mw = c[2][..., None] * w2
    out = np.empty(mw.shape, complex)
    np.subtract(c[0][..., None], mw, out=out.real)
    np.multiply(c[1][..., None], w, out=out.imag)
    mw += c[0][..., None]
    mw += out.imag
    return out, mw


def _zt(c, w, w2):
    """``|k| + w |c| + w^2 |m|`` (the terms of :func:`_zc`): (..., j, f)."""
    c = abs(c)
    out = c[2][..., None] * w2
    out += c[0][..., None]
    out += c[1][..., None] * w
    return out


def _condensed(s, local, Y, st):
    """Outputs per unit input (*batch, o, i, f) by the condensed path, and per frequency
    a first-order bound on its relative error (*batch, f).

    The bound follows the rounding of the solve, each step relative to the terms it sums:
    the pivots ``z`` of the internal dofs and ``D`` of the bodies (``(|k| + w|c| +
    w^2|m|) / |z|``), the condensed attachment stiffness ``W`` and forces ``G``, ``A = I +
    W P`` and the r x r solve (its condition).  The output sums that follow (``-(Q D^-1) y
    + Y_u``, a stroke's body-minus-track) are not in it: like the residue sum's, they are
    judged against the direct solve at the probe frequencies.  Frequencies are taken in
    chunks that keep the work arrays in cache; the bodies' part is computed once when
    every set shares it.
    """
    B, inner, r, m, U, T, cl = (st[k] for k in ("B", "I", "r", "m", "U", "T", "cl"))
    nI, nB, n = inner.size, B.size, len(DOFS)
    bs = local[0].shape[:-2]
    nb = len(bs)
    att = np.stack([T.T @ h[..., cl[:, None], cl[None, :]] @ T for h in local[::-1]])
    dia = np.stack([h[..., st["body_loc"], st["body_loc"]] @ st["sel"] for h in local[::-1]])
    iI = r + np.arange(nI)
    cI = att[..., iI, iI]                                   # (3, *b, nI): K, C, M
    cA = att[..., st["pa"], r + st["pi"]]
    cU = att[..., r + st["qi"], r + nI + st["qu"]]
    red = _merge(st, cI, cA, cU)
    a_ = np.arange(r)
    c = {"R": cI[..., red["rep"]], "P": cA[..., red["P"]], "Q": cU[..., red["Q"]],
         "AA": att[..., np.repeat(a_, r), np.tile(a_, r)],
         "AU": att[..., np.repeat(a_, m), r + nI + np.tile(np.arange(m), r)]}
    if nb and np.all(dia == dia.reshape((3, -1, nB))[:, :1].reshape((3,) + (1,) * nb + (nB,))):
        dia = dia.reshape((3, -1, nB))[:, 0]                # one body part for every set
    o = Y[_ORDERS[0]].shape[-2]
    Yq, Yu = [], []
    for p in _ORDERS:
        y = Y[p]
        if y.ndim > 2 and np.all(y == y.reshape((-1,) + y.shape[-2:])[:1]):
            y = y.reshape((-1,) + y.shape[-2:])[0]
        Yq.append(y[..., :, :n])
        Yu.append(y[..., :, n:])
    Q = [(yq[..., B][..., :, None, :] * U[None, :, :]).reshape(yq.shape[:-2] + (o * r, nB))
         for yq in Yq]
    Yi = [yq[..., inner] @ red["E"] for yq in Yq]
    nf = s.size
    H = np.empty(bs + (o, m, nf), complex)
    err = np.empty(bs + (nf,))
    nsets = int(np.prod(bs)) if bs else 1
    height = max(1, nB, red["rep"].size, red["P"].size, r * max(r, m), o * r * len(_ORDERS))
    chunk = max(64, 2 ** 16 // (nsets * height))     # work arrays of about 1 MiB at most
    w_all = np.ascontiguousarray(s.imag)
    for k in range(0, nf, chunk):
        w = w_all[k:k + chunk]
        H[..., k:k + chunk], err[..., k:k + chunk] = _condensed_chunk(
            w, c, dia, red, st, Q, Yi, Yu, bs, o)
    return H, err


def _condensed_chunk(w, c, dia, red, st, Qo, Yi, Yu, bs, o):
    """:func:`_condensed` at the frequencies ``w`` [rad/s] (one chunk)."""
    r, m, U = st["r"], st["m"], st["U"]
    nB, nf = st["B"].size, w.size
    w2 = w * w
    zI, tI = _zct(c["R"], w, w2)                          # (*b, nR, f) value, terms
    vaI = _zc(c["P"], w, w2)                                # (*b, nP, f)
    vIu = _zc(c["Q"], w, w2)                                # (*b, nQ, f)
    izI = _inv(zI)
    kI = tI * abs(izI)                                      # the pivots' amplification
    t = vaI * izI[..., red["lp"], :]                        # coupling / pivot per pair
    err = np.max(kI, axis=-2, initial=0.0)
    H = np.zeros(bs + (o, m, nf), complex)
    s_pow = {0: 1.0, 1: 1j * w, 2: -w2}
    if r:
        Zaa, Zau = _zc(c["AA"], w, w2), _zc(c["AU"], w, w2)   # (*b, r*r, f), (*b, r*m, f)
        Dz, tD = _zct(dia, w, w2)                           # (*b?, nB, f)
        Dinv, d2 = _inv(Dz, True)
        rD = tD * d2                    # |terms| / |D|^2: Pw's rounding; times |terms|,
        eD2 = np.max(rD * tD, axis=-2)  # the relative rounding of 1/D, squared
        tw = t[..., red["pp1"], :] * vaI[..., red["pp2"], :]
        tg = t[..., red["pq1"], :] * vIu[..., red["pq2"], :]
        W = Zaa - _apply(red["SW"], tw, -2)
        Gu = Zau - _apply(red["SG"], tg, -2)
        # absolute rounding of W, G: their terms, each condensed term by its pivot
        eW = _zt(c["AA"], w, w2) + red["SW"] @ (abs(tw) * (2 + kI[..., red["lp"][red["pp1"]], :]))
        eG = _zt(c["AU"], w, w2) + red["SG"] @ (abs(tg) * (2 + kI[..., red["lp"][red["pq1"]], :]))
        UU = (U[:, None, :] * U[None, :, :]).reshape(r * r, nB)
        Pw = _apply(UU, Dinv, -2)                           # (*b?, r*r, f)
        eP = 2 * abs(UU) @ rD               # absolute rounding of Pw (|terms| >= |D|)
        aW, aP = abs(W), abs(Pw)
        A, eA = [], []
        for i in range(r):
            for j in range(r):
                A.append(sum(W[..., i * r + t, :] * Pw[..., t * r + j, :] for t in range(r))
                         + (1.0 if i == j else 0.0))
                eA.append(sum(eW[..., i * r + t, :] * aP[..., t * r + j, :]
                              + aW[..., i * r + t, :] * eP[..., t * r + j, :]
                              for t in range(r)))
        y, cond = _solve_list(A, [Gu[..., j::m, :] for j in range(m)], r)
        rel = np.max(np.stack([e / (abs(x) + 1e-300) for e, x in zip(eA, A)]), axis=0)
        rel = np.maximum(rel, np.max(eG / (abs(Gu) + 1e-300), axis=-2))
        err = err + cond * rel + np.sqrt(eD2)
        # outputs on the bodies: -sum_b y_ob D_b^-1 (U^T y)_b = -(Qo Dinv) y per order
        Mq = None
        for p, qo in zip(_ORDERS, Qo):
            mq = _apply(qo, Dinv, -2)                       # (*b?, o*r, f)
            mq = mq if p == 0 else mq * s_pow[p]
            Mq = mq if Mq is None else Mq + mq
        Mq = Mq.reshape(Mq.shape[:-2] + (o, r, nf))
        for j in range(m):
            for t in range(r):
                H[..., j, :] -= Mq[..., :, t, :] * y[j][..., t:t + 1, :]
    for p, yu in zip(_ORDERS, Yu):
        H += yu[..., None] * s_pow[p] if p else yu[..., None]
    if any(np.any(yi) for yi in Yi):      # outputs on internal dofs: q_I = -(v a + v_u) / z
        num = np.zeros(bs + (red["rep"].size, m, nf), complex)
        if r:                 # a = U x_B = -Pw y
            for j in range(m):
                a = -sum(Pw[..., red["pa"] * r + t, :] * y[j][..., t, :][..., None, :]
                         for t in range(r))
                num[..., :, j, :] += _apply(red["SI"], vaI * a, -2)
        num[..., red["lq"], red["qu"], :] += vIu
        qI = num * (-izI)[..., :, None, :]
        for p, yi in zip(_ORDERS, Yi):
            h = np.einsum("...oi,...imf->...omf", yi, qI)
            H += h * s_pow[p] if p else h
    return H, err * _EPS


def _solve_list(A, b, r):
    """``A^-1 b`` per frequency for ``A`` a row-major list of r*r arrays (..., f) and ``b`` a
    list over right-hand sides of (..., r, f); returns the solutions (a list like ``b``)
    and the 1-norm condition of ``A`` (r <= 2 in closed form)."""
    if r == 1:
        ia = _inv(A[0])
        return [x * ia[..., None, :] for x in b], np.ones(ia.shape)
    if r == 2:
        a, bb, cc, d = A
        idet = _inv(a * d - bb * cc)
        aa, ab, ac, ad = abs(a), abs(bb), abs(cc), abs(d)
        cond = np.maximum(aa + ac, ab + ad) * np.maximum(ad + ac, ab + aa) * abs(idet)
        out = []
        for x in b:
            x0, x1 = x[..., 0, :], x[..., 1, :]
            out.append(np.stack([(d * x0 - bb * x1) * idet, (a * x1 - cc * x0) * idet],
                                axis=-2))
        return out, cond
    Am = np.moveaxis(np.stack(A, axis=-2).reshape(A[0].shape[:-1] + (r, r, -1)), -1, -3)
    try:
        Ai = np.linalg.inv(Am)                                  # (..., f, r, r)
    except np.linalg.LinAlgError:      # a singular frequency: NaN, solved directly there
        Ai = np.full(Am.shape, np.nan, complex)
    out = [np.moveaxis((Ai @ np.moveaxis(x, -1, -2)[..., None])[..., 0], -2, -1) for x in b]
    cond = np.linalg.norm(Am, 1, axis=(-2, -1)) * np.linalg.norm(Ai, 1, axis=(-2, -1))
    return out, cond


def _condensed_checked(s, local, mats, Y, st, at):
    """:func:`_condensed`, with the direct solve at every frequency of a set whose error
    bound there exceeds ``_BOUND`` or whose response is not finite."""
    H, err = _condensed(s, local, Y, st)
    bad = ~(err <= _BOUND) | ~np.all(np.isfinite(H), axis=(-3, -2))
    if not np.any(bad):
        return H
    if bad.ndim == 1:
        H[..., bad] = _direct(s[bad], mats, Y, at)
        return H
    for k in np.flatnonzero(np.any(bad.reshape(-1, bad.shape[-1]), axis=-1)):
        idx = np.unravel_index(k, bad.shape[:-1])
        fb = bad[idx]
        Hk = H[tuple(int(i) for i in idx)]          # a view of the set's response
        Hk[..., fb] = _direct(s[fb], [x[idx] for x in mats],
                              [y[idx] if y.ndim > 2 else y for y in Y], lambda j: at(int(k)))
    return H

def _set_values(p, shape, k):
    """The parameter values (floats) of the k-th (flat) set of a batch."""
    if not shape:
        return [float(a) for a in p]
    i = np.unravel_index(k, shape)
    return [float(np.broadcast_to(a, shape)[i]) for a in p]


def _estimate(values, s):
    """The error bound of :func:`_probe` (per frequency ``s``) for one parameter set; inf
    where it cannot be computed."""
    with np.errstate(all="ignore"):
        try:
            mck = _mck_raw((), *values)
        except OverflowError:
            return np.full(s.shape, _INF)
        try:
            e = _probe(s, mck[:6], mck[6])[1]
        except np.linalg.LinAlgError:          # frequency by frequency: inf where singular
            e = np.full(s.shape, _INF)
            for j in range(s.size):
                try:
                    e[j] = _probe(s[j:j + 1], mck[:6], mck[6])[1][0]
                except np.linalg.LinAlgError:
                    pass
    return np.where(np.isnan(e), _INF, e)


def _culprits(values, bad):
    """Which parameters make ``bad(values)`` true: those whose default alone clears it,
    else the ones furthest (in decades) from their defaults."""
    names = list(PARAMETERS)

    def show(j):
        d = PARAMETERS[names[j]]
        return (f"parameter {names[j]!r} = {values[j]:.3g} [{UNITS[names[j]]}]"
                + (f" (default {d:.3g})" if d is not None else ""))

    alone = []
    for j, name in enumerate(names):
        d = PARAMETERS[name]
        if d is None or d == values[j]:
            continue
        trial = list(values)
        trial[j] = d
        if not bad(trial):
            alone.append(j)
    if alone:
        return (f"caused by {' or '.join(show(j) for j in alone)} (with "
                f"{'it' if len(alone) == 1 else 'any one of them'} at its default it does "
                f"not happen)")
    far = sorted(((abs(float(np.log10(values[j] / PARAMETERS[n]))), j)
                  for j, n in enumerate(names)
                  if PARAMETERS[n] and values[j] > 0 and PARAMETERS[n] > 0), reverse=True)
    far = [j for decades, j in far[:3] if decades >= 1]
    if far:
        return ("no one parameter alone causes it; the values furthest from their defaults: "
                + ", ".join(show(j) for j in far))
    return "it happens at (or near) the default values"


def _finite_at(values, raw):
    """Whether ``raw((), *values)`` (``_mck_raw`` or ``_ss_raw``) is finite throughout."""
    with np.errstate(all="ignore"):
        try:
            out = raw((), *values)
        except OverflowError:
            return False
        except (ValueError, np.linalg.LinAlgError):
            return True                    # another error, not an overflow
    arrays = [a for a in out if a is not None and not isinstance(a, (tuple, list))]
    arrays += [a for t in out if isinstance(t, (tuple, list)) for a in t if a is not None]
    return all(np.all(np.isfinite(a)) for a in arrays)


def _require_finite(arrays, p, shape, raw, what):
    """Raise unless every set's ``arrays`` are finite, naming the set and the parameters."""
    ok = True
    for a in arrays:
        a = np.asarray(a)
        fin = np.isfinite(a).reshape(a.shape[:len(shape)] + (-1,)).all(axis=-1)
        ok = ok & fin
    if np.all(ok):
        return
    _overflow(p, shape, int(np.argmin(np.reshape(ok, -1))), raw, what)


def _overflow(p, shape, k, raw=None, what="matrices"):
    """Raise the overflow error of the k-th set of ``raw`` (default ``_mck_raw``)."""
    raw = _mck_raw if raw is None else raw
    values = _set_values(p, shape, k)
    raise ValueError(f"{MODEL}: the model's {what} overflow double precision (beyond "
                     f"{_HUGE:.3g}, a product of parameters) for "
                     f"{_the_set(_where(None, shape), k)}; "
                     f"{_culprits(values, lambda v: not _finite_at(v, raw))}")


def _mck(shape, p, local=None):
    """``_mck_raw``, with Python's OverflowError (a float ``x ** 2`` beyond 1.8e308, where
    numpy gives inf) made the overflow error; call inside ``np.errstate``."""
    try:
        return _mck_raw(shape, *p, local=local)
    except OverflowError:        # scalar parameters: every set alike
        _overflow(p, shape, 0)


def _local(shape, p):
    """``_local_raw`` with :func:`_mck`'s overflow error; call inside ``np.errstate``."""
    try:
        return _local_raw(shape, *p)
    except OverflowError:
        _overflow(p, shape, 0)


def _require_finite_response(H, f, p, shape, at):
    """Raise unless the response ``H`` (*batch, o, i, f) is finite, naming set, frequency."""
    fin = np.isfinite(H)
    if np.all(fin):
        return
    bad = ~fin.all(axis=(-3, -2))                    # (*batch, f)
    k, j = np.unravel_index(int(np.argmax(bad.reshape(-1))), (-1, f.size)
                            if shape else (1, f.size))
    raise ValueError(f"{MODEL}: the response overflows double precision at f = "
                     f"{float(f[j]):g} Hz for {_the_set(at, int(k))} "
                     f"({_set_text(_set_values(p, shape, int(k)))}); use lower frequencies")


def _the_set(at, k):
    """``the parameter set at batch index (i, ...)``, or ``these parameters`` for one set."""
    where = at(k)
    return f"the parameter set{where}" if where else "these parameters"


def _set_text(values):
    return ", ".join(f"{n}={v:.3g}" for n, v in zip(PARAMETERS, values)
                     if PARAMETERS[n] != v) or "the defaults"


def _refuse(fp, p, shape, e, mck, at):
    """Raise for the first set whose estimated error ``e`` (*batch, probes) is above
    ``_MAX_ERROR``: an overflow of its matrices or of the frequencies, or a spread of
    scales beyond double precision; naming the set and the parameters."""
    est = np.max(e, axis=-1)
    k = int(np.argmax(~(np.reshape(est, -1) <= _MAX_ERROR)))
    values = _set_values(p, shape, k)
    where = _the_set(at, k)
    if not _finite_at(values, _mck_raw):
        raise ValueError(f"{MODEL}: the model's matrices overflow double precision (beyond "
                         f"{_HUGE:.3g}, a product of parameters) for {where}; "
                         f"{_culprits(values, lambda v: not _finite_at(v, _mck_raw))}")
    sp = 2j * np.pi * fp
    ek = _estimate(values, sp)
    j = int(np.argmax(ek))
    if not np.isfinite(ek[j]):
        sj = sp[j:j + 1]
        text = _culprits(values, lambda v: not np.all(np.isfinite(_estimate(v, sj))))
        raise ValueError(f"{MODEL}: the response overflows double precision at f = "
                         f"{float(fp[j]):g} Hz for {where} ({_set_text(values)}): its "
                         f"dynamic stiffness K + 2 pi j f C - (2 pi f)^2 M (or its outputs) "
                         f"exceed {_HUGE:.3g} there; use lower frequencies"
                         + ("" if text.startswith("it happens at") else f"; {text}"))
    text = _culprits(values, lambda v: not np.max(_estimate(v, sp)) <= _MAX_ERROR)
    raise ValueError(f"{MODEL}: frf cannot be computed in double precision for "
                     f"{where}: its stiffness, damping and mass scales spread so far that "
                     f"the response would be wrong by up to {float(ek[j]):.0e} of its "
                     f"largest value (estimated at f = {float(fp[j]):.4g} Hz; refused above "
                     f"{_MAX_ERROR:g}); {text}; an element that much stiffer or softer "
                     f"than those it meets is in effect rigid or absent: a value a few "
                     f"decades closer to the others can be computed")


def _precision_warning(f, p, shape, est):
    """Warn that the worst set of ``est`` is accurate only to its estimate."""
    import warnings
    flat = np.reshape(est, -1)
    k = int(np.argmax(flat))
    values = _set_values(p, shape, k)
    fp = f[_probe_index(f)]
    sp = 2j * np.pi * fp
    ek = _estimate(values, sp)
    j = int(np.argmax(ek))
    text = _culprits(values, lambda v: not np.max(_estimate(v, sp)) <= _WARN_ERROR)
    many = int(np.sum(~(flat <= _WARN_ERROR)))
    sets = (f" ({many} of {flat.size} parameter sets; the worst{_where(None, shape)(k)})"
            if shape else "")
    warnings.warn(f"{MODEL}: frf is accurate only to about {float(flat[k]):.0e} of the "
                  f"largest response in each unit{sets}: in double precision the model's "
                  f"stiffness, damping and mass scales spread too far (estimated at f = "
                  f"{float(fp[j]):.4g} Hz); "
                  f"{text}", UserWarning, stacklevel=_user_level())


def to_ss(outputs=None, **params):
    """python-control ``StateSpace`` with named states, inputs and outputs (scalar parameters).

    ``outputs``: names of the outputs to keep (default all), e.g. to leave out one that
    has no proper state space.  States are named after their coordinates and may be
    shifted by the inputs where damping joins a dof to an input; see :func:`abcd` and
    :func:`state_shift`.  Warns or refuses, as :func:`abcd`, when the state space's
    response is not accurate in double precision (for the outputs kept).
    """
    import control
    rows = _outputs_index(outputs)
    p, shape = _values(params, scalar=True)
    A, B, C, D, extra, mck = _ss_checked(shape, p)
    C, D, extra = C[rows], D[rows], [Dj[rows] for Dj in extra]
    _require_proper(C, extra, rows)
    _ss_precision(shape, p, (A, B, C, D), mck, rows)
    return control.ss(A, B, C, D, states=list(STATES), inputs=list(INPUTS),
                      outputs=[OUTPUTS[r] for r in rows], name=MODEL)


def to_frd(f_hz, **params):
    """python-control ``FrequencyResponseData`` of :func:`frf` (scalar parameters).

    ``f_hz`` [Hz] must be 1-D and strictly increasing (python-control's frequency axis).
    """
    import control
    f = _frequencies(f_hz)
    if np.any(np.diff(f) <= 0):
        k = int(np.argmax(np.diff(f) <= 0))
        raise ValueError(f"{MODEL}: to_frd needs strictly increasing f_hz [Hz]; f_hz[{k}] = "
                         f"{f[k]:g} is followed by {f[k + 1]:g}")
    p, shape = _values(params, scalar=True)
    H = _evaluate(f, p, shape, "auto")
    return control.frd(H, 2 * np.pi * f, inputs=list(INPUTS), outputs=list(OUTPUTS),
                       name=MODEL)


# -- sensitivities: d frf / d parameters -------------------------------------------------
# Uses the generated _local_sens (the derivatives of every local M, C, K entry) and its maps
# _N_SENS, _SENS_P (parameter), _SENS_H (0 M, 1 C, 2 K), _SENS_I, _SENS_J (local entry).

_SENS_ORDER = np.array([2, 1, 0])[_SENS_H]   # power of s multiplying each entry (M, C, K)
_SENS_FORCE = _SENS_H > 0                    # C and K entries also move the force outputs


def _wrt_index(wrt):
    """Parameter names of ``wrt`` (a name or a sequence of names) and their indices."""
    names = [wrt] if isinstance(wrt, str) else wrt
    try:
        names = list(names)
    except TypeError:
        raise TypeError(f"{MODEL}: wrt must be a parameter name or a list of them, got "
                        f"{_short(wrt)} ({type(wrt).__name__})") from None
    if not names:
        raise ValueError(f"{MODEL}: wrt is empty; expected parameter names, e.g. "
                         f"{list(PARAMETERS)[:2]}")
    keys = list(PARAMETERS)
    for name in names:
        if not isinstance(name, str):
            raise TypeError(f"{MODEL}: wrt must hold parameter names (str), got "
                            f"{_short(name)} ({type(name).__name__})")
        if name not in PARAMETERS:
            import difflib
            close = difflib.get_close_matches(name, keys, n=1)
            raise ValueError(f"{MODEL}: wrt names {name!r}, which is not a parameter"
                             + (f" (did you mean {close[0]!r}?)" if close else "")
                             + f"; known parameters: {keys}")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ValueError(f"{MODEL}: wrt names {twice} more than once; name each parameter "
                         f"once")
    return names, [keys.index(n) for n in names]


def sensitivity(f_hz, wrt, **params):
    """Exact derivatives of :func:`frf` by the parameters named in ``wrt``.

    Parameters
    ----------
    f_hz : array_like
        [Hz] frequencies, as in :func:`frf`.
    wrt : str or sequence of str
        Parameter names (keys of ``PARAMETERS``), each once.
    **params
        Parameter values, as in :func:`frf` (arrays broadcast into batch dimensions).

    Returns
    -------
    ndarray, complex
        ``dH[k] = d frf / d wrt[k]``, shape ``(len(wrt), *batch, n_outputs, n_inputs,
        n_f)``, in output units per input unit per unit of the parameter
        (``UNITS[wrt[k]]``), e.g. [m/s^2 / m / (N s/m)].

    Notes
    -----
    No finite differences: the derivatives of every component's local M, C, K entries
    are generated symbolically (``_local_sens``) and combined with the second-order
    form ``Z(s) X = -(Ku + s Cu + s^2 Mu)``, ``Z = K + s C + s^2 M``, ``H = sum_p s^p
    Y_p [X; I]``: ``dX = -Z^-1 dZ_full [X; I]``, so ``dH = -sum_e dh_e s^(p_e) (W
    L^T + P)[:, i_e] (L [X; I])[j_e, :]`` over the local entries ``e`` that hold the
    parameter, with ``W = sum_p s^p Y_p Z^-1`` (the outputs' response to forces on the
    dofs).  ``X`` and ``W`` come from one eigen-decomposition of the state matrix per
    parameter set (checked against the direct solve at the probe frequencies of
    :func:`frf`, and solved directly at every frequency where that check fails): a
    shared part of about two ``frf`` calls and about half a call per parameter on the
    reference vehicle (``benchmarks/sensitivity.py``), where a central difference costs
    two per parameter.  Accuracy and errors as :func:`frf` (the same precision bound,
    warning and refusal).
    """
    names, idx = _wrt_index(wrt)
    f = _frequencies(f_hz)
    p, shape = _values(params)
    with _one_blas_thread():
        dH, est = _sens(f, p, shape, idx)
    if not np.all(est <= _WARN_ERROR):
        _precision_warning(f, p, shape, est)
    return dH


def _sens(f, p, shape, idx):
    """:func:`sensitivity` of validated frequencies and parameters (and the estimate)."""
    at = _where(None, shape)
    with np.errstate(all="ignore"):
        s = 2j * np.pi * f
        mck = _mck_raw(shape, *p)
        *mats, Y = mck
        probe = _probe_index(f)
        try:
            _, e = _probe(s[probe], mats, Y)
        except np.linalg.LinAlgError:
            _singular(_dynamic(s[probe][:, None, None], mats)[0], s[probe], at)
        est = np.max(e, axis=-1)
        if not np.all(est <= _MAX_ERROR):
            _refuse(f[probe], p, shape, e, mck, at)
        n, m, no = mats[0].shape[-1], mats[5].shape[-1], len(OUTPUTS)
        out = np.zeros((len(idx),) + shape + (no, m, f.size), complex)
        # entries whose column is no dof and moves no force output add nothing
        live = np.any(_L[_SENS_I, :n] != 0, axis=1) | (
            np.any(_P[:, _SENS_I] != 0, axis=0) & _SENS_FORCE)
        groups = [np.nonzero((_SENS_P == k) & live)[0] for k in idx]
        used = [g for g, e in enumerate(groups) if e.size]
        if not used:
            return out, est                  # no entry holds these parameters
        sel = np.concatenate([groups[g] for g in used])
        starts = np.cumsum([0] + [groups[g].size for g in used])[:-1]
        # the outputs' response to forces along the entries' columns (distinct directions
        # in the dofs only) and the entries' rows' motion per input (distinct rows only)
        Q, qe = np.unique(_L[_SENS_I[sel], :n], axis=0, return_inverse=True)
        Rj, je = np.unique(_L[_SENS_J[sel]], axis=0, return_inverse=True)
        Pe = _P[:, _SENS_I[sel]] * _SENS_FORCE[sel]                         # (o, E)
        sets = int(np.prod(shape)) if shape else 1
        flat_m = [a.reshape((sets,) + a.shape[len(shape):]) for a in mats]
        flat_y = [np.broadcast_to(y, shape + y.shape[len(shape):]).reshape(
            (sets,) + y.shape[len(shape):]) for y in Y]
        flat_d = np.reshape(_local_sens(shape, *p), (sets, -1))[:, sel]
        flat_o = out.reshape((len(idx), sets, no, m, f.size))
        per_set = f.size * (no * n + (n + m) * m + (no + m) * (Q.shape[0] + Rj.shape[0]))
        step = max(1, 2 ** 21 // per_set)
        for k0 in range(0, sets, step):
            part = slice(k0, min(k0 + step, sets))
            Wt, Bl = _sens_parts(s, probe, [a[part] for a in flat_m],
                                 [y[part] for y in flat_y], Q.T, Rj)
            red = _sens_sum(s, Wt, Bl, flat_d[part], sel, starts, qe, je, Pe)
            for j, g in enumerate(used):
                flat_o[g, part] = red[:, j]
        if not np.all(np.isfinite(out)):
            for dk in out:
                _require_finite_response(dk, f, p, shape, at)
    return out, est


def _spow(s, q):
    """``s**q`` for q = 0, 1, 2 by multiplication (no complex power)."""
    return np.ones_like(s) if q == 0 else s if q == 1 else s * s


def _sens_rows(q):
    """Outputs whose order-q map has dof terms (kinematic, or forces for q < 2)."""
    rows = np.any(_YC[q][:, :len(DOFS)] != 0, axis=1)
    if q < 2:
        rows = rows | np.any(_P != 0, axis=1)
    return np.nonzero(rows)[0]


def _sens_sum(s, Wt, Bl, d, sel, starts, qe, je, Pe):
    """``-sum_e d_e s^(p_e) (Wt[:, qe_e] + Pe[:, e]) Bl[je_e, :]`` summed over the entries
    of each group (``starts``: first entry of each): shape (c, groups, o, m, f)."""
    order = _SENS_ORDER[sel]
    c, no, E = Wt.shape[0], Wt.shape[1], sel.size
    m, nf = Bl.shape[1], s.size
    ends = np.append(starts[1:], E)
    force = bool(np.any(Pe))
    if not force:
        return _sens_columns(s, Wt, Bl, d, order, starts, ends, qe, je)
    out = np.empty((c, no, m, starts.size, nf), complex)
    chunk = max(8, 2 ** 19 // max(1, c * no * E))
    for k in range(0, nf, chunk):
        fk = slice(k, k + chunk)
        sk = s[fk]
        spow = np.stack([-_spow(sk, q) for q in range(3)])[order]            # -s^p (E, f)
        Ae = Wt[:, :, qe, fk]                                                 # (c, o, E, f)
        if force:
            Ae += Pe[None, :, :, None]
        Ae *= d[:, None, :, None] * spow
        Be = Bl[:, :, je, fk]                                                 # (c, m, E, f)
        for g, (a, b) in enumerate(zip(starts, ends)):
            out[:, :, :, g, fk] = np.einsum("coef,cmef->comf", Ae[:, :, a:b], Be[:, :, a:b])
    return np.moveaxis(out, 3, 1)


def _sens_columns(s, Wt, Bl, d, order, starts, ends, qe, je):
    """:func:`_sens_sum` without force outputs, by column: within each group, the rows an
    entry's column meets are summed first, ``Y_q = sum_e -d_e s^(p_e) Bl[je_e, :]``, then
    ``out = sum_q Wt[:, q] Y_q``: one outer product per distinct column (a spring's four
    entries share two) on whole frequency rows, in few passes over small arrays."""
    c, no, m, nf = Wt.shape[0], Wt.shape[1], Bl.shape[1], s.size
    spow = [-np.ones_like(s), -s, -(s * s)]
    out = np.empty((c, starts.size, no, m, nf), complex)
    for g, (a, b) in enumerate(zip(starts, ends)):
        cols = {}
        for e in range(a, b):
            cols.setdefault(int(qe[e]), []).append(e)
        acc = None
        for q, es in cols.items():
            Y = None
            for e in es:
                term = Bl[:, :, je[e], :] * (d[:, e, None, None] * spow[order[e]])
                Y = term if Y is None else Y + term
            prod = Wt[:, :, q, None, :] * Y[:, None, :, :]
            acc = prod if acc is None else acc + prod
        out[:, g] = acc
    return out


def _sens_parts(s, probe, mats, Y, Q, Rj):
    """``Wt = sum_p s^p Yq_p Z^-1 Q`` (c, o, r, f) and ``Bl = Rj [X; I]`` (c, m, rj, f) at
    every ``s``, from one eigen-decomposition per set, checked against the direct solve at
    ``s[probe]``; sets that fail (or whose reduction is singular) are solved directly at
    every frequency."""
    try:
        Wt, Bl, cond = _sens_poles(s, mats, Y, Q, Rj)
    except (ValueError, np.linalg.LinAlgError):
        return _sens_direct(s, mats, Y, Q, Rj)
    Wp, Bp = _sens_direct(s[probe], mats, Y, Q, Rj)
    bad = ~(cond <= 1e9)
    for got, ref in ((Wt[..., probe], Wp), (Bl[..., probe], Bp)):
        mag = np.abs(ref)
        peak = np.max(mag, axis=-1, keepdims=True)                  # each entry's
        row = np.max(mag, axis=(-2, -1), keepdims=True)              # its row's (one unit)
        err = np.abs(got - ref) / (peak + 1e-3 * row + 1e-300)
        bad |= ~(np.max(err, axis=(1, 2, 3)) < 1e-10)                # NaN is bad too
    if np.any(bad):
        k = np.nonzero(bad)[0]
        Wt[k], Bl[k] = _sens_direct(s, [a[k] for a in mats], [y[k] for y in Y], Q, Rj)
    return Wt, Bl


def _sens_direct(s, mats, Y, Q, Rj):
    """``Wt`` and ``Bl`` of :func:`_sens_parts` by a direct solve at every ``s``."""
    n = mats[0].shape[-1]
    Wt, Bl = [], []
    for k in range(0, s.size, 256):
        sk = s[k:k + 256][:, None, None]
        Z, R = _dynamic(sk, mats)                                    # (c, f, n, n), (c, f, n, m)
        Yq = sum(_spow(sk, q) * Y[q][:, None, :, :n] for q in _ORDERS)     # (c, f, o, n)
        try:
            X = np.linalg.solve(Z, R)
            W = np.linalg.solve(np.swapaxes(Z, -1, -2), np.swapaxes(Yq, -1, -2))   # W^T
        except np.linalg.LinAlgError:
            _singular(Z, s[k:k + 256])
        eye = np.broadcast_to(np.eye(R.shape[-1]), X.shape[:-2] + (R.shape[-1],) * 2)
        Bl.append(np.moveaxis(np.swapaxes(Rj @ np.concatenate([X, eye], axis=-2), -1, -2),
                              1, -1))
        Wt.append(np.moveaxis(np.swapaxes(W, -1, -2) @ Q, 1, -1))
    return np.concatenate(Wt, axis=-1), np.concatenate(Bl, axis=-1)


def _pair_basis(s, lam):
    """The poles of real state matrices (c, ns) reduced to one of each conjugate pair (and
    each real pole at weight 1/2): their order and the real bases ``[u'; w v']``,
    ``[w u'; v']`` (c, 2k, f) of ``sum 1 / (s - lam)`` at ``s = j w`` (:func:`_residue`'s
    pair form: ``u' + j v' = 1 / ((a^2 + b^2 - w^2) + 2 j a w)``, ``lam = -a + j b``)."""
    order = np.argsort(-lam.imag, axis=-1, kind="stable")
    keep = int(np.max(np.sum(lam.imag >= 0, axis=-1), initial=0))
    order = order[:, :keep]
    lk = np.take_along_axis(lam, order, axis=-1)
    weight = np.where(lk.imag > 0, 1.0, np.where(lk.imag == 0, 0.5, 0.0))
    a, b = -lk.real, lk.imag
    w = s.imag
    u = (a * a + b * b)[:, :, None] - w * w                                 # (c, k, f)
    v = 2 * a[:, :, None] * w
    den = u * u + v * v
    u, v = u / den, v / den
    return (order, a, b, weight, np.concatenate([u, w * v], axis=1),
            np.concatenate([w * u, v], axis=1))


def _pair_sum(basis, res):
    """``sum_a res[:, :, a] / (s - lam_a)`` (c, rows, f) for residues of conjugate poles
    that are conjugate (real systems), in real arithmetic on one of each pair."""
    order, a, b, weight, re_basis, im_basis = basis
    r = np.take_along_axis(res, order[:, None, :], axis=-1)
    w2 = 2 * weight[:, None, :]
    alpha = w2 * (a[:, None, :] * r.real - b[:, None, :] * r.imag)
    beta = w2 * r.real
    out = np.empty(res.shape[:2] + (re_basis.shape[-1],), complex)
    out.real = np.concatenate([alpha, beta], axis=-1) @ re_basis
    out.imag = np.concatenate([beta, -alpha], axis=-1) @ im_basis
    return out


def _sens_poles(s, mats, Y, Q, Rj):
    """``Wt``, ``Bl`` of :func:`_sens_parts` from the eigen-decomposition of ``A``: the
    dofs ``q = T0 z + D u`` of the state space driven by the inputs (``X``) and by
    forces on the dofs (``Z^-1``), summed over the poles; and the eigenvector condition
    number of each set."""
    M, C, K, Mu, Cu, Ku = mats
    c, n, m = M.shape[0], M.shape[-1], Ku.shape[-1]
    shape = (c,)
    ident = (np.broadcast_to(np.eye(n, n + m), shape + (n, n + m)),) * 3
    A, B, _, _, Tq, Du, _, _ = _ss_raw(shape, mck=(M, C, K, Mu, Cu, Ku, ident), full=False)
    zero = np.zeros(shape + (n, n))
    unit = -np.broadcast_to(np.eye(n), shape + (n, n))
    ident = (np.broadcast_to(np.eye(n, 2 * n), shape + (n, 2 * n)),) * 3
    _, BF, _, _, _, DF, _, _ = _ss_raw(shape, mck=(M, C, K, zero, zero, unit, ident),
                                       full=False)
    k0 = _ORDERS[0]
    T0, DU, DFq = Tq[k0], Du[k0], DF[k0]
    ns, no, r, nj = A.shape[-1], len(OUTPUTS), Q.shape[-1], Rj.shape[0]
    Yq = [Y[q][..., :n] for q in range(3)]
    Wt = np.zeros((c, no, r, s.size), complex)
    Bl = np.zeros((c, m, nj, s.size), complex)
    cond = np.zeros(c)
    if ns:
        if not np.all(np.isfinite(A)):
            raise ValueError("A is not finite")
        lam, V = np.linalg.eig(A)
        Vi = np.linalg.inv(V)
        cond = np.abs(V).sum(axis=-2).max(axis=-1) * np.abs(Vi).sum(axis=-2).max(axis=-1)
        TV = T0 @ V
        basis = _pair_basis(s, lam)
        # Bl = Rj [X; I], X = TV diag(1 / (s - lam)) Vi B + DU
        lb, rb = Rj[:, :n] @ TV, Vi @ B                                    # (c, J, ns), (c, ns, m)
        res = np.swapaxes(rb, -1, -2)[:, :, None, :] * lb[:, None, :, :]   # (c, m, J, ns)
        Bl += _pair_sum(basis, res.reshape(c, m * nj, ns)).reshape(c, m, nj, s.size)
        # Wt = sum_q s^q Yq_q (TV diag(1 / (s - lam)) Vi BF + DFq) Q
        rw = Vi @ BF @ Q                                                   # (c, ns, r)
        for q in _ORDERS:
            rows = _sens_rows(q)
            lw = Yq[q][:, rows] @ TV                                       # (c, o_q, ns)
            res = lw[:, :, None, :] * np.swapaxes(rw, -1, -2)[:, None, :, :]  # (c, o_q, r, ns)
            term = _pair_sum(basis, res.reshape(c, rows.size * r, ns)).reshape(
                c, rows.size, r, s.size)
            Wt[:, rows] += term * _spow(s, q)
    Bl += np.swapaxes(Rj[:, :n] @ DU + Rj[:, n:], -1, -2)[..., None]
    for q in _ORDERS:
        Wt += (Yq[q] @ DFq @ Q)[..., None] * _spow(s, q)
    return Wt, Bl, cond
