"""Snapshots through the daemon: taken as the spec asks, listed and fetched
by the C++ CLI and the Python client, written as VTK XML (ParaView) and
LAMMPS dumps (OVITO) and read back with VTK's and ASE's readers; the
section and four-stage pictures drawn from them."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))

import gyrocomp  # noqa: E402
from conftest import is_png, tiny  # noqa: E402
from gyrocomp import pictures  # noqa: E402
from snapshot_readers import (cell_array, point_array, points, read_lammps, read_lammps_local,  # noqa: E402
                              read_pvd, read_vtp, time_value)

TIMES = [0.0, 0.01, 0.02]


def _cli(*args: str) -> subprocess.CompletedProcess:
    binary = os.environ.get("GYROCOMP_CLI")
    if not binary:
        pytest.skip("GYROCOMP_CLI (the gyrocomp binary) is not set")
    return subprocess.run([binary, *args], capture_output=True, text=True, timeout=60)


@pytest.fixture(scope="module")
def job(daemon) -> str:
    with daemon.client() as c:
        j = c.submit(tiny(snapshot_stages=True, snapshot_times=TIMES))
        c.wait(j, timeout=60)
        return j.id


def test_the_job_lists_its_snapshots(client, job):
    infos = client.snapshots(job)
    assert [i.stage for i in infos] == ["fill", "settle", "tilt"] + ["load_and_gyrate"] * 3
    assert [i.index for i in infos] == list(range(6))
    assert [i.scheduled_time for i in infos[3:]] == TIMES
    assert all(i.particles == 150 for i in infos)
    assert infos[0].contacts == 0 and infos[-1].contacts > 150
    # Stored compactly: about 60 bytes a particle and 10 a contact (float32 arrays).
    for i in infos:
        assert i.stored_bytes < 80 * i.particles + 14 * i.contacts + 2000, i


def test_cli_writes_vtk_and_lammps_that_real_readers_open(client, job, daemon, tmp_path):
    vtp, dump = tmp_path / "t.vtp", tmp_path / "t.dump"
    run = _cli("--address", daemon.address, "snapshot", job, "--at", "10ms", "--vtk", str(vtp),
               "--lammps", str(dump))
    assert run.returncode == 0, run.stderr
    written = run.stdout.split()
    assert written == [str(vtp), str(tmp_path / "t_contacts.vtp"), str(tmp_path / "t_walls.vtp"),
                       str(dump), str(tmp_path / "t_contacts.dump")]
    snap = client.snapshot(job, at=0.01)
    assert snap.stage == "load_and_gyrate" and abs(snap.time - 0.01) < 1e-4

    particles = read_vtp(vtp)
    assert particles.GetNumberOfPoints() == 150 and particles.GetNumberOfVerts() == 150
    np.testing.assert_allclose(points(particles), snap.positions, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(point_array(particles, "radius"), snap.radii, rtol=1e-6)
    np.testing.assert_allclose(point_array(particles, "diameter"), 2 * snap.radii, rtol=1e-6)
    np.testing.assert_allclose(point_array(particles, "velocity"), snap.velocities, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(point_array(particles, "force"), snap.forces, rtol=1e-6, atol=1e-15)
    np.testing.assert_array_equal(point_array(particles, "coordination"), snap.coordination)
    np.testing.assert_array_equal(point_array(particles, "id"), snap.ids)
    assert time_value(particles) == pytest.approx(snap.time)

    contacts = read_vtp(tmp_path / "t_contacts.vtp")
    assert contacts.GetNumberOfLines() == len(snap.normal_forces) > 150
    np.testing.assert_allclose(cell_array(contacts, "normal_force"), snap.normal_forces, rtol=1e-6)
    # Each line joins the two centres of its contact.
    line = contacts.GetCell(0)
    a, b = line.GetPointId(0), line.GetPointId(1)
    assert (a, b) == tuple(snap.contacts[0])

    walls = read_vtp(tmp_path / "t_walls.vtp")
    wall = cell_array(walls, "wall")
    assert set(wall) == {0, 1, 2}  # bottom plate, top plate, mold
    bounds = walls.GetBounds()
    mold = snap.cylinder("mold")
    assert bounds[1] == pytest.approx(1.05 * mold.radius, rel=0.01)  # the plates overhang the mold by 5%
    # The tilted mold's rim reaches R sin(theta) past the plates.
    rim = mold.radius * np.sin(np.radians(0.25)) * 1.01
    bottom, top = snap.plane("bottom_plate").point[2], snap.plane("top_plate").point[2]
    assert bottom - rim <= bounds[4] < bottom and top < bounds[5] <= top + rim

    [frame] = read_lammps(dump)
    assert len(frame) == 150
    np.testing.assert_allclose(frame.get_positions(), snap.positions, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(frame.get_forces(), snap.forces, rtol=1e-6, atol=1e-15)
    [bonds] = read_lammps_local(tmp_path / "t_contacts.dump")
    assert len(bonds) == len(snap.normal_forces)
    np.testing.assert_array_equal(bonds[:, 1:3].astype(int) - 1, snap.ids[snap.contacts])
    np.testing.assert_allclose(bonds[:, 3], snap.normal_forces, rtol=1e-6)


def test_cli_writes_the_series_for_paraview(client, job, daemon, tmp_path):
    pvd = tmp_path / "series" / "run.pvd"
    pvd.parent.mkdir()
    run = _cli("--address", daemon.address, "snapshot", job, "--vtk", str(pvd), "--lammps",
               str(tmp_path / "series" / "run.dump"))
    assert run.returncode == 0, run.stderr
    datasets = read_pvd(str(pvd))
    assert len(datasets) == 5 * 3  # particles, contacts, walls; the tilt is t = 0 listed once
    steps = sorted({t for t, _, _ in datasets})
    assert len(steps) == 5 and steps[-3:] == pytest.approx(TIMES, abs=1e-4)
    assert steps[0] < steps[1] < 0  # the fill and the settling before loading, at t < 0
    for t, part, data in datasets:
        assert time_value(data) == pytest.approx(t)
        if part == 0:
            assert data.GetNumberOfPoints() == 150
    frames = read_lammps(tmp_path / "series" / "run.dump")
    assert len(frames) == 6
    # The fill is loose and tall; the loaded specimen is lower.
    assert frames[0].get_positions()[:, 2].max() > frames[-1].get_positions()[:, 2].max()


def test_python_client_writes_the_same_files(client, job, tmp_path):
    snap = client.snapshot(job, stage="settle")
    assert snap.stage == "settle" and len(snap) == 150
    paths = gyrocomp.write_vtk(snap, str(tmp_path / "settled.vtp"))
    data = read_vtp(paths[0])
    np.testing.assert_allclose(points(data), snap.positions, rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(point_array(data, "contact_normal_force_sum"), snap.contact_force_sum,
                               rtol=1e-5, atol=1e-12)
    assert read_vtp(paths[1]).GetNumberOfLines() == len(snap.normal_forces)
    assert read_vtp(paths[2]).GetNumberOfPolys() > 0
    series = gyrocomp.write_vtk_series(client.all_snapshots(job), str(tmp_path / "all.pvd"))
    assert len(read_pvd(series[0])) == 15
    frames = read_lammps(gyrocomp.write_lammps([snap], str(tmp_path / "settled.dump"))[0])
    np.testing.assert_allclose(frames[0].get_positions(), snap.positions, rtol=1e-6, atol=1e-12)


def test_a_missing_snapshot_names_those_there_are(client, job, daemon, tmp_path):
    run = _cli("--address", daemon.address, "snapshot", job, "--at", "15ms", "--vtk", str(tmp_path / "x.vtp"))
    assert run.returncode == 4, run.stderr
    assert "no snapshot at t = 0.015 s" in run.stderr and "3 (load_and_gyrate, t = 0 s)" in run.stderr
    assert not (tmp_path / "x.vtp").exists()
    with pytest.raises(gyrocomp.NotFound, match="index 0 to 5"):
        client.snapshot(job, index=9)
    bad = _cli("--address", daemon.address, "snapshot", job, "--at", "10ms", "--vtk", str(tmp_path / "x.txt"))
    assert bad.returncode == 64 and "allowed a .vtp file" in bad.stderr
    with pytest.raises(gyrocomp.InvalidSpec, match="allowed fill, settle or tilt"):
        client.snapshot(job, stage="gyrate")


def test_a_bad_snapshot_field_is_refused_with_its_range(client):
    with pytest.raises(gyrocomp.InvalidSpec, match=r"gyratory.snapshot_interval = -0.1: allowed >= 0"):
        client.submit(tiny(snapshot_interval=-0.1))


def test_pictures_of_the_section_and_the_four_stages(client, job, daemon, tmp_path):
    last = client.snapshot(job, at=0.02)
    start = client.snapshot(job, at=0.0)
    force = pictures.plot_section(last, tmp_path / "section.png")
    moved = pictures.plot_section(last, tmp_path / "moved.png", color="displacement", reference=start)
    stages = pictures.plot_stages(client.all_snapshots(job), tmp_path / "stages.png")
    for path in (force, moved, stages):
        assert is_png(Path(path), 20000), path
    with pytest.raises(ValueError, match="reference="):
        pictures.plot_section(last, None, color="displacement")
    with pytest.raises(ValueError, match="missing: fill"):
        pictures.plot_stages([last], None)
    # The command line writes both.
    env = dict(os.environ)
    run = subprocess.run([sys.executable, "-m", "gyrocomp", "--address", daemon.address, "picture", job,
                          "--section", str(tmp_path / "cli_section.png"), "--color", "displacement",
                          "--stages", str(tmp_path / "cli_stages.png")],
                         capture_output=True, text=True, env=env, timeout=120)
    assert run.returncode == 0, run.stderr
    assert is_png(tmp_path / "cli_section.png", 20000) and is_png(tmp_path / "cli_stages.png", 20000)
