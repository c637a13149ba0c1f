"""Benchmark 2b: where the fixed time of one ``frf`` call goes (one parameter set).

The stages of the engine's ``auto`` path (``_frf`` in ``symrail/_engine.py``) are run one
after another on fresh data, as ``frf`` runs them, with a clock read between stages
(``time.perf_counter``): each stage is timed *in sequence*, with the caches as the stage
before left them.  Those rounds are interleaved with rounds of the whole ``frf`` call,
and what the call costs beyond the stages in sequence is frf's own Python wrapper
(dispatch, the BLAS-thread limit, ``np.errstate``, the batch split).  Each stage is also
timed *alone*, repeated on its own inputs: hot in the caches, which in sequence it is
not (a residue sum streams a few MB through the 2 MB L2 before the next call's small
stages; numpy's code for the ~200 distinct calls of one frf is not all hot either), so
the alone times sum to less than the call; the in-sequence times are the ones to add up.

Stage names follow the issue: validation, assembly of M, C, K, the accuracy check (the
precision bound with its direct solve at the probe frequencies, and the comparison of
the residue sum there), the state-space reduction, the eigen-decomposition, the residue
sum.  The stages run under frf's BLAS setting (one thread, ``_one_blas_thread``).
"""

from __future__ import annotations

import statistics
import time
import timeit

import numpy as np

__all__ = ["breakdown"]

STAGES = (
    "validation of f_hz and the parameters (and s = 2 pi j f)",
    "assembly (local M, C, K; L^T H L; output maps)",
    "accuracy check: precision bound + direct solve at the probes",
    "reduction to the state space",
    "eigen-decomposition (eig, rows of V^-1, condition)",
    "residue sum over the grid",
    "accuracy check: residue sum vs the probes (and finite)",
)


def _sequence(mod, f_hz):
    """``run(acc)``: the stages one after another on fresh data, as ``_frf`` runs them
    (without its wrapper), adding each stage's time [s] to ``acc[k]``."""
    clock = time.perf_counter

    def run(acc):
        t0 = clock()
        f = mod._frequencies(f_hz)
        p, shape = mod._values({})
        s = 2j * np.pi * f
        t1 = clock()
        with np.errstate(all="ignore"):
            mck = mod._mck(shape, p)
            *mats, Y = mck
            t2 = clock()
            probe = mod._probe_index(f)
            ref, e = mod._probe(s[probe], mats, Y)
            est = np.max(e, axis=-1)
            assert np.all(est <= mod._MAX_ERROR)
            t3 = clock()
            A, B, _, _, Cp, Dp, _, _ = mod._ss_raw(shape, *p, mck=mck, full=False)
            t4 = clock()
            eig, cond = mod._eigen(A, B)
            t5 = clock()
            H = mod._residue_sum(s, *eig, Cp, Dp)
            t6 = clock()
            err = mod._residue_error(H, ref, probe)
            bad = (cond > 1e9) | ~(err < 1e-10) | ~np.all(np.isfinite(H), axis=(-3, -2, -1))
            assert not np.any(bad)
            t7 = clock()
        for k, dt in enumerate((t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5,
                                t7 - t6)):
            acc[k] += dt
        return H

    return run


def _alone(mod, f_hz):
    """Each stage alone on inputs computed beforehand: ``{stage: callable}``."""
    f = mod._frequencies(f_hz)
    p, shape = mod._values({})
    s = 2j * np.pi * f
    with np.errstate(all="ignore"):
        mck = mod._mck(shape, p)
        *mats, Y = mck
        probe = mod._probe_index(f)
        ref, _ = mod._probe(s[probe], mats, Y)
        A, B, _, _, Cp, Dp, _, _ = mod._ss_raw(shape, *p, mck=mck, full=False)
        eig, cond = mod._eigen(A, B)
        H = mod._residue_sum(s, *eig, Cp, Dp)

    def quiet(fn):
        def run():
            with np.errstate(all="ignore"):
                return fn()
        return run

    def check():
        err = mod._residue_error(H, ref, probe)
        return (cond > 1e9) | ~(err < 1e-10) | ~np.all(np.isfinite(H), axis=(-3, -2, -1))

    fns = (lambda: (mod._frequencies(f_hz), mod._values({}), 2j * np.pi * f),
           quiet(lambda: mod._mck(shape, p)),
           quiet(lambda: np.max(mod._probe(s[mod._probe_index(f)], mats, Y)[1], axis=-1)),
           quiet(lambda: mod._ss_raw(shape, *p, mck=mck, full=False)),
           quiet(lambda: mod._eigen(A, B)),
           quiet(lambda: mod._residue_sum(s, *eig, Cp, Dp)),
           quiet(check))
    return dict(zip(STAGES, fns))


