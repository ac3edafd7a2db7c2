"""A compactor's per-gyration export, as a pavement lab reads one: for each
gyration the specimen height (mm, to 0.1 mm), VMA and, given the binder
content, %Gmm; the %Gmm at N_initial / N_design / N_maximum; and the
densification slope per log10 of the gyrations (docs/lab.md).

The simulated spheres stand for the aggregate, so the solid fraction phi is
the aggregate's volume fraction of the specimen: VMA = 100 (1 - phi). The
binder fills part of the voids: with b = V_binder / V_aggregate from the
binder content P_b (% of the mix's mass), its specific gravity G_b and the
aggregate's G_sb, b = (P_b / G_b) / ((100 - P_b) / G_sb), and %Gmm (the
specimen's density over the voidless mix's) is 100 phi (1 + b).
"""

from __future__ import annotations

import csv
import dataclasses
import math
from typing import Optional, TextIO

import numpy as np

from gyrocomp.result import Result

# Superpave's gyration levels for 3 to 30 million ESALs (AASHTO R 35, Table 1).
SUPERPAVE_LEVELS = {"N_initial": 8, "N_design": 100, "N_maximum": 160}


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
    vma_percent: np.ndarray    # voids in the mineral aggregate, 100 (1 - phi)
    gmm_percent: Optional[np.ndarray]  # 100 phi (1 + b); None without the binder content
    levels: dict[str, int]
    at_levels: dict[str, Optional[float]]  # %Gmm (VMA without binder) at each level; None: not reached
    slope_per_log_n: float     # d %Gmm / d log10 N (d VMA / d log10 N without binder), N >= 1
    binder_volume_ratio: Optional[float]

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
        return f"{what} at " + "; ".join(parts) + f"\ndensification slope d {what} / d log10 N: {slope}"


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
    phi = table.solid_fraction
    vma = 100.0 * (1.0 - phi)
    gmm = None if b is None else 100.0 * phi * (1.0 + b)
    shown = gmm if gmm is not None else vma
    levels = dict(levels or SUPERPAVE_LEVELS)
    at = {name: (float(shown[table.gyration == n][0]) if (table.gyration == n).any() else None)
          for name, n in levels.items()}
    counted = table.gyration >= 1
    slope = (float(np.polyfit(np.log10(table.gyration[counted]), shown[counted], 1)[0])
             if counted.sum() >= 2 else math.nan)
    return CompactorExport(table.gyration, np.round(table.height * 1e3, 1), vma, gmm, levels, at, slope, b)
