"""A job's result with numpy arrays: the curve, the per-gyration table, the
fits, the force histograms, the time scales and the run statistics.

``Result.proto`` keeps the JobResult message; every field of a
CompactionSample is an array attribute of the same name (``t``, ``t_hat``,
``solid_fraction`` ...), with the short names ``phi``, ``T_hat`` and
``T_tilde`` as in docs/physics.md.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import os
from typing import Optional

import numpy as np

from gyrocomp import fits as laws
from gyrocomp.job import Job
from gyrocomp.spec import gyratory_value
from gyrocomp.v1 import result_pb2, spec_pb2

# Every CompactionSample field, in the proto's order.
SAMPLE_FIELDS = tuple(f.name for f in result_pb2.CompactionSample.DESCRIPTOR.fields)
# Sample fields that may be absent (NaN then): not analysed, or no core region.
OPTIONAL_SAMPLE_FIELDS = ("visco_plastic_solid_fraction", "core_solid_fraction")


@dataclasses.dataclass(frozen=True)
class GyrationTable:
    """Gyration 0, then one row per completed gyration, as arrays."""

    gyration: np.ndarray  # N
    t: np.ndarray  # s
    height: np.ndarray  # m
    solid_fraction: np.ndarray
    air_voids_percent: np.ndarray

    def __len__(self) -> int:
        return len(self.gyration)


@dataclasses.dataclass(frozen=True)
class Fit:
    """One fitted compaction law: parameters with standard errors and scores."""

    law: str
    converged: bool
    message: str
    parameters: dict[str, float]
    standard_errors: dict[str, float]
    bounds: dict[str, tuple[float, float]]
    rmse: float
    r_squared: float
    aic: float
    points: int
    window: tuple[float, float]  # s (per gyration: N)
    identifiable: bool = False
    max_correlation: float = math.nan
    most_correlated: str = ""

    @classmethod
    def from_proto(cls, fit: result_pb2.CompactionFit) -> "Fit":
        return cls(
            law=fit.law,
            converged=fit.converged,
            message=fit.message,
            parameters={p.name: p.value for p in fit.parameters},
            standard_errors={p.name: p.standard_error for p in fit.parameters},
            bounds={p.name: (p.lower, p.upper) for p in fit.parameters},
            rmse=fit.rmse,
            r_squared=fit.r_squared,
            aic=fit.aic,
            points=fit.points,
            window=(fit.window_start, fit.window_end),
            # Results stored before the field: a converged fit with no message.
            identifiable=fit.identifiable or (fit.converged and not fit.message),
            max_correlation=fit.max_correlation,
            most_correlated=fit.most_correlated,
        )

    @property
    def status(self) -> str:
        """``"identified"``; ``"not identifiable"`` (a solution the window does
        not determine: ``message`` says why, the numbers are kept); or
        ``"failed"`` (no solution: ``message`` says why)."""
        if self.identifiable:
            return "identified"
        return "not identifiable" if self.solved else "failed"

    @property
    def solved(self) -> bool:
        """True where the fit found a solution, converged or not. Without one
        (too few points, the solver failed) the parameters are NaN and the
        scores NaN (0 in results stored before 2026-12-15): not numbers to use."""
        return self.converged or any(math.isfinite(v) for v in self.parameters.values())

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """phi at ``t`` (s; for the per-gyration fit, N) by this law."""
        return laws.evaluate(self.law, t, self.parameters)


@dataclasses.dataclass(frozen=True)
class CreepSlope:
    """d phi / d ln t over the post-loading window, with its standard error
    (allowing for the samples' lag-1 autocorrelation)."""

    slope: float
    standard_error: float
    residual_autocorrelation: float
    window: tuple[float, float]  # s
    points: int

    @classmethod
    def from_proto(cls, c: result_pb2.CreepSlope) -> "CreepSlope":
        return cls(c.slope, c.standard_error, c.residual_autocorrelation,
                   (c.window_start, c.window_end), c.points)


@dataclasses.dataclass(frozen=True)
class Histogram:
    """The distribution of normal contact forces f / f_mean at time ``t``."""

    t: float  # s of stage IV
    mean_force: float  # N
    contacts: int
    edges: np.ndarray  # bins + 1, log-spaced, of f / f_mean
    density: np.ndarray  # probability density per bin
    counts: np.ndarray

    @property
    def centers(self) -> np.ndarray:
        """Geometric centres of the bins."""
        n = min(len(self.density), len(self.edges) - 1)
        return np.sqrt(self.edges[:n] * self.edges[1 : n + 1])


@dataclasses.dataclass(frozen=True)
class TimeScales:
    """docs/physics.md section 5 (s, 1/s, and the dimensionless numbers)."""

    shear_rate: float
    shear_time: float
    viscous_time: float
    inertial_time: float
    viscous_number: float
    inertial_number: float


@dataclasses.dataclass(frozen=True)
class RunStats:
    """Cost of the run and the time step it used."""

    steps: int
    particles: int
    simulated_time: float
    wall_seconds: float
    ns_per_particle_step: float
    neighbor_builds: int
    time_step: float
    time_step_binding: str


def _message_fields(message: object, cls: type) -> dict:
    return {f.name: getattr(message, f.name) for f in dataclasses.fields(cls)}


class Result:
    """The result of a gyratory job (GetResult), with numpy arrays.

    Curve arrays (one value per sample): every CompactionSample field by its
    proto name, ``phi``/``T_hat``/``T_tilde`` as aliases, and ``delta_phi_e``
    (phi minus the visco-plastic solid fraction; NaN where not analysed).
    """

    def __init__(self, proto: result_pb2.JobResult, job: Optional[Job] = None,
                 spec: Optional[spec_pb2.JobSpec] = None) -> None:
        self.proto = proto
        self.job = job
        self.spec = spec if spec is not None else (job.spec if job is not None else spec_pb2.JobSpec())
        # The daemon's effective spec (every default filled in), when the job came from one.
        self.effective_spec = (job.effective_spec if job is not None and job.effective_spec.HasField("gyratory")
                               else None)
        scene = proto.WhichOneof("result")
        if scene != "gyratory":
            raise ValueError(f"not a gyratory result ({scene or 'empty'}); see .proto")
        g = proto.gyratory
        self.gyratory = g
        self.status = result_pb2.GyratoryResult.Status.Name(g.status)
        self.stop_reason = g.stop_reason
        self.failure = g.failure.message if g.HasField("failure") else ""
        for name in SAMPLE_FIELDS:
            if name in OPTIONAL_SAMPLE_FIELDS:
                values = [getattr(s, name) if s.HasField(name) else np.nan for s in g.samples]
            else:
                values = [getattr(s, name) for s in g.samples]
            setattr(self, name, np.asarray(values, dtype=float))
        self.per_gyration = GyrationTable(
            gyration=np.asarray([r.gyration for r in g.gyrations], dtype=int),
            t=np.asarray([r.t for r in g.gyrations], dtype=float),
            height=np.asarray([r.height for r in g.gyrations], dtype=float),
            solid_fraction=np.asarray([r.solid_fraction for r in g.gyrations], dtype=float),
            air_voids_percent=np.asarray([r.air_voids_percent for r in g.gyrations], dtype=float),
        )
        self.fits: dict[str, Fit] = {f.law: Fit.from_proto(f) for f in g.fits.laws}
        self.best_fit = g.fits.best
        self.fit_start = g.fits.fit_start
        self.per_gyration_fit = Fit.from_proto(g.fits.per_gyration) if g.fits.HasField("per_gyration") else None
        self.creep = CreepSlope.from_proto(g.fits.creep) if g.fits.HasField("creep") else None
        self.core_creep = CreepSlope.from_proto(g.fits.core_creep) if g.fits.HasField("core_creep") else None
        self.histograms = [
            Histogram(h.t, h.mean_force, h.contacts, np.asarray(h.edges, dtype=float),
                      np.asarray(h.density, dtype=float), np.asarray(h.counts, dtype=int))
            for h in g.histograms
        ]
        self.time_scales = TimeScales(**_message_fields(g.time_scales, TimeScales))
        st = g.statistics
        self.stats = RunStats(st.steps, st.particles, st.simulated_time, st.wall_seconds,
                              st.ns_per_particle_step, st.neighbor_builds,
                              st.time_step.time_step, st.time_step.binding)
        self.elastic = g.elastic if g.HasField("elastic") else None
        self.stages = list(g.stages)
        self.particle_count = g.particle_count
        self.mold_diameter = g.mold_diameter
        self.youngs_modulus = g.youngs_modulus

    # Names of docs/physics.md.
    @property
    def phi(self) -> np.ndarray:
        return self.solid_fraction  # type: ignore[attr-defined]

    @property
    def phi_core(self) -> np.ndarray:
        """phi of the core region (NaN where the specimen has none)."""
        return self.core_solid_fraction  # type: ignore[attr-defined]

    @property
    def T_hat(self) -> np.ndarray:  # noqa: N802 (the paper's symbol)
        return self.t_hat  # type: ignore[attr-defined]

    @property
    def T_tilde(self) -> np.ndarray:  # noqa: N802
        return self.t_tilde  # type: ignore[attr-defined]

    @property
    def delta_phi_e(self) -> np.ndarray:
        """Delta phi_e per sample: phi minus its visco-plastic part."""
        return self.solid_fraction - self.visco_plastic_solid_fraction  # type: ignore[attr-defined]

    @property
    def job_id(self) -> str:
        return self.job.id if self.job is not None else ""

    def __len__(self) -> int:
        return len(self.t)  # type: ignore[attr-defined]

    def parameter(self, name: str) -> Optional[float]:
        """A gyratory spec field as the run used it (e.g. ``pressure_kpa``): from
        the daemon's effective spec, or what the spec sets; None if neither says."""
        if self.effective_spec is not None:
            value = gyratory_value(self.effective_spec, name)
            if value is not None:
                return value
        return gyratory_value(self.spec, name)

    def to_csv(self, path: str | os.PathLike, table: str = "curve") -> None:
        """Writes the curve (``table="curve"``) or the per-gyration table
        (``"gyrations"``) as CSV, with the columns of gyrocomp-sim's
        ``--curve-csv`` / ``--gyrations-csv`` (lengths in mm, pressures in kPa)."""
        with open(path, "w", newline="", encoding="utf-8") as file:
            write_csv(self, file, table)

    def __repr__(self) -> str:
        return f"<Result {self.job_id or '?'} {self.status} {len(self)} samples>"


CURVE_COLUMNS = (
    ("t_s", "t", 1.0), ("t_hat", "t_hat", 1.0), ("t_tilde", "t_tilde", 1.0),
    ("gyrations", "gyrations", 1.0), ("height_mm", "height", 1e3),
    ("solid_fraction", "solid_fraction", 1.0),
    ("visco_plastic_solid_fraction", "visco_plastic_solid_fraction", 1.0),
    ("pressure_kpa", "pressure", 1e-3), ("pressure_rms_kpa", "pressure_rms", 1e-3),
    ("coordination", "coordination", 1.0), ("kinetic_energy_j", "kinetic_energy", 1.0),
    ("max_overlap_ratio", "max_overlap_ratio", 1.0),
    ("core_solid_fraction", "core_solid_fraction", 1.0),
)


def _number(value: float) -> str:
    return "" if np.isnan(value) else repr(float(value))


def write_csv(result: Result, file, table: str = "curve") -> None:
    """Writes a table of ``result`` to an open text file (see Result.to_csv)."""
    writer = csv.writer(file, lineterminator="\n")
    if table == "curve":
        writer.writerow([c[0] for c in CURVE_COLUMNS])
        columns = [getattr(result, c[1]) * c[2] for c in CURVE_COLUMNS]
        for row in zip(*columns):
            writer.writerow([_number(v) for v in row])
    elif table == "gyrations":
        g = result.per_gyration
        writer.writerow(["gyration", "t_s", "height_mm", "solid_fraction", "air_voids_percent"])
        for n, t, h, phi, voids in zip(g.gyration, g.t, g.height, g.solid_fraction,
                                       g.air_voids_percent):
            writer.writerow([int(n), _number(t), _number(h * 1e3), _number(phi), _number(voids)])
    else:
        raise ValueError(f"table must be 'curve' or 'gyrations', not {table!r}")
