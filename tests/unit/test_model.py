"""The discretised model: grid, state layout, law table, conservation identities (no time
integration here; see tests/integration for cycles)."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from jbopt.grid import FilmGrid, parse_grid
from jbopt.laws import contact as gt
from jbopt.laws import flow_factors as pc
from jbopt.model import BearingModel


def test_parse_grid():
    assert parse_grid("64x16") == (64, 16)
    assert parse_grid("32X8") == (32, 8)
    for bad in ("64-16", "64x", "x16", "4x16", "64x1", "64.5x16"):
        with pytest.raises(ValueError, match="grid"):
            parse_grid(bad)


def test_supply_groove_cells(rig):
    """The test rig's 4 mm x 10 mm groove at 180°: 2 x 10 cells on 64 x 16 (dx 2.36 mm, dy 1 mm)."""
    g = FilmGrid.from_problem(rig, (64, 16))
    sup = g.supply_cell.reshape(g.circumferential, g.axial)
    rows, cols = np.nonzero(sup)
    assert sorted(set(rows)) == [31, 32]  # the cells either side of θ = 180°
    assert len(set(cols)) == 10
    assert np.all(g.field(g.supply_pressure)[sup] == rig.bearing.supply[0].pressure)


def test_law_table_reproduces_the_laws(rig):
    """The spline table of the per-cell laws against the laws themselves (< 1e-4 relative; the
    largest error, 2e-5, sits at the C¹ junction of φ_x at H = 0.5 that the C² spline rounds)."""
    m = BearingModel(rig, (16, 4))
    pair = m.pair
    H = np.concatenate([np.linspace(-8.0, 12.0, 3001), np.linspace(12.0, 250.0, 500)])
    tab = np.asarray(m.law_table(ca.DM(H)))
    ref = [pc.pressure_flow_factor_x(H, pair), pc.pressure_flow_factor_y(H, pair),
           pc.shear_flow_factor(H, pair),
           pc.shear_stress_factor_f_over_H(H) - pc.shear_stress_factor_fs_over_H(H, pair),
           pc.shear_stress_factor_fp(H, pair), gt.greenwood_tripp_f52(H)]
    for k, r in enumerate(ref):
        r = np.asarray(r, float).ravel()
        floor = 1e-3 * np.abs(r).max()  # relative error where the law is not ~0
        err = np.abs(tab[k] - r) / np.maximum(np.abs(r), floor)
        assert err.max() < 1e-4, (k, err.max(), H[np.argmax(err)])


def test_law_table_continues_beyond_its_knots(rig):
    """Far into the asperities (H < −8) the contact law keeps growing (C¹ linear continuation),
    never drops to 0 (CasADi's B-spline returns 0 outside its knots)."""
    m = BearingModel(rig, (16, 4))
    H = np.array([-20.0, -10.0, -8.0, -7.9])
    tab = np.asarray(m.law_table(ca.DM(H)))
    f52 = tab[5]
    assert np.all(f52 > 0) and np.all(np.diff(f52) < 0)
    assert np.all(np.isfinite(tab))


def _state(m):
    L, g = m.layout, m.grid
    rng = np.random.default_rng(1)
    x = np.zeros(L.n_x)
    x[L.eccentricity] = [0.7, 0.3]
    x[L.speed] = 0.6
    h = m.clearance * (1 - 0.7 * np.cos(g.cell_theta) - 0.3 * np.sin(g.cell_theta))
    hT = np.asarray(m.expected_gap(x[L.eccentricity], np.zeros(g.n_cells))).ravel()
    fill = np.where(np.sin(g.cell_theta - 0.4) > 0, 0.7, 1.0 + 1e-3 * rng.random(g.n_cells))
    x[L.film] = (fill * hT / m.clearance)[m.state_cells]
    assert np.all(h > 0)
    return x


def test_oil_balance_identity(rig):
    """Σ dm/dt·A over the film cells equals supply inflow − edge leakage, exactly: every face flux
    leaves one cell and enters its neighbour (the discrete form of mass conservation)."""
    m = BearingModel(rig, (24, 6))
    L, g = m.layout, m.grid
    x = _state(m)
    out = m.residual(x, np.zeros(m.dae["z"].shape[0]), m.parameters(duration=1.0), 0.0)
    ode = np.asarray(out[0]).ravel()
    s_, q_ = ca.MX.sym("s", L.n_film), ca.MX.sym("q", 2)
    f = m.film_fields(s_, q_, x[L.speed] * m.speed_ref, ca.DM.zeros(g.n_cells))
    flow = ca.Function("flow", [s_, q_], [f["supply_flow"] - f["leakage_flow"]])
    dM = g.cell_area * m.clearance * ode[L.film].sum()
    flows = float(flow(x[L.film], x[L.eccentricity]))
    assert dM == pytest.approx(flows, rel=1e-12, abs=1e-12 * abs(flows))


def test_table_and_laws_give_the_same_residual(rig):
    m1 = BearingModel(rig, (24, 6))
    m2 = BearingModel(rig, (24, 6), law_table=False)
    x = _state(m1)
    z = np.zeros(m1.dae["z"].shape[0])
    p = m1.parameters(duration=1.0)
    a = np.asarray(m1.residual(x, z, p, 0.0)[0]).ravel()
    b = np.asarray(m2.residual(x, z, p, 0.0)[0]).ravel()
    assert np.abs(a - b).max() < 1e-5 * np.abs(b).max()


def test_model_prints_its_pipeline_stage(rig):
    text = str(BearingModel(rig, (16, 4)))
    assert "16 x 4" in text and "differential states" in text and "algebraic" in text


