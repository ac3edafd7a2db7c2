"""Snapshots of a run (docs/snapshots.md): the particles, their contacts and
the walls at one instant, as numpy arrays, and the files ParaView and OVITO
read (VTK XML ``.vtp`` / ``.pvd`` and the LAMMPS text dump), the same files
the C++ ``gyrocomp snapshot`` writes.

>>> snap = client.snapshot(job, at=0.1)
>>> snap.positions.shape        # (N, 3), m
>>> write_vtk(snap, "t0.1.vtp")  # and t0.1_contacts.vtp, t0.1_walls.vtp
"""

from __future__ import annotations

import dataclasses
import os
from typing import Optional, Sequence

import numpy as np

from gyrocomp.v1 import snapshot_pb2

BEFORE_LOADING = ("fill", "settle", "tilt")
_CIRCLE_SEGMENTS = 48


@dataclasses.dataclass(frozen=True)
class SnapshotInfo:
    """What ListSnapshots says of one snapshot, without its data."""

    index: int
    stage: str
    time: float            # s, as taken
    scheduled_time: float  # s, as asked for
    particles: int
    contacts: int
    stored_bytes: int

    @classmethod
    def from_proto(cls, p: snapshot_pb2.SnapshotInfo) -> "SnapshotInfo":
        return cls(p.index, p.stage, p.time, p.scheduled_time, p.particles, p.contacts, p.stored_bytes)


@dataclasses.dataclass(frozen=True)
class Plane:
    name: str
    point: np.ndarray   # the drawn disc's centre, m
    normal: np.ndarray  # unit, towards the particles
    radius: float       # of the disc, m


@dataclasses.dataclass(frozen=True)
class Cylinder:
    name: str
    center: np.ndarray
    axis: np.ndarray  # unit
    radius: float
    bottom: float     # drawn from center + bottom * axis ...
    top: float        # ... to center + top * axis, m


@dataclasses.dataclass(frozen=True)
class Snapshot:
    """One snapshot; particle arrays in id order (SI units)."""

    index: int
    stage: str               # fill, settle, tilt, load_and_gyrate or free_scene
    time: float              # s: t of stage IV (0 at loading) in stage IV, else the engine clock
    scheduled_time: float
    engine_time: float
    step: int
    ids: np.ndarray          # (N,) int64
    radii: np.ndarray        # (N,)
    positions: np.ndarray    # (N, 3)
    velocities: np.ndarray
    angular_velocities: np.ndarray
    forces: np.ndarray       # total force on each particle, N
    coordination: np.ndarray  # (N,) touching particles
    contacts: np.ndarray     # (M, 2) indices into the particle arrays
    normal_forces: np.ndarray  # (M,) N
    planes: tuple[Plane, ...]
    cylinders: tuple[Cylinder, ...]
    proto: snapshot_pb2.Snapshot = dataclasses.field(repr=False, compare=False)

    @classmethod
    def from_proto(cls, p: snapshot_pb2.Snapshot) -> "Snapshot":
        def vectors(values) -> np.ndarray:
            return np.asarray(values, dtype=np.float64).reshape(-1, 3)

        def vec(v) -> np.ndarray:
            return np.array([v.x, v.y, v.z])

        return cls(
            index=p.index, stage=p.stage, time=p.time, scheduled_time=p.scheduled_time,
            engine_time=p.engine_time, step=p.step,
            ids=np.asarray(p.ids, dtype=np.int64), radii=np.asarray(p.radii, dtype=np.float64),
            positions=vectors(p.positions), velocities=vectors(p.velocities),
            angular_velocities=vectors(p.angular_velocities), forces=vectors(p.forces),
            coordination=np.asarray(p.coordination, dtype=np.int64),
            contacts=np.stack([np.asarray(p.contact_first, dtype=np.int64),
                               np.asarray(p.contact_second, dtype=np.int64)], axis=1).reshape(-1, 2),
            normal_forces=np.asarray(p.contact_normal_forces, dtype=np.float64),
            planes=tuple(Plane(q.name, vec(q.point), vec(q.normal), q.radius) for q in p.planes),
            cylinders=tuple(Cylinder(c.name, vec(c.center), vec(c.axis), c.radius, c.bottom, c.top)
                            for c in p.cylinders),
            proto=p)

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def contact_force_sum(self) -> np.ndarray:
        """Each particle's summed contact normal force, N."""
        total = np.zeros(len(self))
        np.add.at(total, self.contacts[:, 0], self.normal_forces)
        np.add.at(total, self.contacts[:, 1], self.normal_forces)
        return total

    def plane(self, name: str) -> Optional[Plane]:
        return next((p for p in self.planes if p.name == name), None)

    def cylinder(self, name: str) -> Optional[Cylinder]:
        return next((c for c in self.cylinders if c.name == name), None)

    def __str__(self) -> str:
        return (f"snapshot {self.index} ({self.stage}, t = {self.time:.4g} s): {len(self)} particles, "
                f"{len(self.normal_forces)} contacts")


