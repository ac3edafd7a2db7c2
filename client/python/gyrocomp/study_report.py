"""The report of a study: the letter's Figures 2-5 as PNG files, the four
findings as numbers, and ``summary.md`` with a table of runs and their fits.

:func:`write_report` takes the manifest and the runs (``gyrocomp.study``)
and writes into a folder:

- ``fig2a_speeds.png``, ``fig2b_viscosities_100kPa.png``,
  ``fig2c_viscosities_600kPa.png``, ``fig2d_pressures.png``: phi against T_hat;
- ``fig3_force_histograms.png``: P(f/<f>) at the end of every run, a panel per group;
- ``fig4a_phi_T_tilde.png``, ``fig4b_visco_plastic_T_tilde.png``: phi and
  phi - Delta phi_e against T_tilde, every run, coloured by pressure;
- ``fig5_elastic_compaction.png``: Delta phi_e against delta_n / r (HCP cell);
- ``summary.md`` and ``findings.json``.
"""

from __future__ import annotations

import dataclasses
import datetime
import json
import math
import os
import textwrap
from typing import Any, Callable, Mapping, Optional, Sequence

import numpy as np

from gyrocomp import plot
from gyrocomp import study_findings as sf
from gyrocomp.fits import TITLES
from gyrocomp.result import Result
from gyrocomp.study import control_groups, Manifest, StudyRun

import matplotlib  # noqa: E402  (gyrocomp.plot selected the Agg backend)

# The letter's statements the findings are compared with.
HCP_PHI = math.pi / (3 * math.sqrt(2))
LETTER_YOUNGS_MODULUS = 30e9  # Pa, unsoftened

SYMBOLS = {"pressure_kpa": (r"$\sigma_n$", "kPa"), "speed_rpm": ("$n$", "rpm"), "viscosity_cp": (r"$\eta_f$", "cP")}
NAMES = {"pressure_kpa": "pressure", "speed_rpm": "gyration speed", "viscosity_cp": "fluid viscosity"}


# Physics of Fig. 5 (docs/physics.md section 7), closed form -------------------------------------------

def hcp_delta_phi(overlap_ratio: np.ndarray | float) -> np.ndarray | float:
    """Delta phi_e of an HCP cell whose 12 contacts per sphere all overlap by
    delta_n = overlap_ratio x r: the cell shrinks by (1 - delta_n / 2r)^3 and
    each sphere loses 6 lens volumes pi delta^2 (6 r - delta) / 12."""
    x = np.asarray(overlap_ratio, dtype=float)
    lens = math.pi * x**2 * (6 - x) / 12  # / r^3
    phi = HCP_PHI * (1 - 6 * lens / (4 * math.pi / 3)) / (1 - x / 2) ** 3
    return phi - HCP_PHI


def hertz_overlap_ratio(pressure_pa: float, youngs_modulus: float, poisson: float = 0.2,
                        diameter: float = 2e-3) -> float:
    """delta_n / r of equal spheres in a close-packed cell under sigma_n:
    0.25 sigma_n pi d^2 = (4/3) E* sqrt(R*) delta^1.5, R* = d / 4."""
    force = 0.25 * pressure_pa * math.pi * diameter**2
    e_star = youngs_modulus / (2 * (1 - poisson**2))
    k_n = 4 / 3 * e_star * math.sqrt(diameter / 4)
    return (force / k_n) ** (2 / 3) / (diameter / 2)


# The runs of each figure --------------------------------------------------------------------------

@dataclasses.dataclass
class Panel:
    """A family of runs that one figure (or panel) shows."""

    key: str  # e.g. "2b"
    file: str
    title: str
    varies: str  # the spec parameter that varies between its curves
    runs: list[StudyRun]
    fixed: dict[str, float]


def _key(run: StudyRun) -> tuple[float, float, float]:
    return (run.parameter("pressure_kpa") or 0.0, run.parameter("speed_rpm") or 0.0,
            run.parameter("viscosity_cp") or 0.0)


def panels(runs: Sequence[StudyRun]) -> list[Panel]:
    """Fig. 2(a)-(d): the speeds, the viscosities at each pressure, the pressures."""
    ok = [r for r in runs if r.ok]
    out = []
    speeds = sorted((r for r in ok if r.group == "speeds"), key=lambda r: _key(r)[1])
    out.append(Panel("2a", "fig2a_speeds.png", "Fig. 2(a): gyration speed", "speed_rpm", speeds,
                     _fixed(speeds, ("pressure_kpa", "viscosity_cp"))))
    viscous = [r for r in ok if r.group == "viscosities"]
    for letter, pressure in zip("bcefgh", sorted({_key(r)[0] for r in viscous})):
        family = sorted((r for r in viscous if _key(r)[0] == pressure), key=lambda r: _key(r)[2])
        out.append(Panel(f"2{letter}", f"fig2{letter}_viscosities_{pressure:g}kPa.png",
                         f"Fig. 2({letter}): fluid viscosity", "viscosity_cp", family,
                         _fixed(family, ("pressure_kpa", "speed_rpm"))))
    pressures = sorted((r for r in ok if r.group == "pressures"), key=lambda r: _key(r)[0])
    out.append(Panel("2d", "fig2d_pressures.png", "Fig. 2(d): pressure", "pressure_kpa", pressures,
                     _fixed(pressures, ("speed_rpm", "viscosity_cp"))))
    return out


def _fixed(runs: Sequence[StudyRun], names: Sequence[str]) -> dict[str, float]:
    return {n: runs[0].parameter(n) for n in names} if runs else {}  # type: ignore[misc]


def unique_runs(runs: Sequence[StudyRun]) -> list[StudyRun]:
    """The succeeded runs with distinct (pressure, speed, viscosity), first of each."""
    seen: dict[tuple[float, float, float], StudyRun] = {}
    for run in runs:
        if run.ok and _key(run) not in seen:
            seen[_key(run)] = run
    return list(seen.values())


def repeats(runs: Sequence[StudyRun]) -> list[tuple[tuple[float, float, float], int, float]]:
    """Points that several groups ran (the same spec and seed): (point, how
    many, the largest |phi difference| between them over their samples).
    Runs of another seed are other packings, not repeats."""
    by_point: dict[tuple[tuple[float, float, float], float], list[StudyRun]] = {}
    for run in runs:
        if run.ok:
            by_point.setdefault((_key(run), run.parameter("seed") or 1), []).append(run)
    out = []
    for (point, _), same in by_point.items():
        if len(same) > 1:
            n = min(len(r.result.phi) for r in same)  # type: ignore[union-attr]
            phis = np.vstack([r.result.phi[:n] for r in same])  # type: ignore[union-attr]
            out.append((point, len(same), float((phis.max(axis=0) - phis.min(axis=0)).max()) if n else 0.0))
    return out


# Figures --------------------------------------------------------------------------------------------

