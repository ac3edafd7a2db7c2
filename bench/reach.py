#!/usr/bin/python3
"""Reach: simulated seconds of stage IV per CPU core-hour (issue 24, item 4).

For each size of the study preset (client/python/gyrocomp/study.py; by
default `reduced` and `letter`) this builds the spec of its baseline point
(the size's base spec at 100 kPa, 30 rpm, 100 cP, as the study's sweeps set
them; one thread), shortens stage IV to a short duration (its stop criterion
replaced: the study's 0.4 s or 5 gyrations would take hours), runs
`gyrocomp-sim` on it and reports:

- stage IV (loading and gyration): simulated seconds per CPU core-hour, from
  the stage's simulated time (the result's stages[load_and_gyrate].end_time)
  and its CPU time (read from /proc as the stage ends, bench/sim_cpu.py); the
  same from the stage's wall time (stages[].wall_seconds x threads), which
  counts whatever else held the core; and the CPU ns per particle-step;
- settle and tilt (stages II-III), separately: their CPU and wall seconds.
  They are paid once per point, whatever its length, and are not in the
  figure.

Usage (PYTHONPATH must hold the built client: build/python):
  bench/run_reach.sh [--size reduced letter] [--duration S] [--force]

Runs are cached in $GYROCOMP_REACH_DIR (default /tmp/gyrocomp-reach), one
folder per size and duration: a run whose result exists is not run again
(--force runs it again). The binary is $GYROCOMP_SIM (default
build/server/gyrocomp-sim).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Mapping, Optional

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from sim_cpu import run_sim  # noqa: E402

SIM = Path(os.environ.get("GYROCOMP_SIM", ROOT / "build" / "server" / "gyrocomp-sim"))
WORK = Path(os.environ.get("GYROCOMP_REACH_DIR", "/tmp/gyrocomp-reach"))

# The study's baseline point (LETTER_STUDY's groups all pass through it).
BASELINE = {"pressure_kpa": 100, "speed_rpm": 30, "viscosity_cp": 100}
# Stage IV's length for the measurement, s. docs/study/README.md's "Measured
# cost" used the same: 0.03 s at `reduced` (15 load ramps), 0.005 s at
# `letter`; `quick` is for the test.
DURATIONS = {"reduced": 0.03, "letter": 0.005, "quick": 0.002}
STOP_FIELDS = ("duration", "gyrations", "target_solid_fraction")


def spec_for(size: str, duration: float, preset: Optional[Mapping[str, Any]] = None,
             threads: int = 1) -> dict:
    """The study's baseline point at `size` (as gyrocomp.study_points expands
    the preset: the base spec at 100 kPa, 30 rpm, 100 cP and the base's seed),
    with stage IV cut to `duration` seconds and run on `threads` threads; as
    the JSON that gyrocomp-sim reads."""
    from google.protobuf import json_format  # needs build/python on PYTHONPATH
    from gyrocomp import study, study_points

    if not duration > 0:
        raise ValueError(f"duration must be > 0 s, not {duration}")
    data = study.load_preset(preset)
    controls = study.control_groups(data)  # e.g. the upright mold at the same point
    points = [p for p in study_points.expand(data, size)
              if all(getattr(p.spec.gyratory, k) == v for k, v in BASELINE.items())
              and not set(p.groups) <= controls]
    seed = data["sizes"][size]["base"]["gyratory"].get("seed", 1)
    points = [p for p in points if p.spec.gyratory.seed == seed] or points
    if len(points) != 1:
        raise ValueError(f"{size}: {len(points)} points at {BASELINE} with seed {seed}, not one")
    spec = copy.deepcopy(points[0].spec)
    g = spec.gyratory
    for key in STOP_FIELDS:
        g.ClearField(key)
    g.duration = duration
    g.threads = threads
    return json.loads(json_format.MessageToJson(spec, preserving_proto_field_name=True))


def stage(result: Mapping[str, Any], name: str) -> Optional[Mapping[str, Any]]:
    return next((s for s in result.get("stages", []) if s.get("name") == name), None)


def reach(result: Mapping[str, Any], stage_cpu_s: Mapping[str, float], threads: int) -> dict:
    """The figures of one run from its result JSON and its stages' CPU seconds."""
    iv, tilt, settle = stage(result, "load_and_gyrate"), stage(result, "tilt"), stage(result, "settle")
    if iv is None or "load_and_gyrate" not in stage_cpu_s:
        raise ValueError("the run has no stage IV (load_and_gyrate) report or CPU mark")
    stats = result["statistics"]
    t_iv = float(iv["end_time"])  # stage IV's clock starts at 0
    cpu_iv = float(stage_cpu_s["load_and_gyrate"])
    wall_iv = float(iv.get("wall_seconds", 0.0))
    n = int(stats["particles"])
    dt = float(stats["time_step"]["time_step"])
    steps_iv = t_iv / dt
    out = {
        "particles": n,
        "time_step": dt,
        "stage_iv_simulated_s": t_iv,
        "stage_iv_cpu_s": cpu_iv,
        "stage_iv_wall_s": wall_iv,
        "sim_s_per_core_hour_cpu": t_iv / (cpu_iv / 3600.0) if cpu_iv > 0 else math.inf,
        "sim_s_per_core_hour_wall": (t_iv / (wall_iv * threads / 3600.0)
                                     if wall_iv > 0 else math.inf),
        "core_hours_per_sim_s": cpu_iv / 3600.0 / t_iv,
        "ns_per_particle_step_cpu": 1e9 * cpu_iv / (steps_iv * n),
        "settle_tilt_cpu_s": stage_cpu_s.get("settle+tilt"),
        "settle_cpu_s": stage_cpu_s.get("settle"),
        "tilt_cpu_s": stage_cpu_s.get("tilt"),
        "settle_tilt_wall_s": sum(float(s.get("wall_seconds", 0.0)) for s in (settle, tilt) if s),
        "phi_start": float(tilt["solid_fraction"]) if tilt else None,
        "phi_end": float(iv["solid_fraction"]),
    }
    return out