# Files -----------------------------------------------------------------------

def series_times(snapshots: Sequence[Snapshot]) -> list[float]:
    """The times a series shows: t in stage IV; the stage snapshots' engine
    clock shifted so that loading is at 0 when there is a stage IV one."""
    shift = next((s.engine_time - s.time for s in snapshots if s.stage == "load_and_gyrate"), None)
    times = []
    for s in snapshots:
        t = s.engine_time - (shift or 0.0) if s.stage in BEFORE_LOADING else s.time
        if s.stage == "tilt" and shift is not None and abs(t) < 1e-12:
            t = 0.0  # the end of the tilt is t = 0 exactly
        times.append(t)
    return times


def sibling(path: str, suffix: str) -> str:
    """"dir/out.vtp", "_contacts" -> "dir/out_contacts.vtp"."""
    stem, ext = os.path.splitext(path)
    return stem + suffix + ext


def _numbers(values: np.ndarray) -> str:
    flat = np.asarray(values).ravel()
    if flat.dtype.kind in "iu":
        text = " ".join(str(int(v)) for v in flat)
    else:
        text = " ".join(f"{float(v):.9g}" for v in flat)
    return text + "\n"


def _array(vtk_type: str, name: Optional[str], values: np.ndarray, components: int = 1) -> str:
    attributes = f' Name="{name}"' if name else ""
    if components > 1:
        attributes += f' NumberOfComponents="{components}"'
    return (f'        <DataArray type="{vtk_type}"{attributes} format="ascii">\n{_numbers(values)}'
            f"        </DataArray>\n")


def _header(s: Snapshot, time: float) -> str:
    return ('<?xml version="1.0"?>\n'
            f"<!-- gyrocomp snapshot {s.index}, stage {s.stage}, t = {s.time:.9g} s -->\n"
            '<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">\n'
            "  <PolyData>\n    <FieldData>\n"
            f'      <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">{time:.9g}'
            "</DataArray>\n    </FieldData>\n")


def _piece(points: int, verts: int = 0, lines: int = 0, polys: int = 0) -> str:
    return (f'    <Piece NumberOfPoints="{points}" NumberOfVerts="{verts}" NumberOfLines="{lines}" '
            f'NumberOfStrips="0" NumberOfPolys="{polys}">\n')


def _cells(tag: str, connectivity: np.ndarray, offsets: np.ndarray) -> str:
    return (f"      <{tag}>\n" + _array("Int64", "connectivity", connectivity)
            + _array("Int64", "offsets", offsets) + f"      </{tag}>\n")


def _points(points: np.ndarray, vtk_type: str = "Float32") -> str:
    return "      <Points>\n" + _array(vtk_type, None, points, 3) + "      </Points>\n"


_FOOTER = "    </Piece>\n  </PolyData>\n</VTKFile>\n"


