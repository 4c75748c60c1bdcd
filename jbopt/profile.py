"""One piece of a speed profile: :class:`Segment` (SI: s, rad/s², N m), with no dependencies.

A start–stop cycle is a tuple of segments. Within a segment the angular acceleration is linear in
time from ``accel_start`` to ``accel_end`` (prescribed speed), or the shaft is torque-driven with
a constant ``drive_torque`` (J dω/dt = drive_torque − M_f, the friction decides the speed).
``phase`` says which wear total the segment adds to: "start-up" (before the stop begins) or
"stopping".

A drive with a power limit P (``[cycle] drive_power_limit``) delivers at most
:func:`available_torque` = min(T_max, P/|ω|): constant torque up to the base speed P/T_max, then
constant power. A torque-driven piece entered at ω₀ then runs at :func:`power_limited_torque`,
the largest constant torque that keeps |T|·ω ≤ P over the whole piece (the simulator applies
it to every torque-driven piece, jbopt.simulator.Simulator.integrate).

The same type is the simulator's input (:func:`jbopt.cycle.simulate_cycle`), the optimiser's
output and the problem's ``Cycle.segments`` (a ``[[cycle.segments]]`` entry of a problem file).
The field metadata (``key``: the problem-file key, ``dimension``, ``doc``) is read by the problem
reader and writer (jbopt.problem_io); ``torque_driven`` is not a file key: a file entry with
``drive_torque`` is torque-driven.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, replace

__all__ = ["Segment", "SEGMENT_PHASES", "available_torque", "power_limited_torque",
           "driven_chunks", "POWER_CHUNK_SPEED_STEP"]

#: largest relative speed change a power-limited piece may make at one constant torque: the
#: constant-torque chunks then deliver ≥ ~95 % of the available P/ω (power_limited_torque)
POWER_CHUNK_SPEED_STEP = 0.05

SEGMENT_PHASES = ("start-up", "stopping")


@dataclass(frozen=True)
class Segment:
    """One piece of a speed profile (SI: s, rad/s², N m); numbers are stored as floats."""

    duration: float = field(metadata=dict(
        dimension="time", doc="length of the segment", range="positive"))
    accel_start: float = field(default=0.0, metadata=dict(
        key="acceleration_start", dimension="angular_acceleration",
        doc="angular acceleration at the start (prescribed speed)"))
    accel_end: float | None = field(default=None, metadata=dict(
        key="acceleration_end", dimension="angular_acceleration",
        doc="angular acceleration at the end (default: = accel_start, constant)"))
    drive_torque: float = field(default=0.0, metadata=dict(
        dimension="torque", doc="drive torque of a torque-driven segment, any sign"))
    torque_driven: bool = field(default=False, metadata=dict(
        file=False, doc="J dω/dt = drive_torque − M_f instead of a prescribed speed"))
    phase: str = field(default="start-up", metadata=dict(
        dimension="str", choices=SEGMENT_PHASES, doc="which wear total the segment adds to"))

    def __post_init__(self):
        d = self.duration
        if isinstance(d, bool) or not isinstance(d, numbers.Real) or not (
                math.isfinite(d) and d > 0):
            raise ValueError(f"Segment.duration = {d!r}: must be a positive time in s")
        if self.accel_end is None:
            object.__setattr__(self, "accel_end", self.accel_start)
        for name in ("duration", "accel_start", "accel_end", "drive_torque"):
            object.__setattr__(self, name, float(getattr(self, name)))  # exact: float of a float
        object.__setattr__(self, "torque_driven", bool(self.torque_driven))
        if self.phase not in SEGMENT_PHASES:
            raise ValueError(f"Segment.phase = {self.phase!r}: must be 'start-up' or 'stopping'")

    def chunk(self, a: float, b: float) -> "Segment":
        """The part τ ∈ [a, b] of this segment as a segment of its own."""
        acc = lambda s: self.accel_start + (self.accel_end - self.accel_start) * s  # noqa: E731
        return replace(self, duration=self.duration * (b - a), accel_start=acc(a), accel_end=acc(b))

    # -- the problem file's names and derived properties ---------------------------------------
    @property
    def acceleration_start(self) -> float:
        """``accel_start`` under its problem-file name."""
        return self.accel_start

    @property
    def acceleration_end(self) -> float:
        """``accel_end`` under its problem-file name."""
        return self.accel_end

    @property
    def speed_change(self) -> float | None:
        """ω_end − ω_start [rad/s] of a prescribed segment; None if torque-driven."""
        if self.torque_driven:
            return None
        return 0.5 * self.duration * (self.accel_start + self.accel_end)

    @property
    def constant_speed(self) -> bool:
        return not self.torque_driven and self.accel_start == self.accel_end == 0.0

    @property
    def decelerates(self) -> bool:
        """True if the speed falls somewhere in the segment (or a torque drive ≤ 0 lets it)."""
        if self.torque_driven:
            return self.drive_torque <= 0.0
        return self.accel_start < 0.0 or self.accel_end < 0.0


def available_torque(omega, torque_limit, power_limit=None):
    """min(T_max, P/|ω|) [N m] at ω [rad/s] (a float, or an array like ω): a motor's
    torque-speed curve, constant torque up to the base speed P/T_max, constant power above it.
    ``power_limit`` None: no power limit (T_max at every speed)."""
    import numpy as np

    w = np.abs(np.asarray(omega, float))
    if power_limit is None:
        out = np.full(w.shape, float(torque_limit))
    else:
        with np.errstate(divide="ignore"):
            out = np.minimum(float(torque_limit), float(power_limit) / w)
    return float(out) if out.ndim == 0 else out


def power_limited_torque(torque, omega0, duration, inertia, power_limit):
    """The constant drive torque [N m] of a torque-driven piece asked to run at ``torque``,
    entered at ω₀ ≥ 0 [rad/s] and lasting ``duration`` [s], under the power limit P [W] (None:
    ``torque`` unchanged).

    The limit must hold at every instant of the piece, |T|·ω(t) ≤ P. Turning forward, the
    friction torque opposes the rotation (M_f ≥ 0), so J dω/dt = T − M_f ≤ T and
    ω(t) ≤ ω₀ + t·T/J: a driving torque T > 0 keeps the limit if T·(ω₀ + d·T/J) ≤ P, whose
    largest root is T* = 2P/(ω₀ + sqrt(ω₀² + 4·P·d/J)). A braking torque T < 0 only slows the
    shaft, ω(t) ≤ ω₀, so |T| ≤ P/ω₀. The bound is conservative by the friction the shaft
    meets and by the speed it gains within the piece: short pieces follow the constant-power
    curve closely (the simulator's pieces, jbopt.cycle.cycle_pieces)."""
    if power_limit is None or torque == 0.0:
        return float(torque)
    P, w0 = float(power_limit), max(float(omega0), 0.0)
    if torque < 0.0:
        return float(max(torque, -P / w0)) if w0 > 0 else float(torque)
    k = 4.0 * P * float(duration) / float(inertia)
    return float(min(torque, 2.0 * P / (w0 + math.sqrt(w0 * w0 + k))))


def driven_chunks(seg, a, b, speed_now, inertia, power_limit, step=POWER_CHUNK_SPEED_STEP):
    """The part τ ∈ [a, b] of ``seg`` as the chunks the simulator integrates, each a Segment
    with the drive torque it runs at: the part itself unless it is torque-driven under a power
    limit that binds. Then chunks short enough that the speed changes by at most ``step`` of
    max(ω₀, base speed P/T) on each (J·Δω ≤ |T|·d), each at :func:`power_limited_torque`.
    ``speed_now()`` is read before each chunk: the speed [rad/s] where the previous one ended
    (a generator, consumed by the integration loop)."""
    part = seg.chunk(a, b)
    if power_limit is None or not seg.torque_driven or seg.drive_torque == 0.0:
        yield part
        return
    T, P, J = seg.drive_torque, float(power_limit), float(inertia)
    tau, end = a, b
    while tau < end:
        rest = seg.duration * (end - tau)
        w0 = max(float(speed_now()), 0.0)
        if power_limited_torque(T, w0, rest, J, P) == T:  # the limit does not bind: one piece
            yield replace(seg.chunk(tau, end), drive_torque=T)
            return
        d = min(rest, step * max(w0, P / abs(T)) * J / abs(T))
        nxt = end if d >= rest * (1 - 1e-9) else tau + d / seg.duration
        yield replace(seg.chunk(tau, nxt), drive_torque=power_limited_torque(T, w0, d, J, P))
        tau = nxt


def ramp_windows(segments, phase, pieces):
    """(start, end, phase) times [s] of the optimised ramp(s) in a cycle of Segments: the first
    ``pieces`` torque-driven segments of each optimised phase (not the torque-free rest)."""
    wins, t, count = {}, 0.0, {}
    for seg in segments:
        if seg.torque_driven and (phase == "both" or seg.phase == phase) and \
                count.get(seg.phase, 0) < pieces:
            count[seg.phase] = count.get(seg.phase, 0) + 1
            a = wins.get(seg.phase, (t, t))[0]
            wins[seg.phase] = (a, t + seg.duration)
        t += seg.duration
    return [(a, b, ph) for ph, (a, b) in wins.items()]
