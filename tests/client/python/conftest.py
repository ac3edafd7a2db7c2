"""Fixtures of the Python client's tests: a real gyrocompd process on
loopback with a temporary data dir, and the tiny specs the tests submit.

GYROCOMPD names the daemon binary (ctest sets it); without it the tests that
need a daemon are skipped.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import time
from pathlib import Path
from typing import Iterator, Optional

import grpc
import pytest

import gyrocomp

# TinySpec of tests/server/daemon/daemon_fixture.h: ~2 s a job.
TINY = {
    "gyratory": {
        "mean_diameter_mm": 2,
        "particle_count": 150,
        "mold_diameter_mm": 16,
        "speed_rpm": 100,
        "pressure_kpa": 10,
        "viscosity_cp": 0,
        "stiffness_scale": 0.005,
        "seed": 1,
        "duration": 0.02,
        "settle_energy_ratio": 1e-3,
        "settle_max_time": 0.1,
        "load_time": 0.01,
        "sample_interval": 0.002,
    }
}


def tiny(**gyratory: object) -> dict:
    """TINY with some gyratory fields changed."""
    spec = {"gyratory": dict(TINY["gyratory"])}
    spec["gyratory"].update(gyratory)
    return spec


class Daemon:
    """A gyrocompd child process; its log is ``log``."""

    def __init__(self, data_dir: Path, workers: int = 2, checkpoint_interval_s: float = 60.0) -> None:
        self.binary = os.environ.get("GYROCOMPD", "")
        self.data_dir = data_dir
        self.workers = workers
        self.checkpoint_interval_s = checkpoint_interval_s
        self.port = 0
        self.process: Optional[subprocess.Popen] = None
        self.starts = 0

    @property
    def address(self) -> str:
        return f"127.0.0.1:{self.port}"

    @property
    def log(self) -> Path:
        return self.data_dir / f"daemon{self.starts}.log"

    def start(self) -> "Daemon":
        """Starts it (on the port it had before, if any) and waits until it answers."""
        self.starts += 1
        with open(self.log, "wb") as log:
            self.process = subprocess.Popen(
                [self.binary, "--listen", f"127.0.0.1:{self.port}", "--data-dir", str(self.data_dir),
                 "--workers", str(self.workers), "--checkpoint-interval-s", str(self.checkpoint_interval_s)],
                stdout=log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            match = re.search(r"\(port (\d+)\)", self.log.read_text(errors="replace"))
            if match:
                self.port = int(match[1])
                break
            if self.process.poll() is not None:
                raise RuntimeError(f"gyrocompd exited with {self.process.returncode}:\n{self.log.read_text()}")
            time.sleep(0.02)
        else:
            raise RuntimeError(f"gyrocompd did not start:\n{self.log.read_text()}")
        with grpc.insecure_channel(self.address) as channel:
            grpc.channel_ready_future(channel).result(timeout=10)
        return self

    def stop(self, sig: int = signal.SIGTERM) -> int:
        """Sends ``sig`` and waits for the exit; returns the exit status."""
        assert self.process is not None
        if self.process.poll() is None:
            self.process.send_signal(sig)
        try:
            return self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            return self.process.wait()

    def client(self, **options: object) -> gyrocomp.Client:
        return gyrocomp.Client(self.address, **options)


def _need_daemon() -> None:
    if not os.environ.get("GYROCOMPD"):
        pytest.skip("GYROCOMPD (the gyrocompd binary) is not set")


@pytest.fixture(scope="module")
def daemon(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Daemon]:
    """One gyrocompd for a test module (2 workers)."""
    _need_daemon()
    d = Daemon(tmp_path_factory.mktemp("gyrocompd")).start()
    yield d
    d.stop()


@pytest.fixture()
def client(daemon: Daemon) -> Iterator[gyrocomp.Client]:
    with daemon.client() as c:
        yield c


@pytest.fixture()
def fresh_daemon(tmp_path: Path) -> Iterator[Daemon]:
    """A gyrocompd of the test's own (1 worker, checkpoints every 0.2 s), not started."""
    _need_daemon()
    d = Daemon(tmp_path, workers=1, checkpoint_interval_s=0.2)
    yield d
    if d.process is not None and d.process.poll() is None:
        d.stop(signal.SIGKILL)


def is_png(path: Path, min_bytes: int = 5000) -> bool:
    """A PNG signature and a plausible size."""
    data = Path(path).read_bytes()
    return data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) >= min_bytes and data[12:16] == b"IHDR"
