"""Benchmarks 2-5: FRF throughput, parameter sweep, floor, memory, import time.

All measurements use a generated module loaded fresh from its file (see
:func:`timing.load_fresh`) and frequencies ``f_hz`` [Hz] on a linear grid.
Comparators compute the same complex outputs-per-input array
``(n_outputs, n_inputs, n_f)``; each one's largest deviation from ``frf``,
relative to the largest magnitude, is reported next to its time.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tracemalloc
from contextlib import contextmanager, nullcontext

import numpy as np

from timing import best_of, interleaved

__all__ = ["control_info", "single", "sweep_sets", "sweep", "floor", "memory", "import_time",
           "big_carbody"]


def _rel(a, b) -> float:
    """max |a - b| / max |b| (a scalar accuracy measure of two responses)."""
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


@contextmanager
def _control_path(record: dict):
    """Count which path python-control's ``StateSpace.horner`` takes (slycot tb05ad or not)."""
    import control.statesp as cs
    original = cs.StateSpace.slycot_laub

    def counted(self, x):
        try:
            out = original(self, x)
        except Exception as err:       # horner falls back on any exception
            record["fallback"] = record.get("fallback", 0) + 1
            record["error"] = f"{type(err).__name__}: {err}"
            raise
        record["slycot"] = record.get("slycot", 0) + 1
        return out

    cs.StateSpace.slycot_laub = counted
    try:
        yield record
    finally:
        cs.StateSpace.slycot_laub = original


@contextmanager
def _without_slycot():
    """Make python-control take its own fallback (a numpy solve per frequency)."""
    import control.statesp as cs
    original = cs.StateSpace.slycot_laub

    def refuse(self, x):
        raise ImportError("slycot disabled for this benchmark")

    cs.StateSpace.slycot_laub = refuse
    try:
        yield
    finally:
        cs.StateSpace.slycot_laub = original


def control_info(mod, f_hz) -> dict:
    """Versions and the path python-control's ``frequency_response`` takes on ``to_ss()``."""
    import control
    from control.exception import slycot_check
    info = {"control": control.__version__, "slycot_installed": bool(slycot_check())}
    try:
        import slycot
        info["slycot"] = slycot.__version__
    except ImportError:
        info["slycot"] = None
    record = {}
    with _control_path(record):
        control.frequency_response(mod.to_ss(), 2 * np.pi * f_hz)
    info["path"] = ("slycot tb05ad (Laub's Hessenberg method)" if record.get("slycot")
                    else "numpy solve per frequency (slycot not used)")
    info["slycot_error"] = record.get("error")
    return info


def _numpy_loop(mats, Y, s):
    """Per-frequency solve of ``(K + s C + s^2 M) X = -(Ku + s Cu + s^2 Mu)``, then outputs."""
    M, C, K, Mu, Cu, Ku = (mats[k] for k in ("M", "C", "K", "Mu", "Cu", "Ku"))
    eye = np.eye(Ku.shape[1])
    out = np.empty((Y[0].shape[0], Ku.shape[1], s.size), dtype=complex)
    for k, sk in enumerate(s):
        X = np.linalg.solve(K + sk * C + sk * sk * M, -(Ku + sk * Cu + sk * sk * Mu))
        full = np.vstack([X, eye])
        out[:, :, k] = (Y[0] + sk * Y[1] + sk * sk * Y[2]) @ full
    return out


def _no_slycot_response(sys_, w):
    with _without_slycot():
        return control_response(sys_, w)


def control_response(sys_, w):
    import control
    return control.frequency_response(sys_, w)


def _put(res, key, timed):
    """Store an :func:`timing.interleaved` entry as ``<key>_s`` (min) and ``<key>_median_s``."""
    res[f"{key}_s"], res[f"{key}_median_s"] = timed["min"], timed["median"]


def single(mod, f_hz, repeat: int) -> dict:
    """Benchmark 2: one parameter set (the defaults), the methods interleaved round by
    round (:func:`timing.interleaved`); ``<method>_s`` the min, ``_median_s`` the median
    [s] over ``repeat`` rounds, ratios of the minima."""
    w = 2 * np.pi * f_hz
    s = 1j * w
    H = mod.frf(f_hz)
    sys_ = mod.to_ss()
    mats, Y = mod.mck(), mod.output_maps()
    res = {"n_states": len(mod.STATES), "n_outputs": len(mod.OUTPUTS),
           "n_inputs": len(mod.INPUTS), "n_frequencies": int(f_hz.size),
           "f_min_hz": float(f_hz[0]), "f_max_hz": float(f_hz[-1]), "repeat": repeat}
    timed = interleaved({"frf": lambda: mod.frf(f_hz),
                         "control": lambda: control_response(sys_, w),
                         "control_no_slycot": lambda: _no_slycot_response(sys_, w),
                         "numpy_loop": lambda: _numpy_loop(mats, Y, s)}, repeat)
    for key, t in timed.items():
        _put(res, key, t)
    res["control_rel_diff"] = _rel(control_response(sys_, w).frdata, H)
    res["control_no_slycot_rel_diff"] = _rel(_no_slycot_response(sys_, w).frdata, H)
    res["numpy_loop_rel_diff"] = _rel(_numpy_loop(mats, Y, s), H)
    for key in ("control", "control_no_slycot", "numpy_loop"):
        res[f"{key}_ratio"] = res[f"{key}_s"] / res["frf_s"]
        res[f"{key}_median_ratio"] = res[f"{key}_median_s"] / res["frf_median_s"]
    return res


