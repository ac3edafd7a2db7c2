#!/usr/bin/python3
"""Tabulate bench/run_targets.sh: medians per case and the target ratios.

Each ratio is taken round by round (both runs of a ratio ran in the same
round), then the median over rounds is printed with the range. CPU-ns (wall
ns x CPU use) is shown too: on a busy machine it is the steadier figure.

usage: targets_table.py LOGDIR
"""
from __future__ import annotations

import glob
import os
import re
import statistics
import sys

NAME_RE = re.compile(r"(.+)_r(\d+)\.log$")


def parse(path: str) -> dict | None:
    with open(path, encoding="utf-8") as f:
        text = f.read()
    out = {}
    for line in text.splitlines():
        if line.startswith("repeat ") or line.startswith("median "):
            for tok in line.split()[1:]:
                if "=" in tok:
                    k, v = tok.split("=", 1)
                    out.setdefault(k, v)
            if line.startswith("median "):
                out["peak_rss_mb"] = dict(t.split("=", 1) for t in line.split()[1:] if "=" in t).get(
                    "peak_rss_mb", "?")
    return out if "ns_per_particle_step" in out else None


def main() -> int:
    runs: dict[str, dict[int, dict]] = {}
    for path in sorted(glob.glob(os.path.join(sys.argv[1], "*.log"))):
        m = NAME_RE.search(os.path.basename(path))
        rec = parse(path) if m else None
        if rec:
            runs.setdefault(m.group(1), {})[int(m.group(2))] = rec

    def ns(rec: dict) -> float:
        return float(rec["ns_per_particle_step"])

    def cpu_ns(rec: dict) -> float:
        return ns(rec) * float(rec.get("cpu_use", 1.0))

    print("| case | N | ns / particle-step, median (min) | CPU-ns, median | contacts / particle | builds | peak MB |")
    print("|---|---|---|---|---|---|---|")
    for name, by_round in runs.items():
        recs = list(by_round.values())
        print("| %s | %s | %.1f (%.1f) | %.1f | %s | %s | %s |" % (
            name, recs[0]["n"], statistics.median(ns(r) for r in recs), min(ns(r) for r in recs),
            statistics.median(cpu_ns(r) for r in recs), recs[0].get("contacts_per_particle", "?"),
            recs[0].get("neighbor_builds", "?"), recs[-1].get("peak_rss_mb", "?")))

    def ratio(a: str, b: str, label: str, target: str) -> None:
        if a not in runs or b not in runs:
            return
        rounds = sorted(set(runs[a]) & set(runs[b]))
        wall = [ns(runs[a][r]) / ns(runs[b][r]) for r in rounds]
        cpu = [cpu_ns(runs[a][r]) / cpu_ns(runs[b][r]) for r in rounds]
        print("| %s | %.2f (%.2f-%.2f) | %.2f | %s |" % (
            label, statistics.median(wall), min(wall), max(wall), statistics.median(cpu), target))

    # The two-thread runs' waits per step (reference_scene.cc: each member's
    # us at the barriers + at or between the team's runs).
    for name in ("threads_2", "lubrication_100cP_threads_2"):
        if name in runs:
            waits = ", ".join(runs[name][r].get("waits_us_per_step", "?") for r in sorted(runs[name]))
            print()
            print("%s: waits per step, us (member 0 barrier+run / member 1), by round: %s" % (name, waits))

    print()
    print("| ratio | wall, median (range) | CPU-ns, median | target |")
    print("|---|---|---|---|")
    ratio("gyrating", "static_servo", "gyrating / static (servo plate)", "<= 1.3")
    ratio("lubrication_100cP", "dry", "lubrication 100 cP / dry", "<= 2.5 (issue 24)")
    ratio("threads_1", "threads_2", "speed-up, 2 threads over 1 (wall)", ">= 1.8 (issue 24)")
    ratio("lubrication_100cP", "lubrication_100cP_threads_2", "speed-up, 2 threads over 1, 100 cP",
          ">= 1.8 (issue 24)")
    ratio("lubrication_pass_on_dry", "dry", "dry with the lubrication pass / skipped", "(saving)")
    ratio("friction_1e-9", "frictionless", "friction 1e-9 / 0 (tangential + rotation skipped)", "(saving)")
    ratio("N100000", "N1000", "cost per particle-step, N = 100000 / 1000", "<= 1.5")
    ratio("N20000", "N1000", "cost per particle-step, N = 20000 / 1000", "<= 1.5")
    # The beds differ in contacts per particle (see the table): read these
    # with that column.
    ratio("N100000", "N5000", "cost per particle-step, N = 100000 / 5000", "<= 1.5")
    ratio("N100000", "N20000", "cost per particle-step, N = 100000 / 20000", "<= 1.5")
    return 0


if __name__ == "__main__":
    sys.exit(main())
