"""The unwrapped film mesh and its oil-supply regions.

Conventions (see docs/conventions.md): θ from the load direction, positive in the direction of
rotation; x = R·θ periodic over [0, 2πR); y ∈ [−B/2, B/2] with ambient pressure at both edges.
Cell (i, j) has its centre at θ_i = (i + ½)·Δθ, y_j = −B/2 + (j + ½)·Δy and the flat index
k = i·Na + j (axial index fastest). All lengths in m, angles in rad.

A graded grid (``[grid.refine]``, :func:`graded_edges`) has ring edges θ_0 = 0 < θ_1 < … <
θ_Nc = 2π with per-ring sizes Δθ_i: centres θ_i midway between the edges, the cell area
R·Δθ_i·Δy_j, and centre-to-centre distances between neighbours (periodic in θ). On a uniform grid
the scalar sizes ``dtheta``, ``dx``, ``dy``, ``cell_area`` stay (every stage then computes as it
always did); on a graded grid they raise, and the per-ring/per-cell arrays are the sizes.

A supply feature (axial groove or hole) is a set of cells held at the supply pressure. A cell
belongs to a feature when its centre lies inside the feature's footprint; a feature narrower than
one cell still takes the cell nearest to its centre, so that every feature feeds the film on any
grid (the feature then acts as wide as one cell, which the grid-convergence tests expose).
"""
from __future__ import annotations

import numbers
from dataclasses import dataclass, field

import numpy as np

from jbopt.roots import brentq  # not scipy.optimize's: 0.2-0.5 s of import (jbopt/roots.py)