def _value(name: str, value: Optional[float]) -> str:
    symbol, unit = SYMBOLS[name]
    return f"{symbol} = {value:g} {unit}" if value is not None else f"{symbol} = ?"


def _colours(count: int, cmap: str = "viridis") -> list:
    mapping = matplotlib.colormaps[cmap]
    return [mapping(0.05 + 0.85 * k / max(count - 1, 1)) for k in range(count)]


def caption(manifest: Manifest, runs: Sequence[StudyRun]) -> str:
    """What every figure states: its size, the simulated stiffness, the seeds
    it shows and the scoring window of the findings."""
    shown = [r for r in runs if r.ok]
    first = shown[0].result if shown else None
    size = f"size {manifest.size}"
    if first is not None:
        size += (f": {first.particle_count} spheres, {first.mold_diameter * 1e3:g} mm mold "
                 f"({first.mold_diameter / 2e-3 if first.mold_diameter else 0:.0f} d)")
    moduli = sorted({r.result.youngs_modulus for r in shown})  # type: ignore[union-attr]
    stiffness = ("E = " + " and ".join(f"{e / 1e9:g}" for e in moduli) + " GPa (the letter: 30)") if moduli else ""
    seeds = sorted({int(_seed(r)) for r in shown})
    bands = any(n > 1 for n in _seed_counts(shown).values())
    seed_words = (f"seeds {', '.join(map(str, seeds))}" if seeds else "no runs") + (
        " (band: mean ± SE of the seeds)" if bands else "")
    starts = [_start(r) for r in shown]
    window = f"scored on t >= fit_start = {_span(starts)} (after the loading)" if starts else ""
    return "; ".join(w for w in (f"study {manifest.study}, {size}", stiffness, seed_words, window) if w)


def _footnote(figure: Any, manifest: Manifest, runs: Sequence[StudyRun] = ()) -> None:
    # A figure-level label, so the constrained layout leaves room for it under the axes.
    width = int(figure.get_figwidth() * 17)  # characters a line at 7 pt
    figure.supxlabel(textwrap.fill(caption(manifest, runs), width), fontsize=7, color="0.35", x=0.995,
                     ha="right", multialignment="right")


def _seed_counts(runs: Sequence[StudyRun]) -> dict[tuple[float, float, float], int]:
    counts: dict[tuple[float, float, float], set[float]] = {}
    for run in runs:
        counts.setdefault(_key(run), set()).add(_seed(run))
    return {k: len(v) for k, v in counts.items()}


