"""The fixed-cost parts of frf's residue path (issue 18): the residue sum's rows and passes,
the eigen-decomposition's kept poles, the BLAS thread limit and the frequency check.

- ``_residue_sum`` on synthetic state spaces against the transfer function solved at each
  frequency, ``sum_p s^p (Cp_p (sI - A)^-1 B + Dp_p)`` (numpy.linalg.solve: a second
  formulation, no eigen-decomposition), for an output structure the committed models do
  not have: an order whose outputs are not consecutive, two orders on one output, an
  output with no term at all; in a batch whose sets keep different numbers of poles, in
  passes of frequencies and groups of sets that do not divide the grid and the batch.
- ``_one_blas_thread`` against threadpoolctl's own reading of the thread counts.
- ``_frequencies``'s one-comparison fast path against the documented refusals.
"""

import numpy as np
import pytest

from conftest import GENERATED, import_path

NO, NI, NS = 5, 2, 8
ORDERS = (0, 1, 2)
# outputs with terms per order: 0 -> {0, 2} (not consecutive), 1 -> {2} (shares output 2
# with order 0), 2 -> {3, 4}; output 1 has none (its response is exactly zero)
LIVE = {0: [0, 2], 1: [2], 2: [3, 4]}


@pytest.fixture(scope="module")
def engine():
    """A private copy of a generated module whose residue plan is rebuilt for ``LIVE``."""
    mod = import_path(GENERATED / "damper.py", "symrail_test_residue_fast_engine")
    mod.OUTPUTS = tuple(f"y{o}" for o in range(NO))
    mod.INPUTS = tuple(f"u{i}" for i in range(NI))
    mod._ORDERS = ORDERS
    mod._P = np.zeros((NO, 1))
    mod._YC = [np.zeros((NO, NS + NI)) for _ in range(3)]
    for p, rows in LIVE.items():
        mod._YC[p][rows, 0] = 1.0
    mod._RESIDUE_ROWS, mod._RESIDUE_PLAN, mod._RESIDUE_UNSET = mod._residue_plan()
    return mod


def _system(rng, n_real):
    """A stable real state space of NS states with ``n_real`` real eigenvalues, and output
    maps that are zero outside ``LIVE``."""
    pairs = (NS - n_real) // 2
    J = np.zeros((NS, NS))
    J[range(n_real), range(n_real)] = -rng.uniform(0.1, 3.0, n_real)
    for j, (a, b) in enumerate(zip(rng.uniform(0.05, 1.0, pairs), rng.uniform(1.0, 40.0, pairs))):
        k = n_real + 2 * j
        J[k:k + 2, k:k + 2] = [[-a, b], [-b, -a]]                # eigenvalues -a +- j b
    T = rng.normal(size=(NS, NS)) + 3 * np.eye(NS)
    A = T @ J @ np.linalg.inv(T)
    B = rng.normal(size=(NS, NI))
    Cp, Dp = [None] * 3, [None] * 3
    for p in ORDERS:
        Cp[p], Dp[p] = np.zeros((NO, NS)), np.zeros((NO, NI))
        Cp[p][LIVE[p]] = rng.normal(size=(len(LIVE[p]), NS))
        Dp[p][LIVE[p]] = rng.normal(size=(len(LIVE[p]), NI))
    return A, B, Cp, Dp


def _solved(s, A, B, Cp, Dp):
    """``sum_p s^p (Cp_p (sI - A)^-1 B + Dp_p)`` by a solve at each ``s``: (*b, o, i, f)."""
    eye = np.eye(A.shape[-1])
    X = np.linalg.solve(s[:, None, None, None] * eye - A[None], B[None])     # (f, *b, n, i)
    H = sum(s[:, None, None, None] ** p * (Cp[p][None] @ X + Dp[p][None]) for p in ORDERS)
    return np.moveaxis(H, 0, -1)


def _batch(rng, n_reals):
    systems = [_system(rng, n) for n in n_reals]
    A = np.stack([x[0] for x in systems])
    B = np.stack([x[1] for x in systems])
    Cp = [np.stack([x[2][p] for x in systems]) for p in range(3)]
    Dp = [np.stack([x[3][p] for x in systems]) for p in range(3)]
    return A, B, Cp, Dp


