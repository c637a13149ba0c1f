"""Input checks shared by the evaluation modules (messages name the function, the argument,
the value received and what was expected)."""

from __future__ import annotations

import math

__all__ = ["positive", "frequencies", "speed", "MAX_PLAUSIBLE_SPEED"]


def positive(func: str, name: str, value, unit: str = "") -> float:
    """``value`` as a finite float > 0, or a TypeError/ValueError naming ``func`` and ``name``.

    Parameters
    ----------
    func, name : str
        The public function and the argument, for the message.
    value : object
        What was received.
    unit : str
        The argument's unit, shown in brackets (e.g. ``"m/s"``).
    """
    import numpy as np
    where = f" [{unit}]" if unit else ""
    try:
        scalar = np.ndim(value) == 0
    except ValueError:          # a ragged sequence
        scalar = False
    if isinstance(value, (bool, str)) or value is None or not scalar:
        raise TypeError(f"{func}: {name} must be a real number{where}, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{func}: {name} must be a real number{where}, got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{func}: {name}={value!r}, expected a finite positive number{where}")
    return v


def frequencies(func: str, f_hz, one_d: bool = False):
    """``f_hz`` as a float array of finite frequencies >= 0 [Hz] (non-empty; 1-D if asked).

    Raises TypeError/ValueError naming ``func`` and ``f_hz``.
    """
    import numpy as np
    if isinstance(f_hz, str):
        raise TypeError(f"{func}: f_hz must be an array of frequencies [Hz], got {f_hz!r}")
    try:
        f = np.asarray(f_hz, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{func}: f_hz must be an array of frequencies [Hz], "
                        f"got {f_hz!r}") from None
    if f.size == 0:
        raise ValueError(f"{func}: f_hz is empty, expected at least one frequency [Hz]")
    if one_d and f.ndim != 1:
        raise ValueError(f"{func}: f_hz must be a 1-D array [Hz], got shape {f.shape}")
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ValueError(f"{func}: f_hz must be finite and >= 0 [Hz], got min "
                         f"{float(np.min(f))!r}, max {float(np.max(f))!r}")
    return f


MAX_PLAUSIBLE_SPEED = 160.0
"""[m/s] above this a speed is probably in km/h (the wheel-rail record is 159.7 m/s)."""


def _entry(default: str):
    """(name of the symrail function the user called, warnings stacklevel of the user's line),
    seen from the caller of this function's caller: checks nested inside symrail then name
    the function the user called and warn at the user's line, once."""
    import os
    import sys
    package = os.path.dirname(os.path.abspath(__file__)) + os.sep
    frame, level, entry = sys._getframe(2), 2, default
    while frame is not None and (
            os.path.abspath(frame.f_code.co_filename).startswith(package)
            or (frame.f_code.co_name == "__init__" and frame.f_code.co_filename == "<string>")):
        if not frame.f_code.co_name.startswith("<") and frame.f_code.co_name != "__init__":
            entry = frame.f_code.co_name          # a dataclass's generated __init__ is
        frame, level = frame.f_back, level + 1    # skipped: it is symrail's, not the user's
    return entry, level


def speed(func: str, value, name: str = "speed") -> float:
    """``value`` [m/s] as a finite float > 0; warns (UserWarning) above
    :data:`MAX_PLAUSIBLE_SPEED`, where it was probably given in km/h.

    Messages name the symrail function the user called (``func`` when called from outside
    symrail) and the warning points at the user's line, so nested checks of one call show
    one warning.
    """
    import warnings
    entry, level = _entry(func)
    v = positive(entry, name, value, "m/s")
    if v > MAX_PLAUSIBLE_SPEED:
        warnings.warn(f"{entry}: {name}={v:g} m/s ({3.6 * v:g} km/h) is faster than any "
                      f"wheel-rail train; speeds are in m/s: for {v:g} km/h pass "
                      f"{v / 3.6:.4g}", UserWarning, stacklevel=level)
    return v
