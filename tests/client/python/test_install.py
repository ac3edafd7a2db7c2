"""The Python package installs as a user would install it, with Debian's
Python and its packages and no network (no PyPI):

- ``pip install ./client/python`` into a fresh venv made with
  ``--system-site-packages``, then ``import gyrocomp`` (and its generated
  gRPC stubs) from outside the repository, without PYTHONPATH;
- ``cmake --install`` into a prefix, imported from there.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
PYTHON = "/usr/bin/python3"
CHECK = ("import gyrocomp, gyrocomp.v1.service_pb2_grpc as stubs, gyrocomp.snapshot, gyrocomp.pictures; "
         "print(gyrocomp.__file__); print(stubs.CompactionServiceStub.__name__); "
         "print(gyrocomp.v1.service_pb2.GetSnapshotRequest.DESCRIPTOR.full_name)")


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["PIP_NO_INDEX"] = "1"
    return env


def test_pip_install_into_a_fresh_venv(tmp_path: Path) -> None:
    venv = tmp_path / "venv"
    subprocess.run([PYTHON, "-m", "venv", "--system-site-packages", str(venv)], check=True, env=_env())
    install = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation", "--no-index",
                              "./client/python"], cwd=REPO, env=_env(), capture_output=True, text=True,
                             timeout=120)
    assert install.returncode == 0, install.stdout + install.stderr
    run = subprocess.run([str(venv / "bin" / "python"), "-c", CHECK], cwd=tmp_path, env=_env(),
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    where, stub, message = run.stdout.split()
    assert Path(where).is_relative_to(venv), f"imported {where}, not the venv's copy"
    assert stub == "CompactionServiceStub" and message == "gyrocomp.v1.GetSnapshotRequest"
    # The console script and python -m both run.
    for command in ([str(venv / "bin" / "gyrocomp-py"), "--help"],
                    [str(venv / "bin" / "python"), "-m", "gyrocomp", "snapshot", "--help"]):
        help_run = subprocess.run(command, cwd=tmp_path, env=_env(), capture_output=True, text=True, timeout=60)
        assert help_run.returncode == 0 and "snapshot" in help_run.stdout, help_run.stderr


def test_cmake_install_puts_it_where_python_finds_it(tmp_path: Path) -> None:
    build = os.environ.get("GYROCOMP_BUILD_DIR")
    if not build:
        pytest.skip("GYROCOMP_BUILD_DIR is not set")
    prefix = tmp_path / "prefix"
    run = subprocess.run(["cmake", "--install", build, "--prefix", str(prefix), "--component", "python"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr
    [site] = list(prefix.glob("lib/python3*/dist-packages"))
    assert (site / "gyrocomp" / "v1" / "service_pb2_grpc.py").is_file()
    env = _env()
    env["PYTHONPATH"] = str(site)  # as /usr/local/lib/python3.X/dist-packages is for the default prefix
    check = subprocess.run([PYTHON, "-c", CHECK], cwd=tmp_path, env=env, capture_output=True, text=True,
                           timeout=60)
    assert check.returncode == 0, check.stderr
    assert Path(check.stdout.split()[0]).is_relative_to(site)