def sweep_sets(mod, n_sets: int, seed: int) -> dict:
    """``n_sets`` seeded parameter sets with ``c``, ``kb``, ``ms`` varied together.

    Factors on the defaults, uniform: ``c`` x [0.5, 1.5] and ``kb`` x [0.25, 2]
    (the ranges of reference-vehicle.toml [sweeps]), ``ms`` x [1, 2] (up to the
    27 Hz surge retuning, 38.2 kg = 1.97 x 19.4 kg).
    """
    rng = np.random.default_rng(seed)
    P = mod.PARAMETERS
    return {"c": P["c"] * rng.uniform(0.5, 1.5, n_sets),
            "kb": P["kb"] * rng.uniform(0.25, 2.0, n_sets),
            "ms": P["ms"] * rng.uniform(1.0, 2.0, n_sets)}


def sweep(mod, f_hz, sets: dict, repeat: int) -> dict:
    """Benchmark 3: one batched ``frf`` vs a python-control loop over the systems
    (interleaved, as :func:`single`)."""
    w = 2 * np.pi * f_hz
    n = len(next(iter(sets.values())))
    H = mod.frf(f_hz, **sets)
    one = [{k: float(v[i]) for k, v in sets.items()} for i in range(n)]
    res = {"n_sets": n, "n_frequencies": int(f_hz.size), "varied": sorted(sets)}
    res["to_ss_build_s"] = best_of(lambda: [mod.to_ss(**p) for p in one], 1)
    systems = [mod.to_ss(**p) for p in one]
    timed = interleaved({"frf": lambda: mod.frf(f_hz, **sets),
                         "control_loop": lambda: [control_response(x, w) for x in systems]},
                        repeat)
    for key, t in timed.items():
        _put(res, key, t)
    res["repeat"] = repeat
    ref = np.stack([control_response(x, w).frdata for x in systems])
    res["control_rel_diff"] = _rel(H, ref)
    res["control_ratio"] = res["control_loop_s"] / res["frf_s"]
    res["control_median_ratio"] = res["control_loop_median_s"] / res["frf_median_s"]
    return res


def _blas_threads(n):
    """Context limiting BLAS to ``n`` threads (threadpoolctl), or unchanged when ``n`` is None."""
    if n is None:
        return nullcontext()
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return None
    return threadpool_limits(n, user_api="blas")


