"""The automatic grid (jbopt.auto_grid), graded rows ([grid.refine_axial]), supply alignment,
grid resolution at the API entry points and the GridWarning.

No refinement runs here (those are benchmarks/bench_autogrid.py and the slow test at the end):
these tests check that the automatic grid meets the criteria it claims, that graded rows are
the same operators as uniform ones, and the contracts of Grid, resolve_grid and the warning.
Grids are small (a model build or a short start-up, seconds): each test says why."""
from __future__ import annotations

import dataclasses
import math
import warnings

import casadi as ca
import numpy as np
import pytest
from _film import film_fields_at
from _paths import PROBLEMS

import jbopt
from jbopt import autogrid, reynolds
from jbopt.convergence import resting_contact_arc
from jbopt.grid import FilmGrid, graded_rows
from jbopt.model import BearingModel
from jbopt.problem import Grid, GridRefine, GridRefineAxial, ProblemError, Supply
from jbopt.problem_io import load_problem, problem_from_dict, problem_to_toml, save_problem
from jbopt.profile import Segment
from jbopt.sensitivities import with_value

BUNDLED = sorted(p.name for p in PROBLEMS.glob("*.toml"))


def _bundled(name):
    return load_problem(PROBLEMS / name)


# ----------------------------------------------------------------------------------------------
# Grid: refined, round trip, auto
# ----------------------------------------------------------------------------------------------
def test_refined_scales_the_counts_and_keeps_every_grading(rig):
    g = Grid(48, 4, GridRefine(0.35, 4.0), GridRefineAxial(3.0), align_supply=True)
    r = g.refined(theta=2, y=2)
    assert (r.circumferential, r.axial) == (96, 8)
    assert (r.refine, r.refine_axial, r.align_supply) == (g.refine, g.refine_axial, True)
    assert g.refined(theta=2, y=1).shape == (96, 4) and g.refined(theta=1, y=2).shape == (48, 8)
    assert g.refined(theta=0.5, y=0.5).shape == (24, 2)
    auto = rig.with_grid(Grid(auto=True)).grid
    assert auto.auto and not auto.refined(2, 2).auto  # refining gives an explicit grid
    with pytest.raises(ValueError, match="theta"):
        g.refined(theta=0)


@pytest.mark.parametrize("name", BUNDLED)
def test_auto_grid_round_trips_through_a_problem_file(name, tmp_path):
    """auto_grid's result written as [grid] keys and read back is the same Grid."""
    p = _bundled(name)
    if p.elasticity.model == "file":
        pytest.skip("a compliance file fits one grid: no automatic grid")
    g = jbopt.auto_grid(p)
    assert not g.auto
    path = tmp_path / "p.toml"
    save_problem(p.with_grid(g), path)
    assert load_problem(path).grid == g


def test_a_problem_without_grid_is_automatic_and_written_back_as_auto(rig_doc):
    doc = dict(rig_doc)
    doc.pop("grid")
    p = problem_from_dict(doc)
    assert p.grid.auto and p.grid.shape == jbopt.auto_grid(p).shape
    text = problem_to_toml(p)
    assert "[grid]\nauto = true\n" in text
    import tomllib

    assert problem_from_dict(tomllib.loads(text)) == p
    doc["grid"] = {"auto": True}
    assert problem_from_dict(doc) == p
    heavier = dataclasses.replace(p, shaft=dataclasses.replace(p.shaft, load=8000.0))
    assert heavier.grid.auto and heavier.grid == dataclasses.replace(
        jbopt.auto_grid(heavier), auto=True)  # re-chosen for the new load


