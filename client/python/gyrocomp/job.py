"""A job as the client sees it, and the events of watching one."""

from __future__ import annotations

import dataclasses
import datetime
from typing import TYPE_CHECKING, Optional

from gyrocomp.v1 import result_pb2, service_pb2, spec_pb2

if TYPE_CHECKING:  # pragma: no cover
    from gyrocomp.client import Client

FINAL_STATES = frozenset({"SUCCEEDED", "FAILED", "CANCELLED"})


def state_name(state: int) -> str:
    """``"RUNNING"`` for ``Job.RUNNING`` (the proto enum's name)."""
    return service_pb2.Job.State.Name(state)


def timestamp(message: object, field: str) -> Optional[datetime.datetime]:
    """A Timestamp field as an aware UTC datetime, or None when unset."""
    if not message.HasField(field):  # type: ignore[attr-defined]
        return None
    value = getattr(message, field)
    return datetime.datetime.fromtimestamp(value.seconds + value.nanos * 1e-9, datetime.timezone.utc)


@dataclasses.dataclass
class JobProgress:
    """How far a job has got (JobProgress of the API)."""

    samples: int = 0
    last_sample_t: float = 0.0  # s of stage IV
    gyrations: float = 0.0
    solid_fraction: float = 0.0
    fraction_done: float = 0.0

    @classmethod
    def from_proto(cls, progress: service_pb2.JobProgress) -> "JobProgress":
        return cls(
            progress.samples,
            progress.last_sample_t,
            progress.gyrations,
            progress.solid_fraction,
            progress.fraction_done,
        )


@dataclasses.dataclass
class Job:
    """A job: its id, state (a name such as ``"RUNNING"``), progress and spec.

    ``refresh()`` reads it again from the daemon; ``proto`` is the message as
    last received.
    """

    id: str
    state: str
    progress: JobProgress
    spec: spec_pb2.JobSpec
    failure_reason: str = ""
    # The spec as the run uses it, every default filled in by the daemon
    # (Job.effective_spec in service.proto); empty from a daemon that sends none.
    effective_spec: spec_pb2.JobSpec = dataclasses.field(default_factory=spec_pb2.JobSpec)
    priority: int = 0
    request_id: str = ""
    sweep_id: str = ""
    cancel_requested: bool = False
    create_time: Optional[datetime.datetime] = None
    start_time: Optional[datetime.datetime] = None
    finish_time: Optional[datetime.datetime] = None
    proto: service_pb2.Job = dataclasses.field(default_factory=service_pb2.Job, repr=False, compare=False)
    client: Optional["Client"] = dataclasses.field(default=None, repr=False, compare=False)

    @classmethod
    def from_proto(cls, job: service_pb2.Job, client: Optional["Client"] = None) -> "Job":
        return cls(
            id=job.id,
            state=state_name(job.state),
            progress=JobProgress.from_proto(job.progress),
            spec=job.spec,
            failure_reason=job.failure_reason,
            effective_spec=job.effective_spec,
            priority=job.priority,
            request_id=job.request_id,
            sweep_id=job.sweep_id,
            cancel_requested=job.cancel_requested,
            create_time=timestamp(job, "create_time"),
            start_time=timestamp(job, "start_time"),
            finish_time=timestamp(job, "finish_time"),
            proto=job,
            client=client,
        )

    @property
    def ranks(self) -> int:
        """The MPI ranks the job runs on (JobSpec.ranks; 1 unless it asked for more)."""
        for spec in (self.effective_spec, self.spec):
            if spec.HasField("ranks"):
                return spec.ranks
        return 1

    @property
    def done(self) -> bool:
        """True once the job is SUCCEEDED, FAILED or CANCELLED."""
        return self.state in FINAL_STATES

    def refresh(self) -> "Job":
        """Reads the job again from the daemon, updating this object; returns it."""
        if self.client is None:
            raise RuntimeError("this Job has no client to refresh it from")
        fresh = self.client.get(self.id)
        for field in dataclasses.fields(self):
            setattr(self, field.name, getattr(fresh, field.name))
        return self

    def __str__(self) -> str:
        text = f"{self.id} {self.state} {100 * self.progress.fraction_done:.0f}%"
        if self.progress.samples:
            text += f" phi={self.progress.solid_fraction:.4f} N={self.progress.gyrations:.2f}"
        if self.failure_reason:
            text += f" ({self.failure_reason})"
        return text


@dataclasses.dataclass(frozen=True)
class Progress:
    """One sample of a watched job (its index is unique and in order)."""

    index: int
    t: float  # s of stage IV
    t_hat: float
    t_tilde: float
    gyrations: float
    phi: float  # solid fraction
    pressure: float  # Pa, on the servo plate
    coordination: float
    fraction_done: float  # in [0, 1]
    sample: result_pb2.CompactionSample = dataclasses.field(repr=False, compare=False)

    @classmethod
    def from_proto(cls, event: service_pb2.ProgressSample) -> "Progress":
        s = event.sample
        return cls(
            event.index,
            s.t,
            s.t_hat,
            s.t_tilde,
            s.gyrations,
            s.solid_fraction,
            s.pressure,
            s.coordination,
            event.fraction_done,
            s,
        )


@dataclasses.dataclass(frozen=True)
class StateChanged:
    """The job's state as watched: the first one on connecting, then each change."""

    state: str
    failure_reason: str = ""
    time: Optional[datetime.datetime] = None

    @property
    def final(self) -> bool:
        """True for SUCCEEDED, FAILED or CANCELLED: the watch ends after it."""
        return self.state in FINAL_STATES


def job_id(job: "Job | str") -> str:
    """The id of a Job or of an id string."""
    return job if isinstance(job, str) else job.id
