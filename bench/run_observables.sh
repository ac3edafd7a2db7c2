#!/bin/bash
# Issue 6, item 5 ("observables only at their intervals"), measured: the
# default gyratory job (docs/examples/default.json), dry and 10 ms of stage
# IV, once sampled at its interval (2 ms) and once at every step (a sample
# interval of 0.1 us, below the time step: solid fraction, pressure, coordination and
# kinetic energy each step). Reports stage IV's wall time of each (the
# result's stages[].wall_seconds; filling, settling and tilting are the same
# work in both) and their ratio, the saving. Rounds alternate the two runs.
# usage: bench/run_observables.sh [ROUNDS]   (default 3)
# environment: GYROCOMP_BUILD_DIR (default <repo>/build)
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/.." && pwd)
build=${GYROCOMP_BUILD_DIR:-"$repo/build"}
sim="$build/server/gyrocomp-sim"
ROUNDS=${1:-3}
[ -x "$sim" ] || cmake --build "$build" --target gyrocomp-sim -j2 >&2
out=$(mktemp -d /tmp/gyrocomp-observables.XXXXXX)

/usr/bin/python3 - "$repo/docs/examples/default.json" "$out" <<'EOF'
import json, sys
spec = json.load(open(sys.argv[1]))
for name, interval in (("intervals", 0.002), ("every_step", 1e-7)):
    s = json.loads(json.dumps(spec))
    g = s["gyratory"]
    g["viscosity_cp"] = 0
    g["duration"] = 0.01
    g["sample_interval"] = interval
    json.dump(s, open(f"{sys.argv[2]}/{name}.json", "w"), indent=1)
EOF

echo "# $(date -u '+%F %T UTC'); $(nproc) cores; gyrocomp $(git -C "$repo" describe --always --dirty); $ROUNDS rounds; files in $out"
for r in $(seq 1 "$ROUNDS"); do
  for name in intervals every_step; do
    echo "round $r: $name" >&2
    "$sim" --spec "$out/$name.json" --out "$out/${name}_r$r.result.json" 2>"$out/${name}_r$r.log"
  done
done

/usr/bin/python3 - "$out" "$ROUNDS" <<'EOF'
import json, statistics, sys
out, rounds = sys.argv[1], int(sys.argv[2])
def stage4(name, r):
    d = json.load(open(f"{out}/{name}_r{r}.result.json"))
    if d["status"] != "SUCCEEDED":
        sys.exit(f"{name} round {r}: {d['status']}")
    stage = [s for s in d["stages"] if s["name"] == "load_and_gyrate"][0]
    return stage["wall_seconds"], len(d["samples"])
rows = {n: [stage4(n, r) for r in range(1, rounds + 1)] for n in ("intervals", "every_step")}
ratios = [b[0] / a[0] for a, b in zip(rows["intervals"], rows["every_step"])]
print("| sampling | samples | stage IV wall s, median (range) |")
print("|---|---|---|")
for n, v in rows.items():
    t = [x[0] for x in v]
    print(f"| {n} | {v[0][1]} | {statistics.median(t):.3f} ({min(t):.3f}-{max(t):.3f}) |")
print(f"\nsaving of sampling at the intervals (every step / intervals, per round): "
      f"{statistics.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f})")
EOF
