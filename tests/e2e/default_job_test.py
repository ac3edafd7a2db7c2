"""The newcomer's first result shows both of the letter's stages (issue 25).

Runs the real default job (gyrocomp-sim --default, a few minutes on one
core) and checks what README promises of it:

- the rapid rise under the load, then a slow growth after the loading
  transient that stands above the noise. The threshold: 1e-3, half the
  seed-to-seed scatter of phi between packings of one spec (about 2e-3,
  PHYSICS.md section 5), so the slow stage is not a detail smaller than
  what another packing would change; and 20 times the sample-to-sample
  noise of phi (rms of successive differences, about 7e-6 here);
- a creep slope d phi / d ln t more than 3 standard errors above 0;
- phi of the core region in every sample, denser than the whole;
- every law fitted is identified or marked "not identifiable on this
  window" with its reason; none fails;
- its snapshots (the three stage ends and t = 0, 0.1 s, 0.6 s) open in
  VTK's XML PolyData reader (ParaView's) through the .pvd series, and in
  ASE's LAMMPS dump reader (OVITO's format), with every particle inside
  the mold and the specimen lower once loaded (issue 22).

usage: default_job_test.py GYROCOMP_SIM
"""

import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "client", "python"))
from snapshot_readers import point_array, points, read_lammps, read_pvd  # noqa: E402


def check_snapshots(folder: str, count: int, mold_diameter: float) -> None:
    datasets = read_pvd(f"{folder}/default.pvd")
    times = sorted({t for t, _, _ in datasets})
    # fill and settle before loading (t < 0); the tilt's end is t = 0, listed once.
    assert len(times) == 5 and times[0] < times[1] < 0, times
    assert [round(t, 4) for t in times[2:]] == [0.0, 0.1, 0.6], times
    particles = [d for _, part, d in sorted(datasets, key=lambda x: (x[0], x[1])) if part == 0]
    for data in particles:
        assert data.GetNumberOfPoints() == count
        xyz = points(data)
        assert (abs(xyz[:, 0]) < mold_diameter / 2).all() and (abs(xyz[:, 1]) < mold_diameter / 2).all()
        assert (point_array(data, "radius") > 0).all()
    frames = read_lammps(f"{folder}/default.dump")
    assert len(frames) == 6 and all(len(f) == count for f in frames)
    # The fill is tall and loose; loaded, the specimen is lower.
    assert frames[0].get_positions()[:, 2].max() > 1.5 * frames[-1].get_positions()[:, 2].max()
    print(f"snapshots: {len(times)} time steps in the .pvd, {len(frames)} LAMMPS frames of {count} particles")


def main() -> int:
    sim = sys.argv[1]
    with tempfile.TemporaryDirectory() as out:
        path = f"{out}/result.json"
        run = subprocess.run([sim, "--default", "--out", path, "--vtk", f"{out}/snap/default.pvd",
                              "--lammps", f"{out}/snap/default.dump"], capture_output=True, text=True)
        print(run.stderr[-3000:])
        assert run.returncode == 0, f"gyrocomp-sim --default exited {run.returncode}"
        result = json.load(open(path))
        check_snapshots(f"{out}/snap", result["particle_count"], result["mold_diameter"])
    samples = result["samples"]
    fits = result["fits"]
    t = [s.get("t", 0.0) for s in samples]
    phi = [s["solid_fraction"] for s in samples]
    core = [float(s.get("core_solid_fraction", "NaN")) for s in samples]

    # Stage i: the rapid rise under the load.
    start = fits["fit_start"]
    first_after = next(k for k, v in enumerate(t) if v >= start)
    loading_rise = phi[first_after] - phi[0]
    assert loading_rise > 0.01, f"the load compacts by only {loading_rise:.4f}"

    # Stage ii: the slow growth after it, above the noise.
    slow_rise = phi[-1] - phi[first_after]
    steps = [b - a for a, b in zip(phi[first_after:], phi[first_after + 1:])]
    noise = math.sqrt(sum(d * d for d in steps) / len(steps))
    threshold = max(1e-3, 20.0 * noise)
    print(f"loading rise {loading_rise:.5f}; slow rise after t = {start:.4g} s: {slow_rise:.5f} "
          f"(threshold {threshold:.5f}, sample-to-sample noise {noise:.2g})")
    assert slow_rise > threshold, f"the slow stage rises by {slow_rise:.5f}, not above {threshold:.5f}"
    creep = fits["creep"]
    assert float(creep["slope"]) > 3.0 * float(creep["standard_error"]), creep

    # Both phis in every sample.
    assert all(math.isfinite(c) for c in core), "a sample without the core's phi"
    assert all(c > p for c, p in zip(core, phi)), "the core is not denser than the whole"

    # Fits: identified, or not identifiable with its reason; never failed.
    for law in fits["laws"]:
        if law.get("identifiable"):
            continue
        message = law.get("message", "")
        assert message.startswith("not identifiable on this window"), (law["law"], message)
        assert all(math.isfinite(float(p["value"])) for p in law["parameters"]), law["law"]
        print(f"{law['law']}: {message}")
    print("default_job_test: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
