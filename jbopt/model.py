"""The mixed-EHL journal bearing as one CasADi DAE ``{x, z, p, ode, alg, quad}``.

Built once per problem and grid; everything that a cycle, a wear block or an optimiser changes is
a parameter symbol, so the same DAE is re-solved and differentiated without rebuilding.

Film (finite volumes on the unwrapped film, docs/conventions.md). The differential state of each
non-supply cell is its oil content per unit area m = Θ·h_T (Θ fill ratio = density ratio, h_T the
Patir–Cheng expected gap): Elrod's mass-conserving form of the JFO conditions. The pressure follows
from the fill ratio through the lubricant bulk modulus β with a smoothed switch of width w:

    p = β·w·softplus((Θ − 1)/w)      (≈ β(Θ − 1) in the full film, ≈ 0 in cavitation)

so every cell keeps the same role (index 1, no switching between p and Θ), dm/dt = −div(flux) is an
explicit ODE and oil mass is conserved through rupture and reformation to the integrator's
tolerance. Face fluxes (per unit length, positive along +x = rotation, +y):

    q_x = −φ_x h_T³/(12η) ∂p/∂x + U/2·Θ_up·h_T + U/2·σ·φ_s·Θ_up    (Θ upwind, h_T face-averaged)
    q_y = −φ_y h_T³/(12η) ∂p/∂y                                      (p = 0 ghost at both edges)

Supply cells are held at their supply pressure (Θ = 1 + p_s/β); the oil they give up is the
supply flow. Squeeze enters through h_T(e(t)): no ė appears in the film equations.

A tilted shaft ([shaft.misalignment], docs/misalignment.md) enters through the gap only: the
journal centre of the cells at y is c·q + y·tan α·(cos φ, sin φ) (α, φ parameter symbols; the
term is left out of an aligned problem's graph). The film and asperity moments about the
mid-plane, ∫ y dF, are outputs.

Contact: Greenwood–Tripp p_a = K·E*·F_5/2(h/σ) on the nominal gap h. Shaft: two translational
degrees of freedom with mass, m_s·ë = F_film + F_asperity + W (nonlinear forces, no linearisation);
speed either prescribed (dω/dt = a(t), linear in time within a segment) or driven by a torque,
J·dω/dt = T_drive − M_friction. Friction torque on the shaft (seed Eqs. 3–5):

    τ = η·U/h·(φ_f − φ_fs)·Θ_f + φ_fp·(h_T/2)·∂p/∂x + μ_Bound·p_a·sgn(U)

(Θ_f = min(Θ, 1), smoothed: only the oil-wetted fraction of a cavitated cell shears; sgn smoothed
with tanh(U/v_reg)). Wear: Archard, shell wear rate C·p_a·|U|/H per cell, integrated as
quadratures together with the wear volume, the friction energy and the oil flows.

Scaling (what IDAS sees): s = m/c, q = e/c, r = ė·t_ref/c (t_ref = 1 µs), w = ω/ω_ref, segment time
τ ∈ [0, 1] with t = t_start + T·τ. Algebraic states: running partial sums over the
rings of cells (i = 0..Nc−1) of F_x/W_ref, F_y/W_ref, M_f/(W_ref·R), interleaved per ring; the last
triple is the total. A global integral written as one sum makes a dense Jacobian row, which makes
CasADi's coloured Jacobian and the sparse LU factors cost O(N²); partial sums keep every row thin.
"""
from __future__ import annotations

import dataclasses
import functools

import casadi as ca
import numpy as np

from jbopt import film, friction, reynolds
from jbopt.autogrid import resolve_grid
from jbopt.elastic_gap import ElasticGap, dae_compliance, implicit_gap_dae
from jbopt.grid import FilmGrid
from jbopt.law_table import LawTable
from jbopt.laws import flow_factors as pc
from jbopt.layout import (  # noqa: F401 - the layout's names, importable from here as before
    CELL_PARAMETERS,
    N_RING,
    QUADRATURES,
    SCALAR_PARAMETERS,
    Layout,
)

# s, velocity scale of the shaft state r = ė·T_REF/c. The shaft creeps at nanometres per second at
# rest; with r of order 1e-3 there the common absolute tolerance does not make IDAS resolve that
# creep (its accuracy matters only through e). Measured: 34 % fewer steps, wear within 0.01 %.
# (A per-state abstolv would do the same, but IDAS rejects it in the sensitivity integrators.)
T_REF = 1e-6
STEADY_MOBILITY_TIME = 1e-3  # s: pseudo-time scale of the shaft in the steady continuation


