#!/usr/bin/python3
"""Stability stress tests at full size (issue 6, item 4): the slow cases.

The fast, small versions run in CI (tests/core/stability_test.cc). Here the
default job itself (docs/examples/default.json: 1000 particles, E x0.05,
rayleigh_fraction 0.2, 100 kPa, 30 rpm, 100 cP) is pushed to the letter's
extremes and to too-large time steps, for a shorter time (`--duration`,
default 0.05 s of stage IV, sampled every 1 ms). Every case must either
finish stable -- every CSV value finite, 0.45 < phi < 0.72, the largest
overlap / R under the guard, the mean plate pressure after the ramp within
3% of sigma_n, the kinetic energy under 1e-3 sigma A H -- or be stopped by a
guard (exit code 3) whose reason is printed, or be refused by validation
(exit code 2) naming the field. A hand-set time_step that runs "stable"
must also end within 0.01 in phi of the default job's curve.

Usage: bench/stability/run_stability.py [--duration S] [--only NAME ...]
Work directory: $GYROCOMP_STABILITY_DIR (default /tmp/gyrocomp-stability);
a case whose outcome exists there is not run again. Binary: $GYROCOMP_SIM
(default build-acc/server/gyrocomp-sim). CPU time from getrusage.
Standard library only.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import resource
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SIM = Path(os.environ.get("GYROCOMP_SIM", ROOT / "build-acc" / "server" / "gyrocomp-sim"))
WORK = Path(os.environ.get("GYROCOMP_STABILITY_DIR", "/tmp/gyrocomp-stability"))
DEFAULT_JOB = ROOT / "docs" / "examples" / "default.json"

# The automatic stage-IV step of the default job (binding: "loaded"), s.
DEFAULT_DT = 9.52979530060378e-07

CASES: dict[str, dict] = {
    "default job": {},
    "1000 kPa dry, E x0.05": {"pressure_kpa": 1000, "viscosity_cp": 0},
    "1000 kPa dry, E x0.3": {"pressure_kpa": 1000, "viscosity_cp": 0, "stiffness_scale": 0.3},
    "10 kPa, 1000 cP": {"pressure_kpa": 10, "viscosity_cp": 1000},
    "100 rpm": {"speed_rpm": 100},
    "1.25 deg": {"tilt_deg": 1.25},
    "time_step 2x": {"time_step": 2 * DEFAULT_DT},
    "time_step 5x": {"time_step": 5 * DEFAULT_DT},
    "time_step 20x": {"time_step": 20 * DEFAULT_DT},
    "rayleigh_fraction 1": {"rayleigh_fraction": 1.0},
    "rayleigh_fraction 1.5": {"rayleigh_fraction": 1.5},
}


def slug(name: str) -> str:
    return "".join(c if c.isalnum() or c == "." else "_" for c in name)


def check_curve(path: Path, spec: dict) -> str:
    """'' when the curve is sane, else what is wrong."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return "empty curve"
    for r in rows:
        if not all(math.isfinite(float(v)) for v in r.values()):
            return f"non-finite value at t = {r['t_s']}"
    g = spec["gyratory"]
    sigma = g["pressure_kpa"]
    load_time = g.get("load_time", 0.01)
    late = [r for r in rows if float(r["t_s"]) >= load_time + 0.5 * (g["duration"] - load_time)]
    phis = [float(r["solid_fraction"]) for r in rows]
    if not 0.45 < min(phis) <= max(phis) < 0.72:
        return f"phi out of (0.45, 0.72): {min(phis):.4f} .. {max(phis):.4f}"
    over = max(float(r["max_overlap_ratio"]) for r in rows)
    if over >= 0.05:
        return f"max overlap / R {over:.4f}"
    p = sum(float(r["pressure_kpa"]) for r in late) / len(late)
    if abs(p / sigma - 1) > 0.03:
        return f"mean late pressure {p:.2f} kPa for {sigma} kPa"
    d = g["mold_diameter_mm"] * 1e-3
    work = sigma * 1e3 * math.pi * d * d / 4 * float(rows[-1]["height_mm"]) * 1e-3
    ke = max(float(r["kinetic_energy_j"]) for r in late)
    if ke > 1e-3 * work:
        return f"late kinetic energy {ke:.3g} J > 1e-3 sigma A H"
    return ""