def _rel(H, ref):
    """Per entry, relative to that entry's peak over frequency (the accuracy contract)."""
    peak = np.abs(ref).max(axis=-1, keepdims=True)
    return np.max(np.abs(H - ref) / np.where(peak > 0, peak, 1.0))


def test_the_plan_follows_the_output_structure(engine):
    rows, plan, unset = engine._residue_plan()
    # stacked rows: order j's output o is j * NO + o
    assert rows.tolist() == [0, 2, NO + 2, 2 * NO + 3, 2 * NO + 4]
    dst = [d if isinstance(d, slice) else d.tolist() for _, _, d, _ in plan]
    assert dst == [[0, 1, 4, 5], slice(4, 6), slice(6, 10)]          # entries o * NI + i
    assert [first for *_, first in plan] == [True, False, True]
    assert unset.tolist() == [2, 3]                                     # output 1


@pytest.mark.parametrize("chunk", [None, 7])
def test_one_set_matches_the_solved_transfer_function(engine, rng, chunk):
    A, B, Cp, Dp = _system(rng, n_real=2)
    f = np.linspace(0.0, 8.0, 30)
    s = 2j * np.pi * f
    eig, cond = engine._eigen(A, B)
    H = engine._residue_sum(s, *eig, Cp, Dp, chunk=chunk)
    ref = _solved(s, A, B, Cp, Dp)
    assert cond < 1e9
    assert H.shape == (NO, NI, f.size)
    assert np.all(H[1] == 0)                       # the output with no term
    assert _rel(H, ref) < 1e-11


def test_a_batch_whose_sets_keep_different_numbers_of_poles(engine, rng):
    A, B, Cp, Dp = _batch(rng, n_reals=[0, 2, 4, 8, 2])    # keeps 4, 5, 6, 8 and 5 poles
    f = np.linspace(0.05, 8.0, 41)
    s = 2j * np.pi * f
    (lam, V, W, weight), cond = engine._eigen(A, B)
    assert lam.shape == (5, 8)
    assert np.sum(weight > 0, axis=-1).tolist() == [4, 5, 6, 8, 5]
    assert np.all(weight[lam.imag < 0] == 0) and np.all(weight[lam.imag == 0] == 0.5)
    ref = _solved(s, A, B, Cp, Dp)
    for chunk in (None, 9):                        # 9 does not divide 41
        H = engine._residue_sum(s, lam, V, W, weight, Cp, Dp, chunk=chunk)
        assert H.shape == (5, NO, NI, f.size)
        assert _rel(H, ref) < 1e-11, chunk


def test_groups_of_sets_that_do_not_divide_the_batch(engine, rng):
    A, B, Cp, Dp = _batch(rng, n_reals=[0, 2, 0, 4, 0, 6, 0])
    f = np.linspace(0.05, 8.0, 2000)               # (8 + 1) x 2000 per set: 3 sets a pass
    s = 2j * np.pi * f
    eig, _ = engine._eigen(A, B)
    H = engine._residue_sum(s, *eig, Cp, Dp)
    alone = np.stack([engine._residue_sum(s, *engine._eigen(A[k], B[k])[0],
                                          [c[k] for c in Cp], [d[k] for d in Dp])
                      for k in range(7)])
    assert _rel(H, _solved(s, A, B, Cp, Dp)) < 1e-11
    assert _rel(H, alone) < 1e-13


