"""A gradation from a real 12.5 mm Superpave blend end to end through a real
gyrocompd (issue 22): the Superpave preset, scaled to run in seconds (an
80 mm mold, a coarse cut, 3000 rpm, softened), is submitted with the C++
CLI's --gradation flags, runs, and ``python3 -m gyrocomp compactor`` writes
its per-gyration CSV and summary, which are checked against the job's own
result: the heights, VMA and %Gmm with the fines below the cut counted as
aggregate (docs/lab.md), and the fines' fractions the result reports."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from google.protobuf import json_format

sys.path.insert(0, os.path.dirname(__file__))

import gyrocomp.errors  # noqa: E402
from gyrocomp import lab  # noqa: E402
from gyrocomp.spec import load_spec  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]
CUT_MM = 6.0  # inside the 4.75-9.5 mm interval, so the cut's percent passing is interpolated
BINDER = 5.5  # % of the mix's mass


def _cli(*args: str) -> subprocess.CompletedProcess:
    """The C++ CLI; tried again while it cannot reach the daemon (exit 69), as a
    loaded shared machine may stall the connection's handshake (submits carry a
    request id, so a retry cannot queue the job twice)."""
    binary = os.environ.get("GYROCOMP_CLI")
    if not binary:
        pytest.skip("GYROCOMP_CLI (the gyrocomp binary) is not set")
    for _ in range(3):
        run = subprocess.run([binary, *args], capture_output=True, text=True, timeout=90)
        if run.returncode != 69:
            break
    return run


def _passing(size_mm: float) -> float:
    """The blend's percent passing, linear in log d between its sieves (docs/spec.md)."""
    sieves = lab.SUPERPAVE_12_5_SIEVES
    for (big, p_big), (small, p_small) in zip(sieves, sieves[1:]):
        if small <= size_mm <= big:
            return p_small + math.log(size_mm / small) / math.log(big / small) * (p_big - p_small)
    raise ValueError(size_mm)


def test_the_preset_is_the_documented_example():
    assert lab.superpave_spec() == load_spec(ROOT / "docs" / "examples" / "superpave_12_5.json")
    g = lab.superpave_spec(n_design=50, cut_mm=4.75).gyratory
    assert g.gyrations == 50 and g.gradation.cut_mm == 4.75
    assert (g.mold_diameter_mm, g.pressure_kpa, g.tilt_deg, g.speed_rpm) == (150, 600, 1.16, 30)


@pytest.fixture(scope="module")
def job(daemon, tmp_path_factory) -> str:
    # The preset at a size that runs in seconds: the blend's stones from 6 mm up
    # (a few hundred), 10 gyrations at 3000 rpm, softened 5x and dry.
    spec = lab.superpave_spec(n_design=10, cut_mm=CUT_MM, mold_diameter="80mm", fill_height_mm=0,
                              particles=300, speed="3000rpm", viscosity="0cP", stiffness_scale=0.2,
                              settle_energy_ratio=1e-3, settle_max_time=0.3, load_time=0.01,
                              sample_interval=0.001, snapshot_stages=True)
    spec.gyratory.ClearField("gradation")  # the CLI's flags give it back
    path = tmp_path_factory.mktemp("grad") / "superpave_small.json"
    path.write_text(json_format.MessageToJson(spec, preserving_proto_field_name=True))
    sieves = ",".join(f"{size:g}:{passing:g}" for size, passing in lab.SUPERPAVE_12_5_SIEVES)
    run = _cli("--address", daemon.address, "--quiet", "submit", "--spec", str(path), "--request-id", "grad-e2e",
               "--gradation", sieves, "--gradation-cut", f"{CUT_MM}mm")
    assert run.returncode == 0, run.stderr
    job_id = run.stdout.strip()
    with daemon.client() as c:
        c.wait(job_id, timeout=120)
    return job_id


def test_a_bad_gradation_is_refused_naming_the_field(daemon):
    run = _cli("--address", daemon.address, "submit", "--gyrations", "1",
               "--gradation", "19:100,12.5:95,9.5:120,4.75:63", "--gradation-cut", "4.75mm")
    assert run.returncode != 0
    assert "gyratory.gradation.sieves[2].percent_passing = 120: allowed >= 0 and <= 100" in run.stderr


def test_a_default_daemon_refuses_the_full_preset_naming_its_limit(client):
    # 33,279 spheres (docs/lab.md): beyond the default max-particles of 20,000.
    with pytest.raises(gyrocomp.errors.Refused, match=r"3.33e\+04 particles exceed this server's limit of 20000 \(max-particles\)"):
        client.submit(lab.superpave_spec())


def test_the_fill_follows_the_gradation(client, job):
    spec = client.get(job).spec.gyratory
    assert [(s.size_mm, s.percent_passing) for s in spec.gradation.sieves] == list(lab.SUPERPAVE_12_5_SIEVES)
    fill = client.snapshot(job, index=0)
    d_mm = 2e3 * fill.radii
    assert len(d_mm) == 300
    assert d_mm.min() >= CUT_MM - 1e-9 and d_mm.max() <= 19.0 + 1e-9
    # Most of the spheres by number are from the finest simulated interval (6-9.5 mm).
    assert np.mean(d_mm < 9.5) > 0.6


def test_the_result_reports_the_fines(client, job):
    result = client.result(job)
    fines = result.proto.gyratory.fines
    f = _passing(CUT_MM) / 100.0
    assert fines.aggregate_fraction == pytest.approx(f, rel=1e-12)
    assert fines.per_simulated_volume == pytest.approx(f / (1 - f), rel=1e-12)
    assert fines.specimen_fraction == pytest.approx(result.phi[-1] * f / (1 - f), rel=1e-12)


def test_the_compactor_export_counts_the_fines_as_aggregate(daemon, client, job, tmp_path):
    path = tmp_path / "compactor.csv"
    run = subprocess.run([sys.executable, "-m", "gyrocomp", "--address", daemon.address, "compactor", job,
                          "--binder-content", str(BINDER), "--csv", str(path)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    with open(path, newline="") as file:
        rows = list(csv.reader(file))
    assert rows[0] == ["gyration", "height_mm", "vma_percent", "gmm_percent"]
    table = client.result(job).per_gyration
    assert [int(r[0]) for r in rows[1:]] == list(table.gyration) == list(range(11))
    f = _passing(CUT_MM) / 100.0
    b = (BINDER / 1.03) / ((100 - BINDER) / 2.65)
    phi_a = table.solid_fraction / (1 - f)
    for row, h, p in zip(rows[1:], table.height, phi_a):
        assert row[1] == f"{h * 1e3:.1f}"
        assert float(row[2]) == pytest.approx(100 * (1 - p), abs=0.006)
        assert float(row[3]) == pytest.approx(100 * p * (1 + b), abs=0.006)
    # The summary: %Gmm at N_initial = 8 from the same table; N_design and N_maximum not reached.
    gmm_8 = 100 * phi_a[list(table.gyration).index(8)] * (1 + b)
    assert f"N_initial = 8: {gmm_8:.2f}" in run.stderr
    assert "N_design = 100: not reached (the run did 10)" in run.stderr
    assert "N_maximum = 160: not reached (the run did 10)" in run.stderr
    assert f"fines below the cut: {100 * f:.1f}% of the aggregate's volume" in run.stderr
    # This blend cut at 6 mm leaves 72% of its volume to the mastic, more than
    # the spheres' voids hold: the summary says so, from the first such gyration.
    over = [int(n) for n, p in zip(table.gyration, phi_a) if p > 1]
    assert (f"warning: from gyration {over[0]}" in run.stderr) if over else ("warning" not in run.stderr)
