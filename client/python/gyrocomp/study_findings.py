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
  and the power-law exponent below it (Fig. 3; the underflow bin left out).

The rules that score the findings after the loading transient, with seeds as
replicates, each "agree", "disagree" or "cannot tell" with a reason
(:class:`Verdict`): :func:`speed_rule` (F1), :func:`merge_rule` (F2),
:func:`tail_rule` (F3) and :func:`collapse_rule` (F4). Their thresholds are
the module's constants, documented where they are defined.
"""

from __future__ import annotations

import dataclasses
import math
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
               min_count: int = 5, upper_fit_max: float = 4.0, lower_fit_min: float = 0.05,
               edges: Optional[np.ndarray] = None) -> ForceTail:
    """Fits the two branches of a normal-force distribution: log P linear in
    f/<f> for 1 <= f/<f> <= ``upper_fit_max`` (the exponential tail,
    beta = -slope), and log P linear in log f/<f> for ``lower_fit_min`` <=
    f/<f> < 1 (the power law, alpha = slope). Bins with fewer than
    ``min_count`` contacts (when counts are given) or P = 0 are left out.

    With ``edges`` (bins + 1), the underflow bin is left out too: the daemon
    puts every f/<f> at or below its first edge into bin 0, so that bin's
    density is not a density of its own width; every bin whose lower edge is
    at or below ``edges[0]`` is excluded."""
    centers = np.asarray(centers, dtype=float)
    density = np.asarray(density, dtype=float)[: len(centers)]
    keep = np.isfinite(density) & (density > 0) & (centers > 0)
    if counts is not None:
        keep &= np.asarray(counts)[: len(centers)] >= min_count
    if edges is not None:
        edges = np.asarray(edges, dtype=float)
        lower = np.full(len(centers), np.inf)
        n = min(len(centers), len(edges))
        lower[:n] = edges[:n]
        if len(edges):
            keep &= lower > edges[0]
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



# Rules that can fail -------------------------------------------------------------------------------
#
# Each rule scores one of the letter's findings on curves cut to the window after
# the loading transient (t >= fit_start of each run: :func:`after`), with runs
# of the same point and different seeds as replicates (mean and standard error
# across seeds; points with one seed take the pooled seed scatter of the
# replicated points where there are any; with no replicated point the SE is
# unknown, and the rules use the packing-to-packing scatter MERGE_TOLERANCE as
# the noise scale and say so).
# Each returns a :class:`Verdict`: "agree", "disagree" or "cannot tell", a
# one-line reason and the numbers.

AGREE, DISAGREE, CANNOT_TELL = "agree", "disagree", "cannot tell"

# F1: the speed spread over the pressure spread (RMS over the common T_hat grid
# of the seed-mean curves). Agree at or below SPEED_RATIO_AGREE, disagree above
# SPEED_RATIO_DISAGREE (speed then matters about as much as pressure); between:
# cannot tell. Agree also needs the pressure spread resolved (> 2 SE, or >
# MERGE_TOLERANCE with one seed): "pressure matters" is half the finding.
SPEED_RATIO_AGREE = 0.25
SPEED_RATIO_DISAGREE = 0.5
# The creep slope d phi/d ln t ~ n^a: a clearly nonzero exponent (its 95% CI
# excludes 0 and |a| > CREEP_EXPONENT_MAX) disagrees; agree needs |a| <= it
# or a CI that includes 0.
CREEP_EXPONENT_MAX = 0.3
# F2: the letter's merge, and how near a merge phi must lie to it (and to the
# other pressure's).
LETTER_MERGE_PHI = 0.59
MERGE_PHI_TOLERANCE = 0.02
# F3: relative spread of beta and alpha across pressures; agree at or below
# TAIL_SPREAD_AGREE (both), disagree above TAIL_SPREAD_DISAGREE (either, and
# beyond 2 seed SE where known). alpha is near 0, so its spread is taken over
# max(|mean alpha|, ALPHA_SCALE): an absolute spread of 0.15 is 0.3.
TAIL_SPREAD_AGREE = 0.3
TAIL_SPREAD_DISAGREE = 0.5
ALPHA_SCALE = 0.5
TAIL_MIN_BINS = 3  # fitted bins on each side of the mean, in every run
TAIL_MIN_R_SQUARED = 0.8  # mean R^2 of each branch's fits, for agree
# F4: collapse agrees if the RMS spread of phi - Delta phi_e against T_tilde is
# at most COLLAPSE_AGREE x that of phi and at most CONTROL_MARGIN x that of the
# same corrected curves against T_hat, and every curve rises over the window by
# more than the corrected spread (max) and more than the noise. Disagree if the
# corrected spread is resolved and no smaller than that of phi, or than the
# control's (T_hat does at least as well).
COLLAPSE_AGREE = 0.5
CONTROL_MARGIN = 0.7

# Two-sided 97.5% quantiles of Student's t, by degrees of freedom (a 95% CI).
_T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262,
         10: 2.228, 12: 2.179, 15: 2.131, 20: 2.086, 25: 2.060, 30: 2.042, 40: 2.021, 60: 2.000}


def t975(dof: int) -> float:
    """The 97.5% quantile of Student's t (the next smaller tabulated dof; 1.96 beyond 60)."""
    if dof < 1:
        return np.nan
    if dof > 60:
        return 1.96
    return _T975[max(k for k in _T975 if k <= dof)]


