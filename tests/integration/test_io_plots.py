"""jbopt.io (result files and reading them back) and jbopt.plots on one small real cycle."""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from jbopt import io as jio
from jbopt import plots
from jbopt.problem_io import load_problem
from jbopt.results import CycleResult


@pytest.fixture(scope="module")
def problem(rig):
    return rig


@pytest.fixture(scope="module")
def result(problem):
    from jbopt.cycle import simulate_cycle

    return simulate_cycle(problem, grid=(16, 4))


def _strict(text):
    def reject(name):
        raise ValueError(name)

    return json.loads(text, parse_constant=reject)


def _truncated(result, n):
    """The first n samples of a result, as a failed cycle's partial result would be."""
    kw = {name: getattr(result, name)[:n] for name in (*CycleResult.TIME_SERIES, "phase", "x",
                                                        "z", "p", "tau")}
    return dataclasses.replace(result, **kw)


# -- io ----------------------------------------------------------------------------------------
def test_save_cycle_round_trip(result, problem, tmp_path):
    written = jio.save_cycle(result, tmp_path, problem)
    assert set(written) == {"summary", "timeseries", "fields", "problem"}
    ts, units = jio.load_timeseries(tmp_path, with_units=True)
    assert list(ts) == [*CycleResult.TIME_SERIES, "phase"]
    for name in CycleResult.TIME_SERIES:
        np.testing.assert_array_equal(ts[name], getattr(result, name))  # repr: exact
    np.testing.assert_array_equal(ts["phase"], result.phase)
    assert units["t"] == "s" and units["min_film_thickness"] == "m"
    assert units["friction_torque"] == "N m" and units["wear_volume"] == "m^3"
    s = jio.load_cycle_summary(tmp_path)
    assert s["problem"] == problem.name and s["grid"] == [16, 4]
    assert s["samples"] == len(result.t)
    for k, v in result.summary.items():
        if k != "grid":
            assert s[k] == v, k
    assert load_problem(written["problem"]) == problem


def test_summary_nan_is_null(result, tmp_path):
    """A plain-dict summary with NaN/inf (e.g. built by hand): written as null, read as None."""
    r = dataclasses.replace(result, summary={**result.summary, "touch_down_speed": math.nan,
                                             "lift_off_speed": math.inf})
    jio.save_cycle(r, tmp_path)
    d = _strict((tmp_path / "summary.json").read_text())
    assert d["touch_down_speed"] is None and d["lift_off_speed"] is None
    assert d["problem"] == "testrig"  # from the model when no problem is given
    assert not (tmp_path / "problem.toml").exists()
    assert jio.load_cycle_summary(tmp_path)["touch_down_speed"] is None


def test_never_lifted_off_says_why(result, tmp_path):
    """A cycle that ends before lift-off (the first 4 samples, all in contact): lift-off and
    touch-down speeds are None with lifted_off / touched_down False, in Python and in the file;
    the key instants and every plot leave them out instead of failing."""
    short = _truncated(result, 4)
    s = short._summarise({}, 0.0, 0.0, False)
    assert s.lift_off_speed is None and s["lift_off_speed"] is None and s.lifted_off is False
    assert s.touch_down_speed is None and s.touched_down is False
    short = dataclasses.replace(short, summary=s)
    assert "lift_off" not in short.key_instants() and "touch_down" not in short.key_instants()
    assert "never lifted off" in str(short)
    jio.save_cycle(short, tmp_path)
    d = _strict((tmp_path / "summary.json").read_text())
    assert d["lift_off_speed"] is None and d["lifted_off"] is False
    assert d["touch_down_speed"] is None and d["touched_down"] is False
    assert set(plots.save_cycle_plots(short, tmp_path / "plots")) == set(plots.PLOTS)


def test_summary_units_cover_every_key(result, tmp_path):
    jio.save_cycle(result, tmp_path)
    d = _strict((tmp_path / "summary.json").read_text())
    assert set(d) - {"units"} == set(d["units"])
    assert d["units"]["breakaway_time"] == "s" and d["units"]["breakaway_speed"] == "rpm"
    assert d["units"]["lift_off_speed"] == "rpm" and d["units"]["radial_clearance"] == "m"


def test_no_nan_in_written_files(result, tmp_path):
    """A non-finite sample is an empty CSV cell (read back as NaN), never the text 'nan'."""
    bad = np.array(result.acceleration, float)
    bad[3] = math.nan
    jio.save_cycle(dataclasses.replace(result, acceleration=bad), tmp_path)
    for name in ("summary.json", "timeseries.csv"):
        assert "nan" not in (tmp_path / name).read_text().lower(), name
    ts = jio.load_timeseries(tmp_path)
    assert math.isnan(ts["acceleration"][3])
    np.testing.assert_array_equal(np.delete(ts["acceleration"], 3), np.delete(bad, 3))
    f = jio.load_fields(tmp_path)
    assert all(np.isfinite(v).all() for k, v in f.items() if k != "instants")