def git_commit() -> str:
    try:
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
        return head + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def run_size(size: str, duration: float, work: Path = WORK, sim: Path = SIM, threads: int = 1,
             force: bool = False) -> dict:
    """Runs (or reads the cached run of) one size; returns its record."""
    d = work / f"{size}-{duration:g}s-t{threads}"
    d.mkdir(parents=True, exist_ok=True)
    record_path = d / "reach.json"
    if record_path.exists() and not force:
        return json.loads(record_path.read_text())
    spec_path = d / "spec.json"
    spec_path.write_text(json.dumps(spec_for(size, duration, threads=threads), indent=1))
    cmd = [str(sim), "--spec", str(spec_path), "--out", str(d / "result.json")]
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    r = run_sim(cmd, d / "stderr.txt")
    if r["rc"] != 0:
        raise RuntimeError(f"{size}: gyrocomp-sim exited {r['rc']}; see {d / 'stderr.txt'}")
    result = json.loads((d / "result.json").read_text())
    record = {"size": size, "duration": duration, "threads": threads, "started": started,
              "commit": git_commit(), "command": " ".join(cmd), "process_cpu_s": r["cpu_s"],
              "process_wall_s": r["wall_s"], "stage_cpu_s": r["stage_cpu_s"],
              **reach(result, r["stage_cpu_s"], threads)}
    record_path.write_text(json.dumps(record, indent=1))
    return record


def print_table(records: list[dict]) -> None:
    print(f"{'size':8} {'N':>5} {'dt (s)':>9} {'IV sim s':>8} {'IV CPU s':>8} {'IV wall s':>9} "
          f"{'sim s / core-h (CPU)':>20} {'(wall)':>8} {'core-h / sim s':>14} {'ns/p-step':>9} "
          f"{'settle+tilt CPU s':>17} {'(wall)':>7}  phi start -> end")
    for r in records:
        st = r["settle_tilt_cpu_s"]
        print(f"{r['size']:8} {r['particles']:5d} {r['time_step']:9.3g} {r['stage_iv_simulated_s']:8.4g} "
              f"{r['stage_iv_cpu_s']:8.1f} {r['stage_iv_wall_s']:9.1f} "
              f"{r['sim_s_per_core_hour_cpu']:20.3f} {r['sim_s_per_core_hour_wall']:8.3f} "
              f"{r['core_hours_per_sim_s']:14.2f} {r['ns_per_particle_step_cpu']:9.0f} "
              f"{st if st is None else round(st, 1)!s:>17} {r['settle_tilt_wall_s']:7.1f}  "
              f"{r['phi_start']:.4f} -> {r['phi_end']:.4f}")
    for r in records:
        print(f"  {r['size']}: {r['started']}, commit {r['commit']}, {r['command']}")


def main(argv: Optional[list[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", nargs="+", default=["reduced", "letter"])
    ap.add_argument("--duration", type=float, help="stage IV, s (default: per size, "
                    + ", ".join(f"{k} {v:g}" for k, v in DURATIONS.items()) + ")")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--force", action="store_true", help="run again even if cached")
    ap.add_argument("--json", type=Path, help="also write the records here")
    args = ap.parse_args(argv)
    if not SIM.exists():
        print(f"no gyrocomp-sim at {SIM} (set GYROCOMP_SIM)", file=sys.stderr)
        return 1
    records = []
    for size in args.size:
        duration = args.duration if args.duration else DURATIONS.get(size, 0.005)
        records.append(run_size(size, duration, threads=args.threads, force=args.force))
    print_table(records)
    if args.json:
        args.json.write_text(json.dumps(records, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