def _seed_band(runs: Sequence[StudyRun], attribute: str, y: Callable[[Result], np.ndarray]
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The seeds of one point on the first one's abscissae: x, the mean and
    its standard error (the seeds' scatter over sqrt(n)); log-x interpolation
    where a seed's samples sit elsewhere."""
    xs = np.asarray(getattr(runs[0].result, attribute), dtype=float)
    keep = xs > 0
    xs = xs[keep]
    rows = []
    for run in runs:
        x = np.asarray(getattr(run.result, attribute), dtype=float)
        v = np.asarray(y(run.result), dtype=float)  # type: ignore[arg-type]
        good = (x > 0) & np.isfinite(v)
        rows.append(np.interp(np.log(xs), np.log(x[good]), v[good], left=np.nan, right=np.nan))
    stack = np.vstack(rows)
    mean = np.nanmean(stack, axis=0)
    se = np.nanstd(stack, axis=0, ddof=1) / np.sqrt(np.sum(np.isfinite(stack), axis=0))
    return xs, mean, se


def _draw_curves(axes: Any, runs: Sequence[StudyRun], attribute: str, y: Callable[[Result], np.ndarray],
                 label: Callable[[StudyRun], str], colour: Callable[[StudyRun], Any],
                 style_key: Callable[[StudyRun], int], legend_key: Optional[Callable[[StudyRun], str]]) -> list[float]:
    """One curve per point (a point on several seeds: their mean and a band
    of its SE); returns the abscissae drawn."""
    shown: list[float] = []
    labelled: set[str] = set()
    by_point: dict[tuple[float, float, float], list[StudyRun]] = {}
    for run in runs:
        by_point.setdefault(_key(run), []).append(run)
    for same in by_point.values():
        run = same[0]
        if len(same) > 1:
            xs, ys, se = _seed_band(same, attribute, y)
            axes.fill_between(xs, ys - se, ys + se, color=colour(run), alpha=0.3, linewidth=0)
        else:
            xs, ys = plot._positive(getattr(run.result, attribute), y(run.result))  # type: ignore[arg-type]
        shown.extend(xs)
        name = label(run) + (f" (mean ± SE, {len(same)} seeds)" if len(same) > 1 and not legend_key else "")
        group_label = legend_key(run) if legend_key else name
        style = plot._style(style_key(run), len(xs))
        style["markerfacecolor"] = "none"
        axes.plot(xs, ys, color=colour(run), label=None if group_label in labelled else group_label, **style)
        labelled.add(group_label)
    return shown


def _curve_figure(path: str, manifest: Manifest, runs: Sequence[StudyRun], x: str,
                  y: Callable[[Result], np.ndarray], ylabel: str, title: str, legend_title: str,
                  label: Callable[[StudyRun], str], colour: Callable[[StudyRun], Any],
                  style_key: Callable[[StudyRun], int], legend_key: Optional[Callable[[StudyRun], str]] = None,
                  core: Optional[Callable[[Result], np.ndarray]] = None) -> str:
    """The curves of ``y``; with ``core``, a second panel beside it with the
    core region's curves (the wall layers dominate a specimen of 10-20 d)."""
    attribute, xlabel = plot.X_AXES[x]
    with matplotlib.rc_context(plot.STYLE):
        figure = plot._figure(12.4 if core else 7.4, 5.0)
        panels_ = [(y, ylabel, "whole specimen")] + ([(core, "core solid fraction (2 d from the walls)",
                                                       "core region")] if core else [])
        axes_list = figure.subplots(1, len(panels_), squeeze=False, sharex=True).ravel()
        for k, (axes, (values, name, where)) in enumerate(zip(axes_list, panels_)):
            shown = _draw_curves(axes, runs, attribute, values, label, colour, style_key, legend_key)
            axes.set_xscale("log")
            if shown:
                plot._log_axis(axes.xaxis, shown)
            axes.set_xlabel(xlabel)
            axes.set_ylabel(name)
            if core:
                axes.set_title(where, fontsize=11)
            if not runs:
                axes.text(0.5, 0.5, "no succeeded runs", transform=axes.transAxes, ha="center")
            elif k == 0:
                axes.legend(title=legend_title, loc="upper left")
        if core:
            figure.suptitle(title)
        else:
            axes_list[0].set_title(title)
        _footnote(figure, manifest, runs)
        figure.savefig(path, dpi=figure.dpi)
    return path


def figure2(path: str, manifest: Manifest, panel: Panel, runs: Sequence[StudyRun] = ()) -> str:
    """phi against T_hat, one curve per point of the panel; a point that
    ``runs`` (the whole study) holds on several seeds is their mean with a band."""
    symbol, unit = SYMBOLS[panel.varies]
    fixed = ", ".join(_value(n, v) for n, v in panel.fixed.items())
    cols = _colours(len(panel.runs))
    index = {_key(r): k for k, r in enumerate(panel.runs)}
    shown = [r for r in _replicates(_with_seeds(panel.runs, runs)) if _key(r) in index]
    return _curve_figure(
        path, manifest, shown, "T_hat", lambda r: r.solid_fraction, plot.PHI_LABEL,
        f"{panel.title}\n({fixed}, " + r"$\theta$ = 0.25°)", f"{NAMES[panel.varies]} {symbol}",
        lambda r: f"{r.parameter(panel.varies):g} {unit}", lambda r: cols[index[_key(r)]],
        lambda r: index[_key(r)], core=_core_if_any(shown))


def _core_if_any(runs: Sequence[StudyRun]) -> Optional[Callable[[Result], np.ndarray]]:
    """The core's phi where every run has one (a specimen too small for a core has none)."""
    if runs and all(np.isfinite(r.result.phi_core).any() for r in runs):  # type: ignore[union-attr]
        return lambda r: r.phi_core
    return None


def figure4(path: str, manifest: Manifest, runs: Sequence[StudyRun], visco_plastic: bool) -> str:
    """phi (4a) or phi - Delta phi_e (4b) against T_tilde, every run, one colour per pressure."""
    pressures = sorted({_key(r)[0] for r in runs})
    cols = dict(zip(pressures, _colours(len(pressures), "plasma")))
    counts = {p: sum(1 for r in runs if _key(r)[0] == p) for p in pressures}
    order = sorted(runs, key=_key)
    title = ("Fig. 4(b): visco-plastic solid fraction against the inertial time" if visco_plastic
             else "Fig. 4(a): solid fraction against the inertial time")
    title += "\n(every run: speeds and viscosities vary within a colour)"
    return _curve_figure(
        path, manifest, order, "T_tilde",
        (lambda r: r.visco_plastic_solid_fraction) if visco_plastic else (lambda r: r.solid_fraction),
        plot.COLLAPSE_LABEL if visco_plastic else plot.PHI_LABEL, title, r"pressure $\sigma_n$ (runs)",
        lambda r: "", lambda r: cols[_key(r)[0]], lambda r: pressures.index(_key(r)[0]),
        legend_key=lambda r: f"{_key(r)[0]:g} kPa ({counts[_key(r)[0]]})")


def figure3(path: str, manifest: Manifest, family: Sequence[Panel]) -> str:
    """P(f/<f>) at the end of each run, log-log, a panel per family; the
    exponential exp(-f/<f>) as a guide."""
    with matplotlib.rc_context({**plot.STYLE, "legend.fontsize": 8}):
        columns = 2
        rows = (len(family) + 1) // 2
        figure = plot._figure(11.0, 4.2 * rows)
        axes_list = figure.subplots(rows, columns, sharex=True, sharey=True, squeeze=False).ravel()
        for axes, panel in zip(axes_list, family):
            symbol, unit = SYMBOLS[panel.varies]
            cols = _colours(len(panel.runs))
            for k, run in enumerate(panel.runs):
                hists = run.result.histograms if run.result is not None else []
                if not hists:
                    continue
                h = hists[-1]
                density = np.where(h.density[: len(h.centers)] > 0, h.density[: len(h.centers)], np.nan)
                style = plot._style(k, 10)
                style["markerfacecolor"] = "none"
                axes.plot(h.centers, density, color=cols[k], label=f"{run.parameter(panel.varies):g} {unit}", **style)
            guide = np.geomspace(0.05, 6, 100)
            axes.plot(guide, np.exp(-guide), color="0.4", linestyle="--", linewidth=1,
                      label=r"$e^{-f/\langle f\rangle}$")
            axes.axvline(1.0, color="0.6", linestyle=":", linewidth=1)
            axes.set_xscale("log")
            axes.set_yscale("log")
            fixed = ", ".join(_value(n, v) for n, v in panel.fixed.items())
            axes.set_title(f"{NAMES[panel.varies]} ({fixed})", fontsize=11)
            axes.legend(title=symbol, loc="upper right", ncol=2)
        for axes in axes_list[len(family):]:
            axes.set_visible(False)
        for axes in axes_list[-columns:]:
            axes.set_xlabel(r"normal contact force $f\,/\,\langle f\rangle$")
        for axes in axes_list[::columns]:
            axes.set_ylabel(r"$P(f/\langle f\rangle)$")
        figure.suptitle("Fig. 3: distribution of the normal contact forces at the end of each run")
        _footnote(figure, manifest, [r for panel in family for r in panel.runs])
        figure.savefig(path, dpi=figure.dpi)
    return path


def figure5(path: str, manifest: Manifest, runs: Sequence[StudyRun]) -> str:
    """Delta phi_e against delta_n / r: the HCP closed form, each run's value
    (closed form and Monte Carlo with its error), and where the unsoftened
    material (E = 30 GPa) would sit at the same pressures."""
    with matplotlib.rc_context(plot.STYLE):
        figure = plot._figure(7.4, 5.0)
        axes = figure.add_subplot()
        points = {}
        for run in runs:
            e = run.result.elastic if run.result is not None else None
            if e is not None and e.overlap_ratio > 0:
                points[_key(run)[0]] = e
        ratios = [e.overlap_ratio for e in points.values()]
        real = {p: hertz_overlap_ratio(p * 1e3, LETTER_YOUNGS_MODULUS) for p in points}
        low = min(ratios + list(real.values()) + [1e-3]) / 3
        high = max(ratios + [0.02]) * 3
        x = np.geomspace(low, high, 200)
        axes.plot(x, hcp_delta_phi(x), color="0.2", linewidth=1.6, label="HCP cell, closed form")
        if points:
            ps = sorted(points)
            axes.errorbar([points[p].overlap_ratio for p in ps], [points[p].monte_carlo_delta_phi for p in ps],
                          yerr=[points[p].monte_carlo_standard_error for p in ps], fmt="o", color="tab:blue",
                          markersize=7, label=f"runs, Monte Carlo (E = {runs[0].result.youngs_modulus / 1e9:g} GPa)")
            for p in ps:
                axes.annotate(f"{p:g} kPa", (points[p].overlap_ratio, points[p].monte_carlo_delta_phi),
                              textcoords="offset points", xytext=(-8, 8), ha="right", fontsize=9, color="tab:blue")
            axes.plot([real[p] for p in ps], [hcp_delta_phi(real[p]) for p in ps], "s", color="tab:orange",
                      markerfacecolor="none", markersize=7, label="the same pressures at E = 30 GPa (letter)")
        axes.set_xscale("log")
        axes.set_yscale("log")
        axes.set_xlabel(r"relative contact deformation $\delta_n\,/\,r$")
        axes.set_ylabel(r"elastic compaction $\Delta\varphi_e$")
        axes.set_title("Fig. 5: elastic compaction of a close-packed cell\n"
                       r"($F_c = 0.25\,\sigma_n \pi d^2 = k_n \delta_n^{3/2}$)")
        axes.legend(loc="upper left")
        _footnote(figure, manifest, runs)
        figure.savefig(path, dpi=figure.dpi)
    return path


# Findings -------------------------------------------------------------------------------------------

@dataclasses.dataclass
class Finding:
    """One of the letter's findings, measured."""

    number: int
    title: str
    letter: str  # what the letter says
    method: str  # the rule, its thresholds and the scoring window
    measured: str  # the numbers, in words
    verdict: str  # "agree", "disagree" or "cannot tell"
    values: dict[str, Any]
    reason: str = ""  # one line: why this verdict


def _curves(runs: Sequence[StudyRun], x: str, y: str = "solid_fraction") -> list[sf.Curve]:
    return [(getattr(r.result, x), getattr(r.result, y)) for r in runs if r.result is not None]


def _fmt(value: float, digits: int = 4) -> str:
    return "n/a" if value is None or not np.isfinite(value) else f"{value:.{digits}f}"


def _seed(run: StudyRun) -> float:
    seed = run.parameter("seed")
    return 1.0 if seed is None else seed


def _replicates(runs: Sequence[StudyRun]) -> list[StudyRun]:
    """The succeeded runs with distinct (pressure, speed, viscosity, seed): the
    same point in several groups with the same seed is one run, not a replicate."""
    seen: dict[tuple[float, ...], StudyRun] = {}
    for run in runs:
        if run.ok and (_key(run) + (_seed(run),)) not in seen:
            seen[_key(run) + (_seed(run),)] = run
    return list(seen.values())


def _start(run: StudyRun) -> float:
    start = run.result.fit_start if run.result is not None else math.nan  # type: ignore[union-attr]
    return float(start) if np.isfinite(start) else 0.0


def _window(run: StudyRun, x: str, y: str = "solid_fraction") -> sf.Curve:
    r = run.result
    return sf.after(r.t, getattr(r, x), getattr(r, y), _start(run))  # type: ignore[union-attr]


def _with_seeds(family: Sequence[StudyRun], runs: Sequence[StudyRun]) -> list[StudyRun]:
    """A figure's runs and every run of another group (e.g. the seeds of the
    baseline) at one of their points: the replicates of its curves."""
    points = {_key(r) for r in family}
    return list(family) + [r for r in runs if r.ok and _key(r) in points and r not in family]


def _by(runs: Sequence[StudyRun], level: int, x: str, y: str = "solid_fraction") -> dict[float, list[sf.Curve]]:
    """Level (index into the point: 0 pressure, 1 speed, 2 viscosity) -> each seed's curve after fit_start."""
    out: dict[float, list[sf.Curve]] = {}
    for run in _replicates(runs):
        out.setdefault(_key(run)[level], []).append(_window(run, x, y))
    return out


def _span(starts: Sequence[float]) -> str:
    """The runs' fit_start: one value, or the range they cover."""
    low, high = min(starts), max(starts)
    return f"{low:.3g} s" if high == low else f"{low:.3g}-{high:.3g} s"


def _window_words(runs: Sequence[StudyRun]) -> str:
    starts = [_start(r) for r in _replicates(runs)]
    if not starts:
        return "no runs"
    seeds = sorted({int(_seed(r)) for r in _replicates(runs)})
    return (f"scored on t >= fit_start of each run (the end of the loading transient: {_span(starts)}), "
            f"seeds {', '.join(map(str, seeds))}")


def _run_tail(run: StudyRun) -> Optional[sf.ForceTail]:
    """The mean of the force-tail fits over a run's histograms at t >= fit_start
    (the underflow bin left out); None without one."""
    hs = [h for h in run.result.histograms if h.t >= _start(run)]  # type: ignore[union-attr]
    if not hs:
        return None
    fits = [sf.force_tail(h.centers, h.density, h.counts, edges=h.edges) for h in hs]

    def mean(name: str) -> float:
        v = [getattr(f, name) for f in fits if np.isfinite(getattr(f, name))]
        return float(np.mean(v)) if v else math.nan
    return sf.ForceTail(mean("beta"), mean("beta_r_squared"), mean("alpha"), mean("alpha_r_squared"),
                        min(f.bins_above for f in fits), min(f.bins_below for f in fits))


def _upright(controls: Sequence[StudyRun]) -> Optional[tuple[float, float, float]]:
    """The tilt-0 control's (speed, creep slope, SE), None without one."""
    for run in controls:
        if run.ok and run.parameter("tilt_deg") == 0 and run.result.creep is not None:  # type: ignore[union-attr]
            c = run.result.creep  # type: ignore[union-attr]
            return (_key(run)[1], c.slope, c.standard_error)
    return None


def findings(runs: Sequence[StudyRun], tolerance: float = sf.MERGE_TOLERANCE,
             controls: Sequence[StudyRun] = ()) -> list[Finding]:
    """The four findings of the letter, each scored by a rule of
    :mod:`gyrocomp.study_findings` after the loading transient (t >= fit_start),
    with seeds as replicates: "agree", "disagree" or "cannot tell". ``controls``
    (runs of the preset's control groups, no replicates of ``runs``): the
    upright mold of F1."""
    family = {p.key: p for p in panels(runs)}
    out = []

    # 1. Speed hardly matters, pressure does (Fig. 2a against 2d); the creep slope against n.
    speeds, pressures = _with_seeds(family["2a"].runs, runs), _with_seeds(family["2d"].runs, runs)
    creep: dict[float, list[tuple[float, float]]] = {}
    for run in _replicates(speeds):
        c = run.result.creep  # type: ignore[union-attr]
        if c is not None and np.isfinite(c.slope):
            creep.setdefault(_key(run)[1], []).append((c.slope, c.standard_error))
    v = sf.speed_rule(_by(speeds, 1, "t_hat"), _by(pressures, 0, "t_hat"), creep, upright=_upright(controls))
    d = v.values
    out.append(Finding(
        1, "Gyration speed has little effect; pressure a large one (Fig. 2a vs 2d)",
        "changing the gyration speed does not have a large effect on the compaction; the pressure changes it dramatically",
        (f"{_window_words(list(speeds) + list(pressures))}; the seed-mean curves of each speed (and each pressure) "
         f"on {sf.GRID_POINTS} log-spaced T_hat over the range all cover; spread = max - min across them at fixed "
         f"T_hat, RMS over the grid, with its seed SE; agree if speed spread <= {sf.SPEED_RATIO_AGREE:g} x pressure "
         f"spread, the pressure spread above the noise (2 seed SE, or {sf.MERGE_TOLERANCE:g} with no "
         f"replicated point) and the "
         f"creep exponent a of d phi/d ln t ~ n^a not clearly nonzero; disagree if the ratio exceeds "
         f"{sf.SPEED_RATIO_DISAGREE:g} with the speed spread above the noise, or the 95% CI of a excludes 0 with "
         f"|a| > {sf.CREEP_EXPONENT_MAX:g}; where the upright control (tilt 0) ran, agree also needs the "
         f"gyrating creep slope at its speed above the upright one by 2 combined SE, else cannot tell; "
         f"otherwise cannot tell"),
        (f"speeds: RMS spread {_fmt(d['speed_spread_rms'])} ± {_fmt(d['speed_spread_se'])} (T_hat "
         f"{_fmt(d['t_hat_range_speeds'][0], 1)}-{_fmt(d['t_hat_range_speeds'][1], 1)}, seeds {d['speed_seeds']}); "
         f"pressures: {_fmt(d['pressure_spread_rms'])} ± {_fmt(d['pressure_spread_se'])} (seeds "
         f"{d['pressure_seeds']}); ratio {_fmt(d['ratio'], 3)}; creep exponent a = {_fmt(d['creep_exponent'], 3)} "
         f"(95% CI {_fmt(d['creep_exponent_ci'][0], 3)} to {_fmt(d['creep_exponent_ci'][1], 3)}, "
         f"{d['creep_points']} runs; ± is the seed SE, pooled for single-seed points, n/a without replicates); "
         + (f"creep slope d phi/d ln t at the control's speed {_fmt(d['gyrating_slope'], 5)} ± "
            f"{_fmt(d['gyrating_se'], 5)} gyrating, {_fmt(d['upright_slope'], 5)} ± {_fmt(d['upright_se'], 5)} "
            f"upright (tilt 0)" if np.isfinite(d["upright_slope"]) else "no upright control")),
        v.verdict, d, v.reason))

    # 2. The viscosity curves merge at phi ~ 0.59, the same at both pressures (Fig. 2b, 2c).
    whole, core, viscous = {}, {}, []
    for panel in family.values():
        if panel.varies == "viscosity_cp" and panel.runs:
            p = panel.fixed.get("pressure_kpa")
            members = _with_seeds(panel.runs, runs)
            viscous += members
            whole[p] = _by(members, 2, "t_hat")
            cores = _by(members, 2, "t_hat", "core_solid_fraction")
            if all(np.isfinite(y).sum() >= 2 for cs in cores.values() for _, y in cs):
                core[p] = cores
    v = sf.merge_rule(whole, core, tolerance=tolerance)
    parts = []
    for name, merges in (("whole", v.values["whole"]), ("core", v.values["core"])):
        for p, m in merges.items():
            where = (f"merges at phi {_fmt(m['phi'])} (T_hat {_fmt(m['x'], 1)})" if m["merged"] and not m["always"]
                     else f"together over the window from phi {_fmt(m['start_phi'])}" if m["always"]
                     else "no common T_hat range after the transient" if not np.isfinite(m["reached"])
                     else f"apart at the end by {_fmt(m['end_spread'])}, highest phi {_fmt(m['reached'])}")
            parts.append(f"{name} {p}: {where}")
    out.append(Finding(
        2, "Viscosity only matters before phi ~ 0.59, at either pressure (Fig. 2b, 2c)",
        "above phi ~ 0.59 the viscosity has no effect, whatever its value; the same solid fraction at 100 and 600 kPa",
        (f"{_window_words(viscous)}; the seed-mean viscosity curves of one pressure merge at the first T_hat from "
         f"which their spread stays within 2 seed SE to the end of the window (single-seed points take the pooled scatter of the "
         f"replicated ones; {tolerance:g} where no point has two seeds: the SE is then unknown); the merge phi is their mean there, for the whole specimen (the verdict) "
         f"and the core (reported); agree if every pressure merges within {sf.MERGE_PHI_TOLERANCE:g} of "
         f"{sf.LETTER_MERGE_PHI} and of each other; disagree if a merge lies further, if curves stay apart in runs "
         f"that reach {sf.LETTER_MERGE_PHI}, or if they are never apart in a window starting below "
         f"{sf.LETTER_MERGE_PHI - sf.MERGE_PHI_TOLERANCE:g}; cannot tell if apart in runs that end below "
         f"{sf.LETTER_MERGE_PHI}"),
        "; ".join(parts) or "no viscosity runs", v.verdict, v.values, v.reason))

    # 3. The force statistics hardly change with pressure (Fig. 3).
    tails: dict[float, list[sf.ForceTail]] = {}
    for run in _replicates(pressures):
        tail = _run_tail(run)
        if tail is not None:
            tails.setdefault(_key(run)[0], []).append(tail)
    v = sf.tail_rule(tails)
    d = v.values

    def per(name: str) -> str:
        if name not in d:
            return "n/a"
        return ", ".join(f"{p:g} kPa: {m:.3g}" + (f" ± {e:.2g}" if np.isfinite(e) else "")
                         for p, m, e in zip(d["pressures"], d[name], d[name + "_se"]))
    out.append(Finding(
        3, "Pressure hardly changes the contact-force statistics (Fig. 3)",
        "P(f/<f>) decays exponentially above the mean and as a power law below it, much the same at every pressure",
        (f"{_window_words(pressures)}, every histogram with t >= fit_start, the fits averaged per run, then over "
         "seeds: beta = -slope of ln P against f/<f> over 1 <= f/<f> <= 4, alpha = slope of ln P against "
         "ln f/<f> over 0.05 <= f/<f> < 1 (bins with >= 5 contacts; the underflow bin 0, every f/<f> at or below "
         f"the first edge, left out); relative spread across pressures = (max - min) / |mean| (for alpha over "
         f"max(|mean|, {sf.ALPHA_SCALE:g})); agree if both <= {sf.TAIL_SPREAD_AGREE:g} and both fits have mean "
         f"R^2 >= {sf.TAIL_MIN_R_SQUARED:g}; disagree if either > {sf.TAIL_SPREAD_DISAGREE:g} (and beyond 2 seed "
         f"SE where known); cannot tell with fewer than {sf.TAIL_MIN_BINS} bins a side or between the thresholds"),
        (f"beta {per('beta')} (relative spread {_fmt(d.get('beta_relative_spread', math.nan), 3)}, mean R^2 "
         f"{_fmt(d.get('beta_r_squared', math.nan), 3)}); alpha {per('alpha')} (relative spread "
         f"{_fmt(d.get('alpha_relative_spread', math.nan), 3)}, mean R^2 "
         f"{_fmt(d.get('alpha_r_squared', math.nan), 3)})"),
        v.verdict, d, v.reason))

    # 4. phi - Delta phi_e collapses against T_tilde; phi does not (Fig. 4a vs 4b); T_hat as the control.
    v = sf.collapse_rule(_by(pressures, 0, "t_tilde"), _by(pressures, 0, "t_tilde", "visco_plastic_solid_fraction"),
                         _by(pressures, 0, "t_hat", "visco_plastic_solid_fraction"))
    d = v.values
    out.append(Finding(
        4, "phi - Delta phi_e collapses against T_tilde (Fig. 4b), phi does not (Fig. 4a)",
        "the curves of different pressures deviate against T_tilde in the logarithmic stage; phi - Delta phi_e collapses them",
        (f"{_window_words(pressures)}; RMS spread across the seed-mean pressure curves of phi and of "
         f"phi - Delta phi_e at fixed T_tilde (the range all cover, {sf.GRID_POINTS} log-spaced points), and of "
         f"phi - Delta phi_e at fixed T_hat (the control scaling); agree if the corrected spread is <= "
         f"{sf.COLLAPSE_AGREE:g} x that of phi and <= {sf.CONTROL_MARGIN:g} x the control's, and every corrected "
         f"curve rises over the window by more than the corrected spread (max) and the noise (2 seed SE, or "
         f"{sf.MERGE_TOLERANCE:g} with no replicated point): a flat plateau collapses under any scaling and is not counted; "
         f"disagree if the corrected spread is above the noise and no smaller than that of phi, or (rising curves) "
         f"than the control's; otherwise cannot tell"),
        (f"T_tilde {_fmt(d['t_tilde_range'][0], 1)}-{_fmt(d['t_tilde_range'][1], 1)}: phi RMS "
         f"{_fmt(d.get('raw_rms', math.nan))}, phi - Delta phi_e RMS {_fmt(d.get('corrected_rms', math.nan))} "
         f"(ratio {_fmt(d.get('ratio', math.nan), 3)}); control against T_hat RMS "
         f"{_fmt(d.get('control_rms', math.nan))} (ratio {_fmt(d.get('control_ratio', math.nan), 3)}); rise over "
         f"the window by pressure {', '.join(_fmt(x) for x in d.get('rises', [])) or 'n/a'}"),
        v.verdict, d, v.reason))
    return out


# Controls -------------------------------------------------------------------------------------------

def _reference(run: StudyRun, runs: Sequence[StudyRun]) -> Optional[StudyRun]:
    """The study's run that a control changes one thing of: the same point and seed."""
    for other in runs:
        if other.ok and _key(other) == _key(run) and _seed(other) == _seed(run):
            return other
    return None


def control_comparisons(runs: Sequence[StudyRun], controls: Sequence[StudyRun]) -> dict[str, Any]:
    """Each control against its reference run, after the transient (t >= the
    later fit_start), on the log-spaced T_hat grid both cover: the control
    minus the reference for phi, the core's phi and phi - Delta phi_e (mean,
    RMS, at the end), and both creep slopes with their SE."""
    out: dict[str, Any] = {}
    for run in controls:
        ref = _reference(run, runs)
        entry: dict[str, Any] = {"point": list(_key(run)), "seed": _seed(run), "ok": run.ok,
                                 "reference_job": ref.job_id if ref is not None else None}
        if run.ok and ref is not None:
            start = max(_start(run), _start(ref))
            for name in ("solid_fraction", "core_solid_fraction", "visco_plastic_solid_fraction"):
                pair = [sf.after(r.result.t, r.result.t_hat, getattr(r.result, name), start)  # type: ignore[union-attr]
                        for r in (run, ref)]
                if any(np.isfinite(y).sum() < 2 for _, y in pair):
                    continue
                grid = sf.common_grid(pair)
                if grid is None or len(grid) < 2:
                    continue
                diff = sf.on_grid(pair[0], grid) - sf.on_grid(pair[1], grid)
                entry[name] = {"mean": float(np.mean(diff)), "rms": float(np.sqrt(np.mean(diff**2))),
                               "end": float(diff[-1]), "t_hat": [float(grid[0]), float(grid[-1])]}
            for label, r in (("control", run), ("reference", ref)):
                c = r.result.creep  # type: ignore[union-attr]
                entry[f"{label}_creep"] = [c.slope, c.standard_error] if c is not None else None
                entry[f"{label}_youngs_modulus"] = r.result.youngs_modulus  # type: ignore[union-attr]
                entry[f"{label}_phi_end"] = float(r.result.phi[-1])  # type: ignore[union-attr]
                entry[f"{label}_core_phi_end"] = float(r.result.phi_core[-1])  # type: ignore[union-attr]
        out[run.group] = entry
    return out


def _control_words(group: str, c: dict[str, Any], preset: Mapping[str, Any]) -> str:
    what = next((g.get("varies", "") for g in preset.get("groups", []) if g["name"] == group), "")
    if not c["ok"] or c["reference_job"] is None:
        return f"- **{group}** ({what}): " + ("did not succeed" if not c["ok"] else "no reference run yet")
    parts = []
    for name, label in (("solid_fraction", "phi"), ("core_solid_fraction", "core phi"),
                        ("visco_plastic_solid_fraction", "phi - Delta phi_e")):
        if name in c:
            d = c[name]
            parts.append(f"{label} {d['mean']:+.4f} on average (RMS {d['rms']:.4f}, {d['end']:+.4f} at the end)")
    creep = ""
    if c.get("control_creep") and c.get("reference_creep"):
        (a, ae), (b, be) = c["control_creep"], c["reference_creep"]
        creep = f"; creep slope d phi/d ln t {a:.2e} ± {ae:.1e} against {b:.2e} ± {be:.1e} in the study's run"
    span = next((c[n]["t_hat"] for n in ("solid_fraction",) if n in c), None)
    where = f" over T_hat {span[0]:.3g}-{span[1]:.3g}" if span else ""
    return (f"- **{group}** ({what}): control minus the study's run{where}: " + "; ".join(parts) + creep
            + f"; E {c['control_youngs_modulus'] / 1e9:g} against {c['reference_youngs_modulus'] / 1e9:g} GPa.")


def figure_controls(path: str, manifest: Manifest, runs: Sequence[StudyRun], controls: Sequence[StudyRun]) -> str:
    """Each control beside its reference run: phi (solid) and the core's (dashed) against T_hat."""
    shown = [(c, _reference(c, runs)) for c in controls if c.ok]
    with matplotlib.rc_context(plot.STYLE):
        figure = plot._figure(5.6 * max(len(shown), 1), 5.0)
        axes_list = figure.subplots(1, max(len(shown), 1), squeeze=False).ravel()
        for axes, (control, ref) in zip(axes_list, shown):
            for run, colour, name in ((ref, "tab:blue", "the study's run"), (control, "tab:red", control.group)):
                if run is None:
                    continue
                r = run.result
                xs, ys = plot._positive(r.t_hat, r.phi)  # type: ignore[union-attr]
                axes.plot(xs, ys, color=colour, label=f"{name}: whole")
                xs, ys = plot._positive(r.t_hat, r.phi_core)  # type: ignore[union-attr]
                axes.plot(xs, ys, color=colour, linestyle="--", label=f"{name}: core")
            p, n, eta = _key(control)
            axes.set_title(f"control '{control.group}' at {p:g} kPa, {n:g} rpm, {eta:g} cP", fontsize=11)
            axes.set_xscale("log")
            axes.set_xlabel(plot.X_AXES["T_hat"][1])
            axes.set_ylabel(plot.PHI_LABEL)
            axes.legend(loc="lower right", fontsize=8)
        figure.suptitle("Controls: one thing changed against the study's run (same point and seed)")
        _footnote(figure, manifest, [r for pair in shown for r in pair if r is not None])
        figure.savefig(path, dpi=figure.dpi)
    return path


# Summary --------------------------------------------------------------------------------------------

def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def _run_row(run: StudyRun) -> list[str]:
    p, n, eta = _key(run)
    r = run.result
    if r is None or not len(r):
        return [run.group, f"{p:g}", f"{n:g}", f"{eta:g}", f"`{run.job_id[:8]}`", run.state, "", "", "", "", "", "",
                run.failure_reason]
    e = r.elastic
    return [run.group, f"{p:g}", f"{n:g}", f"{eta:g}", f"`{run.job_id[:8]}`", run.state,
            f"{r.phi[0]:.4f}", f"{r.phi[-1]:.4f}",
            f"{r.t_hat[-1]:.3g}", f"{r.t_tilde[-1]:.3g}",
            f"{e.overlap_ratio:.3g} / {e.delta_phi:.4f}" if e is not None else "",
            f"{np.nanmax(r.max_overlap_ratio):.3f}", f"{r.stats.wall_seconds:.0f}"
            + (f" — {run.failure_reason}" if run.failure_reason else "")]


def _fit_rows(runs: Sequence[StudyRun], law: str) -> tuple[list[str], list[list[str]]]:
    names: list[str] = []
    for run in runs:
        fit = run.result.fits.get(law) if run.result is not None else None
        if fit is not None:
            names = list(fit.parameters)
            break
    rows = []
    for run in runs:
        fit = run.result.fits.get(law) if run.result is not None else None
        p, n, eta = _key(run)
        if fit is None:
            continue
        if not fit.solved:
            rows.append([f"{p:g}", f"{n:g}", f"{eta:g}", f"failed: {fit.message}"] + [""] * (len(names) + 2))
            continue
        cells = [f"{fit.parameters[k]:.4g} ± {fit.standard_errors[k]:.2g}" for k in names]
        best = " (best)" if law == run.result.best_fit else ""  # type: ignore[union-attr]
        status = "yes" + best if fit.identifiable else (
            fit.message if fit.message.startswith("not identifiable") else f"not identifiable: {fit.message}")
        rows.append([f"{p:g}", f"{n:g}", f"{eta:g}", status] + cells + [f"{fit.r_squared:.4f}", f"{fit.rmse:.2g}"])
    return ["σ_n kPa", "n rpm", "η_f cP", "identified"] + names + ["R²", "RMSE"], rows


FORMULAS = {
    "mehta": "phi = a0 - a1 exp(-a3 t) - a4 exp(-a5 t) (Eq. 1)",
    "knight": "phi = phi_f - dphi_inf / (1 + B ln(1 + t/tau)) (Eq. 2)",
    "stretched_exponential": "phi = phi_f - (phi_f - phi_0) exp(-(t/tau)^beta) (Eq. 3)",
    "log_linear": "phi = a + k log10(t), the logarithmic stage",
}


def summary(manifest: Manifest, runs: Sequence[StudyRun], found: Sequence[Finding], files: Sequence[str],
            controls: Sequence[StudyRun] = (), compared: Optional[dict[str, Any]] = None) -> str:
    """summary.md: the size, the figures, the findings, the runs, the fits."""
    ok = [r for r in runs if r.ok]
    base = manifest.base.get("gyratory", {})
    lines = [f"# {manifest.preset.get('title', 'Study ' + manifest.study)}", "",
             f"Size **{manifest.size}**, {len(ok)} of {len(runs)} runs succeeded; written "
             f"{datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')} by "
             f"`python3 -m gyrocomp study report` from the daemon at `{manifest.address}`. "
             f"Sweeps: " + ", ".join(f"{g.name} `{g.sweep_id}`" for g in manifest.groups) + ".", ""]
    if manifest.size == "quick":
        lines += [f"> **Quick size.** A CI-sized check of the pipeline ({base.get('particle_count', '?')} spheres, "
                  f"{1e3 * float(base.get('duration', 0)):g} ms of gyration): the curves hardly get past",
                  "> the loading transient, so the findings below test the code, not the letter.", ""]
    lines += ["## Size and acceleration", "", manifest.size_description + ".", ""]
    lines += _table(["field", "value"], [[f"`{k}`", json.dumps(v)] for k, v in base.items()])
    if ok:
        st = [r.result.stats for r in ok]  # type: ignore[union-attr]
        wall = sum(s.wall_seconds for s in st)
        steps = sum(s.steps for s in st)
        e = ok[0].result.youngs_modulus  # type: ignore[union-attr]
        lines += ["", f"As simulated: E = {e / 1e9:g} GPa (the letter: 30 GPa; `stiffness_scale` softens it, and "
                  "Delta phi_e of Fig. 4(b) and 5 is computed at the simulated stiffness, which is what removes "
                  "the softening from the collapse), time step "
                  + ", ".join(sorted({f"{s.time_step:.3g} s ({s.time_step_binding})" for s in st}))
                  + f". Cost: {wall:.0f} s of wall time in all ({wall / len(ok):.0f} s a run on one core, "
                  f"{steps / len(ok):.3g} steps a run, {np.mean([s.ns_per_particle_step for s in st]):.0f} ns "
                  "per particle-step)."]
    lines += ["", "## Figures", ""]
    captions = {
        "fig1_": "Fig. 1: the four stages of the baseline point (fill, settled, tilted, loaded and gyrating), "
                 "vertical sections through the mold's axis coloured by contact force over the stage's mean, "
                 "the strong force chains drawn over.",
        "fig1b": "Fig. 1(b): a vertical section of the baseline point at the end of its pictures' run, spheres "
                 "coloured by their summed contact normal force, the contacts above the mean force drawn over.",
        "fig2a": "Fig. 2(a): phi against T_hat = t sqrt(g/r) for the gyration speeds (100 kPa, 100 cP).",
        "fig2b": "Fig. 2(b): phi against T_hat for the viscosities at 100 kPa, 30 rpm.",
        "fig2c": "Fig. 2(c): phi against T_hat for the viscosities at 600 kPa, 30 rpm.",
        "fig2d": "Fig. 2(d): phi against T_hat for the pressures (30 rpm, 100 cP).",
        "fig3_": "Fig. 3: P(f/<f>) of the normal contact forces at the end of each run, a panel per group.",
        "fig4a": "Fig. 4(a): phi against T_tilde = t sqrt(sigma_n/rho)/d, every run, coloured by pressure.",
        "fig4b": "Fig. 4(b): phi - Delta phi_e against T_tilde, every run, coloured by pressure.",
        "fig5_": "Fig. 5: Delta phi_e against delta_n/r, the HCP closed form, each pressure's run, and the "
                 "unsoftened (30 GPa) values.",
        "figC_": "Controls: each control run beside the study's run it changes one thing of.",
    }
    for f in files:
        name = os.path.basename(f)
        lines.append(f"- [`{name}`]({name}): {captions.get(name[:5], '')}")
    lines += ["", "## Findings", "",
              "Each of the letter's four findings, scored by a rule that can fail on these runs after the "
              "loading transient (t >= fit_start; method, thresholds and window stated; seeds are replicates; "
              "`findings.json` holds the numbers).", ""]
    lines += _table(["#", "finding", "verdict"], [[str(f.number), f.title, f"**{f.verdict}**"] for f in found])
    for f in found:
        lines += ["", f"### {f.number}. {f.title}", "", f"- The letter: {f.letter}.", f"- Method: {f.method}.",
                  f"- Measured: {f.measured}.", f"- Verdict: **{f.verdict}**"
                  + (" (at this size)" if f.verdict != "cannot tell" else " at this size")
                  + (f": {f.reason}" if f.reason else "") + "."]
    if controls:
        lines += ["", "## Controls", "",
                  "Runs that change one thing of a study point (same spec and seed otherwise); they are no "
                  "replicates and stay out of the figures' families and the findings, but for the upright mold "
                  "in F1.", ""]
        if compared is None:
            compared = control_comparisons(runs, controls)
        lines += [_control_words(g, c, manifest.preset) for g, c in compared.items()]
    adjust = manifest.preset.get("sizes", {}).get(manifest.size, {}).get("adjust", [])
    if adjust:
        lines += ["", "Points adjusted at this size: " + "; ".join(
            f"at {', '.join(f'{p:g}' for p in a['pressures_kpa'])} kPa `{json.dumps(a['set'])}` ({a.get('why', '')})"
            for a in adjust) + "."]
    same = repeats(runs)
    if same:
        lines += ["", "Repeated points (the same spec in several groups, a determinism check): "
                  + "; ".join(f"{p:g} kPa, {n:g} rpm, {eta:g} cP: {k} runs, largest phi difference {d:.2g}"
                              for (p, n, eta), k, d in same) + "."]
    lines += ["", "## Runs", "",
              "phi at the first and last sample; T_hat and T_tilde at the end; delta_n/r and Delta phi_e of the "
              "elastic correction (closed form); the largest overlap / R over the run (the guard stops at 0.05 "
              "unless the size adjusts it); "
              "wall seconds.", ""]
    lines += _table(["group", "σ_n kPa", "n rpm", "η_f cP", "job", "state", "φ start", "φ end", "T̂ end", "T̃ end",
                     "δ_n/r / Δφ_e", "max overlap/R", "wall s"], [_run_row(r) for r in list(runs) + list(controls)])
    lines += ["", "## Fitted parameters", "",
              "Fitted by the daemon to phi(t) with t in s from the fit start (after the loading transient); ± is "
              "the standard error. One row per distinct run.", ""]
    distinct = unique_runs(runs)
    for law in ("mehta", "knight", "stretched_exponential", "log_linear"):
        header, rows = _fit_rows(distinct, law)
        if rows:
            lines += [f"### {TITLES.get(law, law)}: {FORMULAS[law]}", ""]
            lines += _table(header, rows)
            lines.append("")
    failed = [r for r in runs if not r.ok]
    if failed:
        lines += ["## Runs that did not succeed", ""]
        lines += [f"- {r.group} {_key(r)[0]:g} kPa, {_key(r)[1]:g} rpm, {_key(r)[2]:g} cP (`{r.job_id}`): "
                  f"{r.state}: {r.failure_reason}" for r in failed]
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def figure1(out: str, snapshots: Sequence[Any]) -> list[str]:
    """Fig. 1 from the pictures' snapshots: the four stages, and a section
    at the last stage IV snapshot coloured by contact force."""
    from gyrocomp import pictures

    stages = [s for s in snapshots if s.stage == "load_and_gyrate"]
    if not stages or not any(s.stage == "fill" for s in snapshots):
        return []
    last = stages[-1]
    return [pictures.plot_stages(snapshots, os.path.join(out, "fig1_stages.png")),
            pictures.plot_section(last, os.path.join(out, "fig1b_section.png"))]


def write_report(manifest: Manifest, runs: Sequence[StudyRun], out_dir: str | os.PathLike,
                 tolerance: float = sf.MERGE_TOLERANCE, snapshots: Sequence[Any] = ()) -> list[str]:
    """Writes the figures, summary.md and findings.json into ``out_dir``;
    returns the paths written. ``snapshots`` (study_points.load_snapshots)
    adds Fig. 1: the four stages and a section of the baseline point."""
    out = os.fspath(out_dir)
    os.makedirs(out, exist_ok=True)
    pictured = figure1(out, snapshots) if snapshots else []
    marked = control_groups(manifest.preset)
    controls = [r for r in runs if r.group in marked]
    runs = [r for r in runs if r.group not in marked]
    family = panels(runs)
    files = pictured + [figure2(os.path.join(out, p.file), manifest, p, runs) for p in family]
    files.append(figure3(os.path.join(out, "fig3_force_histograms.png"), manifest, family))
    every = _replicates(runs)
    files.append(figure4(os.path.join(out, "fig4a_phi_T_tilde.png"), manifest, every, visco_plastic=False))
    files.append(figure4(os.path.join(out, "fig4b_visco_plastic_T_tilde.png"), manifest, every, visco_plastic=True))
    files.append(figure5(os.path.join(out, "fig5_elastic_compaction.png"), manifest, unique_runs(runs)))
    if controls:
        files.append(figure_controls(os.path.join(out, "figC_controls.png"), manifest, runs, controls))
    found = findings(runs, tolerance, controls)
    compared = control_comparisons(runs, controls)
    text = summary(manifest, runs, found, files, controls, compared)
    with open(os.path.join(out, "summary.md"), "w", encoding="utf-8") as file:
        file.write(text)
    with open(os.path.join(out, "findings.json"), "w", encoding="utf-8") as file:
        json.dump(_jsonable({"study": manifest.study, "size": manifest.size, "tolerance": tolerance,
                             "findings": [dataclasses.asdict(f) for f in found],
                             "controls": compared}), file, indent=2)
        file.write("\n")
    return files + [os.path.join(out, "summary.md"), os.path.join(out, "findings.json")]


__all__ = ["write_report", "findings", "summary", "panels", "caption", "control_comparisons", "Finding", "Panel", "hcp_delta_phi",
           "hertz_overlap_ratio", "unique_runs", "repeats"]
