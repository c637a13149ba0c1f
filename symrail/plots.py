"""Figures (compute first, plot second): dynamic stiffness and PSD panels like the paper's.

Every function takes numbers already computed and returns a matplotlib ``Figure``;
nothing here computes a response.
"""

from __future__ import annotations

import numpy as np

__all__ = ["figure", "suptitle", "stiffness_panel", "psd_panel", "share_y", "save"]


def figure(nrows=1, ncols=1, width_ratios=None, height_ratios=None, **kwargs):
    """A matplotlib figure and a 2-D array of axes on the non-interactive Agg canvas
    (constrained layout); ``width_ratios`` / ``height_ratios`` size the columns / rows,
    other keywords go to ``Figure``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    kwargs.setdefault("figsize", (5.5 * ncols, 3.8 * nrows))
    fig = Figure(layout="constrained", **kwargs)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, width_ratios=width_ratios,
                        height_ratios=height_ratios)
    return fig, axes


def _text_width(fig, text, fontsize):
    """[px] rendered width of one line of ``text`` on ``fig`` (mathtext measured as drawn)."""
    from matplotlib.text import Text
    t = Text(0, 0, text, fontsize=fontsize)
    t.set_figure(fig)
    get = getattr(fig.canvas, "get_renderer", None)
    return t.get_window_extent(get() if get else fig._get_renderer()).width


def _wrap(fig, text, fontsize, width):
    """Lines of ``text`` no wider than ``width`` [px]: explicit newlines are kept; a line
    breaks after "; " where it can (clauses stay whole), else between words."""
    def fits(line):
        return _text_width(fig, line, fontsize) <= width

    def greedy(pieces):
        lines, line = [], ""
        for piece in pieces:
            trial = f"{line} {piece}" if line else piece
            if line and not fits(trial):
                lines.append(line)
                line = piece
            else:
                line = trial
        return lines + [line]

    out = []
    for para in text.split("\n"):
        clauses = para.split("; ")
        for line in greedy([c + ";" for c in clauses[:-1]] + clauses[-1:]):
            out += [line] if fits(line) else greedy(line.split(" "))
    return "\n".join(out)


def suptitle(fig, text, fontsize=10, **kwargs):
    """``fig.suptitle(text)`` wrapped to the figure's width (95 %), so no line is cut off.

    Explicit newlines are kept; long lines break after "; " where possible, else between
    words.  Returns the suptitle ``Text``.
    """
    width = 0.95 * fig.bbox.width
    return fig.suptitle(_wrap(fig, text, fontsize, width), fontsize=fontsize, **kwargs)


def stiffness_panel(ax_mag, ax_phase, f_hz, curves, title):
    """Magnitude [N/m] (log) and phase [deg] of dynamic stiffnesses.

    Parameters
    ----------
    f_hz : ndarray
        [Hz] frequencies.
    curves : list of (label, complex ndarray, dict of line style)
    """
    for label, K, style in curves:
        ax_mag.semilogy(f_hz, np.abs(K), label=label, **style)
        ax_phase.plot(f_hz, np.degrees(np.unwrap(np.angle(K))), label=label, **style)
    ax_mag.set_title(title)
    ax_mag.set_ylabel("|K| [N/m]")
    ax_phase.set_ylabel("phase [deg] (unwrapped)")
    ax_phase.set_xlabel("frequency [Hz]")
    for ax in (ax_mag, ax_phase):
        ax.set_xlim(0, 30)
        ax.grid(True, which="both", alpha=0.3)
    ax_mag.legend(fontsize=7, loc="upper left")


def psd_panel(ax, f_hz, curves, title):
    """One-sided acceleration PSDs [(m/s^2)^2/Hz] on a log axis, 0-30 Hz.

    Parameters
    ----------
    curves : list of (label, ndarray, dict of line style)
    """
    top = 0.0
    for label, psd, style in curves:
        ax.semilogy(f_hz, psd, label=label, **style)
        top = max(top, float(np.max(psd)))
    if top > 0:  # exact geometric-filter zeros would stretch the axis to 1e-12
        ax.set_ylim(bottom=max(ax.get_ylim()[0], 1e-7 * top))
    ax.set_title(title, fontsize=10)
    ax.set_xlim(0, 30)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [(m/s$^2$)$^2$/Hz]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def share_y(axes):
    """Give ``axes`` one common y range (the union of theirs), so panels compare by eye."""
    axes = list(np.ravel(axes))
    lims = np.array([a.get_ylim() for a in axes])
    for a in axes:
        a.set_ylim(lims[:, 0].min(), lims[:, 1].max())


def save(fig, path):
    """Write ``fig`` as PNG (150 dpi) to ``path``."""
    fig.savefig(path, dpi=150)
    return path
