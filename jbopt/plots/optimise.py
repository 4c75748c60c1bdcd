"""Figures of optimal ramps: the optimum against the linear ramp over time, and the trade-off
fronts. Matplotlib's object
API only (no pyplot state); with ``path`` the figure is saved and the path returned."""
from __future__ import annotations

import numpy as np


def _finish(fig, path):
    if path is not None:
        fig.savefig(path, dpi=110)
        return path
    return fig


def plot_optimum(opt, baseline=None, path=None):
    """Speed, acceleration, drive torque against its limit, wear rate and cumulative wear over
    time: the re-simulated optimum against the linear ramp (``baseline`` CycleResult)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 7.5), layout="constrained")
    ax = fig.subplots(2, 3).ravel()
    cyc = opt.resimulated_cycle
    series = [("optimum", cyc, "C0")] + ([("linear ramp", baseline, "C1")] if baseline else [])
    wins = opt.ramp_windows()
    if opt.phase == "stopping":
        t0 = wins[0][0]
        t_end = t0 + opt.ramp_time * 1.3
    else:
        t0, t_end = 0.0, opt.ramp_time * 1.3 if opt.phase == "start-up" else cyc.t[-1]
    for name, r, col in series:
        sel = (r.t >= t0) & (r.t <= t_end)
        t = r.t[sel]
        ax[0].plot(t, r.speed_rpm[sel], col, label=name)
        ax[1].plot(t, r.acceleration[sel], col, label=name)
        ax[2].plot(t, r.drive_torque[sel], col, label=name)
        rate = np.gradient(r.wear_volume, r.t)
        ax[3].plot(t, rate[sel], col, label=name)
        ax[4].plot(t, r.wear_volume[sel] - np.interp(t0, r.t, r.wear_volume), col, label=name)
        ax[5].plot(t, r.asperity_load_share[sel], col, label=name)
    ax[2].plot(opt.sample_times + t0, opt.drive_torque, "k.", ms=3, label="optimiser samples")
    # only the limits of the phases shown: a start-up drives (+limit), a stop brakes (-limit)
    limits = {"start-up": (1,), "stopping": (-1,)}.get(opt.phase, (1, -1))
    for sign in limits:
        ax[2].axhline(sign * opt.torque_limit, color="r", ls="--", lw=1)
    titles = ["speed [rpm]", "acceleration [rad/s²]", "drive torque J·a + M_f [N m] (limit --)",
              "wear rate [m³/s]", "wear volume [m³]", "asperity load share [-]"]
    for a, ti in zip(ax, titles):
        a.set_title(ti, fontsize=10)
        a.set_xlabel("t [s]")
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    ax[2].legend(fontsize=8)
    # two lines: on one the title was wider than the figure and clipped at both ends
    fig.suptitle(f"optimal {opt.phase} ramp, {len(opt.durations)} torque pieces, "
                 f"{opt.grid[0]} x {opt.grid[1]} grid, Ipopt {opt.ipopt_status}\nwear "
                 f"{opt.wear_volume:.3g} m³ vs linear {opt.baseline_wear_volume:.3g} m³ "
                 f"({100 * opt.wear_reduction:.1f} % less on this grid)", fontsize=11)
    return _finish(fig, path)


def plot_tradeoff(tr, path=None):
    """Wear per cycle of the optimum, the linear and the fastest ramp against ramp time and
    against torque limit; the infeasible side of each sweep shaded."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axs = fig.subplots(1, 2)
    for ax, x, pre, lim, xl, fixed in (
            (axs[0], tr.ramp_times, "ramp_time", tr.smallest_feasible_ramp_time,
             "ramp time [s]", f"torque limit {tr.torque_limit:.3g} N m"),
            (axs[1], tr.torque_limits, "torque_limit", tr.smallest_feasible_torque_limit,
             "torque limit [N m]", f"ramp time {tr.ramp_time:.3g} s")):
        if x.size == 0:
            ax.set_visible(False)
            continue
        ok = getattr(tr, pre + "_feasible")
        ax.plot(x[ok], getattr(tr, pre + "_wear")[ok], "o-", color="C0", label="optimum")
        ax.plot(x, getattr(tr, pre + "_linear_wear"), "s--", color="C1", label="linear ramp")
        ax.plot(x, getattr(tr, pre + "_fastest_wear"), "^:", color="C2",
                label="fastest ramp (padded)")
        if np.isfinite(lim):
            lo = min(float(np.min(x)), lim)
            ax.axvspan(lo - 0.05 * (np.max(x) - lo + 1e-12), lim, color="0.85",
                       label="infeasible")
        for xi in x[~ok]:
            ax.axvline(xi, color="r", lw=0.8, ls=":")
        ax.set_xlabel(xl)
        ax.set_ylabel(f"{tr.phase} wear per cycle [m³]")
        ax.set_title(f"{fixed}, {tr.segments} pieces, {tr.grid[0]} x {tr.grid[1]}", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return _finish(fig, path)
