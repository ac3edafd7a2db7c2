"""bench/scaling_model.py and bench/ranks_table.py (issue 23): the model's
geometry and terms on numbers worked by hand, its limits, its check against
measured cells; the table maker on constructed run_ranks.sh logs (rank cells
n/a without an MPI mode, ratios, the peers' 2-process check, ranks.json).
No MPI and no timing here."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import scaling_model as sm  # noqa: E402

PY = "/usr/bin/python3"


def test_the_cell_is_two_largest_radii_plus_the_lubrication_range_plus_the_skin():
    inp = sm.Inputs()
    assert inp.cell_mm(False) == pytest.approx(2.4 + 0.2)
    assert inp.cell_mm(True) == pytest.approx(2.4 + 2.0 + 0.2)
    # <d^3> of diameters uniform in [0.8, 1.2] d is 1.04 d^3
    assert inp.mean_volume_mm3() == pytest.approx(math.pi / 6 * 1.04 * 8.0)


def test_a_specimen_as_tall_as_wide_holds_n_spheres_at_phi():
    inp = sm.Inputs()
    s = sm.specimen_aspect(inp, 1e5)
    assert s.height_mm == pytest.approx(s.diameter_mm)
    volume = math.pi / 4 * s.diameter_mm ** 2 * s.height_mm
    assert volume * inp.phi == pytest.approx(1e5 * inp.mean_volume_mm3())
    assert s.height_mm == pytest.approx(97.4, abs=0.1)


def test_ghost_fraction_is_one_cell_each_side_of_an_inner_slab_one_at_the_ends():
    assert sm.ghost_fraction(2.0, 10.0, 1) == 0.0
    assert sm.ghost_fraction(2.0, 10.0, 2) == pytest.approx(0.2)  # both slabs are end slabs
    assert sm.ghost_fraction(2.0, 10.0, 3) == pytest.approx(0.4)


def test_one_rank_is_the_cost_alone_and_two_ranks_add_each_term():
    inp = sm.Inputs(cost_dry_ns=50.0, latency_us=1.0, bandwidth_gbps=1.0, allreduce_us=2.0, bcast_us=3.0)
    spec = sm.Specimen(n=10000, height_mm=52.0, diameter_mm=40.0)  # 20 cells of 2.6 mm
    one = sm.model_step(inp, spec, 1, wet=False)
    assert one.total_us == pytest.approx(10000 * 50e-3) and one.comm_us == 0.0
    two = sm.model_step(inp, spec, 2, wet=False, servo=True)
    gf = 2.6 / 26.0
    assert two.ghost_fraction == pytest.approx(gf)
    assert two.compute_us == pytest.approx(5000 * (1 + gf) * 50e-3)
    assert two.ghost_latency_us == pytest.approx(1.0)                 # one neighbour
    assert two.ghost_bytes_us == pytest.approx(gf * 5000 * 120 / 1e3)  # 120 bytes a ghost, 1e3 bytes/us
    assert two.or_us == pytest.approx(2.0)                            # one stage
    assert two.chain_us == pytest.approx(1.0 + 3.0)                   # one hop, one broadcast stage
    fixed = sm.model_step(inp, spec, 2, wet=False, servo=False)
    assert fixed.chain_us == 0.0
    eight = sm.model_step(inp, spec, 8, wet=False, servo=True)
    assert eight.ghost_latency_us == pytest.approx(2.0)                # two neighbours
    assert eight.or_us == pytest.approx(3 * 2.0)
    assert eight.chain_us == pytest.approx(7 * 1.0 + 3 * 3.0)


def test_slabs_stop_at_one_cell_and_the_speed_up_stays_below_half_the_layers():
    inp = sm.Inputs(latency_us=0.0, bandwidth_gbps=1e12, allreduce_us=0.0, bcast_us=0.0)
    spec = sm.specimen_aspect(inp, 1e5)
    layers = sm.model_step(inp, spec, 1, wet=False).layers
    assert layers == 37
    assert sm.model_step(inp, spec, layers, wet=False).feasible
    assert not sm.model_step(inp, spec, layers + 1, wet=False).feasible
    bound = spec.height_mm / (2 * inp.cell_mm(False))
    assert max(sm.speedup(inp, spec, p, False) for p in range(1, layers + 1)) < bound
    assert sm.model_step(inp, spec, 1, wet=True).layers == 21


def test_model_writes_its_table_and_plot(tmp_path):
    md, png = tmp_path / "m.md", tmp_path / "m.png"
    subprocess.run([PY, str(ROOT / "bench/scaling_model.py"), "model", "--max-ranks", "8",
                    "--out-md", str(md), "--out-png", str(png)], check=True, capture_output=True)
    text = md.read_text()
    assert "## Strong scaling" in text and "## Weak scaling" in text
    assert "## The reference scene on 2 ranks" in text
    assert png.stat().st_size > 10000


def test_check_compares_the_two_rank_prediction_and_fails_beyond_the_tolerance():
    # The 20,000 bed (117.0 mm): the model at w = 1 gives about 1.89x on 2 ranks dry.
    base = [PY, str(ROOT / "bench/scaling_model.py"), "check", "--latency-us", "0.4", "--bandwidth-gbps", "8"]
    ok = subprocess.run(base + ["--cell", "20000:dry:fixed:40:21.3", "--tolerance", "0.05"],
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert "| 20000 | dry | fixed | 117.0 |" in ok.stdout
    off = subprocess.run(base + ["--cell", "20000:dry:fixed:40:30", "--tolerance", "0.05"],
                         capture_output=True, text=True)
    assert off.returncode == 1


def write(path: Path, text: str) -> None:
    path.write_text(text)


def repeat(ns: float, extra: str = "") -> str:
    return ("# scene\nrepeat index=1 %sn=5000 steps=100 wall_s=0.1 cpu_use=1.00 ns_per_particle_step=%.1f "
            "neighbor_builds=0 contacts_per_particle=3.94\n" % (extra, ns))


def peer_log(ns: float, procs: int, grid: str) -> str:
    wall = ns * 5000 * 100 * 1e-9
    return ("  %s MPI processor grid\nLoop time of 0.5 on %d procs for 1000 steps with 5000 atoms\n"
            "Loop time of %.6f on %d procs for 100 steps with 5000 atoms\n\nNeighbor list builds = 0\n"
            "Loop time of 0 on %d procs for 0 steps with 5000 atoms\nCONTACTS_PER_PARTICLE 3.94\n"
            % (grid, procs, wall, procs, procs))


def test_the_table_marks_rank_cells_without_an_mpi_mode_na_and_takes_ratios(tmp_path):
    write(tmp_path / "g_fixed_dry_N5000_t1_r1.log", repeat(50.0))
    write(tmp_path / "g_fixed_dry_N5000_t2_r1.log", repeat(30.0))
    write(tmp_path / "g_fixed_dry_N5000_r1_r1.log", "# run_ranks: n/a: no MPI mode in this binary\n")
    write(tmp_path / "g_fixed_dry_N5000_r2_r1.log", repeat(50.0) + repeat(51.0))  # each rank ran it all
    write(tmp_path / "g_servo_dry_N5000_t1_r1.log", repeat(50.0))
    write(tmp_path / "g_servo_dry_N5000_r2_r1.log",
          repeat(25.0, "ranks=2 ghost_fraction=0.170 comm_us_per_step=6.5 "))
    write(tmp_path / "p_lmp_N5000_p1_r1.log", peer_log(150.0, 1, "1 by 1 by 1"))
    write(tmp_path / "p_lmp_N5000_p2_r1.log", peer_log(80.0, 2, "1 by 2 by 1"))
    write(tmp_path / "p_lig_N5000_p2_r1.log", peer_log(75.0, 2, "1 by 2 by 1"))
    write(tmp_path / "pingpong.log", "pingpong ranks=2 latency_us=0.4 bandwidth_GBps=8.0 allreduce_us=0.5 "
                                     "bcast_us=0.3\n")
    out_json = tmp_path / "ranks.json"
    r = subprocess.run([PY, str(ROOT / "bench/ranks_table.py"), str(tmp_path), "--json", str(out_json)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    t = r.stdout
    assert "| 5000 | gyrocomp | fixed | dry | 1 rank (mpirun) | 0 | n/a: no MPI mode in this binary |" in t
    assert "2 repeat lines" in t
    assert "| 5000 | gyrocomp | servo | dry | 2 ranks (mpirun) | 1 | 25.0 (25.0) |" in t
    assert "| 0.170 | 6.5 |" in t
    assert "| 5000 | fixed | dry | 2 threads over 1 (speed-up) | 1.67 |" in t
    assert "| 5000 | servo | dry | 2 ranks over 1 thread (speed-up) | 2.00 |" in t
    assert "| 5000 | servo | dry | LIGGGHTS 2 processes / gyrocomp 2 ranks (> 1: gyrocomp faster) | 3.00 |" in t
    assert "| 5000 | fixed | dry | LAMMPS 2 processes over 1 (its speed-up) | 1.88 |" in t
    assert "| LAMMPS | 5000 | 2 | 1x2x1 | 5000 | 3.940 / 3.940 |" in t
    assert "latency 0.40 us, bandwidth 8.00 GB/s" in t
    m = json.loads(out_json.read_text())
    assert m["cells"]["servo_dry_5000"]["ns_r2"] == 25.0
    assert m["cells"]["servo_dry_5000"]["ghost_fraction_r2"] == 0.17
    assert m["cells"]["fixed_dry_5000"]["ns_r2"] is None
    assert m["pingpong"]["latency_us"] == 0.4
    # The model reads the same file.
    c = subprocess.run([PY, str(ROOT / "bench/scaling_model.py"), "check", "--measured", str(out_json)],
                       capture_output=True, text=True)
    assert c.returncode == 0, c.stderr
    assert "| 5000 | dry | servo | 29.5 |" in c.stdout and "0.176 / 0.170" in c.stdout
