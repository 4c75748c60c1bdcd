"""The graded film grid ([grid.refine]): its ring sizes, the problem keys, and every stage's
operators on unequal rings (uniform edges through the graded path, mass conservation, a
manufactured Reynolds check, the by-parts Poiseuille shear, the grid warning, scar extent)."""
from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pytest
from _film import film_fields_at

from jbopt import convergence, friction, reynolds
from jbopt.elastic import compliance_for
from jbopt.grid import FilmGrid, edges_from_centres, graded_edges, plot_edges_deg
from jbopt.model import BearingModel
from jbopt.problem import Grid, GridRefine, ProblemError, Ring
from jbopt.problem_io import problem_from_dict, problem_to_toml
from jbopt.wear import scar_geometry

DEG = math.pi / 180


def graded(problem, nc=24, na=6, half_width=20.0, ratio=4.0, growth=1.2, centre=0.0):
    refine = GridRefine(half_width=half_width * DEG, size_ratio=ratio, centre=centre * DEG,
                        growth=growth)
    return dataclasses.replace(problem, grid=Grid(nc, na, refine))


# ----------------------------------------------------------------------------------------------
# the ring sizes
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("nc, hw, ratio, growth", [(24, 20, 4, 1.2), (48, 30, 4, 1.2),
                                                   (40, 12, 8, 1.5), (64, 90, 2, 1.1)])
def test_graded_edges_count_ratio_growth_and_window(nc, hw, ratio, growth):
    e = graded_edges(nc, 0.0, hw * DEG, ratio, growth)
    d = np.diff(e)
    assert e.size == nc + 1 and e[0] == 0.0 and e[-1] == 2 * math.pi and np.all(d > 0)
    # edges are interpolated on 200 samples per cell: sizes within 1e-3 of the size law
    assert d.max() / d.min() <= ratio * (1 + 1e-3)
    assert np.all(np.maximum(d / np.roll(d, 1), np.roll(d, 1) / d) <= growth * (1 + 1e-2))
    centres = np.abs(np.angle(np.exp(1j * 0.5 * (e[1:] + e[:-1]))))
    inside = centres + 0.5 * d <= hw * DEG
    assert inside.any() and np.allclose(d[inside], d.min(), rtol=1e-3)
    assert np.allclose(d, d[::-1], rtol=1e-9, atol=1e-12)  # symmetric about the load line


def test_centres_edges_areas_and_distances(rig):
    g = FilmGrid.from_problem(graded(rig))
    assert not g.uniform
    assert np.allclose(edges_from_centres(g.theta), g.theta_edges, atol=1e-12)
    assert g.cell_areas.sum() == pytest.approx(2 * math.pi * g.radius * g.width, rel=1e-13)
    dth = g.ring_dtheta
    de = g.east_distance.reshape(24, 6)[:, 0] / g.radius
    assert np.allclose(de, np.diff(np.r_[g.theta, g.theta[0] + 2 * math.pi]), atol=1e-13)
    assert de.sum() == pytest.approx(2 * math.pi, rel=1e-13)  # periodic: the distances close
    for name in ("dtheta", "dx", "cell_area"):
        with pytest.raises(ValueError, match="graded"):
            getattr(g, name)
    assert plot_edges_deg(g.theta_edges)[12] == 0.0  # the load line mid-plot (rows rolled)
    assert np.all(np.diff(plot_edges_deg(g.theta_edges)) > 0)
    assert dth.min() < 2 * math.pi / 24 < dth.max()


def test_a_grid_argument_overrides_with_a_uniform_grid(rig):
    """grid=(Nc, Na), --grid and grid ladders mean a uniform grid of that size, as always."""
    p = graded(rig, 48, 4)
    assert not FilmGrid.from_problem(p).uniform
    assert FilmGrid.from_problem(p, (48, 4)).uniform
    assert FilmGrid.from_problem(p.with_grid(32, 4)).uniform
    assert not FilmGrid.from_problem(p.with_grid(32, 4, p.grid.refine)).uniform
    assert convergence.grid_warning(p) is None
    assert convergence.grid_warning(p, (48, 4)) is not None  # uniform 48: 7.5° rings


def test_size_ratio_one_is_the_uniform_grid(rig):
    g = FilmGrid.from_problem(graded(rig, ratio=1.0))
    assert g.uniform and not graded(rig, ratio=1.0).grid.graded
    assert np.array_equal(g.theta, FilmGrid.from_problem(rig, (24, 6)).theta)


# ----------------------------------------------------------------------------------------------
# the operators
# ----------------------------------------------------------------------------------------------
def _state(m, seed=1):
    g = m.grid
    rng = np.random.default_rng(seed)
    q = np.array([0.7, 0.3])
    hT = np.asarray(m.expected_gap(q, np.zeros(g.n_cells))).ravel()
    fill = np.where(np.sin(g.cell_theta - 0.4) > 0, 0.7, 1.0 + 1e-3 * rng.random(g.n_cells))
    return (fill * hT / m.clearance)[m.state_cells], q