def floor(mod, f_hz, sets: dict | None, repeat: int) -> dict:
    """Benchmark 4: unavoidable work for the same output, given the eigen-decomposition.

    Residues ``R_k = (C v_k)(w_k^T B)`` (rows ``o*i``, columns ``k``) are
    computed untimed; the timed part builds ``1/(j w - lambda_k)`` ``(k, f)``,
    multiplies (batched over the sets) and adds ``D``.  Being a lower bound it is
    the fastest of two formulations (one batched ``R @ P``; frequency chunks of
    512 with ``P`` built in real arithmetic) under the default BLAS threads and
    one BLAS thread.  ``write_s`` is ``np.empty`` + ``fill`` of the output alone.
    """
    sets = sets or {}
    s = 2j * np.pi * f_hz
    A, B, C, D = (np.asarray(x) for x in mod.abcd(**sets))
    lam, V = np.linalg.eig(A)
    W = np.linalg.solve(V, B.astype(complex))
    no, ni = C.shape[-2], B.shape[-1]
    R = ((C @ V)[..., :, None, :] * np.swapaxes(W, -1, -2)[..., None, :, :])
    R = R.reshape(R.shape[:-3] + (no * ni, -1))
    RT = np.ascontiguousarray(np.swapaxes(R, -1, -2))           # (*b, k, o*i)
    Dv = D.reshape(D.shape[:-2] + (no * ni, 1))
    shape = A.shape[:-2] + (no, ni, f_hz.size)

    def batched():
        P = 1.0 / (s - lam[..., :, None])
        return (R @ P + Dv).reshape(shape)

    def chunked(chunk=512):
        out = np.empty(lam.shape[:-1] + (s.size, no * ni), complex)
        lr, li = -lam.real[..., None, :], lam.imag[..., None, :]
        for k in range(0, s.size, chunk):
            im = s.imag[k:k + chunk, None] - li
            inv = 1.0 / (lr * lr + im * im)
            P = np.empty(inv.shape, complex)
            np.multiply(lr, inv, out=P.real)
            np.multiply(-im, inv, out=P.imag)
            np.matmul(P, RT, out=out[..., k:k + chunk, :])
        out += np.swapaxes(Dv, -1, -2)
        return np.moveaxis(out, -2, -1).reshape(shape)

    def write():
        out = np.empty(shape, dtype=complex)
        out.fill(1.0 + 1.0j)
        return out

    H = mod.frf(f_hz, **sets)
    res = {"shape": list(shape), "output_mib": np.prod(shape) * 16 / 2 ** 20,
           "residue_rel_diff": max(_rel(batched(), H), _rel(chunked(), H))}
    tried, frf_t = {}, []
    for threads in (None, 1):
        ctx = _blas_threads(threads)
        if ctx is None:
            continue
        label = "default" if threads is None else "1"
        with ctx:      # frf interleaved with the floor's formulations, in each setting
            timed = interleaved({"batched": batched, "chunked": chunked,
                                 "frf": lambda: mod.frf(f_hz, **sets)}, repeat)
        frf_t.append(timed.pop("frf"))
        for name, t in timed.items():
            tried[f"{name}, {label} BLAS threads"] = t
    res["residue_tried_s"] = {k: t["min"] for k, t in tried.items()}
    res["residue_method"] = min(tried, key=lambda k: tried[k]["min"])
    res["residue_s"] = tried[res["residue_method"]]["min"]
    res["residue_median_s"] = tried[res["residue_method"]]["median"]
    res["write_s"] = best_of(write, repeat)
    res["frf_s"] = min(t["min"] for t in frf_t)
    res["frf_median_s"] = min(t["median"] for t in frf_t)
    res["repeat"] = repeat
    res["frf_over_residue"] = res["frf_s"] / res["residue_s"]
    res["frf_over_residue_median"] = res["frf_median_s"] / res["residue_median_s"]
    res["frf_over_write"] = res["frf_s"] / res["write_s"]
    return res


def memory(mod, f_hz, sets: dict) -> dict:
    """Benchmark 5a: tracemalloc peak [MiB] of the batched sweep (numpy buffers are traced)."""
    mod.frf(f_hz, **sets)
    tracemalloc.start()
    try:
        H = mod.frf(f_hz, **sets)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    out = H.nbytes / 2 ** 20
    return {"sweep_peak_mib": peak / 2 ** 20, "output_mib": out, "peak_over_output":
            peak / 2 ** 20 / out}


_IMPORT = r"""
import importlib.util, json, sys, time, warnings
t0 = time.perf_counter()
import numpy
t1 = time.perf_counter()
spec = importlib.util.spec_from_file_location("_bench_generated", sys.argv[1])
module = importlib.util.module_from_spec(spec)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    spec.loader.exec_module(module)
t2 = time.perf_counter()
print(json.dumps({"numpy_s": t1 - t0, "module_s": t2 - t1,
                  "bytecode_cache": not sys.dont_write_bytecode}))
"""

_LOADER = r"""
import json, sys, time, warnings
import numpy
t0 = time.perf_counter()
import symrail.loader
t1 = time.perf_counter()
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    symrail.loader.import_generated(sys.argv[1])
t2 = time.perf_counter()
print(json.dumps({"symrail_s": t1 - t0, "import_generated_s": t2 - t1}))
"""

_PARTS = r"""
import json, sys, time, warnings
import numpy
import symrail.loader as loader
t0 = time.perf_counter()
import symrail.verify as v
t1 = time.perf_counter()
v.engine_names()
t2 = time.perf_counter()
text = open(sys.argv[1], encoding="utf-8").read()
head = v.verified_head(text, "bench")
t3 = time.perf_counter()
code = loader._compile(head, sys.argv[1])
t4 = time.perf_counter()
fixed = loader._fixed_code()
t5 = time.perf_counter()
namespace = {"__name__": "_bench_exec", "__file__": sys.argv[1]}
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    for c in (code, *fixed):
        exec(c, namespace)
t6 = time.perf_counter()
whole = compile(text, sys.argv[1], "exec")
t7 = time.perf_counter()
print(json.dumps({"verify_import_s": t1 - t0, "engine_names_s": t2 - t1, "verify_s": t3 - t2,
                  "compile_head_s": t4 - t3, "fixed_code_s": t5 - t4, "exec_s": t6 - t5,
                  "compile_s": t7 - t6}))
"""


