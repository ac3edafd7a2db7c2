"""The compactor-style per-gyration export (gyrocomp.lab) of a real job:
heights to 0.1 mm, VMA, %Gmm from the binder content, the gyration-level
summary and the densification slope."""

from __future__ import annotations

import io
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))

from conftest import tiny  # noqa: E402
from gyrocomp import lab  # noqa: E402


@pytest.fixture(scope="module")
def result(daemon):
    # Three gyrations in 0.06 s: fast, to have rows (the physics is beside the point here).
    with daemon.client() as c:
        job = c.submit(tiny(speed_rpm=3000, duration=0, gyrations=3, sample_interval=0.005))
        c.wait(job, timeout=90)
        return c.result(job)


def test_binder_volume_ratio_from_the_lab_quantities():
    # 5.5 % binder of gravity 1.03 on a 2.65 aggregate: 0.1497 of the aggregate's volume.
    assert lab.binder_volume_ratio(5.5, 1.03, 2.65) == pytest.approx((5.5 / 1.03) / (94.5 / 2.65))
    with pytest.raises(ValueError, match=r"binder_content_percent: 120: allowed >= 0 and < 100"):
        lab.binder_volume_ratio(120)
    with pytest.raises(ValueError, match=r"binder_gravity: 0: allowed >= 0.5 and <= 10"):
        lab.binder_volume_ratio(5, 0)


def test_the_export_of_a_job(result):
    export = lab.compactor_export(result, 5.5, levels={"N_initial": 1, "N_design": 2, "N_maximum": 8})
    table = result.per_gyration
    assert list(export.gyration) == [0, 1, 2, 3]
    np.testing.assert_allclose(export.height_mm, np.round(table.height * 1e3, 1))
    np.testing.assert_allclose(export.vma_percent, 100 * (1 - table.solid_fraction))
    b = lab.binder_volume_ratio(5.5, 1.03, 2.65)
    np.testing.assert_allclose(export.gmm_percent, 100 * table.solid_fraction * (1 + b))
    assert export.at_levels["N_design"] == pytest.approx(export.gmm_percent[2])
    assert export.at_levels["N_maximum"] is None
    slope = np.polyfit(np.log10([1, 2, 3]), export.gmm_percent[1:], 1)[0]
    assert export.slope_per_log_n == pytest.approx(slope)
    text = export.summary()
    assert "N_maximum = 8: not reached (the run did 3)" in text and "d %Gmm / d log10 N" in text
    out = io.StringIO()
    export.write_csv(out)
    lines = out.getvalue().splitlines()
    assert lines[0] == "gyration,height_mm,vma_percent,gmm_percent" and len(lines) == 5
    assert lines[1].split(",")[1] == f"{export.height_mm[0]:.1f}"


def test_without_binder_the_export_has_vma_only(result):
    export = lab.compactor_export(result)
    assert export.gmm_percent is None and export.binder_volume_ratio is None
    assert all(v is None for v in export.at_levels.values())  # 8, 100, 160 gyrations not reached


def test_the_command_line(daemon, result, tmp_path):
    path = tmp_path / "compactor.csv"
    run = subprocess.run([sys.executable, "-m", "gyrocomp", "--address", daemon.address, "compactor",
                          result.job_id, "--binder-content", "5.5", "--csv", str(path)],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert path.read_text().startswith("gyration,height_mm,vma_percent,gmm_percent\n0,")
    assert "N_design = 100: not reached (the run did 3)" in run.stderr
    bad = subprocess.run([sys.executable, "-m", "gyrocomp", "--address", daemon.address, "compactor",
                          result.job_id, "--binder-content", "150"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 64 and "binder_content_percent: 150" in bad.stderr
