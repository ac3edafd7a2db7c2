"""The letter's findings as numbers, from compaction curves and force histograms.

Pure functions of numpy arrays (no daemon, no plotting), so each can be
tested on synthetic curves:

- :func:`spread`: how far a family of curves phi_k(x) lies apart at fixed x
  (max - min across the curves, on a log-spaced grid over their common range);
- :func:`merge_point`: where a family of curves comes together and stays
  together (the viscosity curves of the letter's Fig. 2b/2c, "phi ~ 0.59");
- :func:`collapse`: the spread of phi against that of phi - Delta phi_e at
  fixed T_tilde (Fig. 4a against 4b);
- :func:`force_tail`: the exponential decay rate of P(f/<f>) above the mean
  and the power-law exponent below it (Fig. 3).
"""

from __future__ import annotations

import dataclasses
from typing import Optional, Sequence

import numpy as np

# A curve: (x, y) arrays of the same length, x > 0 where it counts (log grid).
Curve = tuple[np.ndarray, np.ndarray]

GRID_POINTS = 48  # log-spaced abscissae of the common range
MERGE_TOLERANCE = 0.002  # phi: curves closer than this have merged


@dataclasses.dataclass(frozen=True)
class Spread:
    """The spread (max - min across curves) of a family at fixed x."""

    curves: int
    x_min: float  # the common range compared
    x_max: float
    max: float  # the largest spread over the range
    rms: float  # root mean square of the spread over the grid
    x_at_max: float
    grid: np.ndarray = dataclasses.field(repr=False, compare=False)
    values: np.ndarray = dataclasses.field(repr=False, compare=False)  # curves x grid
    spreads: np.ndarray = dataclasses.field(repr=False, compare=False)  # per grid point

    @property
    def valid(self) -> bool:
        return self.curves >= 2 and len(self.grid) >= 2


def common_grid(curves: Sequence[Curve], points: int = GRID_POINTS,
                x_range: Optional[tuple[float, float]] = None) -> np.ndarray:
    """A log-spaced grid over the range every curve covers (x > 0 only),
    optionally narrowed to ``x_range``. Empty when the ranges do not overlap."""
    lows, highs = [], []
    for x, y in curves:
        keep = np.isfinite(x) & np.isfinite(y) & (x > 0)
        if keep.sum() < 2:
            return np.empty(0)
        lows.append(x[keep].min())
        highs.append(x[keep].max())
    if not lows:
        return np.empty(0)
    low, high = max(lows), min(highs)
    if x_range is not None:
        low, high = max(low, x_range[0]), min(high, x_range[1])
    if not (high > low > 0):
        return np.empty(0)
    return np.geomspace(low, high, points)


def on_grid(curve: Curve, grid: np.ndarray) -> np.ndarray:
    """The curve's y at ``grid``, interpolated linearly in log10 x."""
    x, y = curve
    keep = np.isfinite(x) & np.isfinite(y) & (x > 0)
    x, y = x[keep], y[keep]
    order = np.argsort(x)
    return np.interp(np.log10(grid), np.log10(x[order]), y[order])


def spread(curves: Sequence[Curve], points: int = GRID_POINTS,
           x_range: Optional[tuple[float, float]] = None) -> Spread:
    """Max - min of the curves at each abscissa of their common log grid;
    its largest value and its RMS over the grid."""
    grid = common_grid(curves, points, x_range) if len(curves) else np.empty(0)
    if len(curves) < 2 or len(grid) < 2:
        empty = np.empty(0)
        return Spread(len(curves), np.nan, np.nan, np.nan, np.nan, np.nan, grid, empty, empty)
    values = np.vstack([on_grid(c, grid) for c in curves])
    spreads = values.max(axis=0) - values.min(axis=0)
    k = int(np.argmax(spreads))
    return Spread(len(curves), float(grid[0]), float(grid[-1]), float(spreads[k]),
                  float(np.sqrt(np.mean(spreads**2))), float(grid[k]), grid, values, spreads)


@dataclasses.dataclass(frozen=True)
class Merge:
    """Where a family of curves comes within ``tolerance`` and stays there."""

    tolerance: float
    merged: bool  # False: they are still apart at the end of the common range
    x: float  # the first grid abscissa from which the spread stays <= tolerance
    phi: float  # the mean of the curves there (the "merge solid fraction")
    max_spread: float  # the largest spread before the merge (how far apart they were)
    end_spread: float  # the spread at the end of the common range
    always: bool  # merged from the start: they never were apart by more than tolerance


