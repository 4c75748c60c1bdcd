"""Problem definitions: a frozen tree of SI dataclasses, read from and written to TOML with units.

    from jbopt.problem_io import load_problem, save_problem

    problem = load_problem("problems/testrig.toml")
    problem.bearing.radial_clearance          # 2.4e-05 (m)
    problem.with_grid(32, 8)                  # a copy on another grid
    save_problem(problem, "copy.toml")        # load_problem("copy.toml") == problem, exactly

Every field is declared once, with its file dimension, default, doc and accepted range as field
metadata (jbopt.schema); the reader and writer (jbopt.problem_io, which imports this module,
never the other way round) walk the same fields. Every dataclass checks itself in
``__post_init__``, so a problem built in Python is validated like a file. Every bad input
raises one :class:`ProblemError` (a ``ValueError``) that names the dotted key
(``bearing.supply[1].angle``), the value as written and what would be accepted, e.g.::

    problems/x.toml: bearing.radial_clearance = "-24 um": must be a positive length (> 0 m)

The file format (keys, units, defaults, ranges) is documented in docs/problem-format.md; angles
follow docs/conventions.md (from the load direction, positive in the direction of rotation).
The elastic models of ``[elasticity]`` are one dataclass each (:class:`Rigid`,
:class:`ThinLiner`, :class:`Ring`, :class:`ComplianceFile`; jbopt.elastic_models, re-exported
here), selected by ``model``.
"""
from __future__ import annotations

import dataclasses
import math
import numbers
import types
from dataclasses import dataclass
from typing import ClassVar, Union

from jbopt.elastic_models import (
    ELASTICITY_VARIANTS,
    ComplianceFile,
    Elasticity,
    ElasticModel,
    Rigid,
    Ring,
    ThinLiner,
)
from jbopt.grid import GRID_LIMITS
from jbopt.laws.viscosity import (
    BarusPressureFactor,
    CarreauShearThinning,
    ConstantViscosity,
    CrossShearThinning,
    RoelandsPressureFactor,
    ViscosityLaw,
    VogelViscosity,
)
from jbopt.problem_grid import Grid, GridRefine, GridRefineAxial
from jbopt.profile import SEGMENT_PHASES, Segment, available_torque
from jbopt.schema import (
    ProblemError,
    Range,
    check_fields,
    check_instance,
    check_number,
    key,
    non_negative,
    positive,
)

__all__ = [
    "Problem", "Bearing", "Supply", "Lubricant", "Surfaces", "Surface", "Contact", "Wear", "Shaft",
    "Misalignment",
    "Cycle", "Grid", "GridRefine", "GridRefineAxial", "Solver", "ProblemError", "Viscosity",
    "DEFAULT_TEMPERATURE", "SUPPLY_KINDS",
    "GAMMA_RANGE", "GRID_LIMITS", "MAX_RELATIVE_CLEARANCE", "MAX_ROUGHNESS_TO_CLEARANCE",
    "Segment", "CycleSegment", "SEGMENT_PHASES", "SEGMENT_REVERSAL_TOL", "LINEAR_SOLVERS",
    "CASADI_LINEAR_SOLVERS",
    "Elasticity", "ElasticModel", "Rigid", "ThinLiner", "Ring", "ComplianceFile",
    "ELASTICITY_VARIANTS",
]

Viscosity = Union[ConstantViscosity, VogelViscosity]
PressureLaw = Union[BarusPressureFactor, RoelandsPressureFactor]
ShearLaw = Union[CrossShearThinning, CarreauShearThinning]

#: Lubricant temperature used when a constant viscosity is given without a temperature (40 °C,
#: the ISO viscosity-grade reference temperature). The Vogel law requires a temperature.
DEFAULT_TEMPERATURE = 313.15
SUPPLY_KINDS = ("groove", "hole")
#: Peklenik surface-pattern parameter: the Patir–Cheng flow factors are tabulated for 1/9 ... 9.
GAMMA_RANGE = (1.0 / 9.0, 9.0)
#: Thin-film (Reynolds) assumption: c/R must stay below this.
MAX_RELATIVE_CLEARANCE = 0.05
#: The combined RMS roughness must be below this fraction of the radial clearance (σ < c/3): the
#: concentric film must be at least three roughness heights thick, else even the unloaded half of
#: the bearing would run in mixed lubrication and the problem is a misprint (µm for mm, ...).
MAX_ROUGHNESS_TO_CLEARANCE = 1.0 / 3.0
#: A prescribed profile may end a segment this far below zero speed (×top_speed) before it counts
#: as a reversal: rounding of hand-written decimals and the optimiser's constraint tolerance.
SEGMENT_REVERSAL_TOL = 1e-3
#: Sparse linear solvers of IDAS's Newton iterations (CasADi plugins) that integrate this DAE:
#: csparse (sparse LU, the default) and qr (sparse QR; the same cycle to 1e-11, measured).
#: MUMPS was tried: IDAS reports repeated corrector convergence failures with it. "klu": the
#: simulations on SUNDIALS' IDAS with KLU instead (jbopt.klu, the optional pybammsolvers), the
#: derivatives on CasADi's with csparse.
CASADI_LINEAR_SOLVERS = ("csparse", "qr")
LINEAR_SOLVERS = (*CASADI_LINEAR_SOLVERS, "klu")
KLU_MIN_VERSION = (0, 14, 1)  # the solver-group interface jbopt.klu calls


