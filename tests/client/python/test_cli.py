"""``python3 -m gyrocomp`` end to end against a real gyrocompd, with its exit codes."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import subprocess
import sys

import pytest

from gyrocomp import cli

from conftest import TINY, is_png


def run(daemon_address, *args, timeout=90, process=False):
    """Runs the CLI, in this process or (``process``) as ``python3 -m gyrocomp``;
    returns (exit code, stdout, stderr)."""
    command = ["--address", daemon_address] if daemon_address else []
    command += [str(a) for a in args]
    if process:
        done = subprocess.run([sys.executable, "-m", "gyrocomp"] + command, capture_output=True,
                              text=True, timeout=timeout, env=dict(os.environ))
        return done.returncode, done.stdout, done.stderr
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(command)
        except SystemExit as exit:  # argparse: --help, usage errors
            code = exit.code
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def address(daemon):
    return daemon.address


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "tiny.json"
    path.write_text(json.dumps(TINY))
    return path


@pytest.fixture(scope="module")
def finished_id(address, spec_file):
    code, out, err = run(address, "submit", "--spec", spec_file, "--pressure", "10kPa", "--speed", "100rpm",
                         "--viscosity", "0cP", "--angle", "0.25deg", "--duration", "20ms", "--watch",
                         process=True)
    assert code == 0, err
    lines = out.splitlines()
    assert lines[-1] == "state SUCCEEDED"
    assert sum("sample" in line for line in lines) == 11
    return lines[0]


def test_help_and_usage_errors(address):
    code, out, _ = run(None, "--help", process=True)
    assert code == 0 and "submit" in out and "exit codes" in out
    assert run(None, process=True)[0] == 64
    assert run(None, "frobnicate")[0] == 64
    assert run(address, "plot", "--out", "x.png")[0] == 64  # no ids
    code, _, err = run(address, "submit", "--pressure", "10 psi", process=True)
    assert code == 64 and "pressure" in err and "kPa" in err
    assert run(address, "submit", "--set", "no-equals-sign")[0] == 64


def test_submit_watch_show_result_fit(address, finished_id, tmp_path):
    code, out, _ = run(address, "show", finished_id)
    assert code == 0 and "SUCCEEDED" in out
    code, out, _ = run(address, "show", finished_id, "--json")
    assert json.loads(out)["state"] == "SUCCEEDED"
    code, out, _ = run(address, "result", finished_id)
    assert code == 0 and "SUCCEEDED" in out and "samples: 11" in out
    code, _, _ = run(address, "result", finished_id, "--csv", tmp_path / "curve.csv")
    with open(tmp_path / "curve.csv") as file:
        rows = list(csv.DictReader(file))
    assert code == 0 and len(rows) == 11 and float(rows[-1]["t_s"]) == pytest.approx(0.02, rel=0.01)
    code, out, _ = run(address, "result", finished_id, "--gyrations-csv", "-")
    assert code == 0 and out.startswith("gyration,t_s,height_mm,solid_fraction,air_voids_percent\n")
    code, out, _ = run(address, "result", finished_id, "--json")
    assert code == 0 and len(json.loads(out)["gyratory"]["samples"]) == 11
    code, out, _ = run(address, "fit", finished_id)
    assert code == 0 and "log_linear" in out and "best" in out
    code, out, _ = run(address, "list", "--state", "SUCCEEDED")
    assert code == 0 and finished_id in out
    code, out, _ = run(address, "watch", finished_id, "--from", "9")
    assert code == 0 and out.splitlines()[-1] == "state SUCCEEDED" and "sample 9" in out and "sample 8" not in out


def test_the_python_csv_tables_have_the_columns_of_the_cpp_writer(address, finished_id, tmp_path):
    """Result.to_csv writes the header of proto/io/result_csv (the writer the
    gyrocomp CLI and gyrocomp-sim share), and the same numbers under it."""
    binary = os.environ.get("GYROCOMP_CLI")
    if not binary:
        pytest.skip("GYROCOMP_CLI (the gyrocomp binary) is not set")
    import gyrocomp
    result = gyrocomp.Client(address).result(finished_id)
    for table, flag in (("curve", "--csv"), ("gyrations", "--gyrations")):
        path = tmp_path / f"{table}.csv"
        result.to_csv(path, table=table)
        with open(path, newline="") as file:
            python_rows = list(csv.reader(file))
        done = subprocess.run([binary, "--address", address, "result", finished_id, flag],
                              capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, done.stderr
        cpp_rows = list(csv.reader(io.StringIO(done.stdout)))
        assert python_rows[0] == cpp_rows[0], table
        assert len(python_rows) == len(cpp_rows) > 1, table
        for python_row, cpp_row in zip(python_rows[1:], cpp_rows[1:]):
            for name, p, c in zip(cpp_rows[0], python_row, cpp_row):
                assert (p == "") == (c == ""), (table, name)
                if p:
                    assert float(p) == pytest.approx(float(c), rel=1e-12), (table, name)


def test_plot_kinds(address, finished_id, tmp_path):
    for kind in ("curve", "collapse", "histogram", "fits"):
        out_file = tmp_path / f"{kind}.png"
        code, _, err = run(address, "plot", finished_id, finished_id, "--kind", kind, "--x", "T_hat",
                           "--out", out_file, process=kind == "curve")
        assert code == 0, err
        assert is_png(out_file)


def test_exit_codes(address, spec_file):
    code, _, err = run(address, "submit", "--spec", spec_file, "--angle", "45deg")
    assert code == 5 and "gyratory.tilt_deg" in err
    assert run(address, "show", "no-such-job", process=True)[0] == 4
    assert run(address, "submit", "--spec", "/no/such/spec.json")[0] == 64
    assert run("127.0.0.1:1", "list", process=True)[0] == 69
    assert run("127.0.0.1:1", "server-info")[0] == 69
    # Failed: the overlap guard trips at once.
    code, out, _ = run(address, "submit", "--spec", spec_file, "--set", "stiffness_scale=1e-5",
                       "--pressure", "100kPa", "--watch")
    assert code == 2 and "state FAILED" in out
    # Cancelled: a long job cancelled while watched by another process.
    code, out, _ = run(address, "submit", "--spec", spec_file, "--duration", "5s")
    job_id = out.strip()
    watcher = subprocess.Popen([sys.executable, "-m", "gyrocomp", "--address", address, "watch", job_id],
                               stdout=subprocess.PIPE, text=True)
    assert run(address, "cancel", job_id, "--wait")[0] == 0
    assert watcher.wait(timeout=60) == 3
    watcher.stdout.close()


def test_sweep_and_server_info(address, spec_file):
    code, out, _ = run(address, "server-info")
    assert code == 0 and "workers" in out
    code, out, _ = run(address, "server-info", "--json")
    assert code == 0 and json.loads(out)["workers"] == 2
    code, out, err = run(address, "sweep", "--spec", spec_file, "--pressures", "5kPa,10kPa", "--duration", "10ms",
                         "--wait")
    assert code == 0, err
    lines = out.splitlines()
    assert len(lines) == 4 and lines[-1].startswith("done: 2 succeeded")
