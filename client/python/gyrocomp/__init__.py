"""gyrocomp: the Python client of gyrocompd (gyratory-compaction DEM jobs).

The main entry points are :class:`Client` (submit, watch, wait, result,
sweeps) and :mod:`gyrocomp.plot` (figures as PNG files). See docs/python.md.
"""

from gyrocomp.client import Client, ServerInfo, raise_for_state
from gyrocomp.errors import (
    GyrocompError,
    InvalidSpec,
    JobCancelled,
    JobFailed,
    NotFound,
    Refused,
    Unauthenticated,
    Unavailable,
    Violation,
    WaitTimeout,
)
from gyrocomp.job import Job, JobProgress, Progress, StateChanged
from gyrocomp.result import Fit, GyrationTable, Histogram, Result, RunStats, TimeScales
from gyrocomp.snapshot import Snapshot, SnapshotInfo, write_lammps, write_vtk, write_vtk_series
from gyrocomp.spec import build_spec, load_spec
from gyrocomp.sweep import Counts, Sweep

__version__ = "0.1.0"

__all__ = [
    "Client", "ServerInfo", "raise_for_state",
    "GyrocompError", "InvalidSpec", "JobCancelled", "JobFailed", "NotFound", "Refused",
    "Unauthenticated", "Unavailable", "Violation", "WaitTimeout",
    "Job", "JobProgress", "Progress", "StateChanged",
    "Fit", "GyrationTable", "Histogram", "Result", "RunStats", "TimeScales",
    "build_spec", "load_spec", "Counts", "Sweep",
    "Snapshot", "SnapshotInfo", "write_lammps", "write_vtk", "write_vtk_series",
]