@dataclass(frozen=True)
class FilmGrid:
    """Finite-volume mesh of the film with its supply cells (every array read-only)."""

    circumferential: int
    axial: int
    radius: float
    width: float
    supply_cell: np.ndarray = field(repr=False)  # (Nc*Na,) bool: cell held at supply pressure
    supply_pressure: np.ndarray = field(repr=False)  # (Nc*Na,) Pa, 0 outside the supply
    #: ring edges (Nc+1,) rad from 0 to 2π of a graded grid; None: uniform
    theta_edges: np.ndarray | None = field(default=None, repr=False)

    #: row edges (Na+1,) m from −B/2 to B/2 of a grid graded in y; None: uniform rows
    y_edges: np.ndarray | None = field(default=None, repr=False)
    #: the supply was aligned (a hole is then its equal-area rectangle, see supply_owner)
    aligned_supply: bool = False

    @classmethod
    def from_problem(cls, problem, grid=None, theta_edges=None) -> "FilmGrid":
        """The problem's grid (graded by its [grid.refine] and [grid.refine_axial], aligned to
        the supply by ``align_supply``); ``grid``: (Nc, Na) a uniform grid of that size (as
        ``--grid`` and every ``grid=`` argument always have; ``Problem.with_grid`` keeps the
        refinement) or a :class:`jbopt.problem.Grid` (as it is; "auto" is resolved first by
        :func:`jbopt.autogrid.resolve_grid`, as BearingModel does); ``theta_edges`` gives the
        ring edges directly."""
        spec = _spec(problem, grid)
        nc, na = _check_grid(spec.circumferential, spec.axial)
        b = problem.bearing
        radius, width = 0.5 * b.diameter, b.width
        y_edges = None
        if theta_edges is None:
            theta_edges = spec_theta_edges(spec)
        if spec.graded_axial:
            y_edges = graded_rows(na, width, spec.refine_axial.size_ratio,
                                  spec.refine_axial.growth)
        if spec.align_supply and b.supply:
            theta_edges, y_edges = align_edges(b.supply, radius, width, nc, na, theta_edges,
                                               y_edges)
        if theta_edges is not None:
            theta_edges = _checked_edges(theta_edges, nc)
        if y_edges is not None:
            y_edges = _checked_rows(y_edges, na, width)
        if theta_edges is None:
            theta = (np.arange(nc) + 0.5) * 2 * np.pi / nc
        else:
            theta = 0.5 * (theta_edges[1:] + theta_edges[:-1])
        if y_edges is None:
            y = -0.5 * width + (np.arange(na) + 0.5) * width / na
        else:
            y = 0.5 * (y_edges[1:] + y_edges[:-1])
        owner = supply_owner(b.supply, theta, y, radius, spec.align_supply)
        supply = owner >= 0
        pressure = np.zeros((nc, na))
        for k, feature in enumerate(b.supply):
            pressure[owner == k] = feature.pressure
        for arr in (supply, pressure):
            arr.setflags(write=False)
        return cls(nc, na, radius, width, supply.ravel(), pressure.ravel(), theta_edges, y_edges,
                   bool(spec.align_supply))

    # -- geometry -----------------------------------------------------------------------------
    @property
    def n_cells(self) -> int:
        return self.circumferential * self.axial

    @property
    def uniform(self) -> bool:
        """Every cell the same size (neither rings nor rows graded): the scalar sizes exist."""
        return self.theta_edges is None and self.y_edges is None

    @property
    def uniform_rings(self) -> bool:
        return self.theta_edges is None

    @property
    def uniform_rows(self) -> bool:
        return self.y_edges is None

    def _uniform_only(self, name):
        if not self.uniform:
            raise ValueError(f"FilmGrid.{name}: the grid is graded ([grid.refine] or "
                             f"[grid.refine_axial]), its cells differ in size; use ring_dtheta, "
                             f"row_dy, cell_dx, cell_dy, cell_areas or area_sum")

    @property
    def dtheta(self) -> float:
        """Angular cell size Δθ [rad] of a uniform grid."""
        self._uniform_only("dtheta")
        return 2 * np.pi / self.circumferential

    @property
    def dx(self) -> float:
        """Circumferential cell size R·Δθ [m] of a uniform grid."""
        return self.radius * self.dtheta

    @property
    def dy(self) -> float:
        """Axial cell size Δy [m] of a uniform grid."""
        self._uniform_only("dy")
        return self.width / self.axial

    @property
    def cell_area(self) -> float:
        """The one cell area [m²] of a uniform grid."""
        return self.dx * self.dy

    @property
    def ring_dtheta(self) -> np.ndarray:
        """Angular size Δθ_i of every ring [rad], shape (Nc,)."""
        if self.theta_edges is None:
            return np.full(self.circumferential, 2 * np.pi / self.circumferential)
        return np.diff(self.theta_edges)

    @property
    def row_dy(self) -> np.ndarray:
        """Axial size Δy_j of every row [m], shape (Na,)."""
        if self.y_edges is None:
            return np.full(self.axial, self.width / self.axial)
        return np.diff(self.y_edges)

    @property
    def row_edges(self) -> np.ndarray:
        """Row edges y [m] from −B/2 to B/2, shape (Na+1,)."""
        if self.y_edges is None:
            return -0.5 * self.width + np.arange(self.axial + 1) * self.width / self.axial
        return np.asarray(self.y_edges)

    @property
    def ring_edges(self) -> np.ndarray:
        """Ring edges θ [rad] from 0 to 2π, shape (Nc+1,)."""
        if self.theta_edges is None:
            return np.arange(self.circumferential + 1) * 2 * np.pi / self.circumferential
        return np.asarray(self.theta_edges)

    @property
    def cell_dx(self) -> np.ndarray:
        """Circumferential size R·Δθ_i of every cell in flat order [m]."""
        return np.repeat(self.radius * self.ring_dtheta, self.axial)

    @property
    def cell_dy(self) -> np.ndarray:
        return np.tile(self.row_dy, self.circumferential)

    @property
    def cell_areas(self) -> np.ndarray:
        """Area R·Δθ_i·Δy_j of every cell in flat order [m²]."""
        return self.cell_dx * self.cell_dy

    @property
    def east_distance(self) -> np.ndarray:
        """Centre distance R·(θ_E − θ_P) from every cell to its east neighbour (periodic), flat
        order [m]."""
        d = self.ring_dtheta
        return np.repeat(self.radius * 0.5 * (d + np.roll(d, -1)), self.axial)

    @property
    def north_distance(self) -> np.ndarray:
        """Centre distance y_N − y_P to the north neighbour, flat order [m]; the top row (no
        neighbour, its face is the edge) gets its own half-size times two, Δy_P."""
        d = self.row_dy
        dn = np.append(0.5 * (d[:-1] + d[1:]), d[-1])
        return np.tile(dn, self.circumferential)

    def area_sum(self, values) -> float:
        """Σ_k A_k·v_k over the cells (v in flat order; on a uniform grid A·Σ v, as always)."""
        v = np.asarray(values, float)
        if self.uniform:
            return self.cell_area * v.sum()
        return float(np.sum(self.cell_areas * v))

    @property
    def theta(self) -> np.ndarray:
        """Cell-centre angles θ_i [rad], shape (Nc,)."""
        if self.theta_edges is not None:
            return 0.5 * (self.theta_edges[1:] + self.theta_edges[:-1])
        return (np.arange(self.circumferential) + 0.5) * 2 * np.pi / self.circumferential

    @property
    def y(self) -> np.ndarray:
        """Cell-centre axial positions y_j [m] (midway between the row edges), shape (Na,)."""
        if self.y_edges is not None:
            return 0.5 * (self.y_edges[1:] + self.y_edges[:-1])
        return -0.5 * self.width + (np.arange(self.axial) + 0.5) * self.width / self.axial

    @property
    def cell_y(self) -> np.ndarray:
        """y of every cell from the mid-plane in flat order [m], shape (Nc*Na,)."""
        return np.tile(self.y, self.circumferential)

    @property
    def cell_theta(self) -> np.ndarray:
        """θ of every cell in flat order, shape (Nc*Na,)."""
        return np.repeat(self.theta, self.axial)

    @property
    def free_cells(self) -> np.ndarray:
        """Flat indices of the cells whose oil content is a state (not supply)."""
        return np.flatnonzero(~self.supply_cell)

    @property
    def state_order(self) -> np.ndarray:
        """The free cells (flat indices) in the order of the film states: ring by ring in a
        nested-dissection order of the periodic ring of rings (the rings at θ index 0 and N_c/2
        last, then recursively the middle ring of each half after its two halves), each ring's
        cells in axial order. IDAS's sparse LU (csparse) keeps the given column order, and in
        ring order every ring-sum row fills to the end of the film block; this order confines
        that fill to the separating rings above it (LU fill of the 64x16 Newton matrix 103 713
        -> 70 512, docs/speed.md)."""
        nc = self.circumferential
        rings = []

        def dissect(lo, hi):  # rings lo .. hi-1, a chain
            if hi - lo <= 4:
                rings.extend(range(lo, hi))
                return
            mid = (lo + hi) // 2
            dissect(lo, mid)
            dissect(mid + 1, hi)
            rings.append(mid)

        if nc <= 4:
            rings = list(range(nc))
        else:
            half = nc // 2
            dissect(1, half)
            dissect(half + 1, nc)
            rings += [0, half]
        rank = np.empty(nc, int)
        rank[np.asarray(rings)] = np.arange(nc)
        free = self.free_cells
        return free[np.lexsort((free, rank[free // self.axial]))]

    @property
    def supply_cells(self) -> np.ndarray:
        return np.flatnonzero(self.supply_cell)

    def field(self, flat) -> np.ndarray:
        """A flat cell vector as an (Nc, Na) array."""
        return np.asarray(flat, float).reshape(self.circumferential, self.axial)

    def __str__(self) -> str:
        d, e = self.cell_dx, self.row_dy
        dx = (f"dx = {d[0] * 1e3:.3g} mm" if self.uniform_rings else
              f"graded, dx = {d.min() * 1e3:.3g} ... {d.max() * 1e3:.3g} mm")
        dy = (f"dy = {e[0] * 1e3:.3g} mm" if self.uniform_rows else
              f"graded, dy = {e.min() * 1e3:.3g} ... {e.max() * 1e3:.3g} mm")
        return (
            f"FilmGrid {self.circumferential} x {self.axial} cells "
            f"({dx}, {dy}), "
            f"{int(self.supply_cell.sum())} supply cells"
        )


@dataclass(frozen=True)
class _Uniform:
    """The grid spec of a (Nc, Na) override: uniform, not aligned (a Grid's attributes)."""

    circumferential: int
    axial: int
    graded: bool = False
    graded_axial: bool = False
    align_supply: bool = False


def _spec(problem, grid):
    """The Grid (or uniform spec) of a ``grid`` argument: None the problem's, (Nc, Na) uniform,
    a Grid itself."""
    if grid is None:
        return problem.grid
    if hasattr(grid, "circumferential") and hasattr(grid, "refine_axial"):
        return grid
    if isinstance(grid, str):
        raise ValueError(f"grid = {grid!r}: FilmGrid takes None, (nc, na) or a Grid; resolve "
                         "'auto' and 'NCxNA' with jbopt.autogrid.resolve_grid first")
    nc, na = grid
    return _Uniform(nc, na)


#: Accepted film grid sizes (inclusive): the one limit of problem files ([grid]), of ``--grid``
#: and of every ``grid=(circumferential, axial)`` override.
GRID_LIMITS = {"circumferential": (8, 2048), "axial": (2, 2048)}


def grid_size_error(name: str, value) -> str | None:
    """What is wrong with ``value`` as the ``name`` cell count of a grid, or None if it is fine."""
    lo, hi = GRID_LIMITS[name]
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not lo <= value <= hi:
        return f"must be an integer number of cells in [{lo}, {hi}]"
    return None


def _check_grid(nc, na) -> tuple[int, int]:
    for name, value in (("circumferential", nc), ("axial", na)):
        why = grid_size_error(name, value)
        if why:
            raise ValueError(f"grid.{name} = {value!r}: {why}")
    return int(nc), int(na)


def parse_grid(text: str) -> tuple[int, int]:
    """'64x16' → (64, 16), with a clear error for anything else."""
    parts = str(text).lower().replace("×", "x").split("x")
    try:
        nc, na = (int(p) for p in parts)
    except ValueError:
        raise ValueError(f"grid = {text!r}: expected CIRCUMFERENTIALxAXIAL, e.g. 64x16") from None
    return _check_grid(nc, na)


def graded_edges(nc: int, centre: float, half_width: float, size_ratio: float,
                 growth: float = 1.2) -> np.ndarray:
    """Ring edges (nc+1,) from 0 to 2π of a grid refined around ``centre`` [rad].

    The cell size, as a function of the angular distance d from the centre, is the fine size h
    inside the window (d ≤ ``half_width``) and grows outside it by the factor ``growth`` per
    cell (Δ(d) = h + ln(growth)·(d − half_width): a size growing linearly in d grows
    geometrically per cell, by exp(slope)) up to ``size_ratio``·h. h is chosen so that exactly
    ``nc`` cells fill the circle; the edges are where the cumulative cell count ∫ dθ/Δ reaches
    0, 1, …, nc (an edge stays at θ = 0)."""
    fine = 200 * nc + 1  # samples of the cell density: edges to ~1e-5 of a cell
    th = np.linspace(0.0, 2 * np.pi, fine)
    d = np.abs(np.angle(np.exp(1j * (th - centre))))
    slope = np.log(growth)

    def count(h):
        size = np.minimum(size_ratio * h, h + slope * np.maximum(d - half_width, 0.0))
        rho = 1.0 / size
        return np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * np.diff(th))])

    lo, hi = 2 * np.pi / nc / size_ratio, 2 * np.pi / nc  # N(lo) ≥ nc ≥ N(hi)
    h = brentq(lambda h: count(h)[-1] - nc, lo, hi, xtol=1e-14 * hi, rtol=1e-14)
    cum = count(h)
    cum *= nc / cum[-1]
    edges = np.interp(np.arange(nc + 1), cum, th)
    edges[0], edges[-1] = 0.0, 2 * np.pi
    return edges


def edges_from_centres(theta) -> np.ndarray:
    """Ring edges (Nc+1,) from 0 to 2π of a grid whose rings start at θ = 0, from its ring
    centres (each centre is midway between its edges, so e_{i+1} = 2θ_i − e_i)."""
    th = np.asarray(theta, float)
    edges = np.zeros(th.size + 1)
    for i, t in enumerate(th):
        edges[i + 1] = 2 * t - edges[i]
    edges[-1] = 2 * np.pi
    return edges


def plot_edges_deg(theta_edges) -> np.ndarray:
    """Ring edges [deg] in the plots' order, the load line mid-plot (rows rolled by Nc//2)."""
    e = np.degrees(np.asarray(theta_edges, float))
    nc = e.size - 1
    s = nc // 2
    return np.concatenate([e[nc - s:nc] - 360.0, e[:nc - s + 1]])


def _checked_edges(edges, nc) -> np.ndarray:
    e = np.array(edges, float)
    if e.shape != (nc + 1,) or e[0] != 0.0 or abs(e[-1] - 2 * np.pi) > 1e-12 \
            or np.any(np.diff(e) <= 0):
        raise ValueError(f"theta_edges: must be {nc + 1} increasing angles from 0 to 2*pi")
    e[-1] = 2 * np.pi
    e.setflags(write=False)
    return e


def spec_theta_edges(spec) -> np.ndarray | None:
    """Ring edges of a :class:`jbopt.problem.Grid` graded in θ; None: uniform rings."""
    if not spec.graded:
        return None
    r = spec.refine
    return graded_edges(spec.circumferential, r.centre, r.half_width, r.size_ratio, r.growth)


def graded_rows(na: int, width: float, size_ratio: float, growth: float = 1.5) -> np.ndarray:
    """Row edges (na+1,) from −B/2 to B/2 graded towards both edges: row j, d_j = min(j,
    na−1−j) rows from its nearest edge, has the size h·min(growth^d_j, size_ratio), h chosen so
    that the rows fill the width (symmetric about the mid-plane)."""
    j = np.arange(na)
    d = np.minimum(j, na - 1 - j)
    size = np.minimum(float(growth) ** d, float(size_ratio))
    edges = np.concatenate([[0.0], np.cumsum(size)]) * (width / size.sum()) - 0.5 * width
    edges[0], edges[-1] = -0.5 * width, 0.5 * width
    return edges


def feature_half_sizes(feature) -> tuple[float, float]:
    """Half-sizes (circumferential, axial) [m] of the rectangle a grid represents a supply
    feature by at its true size: a groove's own; a hole's equal-area rectangle of the same
    aspect (half-sizes √π/2 times the radii: area π/4·a·b)."""
    half_c, half_a = 0.5 * feature.circumferential_size, 0.5 * feature.axial_size
    if feature.kind == "hole":
        f = 0.5 * np.sqrt(np.pi)
        return f * half_c, f * half_a
    return half_c, half_a


def align_edges(supply, radius, width, nc, na, theta_edges=None, y_edges=None):
    """(theta_edges, y_edges) with, for every supply feature, the nearest interior ring and row
    edges moved onto the edges of the rectangle it is represented by (feature_half_sizes), so
    the cells inside it cover its true area; the edge at θ = 0 and the bearing edges stay. An
    edge is moved by at most about half a cell; a feature edge on a bearing edge or on θ = 0
    needs no move. Edges that a move would put out of order are left where they were."""
    th = np.arange(nc + 1) * 2 * np.pi / nc if theta_edges is None else np.array(theta_edges)
    ye = (-0.5 * width + np.arange(na + 1) * width / na if y_edges is None
          else np.array(y_edges))
    for f in supply:
        hc, ha = feature_half_sizes(f)
        lo_t, hi_t = (f.angle - hc / radius) % (2 * np.pi), (f.angle + hc / radius) % (2 * np.pi)
        _snap_pair(th, lo_t, hi_t, periodic=True)
        _snap_pair(ye, f.axial_position - ha, f.axial_position + ha, periodic=False)
    return th, ye


def _snap_pair(edges, lo, hi, periodic):
    """Move the interior edge nearest ``lo`` onto it and the one nearest ``hi`` (another one)
    onto it, in place, keeping the edges increasing."""
    n = edges.size - 1
    taken = set()
    for t in (lo, hi):
        if not periodic and not edges[0] < t < edges[-1]:
            continue  # at or beyond a bearing edge: the edge itself is the feature's edge
        dist = np.abs(edges - t)
        if periodic:
            dist = np.minimum(dist, 2 * np.pi - dist)
        if dist[0] < 1e-12 or dist[-1] < 1e-12:
            continue  # on θ = 0
        order = [i for i in np.argsort(dist, kind="stable") if 0 < i < n and i not in taken]
        if not order:
            continue
        i = order[0]
        if edges[i - 1] < t < edges[i + 1]:
            edges[i] = t
            taken.add(i)


def _checked_rows(edges, na, width) -> np.ndarray:
    e = np.array(edges, float)
    if e.shape != (na + 1,) or abs(e[0] + 0.5 * width) > 1e-12 * width \
            or abs(e[-1] - 0.5 * width) > 1e-12 * width or np.any(np.diff(e) <= 0):
        raise ValueError(f"y_edges: must be {na + 1} increasing positions from -B/2 to B/2")
    e[0], e[-1] = -0.5 * width, 0.5 * width
    e.setflags(write=False)
    return e


def supply_owner(supply, theta, y, radius, aligned=False) -> np.ndarray:
    """(Nc, Na) index of the supply feature each cell belongs to, −1 for film cells (a later
    feature overrides an earlier one where they overlap). ``aligned``: the grid's edges were
    moved onto the features (align_edges), a hole is then the cells inside its equal-area
    rectangle (exactly the aligned cells), else the cells whose centres lie in the ellipse."""
    owner = np.full((np.size(theta), np.size(y)), -1)
    for k, feature in enumerate(supply):
        owner[_footprint(feature, theta, y, radius, aligned)] = k
    return owner


def _footprint(feature, theta, y, radius, aligned=False) -> np.ndarray:
    """Cells (Nc, Na) whose centres lie inside a supply feature."""
    dth = np.angle(np.exp(1j * (theta - feature.angle)))  # signed distance in angle, (−π, π]
    ds = radius * dth  # circumferential distance along the surface [m]
    dy = y - feature.axial_position
    half_c, half_a = 0.5 * feature.circumferential_size, 0.5 * feature.axial_size
    if aligned:
        half_c, half_a = feature_half_sizes(feature)
        inside = (np.abs(ds)[:, None] <= half_c) & (np.abs(dy)[None, :] <= half_a)
    elif feature.kind == "hole":
        inside = (ds[:, None] / half_c) ** 2 + (dy[None, :] / half_a) ** 2 <= 1.0
    else:
        inside = (np.abs(ds)[:, None] <= half_c) & (np.abs(dy)[None, :] <= half_a)
    if not inside.any():
        # narrower than a cell: take the nearest cell row/column (see module docstring)
        ic = np.abs(ds) <= max(half_c, np.abs(ds).min() + 1e-15)
        ja = np.abs(dy) <= max(half_a, np.abs(dy).min() + 1e-15)
        inside = ic[:, None] & ja[None, :]
    return inside
