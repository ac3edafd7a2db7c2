"""A sweep of a few points against a real gyrocompd, and every plot of its results."""

from __future__ import annotations

import pytest

from gyrocomp import plot

from conftest import TINY, is_png


@pytest.fixture(scope="module")
def sweep_results(daemon):
    with daemon.client() as client:
        sweep = client.sweep(TINY, pressures="5kPa,10kPa", speeds=["100rpm", "2rps"],
                             duration="30ms", histogram_times=["10ms"])
        yield client, client.wait_sweep(sweep, timeout=90), client.sweep_results(sweep)


def test_sweep_runs_every_point(sweep_results):
    client, sweep, results = sweep_results
    assert sweep.done and sweep.counts.succeeded == 4 and sweep.counts.total == 4
    assert sweep.pressures_kpa == [5, 10] and sweep.speeds_rpm == [100, 120]
    assert len(results) == 4
    # Pressure outermost, then speed.
    points = [(r.parameter("pressure_kpa"), r.parameter("speed_rpm")) for r in results]
    assert points == [(5, 100), (5, 120), (10, 100), (10, 120)]
    assert all(r.status == "SUCCEEDED" for r in results)
    jobs = client.list_jobs(sweep_id=sweep.id)
    assert sorted(j.id for j in jobs) == sorted(sweep.job_ids)
    assert all(j.sweep_id == sweep.id for j in jobs)
    assert client.get_sweep(sweep.id).id == sweep.id
    assert sweep.id in [s.id for s in client.list_sweeps()]


def test_a_sweep_over_seeds_repeats_each_point(client):
    sweep = client.sweep(TINY, pressures="5kPa,10kPa", seeds=[3, 4], priority=-1)
    try:
        assert sweep.seeds == [3, 4] and len(sweep.job_ids) == 4
        seeds = [client.get(j).spec.gyratory.seed for j in sweep.job_ids]
        assert seeds == [3, 4, 3, 4]
    finally:
        client.cancel_sweep(sweep)
    with pytest.raises(ValueError, match="seeds: -1 is not a seed"):
        client.sweep(TINY, seeds=[-1])


def test_sweep_refuses_bad_units(client):
    with pytest.raises(ValueError, match="pressures: unknown unit"):
        client.sweep(TINY, pressures=["5 furlongs"])


def test_labels_of_a_sweep(sweep_results):
    _, _, results = sweep_results
    names, common = plot.labels(results)
    assert names == ["5 kPa, 100 rpm", "5 kPa, 120 rpm", "10 kPa, 100 rpm", "10 kPa, 120 rpm"]
    assert "0 cP" in common


@pytest.mark.parametrize("x", ["t", "T_hat", "T_tilde"])
def test_compaction_plot(sweep_results, tmp_path, x):
    _, _, results = sweep_results
    assert is_png(plot.plot_compaction(results, x=x, path=tmp_path / "curve.png"))


def test_collapse_histogram_and_fit_plots(sweep_results, tmp_path):
    _, _, results = sweep_results
    assert is_png(plot.plot_collapse(results, path=tmp_path / "collapse.png"))
    assert is_png(plot.plot_histograms(results[0], path=tmp_path / "hist.png"))
    assert is_png(plot.plot_histograms(results, path=tmp_path / "hists.png"))
    assert is_png(plot.plot_fits(results[0], path=tmp_path / "fits.png"))
    figure = plot.plot_compaction(results[0])  # no path: the Figure
    assert figure.axes and figure.axes[0].get_xlabel()