@dataclasses.dataclass(frozen=True)
class Verdict:
    """A rule's verdict on one finding: "agree", "disagree" or "cannot tell"."""

    verdict: str
    reason: str  # one line
    values: dict


def after(t: np.ndarray, x: np.ndarray, y: np.ndarray, start: float) -> Curve:
    """The curve (x, y) cut to t >= ``start`` (the scoring window)."""
    t, x, y = (np.asarray(a, dtype=float) for a in (t, x, y))
    keep = np.isfinite(t) & (t >= start)
    return x[keep], y[keep]


@dataclasses.dataclass(frozen=True)
class Levels:
    """Seed-mean curves of several levels (pressures, speeds, ...) on one grid."""

    levels: list  # the level of each row
    grid: np.ndarray
    mean: np.ndarray  # levels x grid
    se: np.ndarray  # levels x grid; NaN where no level has two seeds
    seeds: list  # replicates per level
    dropped: int = 0  # curves left out: fewer than 2 points in the window (a run that ends in the transient)
    pooled: bool = False  # single-seed levels carry the pooled seed scatter of the replicated ones

    @property
    def valid(self) -> bool:
        return len(self.levels) >= 2 and len(self.grid) >= 2

    @property
    def replicated(self) -> bool:
        """The SE is known: some level has at least two seeds (single-seed
        levels then take the pooled scatter of those, see :func:`levels`)."""
        return bool(self.seeds) and max(self.seeds) >= 2

    def spreads(self) -> np.ndarray:
        """max - min across the level means at each grid point."""
        return self.mean.max(axis=0) - self.mean.min(axis=0)

    def spread_se(self) -> np.ndarray:
        """SE of that spread from the seeds: sqrt(se_hi^2 + se_lo^2) of the two
        extreme levels at each grid point (NaN with one seed)."""
        hi, lo = self.mean.argmax(axis=0), self.mean.argmin(axis=0)
        cols = np.arange(len(self.grid))
        return np.sqrt(self.se[hi, cols] ** 2 + self.se[lo, cols] ** 2)

    def rms(self) -> float:
        return float(np.sqrt(np.mean(self.spreads() ** 2))) if self.valid else np.nan

    def rms_se(self) -> float:
        """RMS over the grid of the spread's SE (NaN with one seed)."""
        return float(np.sqrt(np.mean(self.spread_se() ** 2))) if self.valid else np.nan

    def noise(self) -> tuple[float, str]:
        """The noise scale of a spread: 2 x its seed SE (RMS over the grid), or
        MERGE_TOLERANCE with one seed; and words saying which."""
        if self.replicated:
            how = " (pooled seed scatter for the single-seed points)" if self.pooled else ""
            return 2 * self.rms_se(), f"2 seed SE = {2 * self.rms_se():.2g}{how}"
        return MERGE_TOLERANCE, f"one seed: SE unknown, noise taken as {MERGE_TOLERANCE:g}"


