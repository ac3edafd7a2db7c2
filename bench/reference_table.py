#!/usr/bin/python3
"""Tabulate the logs of bench/run_reference.sh.

Reads LOGDIR/g_{servo,fixed}_N<n>_p1_r<k>.log (gyrocomp-bench-scene output)
and LOGDIR/t_{lig,lmp}_N<n>_p<p>_r<k>.log (peer logs; the timed segment is
the 2nd "Loop time" of the deck) and prints a markdown table: median and
minimum ns per particle-step over the repeats, contacts per particle and
neighbour-list builds in the timed segment, and gyrocomp's speed ratio
(peer time / gyrocomp time, > 1: gyrocomp is faster) against each peer,
taken against the gyrocomp run of the same scene (LIGGGHTS: servo plate,
LAMMPS: fixed plate).

usage: reference_table.py LOGDIR
"""
from __future__ import annotations

import glob
import os
import re
import statistics
import sys
from dataclasses import dataclass, field

NAME_RE = re.compile(r"([gt])_(servo|fixed|lig|lmp)_N(\d+)_p(\d+)_r(\d+)\.log$")
LOOP_RE = re.compile(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
CODES = {
    "servo": ("gyrocomp", "servo"),
    "fixed": ("gyrocomp", "fixed"),
    "lig": ("LIGGGHTS", "servo"),
    "lmp": ("LAMMPS", "fixed"),
}


@dataclass
class Run:
    ns: float
    contacts: float | None
    builds: int | None
    cpu_use: float | None  # CPU time / wall time of the timed run (< 1: descheduled)


@dataclass
class Row:
    code: str
    plate: str
    n: int
    procs: int
    runs: list[Run] = field(default_factory=list)

    def median_ns(self) -> float:
        return statistics.median(r.ns for r in self.runs)

    def min_ns(self) -> float:
        return min(r.ns for r in self.runs)


def parse_gyrocomp(text: str) -> Run | None:
    for line in text.splitlines():
        if line.startswith("repeat "):
            kv = dict(tok.split("=", 1) for tok in line.split()[1:] if "=" in tok)
            return Run(float(kv["ns_per_particle_step"]), float(kv["contacts_per_particle"]),
                       int(kv["neighbor_builds"]),
                       float(kv["cpu_use"]) if "cpu_use" in kv else None)
    return None


def parse_peer(text: str) -> Run | None:
    loops = list(LOOP_RE.finditer(text))
    if len(loops) < 2:
        return None
    timed = loops[1]
    wall, steps, atoms = float(timed.group(1)), int(timed.group(3)), int(timed.group(4))
    block = text[timed.end():loops[2].start() if len(loops) > 2 else len(text)]
    builds = re.search(r"Neighbor list builds = (\d+)", block)
    contacts = re.findall(r"CONTACTS_PER_PARTICLE ([\d.eE+-]+)", text)
    cpu = re.search(r"([\d.]+)% CPU use", block)  # LAMMPS prints it, LIGGGHTS 3.8 does not
    return Run(1e9 * wall / (atoms * steps), float(contacts[-1]) if contacts else None,
               int(builds.group(1)) if builds else None,
               float(cpu.group(1)) / 100.0 if cpu else None)


def fmt(x: float | None, spec: str) -> str:
    return "?" if x is None else format(x, spec)


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    rows: dict[tuple[str, int, int], Row] = {}
    bad = []
    for path in sorted(glob.glob(os.path.join(sys.argv[1], "*.log"))):
        m = NAME_RE.search(os.path.basename(path))
        if not m:
            continue
        kind, n, procs = m.group(2), int(m.group(3)), int(m.group(4))
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
        run = parse_gyrocomp(text) if m.group(1) == "g" else parse_peer(text)
        if run is None:
            bad.append(path)
            continue
        code, plate = CODES[kind]
        rows.setdefault((kind, n, procs), Row(code, plate, n, procs)).runs.append(run)

    def ratio(row: Row) -> str:
        # A peer on p processes against gyrocomp on p threads (1 if not run);
        # gyrocomp on p threads against itself on 1 thread (its speed-up).
        if row.code == "gyrocomp":
            one = rows.get((row.plate, row.n, 1))
            if row.procs == 1 or not one:
                return "1"
            return "speed-up %.2f (%.2f)" % (one.median_ns() / row.median_ns(),
                                             one.min_ns() / row.min_ns())
        ref = rows.get((row.plate, row.n, row.procs)) or rows.get((row.plate, row.n, 1))
        if not ref:
            return "?"
        return "%.2f (%.2f)" % (row.median_ns() / ref.median_ns(), row.min_ns() / ref.min_ns())

    order = {"servo": 0, "lig": 1, "fixed": 2, "lmp": 3}
    print("| code | top plate | N | processes (gyrocomp: threads) | runs | ns / particle-step, median (min) "
          "| CPU use, median (min) | contacts / particle | neighbour builds (timed) "
          "| gyrocomp speed ratio, median (min) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for key in sorted(rows, key=lambda k: (k[1], order[k[0]], k[2])):
        row = rows[key]
        contacts = [r.contacts for r in row.runs if r.contacts is not None]
        builds = [r.builds for r in row.runs if r.builds is not None]
        cpu = [r.cpu_use for r in row.runs if r.cpu_use is not None]
        cpu_text = "%.2f (%.2f)" % (statistics.median(cpu), min(cpu)) if cpu else "n/a"
        print("| %s | %s | %d | %d | %d | %.1f (%.1f) | %s | %s | %s | %s |" % (
            row.code, row.plate, row.n, row.procs, len(row.runs), row.median_ns(), row.min_ns(),
            cpu_text,
            fmt(statistics.median(contacts) if contacts else None, ".2f"),
            fmt(statistics.median(builds) if builds else None, ".0f"), ratio(row)))
    print()
    print("gyrocomp speed ratio = peer ns / gyrocomp ns for the same scene, gyrocomp on as many "
          "threads as the peer has processes; on gyrocomp's 2-thread rows, its speed-up over 1 "
          "thread. Scenes: "
          "(LIGGGHTS: servo plate, LAMMPS: fixed plate), of the medians (of the minima); "
          "> 1: gyrocomp is faster. CPU use = CPU time / wall time of the timed run "
          "(LIGGGHTS 3.8 does not report it); contacts / particle = 2 x touching "
          "particle pairs / N after the timed run (walls not counted), as the decks' "
          "compute contact/atom.")
    for path in bad:
        print("unreadable or incomplete log: %s" % path, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