def vtk_particles(s: Snapshot, time: Optional[float] = None) -> str:
    n = len(s)
    t = s.time if time is None else time
    data = ('      <PointData Scalars="radius" Vectors="velocity">\n'
            + _array("Int64", "id", s.ids) + _array("Float32", "radius", s.radii)
            + _array("Float32", "diameter", 2 * s.radii)
            + _array("Float32", "velocity", s.velocities, 3)
            + _array("Float32", "angular_velocity", s.angular_velocities, 3)
            + _array("Float32", "force", s.forces, 3)
            + _array("Int32", "coordination", s.coordination)
            + _array("Float32", "contact_normal_force_sum", s.contact_force_sum)
            + "      </PointData>\n")
    return (_header(s, t) + _piece(n, verts=n) + data + _points(s.positions)
            + _cells("Verts", np.arange(n), np.arange(1, n + 1)) + _FOOTER)


def vtk_contacts(s: Snapshot, time: Optional[float] = None) -> str:
    m = len(s.normal_forces)
    t = s.time if time is None else time
    data = ('      <CellData Scalars="normal_force">\n' + _array("Float32", "normal_force", s.normal_forces)
            + "      </CellData>\n")
    return (_header(s, t) + _piece(len(s), lines=m) + data + _points(s.positions)
            + _cells("Lines", s.contacts.ravel(), 2 * np.arange(1, m + 1)) + _FOOTER)


def _basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    other = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(axis, other)
    u /= np.linalg.norm(u)
    return u, np.cross(axis, u)


def vtk_walls(s: Snapshot, time: Optional[float] = None) -> str:
    t = s.time if time is None else time
    angles = 2 * np.pi * np.arange(_CIRCLE_SEGMENTS) / _CIRCLE_SEGMENTS
    points: list[np.ndarray] = []
    connectivity: list[int] = []
    offsets: list[int] = []
    walls: list[int] = []
    names = [p.name for p in s.planes] + [c.name for c in s.cylinders]
    for w, p in enumerate(s.planes):
        u, v = _basis(p.normal / np.linalg.norm(p.normal))
        first = len(points)
        points.extend(p.point + p.radius * (np.cos(a) * u + np.sin(a) * v) for a in angles)
        connectivity.extend(range(first, first + _CIRCLE_SEGMENTS))
        offsets.append(len(connectivity))
        walls.append(w)
    for k, c in enumerate(s.cylinders):
        w = len(s.planes) + k
        axis = c.axis / np.linalg.norm(c.axis)
        u, v = _basis(axis)
        first = len(points)
        for a in angles:
            rim = c.radius * (np.cos(a) * u + np.sin(a) * v)
            points.append(c.center + c.bottom * axis + rim)
            points.append(c.center + c.top * axis + rim)
        for i in range(_CIRCLE_SEGMENTS):
            j = (i + 1) % _CIRCLE_SEGMENTS
            connectivity.extend([first + 2 * i, first + 2 * j, first + 2 * j + 1, first + 2 * i + 1])
            offsets.append(len(connectivity))
            walls.append(w)
    comment = "    <!-- walls, by the cell array wall: " + " ".join(f"{i} {n}" for i, n in enumerate(names)) + " -->\n"
    data = '      <CellData Scalars="wall">\n' + _array("Int32", "wall", np.asarray(walls, dtype=np.int64)) + "      </CellData>\n"
    return (_header(s, t) + comment + _piece(len(points), polys=len(offsets)) + data
            + _points(np.asarray(points).reshape(-1, 3), "Float64")
            + _cells("Polys", np.asarray(connectivity, dtype=np.int64), np.asarray(offsets, dtype=np.int64))
            + _FOOTER)


def _write(path: str, text: str) -> None:
    folder = os.path.dirname(path)
    if folder:
        os.makedirs(folder, exist_ok=True)
    temporary = path + ".tmp"
    with open(temporary, "w", encoding="ascii") as file:
        file.write(text)
    os.replace(temporary, path)


def write_vtk(snapshot: Snapshot, path: str) -> list[str]:
    """One snapshot as ``path`` (.vtp, the particles) with ``_contacts.vtp``
    (lines, normal_force) and ``_walls.vtp`` (the plates and mold) beside it."""
    return write_vtk_at(snapshot, path, series_times([snapshot])[0])