def levels(groups: dict, points: int = GRID_POINTS, x_range: Optional[tuple[float, float]] = None) -> Levels:
    """``groups``: level -> list of replicate curves (one per seed). Each level's
    mean and SE across its seeds, on the log grid every curve covers. A level
    with one seed (e.g. a sweep that repeats only the baseline over seeds)
    takes the pooled standard deviation of the replicated levels as its SE
    (sd / sqrt(1)); with no replicated level the SE is NaN (unknown). Curves
    with fewer than two finite points (x > 0) are left out and counted."""
    def usable(c: Curve) -> bool:
        x, y = (np.asarray(a, dtype=float) for a in c)
        return int((np.isfinite(x) & np.isfinite(y) & (x > 0)).sum()) >= 2

    total = sum(len(v) for v in groups.values())
    groups = {k: [c for c in v if usable(c)] for k, v in groups.items()}
    dropped = total - sum(len(v) for v in groups.values())
    keys = sorted(k for k, v in groups.items() if v)
    every = [c for k in keys for c in groups[k]]
    grid = common_grid(every, points, x_range) if every else np.empty(0)
    if len(grid) < 2:
        empty = np.empty((len(keys), 0))
        return Levels(keys, grid, empty, empty, [len(groups[k]) for k in keys], dropped)
    mean, sd, n = [], [], []
    for k in keys:
        ys = np.vstack([on_grid(c, grid) for c in groups[k]])
        mean.append(ys.mean(axis=0))
        sd.append(ys.std(axis=0, ddof=1) if len(ys) > 1 else np.full(len(grid), np.nan))
        n.append(len(ys))
    dof = sum(m - 1 for m in n)
    pooled = (np.sqrt(sum((m - 1) * v**2 for m, v in zip(n, sd) if m > 1) / dof) if dof
              else np.full(len(grid), np.nan))
    se = [v / math.sqrt(m) if m > 1 else pooled for m, v in zip(n, sd)]
    return Levels(keys, grid, np.vstack(mean), np.vstack(se), n, dropped, pooled=bool(dof) and min(n) == 1)


@dataclasses.dataclass(frozen=True)
class PowerLaw:
    """y ~ x^a, fitted to ln y against ln x weighted by each point's SE."""

    exponent: float
    standard_error: float
    ci: tuple[float, float]  # 95%
    points: int
    dropped: int  # points with y <= 0 (no logarithm)
    birge: float  # sqrt(chi^2 / dof): > 1 widens the SE by it


def power_law(x: Sequence[float], y: Sequence[float], se: Sequence[float]) -> PowerLaw:
    """Weighted least squares of ln y = c + a ln x with sigma(ln y) = se / y
    (equal weights where an SE is missing). The SE of a is scaled up by the
    Birge ratio when the points scatter more than their SEs say; the CI uses
    Student's t with n - 2 dof."""
    x, y, se = (np.asarray(a, dtype=float) for a in (x, y, se))
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0)
    positive = ok & (y > 0)
    dropped = int((ok & ~positive).sum())
    x, y, se = x[positive], y[positive], se[positive]
    nan = PowerLaw(np.nan, np.nan, (np.nan, np.nan), len(x), dropped, np.nan)
    if len(x) < 3 or len(np.unique(x)) < 2:
        return nan
    sigma = se / y
    if not np.all(np.isfinite(sigma) & (sigma > 0)):
        sigma = np.ones_like(y)
    w = 1 / sigma**2
    lx, ly = np.log(x), np.log(y)
    a_mat = np.vstack([np.ones_like(lx), lx]).T
    cov = np.linalg.inv(a_mat.T @ (a_mat * w[:, None]))
    coef = cov @ (a_mat.T @ (w * ly))
    dof = len(x) - 2
    chi2 = float(np.sum(w * (ly - a_mat @ coef) ** 2))
    birge = math.sqrt(chi2 / dof) if dof > 0 else np.nan
    se_a = math.sqrt(cov[1, 1]) * max(1.0, birge if np.isfinite(birge) else 1.0)
    half = t975(dof) * se_a
    return PowerLaw(float(coef[1]), se_a, (float(coef[1] - half), float(coef[1] + half)), len(x), dropped, birge)


def _g(v: float, digits: int = 3) -> str:
    return "n/a" if v is None or not np.isfinite(v) else f"{v:.{digits}g}"


