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
  window" with its reason; none fails.

usage: default_job_test.py GYROCOMP_SIM
"""

import json
import math
import subprocess
import sys
import tempfile


def main() -> int:
    sim = sys.argv[1]
    with tempfile.TemporaryDirectory() as out:
        path = f"{out}/result.json"
        run = subprocess.run([sim, "--default", "--out", path], capture_output=True, text=True)
        print(run.stderr[-3000:])
        assert run.returncode == 0, f"gyrocomp-sim --default exited {run.returncode}"
        result = json.load(open(path))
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
