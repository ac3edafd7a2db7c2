"""watch() across a daemon killed (SIGKILL) or stopped (SIGTERM) mid-job and
restarted on the same port and data dir: every sample index comes exactly
once and the watch ends SUCCEEDED."""

from __future__ import annotations

import signal
import threading
import time

import numpy as np
import pytest

import gyrocomp

from conftest import tiny

# ~1 s of stage IV, 76 samples: the stop (after 15) lands well before the end.
LONG = tiny(duration=0.15)
SAMPLES = 76


class Watcher(threading.Thread):
    """Collects client.watch(job) events in a thread."""

    def __init__(self, client: gyrocomp.Client, job_id: str) -> None:
        super().__init__(daemon=True)
        self.client, self.job_id = client, job_id
        self.events: list = []
        self.error: BaseException | None = None

    def run(self) -> None:
        try:
            for event in self.client.watch(self.job_id, reconnect_timeout=30):
                self.events.append(event)
        except BaseException as error:  # noqa: BLE001 (reported by the test)
            self.error = error

    def samples(self) -> list:
        return [e for e in list(self.events) if isinstance(e, gyrocomp.Progress)]


@pytest.mark.parametrize("stop_signal", [signal.SIGKILL, signal.SIGTERM], ids=["sigkill", "sigterm"])
def test_watch_resumes_after_the_daemon_restarts(fresh_daemon, stop_signal):
    daemon = fresh_daemon.start()
    client = daemon.client()
    job = client.submit(LONG)
    watcher = Watcher(client, job.id)
    watcher.start()
    deadline = time.monotonic() + 60
    while len(watcher.samples()) < 15 and watcher.is_alive() and time.monotonic() < deadline:
        time.sleep(0.01)
    assert watcher.is_alive(), f"the job ended before the stop: {watcher.error}"
    at_stop = len(watcher.samples())
    status = daemon.stop(stop_signal)
    assert status == (-signal.SIGKILL if stop_signal == signal.SIGKILL else 0)
    time.sleep(0.5)  # the watcher sees the daemon gone and retries
    daemon.start()  # the same port and data dir

    watcher.join(timeout=90)
    assert not watcher.is_alive(), "the watch did not end"
    assert watcher.error is None, repr(watcher.error)
    samples = watcher.samples()
    indices = [s.index for s in samples]
    assert indices == list(range(SAMPLES)), f"stopped at {at_stop}; got {indices}"
    final = watcher.events[-1]
    assert isinstance(final, gyrocomp.StateChanged) and final.state == "SUCCEEDED"
    assert "resuming from its checkpoint" in daemon.log.read_text() or stop_signal == signal.SIGTERM

    result = client.result(job.id)
    assert len(result) == SAMPLES and result.status == "SUCCEEDED"
    # The samples watched before the stop are the ones stored.
    assert np.allclose(result.phi[:at_stop], [s.phi for s in samples[:at_stop]], rtol=1e-6)
    client.close()


def test_wait_rides_out_a_restart(fresh_daemon):
    daemon = fresh_daemon.start()
    client = daemon.client()
    job = client.submit(tiny(duration=0.06))
    while client.get(job).progress.samples < 5:
        time.sleep(0.02)
    daemon.stop(signal.SIGKILL)
    restarter = threading.Timer(1.0, daemon.start)
    restarter.start()
    try:
        done = client.wait(job, timeout=90, reconnect_timeout=30)
    finally:
        restarter.join()
    assert done.state == "SUCCEEDED"
    client.close()
