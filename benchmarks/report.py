"""Targets (PASS/MISS) and the printed table of the benchmark results."""

from __future__ import annotations

__all__ = ["SLOPE_LINEAR", "targets", "format_report"]

SLOPE_LINEAR = 1.25     # log-log slope of time vs modes accepted as "~linear"


def _case(res, pred):
    return next((c for c in res["derivation"]["cases"] if pred(c)), None)


def _target(name, value, goal, ok, unit=""):
    status = "n/a" if value is None else ("PASS" if ok(value) else "MISS")
    return {"target": name, "measured": value, "goal": goal, "unit": unit, "status": status}


def targets(res: dict) -> list:
    """The project's performance targets evaluated on ``res`` (status PASS, MISS or n/a)."""
    ref = _case(res, lambda c: c["name"] == "paper_vehicle")
    big = _case(res, lambda c: c["n_modes"] == 128)
    slopes = [c["slope_vs_modes"] for c in res["derivation"]["cases"] if "slope_vs_modes" in c]

    def total(c):
        if c is None:
            return None
        return c["total"] if c["status"] == "ok" else float("inf")

    growth = max(slopes) if slopes else (float("inf") if big and big["status"] != "ok" else None)
    fl = res["floor"]
    return [
        _target("frf vs python-control, one set", res["frf"]["control_ratio"], ">= 40x",
                lambda v: v >= 40, "x"),
        _target("one set frf / its residue sum", fl["single"]["frf_over_residue"], "<= 1.25x",
                lambda v: v <= 1.25, "x"),
        _target("200-mode carbody frf vs python-control, one set",
                (res.get("big") or {}).get("control_ratio"), ">= 20x", lambda v: v >= 20, "x"),
        _target("sweep vs python-control loop", res["sweep"]["control_ratio"], ">= 100x",
                lambda v: v >= 100, "x"),
        _target("sweep frf / floor (residue sum)", fl["sweep"]["frf_over_residue"],
                "<= 1.0x", lambda v: v <= 1.0, "x"),
        _target("paper vehicle declaration -> module", total(ref), "< 5 s",
                lambda v: v < 5, "s"),
        _target("128-mode carbody declaration -> module", total(big), "< 60 s",
                lambda v: v < 60, "s"),
        _target("time growth vs modes (log-log slope)", growth, f"<= {SLOPE_LINEAR}",
                lambda v: v <= SLOPE_LINEAR, ""),
        _target("generated module import (minus numpy)", res["import"]["module_s"], "< 0.025 s",
                lambda v: v < 0.025, "s"),
        _target("  the same with a .pyc", res["import"].get("module_pyc_s"), "< 0.025 s",
                lambda v: v < 0.025, "s"),
        _target("import_generated (verify + compile + run)",
                res["import"].get("import_generated_s"), "< 0.025 s", lambda v: v < 0.025, "s"),
        _target("  the same with symrail's .pyc", res["import"].get("import_generated_pyc_s"),
                "< 0.025 s", lambda v: v < 0.025, "s"),
    ]


def _t(seconds):
    """Seconds in a readable unit."""
    if seconds is None:
        return "-"
    if seconds == float("inf"):
        return "inf"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.0f} us"
    if seconds < 1:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


def _rows(header, rows):
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    fmt = lambda r: "  ".join(str(v).ljust(w) if i == 0 else str(v).rjust(w)   # noqa: E731
                              for i, (v, w) in enumerate(zip(r, widths))).rstrip()
    return [fmt(header), fmt(["-" * w for w in widths]), *map(fmt, rows)]


def _derivation(res):
    d = res["derivation"]
    out = ["1. Declaration -> written generated module (fresh process each; imports excluded)"]
    if not d["cases"]:
        return out + ["   (skipped)"]
    rows = []
    for c in d["cases"]:
        if c["status"] != "ok":
            why = f"timeout > {d['timeout_s']:.0f} s" if c["status"] == "timeout" else "error"
            rows.append([c["name"], "-", "-", "-", "-", "-", "-", why, "-"])
            continue
        growth = f"x{c['growth']:.2f}" if "growth" in c else "-"
        if "slope_vs_modes" in c:
            growth += f" (slope {c['slope_vs_modes']:.2f})"
        rows.append([c["name"], c["n_dofs"], c["n_states"], c["n_parameters"],
                     _t(c["load_model"]), _t(c["generate"]), _t(c["write"]), _t(c["total"]),
                     growth, _t(c["derive"])])
    out += _rows(["case", "dofs", "states", "params", "load", "generate", "write", "total",
                  "growth vs previous", "derive (inspection)"], rows)
    errors = [f"   {c['name']}: {c['error']}" for c in d["cases"] if c["status"] == "error"]
    return out + errors


