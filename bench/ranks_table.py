#!/usr/bin/python3
"""Tabulate the logs of bench/run_ranks.sh.

Reads LOGDIR/g_<plate>_<fluid>_N<n>_<mode>_r<k>.log (gyrocomp-bench-scene:
mode t1, t2 = 1, 2 threads; r1, r2 = 1, 2 MPI ranks), LOGDIR/p_<lmp|lig>_N<n>
_p<p>_r<k>.log (the peers' own logs: the timed segment is the deck's 2nd "Loop
time") and LOGDIR/pingpong.log, and prints markdown tables:

1. every cell: median (min) ns per particle-step over the rounds, CPU use,
   contacts per particle, neighbour builds in the timed steps; for gyrocomp's
   rank cells the ghost fraction and the communication time per step where the
   MPI mode prints them (`ghost_fraction=`, `comm_us_per_step=` in its repeat
   line); for the peers their process grid. A cell with no readable run is
   "n/a" with the reason (e.g. the binary has no MPI mode yet).
2. the ratios, of the medians (and the range of the per-round paired ratios):
   gyrocomp 2 ranks over 1 rank (1 thread, no mpirun; and mpirun -np 1),
   2 ranks against 2 threads, 2 threads over 1, gyrocomp 2 ranks against
   LAMMPS 2 processes (fixed plate) and LIGGGHTS 2 processes (servo plate),
   the peers' own 2-over-1; with the issue-23 targets where there is one.
3. the peers' 2-process runs checked against their 1-process runs: atoms in
   the timed run, contacts per particle, LIGGGHTS's plate height.

usage: ranks_table.py LOGDIR [--json OUT.json]
  --json: the measured figures for `bench/scaling_model.py --check OUT.json`
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import re
import statistics
import sys
from dataclasses import dataclass, field

G_RE = re.compile(r"g_(servo|fixed)_(dry|wet)_N(\d+)_(t1|t2|r1|r2)_r(\d+)\.log$")
P_RE = re.compile(r"p_(lmp|lig)_N(\d+)_p(\d+)_r(\d+)\.log$")
LOOP_RE = re.compile(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
GRID_RE = re.compile(r"(\d+) by (\d+) by (\d+) MPI processor grid")
MODE_TEXT = {"t1": "1 thread", "t2": "2 threads", "r1": "1 rank (mpirun)", "r2": "2 ranks (mpirun)"}
PEER_TEXT = {"lmp": "LAMMPS", "lig": "LIGGGHTS"}
PEER_PLATE = {"lmp": "fixed", "lig": "servo"}
# Names the MPI mode may give its figures in the repeat line (the first found counts).
GHOST_KEYS = ("ghost_fraction", "ghosts_per_owned")
COMM_KEYS = ("comm_us_per_step", "comm_us")


@dataclass
class Run:
    rep: int
    ns: float
    cpu_use: float | None = None
    contacts: float | None = None
    builds: int | None = None
    ghost: float | None = None
    comm_us: float | None = None
    atoms: int | None = None
    grid: str | None = None
    plate_z: float | None = None


@dataclass
class Cell:
    runs: list[Run] = field(default_factory=list)
    reasons: list[str] = field(default_factory=list)  # why runs are missing

    def med(self, attr: str = "ns") -> float | None:
        xs = [getattr(r, attr) for r in self.runs if getattr(r, attr) is not None]
        return statistics.median(xs) if xs else None

    def min_ns(self) -> float | None:
        return min((r.ns for r in self.runs), default=None)


def first_key(kv: dict[str, str], keys) -> float | None:
    for k in keys:
        if k in kv:
            try:
                return float(kv[k])
            except ValueError:
                return None
    return None


def parse_gyrocomp(text: str, rep: int, mode: str) -> tuple[Run | None, str | None]:
    na = re.search(r"^# run_ranks: (n/a: .*|FAILED rc=\d+)", text, re.M)
    lines = [l for l in text.splitlines() if l.startswith("repeat ")]
    if na and not lines:
        return None, na.group(1)
    if len(lines) != 1:
        return None, "%d repeat lines (each rank ran the whole scene: no MPI mode?)" % len(lines)
    kv = dict(tok.split("=", 1) for tok in lines[0].split()[1:] if "=" in tok)
    if mode.startswith("r") and kv.get("ranks") != mode[1:]:
        return None, "no ranks=%s in the repeat line" % mode[1:]
    if na:  # a repeat line and a failure (e.g. a crash at the end): not a run to count
        return None, na.group(1)
    try:
        return Run(rep, float(kv["ns_per_particle_step"]),
                   float(kv["cpu_use"]) if "cpu_use" in kv else None,
                   float(kv["contacts_per_particle"]) if "contacts_per_particle" in kv else None,
                   int(kv["neighbor_builds"]) if "neighbor_builds" in kv else None,
                   first_key(kv, GHOST_KEYS), first_key(kv, COMM_KEYS)), None
    except (KeyError, ValueError) as e:
        return None, "unreadable repeat line (%s)" % e


def parse_peer(text: str, rep: int) -> tuple[Run | None, str | None]:
    loops = list(LOOP_RE.finditer(text))
    if len(loops) < 2:
        return None, "no timed Loop time (failed run?)"
    timed = loops[1]
    wall, steps, atoms = float(timed.group(1)), int(timed.group(3)), int(timed.group(4))
    block = text[timed.end():loops[2].start() if len(loops) > 2 else len(text)]
    builds = re.search(r"Neighbor list builds = (\d+)", block)
    contacts = re.findall(r"CONTACTS_PER_PARTICLE ([\d.eE+-]+)", text)
    cpu = re.search(r"([\d.]+)% CPU use", block)  # LAMMPS prints it, LIGGGHTS 3.8 does not
    grid = GRID_RE.search(text)
    plate = re.findall(r"PLATE_Z ([\d.eE+-]+)", text)
    return Run(rep, 1e9 * wall / (atoms * steps), float(cpu.group(1)) / 100.0 if cpu else None,
               float(contacts[-1]) if contacts else None, int(builds.group(1)) if builds else None,
               atoms=atoms, grid="x".join(grid.groups()) if grid else None,
               plate_z=float(plate[-1]) if plate else None), None


def fmt(x: float | None, spec: str, none: str = "-") -> str:
    return none if x is None else format(x, spec)


def ratio(num: Cell | None, den: Cell | None) -> tuple[float | None, str]:
    """num / den of the medians, and the range of the per-round paired ratios."""
    if not num or not den or not num.runs or not den.runs:
        return None, "n/a"
    r = num.med() / den.med()
    by_rep = {x.rep: x.ns for x in den.runs}
    paired = [x.ns / by_rep[x.rep] for x in num.runs if x.rep in by_rep]
    rng = " (%.2f-%.2f)" % (min(paired), max(paired)) if len(paired) > 1 else ""
    return r, "%.2f%s" % (r, rng)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("logdir")
    ap.add_argument("--json", help="write the measured figures here (for scaling_model.py --check)")
    a = ap.parse_args()

    g: dict[tuple[str, str, int, str], Cell] = {}
    p: dict[tuple[str, int, int], Cell] = {}
    for path in sorted(glob.glob(os.path.join(a.logdir, "*.log"))):
        name = os.path.basename(path)
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
        m = G_RE.search(name)
        if m:
            plate, fluid, n, mode, rep = m.group(1), m.group(2), int(m.group(3)), m.group(4), int(m.group(5))
            run, why = parse_gyrocomp(text, rep, mode)
            cell = g.setdefault((plate, fluid, n, mode), Cell())
        else:
            m = P_RE.search(name)
            if not m:
                continue
            peer, n, procs, rep = m.group(1), int(m.group(2)), int(m.group(3)), int(m.group(4))
            run, why = parse_peer(text, rep)
            cell = p.setdefault((peer, n, procs), Cell())
        if run:
            cell.runs.append(run)
        else:
            cell.reasons.append(why or "?")
    if not g and not p:
        print("no run_ranks.sh logs in %s" % a.logdir, file=sys.stderr)
        return 1

    header = os.path.join(a.logdir, "header.txt")
    if os.path.exists(header):
        print(open(header, encoding="utf-8").read().rstrip())
    ping = {}
    pp = os.path.join(a.logdir, "pingpong.log")
    if os.path.exists(pp):
        for line in open(pp, encoding="utf-8", errors="replace"):
            if line.startswith("pingpong "):
                ping = {k: float(v) for k, v in (t.split("=", 1) for t in line.split()[1:])}
    if ping:
        print("# MPI ping-pong, 2 ranks: latency %.2f us, bandwidth %.2f GB/s, allreduce (OR) %.2f us, "
              "bcast %.2f us" % (ping["latency_us"], ping["bandwidth_GBps"], ping["allreduce_us"],
                                 ping["bcast_us"]))
    print()

    ns_all = sorted({k[2] for k in g} | {k[1] for k in p})
    print("| N | code | scene | fluid | processes | runs | ns / particle-step, median (min) | CPU use "
          "| contacts / particle | builds (timed) | ghost fraction | comm us / step | grid |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")

    def row(n, code, scene, fluid, procs, cell):
        if not cell.runs:
            reason = cell.reasons[0] if cell.reasons else "not run"
            reason = reason[len("n/a: "):] if reason.startswith("n/a: ") else reason
            print("| %d | %s | %s | %s | %s | 0 | n/a: %s | | | | | | |" % (n, code, scene, fluid, procs, reason))
            return
        grids = sorted({r.grid for r in cell.runs if r.grid})
        print("| %d | %s | %s | %s | %s | %d | %.1f (%.1f) | %s | %s | %s | %s | %s | %s |" % (
            n, code, scene, fluid, procs, len(cell.runs), cell.med(), cell.min_ns(),
            fmt(cell.med("cpu_use"), ".2f"), fmt(cell.med("contacts"), ".2f"),
            fmt(cell.med("builds"), ".0f"), fmt(cell.med("ghost"), ".3f"),
            fmt(cell.med("comm_us"), ".1f"), ",".join(grids) or "-"))

    for n in ns_all:
        for plate in ("fixed", "servo"):
            for peer in ("lmp", "lig"):
                if PEER_PLATE[peer] != plate:
                    continue
                for procs in (1, 2):
                    if (peer, n, procs) in p:
                        row(n, PEER_TEXT[peer], plate, "dry", "%d process%s" % (procs, "es" if procs > 1 else ""),
                            p[(peer, n, procs)])
            for fluid in ("dry", "wet"):
                for mode in ("t1", "t2", "r1", "r2"):
                    if (plate, fluid, n, mode) in g:
                        row(n, "gyrocomp", plate, fluid, MODE_TEXT[mode], g[(plate, fluid, n, mode)])
    print()

    print("| N | scene | fluid | ratio | value, of the medians (per-round range) | target |")
    print("|---|---|---|---|---|---|")
    measured: dict = {"pingpong": ping, "cells": {}}
    for n in ns_all:
        for plate in ("fixed", "servo"):
            for fluid in ("dry", "wet"):
                c = {m: g.get((plate, fluid, n, m)) for m in ("t1", "t2", "r1", "r2")}
                if not any(c.values()):
                    continue
                lines = [
                    ("2 ranks over 1 thread (speed-up)", ratio(c["t1"], c["r2"]),
                     ">= 1.7 (issue 23)" if n >= 20000 else ""),
                    ("2 ranks over 1 rank under mpirun (speed-up)", ratio(c["r1"], c["r2"]), ""),
                    ("2 threads over 1 (speed-up)", ratio(c["t1"], c["t2"]), ""),
                    ("2 threads / 2 ranks (> 1: ranks faster)", ratio(c["t2"], c["r2"]), ""),
                    ("1 rank under mpirun / 1 thread (MPI mode's overhead)", ratio(c["r1"], c["t1"]), ""),
                ]
                if fluid == "dry":
                    peer = "lmp" if plate == "fixed" else "lig"
                    lines.append(("%s 2 processes / gyrocomp 2 ranks (> 1: gyrocomp faster)" % PEER_TEXT[peer],
                                  ratio(p.get((peer, n, 2)), c["r2"]),
                                  ">= 1 (issue 23)" if peer == "lmp" else ""))
                    lines.append(("%s 2 processes / gyrocomp 2 threads" % PEER_TEXT[peer],
                                  ratio(p.get((peer, n, 2)), c["t2"]), ""))
                    lines.append(("%s 2 processes over 1 (its speed-up)" % PEER_TEXT[peer],
                                  ratio(p.get((peer, n, 1)), p.get((peer, n, 2))), ""))
                for what, (_, text), target in lines:
                    print("| %d | %s | %s | %s | %s | %s |" % (n, plate, fluid, what, text, target))
                key = "%s_%s_%d" % (plate, fluid, n)
                measured["cells"][key] = {
                    "plate": plate, "fluid": fluid, "n": n,
                    **{"ns_" + m: (c[m].med() if c[m] and c[m].runs else None) for m in c},
                    "ghost_fraction_r2": c["r2"].med("ghost") if c["r2"] and c["r2"].runs else None,
                    "comm_us_per_step_r2": c["r2"].med("comm_us") if c["r2"] and c["r2"].runs else None,
                }
    print()
    print("Ratios of the median ns per particle-step (in brackets the range of the ratios of the runs "
          "of one round); speed-up = the slower cell's ns / the faster's. gyrocomp against a peer: "
          "the peer's scene (LAMMPS: fixed plate, LIGGGHTS: servo plate), dry (the peers have no "
          "lubrication). n/a: a cell without runs (see the first table).")
    print()

    checks = []
    for (peer, n, procs), cell in sorted(p.items()):
        if procs == 1 or not cell.runs:
            continue
        one = p.get((peer, n, 1))
        if not one or not one.runs:
            continue
        atoms = sorted({r.atoms for r in cell.runs})
        c1, c2 = one.med("contacts"), cell.med("contacts")
        z1, z2 = one.med("plate_z"), cell.med("plate_z")
        ok = atoms == [n] and (c1 is None or c2 is None or abs(c2 - c1) <= 0.02 * max(c1, 1e-9))
        checks.append("| %s | %d | %d | %s | %s | %s / %s | %s / %s | %s |" % (
            PEER_TEXT[peer], n, procs, ",".join(sorted({r.grid for r in cell.runs if r.grid})) or "?",
            ",".join(map(str, atoms)), fmt(c1, ".3f"), fmt(c2, ".3f"),
            fmt(z1 and 1e3 * z1, ".4f"), fmt(z2 and 1e3 * z2, ".4f"), "ok" if ok else "**check**"))
    if checks:
        print("| peer | N | processes | grid | atoms in the timed run | contacts / particle, 1 / P processes "
              "| plate z mm, 1 / P (LIGGGHTS) | |")
        print("|---|---|---|---|---|---|---|---|")
        print("\n".join(checks))
        print()
        print("A peer's run on P processes is taken as correct when it keeps all N atoms and its "
              "contacts per particle after the timed steps are within 2% of the 1-process run's.")

    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(measured, f, indent=1, sort_keys=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
