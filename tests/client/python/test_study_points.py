"""A study that accumulates (gyrocomp.study_points): one file per finished
point, a second run that submits nothing already done, and a report from
the files alone, without a daemon."""

from __future__ import annotations

import json
import os

import pytest

from gyrocomp import cli, study as studies, study_points

FIGURES = ("fig2a_speeds.png", "fig3_force_histograms.png", "summary.md", "findings.json")


def test_the_points_of_a_size_are_distinct_and_know_their_groups():
    points = study_points.expand(studies.load_preset(), "quick")
    # 25 in the groups: the baseline in four, 600 kPa / 100 cP in two; the upright control its own point.
    assert len(points) == 21
    assert len({p.key for p in points}) == 21
    upright = [p for p in points if p.groups == ["upright"]]
    assert len(upright) == 1 and upright[0].spec.gyratory.tilt_deg == 0
    assert not any("stiff" in p.groups for p in points)  # a control of the reduced size only
    baseline = [p for p in points if p.groups == ["speeds", "viscosities", "pressures", "seeds"]]
    assert len(baseline) == 1
    g = baseline[0].spec.gyratory
    assert (g.pressure_kpa, g.speed_rpm, g.viscosity_cp, g.seed) == (100, 30, 100, 1)
    seeds = sorted(p.spec.gyratory.seed for p in points if "seeds" in p.groups)
    assert seeds == [1, 2, 3]
    with pytest.raises(ValueError, match="size must be one of"):
        study_points.expand(studies.load_preset(), "huge")


def test_a_size_adjusts_only_the_points_it_names():
    preset = studies.load_preset()
    reduced = {(p.spec.gyratory.pressure_kpa, tuple(p.groups)): p for p in study_points.expand(preset, "reduced")}
    guard = {k: p.spec.gyratory.guards.max_overlap_ratio if p.spec.gyratory.HasField("guards") else None
             for k, p in reduced.items()}
    assert {v for (pressure, _), v in guard.items() if pressure >= 600} == {0.1}
    assert {v for (pressure, _), v in guard.items() if pressure < 600} == {None}
    stiff = reduced[(600.0, ("stiff",))].spec.gyratory
    assert stiff.stiffness_scale == 1 and stiff.rayleigh_fraction == 0.15
    # A point nothing adjusts has the bytes of the base with its axes set: the hashes of points
    # finished before an adjustment was added stay valid.
    base = studies.load_spec(preset["sizes"]["reduced"]["base"])
    base.gyratory.pressure_kpa, base.gyratory.speed_rpm, base.gyratory.viscosity_cp = 100.0, 30.0, 100.0
    assert study_points.spec_hash(base) == next(p.key for (pr, g), p in reduced.items() if "seeds" in g and pr == 100
                                                and p.spec.gyratory.seed == 1)
    # The sweep form has one base a group, so it refuses a size that adjusts some of a group's points.
    group = next(g for g in preset["groups"] if g["name"] == "pressures")
    with pytest.raises(ValueError, match="adjusts the points of group 'pressures' by pressure"):
        studies.sweep_spec(preset, "reduced", group)


def test_a_bad_adjustment_or_control_names_the_field():
    preset = studies.load_preset()
    preset["sizes"]["reduced"]["adjust"] = [{"pressures_kpa": [600], "set": {"gyratory": {"tilt_degrees": 1}}}]
    with pytest.raises(Exception, match="tilt_degrees"):
        studies.load_preset(preset)
    preset = studies.load_preset()
    preset["groups"][0]["sizes"] = "reduced"
    with pytest.raises(ValueError, match="'sizes' must be a list of size names"):
        studies.load_preset(preset)


@pytest.fixture(scope="module")
def accumulated(daemon, tmp_path_factory):
    """`study run --quick` against the daemon, twice."""
    out = tmp_path_factory.mktemp("accumulated")
    first = cli.main(["--address", daemon.address, "study", "run", "--quick", "--wait-timeout", "240",
                      "--out", str(out)])
    with daemon.client() as client:
        jobs_after_first = len(client.list_jobs())
        second = cli.main(["--address", daemon.address, "study", "run", "--quick", "--out", str(out)])
        jobs_after_second = len(client.list_jobs())
    return out, first, second, jobs_after_first, jobs_after_second


def test_every_finished_point_has_its_file(accumulated):
    out, first, _, jobs, _ = accumulated
    assert first == 0
    files = sorted(os.listdir(out / "points"))
    assert len(files) == 21 and jobs == 22  # and the pictures' run
    data = json.loads((out / "points" / files[0]).read_text())
    assert data["spec_hash"] == files[0][:-5] and data["point_version"] == 1
    assert data["result"]["gyratory"]["samples"] and "checkpoint" not in json.dumps(data)
    for name in FIGURES:
        assert (out / name).exists(), name
    # The pictures' run: the baseline point with its snapshots, and Fig. 1 drawn from them.
    [snapshots] = os.listdir(out / "snapshots")
    assert (out / "points" / snapshots.replace(".pb", ".json")).exists()
    shown = study_points.load_snapshots(out, None, "quick")
    assert [s.stage for s in shown] == ["fill", "settle", "tilt", "load_and_gyrate", "load_and_gyrate"]
    for name in ("fig1_stages.png", "fig1b_section.png"):
        assert (out / name).stat().st_size > 20000, name
        assert name in (out / "summary.md").read_text()


def test_a_second_run_submits_nothing_already_done(accumulated):
    _, _, second, jobs_after_first, jobs_after_second = accumulated
    assert second == 0 and jobs_after_second == jobs_after_first


def test_the_report_regenerates_from_the_files_without_a_daemon(accumulated, tmp_path, capsys):
    out, _, _, _, _ = accumulated
    again = tmp_path / "again"
    # No daemon at this address: the report needs none.
    assert cli.main(["--address", "127.0.0.1:1", "study", "report", "--points", str(out), "--size", "quick",
                     "--out", str(again)]) == 0
    assert "21 of 21 points" in capsys.readouterr().out
    assert (again / "fig1_stages.png").exists() and (again / "fig1b_section.png").exists()
    text = (again / "summary.md").read_text()
    assert "## Findings" in text
    assert json.loads((again / "findings.json").read_text())["size"] == "quick"


def test_a_damaged_point_file_is_refused_naming_it(accumulated, tmp_path):
    out, _, _, _, _ = accumulated
    copy = tmp_path / "copy"
    (copy / "points").mkdir(parents=True)
    name = sorted(os.listdir(out / "points"))[0]
    data = json.loads((out / "points" / name).read_text())
    data["spec"]["gyratory"]["pressure_kpa"] = 12345
    (copy / "points" / name).write_text(json.dumps(data))
    with pytest.raises(ValueError, match=f"{name}: its spec does not hash"):
        study_points.load(copy, None, "quick")