def _klu_installed() -> bool:
    """pybammsolvers, new enough for jbopt.klu (read from its metadata: nothing is imported)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        found = version("pybammsolvers")
    except PackageNotFoundError:
        return False
    parts = tuple(int(p) for p in found.split(".")[:3] if p.isdigit())
    return parts >= KLU_MIN_VERSION
COUETTE_SCHEMES = ("upwind", "limited")  # jbopt.reynolds.COUETTE_SCHEMES, [solver] couette_scheme

TWO_PI = 2.0 * math.pi


# ----------------------------------------------------------------------------------------------
# geometry, oil, surfaces, contact, wear, shaft
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Supply:
    """An oil supply feature in the shell: an axial groove (rectangle) or a hole (ellipse)."""

    kind: str = key("str", "groove (rectangle) or hole (ellipse)", choices=SUPPLY_KINDS)
    angle: float = key("angle", "centre from the load direction, + in the direction of rotation; "
                       "normalised to [0, 2π)",
                       range=Range("an angle (any real, normalised to [0, 2π))"))
    circumferential_size: float = key("length", "groove width around the circumference; hole "
                                      "diameter", range=positive("length"))
    axial_size: float | None = key("length", "groove axial length; hole axial diameter (default "
                                   "for a hole: circumferential_size)", None,
                                   range=positive("length"))
    pressure: float = key("pressure", "gauge supply pressure", 0.0,
                          range=Range("a non-negative gauge pressure (ambient = 0)", lo=0.0))
    axial_position: float = key("length", "centre, 0 = mid-width", 0.0,
                                range=Range("an axial position (0 = mid-width)"))
    _section: ClassVar[str] = "supply"

    def __post_init__(self):
        check_fields(self, ("kind", "angle", "circumferential_size"))
        angle = self.angle % TWO_PI  # Python's % gives a result in [0, 2π) for either sign
        if angle >= TWO_PI:  # a tiny negative angle rounds up to 2π
            angle = 0.0
        object.__setattr__(self, "angle", angle + 0.0)  # + 0.0 turns -0.0 into 0.0
        if self.axial_size is None:
            if self.kind == "hole":
                object.__setattr__(self, "axial_size", self.circumferential_size)
            else:
                raise ProblemError(f"{self._section}.axial_size", None,
                                   "a groove needs its axial length, a positive length, "
                                   'e.g. "10 mm"', missing=True)
        check_fields(self, ("axial_size", "pressure", "axial_position"))


@dataclass(frozen=True)
class Bearing:
    """Shell geometry: ``diameter``, ``width`` (axial), ``radial_clearance`` [m], supplies."""

    diameter: float = key("length", "shell bore diameter D", range=positive("length"))
    width: float = key("length", "axial length B", range=positive("length"))
    radial_clearance: float = key("length", "radial clearance c", range=positive("length"))
    supply: tuple[Supply, ...] = key("tables", "oil supply features ([[bearing.supply]])", (),
                                     item=Supply)
    _section: ClassVar[str] = "bearing"

    def __post_init__(self):
        check_fields(self)
        d, b = self.diameter, self.width
        check_number(self, "radial_clearance", Range(
            f"a positive length below {MAX_RELATIVE_CLEARANCE:g}·radius (thin film)", lo=0.0,
            lo_open=True, hi_open=True), "m", hi=MAX_RELATIVE_CLEARANCE * 0.5 * d)
        supply = self.supply
        if isinstance(supply, Supply) or not isinstance(supply, (tuple, list)):
            raise ProblemError("bearing.supply", supply,
                               "must be a tuple of Supply (in a file: [[bearing.supply]] tables)")
        supply = tuple(supply)
        object.__setattr__(self, "supply", supply)
        circumference = math.pi * d
        for i, s in enumerate(supply):
            k = f"bearing.supply[{i}]"
            check_instance(k, s, Supply, "a Supply")
            if s.circumferential_size >= circumference:
                raise ProblemError(
                    f"{k}.circumferential_size", s.circumferential_size,
                    f"must be smaller than the circumference π·diameter = {circumference:.6g} m")
            reach = abs(s.axial_position) + 0.5 * s.axial_size
            if reach >= 0.5 * b:
                name = "axial_size" if abs(s.axial_position) < 0.5 * b else "axial_position"
                raise ProblemError(
                    f"{k}.{name}", getattr(s, name),
                    f"must keep the supply inside the bearing width: |axial_position| + "
                    f"axial_size/2 = {reach:.6g} m must be < width/2 = {0.5 * b:.6g} m")

    @property
    def radius(self) -> float:
        return 0.5 * self.diameter

    @property
    def relative_clearance(self) -> float:
        """c/R."""
        return self.radial_clearance / self.radius

    @property
    def length_to_diameter(self) -> float:
        """B/D."""
        return self.width / self.diameter


def _positive_real(value) -> bool:
    return (not isinstance(value, bool) and isinstance(value, numbers.Real)
            and math.isfinite(value) and value > 0)


@dataclass(frozen=True)
class Lubricant:
    """Oil: viscosity law, ``temperature`` [K], ``density`` [kg/m³], ``bulk_modulus`` [Pa].

    ``temperature=None`` is allowed for a constant viscosity only and becomes
    :data:`DEFAULT_TEMPERATURE` (313.15 K). Optional ``pressure_law`` (Barus, Roelands) and
    ``shear_law`` (Cross, Carreau) make the viscosity depend on film pressure and shear rate:
    :meth:`viscosity_law` composes them; :meth:`dynamic_viscosity` stays the low-shear,
    ambient-pressure value η(T, 0, 0).
    """

    viscosity: Viscosity = key("law", "constant viscosity or a temperature law (Vogel)")
    temperature: float | None = key("temperature", "oil temperature (default 313.15 K for a "
                                    "constant viscosity)", optional=True)
    density: float = key("density", "oil density", range=positive("density"))
    bulk_modulus: float = key("pressure", "bulk modulus of the oil (film compressibility)",
                              range=positive("bulk modulus"))
    pressure_law: PressureLaw | None = key("law", "pressure-viscosity law (Barus, Roelands)",
                                           None, key="pressure_viscosity")
    shear_law: ShearLaw | None = key("law", "shear-thinning law (Cross, Carreau)", None,
                                     key="shear_thinning")
    # the film ruptures where its pressure would fall below this gauge pressure; how far below
    # ambient a resting shaft can draw oil under itself
    cavitation_pressure: float = key(
        "pressure", "gauge pressure below which the film ruptures (cavitates)", 0.0,
        range=Range("a gauge pressure from -1 atm (vacuum) to ambient", lo=-101325.0, hi=0.0))
    _section: ClassVar[str] = "lubricant"

    def __post_init__(self):
        self._check_viscosity()
        vogel = isinstance(self.viscosity, VogelViscosity)
        if self.temperature is None:
            if vogel:
                raise ProblemError("lubricant.temperature", None,
                                   'required with the Vogel viscosity law, e.g. "90 degC"',
                                   missing=True)
            object.__setattr__(self, "temperature", DEFAULT_TEMPERATURE)
        check_number(self, "temperature", Range(
            "an absolute temperature above absolute zero", lo=0.0, lo_open=True), "K")
        if vogel:
            check_number(self, "temperature", Range(
                "an absolute temperature above the Vogel parameter c",
                lo=float(self.viscosity.c), lo_open=True), "K")
        check_fields(self, ("density", "bulk_modulus", "cavitation_pressure"))
        eta = self.dynamic_viscosity()
        if not (math.isfinite(eta) and eta > 0):
            raise ProblemError("lubricant.viscosity", eta,
                               f"gives a viscosity that is not positive and finite at "
                               f"{self.temperature:g} K")
        self._check_laws(eta)

    def _check_viscosity(self):
        law = self.viscosity
        check_instance("lubricant.viscosity", law, (ConstantViscosity, VogelViscosity),
                       "a ConstantViscosity or VogelViscosity (jbopt.laws.viscosity)")
        if isinstance(law, VogelViscosity):
            for name, noun in (("a", "a positive viscosity (Pa*s)"),
                               ("b", "a positive temperature difference (K)")):
                if not _positive_real(getattr(law, name)):
                    raise ProblemError(f"lubricant.viscosity.{name}", getattr(law, name),
                                       f"must be {noun}")
            c = law.c
            if isinstance(c, bool) or not isinstance(c, numbers.Real) or not (
                    math.isfinite(c) and c >= 0):
                raise ProblemError("lubricant.viscosity.c", c,
                                   "must be an absolute temperature >= 0 K")
        elif not _positive_real(law.value):
            raise ProblemError("lubricant.viscosity", law.value,
                               "must be a positive dynamic viscosity (> 0 Pa*s)")

    def _check_laws(self, eta):
        if self.pressure_law is not None:
            check_instance("lubricant.pressure_law", self.pressure_law,
                           (BarusPressureFactor, RoelandsPressureFactor),
                           "None, a BarusPressureFactor or a RoelandsPressureFactor")
            if isinstance(self.pressure_law, RoelandsPressureFactor) and not (
                    eta > self.pressure_law.eta_r):
                raise ProblemError("lubricant.pressure_law", self.pressure_law,
                                   f"Roelands needs a viscosity above eta_r = "
                                   f"{self.pressure_law.eta_r:.6g} Pa*s; the lubricant has "
                                   f"{eta:.6g} Pa*s at {self.temperature:g} K")
        if self.shear_law is not None:
            check_instance("lubricant.shear_law", self.shear_law,
                           (CrossShearThinning, CarreauShearThinning),
                           "None, a CrossShearThinning or a CarreauShearThinning")

    def dynamic_viscosity(self) -> float:
        """Low-shear dynamic viscosity [Pa s] at the lubricant temperature and ambient pressure."""
        return float(self.viscosity.viscosity(self.temperature))

    def viscosity_law(self) -> ViscosityLaw:
        """η(T, p, γ̇): the temperature law with the pressure and shear laws (those that are set)."""
        return ViscosityLaw(self.viscosity, self.pressure_law, self.shear_law)


@dataclass(frozen=True)
class Surface:
    """One rough surface: ``rms_roughness`` σ [m], ``delta`` δ [m] (Table 1 of the seed),
    ``peklenik_gamma`` γ [-] in [1/9, 9], ``hardness`` [Pa] or None."""

    rms_roughness: float = key("length", "RMS roughness σ", range=non_negative("length"))
    delta: float = key("length", "δ of the seed's Table 1 (kept, used in no equation)",
                       range=non_negative("length"))
    peklenik_gamma: float = key("dimensionless", "Peklenik surface-pattern parameter γ",
                                range=Range("a Peklenik parameter within the tabulated range",
                                            lo=GAMMA_RANGE[0], hi=GAMMA_RANGE[1], lo_text="1/9"))
    hardness: float | None = key("pressure", "hardness H (Archard wear of the shell)", None,
                                 range=positive("hardness"))
    _section: ClassVar[str] = "surface"

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class Surfaces:
    """The contact pair: ``shell`` (stationary, surface 2) and ``shaft`` (moving, surface 1)."""

    shell: Surface = key("table", "the stationary surface (surface 2)", item=Surface)
    shaft: Surface = key("table", "the moving surface (surface 1)", item=Surface)
    _section: ClassVar[str] = "surfaces"

    def __post_init__(self):
        check_instance("surfaces.shell", self.shell, Surface, "a Surface")
        check_instance("surfaces.shaft", self.shaft, Surface, "a Surface")

    @property
    def combined_rms_roughness(self) -> float:
        """σ = sqrt(σ_shell² + σ_shaft²) [m]."""
        return math.hypot(self.shell.rms_roughness, self.shaft.rms_roughness)

    @property
    def smooth(self) -> bool:
        """Both surfaces have σ = 0: no flow factors, no asperity contact."""
        return self.shell.rms_roughness == 0.0 and self.shaft.rms_roughness == 0.0


@dataclass(frozen=True)
class Contact:
    """Greenwood–Tripp asperity contact: ``elastic_factor`` K [-], ``composite_modulus`` E* [Pa],
    ``boundary_friction`` μ_bound [-]."""

    elastic_factor: float = key("dimensionless", "Greenwood–Tripp factor K (0: no contact)",
                                range=non_negative("number"))
    composite_modulus: float = key("pressure", "composite elastic modulus E*",
                                   range=positive("modulus"))
    boundary_friction: float = key("dimensionless", "boundary friction coefficient",
                                   range=Range("a boundary friction coefficient", lo=0.0, hi=1.0,
                                               hi_open=True))
    _section: ClassVar[str] = "contact"

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class Wear:
    """Archard wear of the shell: ``archard_coefficient`` k [-] (0 = no wear). The hardness is
    ``surfaces.shell.hardness``."""

    archard_coefficient: float = key("dimensionless", "Archard wear coefficient k", 0.0,
                                     range=Range("an Archard wear coefficient", lo=0.0, hi=1.0))
    _section: ClassVar[str] = "wear"

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class Misalignment:
    """A prescribed (static) tilt of the shaft axis against the bore axis (docs/misalignment.md).

    At the axial position y (from the bearing mid-plane) the journal centre is displaced by
    y·tan(``angle``) towards ``direction`` (an angle in the cross-section from the load
    direction, + in the direction of rotation): the +y half of the shaft moves that way. The
    largest accepted angle, atan(c/(B/2)), needs the bearing and is checked by :class:`Problem`.
    """

    angle: float = key("angle", "tilt of the shaft axis against the bore axis",
                       range=Range("a tilt angle", lo=0.0, hi=0.5 * math.pi, hi_open=True),
                       example='"0.02 deg"')
    direction: float = key("angle", "where the +y half of the shaft is displaced, from the load "
                           "direction, + in the direction of rotation", 0.0,
                           range=Range("a direction", lo=-TWO_PI, hi=TWO_PI))
    _section: ClassVar[str] = "shaft.misalignment"

    def __post_init__(self):
        check_fields(self)

    def max_angle(self, bearing) -> float:
        """The largest accepted tilt [rad] in ``bearing``: the edge displacement (B/2)·tan α
        stays below the radial clearance."""
        return math.atan(bearing.radial_clearance / (0.5 * bearing.width))

    def edge_displacement(self, bearing) -> float:
        """(B/2)·tan α [m]: how far each edge of the journal is displaced from its centre."""
        return 0.5 * bearing.width * math.tan(self.angle)


@dataclass(frozen=True)
class Shaft:
    """``mass`` [kg], ``polar_inertia`` [kg m²] (of everything the drive accelerates),
    ``load`` [N] (a constant force; its direction defines θ = 0), ``misalignment`` (optional,
    a :class:`Misalignment`; None: the shaft axis is the bore axis)."""

    mass: float = key("mass", "mass moving with the journal centre", range=positive("mass"))
    polar_inertia: float = key("moment_of_inertia", "polar moment of inertia of all the drive "
                               "accelerates", range=positive("moment of inertia"))
    load: float = key("force", "constant load; its direction defines θ = 0",
                      range=positive("force"))
    misalignment: Misalignment | None = key("table", "a tilt of the shaft axis "
                                            "([shaft.misalignment])", None, item=Misalignment)
    _section: ClassVar[str] = "shaft"

    def __post_init__(self):
        if self.misalignment is not None:
            check_instance("shaft.misalignment", self.misalignment, Misalignment,
                           "a Misalignment")
        check_fields(self)


# ----------------------------------------------------------------------------------------------
# the cycle
# ----------------------------------------------------------------------------------------------
def segment_from_record(duration, acceleration_start=0.0, acceleration_end=None,
                        drive_torque=None, phase=None, section="segment") -> Segment:
    """A :class:`Segment` from the problem-file form of a ``[[cycle.segments]]`` entry (SI),
    checked with ProblemErrors keyed ``<section>.<file key>``.

    ``drive_torque`` None: prescribed speed, the acceleration linear in time from
    ``acceleration_start`` to ``acceleration_end`` (default: constant); else torque-driven, the
    accelerations left at 0. ``phase`` None: "stopping" if the segment decelerates, else
    "start-up" (the reader infers a file's phases over the whole cycle instead).
    """
    rec = types.SimpleNamespace(_section=section, duration=duration,
                                acceleration_start=acceleration_start,
                                acceleration_end=acceleration_end, drive_torque=drive_torque)
    check_number(rec, "duration", positive("time"), "s")
    accel = Range("an angular acceleration")
    check_number(rec, "acceleration_start", accel, "rad/s^2")
    if rec.acceleration_end is None:
        rec.acceleration_end = rec.acceleration_start
    check_number(rec, "acceleration_end", accel, "rad/s^2")
    if drive_torque is not None:
        check_number(rec, "drive_torque", Range("a drive torque (any sign)"), "N*m")
        for name in ("acceleration_start", "acceleration_end"):
            if getattr(rec, name) != 0.0:
                raise ProblemError(f"{section}.{name}", getattr(rec, name),
                                   "cannot be combined with drive_torque: a segment is "
                                   "either prescribed-speed (accelerations) or torque-driven")
    if phase is not None and phase not in SEGMENT_PHASES:
        raise ProblemError(f"{section}.phase", phase,
                           f"must be one of {', '.join(repr(p) for p in SEGMENT_PHASES)}")
    seg = Segment(rec.duration, rec.acceleration_start, rec.acceleration_end,
                  0.0 if drive_torque is None else rec.drive_torque, drive_torque is not None,
                  phase or "start-up")
    if phase is None and seg.decelerates:
        seg = dataclasses.replace(seg, phase="stopping")
    return seg


class _SegmentRecordType(type):
    def __instancecheck__(cls, obj):
        return isinstance(obj, Segment)


class CycleSegment(metaclass=_SegmentRecordType):
    """The file-form constructor of a :class:`Segment` (kept for existing code; a CycleSegment
    *is* a Segment): ``CycleSegment(duration, acceleration_start=0.0, acceleration_end=None,
    drive_torque=None, phase=None)``, see :func:`segment_from_record`."""

    def __new__(cls, duration, acceleration_start=0.0, acceleration_end=None, drive_torque=None,
                phase=None):
        return segment_from_record(duration, acceleration_start, acceleration_end, drive_torque,
                                   phase)


def _trapezoid_of(segments) -> tuple[float, float, float, float]:
    """(ramp_up, hold, ramp_down, rest) summarising explicit segments: per phase, the trailing
    constant-speed segments are the hold (start-up) or the rest (stopping), the others the ramp."""
    out = []
    for phase in SEGMENT_PHASES:
        segs = [s for s in segments if s.phase == phase]
        n = len(segs)
        while n and segs[n - 1].constant_speed:
            n -= 1
        out += [math.fsum(s.duration for s in segs[:n]), math.fsum(s.duration for s in segs[n:])]
    return out[0], out[1], out[2], out[3]


_RAMP_KEYS = ("ramp_up", "hold", "ramp_down", "rest")


@dataclass(frozen=True)
class Cycle:
    """One start–stop cycle: ramp up to ``top_speed`` [rad/s] in ``ramp_up`` [s], ``hold``,
    ramp down in ``ramp_down``, ``rest``; the drive torque is limited to ``drive_torque_limit``
    [N m] and, with ``drive_power_limit`` P [W], to P/|ω| above the base speed P/T_max (a
    motor's constant-torque then constant-power curve, :meth:`available_torque`).

    ``segments`` (a tuple of :class:`jbopt.profile.Segment`, default empty): when given they ARE
    the cycle that is simulated, and ``ramp_up``, ``hold``, ``ramp_down``, ``rest`` are derived
    from them (pass None, or values that agree): per phase the trailing constant-speed segments
    are the hold / rest, the rest of the phase the ramp. :meth:`profile` is the cycle as
    segments either way; :meth:`from_segments`, :meth:`with_segments` and :meth:`with_ramp` build
    one.
    """

    top_speed: float = key("angular_speed", "top speed of the cycle (and the model's speed "
                           "scale)", range=positive("angular speed"))
    ramp_up: float | None = key("time", "0 → top speed at constant acceleration", optional=True,
                                range=non_negative("time"), example='"0.5 s"')
    hold: float | None = key("time", "at top speed", optional=True, range=non_negative("time"))
    ramp_down: float | None = key("time", "top speed → 0 at constant deceleration", optional=True,
                                  range=non_negative("time"))
    rest: float | None = key("time", "at rest after the stop", optional=True,
                             range=non_negative("time"))
    drive_torque_limit: float = key("torque", "limit of the drive torque",
                                    range=positive("torque"))
    segments: tuple[Segment, ...] = key("tables", "the cycle as explicit segments "
                                        "([[cycle.segments]])", (), item=Segment)
    drive_power_limit: float | None = key(
        "power", "limit of the drive power: torque <= power/|speed| above the base speed "
        "power/torque limit (default: none)", None, optional=True, range=positive("power"),
        example='"1.5 kW"')
    _section: ClassVar[str] = "cycle"

    def __post_init__(self):
        check_fields(self, ("top_speed",))
        if isinstance(self.segments, list):
            object.__setattr__(self, "segments", tuple(self.segments))
        if self.segments != ():
            self._check_segments()
        for name in _RAMP_KEYS:
            if getattr(self, name) is None:
                raise ProblemError(f"cycle.{name}", None, 'required: a time, e.g. "0.5 s" (or '
                                   "give the cycle as [[cycle.segments]])", missing=True)
        check_fields(self, _RAMP_KEYS)
        if self.ramp_up + self.hold + self.ramp_down <= 0.0:
            raise ProblemError("cycle.ramp_up", self.ramp_up,
                               "ramp_up + hold + ramp_down must be > 0 s (the shaft must turn)")
        check_fields(self, ("drive_torque_limit", "drive_power_limit"))

    @classmethod
    def from_segments(cls, top_speed, drive_torque_limit, segments,
                      drive_power_limit=None) -> "Cycle":
        """A cycle given by its segments (ramp_up ... rest derived)."""
        return cls(top_speed, None, None, None, None, drive_torque_limit, tuple(segments),
                   drive_power_limit)

    def with_segments(self, segments) -> "Cycle":
        """This cycle's top_speed and drive limits with ``segments`` as the cycle."""
        return Cycle.from_segments(self.top_speed, self.drive_torque_limit, segments,
                                   self.drive_power_limit)

    @property
    def base_speed(self) -> float:
        """P/T_max [rad/s]: the speed above which the power limit binds (inf without one)."""
        P = self.drive_power_limit
        return math.inf if P is None else P / self.drive_torque_limit

    def available_torque(self, omega):
        """min(T_max, P/|ω|) [N m] at ω [rad/s] (a float or an array): the drive's torque-speed
        curve (jbopt.profile.available_torque)."""
        return available_torque(omega, self.drive_torque_limit, self.drive_power_limit)

    def with_ramp(self, ramp_up=None, hold=None, ramp_down=None, rest=None) -> "Cycle":
        """The trapezoid cycle with the given times replaced (None: this cycle's value)."""
        given = dict(ramp_up=ramp_up, hold=hold, ramp_down=ramp_down, rest=rest)
        times = {k: getattr(self, k) if v is None else v for k, v in given.items()}
        return dataclasses.replace(self, segments=(), **times)

    def profile(self) -> tuple[Segment, ...]:
        """The cycle as segments: the explicit ``segments`` when given, else :meth:`trapezoid`.
        What :func:`jbopt.cycle.simulate_cycle` runs by default."""
        return self.segments if self.segments else self.trapezoid()

    def trapezoid(self) -> tuple[Segment, ...]:
        """ramp_up → hold → ramp_down → rest at constant accelerations (hold and rest left out
        when 0), from this cycle's times (derived ones when segments are given)."""
        w = self.top_speed
        segs = [Segment(self.ramp_up, w / self.ramp_up, phase="start-up")]
        if self.hold > 0:
            segs.append(Segment(self.hold, 0.0, phase="start-up"))
        segs.append(Segment(self.ramp_down, -w / self.ramp_down, phase="stopping"))
        if self.rest > 0:
            segs.append(Segment(self.rest, 0.0, phase="stopping"))
        return tuple(segs)

    def _check_segments(self):
        segs = self.segments
        if isinstance(segs, Segment) or not isinstance(segs, (tuple, list)):
            raise ProblemError("cycle.segments", segs, "must be a tuple of Segment (in a "
                               "file: [[cycle.segments]] tables)")
        stopping = False
        for i, s in enumerate(segs):
            k = f"cycle.segments[{i}]"
            check_instance(k, s, Segment, "a Segment (jbopt.profile)")
            _check_segment_modes(s, k)
            if s.phase == "start-up" and stopping:
                raise ProblemError(f"{k}.phase", s.phase,
                                   'must be "stopping": it follows a stopping segment (start-up '
                                   "wear is the wear before the stop begins)")
            stopping = stopping or s.phase == "stopping"
        _check_no_reversal(segs, SEGMENT_REVERSAL_TOL * self.top_speed)
        derived = _trapezoid_of(segs)
        total = math.fsum(s.duration for s in segs)
        for name, value in zip(_RAMP_KEYS, derived):
            given = getattr(self, name)
            if given is not None and not (
                    isinstance(given, numbers.Real) and not isinstance(given, bool)
                    and math.isclose(given, value, rel_tol=1e-9, abs_tol=1e-9 * total)):
                raise ProblemError(
                    f"cycle.{name}", given,
                    f"must agree with [[cycle.segments]], which give {name} = {value:.6g} s "
                    "(per phase the trailing constant-speed segments are the hold / rest, the "
                    "others the ramp); leave it out when the segments are given")
            object.__setattr__(self, name, value)

    @property
    def duration(self) -> float:
        """ramp_up + hold + ramp_down + rest [s] (= the segments' total when given)."""
        return self.ramp_up + self.hold + self.ramp_down + self.rest

    @property
    def top_speed_rpm(self) -> float:
        return self.top_speed * 60.0 / TWO_PI


def _check_segment_modes(s: Segment, k: str) -> None:
    """A segment is prescribed-speed or torque-driven, and a file can say only one of them."""
    for name, value in (("acceleration_start", s.accel_start), ("acceleration_end", s.accel_end),
                        ("drive_torque", s.drive_torque)):
        if not math.isfinite(value):
            raise ProblemError(f"{k}.{name}", value, "must be finite (not NaN or infinite)")
    if s.torque_driven and (s.accel_start != 0.0 or s.accel_end != 0.0):
        raise ProblemError(f"{k}.acceleration_start", s.accel_start,
                           "cannot be combined with drive_torque: a torque-driven segment "
                           "leaves the accelerations at 0")
    if not s.torque_driven and s.drive_torque != 0.0:
        raise ProblemError(f"{k}.drive_torque", s.drive_torque,
                           "is not used by a prescribed-speed segment (torque_driven=False): "
                           "leave it at 0")


def _check_no_reversal(segs, tol: float) -> None:
    """ω from 0 through the prescribed segments stays >= -tol (up to the first torque-driven
    one, whose speed only the simulation knows); at least one segment turns the shaft."""
    w, turns = 0.0, False
    for i, s in enumerate(segs):
        if s.torque_driven:
            turns = True
            break
        a0, a1, dt = s.accel_start, s.accel_end, s.duration
        turns = turns or not s.constant_speed
        w_end = w + s.speed_change
        w_min, where = w_end, "at its end"
        if a0 < 0.0 < a1:  # the speed has an interior minimum where a = 0
            tau = a0 / (a0 - a1)
            w_min, where = w + 0.5 * dt * a0 * tau, f"at t = {tau * dt:.6g} s into it"
        if w_min < -tol:
            if a0 == a1:
                name, lo = "acceleration", -w / dt
            elif where == "at its end":
                name, lo = "acceleration_end", -2.0 * w / dt - a0
            else:  # interior minimum: bound a0 from w + dt·a0²/(2(a0 − a1)) >= 0
                c = 2.0 * w / dt
                name, lo = "acceleration_start", 0.5 * (-c - math.sqrt(c * c + 4.0 * c * a1))
            raise ProblemError(
                f"cycle.segments[{i}].{name}", a1 if name == "acceleration_end" else a0,
                f"reverses the shaft: the speed would be {w_min:.6g} rad/s {where} (it "
                f"enters the segment at {w:.6g} rad/s, integrating from rest at t = 0); the "
                f"speed must stay >= 0, so this needs {name} >= {lo:.6g} rad/s^2")
        w = w_end
    if not turns:
        raise ProblemError("cycle.segments", f"{len(segs)} segments",
                           "never turn the shaft: at least one segment must accelerate or "
                           "be torque-driven")


# ----------------------------------------------------------------------------------------------
# solver (the grid classes live in jbopt.problem_grid)
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Solver:
    """Numerical settings of IDAS and of the smoothed switches (see the field docs)."""

    # rtol: wear and friction energy of a cycle within 0.1 % of rtol = 1e-6 (measured)
    rtol: float = key("dimensionless", "IDAS relative tolerance", 1e-4,
                      range=Range("a relative tolerance", lo=0.0, hi=1.0, lo_open=True,
                                  hi_open=True))
    atol: float = key("dimensionless", "IDAS absolute tolerance (scaled states)", 1e-7,
                      range=positive("absolute tolerance"))
    cavitation_width: float = key("dimensionless", "smoothing width of the cavitation switch on "
                                  "the fill ratio", 1e-4,
                                  range=Range("a smoothing width of the fill ratio", lo=0.0,
                                              hi=1.0, lo_open=True, hi_open=True))
    friction_regularisation_speed: float = key(
        "speed", "surface speed over which the sign of the sliding speed in the asperity "
        "friction is smoothed", 1e-3, range=positive("speed"))
    cavitation_shear: str = key("str", '"wetted": only the oil-wetted fraction of a cavitated '
                                'cell shears; "full": the whole gap', "wetted")
    linear_solver: str = key("str", "the sparse linear solver inside IDAS", "csparse",
                             choices=LINEAR_SOLVERS)
    couette_scheme: str = key("str", '"upwind": the Couette flux carries the upwind cell\'s fill '
                              'ratio (first order in θ); "limited": its van Albada-limited '
                              "reconstruction at the face (second order where the film is "
                              "smooth; docs/convergence.md)", "upwind", choices=COUETTE_SCHEMES)
    _section: ClassVar[str] = "solver"

    def __post_init__(self):
        check_fields(self, ("rtol", "atol", "cavitation_width", "friction_regularisation_speed",
                            "couette_scheme"))
        if self.cavitation_shear not in ("wetted", "full"):
            raise ProblemError("solver.cavitation_shear", self.cavitation_shear,
                               'must be "wetted" (shear on the oil-wetted fraction of a '
                               'cavitated cell) or "full" (shear over the whole gap)')
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ProblemError("solver.linear_solver", self.linear_solver,
                               'must be "csparse" (sparse LU), "qr" (sparse QR) or "klu" '
                               "(IDAS with KLU for the simulations)")
        if self.linear_solver == "klu" and not _klu_installed():
            least = ".".join(map(str, KLU_MIN_VERSION))
            raise ProblemError("solver.linear_solver", self.linear_solver,
                               f"needs pybammsolvers >= {least}, the IDAS with KLU: pip "
                               "install 'jbopt[klu]' (or use \"csparse\")")


# ----------------------------------------------------------------------------------------------
# the problem
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Problem:
    """A complete problem: geometry, oil, surfaces, contact, wear, shaft, cycle, grid, solver,
    elasticity."""

    name: str = key("str", "non-empty; used in output names")
    bearing: Bearing = key("table", "shell geometry and oil supplies", item=Bearing)
    lubricant: Lubricant = key("table", "the oil", item=Lubricant)
    surfaces: Surfaces = key("table", "the rough contact pair", item=Surfaces)
    contact: Contact = key("table", "Greenwood–Tripp asperity contact", item=Contact)
    wear: Wear = key("table", "Archard wear", optional=True, item=Wear)
    shaft: Shaft = key("table", "mass, inertia and load", item=Shaft)
    cycle: Cycle = key("table", "the start–stop cycle", item=Cycle)
    grid: Grid = dataclasses.field(default_factory=lambda: Grid(auto=True), metadata=dict(
        dimension="table", doc="the film grid (default: automatic, jbopt.auto_grid)", item=Grid))
    solver: Solver = dataclasses.field(default_factory=Solver, metadata=dict(
        dimension="table", doc="numerical settings", item=Solver))
    elasticity: ElasticModel = dataclasses.field(default_factory=Rigid, metadata=dict(
        dimension="table", doc="elastic deformation of shell and shaft", item=ElasticModel))
    _section: ClassVar[str] = ""

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip():
            raise ProblemError("name", self.name, "must be a non-empty string")
        if self.grid is None:  # no grid given: the automatic one (resolved at the end)
            object.__setattr__(self, "grid", Grid(auto=True))
        for f in dataclasses.fields(self)[1:-1]:
            cls = f.metadata["item"]
            check_instance(f.name, getattr(self, f.name), cls, f"a {cls.__name__}")
        if self.elasticity is None:
            object.__setattr__(self, "elasticity", Rigid())
        check_instance("elasticity", self.elasticity, tuple(ELASTICITY_VARIANTS.values()),
                       "one of Rigid, ThinLiner, Ring, ComplianceFile")
        sigma, c = self.surfaces.combined_rms_roughness, self.bearing.radial_clearance
        if sigma >= MAX_ROUGHNESS_TO_CLEARANCE * c:
            shell, shaft = self.surfaces.shell, self.surfaces.shaft
            which = "shell" if shell.rms_roughness >= shaft.rms_roughness else "shaft"
            raise ProblemError(
                f"surfaces.{which}.rms_roughness", getattr(self.surfaces, which).rms_roughness,
                f"the combined RMS roughness sqrt(σ_shell² + σ_shaft²) = {sigma:.6g} m must be "
                f"< radial_clearance/3 = {c / 3:.6g} m")
        tilt = self.shaft.misalignment
        if tilt is not None and tilt.edge_displacement(self.bearing) >= c:
            hi = tilt.max_angle(self.bearing)
            raise ProblemError(
                "shaft.misalignment.angle", tilt.angle,
                f"must be < {hi:.6g} rad ({math.degrees(hi):.6g} deg) = atan(radial_clearance / "
                f"(width/2)): the edge displacement (width/2)·tan(angle) = "
                f"{tilt.edge_displacement(self.bearing):.6g} m must stay below the radial "
                f"clearance {c:.6g} m")
        if self.wear.archard_coefficient > 0.0 and self.surfaces.shell.hardness is None:
            raise ProblemError("surfaces.shell.hardness", None,
                               "required when wear.archard_coefficient > 0 (Archard: wear rate = "
                               'k·p·U/H), a positive pressure, e.g. "1470 MPa"', missing=True)
        if self.grid.auto:  # chosen from the physics every time a problem is built (cheap, no
            from jbopt.autogrid import auto_grid  # model): a changed load re-chooses it

            object.__setattr__(self, "grid", dataclasses.replace(auto_grid(self), auto=True))
        if isinstance(self.elasticity, ComplianceFile):
            self.elasticity.check_problem(self)

    def with_grid(self, circumferential, axial: int | None = None,
                  refine: GridRefine | None = None) -> "Problem":
        """A copy of this problem on another film grid: uniform (as every ``grid=(nc, na)``
        argument), or graded in θ by ``refine`` (e.g. ``problem.grid.refine`` to keep its own);
        or ``with_grid(grid)`` with a :class:`Grid` (``Grid(auto=True)``: the automatic one)."""
        if isinstance(circumferential, Grid):
            return dataclasses.replace(self, grid=circumferential)
        return dataclasses.replace(self, grid=Grid(circumferential, axial, refine))

    def with_segments(self, segments) -> "Problem":
        """A copy whose cycle is ``segments`` (see :meth:`Cycle.with_segments`)."""
        return dataclasses.replace(self, cycle=self.cycle.with_segments(segments))