def test_uniform_edges_through_the_graded_path_give_the_uniform_results(rig):
    """The graded code (per-cell sizes and areas) on equal rings reproduces the uniform one."""
    m = BearingModel(rig, (24, 6))
    s, q = _state(m)
    ref = film_fields_at(m, s, q, 200.0)
    m.grid = FilmGrid.from_problem(rig, (24, 6), theta_edges=np.linspace(0, 2 * math.pi, 25))
    assert not m.grid.uniform
    got = film_fields_at(m, s, q, 200.0)
    for k, v in ref.items():
        # centres from the edges differ from (i + ½)Δθ in the last bits only
        assert np.allclose(got[k], v, rtol=1e-11, atol=1e-11 * np.abs(v).max()), k


def test_oil_balance_identity_on_a_graded_grid(rig):
    """Σ A_k·dm_k/dt over the film cells equals supply inflow − edge leakage, exactly."""
    m = BearingModel(graded(rig))
    g = m.grid
    s, q = _state(m)
    f = film_fields_at(m, s, q, 200.0)
    dM = float(g.cell_areas[m.state_cells] @ f["dm_dt"].ravel())
    flows = (f["supply_flow"] - f["leakage_flow"]).item()
    assert dM == pytest.approx(flows, rel=1e-12, abs=1e-12 * abs(flows))


def _laws(n, hT=1.0):
    one = ca.DM.ones(n)
    return SimpleNamespace(expected_gap=hT * one, flow_shear=0 * one, sigma=0.0,
                           shear_fp=one, couette=one, asperity_pressure=0 * one)


@pytest.mark.parametrize("nc", [32, 64, 128])
def test_manufactured_pressure_gives_the_second_derivative(rig, nc):
    """p = cos θ·(B²/4 − y²) with unit coefficients: −div q = ∇²p, to second order in the cell
    size on smoothly graded rings (growth 1.1), first order at worst where the size jumps."""
    g = FilmGrid.from_problem(graded(rig, nc, 16, 30.0, 3.0, 1.1))
    th, y, R, B = g.cell_theta, np.tile(g.y, nc), g.radius, g.width
    p = np.cos(th) * (0.25 * B**2 - y**2)
    exact = -np.cos(th) * (0.25 * B**2 - y**2) / R**2 - 2 * np.cos(th)
    G = (ca.DM.ones(g.n_cells), ca.DM.ones(g.n_cells))
    flux = reynolds.face_fluxes(g, _laws(g.n_cells), G, ca.DM.ones(g.n_cells), ca.DM(p), 0.0)
    lap = -np.asarray(reynolds.divergence(g, flux)).ravel()
    err = np.abs(lap - exact).reshape(nc, 16)[:, 3:-3].max() / np.abs(exact).max()
    assert err < {32: 0.2, 64: 0.06, 128: 0.02}[nc]  # halves or better per doubling (measured)


def test_linear_pressure_gives_exact_face_fluxes(rig):
    """A pressure linear in x across unequal rings: every east-face flux is −G·slope exactly."""
    g = FilmGrid.from_problem(graded(rig, 24, 4))
    x = g.radius * g.cell_theta
    p = 3.0e5 * x
    G = (2.0 * ca.DM.ones(g.n_cells), ca.DM.ones(g.n_cells))
    qx = np.asarray(reynolds.face_fluxes(g, _laws(g.n_cells), G, ca.DM.ones(g.n_cells),
                                         ca.DM(p), 0.0)["qx"]).ravel()
    inner = np.arange(g.n_cells) < (g.circumferential - 1) * g.axial  # not across θ = 2π
    assert np.allclose(qx[inner], -2.0 * 3.0e5, rtol=1e-12)


def test_poiseuille_shares_sum_to_the_direct_central_difference(rig):
    g = FilmGrid.from_problem(graded(rig, 24, 4))
    rng = np.random.default_rng(3)
    p, hT, fp = rng.random(g.n_cells), 1 + rng.random(g.n_cells), rng.random(g.n_cells)
    laws = _laws(g.n_cells)
    laws.expected_gap, laws.shear_fp = ca.DM(hT), ca.DM(fp)
    tau = friction.shear_stresses(g, laws, 1.0, 0.0, ca.DM.ones(g.n_cells), ca.DM(p), 0.0, 0.0)
    share = np.asarray(tau["poiseuille_share"]).ravel()
    P, film = p.reshape(24, 4), (~g.supply_cell).reshape(24, 4)
    xc = g.radius * g.theta
    span = (np.roll(xc, -1) - np.roll(xc, 1)) % (2 * math.pi * g.radius)
    dpdx = (np.roll(P, -1, axis=0) - np.roll(P, 1, axis=0)) / span[:, None]
    direct = (g.cell_areas.reshape(24, 4) * film * fp.reshape(24, 4) * 0.5
              * hT.reshape(24, 4) * dpdx).sum(axis=0)
    by_parts = (g.cell_areas * share).reshape(24, 4).sum(axis=0)
    assert np.allclose(by_parts, direct, rtol=1e-12, atol=1e-12 * np.abs(direct).max())


