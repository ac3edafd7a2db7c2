#!/usr/bin/python3
"""Run time against error for the default gyratory job (issue 6, item 3).

Writes one spec per numerical setting (the default job, reduced in duration
as stated below), runs `gyrocomp-sim` on each one at a time, reads the curve
CSVs and prints, for every setting: the CPU seconds of the process, the
speed-up against the reference, the largest and the RMS |phi error| after
the loading transient, and whether the setting is on the Pareto front of
(CPU time, largest error).

Usage:
  bench/accuracy/accuracy_study.py run [--only NAME ...]   # run what is missing
  bench/accuracy/accuracy_study.py table                    # print the table

Runs are cached in the work directory (default /tmp/gyrocomp-accuracy, or
$GYROCOMP_ACCURACY_DIR): a setting whose result exists is not run again.
The binary is $GYROCOMP_SIM (default build-acc/server/gyrocomp-sim).

Run time is the CPU time (user + system) of the gyrocomp-sim process, from
resource.getrusage(RUSAGE_CHILDREN), not wall time: the machine is shared.

Only the standard library and numpy.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SIM = Path(os.environ.get("GYROCOMP_SIM", ROOT / "build-acc" / "server" / "gyrocomp-sim"))
WORK = Path(os.environ.get("GYROCOMP_ACCURACY_DIR", "/tmp/gyrocomp-accuracy"))

D = 2e-3  # mean diameter, m

# The default job (docs/examples/default.json) with the reductions of the
# study: 0.03 s of stage IV (10 ms load ramp + 20 ms), sampled every 0.5 ms,
# settling until KE < 1e-3 N m g d (instead of 1e-4) and a 10 ms tilt
# (instead of 20 ms). The same seed everywhere.
BASE = {
    "mean_diameter_mm": 2,
    "material": {
        "name": "stone",
        "youngs_modulus": 30e9,
        "poisson_ratio": 0.2,
        "density": 2650,
        "friction": 0.2,
        "restitution": 0.5,
    },
    "particle_count": 1000,
    "mold_diameter_mm": 20,
    "tilt_deg": 0.25,
    "speed_rpm": 30,
    "pressure_kpa": 100,
    "viscosity_cp": 100,
    "rayleigh_fraction": 0.2,
    "stiffness_scale": 0.05,
    "seed": 1,
    "duration": 0.03,
    "sample_interval": 0.0005,
    "settle_energy_ratio": 1e-3,
    "tilt_time": 0.01,
}
LOAD_TIME = 0.01   # the default load_time, s
T_AFTER = 0.015    # "after the loading transient": t >= load_time + 5 ms

# name -> overrides of BASE. The reference is first; order = run order.
SETTINGS: dict[str, dict] = {
    "ref  E x1    f=0.05": {"stiffness_scale": 1.0, "rayleigh_fraction": 0.05},
    "def  E x0.05 f=0.2": {},
    "def  E x0.05 f=0.2 threads=2": {"threads": 2},  # the chaos floor, not a speed setting
    "E x0.05 f=0.1": {"rayleigh_fraction": 0.1},
    "E x1    f=0.2": {"stiffness_scale": 1.0, "rayleigh_fraction": 0.2},
    "E x0.01 f=0.2": {"stiffness_scale": 0.01},
    "E x0.2  f=0.2": {"stiffness_scale": 0.2},
    "E x0.05 f=0.2 skin 0.05d": {"skin": 0.05 * D},
    "E x0.05 f=0.2 skin 0.2d": {"skin": 0.2 * D},
    "E x0.05 f=0.2 skin 0.5d": {"skin": 0.5 * D},
    "E x0.05 f=0.15": {"rayleigh_fraction": 0.15},
    "E x0.05 f=0.3": {"rayleigh_fraction": 0.3},
    "E x0.05 f=0.4": {"rayleigh_fraction": 0.4},
    "E x1    f=0.3": {"stiffness_scale": 1.0, "rayleigh_fraction": 0.3},
    "E x0.2  f=0.2 threads=2": {"stiffness_scale": 0.2, "threads": 2},  # its packing scatter
    # Not run in the recorded study (time): "E x0.05 f=0.05" (f below 0.1
    # moved phi by 1e-5 at E x0.05) and "E x1 f=0.1".
}
# Under load the loaded-contact bound caps the step below 0.17 t_R at E x0.05
# (and the settling step is bound by the fall there), so f = 0.3 and 0.4 run
# bit for bit as f = 0.2; at E x1 the cap is near f = 0.28, and f = 0.4
# (= f = 0.3) is left out.
REFERENCE = "ref  E x1    f=0.05"
FLOOR = "def  E x0.05 f=0.2 threads=2"
NOT_SETTINGS = {FLOOR, "E x0.2  f=0.2 threads=2"}  # scatter estimates, not off the front


def slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in ".=" else "_" for c in name).strip("_")


def spec_for(name: str) -> dict:
    spec = dict(BASE)
    spec.update(SETTINGS[name])
    return {"gyratory": spec}


def run_one(name: str) -> None:
    d = WORK / slug(name)
    d.mkdir(parents=True, exist_ok=True)
    meta_path = d / "meta.json"
    if meta_path.exists():
        return
    spec_path = d / "spec.json"
    spec_path.write_text(json.dumps(spec_for(name), indent=1))
    cmd = [str(SIM), "--spec", str(spec_path), "--out", str(d / "result.json"),
           "--curve-csv", str(d / "curve.csv")]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.monotonic()
    with open(d / "stderr.txt", "w") as err:
        rc = subprocess.call(cmd, stdout=subprocess.DEVNULL, stderr=err)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    meta = {"name": name, "rc": rc, "cpu_s": cpu, "wall_s": time.monotonic() - wall,
            "command": " ".join(cmd)}
    meta_path.write_text(json.dumps(meta, indent=1))
    print(f"{name}: rc {rc}, {cpu:.1f} CPU s", flush=True)


def load(name: str) -> dict | None:
    d = WORK / slug(name)
    if not (d / "meta.json").exists():
        return None
    meta = json.loads((d / "meta.json").read_text())
    if meta["rc"] != 0:
        return {"meta": meta, "failed": True}
    result = json.loads((d / "result.json").read_text())
    with open(d / "curve.csv") as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["t_s"]) for r in rows])
    phi = np.array([float(r["solid_fraction"]) for r in rows])
    return {"meta": meta, "failed": False, "t": t, "phi": phi,
            "dphi_e": result["elastic"]["delta_phi"],
            "dt": result["statistics"]["time_step"]["time_step"],
            "binding": result["statistics"]["time_step"]["binding"],
            "skin": SETTINGS[name].get("skin", 0.0),
            "scale": spec_for(name)["gyratory"]["stiffness_scale"],
            "builds": int(result["statistics"]["neighbor_builds"]),
            "phi0": phi[0]}


def pareto(points: list[tuple[float, float]]) -> list[bool]:
    """True where no other point is at least as good in both and better in one."""
    on = []
    for i, (c, e) in enumerate(points):
        dominated = any((c2 <= c and e2 <= e) and (c2 < c or e2 < e)
                        for j, (c2, e2) in enumerate(points) if j != i)
        on.append(not dominated)
    return on


def table() -> None:
    ref = load(REFERENCE)
    if ref is None or ref["failed"]:
        sys.exit("the reference has not run (or failed)")
    mask = ref["t"] >= T_AFTER - 1e-9
    tr = ref["t"][mask]
    pr = ref["phi"][mask]
    rows = []
    for name in SETTINGS:
        r = load(name)
        if r is None:
            continue
        if r["failed"]:
            rows.append((name, r["meta"]["cpu_s"], None))
            continue
        raw = np.interp(tr, r["t"], r["phi"]) - pr
        # Elastic correction (docs/physics.md section 7) added back: the softened
        # packing overlaps more; swap its Delta phi_e for the real material's.
        corr = raw - r["dphi_e"] + ref["dphi_e"]
        rows.append((name, r["meta"]["cpu_s"], {
            "raw_max": float(np.max(np.abs(raw))), "raw_rms": float(np.sqrt(np.mean(raw**2))),
            "raw_mean": float(np.mean(raw)),
            "cor_max": float(np.max(np.abs(corr))), "cor_rms": float(np.sqrt(np.mean(corr**2))),
            "dt": r["dt"], "binding": r["binding"], "scale": r["scale"], "builds": r["builds"],
            "phi0": r["phi0"] - ref["phi0"]}))
    # Runs whose curves are bit for bit the same did the same computation (at
    # E x0.05, f = 0.2, 0.3, 0.4 all run at the capped step); their CPU times
    # differ only by the machine's noise, so each gets the group's median.
    curves = {n: load(n) for n, _, m in rows if m is not None}
    measured = list(rows)
    for i, (n, c, m) in enumerate(measured):
        if m is None:
            continue
        same = [c2 for n2, c2, m2 in measured if m2 is not None
                and len(curves[n2]["phi"]) == len(curves[n]["phi"])
                and np.array_equal(curves[n2]["phi"], curves[n]["phi"])]
        if len(same) > 1:
            m["cpu_spread"] = (min(same), max(same))
            rows[i] = (n, float(np.median(same)), m)
    ref_cpu = ref["meta"]["cpu_s"]
    # The front is over the real settings (the threads=2 floor is not one)
    # and how their phi is read: raw, or -- when softened -- with the elastic
    # correction swapped back to the real material (docs/physics.md section 7).
    cand = []
    for n, c, m in rows:
        if m is None or n in NOT_SETTINGS:
            continue
        cand.append((n + " [raw]", c, m["raw_max"]))
        if m["scale"] < 1:
            cand.append((n + " [corrected]", c, m["cor_max"]))
    on = pareto([(c, e) for _, c, e in cand])
    front = {}
    for (n, _, _), f in zip(cand, on):
        base_name = n.rsplit(" [", 1)[0]
        front[base_name] = front.get(base_name, False) or f
    print(f"reference: {REFERENCE}, {ref_cpu:.0f} CPU s, dt {ref['dt']:.3g} s; "
          f"errors over t in [{T_AFTER}, {tr[-1]:.3f}] s ({len(tr)} samples); "
          f"Delta phi_e at full stiffness {ref['dphi_e']:.5f}")
    hdr = (f"{'setting':30} {'dt (s)':>9} {'bind':>8} {'CPU s':>7} {'speed-up':>8} "
           f"{'max|err| raw':>12} {'rms raw':>8} {'mean raw':>8} {'max|err| corr':>13} {'rms corr':>8} "
           f"{'phi0-ref':>9} {'front':>5}")
    print(hdr)
    for name, cpu, m in rows:
        if m is None:
            print(f"{name:30} {'':>9} {'':>8} {cpu:7.1f}  FAILED (see its stderr.txt)")
            continue
        corr = (f"{m['cor_max']:13.5f} {m['cor_rms']:8.5f}" if m["scale"] < 1
                else f"{'(= raw)':>13} {'':>8}")
        mark = "yes" if front.get(name) else ("n/a" if name in NOT_SETTINGS else "no")
        print(f"{name:30} {m['dt']:9.3g} {m['binding'][:8]:>8} {cpu:7.1f} {ref_cpu / cpu:8.1f} "
              f"{m['raw_max']:12.5f} {m['raw_rms']:8.5f} {m['raw_mean']:8.5f} {corr} {m['phi0']:9.5f} {mark:>5}")
    base, floor = load("def  E x0.05 f=0.2"), load(FLOOR)
    if base and floor and not base["failed"] and not floor["failed"]:
        # Two runs that differ only in the summation order (1 vs 2 threads):
        # the chaos floor, i.e. how far two packings of the same protocol drift.
        diff = np.interp(tr, floor["t"], floor["phi"]) - np.interp(tr, base["t"], base["phi"])
        print(f"chaos floor (default, 1 vs 2 threads): max |dphi| {np.max(np.abs(diff)):.5f}, "
              f"rms {np.sqrt(np.mean(diff**2)):.5f}, at t = 0: {floor['phi0'] - base['phi0']:.5f}")
    for name, cpu, m in rows:
        if m is not None and "cpu_spread" in m:
            print(f"  {name}: bit-identical to others; CPU s is their median "
                  f"(measured {m['cpu_spread'][0]:.1f} to {m['cpu_spread'][1]:.1f})")
    print("Pareto front (CPU s against max |err| of phi as read):")
    for (n, c, e), f in zip(cand, on):
        if f:
            print(f"  {n:42} {c:7.1f} CPU s  x{ref_cpu / c:5.1f}  max|err| {e:.5f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["run", "table"])
    ap.add_argument("--only", nargs="*", help="settings to run (default: all)")
    args = ap.parse_args()
    if args.what == "run":
        for name in args.only or SETTINGS:
            run_one(name)
    table()


if __name__ == "__main__":
    main()
