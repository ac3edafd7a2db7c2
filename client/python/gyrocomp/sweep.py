"""A sweep: a cartesian product of pressures, speeds and viscosities."""

from __future__ import annotations

import dataclasses
import datetime
from typing import TYPE_CHECKING, Any, Iterable, Optional

from gyrocomp import units
from gyrocomp.job import timestamp
from gyrocomp.v1 import service_pb2

if TYPE_CHECKING:  # pragma: no cover
    from gyrocomp.client import Client


@dataclasses.dataclass(frozen=True)
class Counts:
    """Jobs by state (SweepCounts of the API)."""

    queued: int = 0
    running: int = 0
    succeeded: int = 0
    failed: int = 0
    cancelled: int = 0

    @classmethod
    def from_proto(cls, counts: service_pb2.SweepCounts) -> "Counts":
        return cls(counts.queued, counts.running, counts.succeeded, counts.failed, counts.cancelled)

    @property
    def total(self) -> int:
        return self.queued + self.running + self.succeeded + self.failed + self.cancelled


@dataclasses.dataclass
class Sweep:
    """A submitted sweep: its points' job ids (pressure outermost, then speed,
    then viscosity), their counts by state, and whether all are done."""

    id: str
    job_ids: list[str]
    counts: Counts
    done: bool
    pressures_kpa: list[float]
    speeds_rpm: list[float]
    viscosities_cp: list[float]
    seeds: list[int] = dataclasses.field(default_factory=list)
    create_time: Optional[datetime.datetime] = None
    proto: service_pb2.Sweep = dataclasses.field(default_factory=service_pb2.Sweep, repr=False, compare=False)
    client: Optional["Client"] = dataclasses.field(default=None, repr=False, compare=False)

    @classmethod
    def from_proto(cls, sweep: service_pb2.Sweep, client: Optional["Client"] = None) -> "Sweep":
        return cls(
            id=sweep.id,
            job_ids=list(sweep.job_ids),
            counts=Counts.from_proto(sweep.counts),
            done=sweep.done,
            pressures_kpa=list(sweep.spec.pressures_kpa),
            speeds_rpm=list(sweep.spec.speeds_rpm),
            viscosities_cp=list(sweep.spec.viscosities_cp),
            seeds=list(sweep.spec.seeds),
            create_time=timestamp(sweep, "create_time"),
            proto=sweep,
            client=client,
        )

    def refresh(self) -> "Sweep":
        """Reads the sweep again from the daemon, updating this object."""
        if self.client is None:
            raise RuntimeError("this Sweep has no client to refresh it from")
        fresh = self.client.get_sweep(self.id)
        for field in dataclasses.fields(self):
            setattr(self, field.name, getattr(fresh, field.name))
        return self


def sweep_values(name: str, values: Any, dimension: str, unit: str) -> list[float]:
    """A list of sweep values in ``unit``: ``"10kPa,100kPa"``, ``["10kPa", 100]`` or one value."""
    if values is None:
        return []
    if isinstance(values, str):
        items: Iterable[Any] = [v for v in values.split(",") if v.strip()]
    elif isinstance(values, (int, float)):
        items = [values]
    else:
        items = values
    return [units.convert(name, v, dimension, unit) for v in items]


def sweep_id(sweep: "Sweep | str") -> str:
    return sweep if isinstance(sweep, str) else sweep.id
