"""The figure of a drive front (:class:`jbopt.fronts.FrontResult`): start-up wear against the
time to top speed (every point: the trade-off a ramp-time requirement makes), against the torque
limit and against the power limit, and the friction energy of the start against its time. Wear
in 1e-13 m³; built without pyplot (jbopt.plots.common)."""
from __future__ import annotations

from jbopt.plots.common import new_figure, save_figure

__all__ = ["plot_front"]

_STYLE = {"torque": ("tab:red", "^", "fastest start, torque limit"),
          "power": ("tab:purple", "D", "fastest start, power limit"),
          "linear": ("k", "o", "linear ramp")}


def _ok(result, kind):
    return [r for r in result.of(kind) if r["status"] == "ok"]


def _series(a, rows, x, y, kind, scale=1.0, label=True):
    if not rows:
        return
    colour, marker, name = _STYLE[kind]
    a.plot([r[x] for r in rows], [r[y] * scale for r in rows], marker=marker, color=colour,
           label=name if label else None)
    for r in rows:  # a point the drive cannot run is drawn hollow
        if not r["within_drive"]:
            a.plot([r[x]], [r[y] * scale], marker=marker, ms=10, mfc="none", color="0.3")


def plot_front(result, path=None):
    """Four panels of ``result`` (module docstring), saved as ``path`` when given; returns the
    Figure."""
    fig, ax = new_figure(2, 2, (11.0, 8.0))
    (wt, wT), (wP, et) = ax
    for kind in ("torque", "power", "linear"):
        _series(wt, _ok(result, kind), "ramp_time", "start_up_wear", kind, 1e13)
        _series(et, _ok(result, kind), "ramp_time", "friction_energy_to_top_speed", kind)
    _series(wT, _ok(result, "torque"), "torque_limit", "start_up_wear", "torque", 1e13)
    _series(wP, _ok(result, "power"), "power_limit", "start_up_wear", "power", 1e13)
    wear = "start-up wear [1e-13 m³]"
    wt.set(xlabel="time to top speed [s]", ylabel=wear, title="Wear per start against ramp time")
    wT.set(xlabel="drive torque limit [N m]", ylabel=wear, title="Motor sizing: torque")
    wP.set(xlabel=f"drive power limit [W] (torque limit {result.torque_limit:.3g} N m)",
           ylabel=wear, title="Motor sizing: power")
    et.set(xlabel="time to top speed [s]", ylabel="friction energy to top speed [J]",
           title="Friction work of the start")
    for a in (wt, wT, wP, et):
        if a.lines:
            a.set_ylim(0, 1.15 * a.dataLim.y1)  # from zero: the ratios read off the axis
            a.legend(fontsize="small", loc="lower right")
        else:
            a.text(0.5, 0.5, "no points of this kind", ha="center", va="center",
                   transform=a.transAxes, color="0.5")
    fig.suptitle(f"Drive front of '{result.problem_name}' ({result.grid[0]}×{result.grid[1]} "
                 "grid); hollow: beyond the drive")
    return save_figure(fig, path)
