#!/usr/bin/python3
"""Run time against error for the default gyratory job (issue 6, item 3).

Writes one spec per numerical setting (the default job, reduced in duration
as stated below), runs `gyrocomp-sim` on each one at a time, reads the curve
CSVs and prints, for every setting: the CPU seconds of the process, the
speed-up against the reference, the largest and the RMS |phi error| after
the loading transient, and whether the setting is on the Pareto front of
(CPU time, largest error). Settings that change only stage IV (the
lubrication range `lubrication_cutoff_max_d` below 1, issue 24 item 3a, and
the single-precision lubrication law `lubrication_single_precision`, 3b) are
also compared with their exact sibling: the same setting with the knob
off, which settles the same packing.

Usage:
  bench/accuracy/accuracy_study.py run [--only NAME ...]   # run what is missing
  bench/accuracy/accuracy_study.py table                    # print the tables
  bench/accuracy/accuracy_study.py plot [--out PNG]         # the Pareto plot

Runs are cached in the work directory (default /tmp/gyrocomp-accuracy, or
$GYROCOMP_ACCURACY_DIR): a setting whose result exists is not run again.
The binary is $GYROCOMP_SIM (default build-acc/server/gyrocomp-sim).

Run time is the CPU time (user + system) of the gyrocomp-sim process, from
resource.getrusage(RUSAGE_CHILDREN), not wall time: the machine is shared.
The CPU time of stage IV alone (loading and gyration) is read from the
process's /proc/PID/stat as the stages end (bench/sim_cpu.py).

Only the standard library and numpy (matplotlib for `plot`).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
from sim_cpu import run_sim  # noqa: E402

SIM = Path(os.environ.get("GYROCOMP_SIM", ROOT / "build-acc" / "server" / "gyrocomp-sim"))
WORK = Path(os.environ.get("GYROCOMP_ACCURACY_DIR", "/tmp/gyrocomp-accuracy"))

D = 2e-3  # mean diameter, m

# The default job (docs/examples/default.json) with the reductions of the
# study: 0.03 s of stage IV (10 ms load ramp + 20 ms), sampled every 0.5 ms,
# settling until KE < 1e-3 N m g d (instead of 1e-4) and a 10 ms tilt
# (instead of 20 ms). The same seed everywhere. The 10 ms ramp was the
# default load_time when the study was first run (2026-12-14); the default is
# 2 tau_i since 2026-12-18, so it is set here, and the runs stay those of the
# recorded table.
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
    "load_time": 0.01,
}
LOAD_TIME = 0.01   # the study's load_time, s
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
    # A smaller step in stage IV from the same settled packing (the settling
    # step is bound by the fall, not by f): how far a change of stage IV alone
    # moves phi when it should not -- the floor of the knobs' comparison.
    "E x0.2  f=0.1": {"stiffness_scale": 0.2, "rayleigh_fraction": 0.1},
    # Not run in the recorded study (time): "E x0.05 f=0.05" (f below 0.1
    # moved phi by 1e-5 at E x0.05) and "E x1 f=0.1".
    #
    # The lubrication range h_max / d below the letter's 1 (issue 24, item 3a),
    # on the reduced study's numerics (E x0.2, f = 0.2) and on the default
    # job's (E x0.05). h_max must exceed h_min = 0.1 d, so 0.15 is the
    # shortest range tried. Each is compared with its exact sibling (KNOB).
    "E x0.2  f=0.2 hmax 0.5d": {"stiffness_scale": 0.2, "lubrication_cutoff_max_d": 0.5},
    "E x0.2  f=0.2 hmax 0.25d": {"stiffness_scale": 0.2, "lubrication_cutoff_max_d": 0.25},
    "E x0.2  f=0.2 hmax 0.15d": {"stiffness_scale": 0.2, "lubrication_cutoff_max_d": 0.15},
    "E x0.05 f=0.2 hmax 0.5d": {"lubrication_cutoff_max_d": 0.5},
    "E x0.05 f=0.2 hmax 0.25d": {"lubrication_cutoff_max_d": 0.25},
    "E x0.05 f=0.2 hmax 0.15d": {"lubrication_cutoff_max_d": 0.15},
    # The pair lubrication law in single precision (issue 24, item 3b), on
    # the same two numerics, each against its exact sibling.
    "E x0.2  f=0.2 single": {"stiffness_scale": 0.2, "lubrication_single_precision": True},
    "E x0.05 f=0.2 single": {"lubrication_single_precision": True},
}
# Knobs that act in stage IV only (the fluid is off while the packing
# settles, `settle_in_fluid` false): a run with one differs from its exact
# sibling -- the same overrides without the knob, i.e. the knob off -- in
# stage IV alone, from the same settled packing.
KNOBS = ("lubrication_cutoff_max_d", "lubrication_single_precision")
# Pairs that differ in stage IV's step alone (rayleigh_fraction): the floor
# of a stage-IV-only comparison, printed when both have run and settled the
# same packing.
STAGE_IV_FLOORS = (("E x0.2  f=0.1", "E x0.2  f=0.2"), ("E x0.05 f=0.1", "def  E x0.05 f=0.2"))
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


def exact_sibling(name: str, settings: dict[str, dict] | None = None) -> str | None:
    """The setting that is `name` with its knobs off (the same other
    overrides), or None if `name` sets no knob. A knob setting without such a
    sibling in the table is an error."""
    settings = SETTINGS if settings is None else settings
    over = settings[name]
    if not any(k in over for k in KNOBS):
        return None
    plain = {k: v for k, v in over.items() if k not in KNOBS}
    for other, o in settings.items():
        if o == plain:
            return other
    raise KeyError(f"{name!r}: no setting with the same overrides and its knobs off")


def window_errors(t_ref: np.ndarray, y_ref: np.ndarray, t: np.ndarray, y: np.ndarray,
                  t_after: float) -> dict[str, float]:
    """Errors of the curve (t, y) against (t_ref, y_ref) over the reference's
    samples at t >= t_after (the run interpolated linearly onto them): the
    largest |error|, its RMS and its signed mean, and the window itself."""
    mask = t_ref >= t_after - 1e-9
    if not np.any(mask):
        raise ValueError(f"the reference has no sample at t >= {t_after}")
    # Runs end at the first step past the duration, so their last samples
    # differ by up to a step; more than half a sample short is an error.
    spacing = t_ref[-1] - t_ref[-2] if len(t_ref) > 1 else 0.0
    if t[-1] < t_ref[mask][-1] - 0.5 * spacing - 1e-12:
        raise ValueError(f"the run ends at {t[-1]}, before the reference's window does")
    err = np.interp(t_ref[mask], t, y) - y_ref[mask]
    return {"max": float(np.max(np.abs(err))), "rms": float(np.sqrt(np.mean(err**2))),
            "mean": float(np.mean(err)), "t0": float(t_ref[mask][0]),
            "t1": float(t_ref[mask][-1]), "n": int(np.count_nonzero(mask))}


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
    r = run_sim(cmd, d / "stderr.txt")
    rc, cpu = r["rc"], r["cpu_s"]
    meta = {"name": name, "rc": rc, "cpu_s": cpu, "wall_s": r["wall_s"],
            "stage_cpu_s": r["stage_cpu_s"], "command": " ".join(cmd),
            "started": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime(time.time() - r["wall_s"]))}
    meta_path.write_text(json.dumps(meta, indent=1))
    iv = r["stage_cpu_s"].get("load_and_gyrate")
    print(f"{name}: rc {rc}, {cpu:.1f} CPU s" + (f" (stage IV {iv:.1f})" if iv is not None else ""),
          flush=True)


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
    vp = np.array([float(r["visco_plastic_solid_fraction"]) for r in rows])
    return {"meta": meta, "failed": False, "t": t, "phi": phi, "vp": vp,
            "cpu_iv": meta.get("stage_cpu_s", {}).get("load_and_gyrate"),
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


def analyse() -> dict:
    """Every cached run, measured: against the reference (if it has run) and,
    for knob settings, against their exact sibling."""
    ref = load(REFERENCE)
    if ref is not None and ref["failed"]:
        ref = None
    runs = {n: load(n) for n in SETTINGS}
    rows = []
    for name, r in runs.items():
        if r is None:
            continue
        row = {"name": name, "cpu": r["meta"]["cpu_s"], "cpu_iv": None if r["failed"] else r["cpu_iv"],
               "failed": r["failed"]}
        if not r["failed"]:
            row.update(dt=r["dt"], binding=r["binding"], scale=r["scale"], builds=r["builds"])
            if ref is not None:
                # Raw phi, and phi - Delta phi_e (the CSV's visco_plastic_solid_fraction):
                # for a softened run that is the elastic correction of docs/physics.md
                # section 7, the softened Delta phi_e swapped for the real one.
                row["raw"] = window_errors(ref["t"], ref["phi"], r["t"], r["phi"], T_AFTER)
                row["vp"] = window_errors(ref["t"], ref["vp"], r["t"], r["vp"], T_AFTER)
                row["phi0"] = r["phi0"] - ref["phi0"]
        rows.append(row)
    # Runs whose curves are bit for bit the same did the same computation (at
    # E x0.05, f = 0.2, 0.3, 0.4 all run at the capped step); their CPU times
    # differ only by the machine's noise, so each gets the group's median.
    for row in rows:
        if row["failed"]:
            continue
        phi = runs[row["name"]]["phi"]
        same = [r2 for r2 in rows if not r2["failed"]
                and len(runs[r2["name"]]["phi"]) == len(phi)
                and np.array_equal(runs[r2["name"]]["phi"], phi)]
        if len(same) > 1:
            cpus = [runs[r2["name"]]["meta"]["cpu_s"] for r2 in same]
            row["cpu_spread"] = (min(cpus), max(cpus))
            row["cpu"] = float(np.median(cpus))
            ivs = [runs[r2["name"]]["cpu_iv"] for r2 in same]
            if all(v is not None for v in ivs):
                row["cpu_iv"] = float(np.median(ivs))
    by_name = {row["name"]: row for row in rows}
    # Knobs against their exact sibling: the same packing at the start of stage IV.
    for row in rows:
        sib = exact_sibling(row["name"])
        if sib is None or row["failed"] or sib not in by_name or by_name[sib]["failed"]:
            continue
        r, s2, srow = runs[row["name"]], runs[sib], by_name[sib]
        row["knob"] = {
            "sibling": sib,
            "phi": window_errors(s2["t"], s2["phi"], r["t"], r["phi"], T_AFTER),
            "vp": window_errors(s2["t"], s2["vp"], r["t"], r["vp"], T_AFTER),
            "phi0": r["phi0"] - s2["phi0"],
            "speedup": srow["cpu"] / row["cpu"],
            "speedup_iv": (srow["cpu_iv"] / row["cpu_iv"]
                           if srow["cpu_iv"] and row["cpu_iv"] else None),
        }
    out = {"ref": ref, "rows": rows}
    if ref is None:
        return out
    # The front is over the real settings (the threads=2 floor is not one)
    # and how their phi is read: raw, or -- when softened -- as phi - Delta phi_e
    # (the elastic correction swapped back to the real material).
    for key in ("cpu", "cpu_iv"):
        cand = []
        for row in rows:
            if row["failed"] or row["name"] in NOT_SETTINGS or row.get(key) is None:
                continue
            cand.append((row["name"], "raw", row[key], row["raw"]["max"]))
            if row["scale"] < 1:
                cand.append((row["name"], "phi-dphi_e", row[key], row["vp"]["max"]))
        on = pareto([(c, e) for _, _, c, e in cand])
        out["cand_" + key] = [(n, how, c, e, f) for (n, how, c, e), f in zip(cand, on)]
    return out


def table() -> None:
    a = analyse()
    ref, rows = a["ref"], a["rows"]
    if ref is None:
        print(f"the reference ({REFERENCE}) has not run (or failed): only the knob table")
    else:
        ref_row = next(r for r in rows if r["name"] == REFERENCE)
        ref_cpu, ref_iv = ref_row["cpu"], ref_row["cpu_iv"]
        w = ref_row["raw"]
        front = {}
        for n, _, _, _, f in a["cand_cpu"]:
            front[n] = front.get(n, False) or f
        print(f"reference: {REFERENCE}, {ref_cpu:.0f} CPU s, dt {ref['dt']:.3g} s; "
              f"errors over t in [{w['t0']:.4f}, {w['t1']:.4f}] s of stage IV ({w['n']} samples); "
              f"Delta phi_e at full stiffness {ref['dphi_e']:.5f}")
        hdr = (f"{'setting':30} {'dt (s)':>9} {'bind':>8} {'CPU s':>7} {'speed-up':>8} "
               f"{'IV CPU s':>8} {'IV x':>5} "
               f"{'max|err| raw':>12} {'rms raw':>8} {'mean raw':>8} {'max|err| vp':>11} {'rms vp':>8} "
               f"{'phi0-ref':>9} {'front':>5}")
        print(hdr)
        for m in rows:
            name, cpu = m["name"], m["cpu"]
            if m["failed"]:
                print(f"{name:30} {'':>9} {'':>8} {cpu:7.1f}  FAILED (see its stderr.txt)")
                continue
            iv = (f"{m['cpu_iv']:8.1f} {ref_iv / m['cpu_iv']:5.1f}" if m["cpu_iv"] and ref_iv
                  else f"{'-':>8} {'-':>5}")
            mark = "yes" if front.get(name) else ("n/a" if name in NOT_SETTINGS else "no")
            print(f"{name:30} {m['dt']:9.3g} {m['binding'][:8]:>8} {cpu:7.1f} {ref_cpu / cpu:8.1f} {iv} "
                  f"{m['raw']['max']:12.5f} {m['raw']['rms']:8.5f} {m['raw']['mean']:8.5f} "
                  f"{m['vp']['max']:11.5f} {m['vp']['rms']:8.5f} {m['phi0']:9.5f} {mark:>5}")
        base, floor = load("def  E x0.05 f=0.2"), load(FLOOR)
        if base and floor and not base["failed"] and not floor["failed"]:
            # Two runs that differ only in the summation order (1 vs 2 threads):
            # the chaos floor, i.e. how far two packings of the same protocol drift.
            e = window_errors(base["t"], base["phi"], floor["t"], floor["phi"], T_AFTER)
            print(f"chaos floor (default, 1 vs 2 threads): max |dphi| {e['max']:.5f}, "
                  f"rms {e['rms']:.5f}, at t = 0: {floor['phi0'] - base['phi0']:.5f}")
        for m in rows:
            if "cpu_spread" in m:
                print(f"  {m['name']}: bit-identical to others; CPU s is their median "
                      f"(measured {m['cpu_spread'][0]:.1f} to {m['cpu_spread'][1]:.1f})")
        print("Pareto front (whole-job CPU s against max |err| of phi as read):")
        for n, how, c, e, f in a["cand_cpu"]:
            if f:
                print(f"  {n + ' [' + how + ']':42} {c:7.1f} CPU s  x{ref_cpu / c:5.1f}  max|err| {e:.5f}")
        print("Pareto front (stage-IV CPU s against max |err| of phi as read):")
        for n, how, c, e, f in a["cand_cpu_iv"]:
            if f:
                print(f"  {n + ' [' + how + ']':42} {c:7.1f} CPU s  x{ref_iv / c:5.1f}  max|err| {e:.5f}")
    knobs = [m for m in rows if "knob" in m]
    if knobs:
        w = knobs[0]["knob"]["phi"]
        print(f"\nKnobs against their exact sibling (the knob off; the same settled packing), "
              f"errors over t in [{w['t0']:.4f}, {w['t1']:.4f}] s of stage IV ({w['n']} samples):")
        print(f"{'setting':30} {'exact sibling':22} {'CPU s':>7} {'IV CPU s':>8} {'job x':>6} {'IV x':>6} "
              f"{'max|dphi|':>9} {'rms':>8} {'mean':>8} {'max|d(phi-dphi_e)|':>18} {'rms':>8}")
        for m in knobs:
            k = m["knob"]
            iv_cpu = f"{m['cpu_iv']:8.1f}" if m["cpu_iv"] else f"{'-':>8}"
            iv_x = f"{k['speedup_iv']:6.2f}" if k["speedup_iv"] else f"{'-':>6}"
            print(f"{m['name']:30} {k['sibling']:22} {m['cpu']:7.1f} {iv_cpu} "
                  f"{k['speedup']:6.2f} {iv_x} "
                  f"{k['phi']['max']:9.5f} {k['phi']['rms']:8.5f} {k['phi']['mean']:8.5f} "
                  f"{k['vp']['max']:18.5f} {k['vp']['rms']:8.5f}")
            if k["phi0"] != 0.0:
                print(f"  {m['name']}: phi at t = 0 differs from its sibling's by {k['phi0']:.2e} "
                      "(the knob reached the settling)")
    for a_name, b_name in STAGE_IV_FLOORS:
        ra, rb = load(a_name), load(b_name)
        if not ra or not rb or ra["failed"] or rb["failed"]:
            continue
        e = window_errors(rb["t"], rb["phi"], ra["t"], ra["phi"], T_AFTER)
        same = "the same settled packing" if ra["phi0"] == rb["phi0"] else \
            f"different packings (phi at t = 0 differs by {ra['phi0'] - rb['phi0']:.2e})"
        print(f"stage-IV floor: {a_name} against {b_name} ({same}): max |dphi| {e['max']:.5f}, "
              f"rms {e['rms']:.5f}, mean {e['mean']:.5f}")


def plot(out: Path) -> None:
    """Run time against error: whole-job CPU s (left) and stage-IV CPU s
    (right) against the largest |phi error| after the transient, raw and, for
    softened settings, as phi - Delta phi_e; the Pareto front of each panel as
    a line; the lubrication-range knob in its own colour; the reduced study's
    numerics (E x0.2, f = 0.2, h_max = d) marked."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    a = analyse()
    if a["ref"] is None:
        sys.exit("the reference has not run (or failed): nothing to plot against")
    rows = {m["name"]: m for m in a["rows"]}
    w = rows[REFERENCE]["raw"]
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.6), sharey=True)
    for ax, key, title in ((axes[0], "cpu", "whole job (settle + tilt + stage IV)"),
                           (axes[1], "cpu_iv", "stage IV only (loading and gyration)")):
        cand = a["cand_" + key]
        for n, how, c, e, f in cand:
            knob = exact_sibling(n) is not None
            colour = "tab:red" if knob else "tab:blue"
            marker = "o" if how == "raw" else "^"
            ax.plot(c, e, marker, color=colour, mfc=colour if f else "none", ms=7)
        labelled = set()
        for n, how, c, e, f in cand:
            if n in labelled:
                continue
            labelled.add(n)
            ax.annotate(n.replace("def  ", "").replace("  ", " "), (c, e), fontsize=6.5,
                        xytext=(4, 3), textcoords="offset points")
        fr = sorted((c, e) for _, _, c, e, f in cand if f)
        if fr:
            ax.step([c for c, _ in fr], [e for _, e in fr], where="post", color="grey", lw=1,
                    zorder=0, label="Pareto front")
        red = rows.get("E x0.2  f=0.2")
        if red and not red["failed"] and red.get(key):
            ax.plot(red[key], red["raw"]["max"], "*", ms=18, mfc="none", mec="tab:green", mew=1.5,
                    label="reduced study's numerics (E x0.2, f 0.2, h_max = d)")
        ax.axhline(0.003, color="tab:orange", ls="--", lw=1, label="goal 0.003 (issue 6)")
        ax.axhspan(0, 0.002, color="0.92", zorder=-1, label="below 0.002: packing scatter (0.002-0.0045 measured)")
        ax.set_xscale("log")
        ax.set_xlabel(f"CPU seconds, {title}")
        ax.grid(True, which="both", lw=0.3)
    axes[0].set_ylabel(f"largest |phi - phi_ref|, t = {w['t0'] * 1e3:.0f}-{w['t1'] * 1e3:.0f} ms")
    from matplotlib.lines import Line2D
    handles, labels = axes[1].get_legend_handles_labels()
    handles += [Line2D([], [], marker="o", ls="", color="tab:blue", label="phi raw"),
                Line2D([], [], marker="^", ls="", color="tab:blue", label="phi - Delta phi_e (softened)"),
                Line2D([], [], marker="o", ls="", color="tab:red", label="lubrication range h_max < d"),
                Line2D([], [], marker="o", ls="", color="k", mfc="none", label="hollow: off the front")]
    axes[1].legend(handles=handles, fontsize=7, loc="upper right")
    fig.suptitle("Run time against error: the accuracy study's job (1000 spheres, 100 kPa, 30 rpm, "
                 "100 cP, 30 ms of stage IV) against E x1, f = 0.05 (bench/accuracy/accuracy_study.py)",
                 fontsize=9)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=130)
    print(f"wrote {out}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["run", "table", "plot"])
    ap.add_argument("--only", nargs="*", help="settings to run (default: all)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "accuracy_pareto.png",
                    help="the plot's file (plot only)")
    args = ap.parse_args()
    if args.what == "plot":
        plot(args.out)
        return
    if args.what == "run":
        unknown = [n for n in args.only or [] if n not in SETTINGS]
        if unknown:
            sys.exit(f"no setting {', '.join(map(repr, unknown))}; the settings: {', '.join(SETTINGS)}")
        for name in args.only or SETTINGS:
            run_one(name)
    table()


if __name__ == "__main__":
    main()
