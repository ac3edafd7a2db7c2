"""A study that accumulates: one file per finished point, so that the
study can be completed over several runs (and daemons) and its report
regenerated from the files alone.

``DIR/points/<spec hash>.json`` holds a finished point: its spec, the hash
of that spec, the groups it belongs to, the job it ran as, and its result
(samples, fits, histograms; never checkpoints). :func:`run` submits every
point of a preset's size that has no file yet, as one job each (request id
``study-<name>-<size>-point-<hash>``, so a retry returns the same job),
writes each point's file as soon as the point finishes, and returns the
runs of every point; :func:`load` reads them back without a daemon.

``DIR/snapshots/<spec hash>.pb`` holds the snapshots of the pictures' run:
the baseline point (the first of the ``seeds`` group) run again for at most
``PICTURE_DURATION_S`` with the stage snapshots and two of stage IV (its
curve is the point's own: snapshots change no bit), so that the report can
draw the four stages and a section from files alone.
"""

from __future__ import annotations

import copy
import dataclasses
import datetime
import hashlib
import json
import os
import time
from typing import TYPE_CHECKING, Any, Callable, Mapping, Optional, Union

from google.protobuf import json_format

from gyrocomp.errors import WaitTimeout
from gyrocomp.result import Result
from gyrocomp.spec import load_spec
from gyrocomp.study import GroupEntry, Manifest, StudyRun, groups_at, load_preset, point_base
from gyrocomp.v1 import result_pb2, snapshot_pb2, spec_pb2

if TYPE_CHECKING:  # pragma: no cover
    from gyrocomp.client import Client

POINTS_DIR = "points"
POINT_VERSION = 1
SNAPSHOTS_DIR = "snapshots"
PICTURE_DURATION_S = 0.1


@dataclasses.dataclass
class Point:
    """One distinct spec of a study, with every group it belongs to."""

    key: str
    spec: spec_pb2.JobSpec
    groups: list[str]


def spec_hash(spec: spec_pb2.JobSpec) -> str:
    """16 hex digits of the SHA-256 of the spec's deterministic encoding."""
    return hashlib.sha256(spec.SerializeToString(deterministic=True)).hexdigest()[:16]


def expand(preset: Mapping[str, Any], size: str) -> list[Point]:
    """The distinct points of a size, in the groups' order (pressure, then
    speed, viscosity and seed, as a sweep expands them)."""
    if size not in preset["sizes"]:
        raise ValueError(f"size must be one of {', '.join(preset['sizes'])}, not {size!r}")
    points: dict[str, Point] = {}
    for group in groups_at(preset, size):
        for pressure in group["pressures_kpa"]:
            base = load_spec(point_base(preset, size, group, pressure))
            for speed in group["speeds_rpm"]:
                for viscosity in group["viscosities_cp"]:
                    for seed in group.get("seeds") or [None]:
                        spec = copy.deepcopy(base)
                        g = spec.gyratory
                        g.pressure_kpa, g.speed_rpm, g.viscosity_cp = float(pressure), float(speed), float(viscosity)
                        if seed is not None:
                            g.seed = int(seed)
                        key = spec_hash(spec)
                        point = points.setdefault(key, Point(key, spec, []))
                        if group["name"] not in point.groups:
                            point.groups.append(group["name"])
    return list(points.values())


def point_path(out: Union[str, os.PathLike], key: str) -> str:
    return os.path.join(os.fspath(out), POINTS_DIR, f"{key}.json")


def save(out: Union[str, os.PathLike], point: Point, job_id: str, result: result_pb2.JobResult) -> str:
    """Writes a finished point's file, whole or not at all (through a temporary file)."""
    path = point_path(out, point.key)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    data = {"point_version": POINT_VERSION, "spec_hash": point.key, "groups": point.groups, "job_id": job_id,
            "spec": json_format.MessageToDict(point.spec, preserving_proto_field_name=True),
            "result": json_format.MessageToDict(result, preserving_proto_field_name=True)}
    temporary = path + ".tmp"
    with open(temporary, "w", encoding="utf-8") as file:
        json.dump(data, file, separators=(",", ":"))
        file.write("\n")
    os.replace(temporary, path)
    return path


def _read(path: str, point: Point) -> tuple[str, Result]:
    with open(path, encoding="utf-8") as file:
        data = json.load(file)
    if data.get("point_version") != POINT_VERSION:
        raise ValueError(f"{path}: not a study point of version {POINT_VERSION}")
    spec = json_format.ParseDict(data["spec"], spec_pb2.JobSpec())
    if spec_hash(spec) != point.key or data.get("spec_hash") != point.key:
        raise ValueError(f"{path}: its spec does not hash to {point.key} (edited or damaged)")
    result = json_format.ParseDict(data["result"], result_pb2.JobResult())
    return data.get("job_id", ""), Result(result, None, spec)


def runs_of(points: list[Point], found: Mapping[str, tuple[str, Result]]) -> list[StudyRun]:
    """One run per group of each finished point, in the groups' order."""
    runs = []
    groups = [g for p in points for g in p.groups]
    for name in dict.fromkeys(groups):
        for p in points:
            if name in p.groups and p.key in found:
                job_id, result = found[p.key]
                runs.append(StudyRun(name, job_id, result.status, result.failure, result))
    return runs


def load(out: Union[str, os.PathLike], preset: Union[str, os.PathLike, Mapping[str, Any], None] = None,
         size: str = "reduced") -> tuple[list[Point], dict[str, tuple[str, Result]]]:
    """The size's points and those of them with a file under ``out``."""
    data = load_preset(preset)
    points = expand(data, size)
    found = {}
    for p in points:
        path = point_path(out, p.key)
        if os.path.exists(path):
            found[p.key] = _read(path, p)
    return points, found


