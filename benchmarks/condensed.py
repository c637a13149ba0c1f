"""Benchmark 2c: the engine's condensed path beside its residue sum, and where each wins.

``frf(method="condensed")`` keeps the bodies whose own matrices are diagonal (modal
carbody), condenses each component's internal dofs elementwise and solves the bodies
through their attachment coordinates; ``method="residue"`` is one eigen-decomposition
of the state matrix and a residue sum; ``"auto"`` takes the condensed path above
``_CONDENSED_FROM`` states.  Timed interleaved, one set, on the module under test and
on the reference vehicle with larger carbodies (benchmarks/scaled.py), accuracy against
``frf(method="direct")``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from timing import interleaved, load_fresh

__all__ = ["compare", "scaled_module"]

ROOT = Path(__file__).resolve().parents[1]


def scaled_module(n_modes: int, folder):
    """The reference vehicle with an ``n_modes`` carbody, generated into ``folder``."""
    from scaled import scaled_carbody

    from symrail.codegen import generate_source, load_model, model_sources, write_module
    model, module = load_model(ROOT / "models" / "paper_vehicle.py",
                               carbody=scaled_carbody(n_modes))
    text = generate_source(model, source="models/paper_vehicle.py",
                           source_files=model_sources(module))
    return load_fresh(write_module(text, Path(folder) / f"{model.name}_{n_modes}.py"))[0]


def _row(mod, f_hz, repeat, control=False):
    """Interleaved times of frf's methods (and python-control) for one set of ``mod``."""
    Hd = mod.frf(f_hz, method="direct")
    rel = lambda H: float(np.abs(H - Hd).max() / np.abs(Hd).max())
    calls = {"auto": lambda: mod.frf(f_hz), "residue": lambda: mod.frf(f_hz, method="residue")}
    try:
        Hc = mod.frf(f_hz, method="condensed")
        calls["condensed"] = lambda: mod.frf(f_hz, method="condensed")
    except ValueError as err:
        Hc, why = None, str(err)
    if control:
        import control as ct
        sys_, w = mod.to_ss(), 2 * np.pi * np.asarray(f_hz)
        calls["control"] = lambda: ct.frequency_response(sys_, w)
    timed = interleaved(calls, repeat)
    out = {"n_states": len(mod.STATES), "auto_takes": "condensed" if (
        Hc is not None and len(mod.STATES) > mod._CONDENSED_FROM) else "residue",
        "repeat": repeat, "residue_rel_diff": rel(mod.frf(f_hz, method="residue"))}
    for k, t in timed.items():
        out[f"{k}_s"], out[f"{k}_median_s"] = t["min"], t["median"]
    if Hc is None:
        out["why"] = why
    else:
        out["condensed_rel_diff"] = rel(Hc)
        out["residue_over_condensed"] = out["residue_s"] / out["condensed_s"]
    return out


def compare(mod, f_hz, repeat: int, modes=(16, 32, 64)) -> dict:
    """2c: the methods on ``mod`` (with python-control) and on ``modes``-mode carbodies."""
    res = {"status": "ok", "module": _row(mod, f_hz, repeat, control=True), "scaled": []}
    with tempfile.TemporaryDirectory() as tmp:
        for n in modes:
            row = _row(scaled_module(n, tmp), f_hz, repeat)
            row["n_modes"] = n
            res["scaled"].append(row)
    return res
