"""The film's fields of a built model at one state, as numpy arrays: what the grid tests compare
between two discretisations of the same film (tests/unit/test_graded_grid.py, test_autogrid.py)."""
import casadi as ca
import numpy as np

FIELDS = ["dm_dt", "ring_force", "ring_torque", "ring_supply", "ring_leakage", "force_film",
          "force_asperity", "friction_torque", "film_mass", "wear_rate_volume", "supply_flow",
          "leakage_flow"]


def film_fields_at(m, s, q, omega) -> dict:
    """{name: array} of ``m.film_fields`` at film contents s, journal position q, speed omega
    [rad/s] and no wear."""
    s_, q_ = ca.MX.sym("s", m.layout.n_film), ca.MX.sym("q", 2)
    f = m.film_fields(s_, q_, omega, ca.DM.zeros(m.grid.n_cells))
    fun = ca.Function("f", [s_, q_], [f[k] for k in FIELDS])
    return {k: np.asarray(v) for k, v in zip(FIELDS, fun(s, q))}
