"""Jobs against a real gyrocompd: submit, watch, result, wait, cancel, list,
delete, server info, and the errors the daemon returns."""

from __future__ import annotations

import json

import numpy as np
import pytest

import gyrocomp
from gyrocomp.result import OPTIONAL_SAMPLE_FIELDS, SAMPLE_FIELDS
from gyrocomp.v1 import spec_pb2

from conftest import TINY, tiny


def test_server_info(client):
    info = client.server_info()
    assert info.version and info.workers == 2
    assert info.max_particles > 0 and info.max_queue > 0
    assert info.start_time is not None


def test_submit_forms(client, tmp_path):
    from_dict = client.submit(TINY)
    assert from_dict.id and from_dict.state in ("QUEUED", "RUNNING")
    assert from_dict.spec.gyratory.particle_count == 150
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(TINY))
    from_file = client.submit(str(path), priority=1)
    assert from_file.spec == from_dict.spec and from_file.priority == 1
    message = gyrocomp.build_spec(TINY)
    assert isinstance(message, spec_pb2.JobSpec)
    from_message = client.submit(message, request_id="same-request")
    again = client.submit(message, request_id="same-request")
    assert again.id == from_message.id  # idempotent
    with_units = client.submit(TINY, pressure="0.02MPa", speed="120rpm", angle="0.3deg", duration="10ms")
    g = with_units.spec.gyratory
    assert (g.pressure_kpa, g.speed_rpm, g.tilt_deg, g.duration) == pytest.approx((20, 120, 0.3, 0.01))
    for job in (from_dict, from_file, from_message, with_units):
        assert client.wait(job, timeout=60).state == "SUCCEEDED"


def test_bad_units_fail_before_any_call(client):
    before = len(client.list_jobs())
    with pytest.raises(ValueError, match=r"viscosity: unknown unit 'poise'.*cP"):
        client.submit(TINY, viscosity="10poise")
    assert len(client.list_jobs()) == before


def test_invalid_spec_names_the_fields(client):
    with pytest.raises(gyrocomp.InvalidSpec) as info:
        client.submit(TINY, tilt_deg=45, pressure="0kPa")
    error = info.value
    assert "gyratory.tilt_deg" in error.fields and "gyratory.pressure_kpa" in error.fields
    assert "<= 10 deg" in error.message
    assert error.exit_code == 5


def test_ranks_are_checked_and_stated(client):
    limit = client.server_info().max_ranks_per_job
    assert limit >= 1
    with pytest.raises(gyrocomp.InvalidSpec) as info:
        client.submit(TINY, ranks=0)
    assert "ranks" in info.value.fields and f"1 to {limit}" in info.value.message
    with pytest.raises(gyrocomp.Refused, match=r"ranks: .*max-ranks-per-job"):
        client.submit(TINY, ranks=limit + 1)
    job = client.submit(TINY)
    assert job.ranks == 1 and job.effective_spec.ranks == 1


def test_not_found(client):
    with pytest.raises(gyrocomp.NotFound):
        client.get("no-such-job")
    with pytest.raises(gyrocomp.NotFound):
        list(client.watch("no-such-job"))


def test_watch_yields_every_sample_once_then_the_final_state(client):
    job = client.submit(TINY)
    events = list(client.watch(job))
    samples = [e for e in events if isinstance(e, gyrocomp.Progress)]
    states = [e for e in events if isinstance(e, gyrocomp.StateChanged)]
    assert [s.index for s in samples] == list(range(len(samples)))
    assert len(samples) == 11  # 0.02 s every 0.002 s, t = 0 included
    assert states[-1].state == "SUCCEEDED" and states[-1].final and events[-1] is states[-1]
    assert len({s.state for s in states}) == len(states)  # each state once
    assert samples[-1].fraction_done == pytest.approx(1.0)
    assert all(0.3 < s.phi < 0.7 for s in samples)
    assert samples[0].t == 0 and samples[-1].t == pytest.approx(0.02, rel=0.01)

    # A finished job watched again: the same samples, from any index.
    again = list(client.watch(job.id, from_sample=5))
    assert [e.index for e in again if isinstance(e, gyrocomp.Progress)] == list(range(5, 11))
    assert again[-1] == gyrocomp.StateChanged("SUCCEEDED", "", states[-1].time)

    # The result agrees with what was watched.
    result = client.result(job)
    assert len(result) == len(samples)
    assert np.allclose(result.phi, [s.phi for s in samples])
    assert result.status == "SUCCEEDED" and result.stop_reason == "duration"


