#!/usr/bin/env python3
"""The Superpave preset's cost per gyration (docs/lab.md), measured on a
small specimen of the same blend, cut, material, pressure and fluid, and
extrapolated to the preset's particle count.

The preset itself (docs/examples/superpave_12_5.json: ~33,000 spheres from
2.36 mm up in a 150 mm mold) takes hours to settle, so this runs the same
job in an 80 mm mold, 40 mm tall (about a tenth of the spheres), settles it
(at most --settle-max-s), and times a short window of stage IV. The time
step is the preset's (the same smallest sphere, material, pressure and
fluid bind it: checked), and the cost of a step grows with the particle
count, so

    core-hours per gyration = N_preset x (1 / n) / dt x (s per particle-step) / 3600.

Usage: bench/lab/superpave_cost.py build/server/gyrocomp-sim [--window-s 0.005]
(run it under `nice -n 19` on a shared machine; the CPU seconds it reports
are the child's own, which sharing the cores does not inflate as it does
the wall time).
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PRESET = ROOT / "docs" / "examples" / "superpave_12_5.json"
EXPECTED_SOLID_FRACTION = 0.6  # core's kExpectedSolidFraction: fill_height_mm sets N with it


def mean_sphere_volume_mm3(sieves: list[dict], cut: float) -> float:
    """The number mean of the sphere volume above the cut (core/scenes/gradation.cc's formula)."""
    def passing(d: float) -> float:
        if d >= sieves[0]["size_mm"]:
            return 100.0
        for big, small in zip(sieves, sieves[1:]):
            if d >= small["size_mm"]:
                w = math.log(d / small["size_mm"]) / math.log(big["size_mm"] / small["size_mm"])
                return small["percent_passing"] + w * (big["percent_passing"] - small["percent_passing"])
        return sieves[-1]["percent_passing"]

    coarse = 100.0 - passing(cut)
    count = 0.0  # spheres per mm^3 of simulated solid
    for big, small in zip(sieves, sieves[1:]):
        upper, lower = big["size_mm"], max(small["size_mm"], cut)
        if upper <= cut:
            break
        share = (passing(upper) - passing(lower)) / coarse
        if share > 0:
            count += share * (lower ** -3 - upper ** -3) / 3.0 / (math.pi / 6.0 * math.log(upper / lower))
    return 1.0 / count


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sim", help="the gyrocomp-sim binary")
    parser.add_argument("--mold-mm", type=float, default=80.0)
    parser.add_argument("--height-mm", type=float, default=40.0)
    parser.add_argument("--window-s", type=float, default=0.005, help="stage IV time measured, s")
    parser.add_argument("--settle-max-s", type=float, default=0.3)
    args = parser.parse_args()

    preset = json.loads(PRESET.read_text())["gyratory"]
    spec = dict(preset)
    spec.update(mold_diameter_mm=args.mold_mm, fill_height_mm=args.height_mm, gyrations=0,
                duration=args.window_s, settle_max_time=args.settle_max_s)
    with tempfile.TemporaryDirectory() as tmp:
        spec_path, out_path = Path(tmp) / "spec.json", Path(tmp) / "result.json"
        spec_path.write_text(json.dumps({"gyratory": spec}))
        start = time.monotonic()
        run = subprocess.run([args.sim, "--spec", str(spec_path), "--out", str(out_path)],
                             capture_output=True, text=True)
        wall = time.monotonic() - start
        cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
        if run.returncode != 0:
            print(run.stdout, run.stderr, file=sys.stderr)
            return 1
        result = json.loads(out_path.read_text())
    g = result.get("gyratory", result)
    n = int(g["particle_count"])
    dt = float(g["statistics"]["time_step"]["time_step"])
    stages = {s["name"]: s for s in g["stages"]}
    iv = stages["load_and_gyrate"]
    steps_iv = args.window_s / dt
    ns_iv = 1e9 * float(iv["wall_seconds"]) / (steps_iv * n)
    prep_wall = sum(float(stages[k]["wall_seconds"]) for k in ("fill", "settle", "tilt"))
    cpu_s = cpu.ru_utime + cpu.ru_stime

    d_mold = preset["mold_diameter_mm"]
    n_preset = round(EXPECTED_SOLID_FRACTION * math.pi * (d_mold / 2) ** 2 * preset["fill_height_mm"]
                     / mean_sphere_volume_mm3(preset["gradation"]["sieves"], preset["gradation"]["cut_mm"]))
    steps_per_gyration = 60.0 / preset["speed_rpm"] / dt
    # Wall seconds on a shared machine overstate the work; scale by the run's CPU / wall.
    cpu_share = min(1.0, cpu_s / wall)
    hours_per_gyration = n_preset * steps_per_gyration * ns_iv * 1e-9 * cpu_share / 3600.0
    n_design = preset["gyrations"]
    print(f"measured: N = {n} in a {args.mold_mm:g} mm mold, {args.height_mm:g} mm tall; dt = {dt:.4g} s "
          f"(bound by {g['statistics']['time_step'].get('binding', '?')})")
    print(f"  stages I-III: {prep_wall:.1f} s wall (settled at t = {float(stages['settle']['end_time']):.3f} s: "
          f"{stages['settle'].get('note', '')})")
    print(f"  stage IV: {args.window_s:g} s = {steps_iv:.0f} steps in {float(iv['wall_seconds']):.1f} s wall: "
          f"{ns_iv:.1f} ns per particle-step (wall)")
    print(f"  the whole run: {wall:.1f} s wall, {cpu_s:.1f} s CPU (CPU / wall {cpu_s / wall:.2f})")
    print(f"preset: N = {n_preset} (150 mm mold, {preset['fill_height_mm']:g} mm at phi 0.6), "
          f"{steps_per_gyration:.3g} steps per gyration at {preset['speed_rpm']:g} rpm")
    print(f"  cost: {hours_per_gyration:.3g} core-hours per gyration "
          f"({ns_iv * cpu_share:.1f} ns per particle-step of CPU), {n_design:g} gyrations (N_design): "
          f"{hours_per_gyration * n_design:.3g} core-hours, plus stages I-III")
    return 0


if __name__ == "__main__":
    sys.exit(main())
