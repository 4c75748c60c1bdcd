"""Physics checks of one start–stop cycle of the test rig (small grid) and of its equilibria.

Each tolerance says where it comes from. The cycle is computed once per module (a few seconds).
"""
from __future__ import annotations

import numpy as np
import pytest
from _paths import SMOOTH_VALIDATION

from jbopt import load_problem
from jbopt.cycle import simulate_cycle
from jbopt.steady import rest_equilibrium, steady_state

GRID = (32, 8)


@pytest.fixture(scope="module")
def model(rig_model):
    return rig_model(GRID)


@pytest.fixture(scope="module")
def cycle(rig, model):
    return simulate_cycle(rig, model=model)


def test_cycle_completes_from_rest_to_rest(cycle, rig):
    assert cycle.summary["complete"]
    assert cycle.t[-1] == pytest.approx(rig.cycle.duration, rel=1e-12)
    assert cycle.speed_rpm[0] == 0 and abs(cycle.speed_rpm[-1]) < 1e-6
    assert cycle.speed_rpm.max() == pytest.approx(rig.cycle.top_speed_rpm, rel=1e-9)
    # at rest the asperities carry the load: the shaft sits past the clearance circle
    assert cycle.eccentricity_ratio[0] > 0.99 and cycle.asperity_load_share[0] > 0.95


def test_idas_counters_per_segment_add_up_to_the_totals(cycle, rig):
    """summary["idas"]["segments"]: one entry per cycle segment, in order, end to end in time;
    their counters sum to the cycle's (integers exactly, CPU times to round-off)."""
    idas = cycle.summary["idas"]
    segments = idas["segments"]
    phases = ["start-up", "start-up", "stopping", "stopping"]  # ramp-up, hold, ramp-down, rest
    assert [s["phase"] for s in segments] == phases
    assert segments[0]["t_start"] == 0.0
    for a, b in zip(segments, segments[1:]):
        assert b["t_start"] == a["t_end"] > a["t_start"]
    assert segments[-1]["t_end"] == pytest.approx(rig.cycle.duration, rel=1e-12)
    for key in ("n_steps", "n_jacobian_evals", "n_error_test_fails", "n_convergence_fails",
                "n_newton_iters", "calls"):
        assert sum(s[key] for s in segments) == idas[key], key
    assert idas["n_steps"] > 0 and idas["calls"] == 20  # cycle_pieces: 8 + 2 + 8 + 2 calls
    for key in ("residual_cpu_time", "jacobian_cpu_time"):
        assert sum(s[key] for s in segments) == pytest.approx(idas[key], rel=1e-9)
    assert all(s["cpu_time"] > 0 for s in segments)


def test_mass_is_conserved_through_cavitation(cycle, model):
    """Oil in the film changes only by what the supply gives and the edges lose (< 1e-6).

    The flows are differential states inside IDAS's Newton system, so the discrete linear
    invariant holds to round-off; 1e-6 is the issue's limit, the measured value is ~1e-14."""
    assert np.abs(cycle.mass_balance_error).max() < 1e-6
    # and the cycle does cavitate: some cells run with a fill ratio well below 1 at speed
    f = cycle.fields_at(cycle.key_instants()["top_speed"])
    assert f["fill_ratio"].min() < 0.9


def test_breakaway_torque_is_boundary_friction(cycle, rig):
    """At breakaway the shaft rests on its asperities: M = μ_Bound·W·R (within 5 %).

    Deviations come from the supply pressure lifting a little load off the asperities and the
    (tiny) hydrodynamic shear at the first instants."""
    mu, W, R = rig.contact.boundary_friction, rig.shaft.load, rig.bearing.radius
    assert cycle.summary["breakaway_torque"] == pytest.approx(mu * W * R, rel=0.05)


def test_stopping_wears_far_less_than_starting(cycle):
    """Mokhtar et al. (seed, ref. 2): no significant wear during stopping; the squeeze film
    carries the shaft down to nearly zero speed. We require stopping wear < 10 % of start-up."""
    s = cycle.summary
    assert s["wear_volume_start_up"] > 0
    assert s["wear_volume_stopping"] < 0.1 * s["wear_volume_start_up"]
    assert s["wear_volume"] == pytest.approx(s["wear_volume_start_up"] + s["wear_volume_stopping"])


def test_lift_off_early_in_the_run_up(cycle, rig):
    """Lift-off (asperity share < 1 %) well before top speed, and contact again at standstill."""
    s = cycle.summary
    assert 0 < s["lift_off_speed"] < 0.5 * rig.cycle.top_speed_rpm
    assert cycle.asperity_load_share[-1] > 0.5


def test_wear_field_integrates_to_wear_volume(cycle, model):
    """The per-cell wear depth quadratures and the wear-volume quadrature agree."""
    vol = cycle.wear_depth.sum() * model.grid.cell_area
    assert vol == pytest.approx(cycle.summary["wear_volume"], rel=1e-9)
    # the scar lies in the loaded half around θ = 0
    th = model.grid.theta
    depth_by_angle = cycle.wear_depth.sum(axis=1)
    centre = np.angle(np.sum(depth_by_angle * np.exp(1j * th)))
    assert abs(centre) < np.pi / 4


def test_steady_state_matches_the_end_of_the_hold(cycle, rig, model):
    """After 1 s at constant speed the cycle has settled on the steady state that Newton finds
    on the same equations: eccentricity within 1e-3, attitude within 0.2° (IDAS tolerance)."""
    st = steady_state(rig, speed=rig.cycle.top_speed, model=model)
    i = int(np.flatnonzero(cycle.t <= rig.cycle.ramp_up + rig.cycle.hold)[-1])
    assert cycle.eccentricity_ratio[i] == pytest.approx(st.eccentricity_ratio, abs=1e-3)
    assert cycle.attitude_angle_deg[i] == pytest.approx(st.attitude_angle_deg, abs=0.2)
    assert cycle.friction_torque[i] == pytest.approx(st.friction_torque, rel=1e-2)


def test_rest_equilibrium_is_an_equilibrium(model, rig):
    """The initial state is computed: forces balance and the film is at rest."""
    x, z = rest_equilibrium(model)
    ode, alg = model.residual(x, z, model.parameters(), 0.0)
    ode, alg = np.asarray(ode).ravel(), np.asarray(alg).ravel()
    L = model.layout
    assert np.abs(alg).max() < 1e-9
    # film contents steady (scaled units 1/s) and net force zero (scaled)
    assert np.abs(ode[L.film]).max() < 1e-6
    assert np.abs(ode[L.velocity]).max() < 1e-6


def test_smooth_surfaces_cannot_start_from_rest():
    """A smooth bearing carries no load at rest: asking for a cycle is a clear error."""
    from jbopt.steady import EquilibriumError
    p = load_problem(SMOOTH_VALIDATION).with_grid(16, 4)
    with pytest.raises(EquilibriumError, match="smooth surfaces"):
        simulate_cycle(p)
