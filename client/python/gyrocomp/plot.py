"""Figures of results as PNG files (matplotlib, Agg backend; no display needed).

- :func:`plot_compaction`: phi against t, T_hat or T_tilde for one or several results;
- :func:`plot_collapse`: the visco-plastic collapse, phi - Delta phi_e against T_tilde;
- :func:`plot_histograms`: normal contact force distributions P(f / <f>);
- :func:`plot_fits`: the data with each fitted compaction law and its R^2
  (dashed where the window does not identify its parameters).

Several results are labelled by what varies between them
("100 kPa, 30 rpm, 100 cP"); what they share goes in the title. Each function
writes ``path`` and returns it, or returns the Figure when ``path`` is None.
"""

from __future__ import annotations

import os
from typing import Iterable, Optional, Sequence, Union

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib import ticker  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from gyrocomp.fits import TITLES  # noqa: E402
from gyrocomp.result import Result  # noqa: E402

Results = Union[Result, Sequence[Result]]
PathLike = Union[str, os.PathLike, None]

# The abscissae: attribute, axis label (docs/physics.md's symbols), short name.
X_AXES = {
    "t": ("t", r"time $t$ (s)"),
    "T_hat": ("t_hat", r"$\hat{T} = t\,\sqrt{g/r}$"),
    "T_tilde": ("t_tilde", r"$\tilde{T} = t\,\sqrt{\sigma_n/\rho}\,/\,d$"),
    "gyrations": ("gyrations", r"gyrations $N = n\,t$"),
}
PHI_LABEL = r"solid fraction $\varphi$"
COLLAPSE_LABEL = r"visco-plastic solid fraction $\varphi - \Delta\varphi_e$"

# The spec parameters that label a curve, with their units.
PARAMETERS = (
    ("pressure_kpa", "kPa", r"$\sigma_n$"),
    ("speed_rpm", "rpm", r"$n$"),
    ("viscosity_cp", "cP", r"$\eta_f$"),
    ("tilt_deg", "°", r"$\theta$"),
)

STYLE = {
    "font.size": 12,
    "axes.titlesize": 13,
    "axes.labelsize": 12,
    "legend.fontsize": 10,
    "xtick.labelsize": 11,
    "ytick.labelsize": 11,
    "axes.grid": True,
    "grid.alpha": 0.3,
}


def _as_list(results: Results) -> list[Result]:
    items = [results] if isinstance(results, Result) else list(results)
    if not items:
        raise ValueError("nothing to plot: no results")
    return items


def _value_text(name: str, unit: str, value: Optional[float]) -> str:
    text = "?" if value is None else f"{value:g}"
    return f"{text}{unit}" if unit == "°" else f"{text} {unit}"


def labels(results: Sequence[Result]) -> tuple[list[str], str]:
    """A label per result naming the parameters that differ between them
    (all of pressure, speed and viscosity for a single result), and a text of
    what they share, for the title."""
    values = {name: [r.parameter(name) for r in results] for name, _, _ in PARAMETERS}
    varying = [p for p in PARAMETERS if len(set(values[p[0]])) > 1]
    shared = [p for p in PARAMETERS if p not in varying]
    if not varying:  # one result, or identical specs: name the main three
        varying = list(PARAMETERS[:3])
        shared = [PARAMETERS[3]]
    out = []
    for i, result in enumerate(results):
        text = ", ".join(_value_text(n, u, values[n][i]) for n, u, _ in varying)
        out.append(text)
    if len(set(out)) < len(out):  # same parameters: tell them apart by job
        out = [f"{t} ({r.job_id[:8] or i})" for i, (t, r) in enumerate(zip(out, results))]
    common = ", ".join(f"{s} = {_value_text(n, u, values[n][0])}" for n, u, s in shared)
    return out, common


def _figure(width: float = 7.0, height: float = 4.8) -> Figure:
    figure = Figure(figsize=(width, height), dpi=110, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _finish(figure: Figure, path: PathLike) -> Union[str, Figure]:
    if path is None:
        return figure
    figure.savefig(os.fspath(path), dpi=figure.dpi)
    return os.fspath(path)


def _positive(x: np.ndarray, *ys: np.ndarray) -> tuple[np.ndarray, ...]:
    """Drops points with x <= 0 (and NaNs) for a logarithmic axis."""
    keep = np.isfinite(x) & (x > 0)
    for y in ys:
        keep &= np.isfinite(y)
    return (x[keep],) + tuple(y[keep] for y in ys)


# Marker and line style per curve, so curves that overlap stay visible.
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "*")
LINESTYLES = ("-", "--", "-.", ":")


