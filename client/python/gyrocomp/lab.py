"""A compactor's per-gyration export, as a pavement lab reads one: for each
gyration the specimen height (mm, to 0.1 mm), VMA and, given the binder
content, %Gmm; the %Gmm at N_initial / N_design / N_maximum; and the
densification slope per log10 of the gyrations (docs/lab.md).

The simulated spheres stand for the aggregate, so the solid fraction phi is
the aggregate's volume fraction of the specimen: VMA = 100 (1 - phi). With
a gradation (docs/spec.md), the spheres are the aggregate above its cut; the
fines below it (a fraction f of the aggregate's volume, the result's
``fines.aggregate_fraction``) sit in the mastic between them, so the
aggregate's share is phi_a = phi / (1 - f) and VMA = 100 (1 - phi_a). The
binder fills part of the voids: with b = V_binder / V_aggregate from the
binder content P_b (% of the mix's mass), its specific gravity G_b and the
aggregate's G_sb, b = (P_b / G_b) / ((100 - P_b) / G_sb), and %Gmm (the
specimen's density over the voidless mix's) is 100 phi_a (1 + b).
"""

from __future__ import annotations

import csv
import dataclasses
import math
from typing import Optional, Sequence, TextIO

import numpy as np

from gyrocomp import spec as spec_module
from gyrocomp.result import Result
from gyrocomp.v1 import spec_pb2

# Superpave's gyration levels for 3 to 30 million ESALs (AASHTO R 35, Table 1).
SUPERPAVE_LEVELS = {"N_initial": 8, "N_design": 100, "N_maximum": 160}


# The 12.5 mm nominal maximum size blend of the Superpave preset (sieve mm,
# percent passing; docs/lab.md gives its source), as in docs/examples/superpave_12_5.json.
SUPERPAVE_12_5_SIEVES: tuple[tuple[float, float], ...] = (
    (19.0, 100.0), (12.5, 95.0), (9.5, 89.0), (4.75, 63.0), (2.36, 39.0))


def gradation(sieves: Sequence[tuple[float, float]], cut_mm: float) -> dict:
    """The spec's ``gradation`` (JSON form) from (size mm, percent passing) pairs, largest first."""
    return {"sieves": [{"size_mm": float(size), "percent_passing": float(passing)} for size, passing in sieves],
            "cut_mm": float(cut_mm)}


def superpave_spec(n_design: int = 100, cut_mm: float = 2.36,
                   sieves: Sequence[tuple[float, float]] = SUPERPAVE_12_5_SIEVES, **params: object) -> spec_pb2.JobSpec:
    """The Superpave preset: a 150 mm mold, 600 kPa, 1.16 deg, 30 rpm, N_design
    gyrations, the 12.5 mm blend cut at ``cut_mm``, a 115 mm specimen and the
    binder's compaction viscosity, 280 cP. ``params`` override fields as
    :func:`gyrocomp.build_spec`'s do (e.g. ``mold_diameter="100mm"``)."""
    preset = {"gyratory": {
        "gradation": gradation(sieves, cut_mm),
        "fill_height_mm": 115.0, "mold_diameter_mm": 150.0, "tilt_deg": 1.16, "speed_rpm": 30.0,
        "pressure_kpa": 600.0, "viscosity_cp": 280.0, "seed": 1, "gyrations": float(n_design)}}
    return spec_module.build_spec(preset, **params)


def binder_volume_ratio(binder_content_percent: float, binder_gravity: float = 1.03,
                        aggregate_gravity: float = 2.65) -> float:
    """V_binder / V_aggregate from P_b (% of the mix's mass) and the two gravities."""
    if not 0.0 <= binder_content_percent < 100.0:
        raise ValueError(f"binder_content_percent: {binder_content_percent!r}: allowed >= 0 and < 100 (% of the mix's mass)")
    for name, value in (("binder_gravity", binder_gravity), ("aggregate_gravity", aggregate_gravity)):
        if not (isinstance(value, (int, float)) and 0.5 <= value <= 10.0):
            raise ValueError(f"{name}: {value!r}: allowed >= 0.5 and <= 10 (specific gravity)")
    return (binder_content_percent / binder_gravity) / ((100.0 - binder_content_percent) / aggregate_gravity)