def _left_out(dropped: int) -> str:
    return f"; {dropped} run(s) with under 2 samples after fit_start left out" if dropped else ""


def gyration_drive(creep: Optional[dict], upright: Optional[tuple[float, float, float]]) -> dict:
    """The tilt-0 control of F1: ``upright`` = (speed, slope, SE) of the
    creep slope d phi/d ln t of the baseline in an upright mold; it is set
    against the mean slope of the gyrating runs at that speed (their SE:
    the seeds' scatter over sqrt(n), or the fit SE with one run). The
    gyration drives the creep if the gyrating slope is above the upright
    one by more than 2 combined SE."""
    out: dict = {"upright_slope": np.nan, "upright_se": np.nan, "gyrating_slope": np.nan,
                 "gyrating_se": np.nan, "gyration_driven": None}
    if upright is None:
        return out
    speed, slope, err = upright
    out["upright_slope"], out["upright_se"] = float(slope), float(err)
    runs = [(s, e) for s, e in (creep or {}).get(speed, []) if np.isfinite(s)]
    if not runs or not np.isfinite(slope):
        return out
    values = np.array([s for s, _ in runs])
    se = (float(values.std(ddof=1) / math.sqrt(len(values))) if len(values) > 1 else float(runs[0][1]))
    out["gyrating_slope"], out["gyrating_se"] = float(values.mean()), se
    out["gyration_driven"] = bool(values.mean() - slope > 2 * math.hypot(se, err))
    return out


def speed_rule(speeds: dict, pressures: dict, creep: Optional[dict] = None,
               points: int = GRID_POINTS, upright: Optional[tuple[float, float, float]] = None) -> Verdict:
    """F1. ``speeds``: speed (rpm) -> replicate curves (T_hat, phi) after the
    transient, at one pressure; ``pressures``: pressure -> likewise at one speed;
    ``creep``: speed -> list of (slope, standard error) of d phi/d ln t, one a run;
    ``upright``: the tilt-0 control's (speed, creep slope, SE), see :func:`gyration_drive`.

    Agree: speed/pressure RMS spread <= SPEED_RATIO_AGREE, the pressure spread
    above the noise, the creep exponent not clearly nonzero, and (where the
    control ran) the gyration driving the creep: an upright mold that creeps
    as fast makes speed independence trivial. Disagree: the ratio >
    SPEED_RATIO_DISAGREE with the speed spread above the noise, or the creep
    exponent clearly nonzero (95% CI excludes 0 and |a| > CREEP_EXPONENT_MAX).
    Otherwise cannot tell."""
    s, p = levels(speeds, points), levels(pressures, points)
    x_s, y_s, e_s = [], [], []
    for n, values in (creep or {}).items():
        for slope, err in values:
            x_s.append(n), y_s.append(slope), e_s.append(err)
    law = power_law(x_s, y_s, e_s)
    vals = {"speed_spread_rms": s.rms(), "speed_spread_se": s.rms_se(), "pressure_spread_rms": p.rms(),
            "pressure_spread_se": p.rms_se(), "speed_seeds": s.seeds, "pressure_seeds": p.seeds,
            "speeds": s.levels, "pressures": p.levels, "dropped_runs": s.dropped + p.dropped,
            "t_hat_range_speeds": [float(s.grid[0]), float(s.grid[-1])] if s.valid else [np.nan, np.nan],
            "t_hat_range_pressures": [float(p.grid[0]), float(p.grid[-1])] if p.valid else [np.nan, np.nan],
            "creep_exponent": law.exponent, "creep_exponent_se": law.standard_error,
            "creep_exponent_ci": list(law.ci), "creep_points": law.points, "creep_dropped": law.dropped,
            **gyration_drive(creep, upright)}
    if not s.valid or not p.valid:
        return Verdict(CANNOT_TELL, "fewer than two speeds or pressures with a common T_hat range after the "
                       f"transient{_left_out(s.dropped + p.dropped)}", {**vals, "ratio": np.nan})
    ratio = s.rms() / p.rms() if p.rms() > 0 else np.nan
    vals["ratio"] = ratio
    noise_s, said_s = s.noise()
    noise_p, said_p = p.noise()
    clear = (np.isfinite(law.exponent) and not (law.ci[0] <= 0 <= law.ci[1])
             and abs(law.exponent) > CREEP_EXPONENT_MAX)
    creep_words = (f"creep exponent a = {_g(law.exponent)} (95% CI {_g(law.ci[0])} to {_g(law.ci[1])}, "
                   f"{law.points} runs)" if np.isfinite(law.exponent) else
                   f"creep exponent not determined ({law.points} runs with a positive slope)")
    words = (f"speed spread {_g(s.rms())} ({said_s}) / pressure spread {_g(p.rms())} ({said_p}) = "
             f"{_g(ratio)}; {creep_words}{_left_out(s.dropped + p.dropped)}")
    if vals["gyration_driven"] is not None:
        words += (f"; creep slope {_g(vals['gyrating_slope'])} ± {_g(vals['gyrating_se'])} gyrating, "
                  f"{_g(vals['upright_slope'])} ± {_g(vals['upright_se'])} upright (tilt 0)")
    if clear:
        return Verdict(DISAGREE, f"the creep slope depends on speed: {words}", vals)
    if np.isfinite(ratio) and ratio > SPEED_RATIO_DISAGREE and s.rms() > noise_s:
        return Verdict(DISAGREE, f"speed matters about as much as pressure: {words}", vals)
    if not np.isfinite(ratio) or p.rms() <= noise_p:
        return Verdict(CANNOT_TELL, f"the pressure spread is not above the noise: {words}", vals)
    if vals["gyration_driven"] is False:
        return Verdict(CANNOT_TELL, f"an upright mold creeps about as fast, so the gyration does not drive what "
                       f"is compared: {words}", vals)
    if ratio <= SPEED_RATIO_AGREE:
        return Verdict(AGREE, f"speed matters little against pressure: {words}", vals)
    if ratio <= SPEED_RATIO_DISAGREE:
        return Verdict(CANNOT_TELL, f"the ratio lies between {SPEED_RATIO_AGREE:g} and {SPEED_RATIO_DISAGREE:g}: "
                       f"{words}", vals)
    return Verdict(CANNOT_TELL, f"a ratio above {SPEED_RATIO_DISAGREE:g}, but the speed spread is within the noise: "
                   f"{words}", vals)


