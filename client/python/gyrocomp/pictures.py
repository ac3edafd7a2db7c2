"""Pictures of the specimen from snapshots (PNG, matplotlib's Agg backend).

- :func:`plot_section`: a vertical section through the mold's axis: the
  spheres the plane cuts, drawn at their cut radius and coloured by their
  summed contact normal force or by their vertical displacement since a
  reference snapshot (the start of loading), with the strong force chains
  (contacts near the plane carrying more than the mean force) drawn over.
- :func:`plot_stages`: the four stages of the experiment side by side
  (fill, settled, top plate on and tilted, loaded and gyrating), each a
  section coloured by the contact force relative to that stage's mean.

Each function writes ``path`` and returns it, or returns the Figure when
``path`` is None.
"""

from __future__ import annotations

import os
from typing import Mapping, Optional, Sequence, Union

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from matplotlib import colors  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from gyrocomp.snapshot import Snapshot  # noqa: E402

PathLike = Union[str, os.PathLike, None]
MM = 1e3

STAGE_TITLES = {
    "fill": "I  fill (random, no overlap)",
    "settle": "II  settled under gravity",
    "tilt": "III  top plate on, mold tilted",
    "load_and_gyrate": "IV  loaded and gyrating",
}


def _finish(fig: Figure, path: PathLike) -> Union[str, Figure]:
    if path is None:
        return fig
    FigureCanvasAgg(fig)
    fig.savefig(os.fspath(path), dpi=130)
    return os.fspath(path)


