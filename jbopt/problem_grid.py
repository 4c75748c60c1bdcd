"""The film grid of a problem file ([grid], [grid.refine], [grid.refine_axial]): frozen
dataclasses with their schema (jbopt.schema), re-exported by jbopt.problem.

Counts are cells (ints); angles in rad from the load direction, positive in the direction of
rotation (docs/conventions.md); sizes are ratios. The mesh they describe is built by
jbopt.grid.FilmGrid; the automatic grid is chosen by jbopt.auto_grid.
"""
from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import ClassVar

from jbopt.grid import GRID_LIMITS, grid_size_error
from jbopt.schema import ProblemError, Range, check_fields, check_instance, key

__all__ = ["Grid", "GridRefine", "GridRefineAxial"]

#: the largest coarsest/finest cell size ratio of a graded window in θ or y
MAX_SIZE_RATIO = 100.0


@dataclass(frozen=True)
class GridRefine:
    """A refined window of the film grid in θ (jbopt.grid.graded_edges): the finest cells within
    ``half_width`` of ``centre``, growing by at most ``growth`` per cell outside it up to
    ``size_ratio`` times the finest size; the ring count stays [grid] circumferential."""

    half_width: float = key("angle", "half-width of the refined window", range=Range(
        "an angle", lo=0.0, hi=math.pi, lo_open=True, hi_open=True), example='"30 deg"')
    size_ratio: float = key("dimensionless", "coarsest / finest cell size (1: uniform)",
                            range=Range("a size ratio", lo=1.0, hi=MAX_SIZE_RATIO))
    centre: float = key("angle", "centre of the refined window, from the load direction", 0.0,
                        range=Range("an angle (any real)"))
    growth: float = key("dimensionless", "largest size ratio of neighbouring cells outside the "
                        "window", 1.2, range=Range("a growth factor", lo=1.0, hi=2.0,
                                                   lo_open=True))
    _section: ClassVar[str] = "grid.refine"

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class GridRefineAxial:
    """Rows graded towards both bearing edges (jbopt.grid.graded_rows), where the axial pressure
    gradient is steepest: the edge rows are the finest, each row towards the mid-plane is at most
    ``growth`` times its outer neighbour, up to ``size_ratio`` times the edge rows; the row count
    stays [grid] axial."""

    size_ratio: float = key("dimensionless", "largest / edge row size (1: uniform)",
                            range=Range("a size ratio", lo=1.0, hi=MAX_SIZE_RATIO))
    growth: float = key("dimensionless", "largest size ratio of neighbouring rows", 1.5,
                        range=Range("a growth factor", lo=1.0, hi=2.0, lo_open=True))
    _section: ClassVar[str] = "grid.refine_axial"

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class Grid:
    """Film grid: ``circumferential`` × ``axial`` cells (see docs/conventions.md); the accepted
    sizes are :data:`jbopt.grid.GRID_LIMITS`, checked by :func:`jbopt.grid.grid_size_error`.
    ``refine`` (optional): a graded grid in θ (:class:`GridRefine`); ``refine_axial``
    (optional): rows graded towards the edges (:class:`GridRefineAxial`); None: uniform.
    ``align_supply``: the cell edges nearest to each supply feature's edges are moved onto them
    (jbopt.grid.align_edges), so the feature is represented at its true size. ``auto``: the grid
    is chosen by :func:`jbopt.auto_grid` from the problem's physics (a problem without [grid]
    gets it); a Problem re-chooses it whenever it is built, so ``Grid(auto=True)`` needs no
    counts and the chosen grid is ``problem.grid`` (with ``auto`` True)."""

    circumferential: int | None = key("int", "cells around the circumference", None,
                                      limits=GRID_LIMITS["circumferential"])
    axial: int | None = key("int", "cells across the width", None, limits=GRID_LIMITS["axial"])
    refine: GridRefine | None = key("table", "a refined window in θ ([grid.refine])", None,
                                    item=GridRefine)
    refine_axial: GridRefineAxial | None = key(
        "table", "rows graded towards the edges ([grid.refine_axial])", None,
        item=GridRefineAxial)
    align_supply: bool = key("bool", "move the nearest cell edges onto the supply features' "
                             "edges", False)
    auto: bool = key("bool", "the grid is chosen from the bearing's physics (jbopt.auto_grid); "
                     "the other keys are then not given", False)
    _section: ClassVar[str] = "grid"

    def __post_init__(self):
        for name in ("align_supply", "auto"):
            if not isinstance(getattr(self, name), bool):
                raise ProblemError(f"grid.{name}", getattr(self, name),
                                   "must be true or false (a TOML boolean)")
        for name in GRID_LIMITS:
            value = getattr(self, name)
            if value is None:
                if self.auto:
                    continue
                raise ProblemError(f"grid.{name}", None, "required (an integer number of cells) "
                                   "unless the grid is automatic ([grid] auto = true, or no "
                                   "[grid] table)", missing=True)
            why = grid_size_error(name, value)
            if why:
                raise ProblemError(f"grid.{name}", value, why)
            object.__setattr__(self, name, int(value))
        if self.refine is not None:
            check_instance("grid.refine", self.refine, GridRefine, "a GridRefine")
        if self.refine_axial is not None:
            check_instance("grid.refine_axial", self.refine_axial, GridRefineAxial,
                           "a GridRefineAxial")
        check_fields(self)

    @property
    def graded(self) -> bool:
        """Graded in θ ([grid.refine] with a size ratio above 1)."""
        return self.refine is not None and self.refine.size_ratio > 1.0

    @property
    def graded_axial(self) -> bool:
        """Graded in y ([grid.refine_axial] with a size ratio above 1)."""
        return self.refine_axial is not None and self.refine_axial.size_ratio > 1.0

    @property
    def shape(self) -> tuple[int, int]:
        """(circumferential, axial)."""
        return (self.circumferential, self.axial)

    def refined(self, theta: float = 2, y: float = 2) -> "Grid":
        """This grid with ``theta`` times the rings and ``y`` times the rows (rounded to the
        nearest integer, at least the limits' minimum), every grading and the supply alignment
        kept: the refinement step of a convergence study in θ alone (y=1), y alone (theta=1) or
        both. The graded windows stay where they are, so each of their cells is split about
        evenly. An automatic grid refines into an explicit one (``auto`` False)."""
        if self.circumferential is None:
            raise ValueError("Grid.refined: an unresolved automatic grid has no counts; refine "
                             "problem.grid (resolved when the Problem is built)")
        for name, f in (("theta", theta), ("y", y)):
            if isinstance(f, bool) or not isinstance(f, numbers.Real) or not 0 < f < 1e3:
                raise ValueError(f"Grid.refined: {name} = {f!r}: must be a positive factor")
        lo_c, lo_a = GRID_LIMITS["circumferential"][0], GRID_LIMITS["axial"][0]
        nc = max(lo_c, int(round(self.circumferential * theta)))
        na = max(lo_a, int(round(self.axial * y)))
        return dataclasses.replace(self, circumferential=nc, axial=na, auto=False)

    def __str__(self) -> str:
        if self.circumferential is None:
            return "automatic grid (unresolved)"
        parts = [f"{self.circumferential}x{self.axial}"]
        if self.graded:
            r = self.refine
            parts.append(f"graded in θ (±{math.degrees(r.half_width):.3g} deg about "
                         f"{math.degrees(r.centre):.3g} deg, ratio {r.size_ratio:.3g})")
        if self.graded_axial:
            parts.append(f"graded in y (ratio {self.refine_axial.size_ratio:.3g})")
        if self.align_supply:
            parts.append("supply-aligned")
        if self.auto:
            parts.append("automatic")
        return ", ".join(parts)