@dataclasses.dataclass(frozen=True)
class CompactorExport:
    """The per-gyration table and its summary."""

    gyration: np.ndarray       # N
    height_mm: np.ndarray      # to 0.1 mm
    vma_percent: np.ndarray    # voids in the mineral aggregate, 100 (1 - phi_a), phi_a = phi / (1 - f)
    gmm_percent: Optional[np.ndarray]  # 100 phi_a (1 + b); None without the binder content
    levels: dict[str, int]
    at_levels: dict[str, Optional[float]]  # %Gmm (VMA without binder) at each level; None: not reached
    slope_per_log_n: float     # d %Gmm / d log10 N (d VMA / d log10 N without binder), N >= 1
    binder_volume_ratio: Optional[float]
    fines_fraction: float = 0.0  # f, the fines below a gradation's cut (of the aggregate's volume); 0 without one
    overfilled_from: Optional[int] = None  # the first gyration where the fines exceed the spheres' voids

    def write_csv(self, file: TextIO) -> None:
        writer = csv.writer(file, lineterminator="\n")
        writer.writerow(["gyration", "height_mm", "vma_percent"] + (["gmm_percent"] if self.gmm_percent is not None else []))
        for k in range(len(self.gyration)):
            row = [int(self.gyration[k]), f"{self.height_mm[k]:.1f}", f"{self.vma_percent[k]:.2f}"]
            if self.gmm_percent is not None:
                row.append(f"{self.gmm_percent[k]:.2f}")
            writer.writerow(row)

    def summary(self) -> str:
        what = "%Gmm" if self.gmm_percent is not None else "VMA %"
        done = int(self.gyration[-1]) if len(self.gyration) else 0
        parts = [f"{name} = {n}: " + (f"{value:.2f}" if value is not None else f"not reached (the run did {done})")
                 for (name, n), value in zip(self.levels.items(), self.at_levels.values())]
        slope = "n/a (fewer than 2 gyrations)" if math.isnan(self.slope_per_log_n) else f"{self.slope_per_log_n:.3g}"
        text = f"{what} at " + "; ".join(parts) + f"\ndensification slope d {what} / d log10 N: {slope}"
        if self.fines_fraction > 0.0:
            text += (f"\nfines below the cut: {100 * self.fines_fraction:.1f}% of the aggregate's volume, "
                     "in the mastic: counted as aggregate, phi_a = phi / (1 - f)")
        if self.overfilled_from is not None:
            text += (f"\nwarning: from gyration {self.overfilled_from} the fines exceed the voids between the "
                     "spheres (phi_a > 1): cut the gradation finer")
        return text


def compactor_export(result: Result, binder_content_percent: Optional[float] = None, binder_gravity: float = 1.03,
                     aggregate_gravity: Optional[float] = None,
                     levels: Optional[dict[str, int]] = None) -> CompactorExport:
    """The export of a gyratory result. ``aggregate_gravity`` defaults to the
    spec's material density / 1000 (2.65 for the default 2650 kg/m^3)."""
    table = result.per_gyration
    if len(table) == 0:
        raise ValueError("the result has no per-gyration rows (a free scene, or a run that never loaded)")
    if aggregate_gravity is None:
        g = result.spec.gyratory
        density = g.material.density if g.material.HasField("density") else 2650.0
        aggregate_gravity = density / 1000.0
    b = None if binder_content_percent is None else binder_volume_ratio(binder_content_percent, binder_gravity,
                                                                        aggregate_gravity)
    fines = fines_fraction(result)
    phi = table.solid_fraction / (1.0 - fines)  # the whole aggregate's share, fines included
    vma = 100.0 * (1.0 - phi)
    gmm = None if b is None else 100.0 * phi * (1.0 + b)
    over = np.nonzero(phi > 1.0)[0]
    shown = gmm if gmm is not None else vma
    levels = dict(levels or SUPERPAVE_LEVELS)
    at = {name: (float(shown[table.gyration == n][0]) if (table.gyration == n).any() else None)
          for name, n in levels.items()}
    counted = table.gyration >= 1
    slope = (float(np.polyfit(np.log10(table.gyration[counted]), shown[counted], 1)[0])
             if counted.sum() >= 2 else math.nan)
    return CompactorExport(table.gyration, np.round(table.height * 1e3, 1), vma, gmm, levels, at, slope, b, fines,
                           int(table.gyration[over[0]]) if len(over) else None)


def fines_fraction(result: Result) -> float:
    """f: the volume share of the aggregate below the spec's gradation cut, which the
    run folded into the mastic (the result's ``fines.aggregate_fraction``); 0 without a gradation."""
    g = result.proto.gyratory
    return g.fines.aggregate_fraction if g.HasField("fines") else 0.0