# ----------------------------------------------------------------------------------------------
# the problem keys
# ----------------------------------------------------------------------------------------------
def _with_refine(rig_doc, refine):
    rig_doc["grid"]["refine"] = refine
    return problem_from_dict(rig_doc)


def test_refine_keys_round_trip(rig_doc):
    p = _with_refine(rig_doc, {"centre": "5 deg", "half_width": "30 deg", "size_ratio": 4})
    r = p.grid.refine
    assert (r.centre, r.half_width, r.size_ratio, r.growth) == pytest.approx(
        (5 * DEG, 30 * DEG, 4.0, 1.2))
    assert problem_from_dict(__import__("tomllib").loads(problem_to_toml(p))).grid == p.grid
    assert p.with_grid(32, 4).grid.refine is None  # uniform, as every grid=(nc, na)
    assert p.with_grid(32, 4, r).grid == Grid(32, 4, r)


@pytest.mark.parametrize("refine, key, words", [
    ({"half_width": "0 deg", "size_ratio": 4}, "grid.refine.half_width", "(0, 3.14159) rad"),
    ({"half_width": "180 deg", "size_ratio": 4}, "grid.refine.half_width", "(0, 3.14159) rad"),
    ({"half_width": "30 deg", "size_ratio": 0.5}, "grid.refine.size_ratio", "[1, 100]"),
    ({"half_width": "30 deg", "size_ratio": 4, "growth": 1}, "grid.refine.growth", "(1, 2]"),
    ({"size_ratio": 4}, "grid.refine.half_width", "missing"),
    ({"half_width": "30 mm", "size_ratio": 4}, "grid.refine.half_width", "angle"),
])
def test_refine_errors_name_key_value_and_range(rig_doc, refine, key, words):
    with pytest.raises(ProblemError) as info:
        _with_refine(rig_doc, refine)
    assert info.value.key == key and words in str(info.value)


def test_ring_elasticity_refuses_a_graded_grid(rig):
    ring = Ring(shell_thickness=0.01, shell_modulus=210e9, shell_poisson=0.3)
    p = dataclasses.replace(graded(rig, 24, 4), elasticity=ring)  # the file itself is fine
    with pytest.raises(ProblemError, match='grid.refine.size_ratio.*elasticity.model = "ring"'):
        compliance_for(p, FilmGrid.from_problem(p))
    assert compliance_for(p, FilmGrid.from_problem(p, (24, 4))) is not None  # uniform override


# ----------------------------------------------------------------------------------------------
# the grid warning and the scar extent
# ----------------------------------------------------------------------------------------------
def test_grid_warning_uses_the_local_ring_size(rig):
    arc = convergence.resting_contact_arc(rig)
    assert convergence.grid_warning(rig, (24, 4)) is not None  # 15° rings over a ±12° arc
    fine = graded(rig, 48, 4, 20.0, 4.0)
    local = np.diff(graded_edges(48, 0.0, 20 * DEG, 4.0))[0]
    assert arc / local >= convergence.MIN_CELLS_PER_CONTACT_ARC
    assert convergence.grid_warning(fine) is None
    coarse_window = graded(rig, 48, 4, 20.0, 4.0, centre=180.0)  # refined away from the load
    msg = convergence.grid_warning(coarse_window)
    assert msg is not None and "rings <=" in msg


def test_scar_extent_on_graded_rings_matches_the_uniform_grid(rig):
    def field(theta):
        d = np.maximum(0.0, 1 - (np.angle(np.exp(1j * theta)) / (25 * DEG)) ** 2)
        return np.outer(d, np.ones(4))

    gu = FilmGrid.from_problem(rig, (256, 4))
    gg = FilmGrid.from_problem(graded(rig, 48, 4, 30.0, 4.0))
    eu = scar_geometry(field(gu.theta), gu.theta, gu.width)
    eg = scar_geometry(field(gg.theta), gg.theta, gg.width)
    fine = np.degrees(gg.ring_dtheta.min())
    assert eg["scar_extent_circumferential_deg"] == pytest.approx(
        eu["scar_extent_circumferential_deg"], abs=fine)  # one fine cell: the resolution
    assert eg["scar_centre_angle_deg"] == pytest.approx(0.0, abs=1e-9)
    # a scar reaching into the growing rings: the centre weights each ring by its size (equal
    # weights would put it at 36.7°)
    shifted = field(gg.theta - 40 * DEG)
    assert scar_geometry(shifted, gg.theta, gg.width)["scar_centre_angle_deg"] == pytest.approx(
        40.0, abs=0.5)  # the quadrature of the coarser rings (measured 40.26°)
