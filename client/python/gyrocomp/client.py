"""The gyrocompd client: jobs, watching, results and sweeps over gRPC.

>>> client = Client("127.0.0.1:50051")
>>> job = client.submit("run.json", pressure="100kPa", duration="0.2s")
>>> for event in client.watch(job):
...     print(event)
>>> result = client.result(job)
"""

from __future__ import annotations

import dataclasses
import datetime
import os
import time
from typing import Any, Iterator, Optional, Sequence, Union

import grpc

from gyrocomp import errors
from gyrocomp.errors import GyrocompError, JobCancelled, JobFailed, Unavailable, WaitTimeout, translate
from gyrocomp.job import FINAL_STATES, Job, Progress, StateChanged, job_id, state_name, timestamp
from gyrocomp.result import Result
from gyrocomp.snapshot import Snapshot, SnapshotInfo
from gyrocomp.units import convert
from gyrocomp.spec import SpecLike, apply_params, build_spec, load_spec
from gyrocomp.sweep import Counts, Sweep, sweep_id, sweep_values
from gyrocomp.v1 import service_pb2, service_pb2_grpc

DEFAULT_ADDRESS = "127.0.0.1:50051"
DEFAULT_TIMEOUT_S = 30.0

# Codes after which a watch reconnects: the daemon went away or restarted.
_RECONNECT = {grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.CANCELLED, grpc.StatusCode.ABORTED,
              grpc.StatusCode.DEADLINE_EXCEEDED}
# Codes that may be a broken stream too, but are retried only a few times in
# a row, so a server-side error does not loop until the timeout.
_RECONNECT_FEW = {grpc.StatusCode.UNKNOWN, grpc.StatusCode.INTERNAL}

# Reconnect quickly after the daemon restarts (gRPC's default backoff grows to minutes).
_CHANNEL_OPTIONS = [
    ("grpc.initial_reconnect_backoff_ms", 100),
    ("grpc.min_reconnect_backoff_ms", 100),
    ("grpc.max_reconnect_backoff_ms", 1000),
    ("grpc.max_receive_message_length", 512 * 1024 * 1024),
]

WatchEvent = Union[Progress, StateChanged]


@dataclasses.dataclass(frozen=True)
class ServerInfo:
    """What the daemon is and how busy (GetServerInfo)."""

    version: str
    start_time: Optional[datetime.datetime]
    workers: int
    max_particles: int
    max_duration_s: float
    max_queue: int
    max_request_bytes: int
    job_counts: Counts
    max_particle_steps: float = 0.0  # estimated particles x time steps per job
    max_result_rows: int = 0         # estimated samples or particle states per result
    max_ranks_per_job: int = 0       # MPI ranks a job may ask for (JobSpec.ranks); 0: an older daemon


def _seeds(seeds: Optional[Sequence[int]]) -> list[int]:
    """Seeds of the random fill: whole numbers from 0 to 2**64 - 1."""
    out = []
    for seed in seeds or ():
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**64:
            raise ValueError(f"seeds: {seed!r} is not a seed (a whole number from 0 to 2**64 - 1)")
        out.append(seed)
    return out


def _state_value(state: Union[str, int, None]) -> int:
    if state is None:
        return 0
    if isinstance(state, int):
        return state
    try:
        return service_pb2.Job.State.Value(state.upper())
    except ValueError:
        names = ", ".join(n for n in service_pb2.Job.State.keys() if n != "STATE_UNSPECIFIED")
        raise ValueError(f"state must be one of {names}, not {state!r}") from None