@dataclasses.dataclass(frozen=True)
class SeedMerge:
    """Where one pressure's viscosity curves come within 2 seed SE (or the
    tolerance with one seed) and stay there, after the transient."""

    merged: bool
    always: bool  # together over the whole window
    x: float  # T_hat of the merge
    phi: float  # the mean of the curves there; NaN unless merged
    start_phi: float  # the mean at the start of the window
    reached: float  # the highest seed-mean phi over the window
    max_spread: float
    end_spread: float
    replicated: bool  # the SE is the seeds'; False: MERGE_TOLERANCE


def seed_merge(groups: dict, points: int = GRID_POINTS, tolerance: float = MERGE_TOLERANCE) -> SeedMerge:
    """``groups``: viscosity -> replicate curves (T_hat, phi) of one pressure;
    ``tolerance`` stands in for 2 SE where no level has two seeds."""
    lv = levels(groups, points)
    if not lv.valid:
        return SeedMerge(False, False, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, lv.replicated)
    spreads = lv.spreads()
    limit = 2 * lv.spread_se() if lv.replicated else np.full(len(lv.grid), tolerance)
    apart = np.nonzero(spreads > limit)[0]
    common = dict(start_phi=float(lv.mean[:, 0].mean()), reached=float(lv.mean.max()),
                  max_spread=float(spreads.max()), end_spread=float(spreads[-1]), replicated=lv.replicated)
    if len(apart) == 0:
        return SeedMerge(True, True, float(lv.grid[0]), float(lv.mean[:, 0].mean()), **common)
    last = int(apart[-1])
    if last == len(lv.grid) - 1:
        return SeedMerge(False, False, np.nan, np.nan, **common)
    return SeedMerge(True, False, float(lv.grid[last + 1]), float(lv.mean[:, last + 1].mean()), **common)