def _frf(res):
    f, ctl = res["frf"], res["control"]
    out = [f"2. FRF, one parameter set: {f['n_frequencies']} frequencies "
           f"{f['f_min_hz']:g}-{f['f_max_hz']:g} Hz, {f['n_states']} states, "
           f"{f['n_outputs']} outputs x {f['n_inputs']} inputs (interleaved; min and median "
           f"of {f.get('repeat', '?')} rounds; ratios of the minima, of the medians)"]

    def row(name, key, diff=True):
        if key == "frf":
            return [name, _t(f["frf_s"]), _t(f.get("frf_median_s")), "1.0", "1.0", "-"]
        return [name, _t(f[f"{key}_s"]), _t(f.get(f"{key}_median_s")),
                f"{f[f'{key}_ratio']:.1f}", f"{f.get(f'{key}_median_ratio', float('nan')):.1f}",
                f"{f[f'{key}_rel_diff']:.1e}"]

    rows = [row("symrail frf (generated)", "frf"),
            row(f"python-control frequency_response [{ctl['path']}]", "control"),
            row("python-control, slycot disabled (its solve loop)", "control_no_slycot"),
            row("numpy solve loop, second-order dynamic stiffness", "numpy_loop")]
    return out + _rows(["method", "min", "median", "x frf", "x frf (median)", "max rel diff"],
                       rows)


def _breakdown(res):
    b = res.get("breakdown")
    if not b:
        return ["2b. Fixed cost of one set: (not measured)"]
    out = [f"2b. Fixed cost of one set: the stages of frf one after another as it runs them, "
           f"timed in sequence, interleaved with the whole call (min and median of "
           f"{b['repeat']} rounds; share of the call's min); alone: each stage repeated on "
           f"its own inputs, hot in the caches (min)"]
    rows = [[r["stage"], _t(r["min_s"]), _t(r["median_s"]),
             "-" if r.get("alone_min_s") is None else _t(r["alone_min_s"]),
             f"{100 * r['share']:.0f} %"] for r in b["stages"]]
    rows.append(["whole frf call", _t(b["frf_s"]), _t(b["frf_median_s"]),
                 _t(b["alone_sum_s"]) if "alone_sum_s" in b else "-", "100 %"])
    return out + _rows(["stage", "in sequence", "median", "alone", "share"], rows)


def _condensed(res):
    c = res.get("condensed") or {"status": "n/a"}
    if c.get("status") != "ok" or "module" not in c:
        return ["2c. Condensed path: n/a" + (f" ({c['why']})" if c.get("why") else "")]
    m = c["module"]
    out = [f"2c. frf's methods, one set (benchmarks/condensed.py; interleaved, min and median "
           f"of {m['repeat']} rounds; auto condenses above the engine's _CONDENSED_FROM "
           f"states)"]
    rows = []
    for name in ("auto", "condensed", "residue", "control"):
        if f"{name}_s" in m:
            diff = {"condensed": m.get("condensed_rel_diff"),
                    "residue": m.get("residue_rel_diff")}.get(name)
            rows.append([f"{name}" + (" (python-control frequency_response)" if name ==
                                      "control" else f" ({m['n_states']} states)"),
                         _t(m[f"{name}_s"]), _t(m[f"{name}_median_s"]),
                         f"{m[f'{name}_s'] / m['auto_s']:.2f}",
                         "-" if diff is None else f"{diff:.1e}"])
    out += _rows(["method", "min", "median", "x auto", "rel diff vs direct"], rows)
    if c.get("scaled"):
        out.append("   where each wins: the reference vehicle with larger carbodies, one set")
        rows = [[f"{r['n_modes']} modes, {r['n_states']} states", _t(r["residue_s"]),
                 _t(r.get("condensed_s")) if r.get("condensed_s") else "n/a",
                 f"{r['residue_over_condensed']:.2f}" if "residue_over_condensed" in r
                 else "-", r["auto_takes"]] for r in c["scaled"]]
        out += _rows(["carbody", "residue", "condensed", "residue / condensed", "auto takes"],
                     rows)
    return out


def _big(res):
    b = res.get("big")
    if not b:
        return ["2d. Large carbody, one set: (not measured in this mode)"]
    out = [f"2d. Large carbody, one set: {b['n_modes']} modes, {b['n_states']} states "
           f"(interleaved; min and median of {b['repeat']} rounds)"]
    rows = [["symrail frf (generated)", _t(b["frf_s"]), _t(b["frf_median_s"]), "1.0", "1.0",
             "-"],
            ["python-control frequency_response", _t(b["control_s"]), _t(b["control_median_s"]),
             f"{b['control_ratio']:.1f}", f"{b['control_median_ratio']:.1f}",
             f"{b['control_rel_diff']:.1e}"]]
    return out + _rows(["method", "min", "median", "x frf", "x frf (median)", "max rel diff"],
                       rows)


