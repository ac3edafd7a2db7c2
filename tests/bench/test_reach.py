"""bench/reach.py and bench/sim_cpu.py: the study's baseline point as a spec,
the CPU time of each stage, the reach figure; and a real run of the `quick`
size through bench/run_reach.sh (seconds).

PYTHONPATH must hold the built client (build/python); GYROCOMP_SIM names the
gyrocomp-sim binary (ctest sets both)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gyrocomp import study
from gyrocomp.spec import load_spec

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import reach  # noqa: E402
import sim_cpu  # noqa: E402

SIM = os.environ.get("GYROCOMP_SIM", "")


@pytest.mark.parametrize("size,duration", [("reduced", 0.03), ("letter", 0.005)])
def test_the_spec_is_the_presets_baseline_point_with_a_short_stage_iv(size, duration):
    spec = reach.spec_for(size, duration)
    load_spec(spec)
    g = spec["gyratory"]
    base = study.load_preset()["sizes"][size]["base"]["gyratory"]
    assert (g["pressure_kpa"], g["speed_rpm"], g["viscosity_cp"]) == (100, 30, 100)
    assert g["duration"] == duration and g["threads"] == 1
    assert "gyrations" not in g and "target_solid_fraction" not in g
    # Everything else as the preset has it (the proto's JSON: numbers as floats, uint64 as text).
    for key, value in base.items():
        if key in reach.STOP_FIELDS:
            continue
        got = g[key]
        if isinstance(value, list):
            assert [float(v) for v in got] == [float(v) for v in value], key
        else:
            assert float(got) == float(value), key
    if size == "letter":
        assert "stiffness_scale" not in g  # the letter's material at full stiffness
    with pytest.raises(ValueError, match="duration"):
        reach.spec_for(size, 0.0)
    with pytest.raises(ValueError, match="size must be one of"):
        reach.spec_for("huge", duration)


def test_proc_stat_cpu_counts_fields_after_the_last_parenthesis():
    # A command name with spaces and parentheses; utime 150, stime 50 ticks.
    fields = ["S", "1", "2", "3", "4", "5", "6", "7", "8", "9", "10", "150", "50", "0", "0"]
    text = "4242 (a b) (c)) " + " ".join(fields) + "\n"
    assert sim_cpu.parse_proc_stat_cpu(text, 100.0) == pytest.approx(2.0)


def test_process_cpu_seconds_grows_with_work():
    t0 = sim_cpu.process_cpu_seconds(os.getpid())
    end = time.process_time() + 0.2
    while time.process_time() < end:
        pass
    t1 = sim_cpu.process_cpu_seconds(os.getpid())
    assert t0 is not None and t1 is not None and t1 - t0 >= 0.15


def test_stage_cpu_is_the_difference_of_marks():
    marks = {"fill": 0.5, "settle": 10.5, "tilt": 12.0, "load_and_gyrate": 42.0}
    s = sim_cpu.stage_cpu(marks)
    assert s == pytest.approx({"fill": 0.5, "settle": 10.0, "tilt": 1.5, "load_and_gyrate": 30.0,
                               "settle+tilt": 12.0})
    # A missing mark: the stage after it is not known either.
    s = sim_cpu.stage_cpu({"fill": 0.5, "tilt": 12.0, "load_and_gyrate": 42.0})
    assert "settle" not in s and "tilt" not in s and s["load_and_gyrate"] == pytest.approx(30.0)


def test_run_sim_marks_each_stage_line_as_it_comes(tmp_path):
    # A stand-in process that prints gyrocomp-sim's stage lines with 0.5 CPU s of work between them.
    script = ("import sys, time\n"
              "print('stage fill done: x', file=sys.stderr, flush=True)\n"
              "end = time.process_time() + 0.5\n"
              "while time.process_time() < end: pass\n"
              "print('stage settle done: x', file=sys.stderr, flush=True)\n"
              "print('stage tilt done: x', file=sys.stderr, flush=True)\n"
              "print('other', file=sys.stderr, flush=True)\n"
              "sys.exit(3)\n")
    r = sim_cpu.run_sim([sys.executable, "-c", script], tmp_path / "stderr.txt")
    assert r["rc"] == 3
    assert set(r["stage_marks"]) == {"fill", "settle", "tilt"}
    assert r["stage_marks"]["settle"] - r["stage_marks"]["fill"] >= 0.45  # the busy loop between them
    assert r["stage_cpu_s"]["settle+tilt"] <= r["cpu_s"] + 0.02
    assert (tmp_path / "stderr.txt").read_text().splitlines()[-1] == "other"


def test_reach_from_a_result():
    result = {
        "statistics": {"particles": "1000", "time_step": {"time_step": 1e-6}},
        "stages": [{"name": "fill", "end_time": 0.0, "wall_seconds": 0.1},
                   {"name": "settle", "end_time": 0.3, "wall_seconds": 50.0},
                   {"name": "tilt", "end_time": 0.31, "solid_fraction": 0.58, "wall_seconds": 5.0},
                   {"name": "load_and_gyrate", "end_time": 0.01, "solid_fraction": 0.6, "wall_seconds": 40.0}],
    }
    r = reach.reach(result, {"load_and_gyrate": 36.0, "settle+tilt": 55.0}, threads=1)
    assert r["sim_s_per_core_hour_cpu"] == pytest.approx(1.0)
    assert r["sim_s_per_core_hour_wall"] == pytest.approx(0.9)
    assert r["core_hours_per_sim_s"] == pytest.approx(1.0)
    assert r["ns_per_particle_step_cpu"] == pytest.approx(3600.0)  # 36 s / (1e4 steps x 1000)
    assert r["settle_tilt_cpu_s"] == 55.0 and r["settle_tilt_wall_s"] == pytest.approx(55.0)
    with pytest.raises(ValueError, match="no stage IV"):
        reach.reach(result, {"settle+tilt": 55.0}, threads=1)


@pytest.mark.skipif(not SIM, reason="GYROCOMP_SIM not set")
def test_a_real_run_of_the_quick_size_through_the_script(tmp_path):
    env = dict(os.environ, GYROCOMP_REACH_DIR=str(tmp_path))
    cmd = ["bash", str(ROOT / "bench" / "run_reach.sh"), "--size", "quick", "--duration", "0.004",
           "--json", str(tmp_path / "records.json")]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=240)
    assert out.returncode == 0, out.stderr
    assert "quick" in out.stdout
    (rec,) = json.loads((tmp_path / "records.json").read_text())
    assert rec["size"] == "quick" and rec["particles"] == 150
    # Stage IV stops at the first step that reaches its duration.
    assert 0.004 - 1e-12 <= rec["stage_iv_simulated_s"] <= 0.004 + 1.001 * rec["time_step"]
    assert rec["stage_iv_cpu_s"] > 0 and rec["settle_tilt_cpu_s"] > 0
    # The stages' CPU marks add up to no more than the whole process (one tick of slack).
    assert rec["settle_tilt_cpu_s"] + rec["stage_iv_cpu_s"] <= rec["process_cpu_s"] + 0.02
    assert rec["sim_s_per_core_hour_cpu"] == pytest.approx(
        rec["stage_iv_simulated_s"] * 3600 / rec["stage_iv_cpu_s"])
    assert 0 < rec["ns_per_particle_step_cpu"] < 1e6
    # Cached: a second call returns the record without running again.
    before = (tmp_path / "quick-0.004s-t1" / "reach.json").stat().st_mtime_ns
    again = reach.run_size("quick", 0.004, work=tmp_path, sim=Path(SIM))
    assert again == rec
    assert (tmp_path / "quick-0.004s-t1" / "reach.json").stat().st_mtime_ns == before