def merge_rule(whole: dict, core: Optional[dict] = None, points: int = GRID_POINTS,
               tolerance: float = MERGE_TOLERANCE) -> Verdict:
    """F2. ``whole``: pressure -> {viscosity -> replicate curves (T_hat, phi)};
    ``core`` likewise with phi of the core (reported beside; the verdict is the
    whole specimen's, as the letter's).

    Per pressure: merged within MERGE_PHI_TOLERANCE of 0.59 agrees; merged
    further from it disagrees; apart to the end of runs that reach 0.59
    disagrees; apart in runs that end below 0.59 cannot tell; together over a
    whole window that starts below 0.59 - MERGE_PHI_TOLERANCE disagrees (the
    letter has them apart there), otherwise cannot tell. All pressures agree and
    their merge phis lie within MERGE_PHI_TOLERANCE of each other: agree; any
    disagrees (or the merges differ): disagree; else cannot tell."""
    merges = {p: seed_merge(g, points, tolerance) for p, g in whole.items()}
    cores = {p: seed_merge(g, points, tolerance) for p, g in (core or {}).items()}
    vals = {"whole": {f"{p:g}kPa": dataclasses.asdict(m) for p, m in merges.items()},
            "core": {f"{p:g}kPa": dataclasses.asdict(m) for p, m in cores.items()}}
    if not merges or not any(np.isfinite(m.reached) for m in merges.values()):
        return Verdict(CANNOT_TELL, "no viscosity family with a common T_hat range after the transient", vals)
    parts, per = [], {}
    for p, m in sorted(merges.items()):
        c = cores.get(p)
        core_words = ("" if c is None else f", core merges at {_g(c.phi, 4)}" if c.merged and not c.always
                      else f", core reaches {_g(c.reached, 4)}")
        noise = "2 seed SE" if m.replicated else f"{tolerance:g} (one seed: SE unknown)"
        if m.merged and not m.always:
            per[p] = AGREE if abs(m.phi - LETTER_MERGE_PHI) <= MERGE_PHI_TOLERANCE else DISAGREE
            parts.append(f"{p:g} kPa merges within {noise} at phi {_g(m.phi, 4)}{core_words}")
        elif m.always:
            per[p] = DISAGREE if m.start_phi < LETTER_MERGE_PHI - MERGE_PHI_TOLERANCE else CANNOT_TELL
            parts.append(f"{p:g} kPa together within {noise} over the whole window from phi {_g(m.start_phi, 4)}"
                         f"{core_words}")
        elif np.isfinite(m.reached):
            per[p] = DISAGREE if m.reached >= LETTER_MERGE_PHI else CANNOT_TELL
            parts.append(f"{p:g} kPa still apart by {_g(m.end_spread, 2)} (> {noise}) at the end, highest phi "
                         f"{_g(m.reached, 4)}{core_words}")
        else:
            per[p] = CANNOT_TELL
            parts.append(f"{p:g} kPa: no common range")
    vals["per_pressure"] = {f"{p:g}kPa": v for p, v in per.items()}
    words = "; ".join(parts)
    real = [m.phi for m in merges.values() if m.merged and not m.always]
    if DISAGREE in per.values():
        return Verdict(DISAGREE, f"the merge is not where the letter has it: {words}", vals)
    if real and max(real) - min(real) > MERGE_PHI_TOLERANCE:
        return Verdict(DISAGREE, f"the pressures merge at different phi: {words}", vals)
    if all(v == AGREE for v in per.values()):
        return Verdict(AGREE, f"merge near {LETTER_MERGE_PHI}: {words}", vals)
    if max(m.reached for m in merges.values() if np.isfinite(m.reached)) < LETTER_MERGE_PHI:
        return Verdict(CANNOT_TELL, f"the runs end below the letter's {LETTER_MERGE_PHI}: {words}", vals)
    return Verdict(CANNOT_TELL, words, vals)