class BearingModel:
    """The discretised bearing: DAE dict, state layout, output functions (built once)."""

    def __init__(self, problem, grid: tuple[int, int] | None = None,
                 sum_groups=None, law_table=True, compliance="problem", shell_wear=None):
        # partial sums of the global integrals over groups of rings. Few groups make wide
        # Jacobian rows (more colours, slower Jacobians); many groups make more algebraic rows
        # whose LU fill (IDAS orders [x; z], csparse keeps that order) runs to the end of the
        # film block. Four rings per group was fastest on 32x8 .. 128x32 (measured).
        self.problem = problem
        # grid: None (the problem's), (nc, na), a jbopt.Grid or "auto" (jbopt.autogrid)
        self.grid = FilmGrid.from_problem(problem, resolve_grid(problem, grid))
        nc = self.grid.circumferential
        self.sum_groups = int(max(1, round(nc / 4)) if sum_groups is None else sum_groups)
        g = self.grid
        self.state_cells = g.state_order  # flat cell index of each film state, in state order
        # the shell's wear depth per cell [m] wherever a caller gives none: the new shell (0), or
        # a worn one, e.g. to optimise the ramp of a worn bearing (optimise_ramp(wear_depth=...))
        self.shell_wear = _shell_wear(shell_wear, g)
        # elastic deformation u = local ⊙ P + modes @ (weightsᵀ @ P), P = film + asperity pressure
        # (jbopt.elastic; None: rigid surfaces, the DAE is then exactly the rigid one)
        if isinstance(compliance, str) and compliance == "problem":
            compliance = None
            if getattr(problem, "elasticity", None) is not None:
                from jbopt.elastic import compliance_for

                compliance = compliance_for(problem, g)
        self.compliance = dae_compliance(compliance, g.n_cells)
        cm = self.compliance
        self.layout = Layout(
            n_film=len(self.state_cells), n_cells=g.n_cells, n_groups=self.sum_groups,
            n_modes=0 if cm is None else cm.modes.shape[1])
        b, lub, sh = problem.bearing, problem.lubricant, problem.shaft
        self.clearance = b.radial_clearance
        self.radius = g.radius
        self.speed_ref = problem.cycle.top_speed
        self.load_ref = sh.load
        self.tilted = getattr(sh, "misalignment", None) is not None  # the tilt term in the gap
        self.viscosity = lub.dynamic_viscosity()  # low-shear, ambient-pressure η(T, 0, 0)
        self.temperature = lub.temperature
        # η(T, p, γ̇) per cell when a pressure or shear law is set, else None (scalar η, the
        # same expressions as without these laws)
        self.viscosity_law = (lub.viscosity_law() if (
            getattr(lub, "pressure_law", None) is not None
            or getattr(lub, "shear_law", None) is not None) else None)
        self.bulk_modulus = lub.bulk_modulus
        self.cavitation_width = problem.solver.cavitation_width
        self.friction_speed = problem.solver.friction_regularisation_speed
        self.cavitation_shear = getattr(problem.solver, "cavitation_shear", "wetted")
        self.couette_scheme = getattr(problem.solver, "couette_scheme", "upwind")
        shell, shaft = problem.surfaces.shell, problem.surfaces.shaft
        self.pair = pc.SurfacePair(
            sigma_shaft=shaft.rms_roughness,
            sigma_shell=shell.rms_roughness,
            gamma_shaft=shaft.peklenik_gamma,
            gamma_shell=shell.peklenik_gamma,
        )
        self.smooth = self.pair.smooth
        # m³: the oil-flow states count in units of 10⁴ film volumes, so that their error weight
        # does not steer the step size (they are bookkeeping, exact by construction)
        self.oil_scale = 1e4 * 2 * np.pi * self.radius * b.width * self.clearance
        self.law_table = LawTable(self.pair, self.clearance) if (
            not self.smooth and law_table) else None
        # the elastic term of the gap (jbopt.elastic_gap); None: rigid surfaces
        self.elastic = None if cm is None else ElasticGap(self, cm)
        self._build()

    # ------------------------------------------------------------------------------------------
    def _build(self):
        L = self.layout
        c = self.clearance
        x = ca.MX.sym("x", L.n_x)
        z = ca.MX.sym("z", L.n_z)
        p = ca.MX.sym("p", L.n_p)
        tau = ca.MX.sym("tau")
        self._sym = dict(x=x, z=z, p=p, t=tau)
        par = L.parameter_views(p)
        q, r, w = x[L.eccentricity], x[L.velocity], x[L.speed]
        omega = w * self.speed_ref
        scale = par["compliance_scale"]
        self._gap_iterates = []  # (final iterate, its residual) of each local gap solve
        fields = self.film_fields(x[L.film], q, omega, par["wear_depth"], z=z,
                                  compliance_scale=scale, params=par)
        alg, Fz, Mz, Qs, Ql = self.ring_sums(fields, z)
        alg = ca.vertcat(alg, self.elastic_residual(fields, z, scale))
        T = par["duration"]
        load = ca.vertcat(par["load_x"], par["load_y"])
        accel_prescribed = par["accel_start"] + (par["accel_end"] - par["accel_start"]) * tau
        J = par["polar_inertia"]
        accel_driven = (par["drive_torque"] - Mz) / J
        td = par["torque_driven"]
        domega = (1 - td) * accel_prescribed + td * accel_driven
        # d/dτ of every slot of x (jbopt.layout.STATE_SLOTS; τ the segment time, t = T·τ)
        ode = L.stack_x({
            "film": T * fields["dm_dt"] / c,
            "eccentricity": T * r / T_REF,
            "velocity": T * (T_REF / c) * (Fz + load) / self.problem.shaft.mass,
            "speed": T * domega / self.speed_ref,
            # the oil flows as differential states, not quadratures: inside the Newton system the
            # linear invariant Σm·A − V_supply + V_leak is kept exactly by every Newton step, so the
            # mass balance closes to round-off instead of to the integrator tolerance
            "oil_supplied": T * Qs / self.oil_scale,
            "oil_leaked": T * Ql / self.oil_scale,
        })
        quad = ca.vertcat(
            T * fields["wear_rate_volume"],
            T * Mz * omega,
            T * fields["asperity_torque"] * omega,
            T * fields["wear_rate_depth"],
        )
        self.dae = {"x": x, "z": z, "p": p, "t": tau, "ode": ode, "alg": alg, "quad": quad}
        self._dae_gap_iterates, self._gap_iterates = self._gap_iterates, None
        # outputs evaluated on a stored trajectory (numbers), one sample per call, mapped
        out = dict(fields)
        out["drive_torque"] = J * domega + Mz
        out["acceleration"] = domega
        out["omega"] = omega
        # max |residual| of the local elastic equation (units of c) after the unrolled Newton
        self.output_names = [
            "film_thickness", "film_pressure", "fill_ratio", "asperity_pressure",
            "force_film", "force_asperity", "hydrodynamic_torque", "asperity_torque",
            "friction_torque", "drive_torque", "acceleration", "omega", "film_mass",
            "wear_rate_volume", "side_flow", "elastic_deformation", "elastic_gap_residual",
            "moment_film", "moment_asperity",
        ]
        self.outputs = ca.Function(
            "outputs", [x, z, p, tau], [out[n] for n in self.output_names],
            ["x", "z", "p", "t"], self.output_names,
        )
        self.residual = ca.Function(
            "residual", [x, z, p, tau], [ode, alg], ["x", "z", "p", "t"], ["ode", "alg"]
        )

    def ring_sums(self, fields, z):
        """Algebraic residuals of the ring partial sums, and the totals (force [N], torque [N m]).

        Global integrals as running partial sums over the rings of cells, one algebraic triple per
        ring: no dense row appears in the Jacobian (see module docstring).
        """
        W, R, nc = self.load_ref, self.radius, self.grid.circumferential
        Q = self.oil_scale
        ring = ca.vertcat(
            fields["ring_force"][0, :] / W, fields["ring_force"][1, :] / W,
            fields["ring_torque"] / (W * R),
            fields["ring_supply"] / Q, fields["ring_leakage"] / Q,
        )  # N_RING x Nc
        ng = self.sum_groups
        if ng != nc:  # partial sums over groups of consecutive rings
            edges = np.linspace(0, nc, ng + 1).round().astype(int)
            ring = ca.horzcat(*[ca.sum2(ring[:, a:b]) for a, b in zip(edges[:-1], edges[1:])])
        zr = ca.reshape(z[self.layout.ring_sums], N_RING, ng)
        prev = ca.horzcat(ca.DM.zeros(N_RING, 1), zr[:, :-1])
        tot = zr[:, -1]
        return ca.vec(zr - prev - ring), tot[:2] * W, tot[2] * W * R, tot[3] * Q, tot[4] * Q

    def expected_gap(self, q, wear):
        """h_T of every cell for the shaft at q = e/c (numbers or CasADi symbols), rigid
        surfaces (an elastic model's gap is its film_fields' film_thickness), the problem's
        tilt included."""
        h = self.nominal_gap(q, wear)
        return h if self.smooth else pc.expected_gap(h, self.pair.sigma)

    def nominal_gap(self, q, wear, par=None):
        """The nominal gap h [m] of the rigid surfaces (jbopt.film.nominal_gap) with the tilt of
        ``par`` (parameter views; None: the problem's values) when the problem has
        [shaft.misalignment]: every caller of the gap formula passes the tilt the same way."""
        g = self.grid
        par = self.physical_values() if par is None else par
        if not self.tilted:
            return film.nominal_gap(g.cell_theta, self.clearance, q, wear)
        tilt = film.tilt_vector(par["misalignment_angle"], par["misalignment_direction"])
        return film.nominal_gap(g.cell_theta, self.clearance, q, wear, y=g.cell_y, tilt=tilt)

    # -- the elastic term (jbopt.elastic_gap) ---------------------------------------------------
    def modal_deformation(self, z):
        """The non-local part of the elastic gap opening [m] per cell (None without modes)."""
        return None if self.elastic is None else self.elastic.modal_deformation(z)

    def elastic_residual(self, fields, z, scale=1.0):
        """Algebraic residuals of the elastic modal amplitudes (empty without modes)."""
        return ca.MX.zeros(0) if self.elastic is None else self.elastic.residual(fields, z, scale)

    # ------------------------------------------------------------------------------------------
    def film_fields(self, s_free, q, omega, wear, pressure_free=None, z=None,
                    compliance_scale=1.0, params=None):
        """Film, contact and friction fields as CasADi expressions of the state (all SI),
        assembled from the term modules jbopt.film, jbopt.reynolds and jbopt.friction.

        ``z``: the algebraic states (needed with an elastic compliance: the modal amplitudes);
        ``compliance_scale`` multiplies the compliance (continuation towards the elastic state).

        With ``pressure_free`` the pressures of the free cells are given directly instead of the
        oil contents (used at rest, where the film equations are linear in p and a cavitated cell
        would be neutral in the content formulation); the fill ratio is then 1.

        ``params``: {name: symbol} of the physical parameters (Layout.parameter_views); None
        takes the problem's values as constants.
        """
        par = self.physical_values() if params is None else params
        g, R = self.grid, self.radius
        free, sup = self.state_cells.tolist(), g.supply_cells.tolist()
        h_rigid = self.nominal_gap(q, wear, par)
        h, gap_residual = h_rigid, ca.DM(0.0)
        if self.elastic is not None:  # the elastic term (jbopt.elastic_gap)
            h, gap_residual = self.elastic.gap(h_rigid, s_free, pressure_free, z,
                                               compliance_scale,
                                               getattr(self, "_gap_iterates", None))
        U = omega * R
        laws = film.surface_laws(h, self.pair, self.problem.contact, self.law_table)
        fill, pres = film.fill_and_pressure(
            g, self.state_cells, laws.expected_gap, self.clearance, self.bulk_modulus,
            self.cavitation_width, content=s_free, pressure=pressure_free,
            supply_pressure=par["supply_pressure"], cavitation_pressure=par["cavitation_pressure"])
        pa = laws.asperity_pressure
        if sup:
            pa[sup] = 0  # grooves and holes are recessed: no asperity contact there
        laws = laws._replace(asperity_pressure=pa)
        eta = self._viscosity(U, laws.expected_gap, pres, par)
        flux = reynolds.face_fluxes(g, laws, reynolds.poiseuille_coefficients(laws, eta),
                                    fill, pres, U, self.couette_scheme, self.cavitation_width)
        supply_in = reynolds.supply_inflow(g, flux)
        leak_cell = flux["leak_cell"]
        area = g.cell_area if g.uniform else ca.DM(g.cell_areas)  # a DM column when graded
        sgn = friction.smooth_sign(U, self.friction_speed)
        tau = friction.shear_stresses(
            g, laws, eta, U, film.wetted_fraction(fill, self.cavitation_width,
                                                  self.cavitation_shear),
            pres, par["boundary_friction"], sgn)
        mask = tau["film_cells"]
        loads = self._shaft_loads(area, pres, pa, tau)
        if self.smooth:
            wear_depth_rate = ca.DM.zeros(g.n_cells)
        else:
            wear_depth_rate = friction.archard_depth_rate(
                pa, U, sgn, par["archard_coefficient"], par["shell_hardness"])
        return {
            "film_thickness": h,
            "elastic_deformation": h - h_rigid,
            # max |residual| of the local elastic equation (units of c) after the unrolled Newton
            "elastic_gap_residual": gap_residual,
            "film_pressure": pres,
            "fill_ratio": fill,
            "asperity_pressure": pa,
            "ring_supply": self._ring_totals(supply_in),
            "ring_leakage": self._ring_totals(mask * leak_cell),
            **loads,
            "film_mass": friction.area_sum(area, fill * laws.expected_gap),
            "dm_dt": -reynolds.divergence(g, flux)[free],
            "wear_rate_depth": wear_depth_rate,
            "wear_rate_volume": friction.area_sum(area, wear_depth_rate),
            "supply_flow": ca.sum1(supply_in),
            "leakage_flow": ca.sum1(leak_cell[free]),
            "side_flow": ca.sum1(leak_cell),
        }

    def _shaft_loads(self, area, pres, pa, tau):
        """Forces [N], moments about the mid-plane [N m] and friction torques [N m] on the shaft
        (film and asperity parts), and their ring totals (the partial sums' summands), from the
        cell pressures and shear stresses (jbopt.friction)."""
        g, R = self.grid, self.radius
        cos_t, sin_t = ca.DM(np.cos(g.cell_theta)), ca.DM(np.sin(g.cell_theta))
        Fh, Fa = friction.shaft_forces(area, pres, pa, cos_t, sin_t)
        # moments about the mid-plane: the first moments ∫ y dF of the force components
        y_c = ca.DM(g.cell_y)
        Mh, Ma = friction.shaft_forces(area, pres, pa, y_c * cos_t, y_c * sin_t)
        mask = tau["film_cells"]
        if g.uniform:
            M_h = R * area * (ca.dot(mask, tau["couette"]) + ca.sum1(tau["poiseuille_share"]))
            M_a = R * area * ca.dot(mask, tau["boundary"])
        else:
            M_h = R * (ca.dot(area * mask, tau["couette"]) + ca.dot(area, tau["poiseuille_share"]))
            M_a = R * ca.dot(area * mask, tau["boundary"])
        ring = self._ring_totals
        ring_load = mask * (tau["couette"] + tau["boundary"]) + tau["poiseuille_share"]
        if g.uniform:  # one cell area outside the ring sums (as always)
            ring_force = -area * ca.vertcat(ring((pres + pa) * cos_t), ring((pres + pa) * sin_t))
            ring_torque = R * area * ring(ring_load)
        else:  # every cell's area inside them
            ring_force = -ca.vertcat(ring(area * (pres + pa) * cos_t),
                                     ring(area * (pres + pa) * sin_t))
            ring_torque = R * ring(area * ring_load)
        return {"ring_force": ring_force, "ring_torque": ring_torque,
                "force_film": Fh, "force_asperity": Fa, "moment_film": Mh, "moment_asperity": Ma,
                "hydrodynamic_torque": M_h, "asperity_torque": M_a, "friction_torque": M_h + M_a}

    def _ring_totals(self, v):
        """Sum over each ring of cells (1 x N_c)."""
        return ca.sum1(ca.reshape(v, self.grid.axial, self.grid.circumferential))

    def _viscosity(self, U, expected_gap, pres, par):
        """η [Pa s]: the scalar low-shear viscosity, or, with a pressure or shear law, the
        apparent viscosity of every cell at its film pressure and its Couette shear rate |U|/h_T
        (|U| smoothed by the friction regularisation speed, so γ̇ > 0 also at rest); used in the
        Poiseuille coefficients and the Couette shear (docs/laws.md). Scaled by the parameter
        viscosity_scale, at the parameter temperature."""
        T, scale = par["temperature"], par["viscosity_scale"]
        if self.viscosity_law is None:
            if not isinstance(T, (ca.MX, ca.SX)):
                return self.viscosity * scale
            # η(T0)·η(T)/η(T0): at the nominal temperature the ratio is exactly 1 (both terms
            # evaluate the same expression), so the film is the one with the numeric η(T0)
            law = self.problem.lubricant.viscosity
            return self.viscosity * scale * (law.viscosity(T) / law.viscosity(self.temperature
                                                                               + 0 * T))
        shear_rate = ca.sqrt(U**2 + self.friction_speed**2) / expected_gap
        return scale * self.viscosity_law.viscosity(T, pres, shear_rate)

    def physical_values(self) -> dict:
        """The physical parameters' values of the problem (what parameters() fills in)."""
        pb = self.problem
        tilt = pb.shaft.misalignment
        return {"temperature": self.temperature, "viscosity_scale": 1.0,
                "boundary_friction": pb.contact.boundary_friction,
                "archard_coefficient": pb.wear.archard_coefficient,
                "shell_hardness": pb.surfaces.shell.hardness,
                "polar_inertia": pb.shaft.polar_inertia,
                "cavitation_pressure": pb.lubricant.cavitation_pressure,
                "misalignment_angle": 0.0 if tilt is None else tilt.angle,
                "misalignment_direction": 0.0 if tilt is None else tilt.direction,
                "supply_pressure": ca.DM(self.grid.supply_pressure)}

    # -- equilibria: the same equations with ω and ė fixed (built by jbopt.simulator, once) ----
    def rest_function(self) -> ca.Function:
        """u = [film pressures / specific load, q, z], p → (residual, ∂residual/∂u, nominal gap,
        elastic residual) of the shaft at rest (ω = 0, ė = 0) with the film at rest."""
        L = self.layout
        P = self.load_ref / (2 * self.radius * self.grid.width)  # specific load, pressure scale
        u = ca.MX.sym("u", L.n_u)
        p = ca.MX.sym("p", L.n_p)
        pressure, q, zs = L.unpack_equilibrium(u)
        scale = p[L.p_index("compliance_scale")]
        fields = self.film_fields(None, q, 0.0, p[L.wear_depth], pressure_free=P * pressure,
                                  z=zs, compliance_scale=scale, params=L.parameter_views(p))
        alg, Fz, *_ = self.ring_sums(fields, zs)
        alg = ca.vertcat(alg, self.elastic_residual(fields, zs, scale))
        load_v = ca.vertcat(p[L.p_index("load_x")], p[L.p_index("load_y")])
        res = ca.vertcat(fields["dm_dt"] / (self.clearance / 1e-3),
                         (Fz + load_v) / self.load_ref, alg)
        return ca.Function("rest", [u, p], [res, ca.jacobian(res, u), fields["film_thickness"],
                                            fields["elastic_gap_residual"]])

    def steady_function(self) -> ca.Function:
        """u = [film contents, q, z], w = ω/ω_ref, p → (residual, ∂residual/∂u) at constant
        speed with ė = 0."""
        L = self.layout
        u = ca.MX.sym("u", L.n_u)
        w = ca.MX.sym("w")
        p = ca.MX.sym("p", L.n_p)
        content, q, zs = L.unpack_equilibrium(u)
        ode, alg = self.residual(L.pack(content, q, speed=w), zs, p, 0)
        # force rows as the pseudo-dynamics of the shaft position in the continuation: an
        # overdamped shaft with mobility 1 ms/(c·m), independent of the velocity scaling T_REF
        # of the DAE (whose tiny value would make the shaft crawl in pseudo-time)
        res = ca.vertcat(ode[L.film], (STEADY_MOBILITY_TIME / T_REF) * ode[L.velocity], alg)
        return ca.Function("steady", [u, w, p], [res, ca.jacobian(res, u)])

    @functools.cached_property
    def simulation_dae(self) -> dict:
        """The DAE for integrations whose derivatives nobody takes (cycles, wear blocks): the
        same values, but the Jacobian of each local elastic gap from the implicit function,
        du/dx = −g_x/g_u at the converged iterate (held by ca.stop_diff), instead of through the
        unrolled Newton steps. The Jacobian that IDAS refreshes costs 2.3x less on the elastic rig
        (32x8), the cycle the same to nine digits; forward sensitivities through it were 13x
        slower (measured, docs/speed.md), so :attr:`dae` keeps the unrolled form for them.
        ``dae`` itself without a local compliance."""
        if not self._dae_gap_iterates:
            return self.dae
        return implicit_gap_dae(self.dae, self._dae_gap_iterates)

    def newtonian_variant(self) -> "BearingModel":
        """The same bearing with the low-shear, ambient-pressure viscosity (no pressure or shear
        law) and rigid surfaces, on the same grid and partial-sum groups."""
        prob = self.problem
        lub = dataclasses.replace(prob.lubricant, pressure_law=None, shear_law=None)
        g = self.grid
        return BearingModel(dataclasses.replace(prob, lubricant=lub),
                            (g.circumferential, g.axial), sum_groups=self.sum_groups,
                            law_table=self.law_table is not None, compliance=None,
                            shell_wear=self.shell_wear)

    # ------------------------------------------------------------------------------------------
    def parameters(self, duration=1.0, accel_start=0.0, accel_end=None, drive_torque=0.0,
                   torque_driven=False, load=None, t_start=0.0, wear_depth=None,
                   compliance_scale=1.0, **physical) -> np.ndarray:
        """The numeric parameter vector of one segment; ``physical`` overrides the problem's
        values of the physical parameters (names as in SCALAR_PARAMETERS, or supply_pressure:
        a per-cell field)."""
        L = self.layout
        pv = np.zeros(L.n_p)
        lx, ly = (self.load_ref, 0.0) if load is None else load
        vals = dict(duration=duration, accel_start=accel_start,
                    accel_end=accel_start if accel_end is None else accel_end,
                    drive_torque=drive_torque, torque_driven=float(torque_driven),
                    load_x=lx, load_y=ly, t_start=t_start, compliance_scale=compliance_scale)
        phys = self.physical_values()
        unknown = set(physical) - set(phys)
        if unknown:
            raise ValueError(f"parameters: unknown physical parameter(s) {sorted(unknown)}; "
                             f"accepted: {sorted(phys)}")
        phys.update(physical)
        supply = np.asarray(phys.pop("supply_pressure"), float).ravel()
        for name, v in {**vals, **phys}.items():
            pv[L.p_index(name)] = v
        pv[L.supply_pressure] = supply
        pv[L.wear_depth] = self.shell_wear if wear_depth is None else \
            np.asarray(wear_depth, float).ravel()
        return pv

    def __str__(self) -> str:
        L = self.layout
        kind = "smooth" if self.smooth else f"rough, σ = {self.pair.sigma * 1e6:.3g} µm"
        return (
            f"BearingModel '{self.problem.name}' ({kind})\n"
            f"  {self.grid}\n"
            f"  DAE: {L.n_x} differential states ({L.n_film} film cells, shaft e, ė, ω, oil in "
            f"and out), {N_RING * self.sum_groups} algebraic (ring partial sums of forces, "
            f"torque, oil flows), {L.n_p} parameters, {L.n_q} quadratures"
        ) + ("\n  rigid surfaces" if self.compliance is None else (
            f"\n  elastic: {getattr(self.compliance, 'description', 'compliance')}; "
            f"{L.n_modes * L.n_groups} algebraic modal partial sums ({L.n_modes} modes)"
            + (", local compliance solved per cell" if np.any(self.compliance.local) else "")))

    __repr__ = __str__


def _shell_wear(wear, grid) -> np.ndarray:
    """The shell wear field (flat, one depth [m] per cell; zeros for None), checked."""
    if wear is None:
        return np.zeros(grid.n_cells)
    w = np.asarray(wear, float)
    if w.size != grid.n_cells or w.ndim not in (1, 2) or (
            w.ndim == 2 and w.shape != (grid.circumferential, grid.axial)):
        raise ValueError(f"shell_wear: shape {w.shape}, expected ({grid.n_cells},) or "
                         f"({grid.circumferential}, {grid.axial}) for the "
                         f"{grid.circumferential}x{grid.axial} grid")
    # integrated wear is >= 0 up to round-off (grow_wear's fields hold -1e-31 m): a depth below
    # -1 pm is a sign error, not round-off
    if not np.all(np.isfinite(w)) or np.any(w < -1e-12):
        raise ValueError(f"shell_wear: depths must be finite and >= 0 m (min {np.min(w):.3g}, "
                         f"{int(np.sum(~np.isfinite(w)))} not finite)")
    return w.ravel().copy()