def test_grid_keys_errors_name_key_value_and_range(rig_doc):
    doc = dict(rig_doc)
    doc["grid"] = {"auto": True, "axial": 4}
    with pytest.raises(ProblemError, match=r"grid\.axial = 4: not with auto = true"):
        problem_from_dict(doc)
    doc["grid"] = {"auto": "yes"}
    with pytest.raises(ProblemError, match=r"grid\.auto = .*true or false"):
        problem_from_dict(doc)
    doc["grid"] = {"circumferential": 48, "axial": 4, "refine_axial": {"size_ratio": 200}}
    with pytest.raises(ProblemError, match=r"grid\.refine_axial\.size_ratio = 200: .*\[1, 100\]"):
        problem_from_dict(doc)
    doc["grid"] = {"circumferential": 48}
    with pytest.raises(ProblemError, match=r"grid\.axial is missing"):
        problem_from_dict(doc)


# ----------------------------------------------------------------------------------------------
# graded rows
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("na, ratio, growth", [(4, 3.0, 1.5), (12, 9.0, 1.5), (7, 2.0, 1.2),
                                               (16, 100.0, 2.0)])
def test_graded_rows_fill_the_width_symmetric_growing_from_the_edges(na, ratio, growth):
    B = 0.016
    e = graded_rows(na, B, ratio, growth)
    d = np.diff(e)
    assert e[0] == -0.5 * B and e[-1] == 0.5 * B and np.all(d > 0)
    assert np.allclose(d, d[::-1], rtol=1e-12)
    half = d[: (na + 1) // 2]
    assert np.all(half[1:] / half[:-1] <= growth * (1 + 1e-12))
    assert d.max() / d.min() <= ratio * (1 + 1e-12)


def test_graded_rows_geometry(rig):
    p = rig.with_grid(Grid(24, 8, refine_axial=GridRefineAxial(4.0)))
    g = FilmGrid.from_problem(p)
    assert not g.uniform and g.uniform_rings and not g.uniform_rows
    assert np.allclose(g.y, 0.5 * (g.row_edges[1:] + g.row_edges[:-1]))
    assert g.area_sum(np.ones(g.n_cells)) == pytest.approx(2 * math.pi * g.radius * g.width)
    dn = g.field(g.north_distance)[0]
    assert np.allclose(dn[:-1], np.diff(g.y)) and dn[-1] == pytest.approx(g.row_dy[-1])
    for name in ("dy", "cell_area", "dx"):
        with pytest.raises(ValueError, match="graded"):
            getattr(g, name)


def _state(m):
    g = m.grid
    q = np.array([0.7, 0.3])
    hT = np.asarray(m.expected_gap(q, np.zeros(g.n_cells))).ravel()
    fill = np.where(np.sin(g.cell_theta - 0.4) > 0, 0.7,
                    1.0 + 1e-3 * np.cos(3 * g.cell_y / g.width))
    return (fill * hT / m.clearance)[m.state_cells], q


def test_uniform_rows_through_the_graded_path_give_the_uniform_results(rig):
    """The per-cell code path on equal rows (y_edges given) reproduces the uniform one: every
    stage reads the row sizes from the grid (24x6: a model build, the operators only)."""
    m = BearingModel(rig, (24, 6))
    s, q = _state(m)
    ref = film_fields_at(m, s, q, 200.0)
    uniform = FilmGrid.from_problem(rig, (24, 6))
    m.grid = dataclasses.replace(uniform, y_edges=np.asarray(uniform.row_edges))
    assert not m.grid.uniform and not m.grid.uniform_rows
    got = film_fields_at(m, s, q, 200.0)
    for k, v in ref.items():
        assert np.allclose(got[k], v, rtol=1e-11, atol=1e-11 * np.abs(v).max()), k


def test_oil_balance_identity_on_graded_rows(rig):
    """Σ A_k·dm_k/dt over the film cells equals supply inflow − edge leakage, exactly (16x8)."""
    m = BearingModel(rig.with_grid(Grid(16, 8, refine_axial=GridRefineAxial(4.0))))
    g = m.grid
    s, q = _state(m)
    f = film_fields_at(m, s, q, 200.0)
    dM = float(g.cell_areas[m.state_cells] @ f["dm_dt"].ravel())
    flows = (f["supply_flow"] - f["leakage_flow"]).item()
    assert dM == pytest.approx(flows, rel=1e-12, abs=1e-12 * abs(flows))


def test_linear_pressure_across_graded_rows_gives_exact_face_fluxes(rig):
    """p linear in y falling to ambient at the +y edge, on graded rows (16x12, ratio 6): every
    north-face flux, the edge flux against the p = 0 ghost included, is −G·slope exactly (the
    edge rows are where the axial gradient is resolved)."""
    g = FilmGrid.from_problem(rig.with_grid(Grid(16, 12, refine_axial=GridRefineAxial(6.0))))
    assert g.row_dy.max() / g.row_dy.min() > 5
    slope = -3.0e7
    p = np.tile(slope * (g.y - 0.5 * g.width), 16)
    G = (ca.DM.ones(g.n_cells), 2.0 * ca.DM.ones(g.n_cells))
    qn = np.asarray(reynolds.face_fluxes(g, _Laws(g.n_cells), G, ca.DM.ones(g.n_cells),
                                         ca.DM(p), 0.0)["qn"]).ravel()
    assert np.allclose(qn, -2.0 * slope, rtol=1e-12)


class _Laws:
    def __init__(self, n):
        one = ca.DM.ones(n)
        self.expected_gap, self.flow_shear, self.sigma = one, 0 * one, 0.0


def test_ring_elasticity_refuses_graded_rows_and_its_auto_grid_is_uniform(rig_elastic):
    p = dataclasses.replace(rig_elastic, grid=Grid(16, 4, refine_axial=GridRefineAxial(3.0)))
    if p.elasticity.model != "ring":
        pytest.skip("the bundled elastic rig is not the ring model")
    with pytest.raises(ProblemError, match="graded"):
        BearingModel(p)
    g = jbopt.auto_grid(rig_elastic)
    assert g.refine is None and g.refine_axial is None


# ----------------------------------------------------------------------------------------------
# the automatic grid meets the criteria it claims
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", BUNDLED + ["heavy_thin_oil.toml@0.5kN"])
def test_auto_grid_meets_its_criteria(name):
    """Largest ring across the resting contact arc and edge rows within the error model's
    targets, every supply feature at its true area, counts within the limits (no model)."""
    p = _bundled(name.split("@")[0])
    if "@" in name:
        p = dataclasses.replace(p, shaft=dataclasses.replace(p.shaft, load=500.0))
    if p.elasticity.model == "file":
        pytest.skip("a compliance file fits one grid")
    g = jbopt.auto_grid(p)
    fg = FilmGrid.from_problem(p, g)
    arc = resting_contact_arc(p)
    from jbopt.autogrid import _largest_ring_in_arc

    ring = _largest_ring_in_arc(fg.ring_edges, arc) if arc is not None else 0.0
    edge, largest = float(max(fg.row_dy[0], fg.row_dy[-1])), float(fg.row_dy.max())
    e_t, e_edge = autogrid.predicted_errors(p, ring, edge)
    _, e_y = autogrid.predicted_errors(p, ring, edge, largest)
    # a uniform (ring-elastic) grid may need more rings than the limit allows: it stops there
    assert e_t <= autogrid.TARGET_THETA * (1 + 1e-9) or g.circumferential == 2048
    assert e_edge <= autogrid.TARGET_Y_EDGE * (1 + 1e-9)
    assert largest <= autogrid.largest_row_for(p) * (1 + 1e-9)
    assert e_y <= autogrid.TARGET_Y * (1 + 1e-9)
    assert autogrid.supply_mismatches(p, fg) == []
    assert jbopt.grid_warning(p, g) is None
    assert 8 <= g.circumferential <= 2048 and 4 <= g.axial <= 2048


@pytest.mark.parametrize("load, speed_rpm, viscosity", [
    (23040.0, 100.0, 1e-3), (3840.0, 100.0, 1e-3), (23040.0, 1000.0, 15e-3)])
def test_auto_grid_of_a_bearing_far_below_the_fitted_sommerfeld_range(rig, load, speed_rpm,
                                                                       viscosity):
    """Cases of studies/robustness.toml with S = 1e-4 … 6e-4 (30 MPa on 1 mPa·s oil): the edge
    law is not extrapolated below ERROR_MODEL["S_min"] (it asked for a row grading of 330-1550,
    beyond [grid.refine_axial]'s limit of 100, and auto_grid raised), so their rows are those
    of a bearing at S_min with the same contact arc."""
    p = with_value(with_value(with_value(rig, "shaft.load", load), "cycle.top_speed",
                              speed_rpm * math.pi / 30), "lubricant.viscosity", viscosity)
    assert autogrid.sommerfeld(p) < autogrid.ERROR_MODEL["S_min"]
    g = jbopt.auto_grid(p)
    assert g.refine_axial is None or g.refine_axial.size_ratio <= 100.0
    fg = FilmGrid.from_problem(p, g)
    edge = float(max(fg.row_dy[0], fg.row_dy[-1]))
    _, e_edge = autogrid.predicted_errors(p, 0.0, edge)
    assert e_edge <= autogrid.TARGET_Y_EDGE * (1 + 1e-9) and 4 <= g.axial <= 64
    m = autogrid.ERROR_MODEL
    at_s_min = autogrid._edge_coefficient(p) * m["S_min"] ** m["b"]
    assert at_s_min == pytest.approx(m["C_y"], rel=1e-12)


def _with_scheme(p, scheme):
    return dataclasses.replace(p, solver=dataclasses.replace(p.solver, couette_scheme=scheme))


@pytest.mark.parametrize("name", ["testrig.toml", "heavy_thin_oil.toml"])
def test_auto_grid_refines_the_arc_the_thinnest_gap_sweeps(name):
    """The fine window covers the resting contact arc and the short-bearing attitude angle at
    the film where the asperity contact ends (LIFT_OFF_FILM·σ), and every ring inside it is at
    most the ring e_θ allows (no model: the grid's edges only)."""
    p = _bundled(name)
    fg = FilmGrid.from_problem(p, jbopt.auto_grid(p))
    arc = resting_contact_arc(p)
    centre, half = autogrid.theta_window(p)
    sigma, c = p.surfaces.combined_rms_roughness, p.bearing.radial_clearance
    eps = 1 - autogrid.LIFT_OFF_FILM * sigma / c
    psi = math.atan2(math.pi * math.sqrt(1 - eps ** 2), 4 * eps)
    assert centre - half <= -arc / 2 + 1e-12 and centre + half >= max(arc / 2, psi) - 1e-12
    e = fg.ring_edges
    inside = (e[:-1] >= centre - half) & (e[1:] <= centre + half) | (
        (e[:-1] - 2 * math.pi >= centre - half) & (e[1:] - 2 * math.pi <= centre + half))
    assert inside.sum() > 10
    # supply alignment may move an edge by half a cell; the window is far from the supply
    assert np.diff(e)[inside].max() <= autogrid.theta_ring_for(p, autogrid.TARGET_THETA) * 1.001


def test_theta_error_is_first_order_upwind_and_limited_never_worse(rig):
    """e_θ halves with the ring on the upwind scheme (its Couette flux is first order); the
    limited scheme's e_θ is at most the upwind one and gives the rig fewer rings."""
    arc = resting_contact_arc(rig)
    up, lim = _with_scheme(rig, "upwind"), _with_scheme(rig, "limited")
    for x in (0.02, 0.1, 0.3):
        assert autogrid.theta_error(up, x * arc) == pytest.approx(
            2 * autogrid.theta_error(up, 0.5 * x * arc), rel=1e-12)
        assert autogrid.theta_error(lim, x * arc) <= autogrid.theta_error(up, x * arc)
    assert jbopt.auto_grid(lim).circumferential < jbopt.auto_grid(up).circumferential
    # the warning's θ criterion is the former one on the upwind scheme: 4 rings across the arc,
    # without the ramp factor (the rig's 10 N m drive: 1.48, which the automatic grid uses)
    assert autogrid.theta_error(up, arc / 4, fast_start=False) == pytest.approx(
        autogrid.WARN_THETA)
    assert autogrid.ramp_factor(up) == pytest.approx(1.48, abs=0.01)
    assert autogrid.theta_error(up, arc / 4) == pytest.approx(
        autogrid.WARN_THETA * autogrid.ramp_factor(up))


def test_ramp_factor_follows_the_fastest_start_the_drive_or_the_cycle_allows(rig):
    """The ramp factor (docs/convergence.md): 1 where the mixed phase is quasi-static (the heavy
    bearing) or the drive is slow, growing with the drive's torque, and the cycle's own start
    counts when it is faster than the drive's full torque (a prescribed ramp)."""
    heavy = _bundled("heavy_thin_oil.toml")
    assert autogrid.lift_off_ratio(heavy) == 1.0 and autogrid.ramp_factor(heavy) == 1.0
    mu_wr = 0.02 * 2000.0 * 0.024  # the rig's μWR [N m]
    factors = []
    for T in (1.2 * mu_wr, 3.0, 10.0, 40.0):
        p = with_value(rig, "cycle.drive_torque_limit", T)
        slow = p.with_segments([Segment(20.0, 314.159 / 20), Segment(0.05, 0.0)])
        # a = (T − μWR)/J: the drive's full torque from rest (the cycle's 15.7 rad/s² is slower)
        assert autogrid.fastest_acceleration(slow) == pytest.approx((T - mu_wr) / 5e-3)
        factors.append(autogrid.ramp_factor(slow))
    assert factors[0] == 1.0 and factors == sorted(factors) and factors[-1] > 2.0
    # not extrapolated beyond the largest lift-off ratio measured: a light bearing on viscous
    # oil (r ≈ 3000 here) gets the factor of r_max, not 0.5·sqrt(3000) = 27
    light = with_value(with_value(rig, "shaft.load", 100.0), "lubricant.viscosity", 0.2)
    assert autogrid.lift_off_ratio(light) > 100 * autogrid.ERROR_MODEL["r_max"]
    assert autogrid.ramp_factor(light) == pytest.approx(
        autogrid.ERROR_MODEL["K_r"] * math.sqrt(autogrid.ERROR_MODEL["r_max"]), rel=1e-12)
    assert jbopt.auto_grid(light).circumferential < 1024
    fast = with_value(rig, "cycle.drive_torque_limit", 3.0).with_segments(
        [Segment(0.05, 6283.0), Segment(0.05, 0.0)])
    assert autogrid.fastest_acceleration(fast) == 6283.0
    assert jbopt.auto_grid(fast).circumferential > jbopt.auto_grid(
        with_value(rig, "cycle.drive_torque_limit", 3.0)).circumferential


def test_vogelpohl_estimate_of_the_quasi_static_lift_off(rig):
    """Vogelpohl's n = W/(C_V·η·V) with the model's own constant: on the rig the steady states'
    1 % lift-off (jbopt.stribeck on the rig's own 48x4, docs/optimise.md: 70.16 rpm) is
    within 3 %: C_V = 6e9 1/m against the rig's 5.9e9. W/η is the law's form: exact."""
    w = autogrid.quasi_static_lift_off(rig) * 30 / math.pi
    assert w == pytest.approx(70.16, rel=0.03)
    eta = rig.lubricant.dynamic_viscosity()
    double = with_value(with_value(rig, "shaft.load", 4000.0), "lubricant.viscosity", 2 * eta)
    assert autogrid.quasi_static_lift_off(double) == pytest.approx(
        autogrid.quasi_static_lift_off(rig), rel=1e-12)


def test_aligned_supply_edges_are_cell_edges(rig):
    """The rig's groove (4 mm x 10 mm at 180°) on its automatic grid: ring and row edges at
    the groove's edges, its cells exactly the groove."""
    g = FilmGrid.from_problem(rig, jbopt.auto_grid(rig))
    f = rig.bearing.supply[0]
    ends = [(f.angle - 0.5 * f.circumferential_size / g.radius),
            (f.angle + 0.5 * f.circumferential_size / g.radius)]
    assert all(np.abs(g.ring_edges - t).min() < 1e-12 for t in ends)
    assert all(np.abs(g.row_edges - t).min() < 1e-12 for t in (-5e-3, 5e-3))
    area = g.area_sum(g.supply_cell.astype(float))
    assert area == pytest.approx(f.circumferential_size * f.axial_size, rel=1e-12)


def test_a_hole_is_its_equal_area_rectangle_on_the_aligned_grid(rig):
    hole = Supply("hole", math.pi, 5e-3, pressure=0.3e6)
    p = dataclasses.replace(rig, bearing=dataclasses.replace(rig.bearing, supply=(hole,)))
    g = FilmGrid.from_problem(p, jbopt.auto_grid(p))
    area = g.area_sum(g.supply_cell.astype(float))
    assert area == pytest.approx(math.pi / 4 * 5e-3 ** 2, rel=1e-9)


# ----------------------------------------------------------------------------------------------
# resolve_grid and the warnings
# ----------------------------------------------------------------------------------------------
def test_resolve_grid_takes_none_auto_pairs_and_grids(rig):
    assert autogrid.resolve_grid(rig) is rig.grid
    assert autogrid.resolve_grid(rig, "auto") == jbopt.auto_grid(rig)
    assert autogrid.resolve_grid(rig, (32, 8)) == Grid(32, 8)  # uniform: gradings replaced
    assert autogrid.resolve_grid(rig, "32x8") == Grid(32, 8)
    g = rig.grid.refined(2, 2)
    assert autogrid.resolve_grid(rig, g) is g
    assert autogrid.resolve_grid(rig, Grid(auto=True)).auto
    with pytest.raises(TypeError, match="grid = 3"):
        autogrid.resolve_grid(rig, 3)


def test_grid_warning_takes_a_grid_a_pair_none_and_auto(rig, rig_doc):
    assert jbopt.grid_warning(rig, rig.grid) is None  # was a TypeError
    assert jbopt.grid_warning(rig, "auto") is None
    assert jbopt.grid_warning(rig, (16, 4)) == jbopt.grid_warning(rig, Grid(16, 4))
    heavy = _bundled("heavy_thin_oil.toml")
    msg = jbopt.grid_warning(heavy, (32, 4))  # 2.4 rings across its arc, 4 mm edge rows
    assert "contact arc" in msg and "edge rows" in msg  # both directions
    assert jbopt.grid_warning(heavy, Grid(192, 4, GridRefine(0.35, 4.0))).count("edge rows") == 1
    assert jbopt.grid_warning(heavy) is None


def test_grid_warning_is_a_warning_at_the_callers_line(rig):
    """One GridWarning per user call, pointing at this file, through nested API calls
    (Simulator.for_problem on 16x4: a model build only)."""
    with pytest.warns(jbopt.GridWarning) as rec:
        jbopt.Simulator.for_problem(rig, (16, 4))
    coarse = [w for w in rec if "coarse" in str(w.message)]
    assert len(coarse) == 1 and coarse[0].filename == __file__
    assert issubclass(jbopt.GridWarning, UserWarning)
    with warnings.catch_warnings():
        warnings.simplefilter("error", jbopt.GridWarning)
        jbopt.Simulator.for_problem(rig)  # the rig's own grid: silent


def test_supply_misrepresentation_warns_then_refuses(rig):
    msg = jbopt.grid_warning(rig, (16, 4))
    assert "bearing.supply[0] (4 mm x 10 mm, 40 mm^2) covers 2 ring(s)" in msg
    assert "\n" not in msg
    with pytest.warns(jbopt.GridWarning, match=r"bearing.supply\[0\] .* covers 2 ring"):
        jbopt.Simulator.for_problem(rig, (16, 4))  # a model build (16x4: cheap)
    autogrid.check_supply(rig.with_grid(16, 4))  # +277 %: warned, not refused
    tiny = Supply("hole", math.pi, 1e-3)
    p = dataclasses.replace(rig, bearing=dataclasses.replace(rig.bearing, supply=(tiny,)))
    with pytest.raises(ProblemError, match=r"supply hole bearing.supply\[0\] \(1 mm x 1 mm"):
        autogrid.check_supply(p.with_grid(16, 4))
    assert autogrid.supply_mismatches(p, FilmGrid.from_problem(p, jbopt.auto_grid(p))) == []


def test_grid_auto_in_an_api_call_runs_on_the_automatic_grid(rig):
    """simulate_cycle(grid="auto") and grid=Grid: the model's grid is the resolved one (a
    20 ms start-up on the rig's automatic grid: a few seconds)."""
    short = rig.with_segments([Segment(0.02, 157.0)])
    r = jbopt.simulate_cycle(short, "auto")
    assert (r.model.grid.circumferential, r.model.grid.axial) == jbopt.auto_grid(short).shape
    assert r.model.grid.aligned_supply


# ----------------------------------------------------------------------------------------------
# the refinement checks (slow): the automatic grid against itself refined in θ and in y
# ----------------------------------------------------------------------------------------------
def _refinement_changes(problem, accel, scheme="upwind"):
    w = problem.cycle.top_speed
    p = _with_scheme(problem, scheme).with_segments([Segment(w / accel, accel),
                                                     Segment(0.05, 0.0)])
    g = jbopt.auto_grid(p)

    def outputs(grid):
        s = jbopt.simulate_cycle(p, grid).summary
        return np.array([s["wear_volume_start_up"], s["lift_off_speed"]])

    base = outputs(g)
    return {name: outputs(finer) / base - 1 for name, finer in (
        ("theta", g.refined(theta=2, y=1)), ("y", g.refined(theta=1, y=2)))}


#: at order p a halving changes an output by (1 − 2^−p) of its remaining error: on the limited
#: scheme (p = 1.5 in θ, 1.6 in y) a change below 0.6 % puts the automatic grid within 1 %
#: (docs/convergence.md, "The automatic grid"); on the upwind scheme (p = 1 in θ) below 0.5 %
MAX_CHANGE, MAX_CHANGE_UPWIND = 0.006, 0.005


@pytest.mark.slow
def test_heavy_bearing_auto_grid_within_target_of_its_refinements():
    """problems/heavy_thin_oil.toml, 157 rad/s² start-up, upwind scheme: start-up wear and
    lift-off change by less than MAX_CHANGE_UPWIND when its rings or rows are doubled. Measured
    on the former 124x12 (−0.66 / −0.40 % and +0.68 / +0.57 %, about 4 min CPU). This version
    gives it 252x25; measured on it on 2026-12-25 (the same three start-ups with
    linear_solver = "klu"): θ×2 (504x25) −0.081 / −0.063 %, y×2 (252x50) +0.235 / +0.187 %;
    217, 832 and 747 s CPU. (Predicted from the 126-ring row ladder and 252x18 -> 504x18:
    about +0.27 / +0.2 % and −0.07 / −0.07 %; docs/convergence.md.)"""
    changes = _refinement_changes(_bundled("heavy_thin_oil.toml"), 157.0)
    for name, d in changes.items():
        assert np.all(np.abs(d) < MAX_CHANGE_UPWIND), (name, d)


@pytest.mark.slow
def test_rig_auto_grid_within_target_of_its_refinements(rig):
    """problems/testrig.toml, 157 rad/s² start-up on the limited Couette scheme (its automatic
    grid 208x10 with the ramp factor, 152x10 before it; measured on the former 152x4: θ×2
    −0.24 / −0.06 %, y×2 −0.36 / −0.02 % (wear / lift-off), about 3 min CPU; passed on 152x10
    on 2026-12-25 in 21 min; not run on 208x10). The former second-order rule's 84x4 missed it
    (−1.43 % in θ)."""
    changes = _refinement_changes(rig, 157.0, scheme="limited")
    for name, d in changes.items():
        assert np.all(np.abs(d) < MAX_CHANGE), (name, d)


@pytest.mark.slow
def test_fast_start_auto_rings_within_target_of_their_refinement(rig):
    """The rig on 30 mPa s, started at 1800 rad/s² (its 10 N m drive's full torque): the start
    the θ rule missed most before the ramp factor (its 264 rings: θ×2 −0.98 %, about 2 % off).
    The automatic rings (616 at ramp factor 2.56) on 4 uniform rows, doubled: start-up wear and
    lift-off change by less than MAX_CHANGE_UPWIND (measured 2026-12-25: −0.32 / −0.19 %, about
    4 min CPU; the rows are checked apart, docs/convergence.md)."""
    thick = with_value(rig, "lubricant.viscosity", 30e-3)
    p = thick.with_segments([Segment(314.159 / 1800, 1800.0), Segment(0.05, 0.0)])
    g = dataclasses.replace(jbopt.auto_grid(p), axial=4, refine_axial=None)
    assert autogrid.ramp_factor(p) > 2.5  # the fast, squeeze-limited start the factor is for

    def outputs(grid):
        s = jbopt.simulate_cycle(p, grid).summary
        return np.array([s["wear_volume_start_up"], s["lift_off_speed"]])

    d = outputs(g.refined(theta=2, y=1)) / outputs(g) - 1
    assert np.all(np.abs(d) < MAX_CHANGE_UPWIND), d


def test_cli_grid_auto_reads_the_problem_on_its_automatic_grid():
    """``--grid auto`` (jbopt.cli.common.grid_type) and read_problem: no model, no run."""
    from jbopt.cli.common import grid_type, read_problem

    assert grid_type("auto") == "auto" and grid_type("32x8") == (32, 8)
    p = read_problem(str(PROBLEMS / "testrig.toml"), "jbopt simulate", "auto")
    assert p.grid == jbopt.auto_grid(p)
    assert read_problem(str(PROBLEMS / "testrig.toml"), "jbopt", (32, 8)).grid == Grid(32, 8)


def test_the_automatic_grid_is_remembered_per_bearing(rig):
    """auto_grid is asked once per case and grid by studies and ladders: a second call on the
    same bearing (whatever its name and grid) gives the same Grid without choosing it again,
    and a changed bearing gets its own."""
    first = autogrid.auto_grid(rig)
    renamed = dataclasses.replace(rig, name="other", grid=autogrid.auto_grid(rig))
    assert autogrid.auto_grid(renamed) is first
    shaft = dataclasses.replace(rig.shaft, load=4 * rig.shaft.load)
    heavier = dataclasses.replace(rig, shaft=shaft)
    assert autogrid.auto_grid(heavier) == autogrid._choose_grid(heavier)
    assert autogrid.auto_grid(heavier) is not first
    assert len(autogrid._AUTO_GRIDS) <= autogrid._AUTO_GRIDS_KEPT


def test_the_rig_files_comment_gives_its_automatic_grid():
    """problems/testrig.toml tells its reader the size of --grid auto; it said 264 x 4 after the
    automatic grid had become 368 x 10. The comment is checked against auto_grid."""
    import re

    text = (PROBLEMS / "testrig.toml").read_text(encoding="utf-8")
    said = re.search(r"--grid auto \((\d+) x (\d+) here", text)
    g = jbopt.auto_grid(_bundled("testrig.toml"))
    assert said and (int(said[1]), int(said[2])) == (g.circumferential, g.axial)