class Client:
    """A connection to gyrocompd.

    ``address`` defaults to $GYROCOMP_ADDRESS or 127.0.0.1:50051, ``token`` to
    $GYROCOMP_TOKEN (sent as ``authorization: Bearer <token>``). With ``tls``
    (or ``root_certificates``: PEM bytes or a file's path) the channel is TLS.
    ``timeout`` is the deadline of each unary call, in seconds.
    """

    def __init__(self, address: Optional[str] = None, token: Optional[str] = None, tls: bool = False,
                 root_certificates: Union[bytes, str, os.PathLike, None] = None,
                 timeout: float = DEFAULT_TIMEOUT_S) -> None:
        self.address = address or os.environ.get("GYROCOMP_ADDRESS") or DEFAULT_ADDRESS
        token = token if token is not None else os.environ.get("GYROCOMP_TOKEN") or None
        self.timeout = timeout
        self._metadata = (("authorization", f"Bearer {token}"),) if token else ()
        if tls or root_certificates is not None:
            roots = root_certificates
            if isinstance(roots, (str, os.PathLike)):
                with open(roots, "rb") as file:
                    roots = file.read()
            credentials = grpc.ssl_channel_credentials(root_certificates=roots)
            self._channel = grpc.secure_channel(self.address, credentials, options=_CHANNEL_OPTIONS)
        else:
            self._channel = grpc.insecure_channel(self.address, options=_CHANNEL_OPTIONS)
        self._stub = service_pb2_grpc.CompactionServiceStub(self._channel)

    # Connection --------------------------------------------------------------

    def close(self) -> None:
        """Closes the channel."""
        self._channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _call(self, method: str, request: Any, timeout: Optional[float] = None) -> Any:
        """One unary RPC, its errors translated (the one boundary)."""
        try:
            with translate():
                return getattr(self._stub, method)(request, timeout=timeout or self.timeout,
                                                   metadata=self._metadata)
        except Unavailable as error:
            raise Unavailable(f"cannot reach gyrocompd at {self.address}: {error.message}", error.code) from None

    def _pages(self, method: str, request: Any, field: str) -> list[Any]:
        """Every item of a paged list call (AIP-158), following next_page_token."""
        items: list[Any] = []
        while True:
            response = self._call(method, request)
            items.extend(getattr(response, field))
            if not response.next_page_token:
                return items
            request.page_token = response.next_page_token

    def server_info(self) -> ServerInfo:
        """The daemon's version, workers, limits and jobs by state."""
        info = self._call("GetServerInfo", service_pb2.GetServerInfoRequest())
        return ServerInfo(
            version=info.version,
            start_time=timestamp(info, "start_time"),
            workers=info.workers,
            max_particles=info.limits.max_particles,
            max_duration_s=info.limits.max_duration_s,
            max_queue=info.limits.max_queue,
            max_request_bytes=info.limits.max_request_bytes,
            job_counts=Counts.from_proto(info.job_counts),
            max_particle_steps=info.limits.max_particle_steps,
            max_result_rows=info.limits.max_result_rows,
            max_ranks_per_job=info.limits.max_ranks_per_job,
        )

    # Jobs --------------------------------------------------------------------

    def submit(self, spec: SpecLike = None, *, priority: int = 0, request_id: Optional[str] = None,
               **params: Any) -> Job:
        """Queues a job and returns it (QUEUED).

        ``spec``: a JobSpec, a dict in the JSON form, a JSON file's path, or
        None (an empty gyratory scene). ``params`` set gyratory fields, by
        proto name (``pressure_kpa=100``) or short name with units
        (``pressure="100kPa"``, ``speed="30rpm"``, ``viscosity="100cP"``,
        ``angle="0.25deg"``, ``particles=2000``, ``gyrations=5``,
        ``duration="0.2s"``); ``ranks=2`` runs the job on two MPI ranks
        (JobSpec.ranks). A bad unit raises ValueError before any call;
        a spec the daemon refuses raises InvalidSpec naming the fields.
        """
        request = service_pb2.SubmitJobRequest(spec=build_spec(spec, **params),
                                               request_id=request_id or "", priority=priority)
        return Job.from_proto(self._call("SubmitJob", request), self)

    def get(self, job: Union[Job, str]) -> Job:
        """The job as it is now (NotFound if there is none)."""
        return Job.from_proto(self._call("GetJob", service_pb2.GetJobRequest(job_id=job_id(job))), self)

    def list_jobs(self, state: Union[str, int, None] = None, sweep_id: Optional[str] = None,
                  page_size: int = 0) -> list[Job]:
        """Every job (oldest first), optionally of one state or one sweep; follows the pages."""
        request = service_pb2.ListJobsRequest(page_size=page_size, state=_state_value(state),
                                              sweep_id=sweep_id or "")
        return [Job.from_proto(j, self) for j in self._pages("ListJobs", request, "jobs")]

    def cancel(self, job: Union[Job, str]) -> Job:
        """Asks the daemon to cancel the job (QUEUED: at once; RUNNING: within about a second)."""
        return Job.from_proto(self._call("CancelJob", service_pb2.CancelJobRequest(job_id=job_id(job))), self)

    def delete(self, job: Union[Job, str]) -> None:
        """Removes a finished job with its samples and result."""
        self._call("DeleteJob", service_pb2.DeleteJobRequest(job_id=job_id(job)))

    def watch(self, job: Union[Job, str], from_sample: int = 0,
              reconnect_timeout: float = 60.0) -> Iterator[WatchEvent]:
        """Yields the job's state (StateChanged) on connecting and at each
        change, and a Progress per sample from ``from_sample`` on; ends after
        the final state.

        If the stream breaks (the daemon stopped, was killed or restarted) it
        reconnects with backoff for up to ``reconnect_timeout`` seconds and
        resumes after the last index received, so each index comes once.
        Raises Unavailable when it cannot reconnect in time.
        """
        jid = job_id(job)
        next_index = from_sample
        last_state: Optional[str] = None
        broken_since: Optional[float] = None
        delay = 0.05
        odd_errors = 0
        while True:
            request = service_pb2.WatchJobRequest(job_id=jid, from_sample=next_index)
            call = self._stub.WatchJob(request, metadata=self._metadata)
            try:
                for event in call:
                    broken_since, delay = None, 0.05
                    kind = event.WhichOneof("event")
                    if kind == "sample":
                        odd_errors = 0
                        if event.sample.index < next_index:
                            continue  # already yielded (never expected; defensive)
                        next_index = event.sample.index + 1
                        yield Progress.from_proto(event.sample)
                    elif kind == "job":
                        state = state_name(event.job.state)
                        # A final snapshot is yielded when its state change comes, after the samples.
                        if state != last_state and state not in FINAL_STATES:
                            last_state = state
                            yield StateChanged(state, event.job.failure_reason,
                                               timestamp(event.job, "start_time") or timestamp(event.job, "create_time"))
                    elif kind == "state_change":
                        change = event.state_change
                        state = state_name(change.state)
                        if state != last_state:
                            last_state = state
                            yield StateChanged(state, change.failure_reason, timestamp(change, "time"))
                        if state in FINAL_STATES:
                            return
            except grpc.RpcError as error:
                code = error.code()
                if code in _RECONNECT_FEW and odd_errors < 3:
                    odd_errors += 1
                elif code not in _RECONNECT:
                    raise errors.from_rpc_error(error) from None
            finally:
                call.cancel()
            # The stream broke, or ended without the final state: reconnect.
            now = time.monotonic()
            broken_since = broken_since if broken_since is not None else now
            if now - broken_since > reconnect_timeout:
                raise Unavailable(f"lost the watch of job {jid} at sample {next_index} and could not "
                                  f"reconnect to {self.address} within {reconnect_timeout:g} s")
            time.sleep(delay)
            delay = min(2 * delay, 1.0)

    def wait(self, job: Union[Job, str], timeout: Optional[float] = None, *, check: bool = True,
             poll_interval: float = 0.25, reconnect_timeout: float = 60.0) -> Job:
        """Waits until the job is finished and returns it.

        With ``check`` (the default) a FAILED job raises JobFailed and a
        CANCELLED one JobCancelled. ``timeout`` (s) raises WaitTimeout. While
        the daemon is unreachable it keeps trying for ``reconnect_timeout`` s.
        """
        jid = job_id(job)
        deadline = None if timeout is None else time.monotonic() + timeout
        unreachable_since: Optional[float] = None
        while True:
            try:
                current = self.get(jid)
                unreachable_since = None
            except Unavailable:
                now = time.monotonic()
                unreachable_since = unreachable_since or now
                if now - unreachable_since > reconnect_timeout:
                    raise
                current = None
            if current is not None and current.done:
                if isinstance(job, Job):
                    job.__dict__.update(current.__dict__)
                if check:
                    raise_for_state(current)
                return current
            if deadline is not None and time.monotonic() >= deadline:
                raise WaitTimeout(f"job {jid} did not finish within {timeout:g} s")
            pause = poll_interval if deadline is None else max(0.0, min(poll_interval, deadline - time.monotonic()))
            time.sleep(pause)

    def result(self, job: Union[Job, str]) -> Result:
        """The job's result with numpy arrays (partial while it runs)."""
        current = job if isinstance(job, Job) and job.done else self.get(job)
        proto = self._call("GetResult", service_pb2.GetResultRequest(job_id=current.id))
        return Result(proto, current)

    # Sweeps ------------------------------------------------------------------

    def snapshots(self, job: Union[Job, str]) -> list[SnapshotInfo]:
        """The snapshots a job has taken so far (its spec asks for them), without their data."""
        response = self._call("ListSnapshots", service_pb2.ListSnapshotsRequest(job_id=job_id(job)))
        return [SnapshotInfo.from_proto(p) for p in response.snapshots]

    def snapshot(self, job: Union[Job, str], at: Any = None, *, index: Optional[int] = None,
                 stage: Optional[str] = None) -> Snapshot:
        """One snapshot: ``at`` a scheduled stage IV time (seconds, or "0.1s"),
        or by ``index``, or at the end of ``stage`` (fill, settle, tilt)."""
        chosen = [name for name, value in (("at", at), ("index", index), ("stage", stage)) if value is not None]
        if len(chosen) != 1:
            raise ValueError("snapshot wants exactly one of at, index and stage")
        request = service_pb2.GetSnapshotRequest(job_id=job_id(job))
        if at is not None:
            request.time = convert("at", at, "time", "s")
        elif index is not None:
            request.index = int(index)
        else:
            request.stage = str(stage)
        return Snapshot.from_proto(self._call("GetSnapshot", request))

    def all_snapshots(self, job: Union[Job, str]) -> list[Snapshot]:
        """Every snapshot of a job, in index order."""
        return [self.snapshot(job, index=info.index) for info in self.snapshots(job)]

    def sweep(self, base: SpecLike = None, pressures: Any = None, speeds: Any = None,
              viscosities: Any = None, *, seeds: Optional[Sequence[int]] = None, priority: int = 0,
              request_id: Optional[str] = None, **params: Any) -> Sweep:
        """Submits every combination of ``pressures`` (kPa, or strings with
        units), ``speeds`` (rpm), ``viscosities`` (cP) and ``seeds`` (of the
        random fill: repeats on packings of their own) applied to ``base`` (a
        spec as for submit, with ``params`` applied); each point is a job."""
        spec = service_pb2.SweepSpec(
            base=apply_params(load_spec(base), params),
            pressures_kpa=sweep_values("pressures", pressures, "pressure", "kPa"),
            speeds_rpm=sweep_values("speeds", speeds, "speed", "rpm"),
            viscosities_cp=sweep_values("viscosities", viscosities, "viscosity", "cP"),
            seeds=_seeds(seeds),
        )
        request = service_pb2.SubmitSweepRequest(spec=spec, request_id=request_id or "", priority=priority)
        return Sweep.from_proto(self._call("SubmitSweep", request), self)

    def get_sweep(self, sweep: Union[Sweep, str]) -> Sweep:
        """The sweep as it is now."""
        return Sweep.from_proto(self._call("GetSweep", service_pb2.GetSweepRequest(sweep_id=sweep_id(sweep))), self)

    def list_sweeps(self) -> list[Sweep]:
        """Every sweep; follows the pages."""
        pages = self._pages("ListSweeps", service_pb2.ListSweepsRequest(), "sweeps")
        return [Sweep.from_proto(s, self) for s in pages]

    def cancel_sweep(self, sweep: Union[Sweep, str]) -> Sweep:
        """Cancels every unfinished point."""
        return Sweep.from_proto(self._call("CancelSweep", service_pb2.CancelSweepRequest(sweep_id=sweep_id(sweep))), self)

    def wait_sweep(self, sweep: Union[Sweep, str], timeout: Optional[float] = None,
                   poll_interval: float = 0.25) -> Sweep:
        """Waits until every point is finished (failed points do not raise)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            current = self.get_sweep(sweep)
            if current.done:
                return current
            if deadline is not None and time.monotonic() >= deadline:
                raise WaitTimeout(f"sweep {current.id} did not finish within {timeout:g} s")
            time.sleep(poll_interval)

    def sweep_results(self, sweep: Union[Sweep, str], *, succeeded_only: bool = True) -> list[Result]:
        """The results of the sweep's points, in the sweep's order (by default
        only the SUCCEEDED ones)."""
        current = self.get_sweep(sweep)
        results = []
        for jid in current.job_ids:
            job = self.get(jid)
            if succeeded_only and job.state != "SUCCEEDED":
                continue
            results.append(self.result(job))
        return results

    def results(self, jobs: Sequence[Union[Job, str]]) -> list[Result]:
        """The results of several jobs."""
        return [self.result(j) for j in jobs]


def raise_for_state(job: Job) -> None:
    """Raises JobFailed or JobCancelled for a job that ended so."""
    if job.state == "FAILED":
        raise JobFailed(job, job.failure_reason)
    if job.state == "CANCELLED":
        raise JobCancelled(job, job.failure_reason)


__all__ = ["Client", "ServerInfo", "GyrocompError", "raise_for_state"]