def _number(fn, min_seconds):
    """Calls per timing so that one lasts at least ``min_seconds`` [s] (one warm-up)."""
    first = timeit.Timer(fn).timeit(1)
    return 1 if first >= min_seconds else min(1000, int(np.ceil(min_seconds / max(first,
                                                                                    1e-9))))


def breakdown(mod, f_hz, repeat: int, min_seconds: float = 0.05) -> dict:
    """Stage times [s] of one set: in sequence (min and median over ``repeat`` rounds) and
    alone (min), the rounds interleaved with the whole ``frf`` call.

    Each round times, in turn (reversed in odd rounds), the whole call (``number`` calls),
    the stages in sequence (as many runs, each stage's time summed over them) and each
    stage alone; per-call times.  The call minus the stages in sequence is frf's Python
    overhead; the in-sequence stage times and that overhead add up to the call (the
    minima nearly so: they are the minima of different rounds).

    Returns ``{"stages": [{"stage", "min_s", "median_s", "alone_min_s", "share"}...],
    "frf_s", "frf_median_s", "sequence_s", "sequence_median_s", "alone_sum_s",
    "overhead_s", "repeat", "n_frequencies"}``; ``share`` is of the whole call (min).
    """
    run = _sequence(mod, f_hz)
    alone = _alone(mod, f_hz)
    k = len(STAGES)
    with mod._one_blas_thread():     # the stages under frf's own BLAS setting (one thread)
        whole = lambda: mod.frf(f_hz)                                   # noqa: E731
        n_call = _number(whole, min_seconds)
        n_alone = {name: _number(fn, min_seconds) for name, fn in alone.items()}
        calls, seqs = [], []
        hot = {name: [] for name in alone}
        for r in range(repeat):
            for part in (("frf", "sequence", "alone") if r % 2 == 0
                         else ("alone", "sequence", "frf")):
                if part == "frf":
                    calls.append(timeit.Timer(whole).timeit(n_call) / n_call)
                elif part == "sequence":
                    acc = [0.0] * k
                    for _ in range(n_call):
                        run(acc)
                    seqs.append([a / n_call for a in acc])
                else:
                    for name, fn in alone.items():
                        hot[name].append(timeit.Timer(fn).timeit(n_alone[name])
                                         / n_alone[name])
    seqs = np.array(seqs)                               # (rounds, stages)
    totals = seqs.sum(axis=1)
    call_min, call_med = min(calls), statistics.median(calls)
    rows = [{"stage": name, "min_s": float(seqs[:, j].min()),
             "median_s": float(np.median(seqs[:, j])), "alone_min_s": min(hot[name])}
            for j, name in enumerate(STAGES)]
    rows.append({"stage": "Python overhead of frf (the call minus the stages in sequence)",
                 "min_s": call_min - float(totals.min()),
                 "median_s": call_med - float(np.median(totals)), "alone_min_s": None})
    for row in rows:
        row["share"] = row["min_s"] / call_min
    return {"stages": rows, "frf_s": call_min, "frf_median_s": call_med,
            "sequence_s": float(totals.min()), "sequence_median_s": float(np.median(totals)),
            "alone_sum_s": float(sum(min(v) for v in hot.values())),
            "overhead_s": call_min - float(totals.min()), "repeat": repeat,
            "n_frequencies": int(np.size(f_hz))}