# ----------------------------------------------------------------------------------------------
# the state layout (jbopt.layout): named slots, no offset written outside it
def test_layout_slots_tile_the_state_and_round_trip():
    """The slots of x are contiguous, in order, and cover it; pack and unpack are inverse.
    (A layout without a model: its arithmetic does not depend on the grid's size.)"""
    from jbopt.layout import STATE_SLOTS, Layout

    L = Layout(n_film=37, n_cells=40, n_groups=3, n_modes=2)
    start = 0
    for name, size in L.x_slots:
        s = L.x_slot(name)
        got = (s, s + 1) if isinstance(s, int) else (s.start, s.stop)
        assert got == (start, start + size), name
        start += size
    assert start == L.n_x == 37 + sum(size for _, size in STATE_SLOTS)
    x = np.arange(L.n_x, dtype=float)
    parts = L.unpack(x)
    again = L.pack(**parts)
    np.testing.assert_array_equal(again, x)
    with pytest.raises(KeyError, match="missing slot"):  # a rate forgotten is an error
        L.stack_x({k: v for k, v in parts.items() if k != "speed"})
    with pytest.raises(TypeError, match="unknown state slot"):
        L.pack(parts["film"], parts["eccentricity"], temperature=1.0)


def test_a_new_state_is_one_slot_appended(monkeypatch):
    """Adding a state (docs/conventions.md): one more entry of STATE_SLOTS moves no existing
    offset, and pack gives it 0 until someone sets it."""
    import jbopt.layout as layout

    before = layout.Layout(n_film=10, n_cells=12)
    offsets = {name: before.x_slot(name) for name, _ in before.x_slots}
    n_x = before.n_x
    monkeypatch.setattr(layout, "STATE_SLOTS", layout.STATE_SLOTS + (("temperature", 1),))
    after = layout.Layout(n_film=10, n_cells=12)
    assert after.n_x == n_x + 1 and after.x_slot("temperature") == n_x
    assert {name: after.x_slot(name) for name in offsets} == offsets
    x = after.pack(np.ones(10), [0.5, 0.0], temperature=2.0)
    assert x[after.x_slot("temperature")] == 2.0 and x[after.speed] == 0.0


def test_ring_total_reads_the_friction_torque(rig):
    """z's ring totals by name: the torque total of the partial sums is the model's friction
    torque (24 x 6, 6 ring groups: the indexing is the point, not the resolution)."""
    from jbopt.optimise.drive import friction_torque
    from jbopt.steady import rest_equilibrium

    m = BearingModel(rig, (24, 6))
    L = m.layout
    x0, z0 = rest_equilibrium(m)
    x = np.array(x0)
    x[L.speed] = 0.3
    p = m.parameters()
    # the partial sums at this state: z enters its own rows only, z_g − z_(g−1) − ring_g = 0,
    # so the ring summands are the residual at z = 0 with the sign turned
    _, alg0 = m.residual(x, np.zeros(L.n_z), p, 0.0)
    ring = -np.asarray(alg0).ravel().reshape(L.n_groups, -1)  # groups x channels
    z = np.cumsum(ring, axis=0).ravel()
    out = dict(zip(m.output_names, m.outputs(x, z, p, 0.0)))
    assert L.n_groups == m.sum_groups == 6
    assert float(friction_torque(m, z[:, None])[0]) == pytest.approx(
        float(out["friction_torque"]), rel=1e-12)
    assert z[L.ring_total("torque")] * m.load_ref * m.radius == pytest.approx(
        float(out["friction_torque"]), rel=1e-12)


def test_shell_wear_is_the_default_wear_of_every_caller(rig):
    """BearingModel(shell_wear=...): the worn shell a caller gets when it gives no wear field
    (parameters, the rest state; the cycle and the optimiser's chain read the same parameters),
    and the new shell (0) by default. The rest state on a worn model equals the rest state of
    the plain model given that field, bit for bit: the same numbers go into the same solve."""
    from jbopt.steady import rest_equilibrium

    grid = (12, 4)
    new = BearingModel(rig, grid)
    depth = np.zeros((12, 4))
    depth[5:7, :] = 0.2e-6  # a 0.2 µm scar across the load line
    worn = BearingModel(rig, grid, shell_wear=depth)
    L = new.layout
    assert not np.any(new.parameters()[L.wear_depth])
    np.testing.assert_array_equal(worn.parameters()[L.wear_depth], depth.ravel())
    np.testing.assert_array_equal(worn.parameters(wear_depth=np.zeros(48))[L.wear_depth], 0.0)
    np.testing.assert_array_equal(worn.newtonian_variant().shell_wear, depth.ravel())
    BearingModel(rig, grid, shell_wear=np.full(48, -1.25e-31))  # grow_wear's round-off: accepted
    x_worn, z_worn = rest_equilibrium(worn)
    x_given, z_given = rest_equilibrium(new, wear_depth=depth.ravel())
    np.testing.assert_array_equal(np.asarray(x_worn), np.asarray(x_given))
    x_new, _ = rest_equilibrium(new)
    assert not np.array_equal(np.asarray(x_worn), np.asarray(x_new))  # the scar moves the shaft


@pytest.mark.parametrize("wear, match", [
    (np.zeros(47), r"shell_wear: shape \(47,\), expected \(48,\) or \(12, 4\)"),
    (np.zeros((4, 12)), r"shape \(4, 12\)"),
    (np.full(48, -1e-9), r"finite and >= 0 m \(min -1e-09"),  # round-off is ~1e-31 m
    (np.r_[np.nan, np.zeros(47)], r"1 not finite"),
])
def test_bad_shell_wear_is_refused_naming_the_field(rig, wear, match):
    with pytest.raises(ValueError, match=match):
        BearingModel(rig, (12, 4), shell_wear=wear)
