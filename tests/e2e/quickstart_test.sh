#!/usr/bin/env bash
# The README's first command at its smallest setting: deploy/quickstart.sh
# --quick against the built tree, then checks what it promises: a finished
# job, the fits and time scales printed, a curve CSV with every sample and
# PNG plots.
# usage: tests/e2e/quickstart_test.sh BUILD_DIR
set -euo pipefail
build_dir=$1
cd "$(dirname "$0")/../.."
out=$(mktemp -d /tmp/gyrocomp-quickstart.XXXXXX)
trap 'rm -rf "$out"' EXIT
fail() { echo "quickstart_test: $*" >&2; exit 1; }

log="$out/quickstart.log"
bash deploy/quickstart.sh --quick --no-setup --build-dir "$build_dir" --data-dir "$out/data" \
  --port 0 >"$log" 2>&1 || { cat "$log" >&2; fail "deploy/quickstart.sh --quick failed"; }
cat "$log"

grep -q "SUCCEEDED" "$log" || fail "the job did not succeed"
grep -q "time scales: " "$log" || fail "no time scales printed"
grep -q "fits of phi" "$log" || fail "no fit table printed"
grep -q "%\s*phi" "$log" || fail "no progress lines printed"
# The curve: a header and one row per sample of the stored result.
samples=$(/usr/bin/python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["gyratory"]["samples"]))' \
  "$out/data/result.json")
rows=$(($(wc -l <"$out/data/curve.csv") - 1))
[ "$samples" -gt 10 ] || fail "only $samples samples"
[ "$rows" = "$samples" ] || fail "curve.csv has $rows rows, the result $samples samples"
head -1 "$out/data/curve.csv" | grep -q "^t_s,.*solid_fraction" || fail "curve.csv header"
# The specimen: its snapshots for ParaView and OVITO (read back by VTK and ASE), and two pictures.
/usr/bin/python3 - "$out/data/snapshots" <<'PY' || fail "the snapshots do not read back"
import sys
sys.path.insert(0, "tests/client/python")
from snapshot_readers import read_lammps, read_pvd
folder = sys.argv[1]
datasets = read_pvd(f"{folder}/series.pvd")
assert len(datasets) == 5 * 3, len(datasets)  # fill, settle, t = 0 (the tilt's end), 0.05 s, 0.1 s
assert all(d.GetNumberOfPoints() == 200 for _, part, d in datasets if part == 0)
assert len(read_lammps(f"{folder}/series.dump")) == 6
print("quickstart_test: snapshots read back (VTK, ASE)")
PY
for png in curve fits histograms section stages; do
  f="$out/data/$png.png"
  [ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "$f is not a PNG"
  [ "$(stat -c %s "$f")" -gt 10000 ] || fail "$f is too small to hold a plot"
done
# The daemon was stopped on exit: nothing listens any more.
! pgrep -f -- "--data-dir $out/data" >/dev/null || fail "gyrocompd still running after the quickstart"
echo "quickstart_test: ok"