def _style(k: int, points: int) -> dict:
    return {
        "marker": MARKERS[k % len(MARKERS)],
        "markersize": 4 if points < 40 else 0,
        "linestyle": LINESTYLES[(k // 2) % len(LINESTYLES)] if k else "-",
        "linewidth": 1.6,
        "markerfacecolor": "none" if k % 2 else None,
    }


def _log_axis(axis: object, values: Sequence[float]) -> None:
    """A log scale whose ticks read as plain numbers (0.2, 0.5, 1, 2 ...),
    with 1-2-5 labels when the data span few decades."""
    finite = np.asarray([v for v in values if np.isfinite(v) and v > 0])
    decades = np.log10(finite.max() / finite.min()) if len(finite) > 1 else 0.0
    subs = (1.0, 2.0, 5.0) if decades < 2.5 else (1.0,)
    axis.set_major_locator(ticker.LogLocator(base=10, subs=subs))  # type: ignore[attr-defined]
    axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))  # type: ignore[attr-defined]
    axis.set_minor_locator(ticker.LogLocator(base=10, subs=np.arange(2, 10)))  # type: ignore[attr-defined]
    axis.set_minor_formatter(ticker.NullFormatter())  # type: ignore[attr-defined]


def _title(base: str, common: str) -> str:
    return f"{base}\n({common})" if common else base


def _has_core(result: object) -> bool:
    values = getattr(result, "core_solid_fraction", None)
    return values is not None and bool(np.isfinite(values).any())


def plot_compaction(results: Results, x: str = "T_tilde", path: PathLike = None, *,
                    logx: bool = True, visco_plastic: bool = False, core: bool = True,
                    title: Optional[str] = None) -> Union[str, Figure]:
    """Compaction curves phi (or, with ``visco_plastic``, phi - Delta phi_e)
    against ``x`` (``"t"``, ``"T_hat"``, ``"T_tilde"`` or ``"gyrations"``).
    With ``core`` (the default), each curve's core region (2 d from the mold
    and the plates) is drawn beside it, dashed in the same colour, where the
    result has one (the elastic correction is the same for both)."""
    if x not in X_AXES:
        raise ValueError(f"x must be one of {', '.join(X_AXES)}, not {x!r}")
    items = _as_list(results)
    attribute, xlabel = X_AXES[x]
    names, common = labels(items)
    with matplotlib.rc_context(STYLE):
        figure = _figure()
        axes = figure.add_subplot()
        shown: list[float] = []
        for k, (result, name) in enumerate(zip(items, names)):
            xs = getattr(result, attribute)
            ys = result.visco_plastic_solid_fraction if visco_plastic else result.solid_fraction
            if logx:
                xs, ys = _positive(xs, ys)
            shown.extend(xs)
            line, = axes.plot(xs, ys, label=f"{name}, whole" if core and _has_core(result) else name,
                              **_style(k, len(xs)))
            if core and _has_core(result):
                xc = getattr(result, attribute)
                yc = result.core_solid_fraction - (result.delta_phi_e if visco_plastic else 0.0)
                if logx:
                    xc, yc = _positive(xc, yc)
                axes.plot(xc, yc, color=line.get_color(), linestyle="--", linewidth=1.2,
                          label=f"{name}, core")
        if logx:
            axes.set_xscale("log")
            _log_axis(axes.xaxis, shown)
        axes.set_xlabel(xlabel)
        axes.set_ylabel(COLLAPSE_LABEL if visco_plastic else PHI_LABEL)
        what = ("Visco-plastic collapse (elastic compaction removed)" if visco_plastic
                else "Gyratory compaction")
        axes.set_title(title or _title(what, common))
        axes.legend(title="runs" if len(items) > 1 else None)
        return _finish(figure, path)


def plot_collapse(results: Results, path: PathLike = None, *, logx: bool = True,
                  title: Optional[str] = None) -> Union[str, Figure]:
    """The visco-plastic collapse (docs/physics.md section 7, the letter's Fig. 4b):
    phi - Delta phi_e against T_tilde, one curve per result."""
    items = _as_list(results)
    missing = [r.job_id for r in items if not np.isfinite(r.visco_plastic_solid_fraction).any()]
    if missing:
        raise ValueError(f"no visco-plastic solid fraction (not analysed) in: {', '.join(missing)}")
    return plot_compaction(items, x="T_tilde", path=path, logx=logx, visco_plastic=True,
                           title=title or None)


