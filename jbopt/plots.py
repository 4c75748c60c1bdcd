"""Plots of a start–stop cycle, as matplotlib Figures built without pyplot.

Every function takes a :class:`jbopt.results.CycleResult` (and nothing else), returns a
:class:`matplotlib.figure.Figure` and, given ``path``, also saves it there. Figures are made with
``matplotlib.figure.Figure`` directly, so no global backend state is touched: the functions work
on a machine without a display, inside tests and inside notebooks alike (in a notebook, the
returned figure displays itself).

Sign conventions as in docs/conventions.md: θ from the load line, positive in the direction of
rotation; e_x along the load, e_y at θ = 90°. In the locus plot the load points down the page and
the shaft turns anticlockwise, so a screen point is (e_y, −e_x)/c.

Fields that need the model (pressure maps, the load and roughness used as reference lines) are
evaluated through ``result.model``; :func:`plot_pressure_maps` needs it, the other plots only
leave the reference lines out without it.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch

__all__ = [
    "plot_friction", "plot_film", "plot_locus", "plot_pressure_maps", "plot_wear",
    "save_cycle_plots", "PLOTS",
]

PHASE_STYLE = {
    "start-up": dict(color="tab:blue", label="start-up"),
    "stopping": dict(color="tab:orange", label="stopping"),
}
INSTANT_LABEL = {
    "rest": "at rest", "lift_off": "at lift-off", "top_speed": "at top speed",
    "touch_down": "at touch-down", "end": "at the end",
}
DPI = 120


# ----------------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------------
def _figure(nrows=1, ncols=1, size=(8.0, 5.0), **kw):
    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes


def _finish(fig, path):
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=DPI)
    return fig


def _name(result) -> str:
    model = getattr(result, "model", None)
    name = getattr(getattr(model, "problem", None), "name", None)
    return f"'{name}'" if name else "cycle"


def _finite(x) -> bool:
    return x is not None and isinstance(x, (int, float, np.floating)) and math.isfinite(x)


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
        b = model.grid.width
        return th, np.linspace(-0.5 * b, 0.5 * b, na + 1) * 1e3, "y [mm]"
    return th, np.linspace(-0.5, 0.5, na + 1), "y / B [-]"


def _num(x) -> str:
    """A magnitude for a title: 3 significant digits, no exponent for 1000 .. 1e6."""
    if not _finite(x):
        return "n/a"
    return f"{x:.0f}" if 1e3 <= abs(x) < 1e6 else f"{x:.3g}"


def _map(fig, ax, th, y, field, scale, cmap, label):
    """A non-negative cell field over θ × y; the colour scale starts at 0 (all-zero: 0 .. 1)."""
    v = np.asarray(field, float).T / scale
    top = np.nanmax(v) if np.isfinite(v).any() else 0.0
    mesh = ax.pcolormesh(th, y, v, cmap=cmap, shading="flat", vmin=min(0.0, np.nanmin(v)),
                         vmax=top if top > 0 else 1.0)
    fig.colorbar(mesh, ax=ax, label=label)
    ax.set_xlim(th[0], th[-1])
    ax.set_xticks(np.arange(-180, 181, 90))
    return mesh


# ----------------------------------------------------------------------------------------------
# friction
# ----------------------------------------------------------------------------------------------
def plot_friction(result, path=None) -> Figure:
    """Torques over time, and friction torque over speed (start-up and stopping branches)."""
    s = result.summary
    fig, axes = _figure(1, 2, size=(12.0, 4.8))
    ax, bx = axes[0]
    t = np.asarray(result.t)
    ax.plot(t, result.drive_torque, color="0.6", lw=1.2, label="drive torque")
    ax.plot(t, result.friction_torque, color="k", lw=1.6, label="friction torque (total)")
    ax.plot(t, result.hydrodynamic_torque, color="tab:blue", ls="--", lw=1.2,
            label="hydrodynamic (film shear)")
    ax.plot(t, result.asperity_torque, color="tab:red", ls="-.", lw=1.2,
            label="asperity (boundary friction)")
    _mark_events(ax, result)
    ax.axhline(0.0, color="0.8", lw=0.8)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("torque on the shaft [N m]")
    ax.set_title(f"Torques: breakaway {s.get('breakaway_torque', float('nan')):.3g} N m, "
                 f"peak drive {s.get('max_drive_torque', float('nan')):.3g} N m")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)

    masks = _phase_masks(result)
    for name, m in masks.items():
        if m.any():
            style = PHASE_STYLE[name]
            bx.plot(_branch(result.speed_rpm, m), _branch(result.friction_torque, m),
                    marker=".", ms=3, lw=1.2, color=style["color"],
                    label=f"{style['label']} ({'accelerating' if name == 'start-up' else 'decelerating'})")
    for key, text, style in (("lift_off_speed", "lift-off", "--"),
                             ("touch_down_speed", "touch-down", ":")):
        v = s.get(key)
        if _finite(v):
            bx.axvline(v, color="0.35", ls=style, lw=1.0, label=f"{text} {_rpm(v)}")
    bx.set_xlabel("shaft speed n [rpm]")
    bx.set_ylabel("friction torque M_f [N m]")
    load, radius = _load_and_radius(result)
    if load:
        mu = load * radius
        sec = bx.secondary_yaxis("right", functions=(lambda m: m / mu, lambda f: f * mu))
        sec.set_ylabel("friction coefficient M_f / (W R) [-]")
    bx.set_title(f"Stribeck-like curve: mixed friction below lift-off "
                 f"({_rpm(s.get('lift_off_speed'))})")
    bx.set_xlim(left=0)
    bx.legend(fontsize="small")
    bx.grid(alpha=0.3)
    fig.suptitle(f"Friction over the start-stop cycle of {_name(result)}")
    return _finish(fig, path)


# ----------------------------------------------------------------------------------------------
# film
# ----------------------------------------------------------------------------------------------
def plot_film(result, path=None) -> Figure:
    """Speed, minimum film thickness [µm] and eccentricity ratio over time."""
    s = result.summary
    fig, axes = _figure(3, 1, size=(8.0, 7.5), sharex=True, height_ratios=(1, 2, 1.5))
    sx, hx, ex = axes[:, 0]
    t = np.asarray(result.t)
    sx.plot(t, result.speed_rpm, color="0.3")
    sx.set_ylabel("speed [rpm]")
    sx.set_title("Film build-up and break-down: where the shaft rides on asperities")

    h = np.asarray(result.min_film_thickness, float) * 1e6
    hx.plot(t, h, color="tab:blue", lw=1.5, label="minimum film thickness h_min")
    model = getattr(result, "model", None)
    if model is not None:
        sigma = model.pair.sigma * 1e6
        hx.axhline(3 * sigma, color="tab:red", ls="--", lw=1.0,
                   label=f"3σ = {3 * sigma:.3g} µm (h/σ = 3: onset of asperity contact)")
        hx.axhline(sigma, color="tab:red", ls=":", lw=1.0, label=f"σ = {sigma:.3g} µm")
    if np.all(h[np.isfinite(h)] > 0) and np.isfinite(h).any():
        hx.set_yscale("log")
    hx.set_ylabel("h_min [µm]")
    hx.legend(fontsize="small", loc="best")
    hx.grid(alpha=0.3, which="both")
    hx.set_title(f"Minimum film thickness: {np.nanmin(h):.3g} µm "
                 f"(lift-off {_rpm(s.get('lift_off_speed'))}, "
                 f"touch-down {_rpm(s.get('touch_down_speed'))})")

    ex.plot(t, result.eccentricity_ratio, color="tab:green", lw=1.5)
    ex.axhline(1.0, color="0.5", lw=0.8, ls="--", label="ε = 1 (nominal contact)")
    ex.set_ylabel("eccentricity ratio ε [-]")
    ex.set_xlabel("time t [s]")
    ex.grid(alpha=0.3)
    for a in (sx, hx, ex):
        _mark_events(a, result, label=a is ex)
    ex.legend(fontsize="small", loc="best")
    fig.suptitle(f"Lubricant film of {_name(result)}")
    return _finish(fig, path)


# ----------------------------------------------------------------------------------------------
# shaft-centre locus
# ----------------------------------------------------------------------------------------------
def _screen(ex_over_c, ey_over_c):
    """Conventions → page: load down the page, rotation anticlockwise."""
    return np.asarray(ey_over_c, float), -np.asarray(ex_over_c, float)


def plot_locus(result, path=None) -> Figure:
    """Journal-centre path inside the clearance circle (units of c), coloured by speed."""
    c = result.radial_clearance or 1.0
    X, Y = _screen(np.asarray(result.shaft_x) / c, np.asarray(result.shaft_y) / c)
    fig, axes = _figure(1, 1, size=(7.0, 6.4))
    ax = axes[0, 0]
    ax.add_patch(Circle((0, 0), 1.0, fill=False, color="k", lw=1.5))
    ax.plot([0], [0], "+", color="0.5")

    speed = np.asarray(result.speed_rpm, float)
    if len(X) > 1:
        seg = np.stack([np.column_stack([X[:-1], Y[:-1]]), np.column_stack([X[1:], Y[1:]])], 1)
        lc = LineCollection(seg, cmap="turbo", lw=2.0)
        lc.set_array(0.5 * (speed[:-1] + speed[1:]))
        ax.add_collection(lc)
        fig.colorbar(lc, ax=ax, label="shaft speed [rpm]", shrink=0.8)
    ins = _instants(result)
    marks = {"rest": ("o", "at rest"), "lift_off": ("^", "lift-off"),
             "top_speed": ("D", "top speed"), "touch_down": ("v", "touch-down"),
             "end": ("s", "end")}
    for key, (m, text) in marks.items():
        if key in ins:
            i = int(np.argmin(np.abs(np.asarray(result.t) - ins[key])))
            ax.plot(X[i], Y[i], m, color="k", mfc="w", ms=7, label=f"{text} (t = {ins[key]:.3g} s)")

    # load: down the page, through the centre
    load, _ = _load_and_radius(result)
    ax.annotate("", xy=(0, -0.35), xytext=(0, 0.35),
                arrowprops=dict(arrowstyle="-|>", color="tab:red", lw=2.5, mutation_scale=20))
    ax.text(0.05, 0.1, "load W" + (f" = {load:.4g} N" if load else "") + "\n(θ = 0 down)",
            color="tab:red", va="center")
    # rotation: anticlockwise arc above the circle
    ax.add_patch(FancyArrowPatch((0.6, 1.08), (-0.6, 1.08), connectionstyle="arc3,rad=0.25",
                                 arrowstyle="-|>", mutation_scale=18, color="tab:blue", lw=1.8))
    ax.text(0, 1.33, "shaft rotation ω (θ increases)", color="tab:blue", ha="center")
    ax.text(1.04, 0, "θ = 90°", va="center", ha="left", fontsize="small")
    ax.text(0, -1.05, "θ = 0°", va="top", ha="center", fontsize="small")
    model = getattr(result, "model", None)
    if model is not None:
        for k, f in enumerate(model.problem.bearing.supply):
            px, py = math.sin(f.angle), -math.cos(f.angle)
            ax.plot(px, py, "s", color="tab:cyan", ms=8, label="oil supply" if k == 0 else None)
    e = np.hypot(X, Y)
    ax.set_title(f"Shaft-centre path: ε from {e[0]:.3f} at rest to {np.nanmin(e):.3f}, "
                 f"max attitude {np.nanmax(result.attitude_angle_deg):.1f}°")
    ax.set_xlim(-1.45, 1.45)
    ax.set_ylim(-1.45, 1.45)
    ax.set_aspect("equal")
    ax.set_xlabel("e_y / c [-]  (θ = 90°, in the direction of rotation)")
    ax.set_ylabel("−e_x / c [-]  (load line)")
    ax.legend(fontsize="x-small", loc="lower left")
    ax.grid(alpha=0.2)
    fig.suptitle(f"Journal-centre locus of {_name(result)} in the clearance circle")
    return _finish(fig, path)


# ----------------------------------------------------------------------------------------------
# pressure maps
# ----------------------------------------------------------------------------------------------
def plot_pressure_maps(result, path=None, instants=("rest", "lift_off", "top_speed")) -> Figure:
    """Film and asperity pressure [MPa] over θ [deg] × y [mm] at rest, lift-off and top speed."""
    if getattr(result, "model", None) is None:
        raise ValueError("plot_pressure_maps needs the fields, i.e. a result with its model")
    ins = _instants(result)
    chosen = [k for k in instants if k in ins] or ["rest"]
    th, y, ylabel = _edges(result)
    fig, axes = _figure(len(chosen), 2, size=(12.0, 2.6 + 2.4 * len(chosen)),
                        sharex=True, sharey=True)
    for row, key in enumerate(chosen):
        f = result.fields_at(ins.get(key, float(result.t[0])))
        where = f"{INSTANT_LABEL.get(key, key)} (t = {f['t']:.3g} s, {_rpm(f['speed_rpm'])})"
        for col, (name, cmap, text) in enumerate((
                ("film_pressure", "viridis", "film pressure"),
                ("asperity_pressure", "inferno", "asperity contact pressure"))):
            ax = axes[row, col]
            _map(fig, ax, th, y, _centre(f[name]), 1e6, cmap, f"{text} [MPa]")
            top = np.nanmax(f[name])
            peak = f"max {_num(top / 1e6)} MPa" if top > 0 else "none"
            ax.set_title(f"{text} {where}: {peak}", fontsize="medium")
            ax.set_ylabel(ylabel)
    for ax in axes[-1]:
        ax.set_xlabel("θ from the load line [deg]")
    fig.suptitle(f"Film and asperity pressure of {_name(result)}: the load moves from the "
                 f"asperities to the film")
    return _finish(fig, path)


# ----------------------------------------------------------------------------------------------
# wear
# ----------------------------------------------------------------------------------------------
def plot_wear(result, path=None) -> Figure:
    """Wear volume over time (start-up vs stopping) and the shell wear-depth field."""
    s = result.summary
    fig = Figure(figsize=(12.0, 8.0), layout="constrained")
    gs = fig.add_gridspec(2, 2)
    vx = fig.add_subplot(gs[0, 0])
    px = fig.add_subplot(gs[0, 1])
    mx = fig.add_subplot(gs[1, :])

    wv = np.asarray(result.wear_volume, float)
    unit, scale = _volume_unit(np.nanmax(np.abs(wv)) if len(wv) else 0.0)
    t = np.asarray(result.t)
    for name, m in _phase_masks(result).items():
        if m.any():
            vx.plot(t, _branch(wv, m) / scale, lw=1.8, **PHASE_STYLE[name])
    _mark_events(vx, result)
    up, down = s.get("wear_volume_start_up", float("nan")), s.get("wear_volume_stopping",
                                                                  float("nan"))
    total = (up if _finite(up) else 0.0) + (down if _finite(down) else 0.0)
    share = f"{100 * up / total:.3g} %" if _finite(up) and total > 0 else "n/a"
    vx.set_title(f"Wear volume: start-up {_num(up / scale)} {unit}, stopping "
                 f"{_num(down / scale)} {unit}", fontsize="medium")
    vx.set_xlabel("time t [s]")
    vx.set_ylabel(f"cumulative wear volume [{unit}]")
    vx.legend(fontsize="small")
    vx.grid(alpha=0.3)

    wd = _centre(result.wear_depth)
    dunit, dscale = _depth_unit(np.nanmax(wd) if wd.size else 0.0)
    th, y, ylabel = _edges(result)
    _map(fig, mx, th, y, wd, dscale, "magma", f"wear depth [{dunit}]")
    mx.set_xlabel("θ from the load line [deg]")
    mx.set_ylabel(ylabel)
    mx.set_title(f"Shell wear depth after the cycle: max {_num(np.nanmax(wd) / dscale)} {dunit}",
                 fontsize="medium")

    thc = 0.5 * (th[:-1] + th[1:])
    px.plot(thc, wd.max(axis=1) / dscale, color="tab:red", label="max over the width")
    px.plot(thc, wd.mean(axis=1) / dscale, color="tab:purple", ls="--",
            label="mean over the width")
    px.set_xlim(th[0], th[-1])
    px.set_xticks(np.arange(-180, 181, 90))
    px.set_xlabel("θ from the load line [deg]")
    px.set_ylabel(f"wear depth [{dunit}]")
    px.set_title("Circumferential wear profile", fontsize="medium")
    px.legend(fontsize="small")
    px.grid(alpha=0.3)
    fig.suptitle(f"Archard wear of the shell of {_name(result)}: {share} during start-up")
    return _finish(fig, path)


# ----------------------------------------------------------------------------------------------
PLOTS = {
    "friction": plot_friction,
    "film": plot_film,
    "locus": plot_locus,
    "pressure_maps": plot_pressure_maps,
    "wear": plot_wear,
}


def save_cycle_plots(result, out_dir) -> dict[str, Path]:
    """All plots of a cycle as ``<name>.png`` in ``out_dir``; returns {name: path}.

    Without ``result.model`` the pressure maps (which need the fields) are left out.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = {}
    for name, fn in PLOTS.items():
        if name == "pressure_maps" and getattr(result, "model", None) is None:
            continue
        path = out / f"{name}.png"
        fn(result, path)
        written[name] = path
    return written