def _sweep(res):
    s, fl = res["sweep"], res["floor"]
    out = [f"3-4. Sweep: {s['n_sets']} sets ({', '.join(s['varied'])} varied, seed "
           f"{s['seed']}), {s['n_frequencies']} frequencies; floor given the eigen-decomposition "
           f"(interleaved with frf; min and median of {s.get('repeat', '?')} rounds)"]
    med = lambda d, k: _t(d.get(k))     # noqa: E731
    rows = [["symrail frf, one batched call", _t(s["frf_s"]), med(s, "frf_median_s"), "1.0",
             "-"],
            ["python-control frequency_response loop", _t(s["control_loop_s"]),
             med(s, "control_loop_median_s"), f"{s['control_ratio']:.1f}",
             f"{s['control_rel_diff']:.1e}"],
            ["  (building the systems, to_ss loop, not counted)", _t(s["to_ss_build_s"]), "",
             "", ""],
            [f"floor: residue sum 1/(jw - lambda) @ residues [{fl['sweep']['residue_method']}]",
             _t(fl["sweep"]["residue_s"]), med(fl["sweep"], "residue_median_s"),
             f"{1 / fl['sweep']['frf_over_residue']:.2f}",
             f"{fl['sweep']['residue_rel_diff']:.1e}"],
            ["floor: np.empty + fill of the output", _t(fl["sweep"]["write_s"]), "",
             f"{1 / fl['sweep']['frf_over_write']:.3f}", ""],
            ["one set: frf / residue sum / write",
             " / ".join(_t(fl["single"][k]) for k in ("frf_s", "residue_s", "write_s")),
             " / ".join(med(fl["single"], k) for k in ("frf_median_s", "residue_median_s")),
             f"{1 / fl['single']['frf_over_residue']:.2f}", ""]]
    return out + _rows(["method", "min", "median", "x frf", "max rel diff"], rows)


def _misc(res):
    m, i = res["memory"], res["import"]
    cache = ("allowed" if i.get("bytecode_cache")
             else "not written here (PYTHONDONTWRITEBYTECODE): compiled from the text")
    return ["5. Memory and import (min of {} fresh processes each, numpy already imported; "
            "numpy itself {})".format(i["runs"], _t(i["numpy_s"])),
            f"   sweep peak (tracemalloc): {m['sweep_peak_mib']:.1f} MiB for a "
            f"{m['output_mib']:.1f} MiB result (x{m['peak_over_output']:.1f})",
            f"   plain import of the generated module: {_t(i['module_s'])} (.pyc {cache}; "
            f"first {_t(i['module_first_s'])}); with a .pyc: {_t(i.get('module_pyc_s'))}",
            f"   symrail.loader.import_generated: {_t(i.get('import_generated_s'))} (after "
            f"importing symrail, {_t(i.get('symrail_s'))}); with symrail's .pyc "
            f"{_t(i.get('import_generated_pyc_s'))} (after {_t(i.get('symrail_pyc_s'))})",
            f"   its parts: import symrail.verify {_t(i.get('verify_import_s'))}, the engine's "
            f"names {_t(i.get('engine_names_s'))} (once per process), verify "
            f"{_t(i.get('verify_s'))}, compile the verified tree "
            f"{_t(i.get('compile_head_s'))}, the fixed part's code "
            f"{_t(i.get('fixed_code_s'))} (once per process), run {_t(i.get('exec_s'))}; "
            f"the whole text compiled (a plain import) {_t(i.get('compile_s'))}"]


def _targets(res):
    rows = []
    for t in res["targets"]:
        v = t["measured"]
        shown = "-" if v is None else ("inf" if v == float("inf") else
                                       f"{v:.3g} {t['unit']}".rstrip())
        rows.append([t["target"], shown, t["goal"], t["status"]])
    return ["Targets"] + _rows(["target", "measured", "goal", "result"], rows)


def format_report(res: dict) -> str:
    """The printed table of ``res`` (as returned by ``run.run``)."""
    m, c = res["meta"], res["control"]
    head = [f"symrail benchmarks ({m['mode']}), {m['date']}: Python {m['python']}, numpy "
            f"{m['numpy']}, scipy {m['scipy']}, sympy {m['sympy']}, control {c['control']} "
            f"(slycot {c['slycot'] or 'not installed'}), {m['cpus']} CPUs {m['machine']}",
            f"module: {m['module']} (engine matches symrail/_engine.py: "
            f"{'yes' if m['engine_current'] else 'NO - regenerate'})"]
    load, end = m.get("load_average"), m.get("load_average_end")
    if load:
        head.append(f"machine load average (1, 5, 15 min): {', '.join(f'{x:g}' for x in load)} "
                    f"at the start" + (f", {', '.join(f'{x:g}' for x in end)} at the end"
                                       if end else "")
                    + f" on {m['cpus']} CPUs")
    head += [f"warning on import: {w}" for w in m["module_warnings"]]
    if c.get("slycot_error"):
        head.append(f"python-control slycot path failed: {c['slycot_error']}")
    parts = [head, _derivation(res), _frf(res), _breakdown(res), _condensed(res), _big(res),
             _sweep(res), _misc(res), _targets(res)]
    return "\n\n".join("\n".join(p) for p in parts)