def test_fields_npz(result, tmp_path):
    jio.save_cycle(result, tmp_path)
    f = jio.load_fields(tmp_path)
    ins = result.key_instants()
    assert list(f["instants"]) == list(ins)
    np.testing.assert_array_equal(f["instant_times"], list(ins.values()))
    np.testing.assert_array_equal(f["theta"], result.model.grid.theta)
    np.testing.assert_array_equal(f["y"], result.model.grid.y)
    np.testing.assert_array_equal(f["wear_depth"], result.wear_depth)
    for name, t in ins.items():
        ref = result.fields_at(t)
        for key in jio.FIELD_NAMES:
            np.testing.assert_array_equal(f[f"{name}/{key}"], ref[key])
        assert float(f[f"{name}/t"]) == ref["t"]


def test_save_cycle_without_model(result, tmp_path):
    r = dataclasses.replace(result, model=None)
    jio.save_cycle(r, tmp_path)
    f = jio.load_fields(tmp_path)
    assert "instants" not in f
    np.testing.assert_array_equal(f["wear_depth"], result.wear_depth)


def test_save_steady(problem, tmp_path):
    from jbopt.steady import steady_state

    state = steady_state(problem, "2000 rpm", grid=(16, 4))
    path = jio.save_steady(state, tmp_path / "sub" / "steady.json")
    d = _strict(path.read_text())
    assert d == pytest.approx(state.scalars())
    assert set(d) == set(jio.STEADY_UNITS)


# -- plots -------------------------------------------------------------------------------------
def _labels(fig):
    return [ax.get_xlabel() + " | " + ax.get_ylabel() for ax in fig.axes]


@pytest.mark.parametrize("name", list(plots.PLOTS))
def test_each_plot(result, name, tmp_path):
    fig = plots.PLOTS[name](result, tmp_path / f"{name}.png")
    assert isinstance(fig, Figure)
    assert (tmp_path / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    labelled = [lab for lab in _labels(fig) if "[" in lab]
    assert labelled, f"{name}: no axis label with a unit"
    assert fig.get_suptitle()


def test_axis_units(result):
    f = plots.plot_film(result)
    assert any("h_min [µm]" in lab for lab in _labels(f))
    assert any("eccentricity ratio" in lab for lab in _labels(f))
    m = plots.plot_pressure_maps(result)
    assert any("θ from the load line [deg]" in lab and "y [mm]" in lab for lab in _labels(m))
    fr = plots.plot_friction(result)
    assert any("speed n [rpm]" in lab for lab in _labels(fr))


def test_friction_branches(result):
    fig = plots.plot_friction(result)
    labels = [ln.get_label() for ln in fig.axes[1].get_lines()]
    assert any(lab.startswith("start-up") for lab in labels)
    assert any(lab.startswith("stopping") for lab in labels)


def test_locus_orientation(result):
    """Load down the page: at rest the shaft centre sits at the bottom of the circle."""
    fig = plots.plot_locus(result)
    rest = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("at rest")][0]
    x, y = rest.get_xdata()[0], rest.get_ydata()[0]
    assert y == pytest.approx(-result.eccentricity_ratio[0])
    assert abs(x) < 1e-6
    top = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("top speed")][0]
    assert top.get_xdata()[0] > 0  # attitude ψ > 0: displaced in the direction of rotation


def test_save_cycle_plots_and_partial(result, tmp_path):
    written = plots.save_cycle_plots(result, tmp_path / "full")
    assert set(written) == set(plots.PLOTS)
    assert all(p.is_file() for p in written.values())
    short = _truncated(result, 4)  # a cycle that failed right after the start
    assert set(plots.save_cycle_plots(short, tmp_path / "short")) == set(plots.PLOTS)
    bare = dataclasses.replace(result, model=None)
    written = plots.save_cycle_plots(bare, tmp_path / "bare")
    assert set(written) == set(plots.PLOTS) - plots.NEEDS_MODEL
    assert {"pressure_maps", "film_maps", "stribeck"} == plots.NEEDS_MODEL
    for name in plots.NEEDS_MODEL:
        with pytest.raises(ValueError, match="model"):
            plots.PLOTS[name](bare)


