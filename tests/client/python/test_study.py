"""The letter's study: the findings' numbers on synthetic curves, the preset,
and the quick study end to end (submit, wait, report) against a real gyrocompd."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from gyrocomp import cli
from gyrocomp import study as studies
from gyrocomp import study_findings as sf
from gyrocomp import study_report

from conftest import is_png

ROOT = Path(__file__).resolve().parents[3]
FIGURES = ["fig2a_speeds.png", "fig2b_viscosities_100kPa.png", "fig2c_viscosities_600kPa.png",
           "fig2d_pressures.png", "fig3_force_histograms.png", "fig4a_phi_T_tilde.png",
           "fig4b_visco_plastic_T_tilde.png", "fig5_elastic_compaction.png"]


# Findings on synthetic curves ----------------------------------------------------------------------

def _log_curve(offset: float, x: np.ndarray | None = None) -> sf.Curve:
    x = np.geomspace(0.1, 100, 200) if x is None else x
    return x, 0.55 + 0.01 * np.log10(x) + offset


def test_spread_of_shifted_curves_is_the_shift():
    s = sf.spread([_log_curve(0.0), _log_curve(0.003), _log_curve(0.01)])
    assert s.valid and s.curves == 3
    assert s.max == pytest.approx(0.01, abs=1e-12)
    assert s.rms == pytest.approx(0.01, abs=1e-12)
    assert s.x_min == pytest.approx(0.1) and s.x_max == pytest.approx(100)


def test_spread_uses_the_common_range_only():
    wide = _log_curve(0.0, np.geomspace(0.01, 1000, 300))
    narrow = _log_curve(0.002, np.geomspace(1, 10, 50))
    s = sf.spread([wide, narrow])
    assert s.x_min == pytest.approx(1) and s.x_max == pytest.approx(10)
    assert s.max == pytest.approx(0.002, abs=1e-9)
    assert not sf.spread([wide]).valid
    assert not sf.spread([_log_curve(0, np.geomspace(0.1, 1, 10)), _log_curve(0, np.geomspace(2, 3, 10))]).valid


def test_spread_growing_linearly_in_log_x():
    x = np.geomspace(1, 1000, 100)
    a = (x, 0.6 + 0 * x)
    b = (x, 0.6 + 0.003 * np.log10(x))  # apart by 0 at x=1, 0.009 at x=1000
    s = sf.spread([a, b], points=31)
    assert s.max == pytest.approx(0.009, abs=1e-9) and s.x_at_max == pytest.approx(1000)
    # RMS of a linear ramp from 0 to 0.009 on a uniform grid in log x.
    ramp = np.linspace(0, 0.009, 31)
    assert s.rms == pytest.approx(np.sqrt(np.mean(ramp**2)), rel=1e-9)


def test_merge_point_of_curves_that_come_together():
    x = np.geomspace(0.1, 1000, 400)
    # Apart by 0.02 exp(-x/5): within 0.002 once x > 5 ln 10 = 11.5; phi there ~ 0.59.
    base = 0.59 + 0.01 * np.log10(x / 11.513)
    curves = [(x, base - k * 0.01 * np.exp(-x / 5)) for k in range(3)]
    m = sf.merge_point(curves, tolerance=0.002, points=200)
    assert m.merged and not m.always
    assert m.x == pytest.approx(5 * math.log(10), rel=0.03)
    assert m.phi == pytest.approx(0.59, abs=0.001)
    assert m.max_spread == pytest.approx(0.02 * math.exp(-0.1 / 5), rel=0.01)
    assert m.end_spread < 1e-6


def test_merge_point_never_or_always():
    x = np.geomspace(1, 10, 50)
    apart = sf.merge_point([(x, 0.6 + 0 * x), (x, 0.61 + 0 * x)], tolerance=0.002)
    assert not apart.merged and math.isnan(apart.phi) and apart.end_spread == pytest.approx(0.01)
    together = sf.merge_point([(x, 0.6 + 0 * x), (x, 0.6005 + 0 * x)], tolerance=0.002)
    assert together.merged and together.always and together.x == pytest.approx(1)
    # A late excursion undoes an earlier merge: the merge is where they stay together.
    late = 0.6 + 0.01 * (x > 8)
    m = sf.merge_point([(x, 0.6 + 0 * x), (x, late)], tolerance=0.002)
    assert not m.merged


def test_perfect_collapse():
    t_tilde = np.geomspace(1, 1000, 100)
    shifts = [0.0, 0.005, 0.012]  # Delta phi_e per pressure
    raw = [(t_tilde, 0.58 + 0.01 * np.log10(t_tilde) + d) for d in shifts]
    corrected = [(x, y - d) for (x, y), d in zip(raw, shifts)]
    c = sf.collapse(raw, corrected)
    assert c.raw.max == pytest.approx(0.012) and c.raw.rms == pytest.approx(0.012)
    assert c.corrected.max == pytest.approx(0.0, abs=1e-12)
    assert c.rms_ratio == pytest.approx(0.0, abs=1e-9)
    half = sf.collapse(raw, [(x, y - d / 2) for (x, y), d in zip(raw, shifts)])
    assert half.rms_ratio == pytest.approx(0.5, rel=1e-9) and half.max_ratio == pytest.approx(0.5, rel=1e-9)


def test_force_tail_of_synthetic_distributions():
    edges = np.geomspace(0.01, 10, 25)
    centers = np.sqrt(edges[:-1] * edges[1:])
    density = np.where(centers >= 1, 2.0 * np.exp(-1.5 * centers), 0.8 * centers**0.7)
    tail = sf.force_tail(centers, density, np.full(len(centers), 100))
    assert tail.beta == pytest.approx(1.5, rel=1e-9) and tail.beta_r_squared == pytest.approx(1.0)
    assert tail.alpha == pytest.approx(0.7, rel=1e-9) and tail.alpha_r_squared == pytest.approx(1.0)
    assert tail.bins_above >= 3 and tail.bins_below >= 3
    few = sf.force_tail(centers, density, np.full(len(centers), 2))  # too few contacts per bin
    assert math.isnan(few.beta) and few.bins_above == 0
    assert sf.relative_spread([1.0, 1.2, 0.8]) == pytest.approx(0.4)
    assert math.isnan(sf.relative_spread([1.0, float("nan")]))


def test_hcp_closed_form():
    assert study_report.hcp_delta_phi(0.0) == pytest.approx(0.0)
    # Small overlaps: the cell shrinks by (1 - x/2)^3, the lenses are O(x^2): dphi ~ 1.5 phi_HCP x.
    assert study_report.hcp_delta_phi(1e-5) == pytest.approx(1.5 * study_report.HCP_PHI * 1e-5, rel=1e-4)
    # The daemon's value at delta_n / r = 0.005666 (a 1000 kPa, E = 15 GPa run): 0.006275.
    assert study_report.hcp_delta_phi(0.005666) == pytest.approx(0.006275, rel=2e-4)
    assert study_report.hertz_overlap_ratio(1e6, 15e9) == pytest.approx(0.005666, rel=1e-3)


# The preset -----------------------------------------------------------------------------------------

def test_preset_file_is_the_built_in_one():
    """docs/study/letter_study.json is what `study letter` submits (edit both)."""
    with open(ROOT / "docs" / "study" / "letter_study.json", encoding="utf-8") as file:
        assert json.load(file) == studies.LETTER_STUDY
    data = studies.load_preset(ROOT / "docs" / "study" / "letter_study.json")
    points = sum(len(g["pressures_kpa"]) * len(g["speeds_rpm"]) * len(g["viscosities_cp"]) * len(g.get("seeds", [1]))
                 for g in data["groups"] if not g.get("control"))
    assert points == 24  # the letter's 21, and the baseline on three packings
    assert studies.control_groups(data) == {"upright", "stiff"}
    assert set(data["sizes"]) == {"letter", "reduced", "quick"}
    assert data["sizes"]["letter"]["base"]["gyratory"]["mold_diameter_mm"] == 40  # 20 d
    assert data["sizes"]["reduced"]["base"]["gyratory"]["mold_diameter_mm"] == 40


def test_preset_is_checked():
    with pytest.raises(ValueError, match=r"groups\[0\] \(speeds\): 'speeds_rpm' must be a non-empty list"):
        bad = json.loads(json.dumps(studies.LETTER_STUDY))
        bad["groups"][0]["speeds_rpm"] = []
        studies.load_preset(bad)
    bad = json.loads(json.dumps(studies.LETTER_STUDY))
    bad["sizes"]["quick"]["base"]["gyratory"]["no_such_field"] = 1
    with pytest.raises(ValueError, match="no_such_field"):
        studies.load_preset(bad)


def test_request_ids_name_the_study_and_follow_the_spec():
    data = studies.load_preset()
    ids = [studies.request_id(data, "quick", g) for g in studies.groups_at(data, "quick")]
    assert all(re.fullmatch(r"study-letter-quick-(speeds|viscosities|pressures|seeds|upright)-[0-9a-f]{12}", i)
               for i in ids) and len(ids) == 5  # 'stiff' runs at the reduced size only
    changed = json.loads(json.dumps(studies.LETTER_STUDY))
    changed["sizes"]["quick"]["base"]["gyratory"]["seed"] = 2
    assert studies.request_id(changed, "quick", changed["groups"][0]) != ids[0]


# The quick study end to end ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def quick_study(daemon, tmp_path_factory):
    """`study letter --quick --out DIR` against the daemon: submits, waits, reports."""
    out = tmp_path_factory.mktemp("study")
    code = cli.main(["--address", daemon.address, "study", "letter", "--quick", "--wait-timeout", "240",
                     "--out", str(out)])
    return daemon, out, code


def test_quick_study_runs_every_point(quick_study):
    daemon, out, code = quick_study
    assert code == 0, (out / "summary.md").read_text() if (out / "summary.md").exists() else daemon.log.read_text()
    manifest = studies.Manifest.load(out / "manifest.json")
    assert [g.name for g in manifest.groups] == ["speeds", "viscosities", "pressures", "seeds", "upright"]
    assert [g.points for g in manifest.groups] == [4, 12, 5, 3, 1]
    with daemon.client() as client:
        runs = studies.collect(client, manifest)
        assert len(runs) == 25 and all(r.ok for r in runs)
        assert [r.parameter("tilt_deg") for r in runs if r.group == "upright"] == [0]
        seeds = [r.parameter("seed") for r in runs if r.group == "seeds"]
        assert seeds == [1, 2, 3]
        # Submitting again is idempotent: the same sweeps.
        again = studies.submit(client, None, "quick")
        assert again.sweep_ids == manifest.sweep_ids


def test_quick_study_figures(quick_study):
    _, out, _ = quick_study
    for name in FIGURES:
        assert is_png(out / name, min_bytes=20000), name


def test_quick_study_summary(quick_study):
    daemon, out, _ = quick_study
    text = (out / "summary.md").read_text()
    manifest = studies.Manifest.load(out / "manifest.json")
    with daemon.client() as client:
        runs = studies.collect(client, manifest)
    for run in runs:
        assert f"`{run.job_id[:8]}`" in text
    assert "## Findings" in text and "## Fitted parameters" in text and "## Size and acceleration" in text
    for number in range(1, 5):
        assert re.search(rf"^### {number}\. .*\n\n- The letter: .*\n- Method: .*\n- Measured: .*\n- Verdict: \*\*"
                         r"(agree|disagree|cannot tell)\*\*", text, re.M), number
    assert "stiffness_scale" in text and "Quick size" in text
    found = json.loads((out / "findings.json").read_text())
    assert [f["number"] for f in found["findings"]] == [1, 2, 3, 4]
    # The repeated point (100 kPa, 30 rpm, 100 cP, seed 1, in every group) is deterministic.
    assert re.search(r"100 kPa, 30 rpm, 100 cP: 4 runs, largest phi difference 0\b", text)


def test_report_from_sweep_ids_and_find_by_size(quick_study, tmp_path):
    daemon, out, _ = quick_study
    manifest = studies.Manifest.load(out / "manifest.json")
    code = cli.main(["--address", daemon.address, "study", "report", "--sweeps", ",".join(manifest.sweep_ids),
                     "--out", str(tmp_path / "a")])
    assert code == 0 and (tmp_path / "a" / "summary.md").exists()
    assert "Size **quick**" in (tmp_path / "a" / "summary.md").read_text()
    # Without ids: the study of that size is found by its sweeps' request ids.
    with daemon.client() as client:
        assert studies.find(client, None, "quick").sweep_ids == manifest.sweep_ids


def test_study_usage_errors(daemon, tmp_path, capsys):
    assert cli.main(["--address", daemon.address, "study", "letter", "--size", "huge"]) == 64
    assert "size must be one of reduced, letter, quick" in capsys.readouterr().err
    assert cli.main(["--address", daemon.address, "study", "report", "--size", "letter",
                     "--out", str(tmp_path)]) == 64
    assert "no sweep of study 'letter' at size 'letter'" in capsys.readouterr().err
    # The reduced size adjusts its 600 and 1000 kPa points: one sweep a group cannot hold them.
    assert cli.main(["--address", daemon.address, "study", "letter", "--size", "reduced"]) == 64
    assert "run it point by point with `gyrocomp study run`" in capsys.readouterr().err