def merge_point(curves: Sequence[Curve], tolerance: float = MERGE_TOLERANCE,
                points: int = GRID_POINTS) -> Merge:
    """The first abscissa after which the spread of the curves stays within
    ``tolerance`` up to the end of their common range, and the mean phi there."""
    s = spread(curves, points)
    if not s.valid:
        return Merge(tolerance, False, np.nan, np.nan, np.nan, np.nan, False)
    apart = np.nonzero(s.spreads > tolerance)[0]
    end = float(s.spreads[-1])
    if len(apart) == 0:
        return Merge(tolerance, True, float(s.grid[0]), float(s.values[:, 0].mean()), float(s.spreads.max()),
                     end, True)
    last = int(apart[-1])
    if last == len(s.grid) - 1:
        return Merge(tolerance, False, np.nan, np.nan, float(s.spreads.max()), end, False)
    k = last + 1
    return Merge(tolerance, True, float(s.grid[k]), float(s.values[:, k].mean()),
                 float(s.spreads[: k].max()), end, False)


@dataclasses.dataclass(frozen=True)
class Collapse:
    """The spread of phi (Fig. 4a) against phi - Delta phi_e (Fig. 4b) at fixed T_tilde."""

    raw: Spread  # phi
    corrected: Spread  # phi - Delta phi_e

    @property
    def rms_ratio(self) -> float:
        """RMS spread of the corrected curves over that of the raw ones (< 1: a better collapse)."""
        return self.corrected.rms / self.raw.rms if self.raw.rms > 0 else np.nan

    @property
    def max_ratio(self) -> float:
        return self.corrected.max / self.raw.max if self.raw.max > 0 else np.nan


def collapse(raw: Sequence[Curve], corrected: Sequence[Curve], points: int = GRID_POINTS) -> Collapse:
    """Both spreads over the same grid: the range common to all the raw curves
    (the corrected ones share their abscissae)."""
    grid = common_grid(raw, points)
    x_range = (float(grid[0]), float(grid[-1])) if len(grid) else None
    return Collapse(spread(raw, points, x_range), spread(corrected, points, x_range))


@dataclasses.dataclass(frozen=True)
class ForceTail:
    """P(f/<f>) ~ exp(-beta f/<f>) above the mean, ~ (f/<f>)^alpha below it."""

    beta: float  # exponential decay rate above the mean
    beta_r_squared: float  # of log P against f/<f>
    alpha: float  # power-law exponent below the mean
    alpha_r_squared: float  # of log P against log f/<f>
    bins_above: int
    bins_below: int


def _line(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Slope and R^2 of a least-squares line."""
    if len(x) < 3:
        return np.nan, np.nan
    slope, intercept = np.polyfit(x, y, 1)
    residual = y - (slope * x + intercept)
    total = np.sum((y - y.mean()) ** 2)
    return float(slope), float(1 - np.sum(residual**2) / total) if total > 0 else np.nan


def force_tail(centers: np.ndarray, density: np.ndarray, counts: Optional[np.ndarray] = None,
               min_count: int = 5, upper_fit_max: float = 4.0, lower_fit_min: float = 0.05) -> ForceTail:
    """Fits the two branches of a normal-force distribution: log P linear in
    f/<f> for 1 <= f/<f> <= ``upper_fit_max`` (the exponential tail,
    beta = -slope), and log P linear in log f/<f> for ``lower_fit_min`` <=
    f/<f> < 1 (the power law, alpha = slope). Bins with fewer than
    ``min_count`` contacts (when counts are given) or P = 0 are left out."""
    centers = np.asarray(centers, dtype=float)
    density = np.asarray(density, dtype=float)[: len(centers)]
    keep = np.isfinite(density) & (density > 0) & (centers > 0)
    if counts is not None:
        keep &= np.asarray(counts)[: len(centers)] >= min_count
    above = keep & (centers >= 1.0) & (centers <= upper_fit_max)
    below = keep & (centers < 1.0) & (centers >= lower_fit_min)
    slope_a, r2_a = _line(centers[above], np.log(density[above]))
    slope_b, r2_b = _line(np.log(centers[below]), np.log(density[below]))
    return ForceTail(-slope_a, r2_a, slope_b, r2_b, int(above.sum()), int(below.sum()))


def relative_spread(values: Sequence[float]) -> float:
    """(max - min) / |mean| of the finite values (NaN with fewer than two)."""
    v = np.asarray([x for x in values if np.isfinite(x)], dtype=float)
    if len(v) < 2 or v.mean() == 0:
        return np.nan
    return float((v.max() - v.min()) / abs(v.mean()))


__all__ = ["Spread", "Merge", "Collapse", "ForceTail", "common_grid", "on_grid", "spread", "merge_point",
           "collapse", "force_tail", "relative_spread", "GRID_POINTS", "MERGE_TOLERANCE"]