# -- new figures -------------------------------------------------------------------------------
def test_mixed_phase_zooms_on_breakaway_and_touch_down(result):
    s = result.summary
    ins = result.key_instants()
    fig = plots.plot_mixed_phase(result)
    up, down = fig.axes[0], fig.axes[3]  # torque axes of the two columns (twins in between)
    lo, hi = up.get_xlim()
    assert lo == 0.0 and hi == pytest.approx(2e3 * ins["lift_off"])  # ms: breakaway → lift-off
    assert lo <= 1e3 * s.breakaway_time <= hi
    lo, hi = down.get_xlim()
    assert lo < 1e3 * ins["touch_down"] < hi
    # no drive torque in the zoom: its inertia part (J dω/dt) would squash the friction again
    labels = {ln.get_label() for ax in fig.axes for ln in ax.get_lines()}
    assert "drive torque" not in labels and "friction torque (total)" in labels
    assert any(lab.startswith("breakaway") for lab in labels)


def test_touch_down_instant_is_where_the_asperities_take_the_load_back(result):
    """At a standstill touch-down the instant is the 1 % crossing of the asperity load share
    (on the squeeze film), not the first sample at 0 rpm."""
    ins = result.key_instants()
    i = result.sample_at(ins["touch_down"])
    share = result.asperity_load_share
    assert result.phase[i] == "stopping" and result.summary.touch_down_speed == 0.0
    assert share[i - 1] < 0.01 <= share[i + 1]


def test_film_maps_at_the_key_instants(result):
    fig = plots.plot_film_maps(result)
    ins = result.key_instants()
    assert list(ins) == ["rest", "breakaway", "lift_off", "top_speed", "touch_down", "end"]
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert len(titles) == 2 * len(ins)
    rows = [ax.get_ylabel() for ax in fig.axes if "y [mm]" in ax.get_ylabel()]
    for key in ("at rest", "at breakaway", "at lift-off", "at top speed", "at touch-down"):
        assert sum(r.startswith(key) for r in rows) == 1, key  # the instant names its row
    fill = [ax.collections[0] for ax in fig.axes if ax.get_title().startswith("fill ratio")]
    assert all(m.norm.vmin == 0.0 and m.norm.vmax == 1.0 for m in fill)
    top = result.fields_at(ins["top_speed"])
    assert (top["fill_ratio"] < 0.99).any()  # a cavitated zone at top speed, as the map shows


def test_stribeck_is_friction_coefficient_over_hersey_number(result, problem):
    """The curve of notebook 01: μ = M_f/(W R) against η N/p, N in rev/s, p = W/(D B)."""
    fig = plots.plot_stribeck(result)
    b, W = problem.bearing, problem.shaft.load
    eta, p = problem.lubricant.dynamic_viscosity(), W / (b.diameter * b.width)
    # samples below the friction regularisation speed are left out (and the title says so)
    n_min = problem.solver.friction_regularisation_speed / b.radius * 30 / math.pi
    up = (result.phase == "start-up") & (result.speed_rpm >= n_min)
    assert 0 < up.sum() < (result.phase == "start-up").sum()
    line = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "start-up"][0]
    np.testing.assert_allclose(line.get_xdata(), eta * result.speed_rpm[up] / 60 / p, rtol=1e-14)
    np.testing.assert_allclose(line.get_ydata(), result.friction_torque[up] / (W * b.radius),
                               rtol=1e-14)
    assert fig.axes[0].get_xscale() == "log" and fig.axes[0].get_yscale() == "log"
    dropped = int((result.speed_rpm < n_min).sum())
    assert f"{dropped} samples below" in fig.get_suptitle()
    # no point at the round-off speeds (~1e-12 rpm) a run-down ends with: the axis spans the
    # speeds the shaft really turns at, not 16 decades
    lo, hi = fig.axes[0].get_xlim()
    assert hi / lo < 1e5


class _Overlapping:
    """A result whose fields at rest have the nominal gap pushed 0.3 µm negative around the
    load line (as on a tilted shaft's edge): the film map must draw those cells."""

    def __init__(self, result):
        self._r = result

    def __getattr__(self, name):
        return getattr(self._r, name)

    def fields_at(self, t):
        f = dict(self._r.fields_at(t))
        f["film_thickness"] = f["film_thickness"] - 0.3e-6
        return f


def test_film_maps_draw_a_negative_nominal_gap(result):
    fig = plots.plot_film_maps(_Overlapping(result))
    maps = [ax for ax in fig.axes if ax.get_title().startswith("film thickness")]
    rest = maps[0].collections[0]
    h = np.asarray(rest.get_array())
    assert h.min() < 0 and np.isfinite(h).all()  # drawn, not left out as a white gap
    assert rest.norm.vmin <= h.min() and rest.norm(h.min()) >= 0  # on the colour scale
    assert "mean planes overlap" in maps[0].get_title()
    assert "h = 0" in fig.get_suptitle()  # the h = 0 line is explained
    assert any(len(ax.collections) > 1 for ax in maps)  # the h = 0 contour