def write_vtk_series(snapshots: Sequence[Snapshot], pvd_path: str) -> list[str]:
    """A ``.pvd`` collection (ParaView opens it as one time series) and, beside
    it, ``<stem>_<index>.vtp`` with its _contacts and _walls per snapshot."""
    folder, name = os.path.split(pvd_path)
    stem = os.path.splitext(name)[0]
    written = [pvd_path]
    entries = []
    times = series_times(snapshots)
    for s, t in zip(snapshots, times):
        file = f"{stem}_{s.index:04d}.vtp"
        written += write_vtk_at(s, os.path.join(folder, file), t)
        if s.stage == "tilt" and times.count(t) > 1:
            # The end of the tilt is the state at t = 0 (loading starts from it): listed once, as t = 0.
            entries.append(f"    <!-- {file} (end of the tilt) is the state at t = 0 -->\n")
            continue
        for part, f in enumerate((file, sibling(file, "_contacts"), sibling(file, "_walls"))):
            entries.append(f'    <DataSet timestep="{t:.9g}" part="{part}" file="{f}"/>\n')
    _write(pvd_path, '<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">\n'
           "  <Collection>\n" + "".join(entries) + "  </Collection>\n</VTKFile>\n")
    return written


def write_vtk_at(snapshot: Snapshot, path: str, time: float) -> list[str]:
    paths = [path, sibling(path, "_contacts"), sibling(path, "_walls")]
    for p, text in zip(paths, (vtk_particles(snapshot, time), vtk_contacts(snapshot, time),
                               vtk_walls(snapshot, time))):
        _write(p, text)
    return paths


def _box(s: Snapshot) -> str:
    lo = (s.positions - s.radii[:, None]).min(axis=0) if len(s) else np.full(3, -1.0)
    hi = (s.positions + s.radii[:, None]).max(axis=0) if len(s) else np.full(3, 1.0)
    for c in s.cylinders:
        for along in (c.bottom, c.top):
            end = c.center + along * c.axis
            lo = np.minimum(lo, end - c.radius)
            hi = np.maximum(hi, end + c.radius)
    return "ITEM: BOX BOUNDS ff ff ff\n" + "".join(f"{a:.9g} {b:.9g}\n" for a, b in zip(lo, hi))


def lammps_atoms(s: Snapshot) -> str:
    """One frame of a LAMMPS text dump (ids are the particle ids + 1)."""
    header = (f"ITEM: TIMESTEP\n{s.step}\nITEM: TIME\n{s.time:.9g}\nITEM: NUMBER OF ATOMS\n{len(s)}\n" + _box(s)
              + "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz fx fy fz coordination\n")
    rows = []
    for k in range(len(s)):
        values = np.concatenate([[s.radii[k]], s.positions[k], s.velocities[k], s.angular_velocities[k], s.forces[k]])
        rows.append(f"{s.ids[k] + 1} 1 " + " ".join(f"{v:.9g}" for v in values) + f" {s.coordination[k]}\n")
    return header + "".join(rows)


def lammps_contacts(s: Snapshot) -> str:
    """One frame of a LAMMPS "dump local": the contacts, for OVITO's bonds."""
    header = (f"ITEM: TIMESTEP\n{s.step}\nITEM: NUMBER OF ENTRIES\n{len(s.normal_forces)}\n" + _box(s)
              + "ITEM: ENTRIES index id1 id2 normal_force\n")
    rows = [f"{k + 1} {s.ids[a] + 1} {s.ids[b] + 1} {f:.9g}\n"
            for k, ((a, b), f) in enumerate(zip(s.contacts, s.normal_forces))]
    return header + "".join(rows)


def write_lammps(snapshots: Sequence[Snapshot], path: str) -> list[str]:
    """``path`` with one frame per snapshot, and the contacts in ``_contacts``."""
    contacts = sibling(path, "_contacts")
    _write(path, "".join(lammps_atoms(s) for s in snapshots))
    _write(contacts, "".join(lammps_contacts(s) for s in snapshots))
    return [path, contacts]
