#!/usr/bin/python3
"""Before/after timing of two (or more) gyrocomp-bench-scene binaries on the
5000 bed, interleaved: each round runs every binary once, so a machine that
speeds up or slows down moves all of them alike. Prints, per binary, the
median (min) wall ns and CPU-ns (wall ns x the run's CPU use: steadier on a
shared machine) per particle-step, the paired ratios to the first binary,
and the two-thread waits per step where the binary prints them.

usage: bench/interleave.py ROUNDS "BENCH ARGS" BIN_A BIN_B [...]
  e.g. bench/interleave.py 9 "--viscosity 0.1 --warmup 100 --steps 500" old/bin new/bin
environment: GYROCOMP_PEERS, the peers' decks and beds (default: bench/peers)
"""
import os
import statistics
import subprocess
import sys

rounds, args, bins = int(sys.argv[1]), sys.argv[2].split(), sys.argv[3:]
here = os.path.dirname(os.path.abspath(__file__))
data = os.path.join(os.environ.get("GYROCOMP_PEERS", os.path.join(here, "peers")), "data")
with open(os.path.join(data, "dense_5000.plate"), encoding="utf-8") as f:
    bed = ["--data", os.path.join(data, "dense_5000.data"), "--plate-z", f.read().strip()]
runs = {b: [] for b in bins}
for _ in range(rounds):
    for b in bins:
        out = subprocess.run([b] + bed + args + ["--repeats", "1"], capture_output=True, text=True,
                             check=True).stdout
        line = [l for l in out.splitlines() if l.startswith("repeat ")][-1]
        kv = dict(t.split("=", 1) for t in line.split()[1:] if "=" in t)
        ns = float(kv["ns_per_particle_step"])
        runs[b].append((ns, ns * float(kv["cpu_use"]), kv.get("waits_us_per_step", "-")))
first = runs[bins[0]]
for b in bins:
    wall, cpu = [r[0] for r in runs[b]], [r[1] for r in runs[b]]
    rw = [r[0] / f[0] for r, f in zip(runs[b], first)]
    rc = [r[1] / f[1] for r, f in zip(runs[b], first)]
    print("%s: wall %.1f (%.1f) ns, CPU-ns %.1f (%.1f); to the first: wall %.3f (%.3f-%.3f), "
          "CPU-ns %.3f (%.3f-%.3f)" % (b, statistics.median(wall), min(wall), statistics.median(cpu),
                                       min(cpu), statistics.median(rw), min(rw), max(rw),
                                       statistics.median(rc), min(rc), max(rc)))
    if runs[b][0][2] != "-":
        print("  waits per step, us (member 0 barrier+run / member 1 ...):",
              " ".join(r[2] for r in runs[b]))