def test_moments_of_an_aligned_shaft_are_drawn_as_zero(result):
    fig = plots.plot_moments(result)
    ax = fig.axes[0]
    assert "aligned shaft: moments at round-off level" in ax.get_title()
    for line in ax.get_lines()[:4]:
        assert not np.any(line.get_ydata())  # no 1e-12 N m round-off drawn as spikes
    assert fig.get_suptitle().startswith("Aligned shaft")


def test_titles_fit_inside_the_figures(result, tmp_path):
    """No title or axis label sticks out of its figure (they were clipped at both ends)."""
    for name, fn in plots.PLOTS.items():
        fig = fn(result, tmp_path / f"{name}.png")
        renderer = FigureCanvasAgg(fig).get_renderer()
        width, height = fig.bbox.width, fig.bbox.height
        texts = [fig._suptitle] + [t for ax in fig.axes for t in
                                   (ax.title, ax.xaxis.label, ax.yaxis.label)]
        for t in texts:
            if t is None or not t.get_text():
                continue
            box = t.get_window_extent(renderer)
            assert box.x0 >= -1 and box.x1 <= width + 1, (name, t.get_text())
            assert box.y0 >= -1 and box.y1 <= height + 1, (name, t.get_text())


def test_wear_maps_share_one_colour_scale(result):
    """wear.png and scar_profiles.png: one colour map, 0 at the bottom of the scale."""
    mesh = plots.plot_wear(result).axes[2].collections[0]
    assert mesh.get_cmap().name == plots.WEAR_CMAP
    # the scale starts at 0 (or at a round-off negative wear depth of ~1e-26 m)
    assert mesh.norm.vmin == pytest.approx(0.0, abs=1e-12 * mesh.norm.vmax)


def test_progress_callback_and_bar(problem, capsys):
    from jbopt.cycle import simulate_cycle

    events = []
    r = simulate_cycle(problem, grid=(8, 2), progress=events.append)
    assert events[0].done == 0.0 and events[0].unit == "s" and events[0].task == "cycle"
    assert events[-1].finished and events[-1].done == pytest.approx(r.t[-1], rel=1e-12)
    done = [e.done for e in events]
    assert done == sorted(done) and all(e.total == events[0].total for e in events)
    assert "rpm" in events[-2].message
    simulate_cycle(problem, grid=(8, 2), progress=True)
    err = capsys.readouterr().err
    assert "cycle" in err and "100%" in err


def _optimum(result, phase):
    """The attributes plot_optimum reads, around a real cycle (no Ipopt run: this checks the
    figure, not the optimiser)."""
    from types import SimpleNamespace

    from jbopt.profile import Segment, ramp_windows

    segs = (Segment(0.5, drive_torque=5.0, torque_driven=True, phase="start-up"),
            Segment(1.0, torque_driven=False, phase="start-up"),
            Segment(0.5, drive_torque=-5.0, torque_driven=True, phase="stopping"),
            Segment(0.5, torque_driven=True, phase="stopping"))
    pieces = 2 // (2 if phase == "both" else 1)  # RampOptimum.pieces_per_ramp of 2 durations
    return SimpleNamespace(resimulated_cycle=result, segments=segs, phase=phase,
                           ramp_windows=lambda: ramp_windows(segs, phase, pieces),
                           durations=[0.25, 0.25], ramp_time=0.5,
                           sample_times=np.array([0.0, 0.1]), drive_torque=np.array([4.0, 4.0]),
                           torque_limit=10.0, grid=(16, 4), ipopt_status="Solve_Succeeded",
                           wear_volume=1e-14, baseline_wear_volume=2e-14, wear_reduction=0.5)


@pytest.mark.parametrize("phase, limits", [("start-up", {10.0}), ("stopping", {-10.0}),
                                           ("both", {10.0, -10.0})])
def test_optimum_draws_the_limits_of_the_phases_shown(result, phase, limits):
    from jbopt.plots.optimise import plot_optimum

    fig = plot_optimum(_optimum(result, phase), baseline=result)
    torque = fig.axes[2]
    drawn = {ln.get_ydata()[0] for ln in torque.get_lines()
             if ln.get_linestyle() == "--" and len(set(ln.get_ydata())) == 1}
    assert drawn == limits  # a start-up is never braked: no -10 N m line on it
    renderer = FigureCanvasAgg(fig).get_renderer()
    box = fig._suptitle.get_window_extent(renderer)
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width  # the title is not clipped