def plot_histograms(results: Results, path: PathLike = None, *, logy: bool = True,
                    title: Optional[str] = None) -> Union[str, Figure]:
    """Normal contact force distributions P(f / <f>) on log-log axes: for one
    result, at each of its histogram times; for several, the last of each."""
    items = _as_list(results)
    names, common = labels(items)
    curves = []  # (label, histogram)
    if len(items) == 1:
        result = items[0]
        n = result.parameter("speed_rpm")
        for h in result.histograms:
            gyr = f", {h.t * n / 60:.2g} gyrations" if n else ""
            curves.append((f"t = {h.t:.3g} s{gyr} ({h.contacts} contacts)", h))
        heading = f"Normal contact forces\n({names[0]})"
    else:
        for result, name in zip(items, names):
            if result.histograms:
                h = result.histograms[-1]
                curves.append((f"{name}, t = {h.t:.3g} s", h))
        heading = _title("Normal contact forces at the end", common)
    if not curves:
        raise ValueError("no force histograms in these results")
    with matplotlib.rc_context(STYLE):
        figure = _figure()
        axes = figure.add_subplot()
        for k, (label, h) in enumerate(curves):
            density = np.where(h.density > 0, h.density, np.nan) if logy else h.density
            axes.plot(h.centers, density[: len(h.centers)], label=label, **_style(k, len(h.centers)))
        axes.set_xscale("log")
        if logy:
            axes.set_yscale("log")
        axes.axvline(1.0, color="0.5", linestyle=":", linewidth=1, label=r"$f = \langle f \rangle$")
        axes.set_xlabel(r"normal contact force $f\,/\,\langle f \rangle$")
        axes.set_ylabel(r"probability density $P(f/\langle f \rangle)$")
        axes.set_title(title or heading)
        axes.legend()
        return _finish(figure, path)


def plot_fits(results: Results, path: PathLike = None, *, logx: bool = True,
              title: Optional[str] = None) -> Union[str, Figure]:
    """phi against t (and the core's phi, where there is a core) with each
    fitted law over its window and its R^2 in the legend, dashed where the
    window does not identify it (one panel per result)."""
    items = _as_list(results)
    names, common = labels(items)
    columns = 1 if len(items) == 1 else 2
    rows = (len(items) + columns - 1) // columns
    with matplotlib.rc_context(STYLE):
        figure = _figure(7.0 * columns if columns > 1 else 7.0, 4.8 * rows)
        for k, (result, name) in enumerate(zip(items, names)):
            axes = figure.add_subplot(rows, columns, k + 1)
            t, phi = (_positive(result.t, result.solid_fraction) if logx
                      else (result.t, result.solid_fraction))
            axes.plot(t, phi, "o", color="0.35", markersize=3, label="simulation", zorder=1)
            if _has_core(result):
                tc, phic = (_positive(result.t, result.core_solid_fraction) if logx
                            else (result.t, result.core_solid_fraction))
                axes.plot(tc, phic, ".", color="0.65", markersize=2, label="core region", zorder=1)
            failed = []
            for law, fit in result.fits.items():
                if not fit.solved:
                    failed.append(TITLES.get(law, law))
                    continue
                lo, hi = fit.window
                lo = max(lo, t.min()) if len(t) else lo
                grid = np.geomspace(lo, hi, 200) if logx and lo > 0 else np.linspace(lo, hi, 200)
                best = " (best)" if law == result.best_fit else ""
                # A law the window does not determine still fits: drawn thin and
                # dashed, its numbers marked as not identifiable.
                style = ({"linewidth": 1.8} if fit.identifiable
                         else {"linewidth": 1.0, "linestyle": "--"})
                note = "" if fit.identifiable else " (not identifiable here)"
                axes.plot(grid, fit(grid), zorder=2, **style,
                          label=f"{TITLES.get(law, law)}: $R^2$ = {fit.r_squared:.4f}{best}{note}")
            if result.fit_start > 0:
                axes.axvline(result.fit_start, color="0.5", linestyle="--", linewidth=1,
                             label=f"fit start, t = {result.fit_start:.3g} s")
            if logx:
                axes.set_xscale("log")
                _log_axis(axes.xaxis, t)
            axes.set_xlabel(X_AXES["t"][1])
            axes.set_ylabel(PHI_LABEL)
            heading = f"Compaction-law fits\n({name})" if len(items) == 1 else name
            if failed:
                heading += f"\nno solution: {', '.join(failed)}"
            axes.set_title(title or heading)
            axes.legend(loc="best")
        if len(items) > 1 and not title:
            figure.suptitle(_title("Compaction-law fits", common))
        return _finish(figure, path)


KINDS = {
    "curve": plot_compaction,
    "collapse": plot_collapse,
    "histogram": plot_histograms,
    "fits": plot_fits,
}


def plot(results: Results, kind: str = "curve", path: PathLike = None, **options: object) -> Union[str, Figure]:
    """Dispatches to the plot function of ``kind`` (curve, collapse, histogram, fits)."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}, not {kind!r}")
    return KINDS[kind](results, path=path, **options)  # type: ignore[operator]


__all__: Iterable[str] = ["plot_compaction", "plot_collapse", "plot_histograms", "plot_fits", "plot", "labels"]