def test_one_blas_thread_sets_one_and_restores_nested(paper_generated):
    """The BLAS libraries the engine found (at its first call; numpy's own among them) at
    one thread inside, nested, and back to their counts after, as threadpoolctl reads
    them."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    with paper_generated._one_blas_thread():
        pass
    paths = {lib.filepath for lib in paper_generated._CONTROLLER[0][0]}
    if not paths:
        pytest.skip("threadpoolctl finds no BLAS library here")
    numpy_libs = [p for p in paths if "numpy" in p]
    assert numpy_libs or len(paths) == 1, paths        # numpy's BLAS, where it is named

    def counts():
        return [lib["num_threads"] for lib in threadpoolctl.threadpool_info()
                if lib["filepath"] in paths]

    before = counts()
    assert len(before) == len(paths)
    with threadpoolctl.threadpool_limits(2, user_api="blas"):
        outside = counts()
        if min(outside) < 2:
            pytest.skip("BLAS cannot run two threads here")
        with paper_generated._one_blas_thread():
            assert counts() == [1] * len(paths)
            with paper_generated._one_blas_thread():
                assert counts() == [1] * len(paths)
            assert counts() == [1] * len(paths)
        assert counts() == outside
    assert counts() == before


@pytest.mark.parametrize("f_hz, words", [
    ([1.0, float("nan")], ("f_hz", "nan", "finite", "index (1,)")),
    ([float("nan")], ("f_hz", "nan", "finite")),
    ([1.0, -float("inf")], ("f_hz", "-inf", "finite")),
    ([2.0, -1e-300], ("f_hz", "-1e-300", ">= 0")),
    ([1.0, 2.1e153], ("f_hz", "2.1e+153", "overflows")),
])
def test_frequencies_still_refused(paper_generated, f_hz, words):
    with pytest.raises(ValueError) as info:
        paper_generated._frequencies(f_hz)
    for word in words:
        assert word in str(info.value), (word, str(info.value))


def test_frequencies_at_the_edges_accepted(paper_generated):
    f = paper_generated._frequencies([-0.0, 0.0, 2.0999e153])
    assert f.tolist() == [0.0, 0.0, 2.0999e153]


def _nearly_defective(rng, n, gap):
    """A real n x n matrix with a conjugate pair and a real pair each ``gap`` apart (a
    Jordan block perturbed by ``gap``: eigenvector condition ~ 1 / gap)."""
    J = np.diag(-rng.uniform(0.5, 2.0, n))
    J[0:2, 0:2] = [[-1.0, 1.0], [-gap ** 2, -1.0]]           # -1 +- j gap
    J[2:4, 2:4] = [[-2.0, 1.0], [0.0, -2.0 - gap]]            # -2, -2 - gap
    T = rng.normal(size=(n, n)) + 2 * np.eye(n)
    return T @ J @ np.linalg.inv(T)


@pytest.mark.parametrize("gap", [None, 1e-3, 1e-6])
def test_condition_is_numpys_exact_one_norm_condition(engine, rng, gap):
    """The kept rows of V^-1 give numpy's np.linalg.cond(V, 1) (norm(V, 1) norm(inv(V), 1))
    of the full eigenvector matrix, for random and nearly defective matrices, in a batch."""
    A = np.stack([rng.normal(size=(9, 9)) if gap is None else _nearly_defective(rng, 9, gap)
                  for _ in range(4)])
    B = rng.normal(size=(4, 9, 2))
    (lam, V, W, weight), cond = engine._eigen(A, B)
    exact = np.linalg.cond(np.linalg.eig(A)[1], 1)
    assert np.allclose(cond, exact, rtol=1e-8, atol=0)
    if gap is not None:
        assert np.all(cond > 0.1 / gap)                       # it does see the near-defect
    one = [engine._eigen(A[k], B[k]) for k in range(4)]
    assert np.allclose([c for _, c in one], exact, rtol=1e-8, atol=0)
    # W = V^-1 B on the kept poles: V W reproduces B with the pairs' conjugate halves
    for k, ((lk, Vk, Wk, wk), _) in enumerate(one):
        full = np.real(Vk @ (2 * wk[:, None] * Wk))           # sum over pairs v w + conj
        assert np.allclose(full, B[k], rtol=0, atol=1e-9 * exact[k])


def test_singular_eigenvectors_flag_their_set_only(engine, rng, monkeypatch):
    """A set whose eigenvector matrix is exactly singular gets cond = inf (never used);
    the others of the batch keep their own condition."""
    A = rng.normal(size=(3, 6, 6))
    eig = np.linalg.eig

    def singular_middle(a):
        lam, V = eig(a)
        V = V.copy()
        V[1, :, 1] = 0.0                                      # an exactly zero column
        return lam, V

    monkeypatch.setattr(engine.np.linalg, "eig", singular_middle)
    _, cond = engine._eigen(A, rng.normal(size=(3, 6, 2)))
    monkeypatch.undo()
    exact = np.linalg.cond(np.linalg.eig(A)[1], 1)
    assert cond[1] == np.inf
    assert np.allclose(cond[[0, 2]], exact[[0, 2]], rtol=1e-8, atol=0)