def manifest(preset: Union[str, os.PathLike, Mapping[str, Any], None], size: str, points: list[Point],
             address: str = "") -> Manifest:
    """A manifest for the report: the groups and their point counts (no sweeps)."""
    data = load_preset(preset)
    groups = [GroupEntry(g["name"], "", "", list(g.get("figures", [])),
                         sum(1 for p in points if g["name"] in p.groups)) for g in groups_at(data, size)]
    created = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    return Manifest(data["name"], size, groups, data, address, created)


def picture_point(points: list[Point]) -> Optional[Point]:
    """The point the pictures show: the first of the seeds group (the
    letter's baseline), else the first point; None for a free scene."""
    chosen = next((p for p in points if "seeds" in p.groups), points[0] if points else None)
    return chosen if chosen is not None and chosen.spec.HasField("gyratory") else None


def picture_spec(point: Point) -> spec_pb2.JobSpec:
    """The point's spec with snapshots at the stage ends, t = 0 and the
    end, stopped at PICTURE_DURATION_S at the latest."""
    spec = copy.deepcopy(point.spec)
    g = spec.gyratory
    g.duration = min(g.duration, PICTURE_DURATION_S) if g.duration > 0 else PICTURE_DURATION_S
    g.gyrations = 0.0
    g.target_solid_fraction = 0.0
    g.snapshot_stages = True
    del g.snapshot_times[:]
    g.snapshot_times.extend([0.0, g.duration])
    return spec


def snapshots_path(out: Union[str, os.PathLike], point: Point) -> str:
    return os.path.join(os.fspath(out), SNAPSHOTS_DIR, f"{point.key}.pb")


def save_snapshots(path: str, snapshots: list[snapshot_pb2.Snapshot]) -> str:
    """Length-prefixed (8 bytes, little-endian) serialized gyrocomp.v1.Snapshot messages."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    temporary = path + ".tmp"
    with open(temporary, "wb") as file:
        for s in snapshots:
            data = s.SerializeToString()
            file.write(len(data).to_bytes(8, "little"))
            file.write(data)
    os.replace(temporary, path)
    return path


def load_snapshots(out: Union[str, os.PathLike], preset: Union[str, os.PathLike, Mapping[str, Any], None] = None,
                   size: str = "reduced") -> list["Snapshot"]:
    """The pictures' snapshots under ``out`` (empty when there are none)."""
    from gyrocomp.snapshot import Snapshot

    point = picture_point(expand(load_preset(preset), size))
    path = snapshots_path(out, point) if point is not None else ""
    if not path or not os.path.exists(path):
        return []
    snapshots = []
    with open(path, "rb") as file:
        data = file.read()
    offset = 0
    while offset < len(data):
        length = int.from_bytes(data[offset:offset + 8], "little")
        message = snapshot_pb2.Snapshot()
        message.ParseFromString(data[offset + 8:offset + 8 + length])
        if offset + 8 + length > len(data):
            raise ValueError(f"{path}: truncated")
        snapshots.append(Snapshot.from_proto(message))
        offset += 8 + length
    return snapshots


def run(client: "Client", out: Union[str, os.PathLike], preset: Union[str, os.PathLike, Mapping[str, Any], None] = None,
        size: str = "reduced", *, priority: int = 0, timeout: Optional[float] = None, poll_interval: float = 1.0,
        on_point: Optional[Callable[[str, Point, str], None]] = None) -> tuple[list[Point], dict[str, tuple[str, Result]], list[str]]:
    """Runs the points of ``size`` that have no file under ``out``; writes
    each one's file as it finishes. Returns the points, the finished ones
    (with their files) and the keys of those that failed or were cancelled.
    ``on_point(state, point, job_id)`` hears of every submit and finish."""
    data = load_preset(preset)
    points, found = load(out, data, size)
    pending = {}
    for p in points:
        if p.key in found:
            continue
        job = client.submit(p.spec, request_id=f"study-{data['name']}-{size}-point-{p.key}", priority=priority)
        pending[p.key] = (p, job.id)
        if on_point is not None:
            on_point("submitted", p, job.id)
    pictured = picture_point(points)
    picture_job = None
    if pictured is not None and not os.path.exists(snapshots_path(out, pictured)):
        picture_job = client.submit(picture_spec(pictured), priority=priority,
                                    request_id=f"study-{data['name']}-{size}-pictures-{pictured.key}").id
    deadline = None if timeout is None else time.monotonic() + timeout
    failed = []
    while pending or picture_job is not None:
        if picture_job is not None and client.get(picture_job).done:
            if client.get(picture_job).state == "SUCCEEDED":
                save_snapshots(snapshots_path(out, pictured), [s.proto for s in client.all_snapshots(picture_job)])
            picture_job = None
        for key, (p, job_id) in list(pending.items()):
            job = client.get(job_id)
            if not job.done:
                continue
            del pending[key]
            if job.state == "SUCCEEDED":
                result = client.result(job)
                save(out, p, job_id, result.proto)
                found[key] = (job_id, Result(result.proto, job, p.spec))
            else:
                failed.append(key)
            if on_point is not None:
                on_point(job.state, p, job_id)
        if pending or picture_job is not None:
            if deadline is not None and time.monotonic() >= deadline:
                raise WaitTimeout(f"{len(pending)} points of the study did not finish within {timeout:g} s "
                                  "(the finished ones are saved; run again to go on)")
            time.sleep(poll_interval)
    return points, found, failed


__all__ = ["Point", "spec_hash", "expand", "point_path", "save", "load", "runs_of", "manifest", "run", "POINTS_DIR",
           "picture_point", "picture_spec", "save_snapshots", "load_snapshots", "snapshots_path"]