def tail_rule(by_pressure: dict) -> Verdict:
    """F3. ``by_pressure``: pressure -> list of :class:`ForceTail`, one a run
    (each already the mean over that run's histograms after the transient, or
    its last one). Cannot tell with fewer than two pressures or fewer than
    TAIL_MIN_BINS fitted bins on either side in any run. Agree: the relative
    spread across pressures of the seed-mean beta and alpha both <=
    TAIL_SPREAD_AGREE and both branches fit with a mean R^2 >=
    TAIL_MIN_R_SQUARED. Disagree: either > TAIL_SPREAD_DISAGREE and (with seeds)
    the extremes more than 2 SE apart. Otherwise cannot tell."""
    keys = sorted(p for p, v in by_pressure.items() if v)
    tails = [t for p in keys for t in by_pressure[p]]
    vals: dict = {"pressures": keys}
    if len(keys) < 2:
        return Verdict(CANNOT_TELL, "fewer than two pressures with force histograms after the transient", vals)
    few = min(min(t.bins_above, t.bins_below) for t in tails)
    vals["fewest_bins"] = few
    if few < TAIL_MIN_BINS or not all(np.isfinite(t.beta) and np.isfinite(t.alpha) for t in tails):
        return Verdict(CANNOT_TELL, f"too few bins to fit both branches (fewest {few} < {TAIL_MIN_BINS})", vals)

    def stats(name: str) -> tuple[np.ndarray, np.ndarray]:
        """Seed means and SEs; single-seed pressures take the pooled sd of the replicated ones."""
        m, sd, n = [], [], []
        for p in keys:
            v = np.asarray([getattr(t, name) for t in by_pressure[p]], dtype=float)
            m.append(v.mean())
            sd.append(v.std(ddof=1) if len(v) > 1 else np.nan)
            n.append(len(v))
        dof = sum(k - 1 for k in n)
        pooled = math.sqrt(sum((k - 1) * v**2 for k, v in zip(n, sd) if k > 1) / dof) if dof else np.nan
        return np.asarray(m), np.asarray([v / math.sqrt(k) if k > 1 else pooled for k, v in zip(n, sd)])

    beta, beta_se = stats("beta")
    alpha, alpha_se = stats("alpha")
    spread_b = float((beta.max() - beta.min()) / abs(beta.mean())) if beta.mean() != 0 else np.nan
    spread_a = float((alpha.max() - alpha.min()) / max(abs(alpha.mean()), ALPHA_SCALE))
    r2_b = float(np.mean([t.beta_r_squared for t in tails]))
    r2_a = float(np.mean([t.alpha_r_squared for t in tails]))
    replicated = max(len(by_pressure[p]) for p in keys) >= 2

    def resolved(m: np.ndarray, e: np.ndarray) -> bool:
        if not replicated:
            return True
        hi, lo = int(m.argmax()), int(m.argmin())
        return bool(m[hi] - m[lo] > 2 * math.hypot(e[hi], e[lo]))

    vals.update({"beta": beta.tolist(), "beta_se": beta_se.tolist(), "alpha": alpha.tolist(),
                 "alpha_se": alpha_se.tolist(), "beta_relative_spread": spread_b,
                 "alpha_relative_spread": spread_a, "beta_r_squared": r2_b, "alpha_r_squared": r2_a,
                 "seeds": [len(by_pressure[p]) for p in keys]})
    words = (f"beta {', '.join(_g(b) for b in beta)} (spread {_g(spread_b, 2)}, R^2 {_g(r2_b, 3)}), alpha "
             f"{', '.join(_g(a) for a in alpha)} (spread {_g(spread_a, 2)}, R^2 {_g(r2_a, 3)}) at "
             f"{', '.join(f'{p:g}' for p in keys)} kPa" + ("" if replicated else "; one seed: SE unknown"))
    if ((spread_b > TAIL_SPREAD_DISAGREE and resolved(beta, beta_se))
            or (spread_a > TAIL_SPREAD_DISAGREE and resolved(alpha, alpha_se))):
        return Verdict(DISAGREE, f"the force statistics change with pressure: {words}", vals)
    if spread_b <= TAIL_SPREAD_AGREE and spread_a <= TAIL_SPREAD_AGREE:
        if r2_b >= TAIL_MIN_R_SQUARED and r2_a >= TAIL_MIN_R_SQUARED:
            return Verdict(AGREE, f"both branches much the same at every pressure: {words}", vals)
        return Verdict(CANNOT_TELL, f"similar, but the fits are poor (R^2 < {TAIL_MIN_R_SQUARED:g}): {words}", vals)
    return Verdict(CANNOT_TELL, f"spreads between {TAIL_SPREAD_AGREE:g} and {TAIL_SPREAD_DISAGREE:g}, or within "
                   f"the seed SE: {words}", vals)


