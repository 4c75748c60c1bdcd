"""What every jbopt figure shares: Figures without pyplot, saving, units, colours, the θ axis.

Figures are made with ``matplotlib.figure.Figure`` directly, so no global backend state is
touched: they work on a machine without a display, inside tests and in notebooks alike (in a
notebook, the returned figure displays itself). :func:`new_figure` and :func:`save_figure` are
the two calls a plotting function needs; every figure is saved at :data:`DPI`.

θ axes put the load line θ = 0 mid-plot (:func:`centre_rows`, :func:`cell_edges`), positive in
the direction of rotation (docs/conventions.md). Wear depth is always drawn with
:data:`WEAR_CMAP` from 0 (pale: unworn) to the deepest cell (dark).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from jbopt.grid import plot_edges_deg

#: colour map of every wear-depth map (0 = pale, deepest = dark)
WEAR_CMAP = "magma_r"

PHASE_STYLE = {
    "start-up": dict(color="tab:blue", label="start-up"),
    "stopping": dict(color="tab:orange", label="stopping"),
}
INSTANT_LABEL = {
    "rest": "at rest", "breakaway": "at breakaway", "lift_off": "at lift-off",
    "top_speed": "at top speed", "touch_down": "at touch-down", "end": "at the end",
}
DPI = 120


# ----------------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------------
def new_figure(nrows=1, ncols=1, size=(8.0, 5.0), margins=None, **kw):
    """A Figure (at :data:`DPI`) and its (nrows, ncols) array of axes.

    ``margins`` = (left, right, bottom, top, wspace, hspace) in inches fixes the layout (what
    the cycle plots use: constrained layout was a third of their time, and savefig runs it
    twice); without, the figure uses constrained layout."""
    if margins is None:
        fig = Figure(figsize=size, layout="constrained", dpi=DPI)
        return fig, fig.subplots(nrows, ncols, squeeze=False, **kw)
    fig = Figure(figsize=size, dpi=DPI)
    width, height = size
    left, right, bottom, top, ws, hs = margins
    aw = (width - left - right - (ncols - 1) * ws) / ncols  # one axes' size [in]
    ah = (height - bottom - top - (nrows - 1) * hs) / nrows
    grid = dict(left=left / width, right=1 - right / width, bottom=bottom / height,
                top=1 - top / height, wspace=ws / aw, hspace=hs / ah)
    grid.update(kw.pop("gridspec_kw", {}))
    if "height_ratios" in kw:
        grid["height_ratios"] = kw.pop("height_ratios")
    with fixed_titles():
        axes = fig.subplots(nrows, ncols, squeeze=False, gridspec_kw=grid, **kw)
    for ax in axes.flat:  # at most ~6 ticks an axis: each tick is a handful of artists
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_locator(MaxNLocator(nbins=5, steps=[1, 2, 2.5, 5, 10]))
    return fig, axes


def fixed_titles():
    """Axes made in this context put their titles at a fixed height above the axes. By default
    matplotlib moves each title above whatever sticks out of the top of its axes, asking every
    tick label of the axes and their twins for its extent at every draw: a fifth of the cycle
    plots' time. No cycle plot has tick labels at the top of a titled axes."""
    import matplotlib

    return matplotlib.rc_context({"axes.titley": 1.0})


def save_figure(fig, path, dpi: int | None = None):
    """Save ``fig`` as ``path`` (parent directories created) unless ``path`` is None; returns
    the figure. PNG through :func:`jbopt.plots.png.save_png` (matplotlib's pixels, a fixed
    filter at zlib level 1: the nine cycle plots encoded in a third of Pillow's time, which
    ``savefig`` uses); other formats through ``savefig``."""
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix.lower() == ".png":
            from jbopt.plots.png import save_png

            save_png(fig, path, DPI if dpi is None else dpi)
        else:
            fig.savefig(path, dpi=DPI if dpi is None else dpi)
    return fig


_figure, _finish = new_figure, save_figure


def _name(result) -> str:
    model = getattr(result, "model", None)
    name = getattr(getattr(model, "problem", None), "name", None)
    return f"'{name}'" if name else "cycle"


def _finite(x) -> bool:
    return (x is not None and isinstance(x, (int, float, np.floating, np.integer))
            and math.isfinite(x))


def _summary(result):
    """The result's summary as a CycleSummary (entries a plain-dict summary lacks are None)."""
    from jbopt.results import CycleSummary

    return CycleSummary.of(result.summary)


def _g(x) -> str:
    """3 significant digits, 'n/a' for a value that does not exist."""
    return f"{x:.3g}" if _finite(x) else "n/a"