def run_case(name: str, duration: float) -> dict:
    d = WORK / slug(name)
    d.mkdir(parents=True, exist_ok=True)
    out = d / "outcome.json"
    if out.exists():
        o = json.loads(out.read_text())
        if o["rc"] == 0 and "final_phi" not in o:  # written before final_phi was kept
            o["final_phi"] = json.loads((d / "result.json").read_text())["samples"][-1][
                "solid_fraction"]
        return o
    spec = json.loads(DEFAULT_JOB.read_text())
    spec["gyratory"].update({"duration": duration, "sample_interval": 1e-3})
    spec["gyratory"].update(CASES[name])
    (d / "spec.json").write_text(json.dumps(spec, indent=1))
    cmd = [str(SIM), "--spec", str(d / "spec.json"), "--out", str(d / "result.json"),
           "--curve-csv", str(d / "curve.csv")]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(d / "stderr.txt", "w") as err:
        rc = subprocess.call(cmd, stdout=subprocess.DEVNULL, stderr=err)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    o = {"name": name, "rc": rc, "cpu_s": round(cpu, 1), "command": " ".join(cmd)}
    if rc == 0:
        problem = check_curve(d / "curve.csv", spec)
        r = json.loads((d / "result.json").read_text())
        last = r["samples"][-1]
        o["outcome"] = "STABLE" if not problem else "WRONG: " + problem
        o["final_phi"] = last["solid_fraction"]
        o["detail"] = (f"dt {r['statistics']['time_step']['time_step']:.3g} s "
                       f"({r['statistics']['time_step']['binding']}), phi {last['solid_fraction']:.4f}, "
                       f"max overlap/R {last['max_overlap_ratio']:.4f}")
    elif rc == 3:
        r = json.loads((d / "result.json").read_text())
        bad = [s["t"] for s in r["samples"]
               if not all(isinstance(v, (int, float)) and math.isfinite(v)
                          for v in s.values() if not isinstance(v, (str, dict, list)))]
        o["outcome"] = "STOPPED by guard '" + r["failure"]["guard"] + "'"
        o["detail"] = r["failure"].get("message", "") + (
            f"; NON-FINITE partial samples at {bad[:3]}" if bad else "")
    elif rc == 2:
        o["outcome"] = "REFUSED by validation"
        o["detail"] = " ".join((d / "stderr.txt").read_text().split("\n")[1:]).strip()
    else:
        o["outcome"] = f"ERROR rc {rc}"
        o["detail"] = (d / "stderr.txt").read_text()[-300:]
    out.write_text(json.dumps(o, indent=1))
    return o


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=0.05)
    ap.add_argument("--only", nargs="*")
    args = ap.parse_args()
    names = args.only or list(CASES)
    if any("time_step" in CASES[n] for n in names) and "default job" not in names:
        names.insert(0, "default job")  # the curve the too-large steps must match
    base = None
    for name in names:
        o = run_case(name, args.duration)
        if name == "default job":
            base = o.get("final_phi")
        elif "time_step" in CASES[name] and o["outcome"] == "STABLE" and base is not None:
            # Stable is not enough: the curve must still be the default job's,
            # within the spread of packings (about 0.002 at N = 1000).
            if abs(o["final_phi"] - base) > 0.01:
                o["outcome"] = (f"WRONG: final phi {o['final_phi']:.4f}, the default job's "
                                f"{base:.4f} (silently wrong curve)")
        print(f"| {name} | {o['outcome']} | {o['cpu_s']} | {o['detail']} |", flush=True)


if __name__ == "__main__":
    main()