def test_result_arrays(client, tmp_path):
    job = client.wait(client.submit(TINY, histogram_times=[0.01]), timeout=60)
    result = client.result(job)
    g = result.proto.gyratory
    assert result.job.id == job.id and result.particle_count == 150
    for name in SAMPLE_FIELDS:
        values = getattr(result, name)
        assert values.dtype == float and len(values) == len(g.samples) == 11
        expected = [getattr(s, name) if name not in OPTIONAL_SAMPLE_FIELDS or s.HasField(name) else np.nan
                    for s in g.samples]
        assert np.array_equal(values, expected, equal_nan=True), name
    assert np.all(np.diff(result.t) > 0)
    assert np.allclose(result.delta_phi_e, g.elastic.delta_phi, rtol=1e-6) or np.allclose(
        result.delta_phi_e, g.elastic.monte_carlo_delta_phi, rtol=1e-6)
    assert set(result.fits) == {"mehta", "knight", "stretched_exponential", "log_linear"}
    for fit in result.fits.values():
        assert fit.converged or fit.message
    assert len(result.histograms) == 2 and result.histograms[0].t == pytest.approx(0.01, abs=0.002)
    h = result.histograms[0]
    assert len(h.edges) == len(h.density) + 1 and h.contacts > 0
    assert result.time_scales.shear_rate > 0 and result.stats.steps > 0
    assert len(result.per_gyration) == len(g.gyrations)
    result.to_csv(tmp_path / "curve.csv")
    rows = (tmp_path / "curve.csv").read_text().splitlines()
    assert len(rows) == 12 and rows[0].split(",")[0] == "t_s"


def test_wait_cancel_and_final_state_errors(client):
    long = client.submit(tiny(duration=2.0))
    with pytest.raises(gyrocomp.WaitTimeout):
        client.wait(long, timeout=0.3)
    cancelled = client.cancel(long)
    assert cancelled.id == long.id
    with pytest.raises(gyrocomp.JobCancelled) as info:
        client.wait(long, timeout=30)
    assert info.value.exit_code == 3
    assert client.wait(long, check=False).state == "CANCELLED"
    assert long.refresh().state == "CANCELLED" and long.done
    events = list(client.watch(long))
    assert events[-1].state == "CANCELLED"


def test_failed_job_raises_job_failed(client):
    # Stiffness so low that the overlap guard trips as soon as the load is on.
    job = client.submit(tiny(stiffness_scale=1e-5, pressure_kpa=100))
    with pytest.raises(gyrocomp.JobFailed) as info:
        client.wait(job, timeout=60)
    assert info.value.failure_reason and info.value.exit_code == 2
    assert client.get(job).state == "FAILED"


def test_list_and_delete(client):
    job = client.wait(client.submit(TINY), timeout=60)
    every = client.list_jobs(page_size=1)  # follows the pages
    assert job.id in [j.id for j in every]
    assert len(every) == len({j.id for j in every})
    succeeded = client.list_jobs(state="SUCCEEDED")
    assert succeeded and all(j.state == "SUCCEEDED" for j in succeeded)
    with pytest.raises(ValueError, match="state must be one of"):
        client.list_jobs(state="DONE")
    client.delete(job)
    with pytest.raises(gyrocomp.NotFound):
        client.get(job.id)


def test_unreachable_daemon_is_unavailable():
    with gyrocomp.Client("127.0.0.1:1", timeout=2) as client:
        with pytest.raises(gyrocomp.Unavailable, match="127.0.0.1:1"):
            client.server_info()


def test_address_and_token_from_the_environment(monkeypatch):
    monkeypatch.setenv("GYROCOMP_ADDRESS", "127.0.0.1:4321")
    monkeypatch.setenv("GYROCOMP_TOKEN", "secret")
    client = gyrocomp.Client()
    assert client.address == "127.0.0.1:4321"
    assert client._metadata == (("authorization", "Bearer secret"),)
    client.close()
