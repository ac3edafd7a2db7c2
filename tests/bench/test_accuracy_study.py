"""bench/accuracy/accuracy_study.py: the knob settings, their exact siblings,
the post-loading error window and the tables, on curves written here (the
study's own runs take minutes each; their results are in bench/RESULTS.md).

PYTHONPATH must hold the built client (build/python), for the specs' check."""

from __future__ import annotations

import csv
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from gyrocomp.spec import load_spec

ROOT = Path(__file__).resolve().parents[2]


def _load_module():
    spec = importlib.util.spec_from_file_location("accuracy_study", ROOT / "bench" / "accuracy" / "accuracy_study.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


acc = _load_module()
KNOB_SETTINGS = [n for n, o in acc.SETTINGS.items() if "lubrication_cutoff_max_d" in o]


def test_every_knob_setting_has_an_exact_sibling_with_the_knob_off():
    assert len(KNOB_SETTINGS) >= 3
    for name in KNOB_SETTINGS:
        sibling = acc.exact_sibling(name)
        assert sibling is not None and sibling != name
        plain = {k: v for k, v in acc.SETTINGS[name].items() if k != "lubrication_cutoff_max_d"}
        assert acc.SETTINGS[sibling] == plain
        assert acc.spec_for(name)["gyratory"]["lubrication_cutoff_max_d"] < 1
        assert "lubrication_cutoff_max_d" not in acc.spec_for(sibling)["gyratory"]
    # Settings without a knob have none; a knob without its sibling is an error.
    assert acc.exact_sibling(acc.REFERENCE) is None
    with pytest.raises(KeyError, match="no setting"):
        acc.exact_sibling("k", {"k": {"stiffness_scale": 0.3, "lubrication_cutoff_max_d": 0.5}})


def test_every_setting_is_a_valid_spec_and_the_study_is_wet():
    for name in acc.SETTINGS:
        spec = acc.spec_for(name)
        load_spec(spec)  # the client's parse: every field exists
        assert spec["gyratory"]["viscosity_cp"] == 100
        assert spec["gyratory"]["load_time"] == acc.LOAD_TIME
        # h_max above h_min (0.1 d by default): the engine's rule for the pair.
        assert spec["gyratory"].get("lubrication_cutoff_max_d", 1.0) > 0.1


def test_window_errors_interpolate_onto_the_reference_after_the_transient():
    t_ref = np.linspace(0.0, 0.03, 61)
    y_ref = 0.6 + t_ref
    t = np.linspace(0.0, 0.03, 31)  # coarser: interpolated
    y = 0.6 + t + np.where(t < 0.015, 0.05, 0.002)  # a large error before the window only
    y[-1] -= 0.004  # the last sample: 0.002 below the reference
    e = acc.window_errors(t_ref, y_ref, t, y, 0.015)
    assert e["t0"] == pytest.approx(0.015) and e["t1"] == pytest.approx(0.03)
    assert e["n"] == 31
    assert e["max"] == pytest.approx(0.002, abs=1e-12)
    assert 0 < e["mean"] < 0.002
    assert e["rms"] == pytest.approx(np.sqrt(np.mean((np.interp(t_ref[30:], t, y) - y_ref[30:]) ** 2)))
    with pytest.raises(ValueError, match="before the reference's window"):
        acc.window_errors(t_ref, y_ref, t[:20], y[:20], 0.015)


def _write_run(work: Path, name: str, t, phi, delta_phi_e, cpu, cpu_iv, dt=1e-7, scale=1.0):
    d = work / acc.slug(name)
    d.mkdir(parents=True)
    (d / "meta.json").write_text(json.dumps({"name": name, "rc": 0, "cpu_s": cpu, "wall_s": cpu,
                                             "stage_cpu_s": {"load_and_gyrate": cpu_iv}}))
    (d / "result.json").write_text(json.dumps({
        "elastic": {"delta_phi": delta_phi_e},
        "statistics": {"time_step": {"time_step": dt, "binding": "rayleigh"}, "neighbor_builds": "7"}}))
    with open(d / "curve.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "solid_fraction", "visco_plastic_solid_fraction"])
        for ti, p in zip(t, phi):
            w.writerow([repr(float(ti)), repr(float(p)), repr(float(p - delta_phi_e))])


def test_the_tables_measure_knobs_against_their_sibling_and_softened_runs_as_phi_minus_dphi_e(
        tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(acc, "WORK", tmp_path)
    t = np.linspace(0.0, 0.03, 61)
    ref = 0.60 + 0.5 * t
    soft = "E x0.2  f=0.2"
    knob = "E x0.2  f=0.2 hmax 0.25d"
    assert acc.exact_sibling(knob) == soft
    _write_run(tmp_path, acc.REFERENCE, t, ref, 0.001, cpu=500.0, cpu_iv=400.0)
    # Softened: 0.003 too high raw, its Delta phi_e 0.004 (so phi - Delta phi_e is 0.000 off).
    _write_run(tmp_path, soft, t, ref + 0.003 + 0.0005 * np.sin(400 * t), 0.004, cpu=100.0, cpu_iv=80.0)
    # The knob: its sibling's curve, 0.0007 higher from 10 ms on, and twice as fast in stage IV.
    _write_run(tmp_path, knob, t, ref + 0.003 + 0.0005 * np.sin(400 * t) + np.where(t >= 0.01, 0.0007, 0.0),
               0.004, cpu=60.0, cpu_iv=40.0)
    a = acc.analyse()
    rows = {r["name"]: r for r in a["rows"]}
    assert set(rows) == {acc.REFERENCE, soft, knob}
    s = rows[soft]
    assert s["raw"]["max"] == pytest.approx(0.0035, abs=1e-5)
    assert s["vp"]["max"] == pytest.approx(0.0005, abs=1e-5)  # 0.0035 - 0.004 + 0.001
    k = rows[knob]["knob"]
    assert k["sibling"] == soft
    assert k["phi"]["max"] == pytest.approx(0.0007, abs=1e-12)
    assert k["phi"]["mean"] == pytest.approx(0.0007, abs=1e-12)
    assert k["vp"]["max"] == pytest.approx(0.0007, abs=1e-12)
    assert k["speedup"] == pytest.approx(100 / 60) and k["speedup_iv"] == pytest.approx(2.0)
    assert k["phi0"] == 0.0
    assert "knob" not in rows[soft]
    # The fronts: the reference, and the cheaper settings read as phi - Delta phi_e.
    on_cpu = {(n, how) for n, how, _, _, f in a["cand_cpu"] if f}
    assert (acc.REFERENCE, "raw") in on_cpu and (knob, "phi-dphi_e") in on_cpu
    assert (soft, "raw") not in on_cpu  # dominated by its own reading as phi - Delta phi_e
    acc.table()
    out = capsys.readouterr().out
    assert "Knobs against their exact sibling" in out
    knob_table = out.split("Knobs against their exact sibling", 1)[1]
    line = next(ln for ln in knob_table.splitlines() if ln.startswith(knob))
    assert soft in line.removeprefix(knob)
    assert "0.00070" in line and "2.00" in line
    # Without the reference, the knob table still prints.
    import shutil
    shutil.rmtree(tmp_path / acc.slug(acc.REFERENCE))
    acc.table()
    out = capsys.readouterr().out
    assert "has not run" in out and "Knobs against their exact sibling" in out


def test_the_plot_is_written_from_the_cached_runs(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    monkeypatch.setattr(acc, "WORK", tmp_path / "runs")
    t = np.linspace(0.0, 0.03, 61)
    _write_run(tmp_path / "runs", acc.REFERENCE, t, 0.6 + t, 0.001, cpu=500.0, cpu_iv=400.0)
    _write_run(tmp_path / "runs", "E x0.2  f=0.2", t, 0.601 + t, 0.004, cpu=100.0, cpu_iv=80.0)
    _write_run(tmp_path / "runs", "E x0.2  f=0.2 hmax 0.5d", t, 0.6012 + t, 0.004, cpu=90.0, cpu_iv=70.0)
    out = tmp_path / "pareto.png"
    acc.plot(out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