def collapse_rule(raw: dict, corrected: dict, control: dict, points: int = GRID_POINTS) -> Verdict:
    """F4. Each: pressure -> replicate curves after the transient: ``raw`` phi
    against T_tilde, ``corrected`` phi - Delta phi_e against T_tilde, ``control``
    phi - Delta phi_e against T_hat. A flat plateau (curves that do not change
    over the window) collapses under any scaling, so it must not agree: agree
    needs every corrected curve to rise over the window by more than the
    corrected spread and the noise, and the collapse to beat the control by
    CONTROL_MARGIN, as well as corrected RMS <= COLLAPSE_AGREE x raw RMS.
    Disagree: the corrected spread is above the noise and at least the raw
    spread or at least the control's. Otherwise cannot tell."""
    r = levels(raw, points)
    x_range = (float(r.grid[0]), float(r.grid[-1])) if r.valid else None
    c = levels(corrected, points, x_range)
    k = levels(control, points)
    vals: dict = {"t_tilde_range": list(x_range) if x_range else [np.nan, np.nan],
                  "t_hat_range": [float(k.grid[0]), float(k.grid[-1])] if k.valid else [np.nan, np.nan],
                  "pressures": r.levels, "dropped_runs": r.dropped}
    if not (r.valid and c.valid and k.valid):
        return Verdict(CANNOT_TELL, f"fewer than two pressures with a common range after the transient"
                       f"{_left_out(r.dropped)}", vals)
    raw_rms, cor_rms, con_rms = r.rms(), c.rms(), k.rms()
    cor_max = float(c.spreads().max())
    rises = c.mean[:, -1] - c.mean[:, 0]
    noise, said = c.noise()
    ratio = cor_rms / raw_rms if raw_rms > 0 else np.nan
    control_ratio = cor_rms / con_rms if con_rms > 0 else np.nan
    vals.update({"raw_rms": raw_rms, "corrected_rms": cor_rms, "corrected_max": cor_max, "control_rms": con_rms,
                 "ratio": ratio, "control_ratio": control_ratio, "rises": rises.tolist(), "noise": noise,
                 "seeds": c.seeds})
    words = (f"RMS spread phi {_g(raw_rms, 2)}, phi - Delta phi_e {_g(cor_rms, 2)} (ratio {_g(ratio, 2)}), control "
             f"against T_hat {_g(con_rms, 2)} (ratio {_g(control_ratio, 2)}); smallest rise over the window "
             f"{_g(float(rises.min()), 2)} against max spread {_g(cor_max, 2)}; {said}{_left_out(r.dropped)}")
    rising = bool(np.all(rises > cor_max) and np.all(rises > noise))
    worse_raw = bool(np.isfinite(ratio) and ratio >= 1)
    worse_control = bool(rising and np.isfinite(control_ratio) and control_ratio >= 1)
    if cor_rms > noise and (worse_raw or worse_control):
        return Verdict(DISAGREE, "phi - Delta phi_e is no better collapsed against T_tilde than "
                       + ("phi" if worse_raw else "against T_hat") + f": {words}", vals)
    if not rising:
        return Verdict(CANNOT_TELL, f"the curves hardly change over the window (a plateau collapses under any "
                       f"scaling): {words}", vals)
    if (np.isfinite(ratio) and ratio <= COLLAPSE_AGREE
            and np.isfinite(control_ratio) and control_ratio <= CONTROL_MARGIN):
        return Verdict(AGREE, f"collapse against T_tilde, better than against T_hat: {words}", vals)
    return Verdict(CANNOT_TELL, f"partial collapse, or not better than the control by the margin: {words}", vals)


__all__ = ["Spread", "Merge", "Collapse", "ForceTail", "common_grid", "on_grid", "spread", "merge_point",
           "collapse", "force_tail", "relative_spread", "GRID_POINTS", "MERGE_TOLERANCE", "Verdict", "Levels",
           "PowerLaw", "SeedMerge", "after", "levels", "power_law", "seed_merge", "speed_rule", "merge_rule",
           "tail_rule", "collapse_rule", "t975", "AGREE", "DISAGREE", "CANNOT_TELL"]