def _rpm(x) -> str:
    """A speed for a title: '437 rpm', 'n/a' for NaN (no -0 for a round-off negative zero)."""
    return f"{round(x) + 0:d} rpm" if _finite(x) else "n/a"


def _phase_masks(result):
    phase = np.asarray(result.phase).astype(str)
    return {name: phase == name for name in PHASE_STYLE}


def _branch(x, mask):
    """x where mask, with the sample before each masked run kept so that branches join up."""
    m = np.asarray(mask, bool).copy()
    starts = np.flatnonzero(m[1:] & ~m[:-1]) + 1
    m[starts - 1] = True
    return np.where(m, x, np.nan)


def _instants(result) -> dict:
    try:
        return result.key_instants()
    except (KeyError, ValueError, IndexError):  # a result whose summary lacks the speeds
        return {"rest": float(result.t[0]), "end": float(result.t[-1])}


def _mark_events(ax, result, label=True):
    """Vertical lines at lift-off and touch-down (in time)."""
    ins = _instants(result)
    for key, text, style in (("lift_off", "lift-off", "--"), ("touch_down", "touch-down", ":")):
        if key in ins:
            ax.axvline(ins[key], color="0.35", ls=style, lw=1.0,
                       label=text if label else None)


def _load_and_radius(result):
    model = getattr(result, "model", None)
    if model is None:
        return None, None
    return float(model.load_ref), float(model.radius)


def _volume_unit(vmax):
    return ("mm³", 1e-9) if vmax >= 1e-11 else ("µm³", 1e-18)


def _depth_unit(vmax):
    return ("µm", 1e-6) if vmax >= 1e-7 else ("nm", 1e-9)


def _centre(field):
    """Rows of an (Nc, Na) field rolled so that the load line θ = 0 lies mid-plot (the contact
    zone and the wear scar straddle it and would be split at 0°/360°)."""
    field = np.asarray(field, float)
    return np.roll(field, field.shape[0] // 2, axis=0)


def _edges(result):
    """θ edges [deg] (load line mid-plot, see _centre) and y edges [mm] of the film cells (y/B
    if the model is not attached)."""
    nc, na = result.grid_shape
    th = (np.arange(nc + 1) - nc // 2) * 360.0 / nc
    model = getattr(result, "model", None)
    if model is not None:
        if not model.grid.uniform_rings:  # graded rings: their own edges
            th = plot_edges_deg(model.grid.theta_edges)
        return th, np.asarray(model.grid.row_edges) * 1e3, "y [mm]"  # graded rows: theirs
    return th, np.linspace(-0.5, 0.5, na + 1), "y / B [-]"


def _num(x) -> str:
    """A magnitude for a title: 3 significant digits, no exponent for 1000 .. 1e6."""
    if not _finite(x):
        return "n/a"
    return f"{x:.0f}" if 1e3 <= abs(x) < 1e6 else f"{x:.3g}"


def colorbar_beside(fig, mappable, axes, label, width=0.15, pad=0.1):
    """A colour bar right of ``axes`` (one or many, in a fixed layout), as tall as all of them;
    ``width`` and ``pad`` in inches. The axes keep their size: the layout leaves the room."""
    boxes = [a.get_position() for a in np.ravel(axes)]
    x1 = max(b.x1 for b in boxes)
    y0, y1 = min(b.y0 for b in boxes), max(b.y1 for b in boxes)
    w, _ = fig.get_size_inches()
    cax = fig.add_axes((x1 + pad / w, y0, width / w, y1 - y0))
    return fig.colorbar(mappable, cax=cax, label=label)


def _map(fig, ax, th, y, field, scale, cmap, label, pad=0.02):
    """A non-negative cell field over θ × y; the colour scale starts at 0 (all-zero: 0 .. 1)."""
    v = np.asarray(field, float).T / scale
    top = np.nanmax(v) if np.isfinite(v).any() else 0.0
    mesh = ax.pcolormesh(th, y, v, cmap=cmap, shading="flat", vmin=min(0.0, np.nanmin(v)),
                         vmax=top if top > 0 else 1.0, rasterized=True)
    if fig.get_layout_engine() is None:  # a fixed layout: the colour bar in the room left
        colorbar_beside(fig, mesh, ax, label)
    else:
        fig.colorbar(mesh, ax=ax, label=label, fraction=0.05, pad=pad)
    ax.set_xlim(th[0], th[-1])
    ax.set_xticks(np.arange(-180, 181, 90))
    return mesh