def _fresh(script, path, env=None):
    proc = subprocess.run([sys.executable, "-c", script, str(path)], capture_output=True,
                          text=True, check=True, env=env)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def import_time(path, repeat: int) -> dict:
    """Benchmark 5b: import time [s] of the generated module in fresh interpreters.

    ``module_s``: the module's plain import (numpy already loaded) as this environment
    runs it (compiled from its text when ``PYTHONDONTWRITEBYTECODE`` is set, as here);
    ``module_pyc_s``: the same with a ``.pyc`` allowed (written under a temporary
    ``PYTHONPYCACHEPREFIX``, never beside the module; the first run writes it).
    ``import_generated_s``: ``symrail.loader.import_generated`` in a fresh process (symrail
    imported first: ``symrail_s``), which reads and verifies the text, compiles the
    generated part's verified syntax tree and runs it with the fixed part's code as
    Python's import system gives it for ``symrail/_engine.py`` and ``_integrity.py``;
    ``import_generated_pyc_s``: the same with symrail's own ``.pyc`` allowed (a temporary
    ``PYTHONPYCACHEPREFIX``, as an installed wheel has them; the module's text is verified
    and its generated part compiled all the same).  Its parts, each in a further fresh
    process: ``verify_import_s`` (``import symrail.verify``: compiled from its text here),
    ``engine_names_s`` (:func:`symrail.verify.engine_names`, once per process),
    ``verify_s`` (:func:`symrail.verify.verified_head`), ``compile_head_s`` (the verified
    tree), ``fixed_code_s`` (the engine and the integrity check, once per process) and
    ``exec_s``; ``compile_s``: the whole text compiled, as a plain import does.  Minimum
    over ``repeat`` runs of each.
    """
    import os
    import tempfile
    plain = [_fresh(_IMPORT, path) for _ in range(repeat)]
    loader = [_fresh(_LOADER, path) for _ in range(repeat)]
    parts = [_fresh(_PARTS, path) for _ in range(repeat)]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    with tempfile.TemporaryDirectory() as cache:
        env["PYTHONPYCACHEPREFIX"] = cache
        pyc = [_fresh(_IMPORT, path, env) for _ in range(repeat + 1)][1:]
    with tempfile.TemporaryDirectory() as cache:
        env["PYTHONPYCACHEPREFIX"] = cache
        loader_pyc = [_fresh(_LOADER, path, env) for _ in range(repeat + 1)][1:]
    out = {"module_s": min(r["module_s"] for r in plain),
           "module_first_s": plain[0]["module_s"],
           "numpy_s": min(r["numpy_s"] for r in plain),
           "bytecode_cache": plain[0]["bytecode_cache"],
           "module_pyc_s": min(r["module_s"] for r in pyc),
           "import_generated_pyc_s": min(r["import_generated_s"] for r in loader_pyc),
           "symrail_pyc_s": min(r["symrail_s"] for r in loader_pyc),
           "runs": repeat}
    for rows in (loader, parts):
        for k in rows[0]:
            out[k] = min(r[k] for r in rows)
    return out


def big_carbody(n_modes: int, f_hz, repeat: int) -> dict:
    """Benchmark 2d: one set of the reference vehicle with an ``n_modes`` carbody
    (benchmarks/scaled.py), generated into a temporary folder, ``frf`` interleaved with
    python-control's ``frequency_response`` (min and median of ``repeat`` rounds)."""
    import tempfile
    from pathlib import Path

    from scaled import scaled_carbody
    from timing import load_fresh

    from symrail.codegen import generate_source, load_model, model_sources, write_module
    root = Path(__file__).resolve().parents[1]
    model, module = load_model(root / "models" / "paper_vehicle.py",
                               carbody=scaled_carbody(n_modes))
    text = generate_source(model, source="models/paper_vehicle.py",
                           source_files=model_sources(module))
    with tempfile.TemporaryDirectory() as tmp:
        mod, _ = load_fresh(write_module(text, Path(tmp) / f"{model.name}.py"))
    w = 2 * np.pi * f_hz
    sys_ = mod.to_ss()
    H = mod.frf(f_hz)
    timed = interleaved({"frf": lambda: mod.frf(f_hz),
                         "control": lambda: control_response(sys_, w)}, repeat)
    res = {"n_modes": n_modes, "n_states": len(mod.STATES), "repeat": repeat,
           "control_rel_diff": _rel(control_response(sys_, w).frdata, H)}
    for key, t in timed.items():
        _put(res, key, t)
    res["control_ratio"] = res["control_s"] / res["frf_s"]
    res["control_median_ratio"] = res["control_median_s"] / res["frf_median_s"]
    return res
