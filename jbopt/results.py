"""Result objects: a steady state and a start–stop cycle, as plain arrays in SI units.

Every object here is frozen, so a routine that takes one cannot perturb its caller's state.
Sign conventions as in docs/conventions.md; angles reported in degrees where the name says so.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np


def evaluate_outputs(model, x, z, p, t=0.0) -> dict:
    """Model outputs at one state as numpy arrays (fields flat, in cell order)."""
    vals = model.outputs(x, z, p, t)
    return {n: np.asarray(v).ravel() for n, v in zip(model.output_names, vals)}


def shaft_position(model, x):
    q = np.asarray(x)[model.layout.eccentricity]
    eps = float(np.hypot(*q))
    psi = float(np.degrees(np.arctan2(q[1], q[0])))
    return eps, psi


@dataclass(frozen=True)
class SteadyState:
    """Equilibrium at constant speed and load."""

    speed_rpm: float
    load: float  # N
    eccentricity_ratio: float
    attitude_angle_deg: float
    min_film_thickness: float  # m
    max_film_pressure: float  # Pa
    max_asperity_pressure: float  # Pa
    friction_torque: float  # N m, on the shaft
    hydrodynamic_torque: float
    asperity_torque: float
    friction_coefficient: float  # M_f / (W R)
    side_flow: float  # m³/s leaving at both edges
    asperity_load_share: float  # |F_asperity| / (|F_asperity| + |F_film|)
    newton_iterations: int
    cpu_time: float
    film_pressure: np.ndarray = field(repr=False)  # (Nc, Na) Pa
    fill_ratio: np.ndarray = field(repr=False)
    film_thickness: np.ndarray = field(repr=False)  # m
    asperity_pressure: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    z: np.ndarray = field(repr=False)

    @classmethod
    def from_state(cls, model, x, z, p, omega, **extra):
        o = evaluate_outputs(model, x, z, p)
        eps, psi = shaft_position(model, x)
        g = model.grid
        fh, fa = np.hypot(*o["force_film"]), np.hypot(*o["force_asperity"])
        lx, ly = p[model.layout.p_index("load_x")], p[model.layout.p_index("load_y")]
        W = float(np.hypot(lx, ly))
        return cls(
            speed_rpm=omega * 30 / np.pi, load=W,
            eccentricity_ratio=eps, attitude_angle_deg=psi,
            min_film_thickness=float(o["film_thickness"].min()),
            max_film_pressure=float(o["film_pressure"].max()),
            max_asperity_pressure=float(o["asperity_pressure"].max()),
            friction_torque=float(o["friction_torque"][0]),
            hydrodynamic_torque=float(o["hydrodynamic_torque"][0]),
            asperity_torque=float(o["asperity_torque"][0]),
            friction_coefficient=float(o["friction_torque"][0] / (W * model.radius)),
            side_flow=float(o["side_flow"][0]),
            asperity_load_share=float(fa / (fa + fh)) if fa + fh > 0 else 0.0,
            film_pressure=g.field(o["film_pressure"]), fill_ratio=g.field(o["fill_ratio"]),
            film_thickness=g.field(o["film_thickness"]),
            asperity_pressure=g.field(o["asperity_pressure"]),
            x=np.asarray(x, float), z=np.asarray(z, float), **extra,
        )

    def scalars(self) -> dict:
        return {k: v for k, v in asdict(self).items() if not isinstance(v, np.ndarray)}

    def __str__(self) -> str:
        s = self
        return (
            f"steady state at {s.speed_rpm:.6g} rpm, load {s.load:.6g} N\n"
            f"  eccentricity ratio     {s.eccentricity_ratio:.4f}\n"
            f"  attitude angle         {s.attitude_angle_deg:.2f} deg\n"
            f"  min film thickness     {s.min_film_thickness * 1e6:.3f} um\n"
            f"  max film pressure      {s.max_film_pressure / 1e6:.3f} MPa\n"
            f"  max asperity pressure  {s.max_asperity_pressure / 1e6:.3f} MPa\n"
            f"  friction torque        {s.friction_torque:.5g} N m (coefficient {s.friction_coefficient:.4g})\n"
            f"  side flow              {s.side_flow * 6e4:.4g} l/min\n"
            f"  asperity load share    {s.asperity_load_share:.3g}\n"
            f"  Newton iterations      {s.newton_iterations}, cpu {s.cpu_time:.3f} s"
        )

    def to_json(self, path=None) -> str:
        text = json.dumps(self.scalars(), indent=2)
        if path is not None:
            Path(path).write_text(text)
        return text


LIFT_OFF_SHARE = 0.01  # asperity load share that marks lift-off / touch-down


def _crossing(x, y, level, falling=True):
    """First x where y crosses level (linear interpolation), or nan."""
    y = np.asarray(y)
    s = (y < level) if falling else (y > level)
    idx = np.flatnonzero(s[1:] & ~s[:-1])
    if not len(idx):
        return float("nan")
    i = idx[0]
    f = (level - y[i]) / (y[i + 1] - y[i]) if y[i + 1] != y[i] else 0.0
    return float(x[i] + f * (x[i + 1] - x[i]))


@dataclass(frozen=True)
class CycleResult:
    """One start–stop cycle: time series (SI), summary, and the state trajectory for fields."""

    t: np.ndarray  # s
    speed_rpm: np.ndarray
    eccentricity_ratio: np.ndarray
    attitude_angle_deg: np.ndarray
    min_film_thickness: np.ndarray  # m
    max_film_pressure: np.ndarray  # Pa
    max_asperity_pressure: np.ndarray  # Pa
    asperity_load_share: np.ndarray  # |F_a| / (|F_a| + |F_film|)
    hydrodynamic_torque: np.ndarray  # N m
    asperity_torque: np.ndarray
    friction_torque: np.ndarray
    drive_torque: np.ndarray  # J dω/dt + friction torque
    acceleration: np.ndarray  # rad/s²
    wear_volume: np.ndarray  # m³, cumulative
    friction_energy: np.ndarray  # J, cumulative
    mass_balance_error: np.ndarray  # relative, cumulative
    shaft_x: np.ndarray  # m, e_x (along the load)
    shaft_y: np.ndarray  # m, e_y
    phase: np.ndarray  # "start-up" / "stopping" per sample
    wear_depth: np.ndarray = field(repr=False)  # (Nc, Na) m, shell wear depth of this cycle
    summary: dict = field(default_factory=dict)
    grid_shape: tuple = (0, 0)
    radial_clearance: float = 0.0
    x: np.ndarray = field(repr=False, default=None)  # (n_samples, n_x) states
    z: np.ndarray = field(repr=False, default=None)
    p: np.ndarray = field(repr=False, default=None)
    tau: np.ndarray = field(repr=False, default=None)
    model: object = field(repr=False, default=None, compare=False)
    # m, largest elastic gap opening per sample (zeros for rigid surfaces)
    max_elastic_deformation: np.ndarray = field(repr=False, default=None)

    TIME_SERIES = (
        "t", "speed_rpm", "eccentricity_ratio", "attitude_angle_deg", "min_film_thickness",
        "max_film_pressure", "max_asperity_pressure", "asperity_load_share",
        "hydrodynamic_torque", "asperity_torque", "friction_torque", "drive_torque",
        "acceleration", "wear_volume", "friction_energy", "mass_balance_error", "shaft_x",
        "shaft_y",
    )

    @classmethod
    def from_trajectory(cls, model, t, X, Z, Q, P, phase, tau, *, idas_stats, cpu_time,
                        build_time, complete):
        L, g = model.layout, model.grid
        n = len(t)
        f = model.outputs.map(n)
        vals = f(X.T, Z.T, P.T, tau[None, :])
        o = {k: np.asarray(v) for k, v in zip(model.output_names, vals)}
        fh = np.hypot(o["force_film"][0], o["force_film"][1])
        fa = np.hypot(o["force_asperity"][0], o["force_asperity"][1])
        tot = fa + fh
        share = np.divide(fa, tot, out=np.zeros_like(fa), where=tot > 0)
        q = X[:, L.eccentricity]
        c = model.clearance
        m_free = g.cell_area * c * X[:, L.film].sum(axis=1)
        vs = X[:, L.oil_supplied] * model.oil_scale
        vl = X[:, L.oil_leaked] * model.oil_scale
        err = (m_free - m_free[0] - (vs - vl)) / (m_free[0] + vs + vl)
        wear = Q[:, L.q_index("wear_volume")]
        speed = o["omega"][0] * 30 / np.pi
        r = cls(
            t=t, speed_rpm=speed,
            eccentricity_ratio=np.hypot(q[:, 0], q[:, 1]),
            attitude_angle_deg=np.degrees(np.arctan2(q[:, 1], q[:, 0])),
            min_film_thickness=o["film_thickness"].min(axis=0),
            max_film_pressure=o["film_pressure"].max(axis=0),
            max_asperity_pressure=o["asperity_pressure"].max(axis=0),
            asperity_load_share=share,
            hydrodynamic_torque=o["hydrodynamic_torque"][0],
            asperity_torque=o["asperity_torque"][0],
            friction_torque=o["friction_torque"][0],
            drive_torque=o["drive_torque"][0],
            acceleration=o["acceleration"][0],
            wear_volume=wear,
            friction_energy=Q[:, L.q_index("friction_energy")],
            mass_balance_error=err,
            shaft_x=q[:, 0] * c, shaft_y=q[:, 1] * c,
            phase=phase,
            wear_depth=g.field(Q[-1, L.wear_depth_q]),
            grid_shape=(g.circumferential, g.axial), radial_clearance=c,
            x=X, z=Z, p=P, tau=tau, model=model,
            max_elastic_deformation=o["elastic_deformation"].max(axis=0),
        )
        # largest residual of the local elastic equation along the cycle (units of c)
        gap_residual = float(np.max(o["elastic_gap_residual"]))
        object.__setattr__(r, "summary", r._summarise(idas_stats, cpu_time, build_time, complete,
                                                      gap_residual))
        return r

    def _summarise(self, idas_stats, cpu_time, build_time, complete, gap_residual=0.0) -> dict:
        up = self.phase == "start-up"
        down = ~up
        lift = _crossing(self.speed_rpm[up], self.asperity_load_share[up], LIFT_OFF_SHARE, True)
        if up.any() and np.isnan(lift) and self.asperity_load_share[up][-1] < LIFT_OFF_SHARE:
            lift = float(self.speed_rpm[0])  # never in contact
        i_lift = int(np.argmax(self.asperity_load_share < LIFT_OFF_SHARE)) if (
            self.asperity_load_share < LIFT_OFF_SHARE).any() else len(self.t) - 1
        td_idx = np.flatnonzero(down)
        touch = float("nan")
        if len(td_idx):
            sel = slice(td_idx[0] - 1 if td_idx[0] > 0 else 0, None)
            touch = _crossing(self.speed_rpm[sel], self.asperity_load_share[sel], LIFT_OFF_SHARE,
                              falling=False)
        i_end_up = int(np.flatnonzero(up)[-1]) if up.any() else 0
        wear_up = float(self.wear_volume[i_end_up])
        i_break = int(np.argmax(self.friction_torque[: max(i_lift, 1) + 1]))
        if np.isfinite(touch) and abs(touch) <= 1e-9 * max(1.0, float(self.speed_rpm.max())):
            touch = 0.0  # touch-down at standstill (the run-down ends at 0 up to round-off)
        return {
            "breakaway_torque": float(self.friction_torque[i_break]),
            "breakaway_time": float(self.t[i_break]),
            "breakaway_speed": float(self.speed_rpm[i_break]),
            "lift_off_speed": lift,
            "touch_down_speed": touch,
            "wear_volume": float(self.wear_volume[-1]),
            "wear_volume_start_up": wear_up,
            "wear_volume_stopping": float(self.wear_volume[-1] - wear_up),
            "max_wear_depth": float(self.wear_depth.max()),
            "peak_asperity_pressure": float(self.max_asperity_pressure.max()),
            "min_film_thickness": float(self.min_film_thickness.min()),
            "friction_energy": float(self.friction_energy[-1]),
            "max_drive_torque": float(self.drive_torque.max()),
            "mass_balance_error": float(np.abs(self.mass_balance_error).max()),
            "max_elastic_deformation": (0.0 if self.max_elastic_deformation is None
                                        else float(np.max(self.max_elastic_deformation))),
            "elastic_gap_residual": gap_residual,
            "duration": float(self.t[-1]),
            "complete": bool(complete),
            "cpu_time": float(cpu_time),
            "build_time": float(build_time),
            "grid": list(self.grid_shape),
            "idas": dict(idas_stats),
        }

    # -- fields at instants -------------------------------------------------------------------
    def sample_at(self, time_s: float) -> int:
        return int(np.argmin(np.abs(self.t - time_s)))

    def fields_at(self, time_s: float) -> dict:
        """Film pressure, fill ratio, asperity pressure, film thickness and elastic deformation
        ((Nc, Na) arrays)."""
        if self.model is None:
            raise ValueError("fields need the model; this result was loaded without one")
        i = self.sample_at(time_s)
        o = evaluate_outputs(self.model, self.x[i], self.z[i], self.p[i], self.tau[i])
        g = self.model.grid
        return {"t": float(self.t[i]), "speed_rpm": float(self.speed_rpm[i]),
                **{k: g.field(o[k]) for k in
                   ("film_pressure", "fill_ratio", "asperity_pressure", "film_thickness",
                    "elastic_deformation")}}

    def key_instants(self) -> dict:
        """Instants a tribologist looks at: at rest, at lift-off, at top speed, touch-down, end."""
        s = self.summary
        out = {"rest": 0.0}
        up = self.phase == "start-up"
        if np.isfinite(s["lift_off_speed"]) and up.any():
            i = int(np.argmin(np.abs(np.where(up, self.speed_rpm, np.inf) - s["lift_off_speed"])))
            out["lift_off"] = float(self.t[i])
        out["top_speed"] = float(self.t[int(np.argmax(self.speed_rpm))])
        if np.isfinite(s["touch_down_speed"]):
            dn = ~up
            i = int(np.argmin(np.abs(np.where(dn, self.speed_rpm, np.inf) - s["touch_down_speed"])))
            out["touch_down"] = float(self.t[i])
        out["end"] = float(self.t[-1])
        return out

    def __str__(self) -> str:
        s = self.summary
        st = s["idas"]
        lines = [
            f"start-stop cycle on a {self.grid_shape[0]} x {self.grid_shape[1]} grid, "
            f"{s['duration']:.4g} s{'' if s['complete'] else ' (INCOMPLETE)'}",
            f"  breakaway torque        {s['breakaway_torque']:.4g} N m",
            f"  lift-off speed          {s['lift_off_speed']:.4g} rpm",
            f"  touch-down speed        {s['touch_down_speed']:.4g} rpm",
            f"  wear volume             {s['wear_volume']:.4g} m^3 "
            f"(start-up {s['wear_volume_start_up']:.4g}, stopping {s['wear_volume_stopping']:.4g})",
            f"  max wear depth          {s['max_wear_depth'] * 1e9:.4g} nm",
            f"  peak asperity pressure  {s['peak_asperity_pressure'] / 1e6:.4g} MPa",
            f"  min film thickness      {s['min_film_thickness'] * 1e6:.4g} um",
            f"  friction energy         {s['friction_energy']:.4g} J",
            f"  max drive torque        {s['max_drive_torque']:.4g} N m",
            f"  mass balance error      {s['mass_balance_error']:.2e}",
            *([f"  max elastic deformation {s['max_elastic_deformation'] * 1e6:.4g} um"]
              if s.get("max_elastic_deformation", 0.0) > 0 else []),
            f"  cpu time                {s['cpu_time']:.3f} s ({st.get('n_steps', 0)} IDAS steps, "
            f"{st.get('calls', 0)} calls)",
        ]
        return "\n".join(lines)