def _section_frame(s: Snapshot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The section plane: a point on the mold's axis and two in-plane unit
    vectors, horizontal (across) and along the axis (up)."""
    mold = s.cylinder("mold") or (s.cylinders[0] if s.cylinders else None)
    if mold is not None:
        axis = mold.axis / np.linalg.norm(mold.axis)
        origin = mold.center
    else:
        axis = np.array([0.0, 0.0, 1.0])
        origin = s.positions.mean(axis=0) if len(s) else np.zeros(3)
    across = np.cross(np.array([0.0, 1.0, 0.0]), axis)
    across /= np.linalg.norm(across)
    return origin, across, axis


def _cut(s: Snapshot) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Which spheres the plane cuts, their centres in the plane (m, across
    and height) and their cut radii."""
    origin, across, up = _section_frame(s)
    normal = np.cross(across, up)
    rel = s.positions - origin
    offset = rel @ normal
    hit = np.abs(offset) < s.radii
    x = rel @ across
    z = rel @ up + origin[2]
    radius = np.sqrt(np.maximum(s.radii**2 - offset**2, 0.0))
    return hit, x, z, radius


def _draw_walls(ax, s: Snapshot) -> None:
    """The mold's sides in the section and the plates as bars, in mm."""
    mold = s.cylinder("mold") or (s.cylinders[0] if s.cylinders else None)
    if mold is None:
        return
    thickness = 0.08 * mold.radius
    bottom, top = mold.bottom, mold.top
    base = mold.center[2]
    for side in (-1, 1):
        x = side * (mold.radius + thickness / 2)
        ax.add_patch(Rectangle(((x - thickness / 2) * MM, (base + bottom) * MM), thickness * MM,
                               (top - bottom) * MM, facecolor="0.55", edgecolor="none", zorder=3))
    for name in ("bottom_plate", "top_plate"):
        plate = s.plane(name)
        if plate is None:
            continue
        z = plate.point[2]
        height = thickness if name == "top_plate" else -thickness
        ax.add_patch(Rectangle((-(mold.radius + thickness) * MM, min(z, z + height) * MM),
                               2 * (mold.radius + thickness) * MM, abs(height) * MM,
                               facecolor="0.3", edgecolor="none", zorder=3))


def _chains(s: Snapshot, x: np.ndarray, z: np.ndarray, near: np.ndarray,
            width_scale: float = 1.5) -> Optional[LineCollection]:
    """Contacts between two spheres the plane cuts (``near``) carrying more
    than the mean normal force, as lines between the centres whose width
    grows with the force."""
    if len(s.normal_forces) == 0:
        return None
    mean = s.normal_forces.mean()
    a, b = s.contacts[:, 0], s.contacts[:, 1]
    strong = (s.normal_forces > mean) & near[a] & near[b]
    if not strong.any():
        return None
    segments = np.stack([np.stack([x[a[strong]], z[a[strong]]], axis=1),
                         np.stack([x[b[strong]], z[b[strong]]], axis=1)], axis=1) * MM
    widths = width_scale * s.normal_forces[strong] / mean
    return LineCollection(segments, linewidths=np.minimum(widths, 6.0), colors="black",
                          alpha=0.8, zorder=4, capstyle="round")


def _extent(s: Snapshot) -> tuple[float, float]:
    """Width and height of what a section shows, m."""
    mold = s.cylinder("mold") or (s.cylinders[0] if s.cylinders else None)
    if mold is not None:
        return 2.2 * mold.radius, max(mold.top - mold.bottom, 1e-9)
    span = np.ptp(s.positions, axis=0) if len(s) else np.ones(3)
    return max(span[0], 1e-9), max(span[2], 1e-9)


def _grey_without_contacts(collection: PatchCollection, coordination: np.ndarray) -> None:
    """Spheres without a contact in light grey rather than the scale's zero."""
    faces = collection.to_rgba(collection.get_array())
    faces[coordination == 0] = colors.to_rgba("0.85")
    collection.set_array(None)
    collection.set_facecolor(faces)


def plot_section(snapshot: Snapshot, path: PathLike = None, *, color: str = "normal_force",
                 reference: Optional[Snapshot] = None, chains: bool = True,
                 title: Optional[str] = None) -> Union[str, Figure]:
    """A vertical section through the mold's axis (the x-z plane of the
    upright mold). ``color`` is "normal_force" (each cut sphere's summed
    contact normal force, N) or "displacement" (its vertical displacement
    since ``reference``, mm; a snapshot of the same run, e.g. at t = 0)."""
    if color not in ("normal_force", "displacement"):
        raise ValueError(f"color: {color!r}: allowed 'normal_force' or 'displacement'")
    if color == "displacement" and reference is None:
        raise ValueError("color='displacement' needs reference=, a snapshot of the same run (e.g. at t = 0)")
    s = snapshot
    hit, x, z, radius = _cut(s)
    if color == "normal_force":
        values = s.contact_force_sum
        label = "summed contact normal force on the sphere (N)"
        cmap = matplotlib.colormaps["viridis"]
        norm = colors.Normalize(vmin=0.0, vmax=max(np.percentile(values[hit], 98) if hit.any() else 1.0, 1e-30))
    else:
        order = {int(i): k for k, i in enumerate(reference.ids)}
        try:
            match = np.array([order[int(i)] for i in s.ids])
        except KeyError:
            raise ValueError("reference: a snapshot of another run (its particle ids differ)") from None
        values = (s.positions[:, 2] - reference.positions[match, 2]) * MM
        label = (f"vertical displacement since t = {reference.time:.3g} s (mm, up > 0;\n"
                 "the bottom plate pushes up, the top plate stays)")
        shown = values[hit] if hit.any() else np.zeros(1)
        low, high = min(shown.min(), 0.0), max(shown.max(), 0.0)
        if low < 0.0 < high:
            cmap, norm = matplotlib.colormaps["RdBu_r"], colors.TwoSlopeNorm(0.0, low, high)
        else:  # one sign: a sequential scale from 0
            cmap = matplotlib.colormaps["viridis" if high > 0 else "viridis_r"]
            norm = colors.Normalize(vmin=low, vmax=max(high, low + 1e-9))
    width, height = _extent(s)
    fig = Figure(figsize=(8.0, min(9.5, max(4.2, 5.6 * height / width + 2.0))), layout="constrained")
    ax = fig.add_subplot()
    patches = [Circle((x[k] * MM, z[k] * MM), radius[k] * MM) for k in np.flatnonzero(hit)]
    collection = PatchCollection(patches, cmap=cmap, norm=norm, edgecolor="0.25", linewidth=0.4, zorder=2)
    collection.set_array(values[hit])
    if color == "normal_force":
        _grey_without_contacts(collection, s.coordination[hit])
    ax.add_collection(collection)
    if chains:
        lines = _chains(s, x, z, hit)
        if lines is not None:
            ax.add_collection(lines)
    _draw_walls(ax, s)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("across the mold (mm)")
    ax.set_ylabel("height z (mm)")
    ax.grid(False)
    fig.colorbar(collection, ax=ax, label=label, shrink=0.9)
    stage = STAGE_TITLES.get(s.stage, s.stage).split(maxsplit=1)[-1]
    when = f"t = {s.time:.3g} s" if s.stage == "load_and_gyrate" else "at the end of the stage"
    ax.set_title(title or f"Vertical section through the mold's axis: {stage}, {when}\n"
                 f"the {int(hit.sum())} of {len(s)} spheres the plane cuts"
                 + (" (grey: no contact)" if color == "normal_force" else "")
                 + ("\nblack: their contacts above the mean force, width ∝ force" if chains else ""),
                 fontsize=10)
    return _finish(fig, path)


def _stage_panels(snapshots: Sequence[Snapshot]) -> list[Snapshot]:
    by_stage: dict[str, Snapshot] = {}
    for s in snapshots:
        if s.stage in ("fill", "settle", "tilt"):
            by_stage[s.stage] = s
        elif s.stage == "load_and_gyrate":
            by_stage["load_and_gyrate"] = s  # the last one
    missing = [name for name in STAGE_TITLES if name not in by_stage]
    if missing:
        raise ValueError(f"plot_stages needs a snapshot of each stage; missing: {', '.join(missing)} "
                         "(the spec's snapshot_stages and a stage IV snapshot_times entry take them)")
    return [by_stage[name] for name in STAGE_TITLES]


def plot_stages(snapshots: Sequence[Snapshot], path: PathLike = None, *,
                labels: Optional[Mapping[str, str]] = None) -> Union[str, Figure]:
    """The four stages side by side at one scale: fill, settled, tilted,
    loaded and gyrating (the last stage IV snapshot). Each a vertical section
    through the axis, spheres coloured by their summed contact force over
    that stage's mean (so the loose fill, the packing under gravity and the
    loaded packing read alike), strong chains drawn over. ``labels`` adds a
    line under a stage's title (e.g. {"load_and_gyrate": "100 kPa, 100 rpm"})."""
    panels = _stage_panels(snapshots)
    width, height = _extent(panels[0])  # the fill is the tallest
    fig = Figure(figsize=(13.5, min(8.0, max(4.2, 3.0 * height / width + 1.8))), layout="constrained")
    axes = fig.subplots(1, 4, sharey=True)
    cmap = matplotlib.colormaps["viridis"]
    norm = colors.Normalize(vmin=0.0, vmax=3.0)
    colored = None
    for ax, s in zip(axes, panels):
        hit, x, z, radius = _cut(s)
        forces = s.contact_force_sum
        positive = forces[forces > 0]
        relative = forces / positive.mean() if positive.size else np.zeros_like(forces)
        patches = [Circle((x[k] * MM, z[k] * MM), radius[k] * MM) for k in np.flatnonzero(hit)]
        collection = PatchCollection(patches, cmap=cmap, norm=norm, edgecolor="0.25", linewidth=0.3, zorder=2)
        collection.set_array(relative[hit])
        colored = PatchCollection([], cmap=cmap, norm=norm)  # the colour bar's mappable
        colored.set_array(relative[hit])
        _grey_without_contacts(collection, s.coordination[hit])
        ax.add_collection(collection)
        lines = _chains(s, x, z, hit, width_scale=1.0)
        if lines is not None:
            ax.add_collection(lines)
        _draw_walls(ax, s)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.grid(False)
        ax.set_xlabel("across (mm)")
        title = STAGE_TITLES[s.stage]
        extra = (labels or {}).get(s.stage)
        if s.stage == "load_and_gyrate":
            extra = (extra + ", " if extra else "") + f"t = {s.time:.3g} s"
        ax.set_title(title + (f"\n{extra}" if extra else "\n "), fontsize=11)
    low, high = axes[0].get_ylim()
    span = high - low
    plate = panels[-1].plane("bottom_plate")
    if plate is not None:
        # The load: the bottom plate pushes up under stress control.
        z = plate.point[2] * MM - 0.02 * span
        axes[-1].annotate("", xy=(0, z), xytext=(0, z - 0.1 * span),
                          arrowprops={"arrowstyle": "-|>", "color": "firebrick", "lw": 2.5}, annotation_clip=False)
        axes[-1].text(0.06 * width * MM, z - 0.06 * span, r"$\sigma_n$", color="firebrick", fontsize=13,
                      va="center")
        low = min(low, z - 0.13 * span)
    axes[0].set_ylim(low, high)
    axes[0].set_ylabel("height z (mm)")
    fig.colorbar(colored, ax=list(axes), label="summed contact force on the sphere / the stage's mean",
                 shrink=0.8, extend="max")
    fig.suptitle("The four stages: vertical sections through the mold's axis (the spheres the plane cuts; "
                 "grey: no contact; black: contacts above the mean force)", fontsize=12)
    return _finish(fig, path)
