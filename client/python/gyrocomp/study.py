"""A study preset: the letter's parametric study as a sweep per group, submitted
and found again through a manifest.

The letter (Man, "Gyratory Shearing Compaction of Granular Materials") varies
one parameter at a time around 100 kPa, 30 rpm, 100 cP:

- ``speeds``: 3, 10, 30, 100 rpm at 100 kPa and 100 cP (Fig. 2a);
- ``viscosities``: 0, 1, 10, 100, 500, 1000 cP at 100 kPa (Fig. 2b) and at
  600 kPa (Fig. 2c), 30 rpm;
- ``pressures``: 10, 50, 100, 600, 1000 kPa at 30 rpm and 100 cP (Fig. 2d);
- ``seeds``: the baseline on three packings (seeds 1, 2, 3), for the
  packing-to-packing scatter that the findings compare effects with.

The API's sweep is a cartesian product over one base spec, so the study is
four sweeps of one base (a *size*: ``letter``, ``reduced`` or ``quick``). Each sweep's
request id is ``study-<name>-<size>-<group>-<digest of its spec>``: running
the same preset again returns the same sweeps (it resumes, it does not
duplicate), and a changed preset makes new ones. :data:`LETTER_STUDY` is
the preset; ``docs/study/letter_study.json`` holds the same data for a user
to edit and pass back (``--preset FILE``).
"""

from __future__ import annotations

import copy
import dataclasses
import datetime
import hashlib
import json
import os
import time
from typing import TYPE_CHECKING, Any, Callable, Mapping, Optional, Sequence, Union

from gyrocomp.errors import WaitTimeout
from gyrocomp.spec import load_spec
from gyrocomp.sweep import Counts, Sweep
from gyrocomp.v1 import service_pb2

if TYPE_CHECKING:  # pragma: no cover
    from gyrocomp.client import Client
    from gyrocomp.result import Result

# The letter's study. Sizes: the base spec of every point (the sweep sets
# pressure_kpa, speed_rpm and viscosity_cp). Why these sizes: docs/study/README.md.
LETTER_STUDY: dict[str, Any] = {
    "name": "letter",
    "title": "Parametric study of the letter (Man, Gyratory Shearing Compaction of Granular Materials)",
    "groups": [
        {"name": "speeds", "figures": ["2a"],
         "varies": "gyration speed n at 100 kPa and 100 cP",
         "pressures_kpa": [100], "speeds_rpm": [3, 10, 30, 100], "viscosities_cp": [100]},
        {"name": "viscosities", "figures": ["2b", "2c"],
         "varies": "fluid viscosity eta_f at 100 kPa (2b) and 600 kPa (2c), 30 rpm",
         "pressures_kpa": [100, 600], "speeds_rpm": [30], "viscosities_cp": [0, 1, 10, 100, 500, 1000]},
        {"name": "pressures", "figures": ["2d"],
         "varies": "pressure sigma_n at 30 rpm and 100 cP",
         "pressures_kpa": [10, 50, 100, 600, 1000], "speeds_rpm": [30], "viscosities_cp": [100]},
        {"name": "seeds", "figures": ["bands"],
         "varies": "the packing (seed of the random fill) at the baseline, 100 kPa, 30 rpm, 100 cP",
         "pressures_kpa": [100], "speeds_rpm": [30], "viscosities_cp": [100], "seeds": [1, 2, 3]},
        {"name": "upright", "figures": ["controls"], "control": True,
         "varies": "control: the baseline (100 kPa, 30 rpm, 100 cP) in an upright mold (tilt 0): "
                   "how much of the creep the gyration drives",
         "pressures_kpa": [100], "speeds_rpm": [30], "viscosities_cp": [100],
         "set": {"gyratory": {"tilt_deg": 0}}},
        {"name": "stiff", "figures": ["controls"], "control": True, "sizes": ["reduced"],
         "varies": "control: 600 kPa, 30 rpm, 100 cP at the letter's full stiffness (30 GPa): the "
                   "softening's error at high pressure",
         "pressures_kpa": [600], "speeds_rpm": [30], "viscosities_cp": [100],
         "set": {"gyratory": {"stiffness_scale": 1, "rayleigh_fraction": 0.15}}},
    ],
    "sizes": {
        "reduced": {
            "description": (
                "The letter's 20 d mold (40 mm) with a specimen 8 d tall: 2769 spheres (d = 2 mm, "
                "0.8-1.2 d), the letter's material (30 GPa, nu 0.2, 2650 kg/m^3, friction 0.2, e 0.5) "
                "softened to E = 6 GPa (stiffness_scale 0.2, one stiffness for every point: "
                "docs/accuracy.md measured |phi error| <= 0.003 after loading at this softening), time "
                "step 0.2 of the Rayleigh time, the load at once (tau_i / 4), 0.4 s of gyration (0.2 "
                "gyration at 30 rpm, T_hat up to 40), log-spaced samples then every 5 ms, force "
                "histograms at 0.1 s and the end. What was cut to fit about 2.5 h on 2 cores: the "
                "specimen's height (8 d, not 20 d) and the run's length (not 5 gyrations)"),
            "base": {"gyratory": {
                "mean_diameter_mm": 2, "size_spread": 0.2,
                "fill_height_mm": 16, "mold_diameter_mm": 40, "tilt_deg": 0.25,
                "stiffness_scale": 0.2, "rayleigh_fraction": 0.2, "seed": 1,
                "duration": 0.4, "samples_per_decade": 10, "sample_interval": 0.005,
                "histogram_times": [0.1], "settle_energy_ratio": 1e-3, "settle_max_time": 0.5,
            }},
            "adjust": [{
                "pressures_kpa": [600, 1000],
                "set": {"gyratory": {"guards": {"max_overlap_ratio": 0.1}}},
                "why": ("the softened spheres' largest overlap is 1.5-2% of R at 100 kPa and grows as "
                        "sigma_n^(2/3): 5-7.5% at 600-1000 kPa (the mean 0.7-1.0%), past the 5% guard, "
                        "which is there for blow-ups; the guard is 10% at these pressures and the group "
                        "'stiff' measures the softening's error at 600 kPa"),
            }],
        },
        "letter": {
            "description": (
                "The letter's set-up: a 20 d mold (40 mm) with a specimen about as tall as it is wide "
                "(20 d: 6923 spheres, d = 2 mm, 0.8-1.2 d), the letter's material at full stiffness "
                "(30 GPa), the load at once, 5 gyrations (10 s at 30 rpm, T_hat up to 990), "
                "log-spaced samples then every 20 ms, force histograms at 1 s and the "
                "end. Its cost is in docs/study/README.md: days of one core per point"),
            "base": {"gyratory": {
                "mean_diameter_mm": 2, "size_spread": 0.2,
                "fill_height_mm": 40, "mold_diameter_mm": 40, "tilt_deg": 0.25, "seed": 1,
                "gyrations": 5,
                "samples_per_decade": 10, "sample_interval": 0.02,
                "histogram_times": [1.0], "settle_energy_ratio": 1e-3, "settle_max_time": 0.5,
            }},
        },
        "quick": {
            "description": (
                "150 spheres (d = 2 mm) in a 16 mm (8 d) mold, a specimen about 3 d tall, softened to "
                "E = 6 GPa (stiffness_scale 0.2: the overlap guard holds at 1000 kPa), time step 0.2 of "
                "the Rayleigh time, settled for at most 50 ms, 10 ms of gyration (loaded in the first 4 ms) "
                "sampled every 0.5 ms: for CI, not for physics"),
            "base": {"gyratory": {
                "mean_diameter_mm": 2, "size_spread": 0.2,
                "particle_count": 150, "mold_diameter_mm": 16, "tilt_deg": 0.25,
                "stiffness_scale": 0.2, "rayleigh_fraction": 0.2, "seed": 1,
                "duration": 0.01, "sample_interval": 0.0005, "histogram_times": [0.005],
                "settle_energy_ratio": 1e-3, "settle_max_time": 0.05,
                "tilt_time": 0.005, "load_time": 0.004,
            }},
        },
    },
}

SWEEP_AXES = ("pressures_kpa", "speeds_rpm", "viscosities_cp")
MANIFEST_VERSION = 1


def load_preset(preset: Union[str, os.PathLike, Mapping[str, Any], None] = None) -> dict[str, Any]:
    """The preset: :data:`LETTER_STUDY` (None or ``"letter"``), a dict, or a
    JSON file of the same form; checked, so a broken file says what is wrong."""
    if preset is None or preset == "letter":
        data: Any = copy.deepcopy(LETTER_STUDY)
    elif isinstance(preset, Mapping):
        data = copy.deepcopy(dict(preset))
    else:
        with open(preset, encoding="utf-8") as file:
            data = json.load(file)
    problems = []
    if not isinstance(data.get("name"), str) or not data["name"]:
        problems.append("'name' must be a non-empty string")
    groups = data.get("groups")
    if not isinstance(groups, list) or not groups:
        problems.append("'groups' must be a non-empty list")
        groups = []
    for i, group in enumerate(groups):
        if not isinstance(group, dict) or not group.get("name"):
            problems.append(f"groups[{i}] needs a 'name'")
            continue
        for axis in SWEEP_AXES:
            values = group.get(axis)
            if not isinstance(values, list) or not values or not all(isinstance(v, (int, float)) for v in values):
                problems.append(f"groups[{i}] ({group['name']}): '{axis}' must be a non-empty list of numbers")
        seeds = group.get("seeds", [])
        if not isinstance(seeds, list) or not all(isinstance(v, int) and not isinstance(v, bool) and 0 <= v < 2**64
                                                  for v in seeds):
            problems.append(f"groups[{i}] ({group['name']}): 'seeds' must be a list of whole numbers "
                            "from 0 to 2**64 - 1 (left out: the base's seed)")
        if "sizes" in group and (not isinstance(group["sizes"], list)
                                 or not all(isinstance(v, str) for v in group["sizes"])):
            problems.append(f"groups[{i}] ({group['name']}): 'sizes' must be a list of size names "
                            "(left out: every size)")
        if "set" in group and not isinstance(group["set"], dict):
            problems.append(f"groups[{i}] ({group['name']}): 'set' must be a spec fragment such as "
                            "{'gyratory': {'tilt_deg': 0}}")
    sizes = data.get("sizes")
    if not isinstance(sizes, dict) or not sizes:
        problems.append("'sizes' must map a size name to {'description': ..., 'base': {gyratory spec}}")
        sizes = {}
    for name, size in sizes.items():
        if not isinstance(size, dict) or not isinstance(size.get("base"), dict) or "gyratory" not in size["base"]:
            problems.append(f"sizes.{name}.base must be a job spec with a 'gyratory' scene")
            continue
        load_spec(size["base"])  # raises InvalidSpec naming the bad field
        for k, adjust in enumerate(size.get("adjust", [])):
            if (not isinstance(adjust, dict) or not isinstance(adjust.get("set"), dict)
                    or not isinstance(adjust.get("pressures_kpa"), list) or not adjust["pressures_kpa"]
                    or not all(isinstance(v, (int, float)) for v in adjust["pressures_kpa"])):
                problems.append(f"sizes.{name}.adjust[{k}] must be {{'pressures_kpa': [numbers], 'set': "
                                "{spec fragment}, 'why': text}")
    if not problems:
        for group in groups:
            for name in sizes:
                for pressure in group["pressures_kpa"]:
                    load_spec(point_base(data, name, group, pressure))  # a bad 'set' names its field
    if problems:
        raise ValueError("study preset: " + "; ".join(problems))
    return data


def groups_at(preset: Mapping[str, Any], size: str) -> list[Mapping[str, Any]]:
    """The groups that run at a size: every group, but those whose ``sizes`` leave it out."""
    return [g for g in preset["groups"] if size in g.get("sizes", preset["sizes"])]


def control_groups(preset: Mapping[str, Any]) -> set[str]:
    """The names of the groups marked ``control``: runs that are no replicate of
    the study's points (another mold, another stiffness), kept out of the figures
    and the findings' families and compared with them on their own."""
    return {g["name"] for g in preset["groups"] if g.get("control")}


def _merged(base: Mapping[str, Any], change: Mapping[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(dict(base))
    for key, value in change.items():
        out[key] = _merged(out[key], value) if isinstance(value, Mapping) and isinstance(out.get(key), Mapping) \
            else copy.deepcopy(value)
    return out


def point_base(preset: Mapping[str, Any], size: str, group: Mapping[str, Any], pressure: float) -> dict[str, Any]:
    """The spec (JSON form) of a group's points at one pressure before the
    axes are set: the size's base, then the group's ``set`` (a control such
    as an upright mold), then each of the size's ``adjust`` entries that
    names this pressure (e.g. the overlap guard of a softened material at
    high pressure). A point that neither changes has the base's bytes."""
    spec = copy.deepcopy(preset["sizes"][size]["base"])
    if group.get("set"):
        spec = _merged(spec, group["set"])
    for adjust in preset["sizes"][size].get("adjust", []):
        if any(float(p) == float(pressure) for p in adjust["pressures_kpa"]):
            spec = _merged(spec, adjust["set"])
    return spec


def _sweep_base(preset: Mapping[str, Any], size: str, group: Mapping[str, Any]) -> dict[str, Any]:
    """One base for a group's sweep; a size that adjusts some of its pressures has none."""
    bases = {json.dumps(point_base(preset, size, group, p), sort_keys=True) for p in group["pressures_kpa"]}
    if len(bases) > 1:
        raise ValueError(f"size {size!r} adjusts the points of group {group['name']!r} by pressure "
                         "('adjust'), which one sweep cannot hold: run it point by point with "
                         "`gyrocomp study run`")
    return point_base(preset, size, group, group["pressures_kpa"][0])


def sweep_spec(preset: Mapping[str, Any], size: str, group: Mapping[str, Any]) -> service_pb2.SweepSpec:
    """The SweepSpec of one group at one size."""
    if size not in preset["sizes"]:
        raise ValueError(f"size must be one of {', '.join(preset['sizes'])}, not {size!r}")
    return service_pb2.SweepSpec(
        base=load_spec(_sweep_base(preset, size, group)),
        pressures_kpa=[float(v) for v in group["pressures_kpa"]],
        speeds_rpm=[float(v) for v in group["speeds_rpm"]],
        viscosities_cp=[float(v) for v in group["viscosities_cp"]],
        seeds=[int(v) for v in group.get("seeds", [])],
    )


def request_id(preset: Mapping[str, Any], size: str, group: Mapping[str, Any]) -> str:
    """``study-<name>-<size>-<group>-<digest>``: the same for the same sweep spec."""
    spec = sweep_spec(preset, size, group)
    digest = hashlib.sha256(spec.SerializeToString(deterministic=True)).hexdigest()[:12]
    return f"{request_prefix(preset['name'], size)}{group['name']}-{digest}"


def request_prefix(name: str, size: str) -> str:
    return f"study-{name}-{size}-"


@dataclasses.dataclass
class GroupEntry:
    """One group of a submitted study: its sweep."""

    name: str
    sweep_id: str
    request_id: str
    figures: list[str]
    points: int


@dataclasses.dataclass
class Manifest:
    """What ``study letter`` submitted: the preset, the size and a sweep per group."""

    study: str
    size: str
    groups: list[GroupEntry]
    preset: dict[str, Any]
    address: str = ""
    created: str = ""

    def group(self, name: str) -> Optional[GroupEntry]:
        return next((g for g in self.groups if g.name == name), None)

    @property
    def sweep_ids(self) -> list[str]:
        return [g.sweep_id for g in self.groups]

    @property
    def base(self) -> dict[str, Any]:
        """The base spec of this size (the JSON form)."""
        return self.preset["sizes"][self.size]["base"]

    @property
    def size_description(self) -> str:
        return self.preset["sizes"][self.size].get("description", "")

    def to_json(self) -> dict[str, Any]:
        return {"manifest_version": MANIFEST_VERSION, "study": self.study, "size": self.size,
                "address": self.address, "created": self.created,
                "groups": [dataclasses.asdict(g) for g in self.groups], "preset": self.preset}

    def save(self, path: Union[str, os.PathLike]) -> str:
        directory = os.path.dirname(os.fspath(path))
        if directory:
            os.makedirs(directory, exist_ok=True)
        with open(path, "w", encoding="utf-8") as file:
            json.dump(self.to_json(), file, indent=2)
            file.write("\n")
        return os.fspath(path)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> "Manifest":
        if data.get("manifest_version") != MANIFEST_VERSION:
            raise ValueError(f"not a study manifest of version {MANIFEST_VERSION}: "
                             f"manifest_version = {data.get('manifest_version')!r}")
        return cls(study=data["study"], size=data["size"], preset=data["preset"],
                   groups=[GroupEntry(**g) for g in data["groups"]],
                   address=data.get("address", ""), created=data.get("created", ""))

    @classmethod
    def load(cls, path: Union[str, os.PathLike]) -> "Manifest":
        with open(path, encoding="utf-8") as file:
            return cls.from_json(json.load(file))


def submit(client: "Client", preset: Union[str, os.PathLike, Mapping[str, Any], None] = None,
           size: str = "reduced", *, priority: int = 0) -> Manifest:
    """Submits one sweep per group (idempotent: the same preset returns the
    same sweeps) and returns the manifest."""
    data = load_preset(preset)
    if size not in data["sizes"]:
        raise ValueError(f"size must be one of {', '.join(data['sizes'])}, not {size!r}")
    groups = []
    for group in groups_at(data, size):
        rid = request_id(data, size, group)
        sweep = client.sweep(_sweep_base(data, size, group), pressures=group["pressures_kpa"],
                             speeds=group["speeds_rpm"], viscosities=group["viscosities_cp"],
                             seeds=group.get("seeds"), request_id=rid, priority=priority)
        groups.append(GroupEntry(group["name"], sweep.id, rid, list(group.get("figures", [])), len(sweep.job_ids)))
    created = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    return Manifest(data["name"], size, groups, data, client.address, created)


def find(client: "Client", preset: Union[str, os.PathLike, Mapping[str, Any], None] = None,
         size: str = "reduced") -> Manifest:
    """The manifest of a study already submitted with this preset and size,
    from the daemon's sweeps (by request id); ValueError if a group has none."""
    data = load_preset(preset)
    wanted = {request_id(data, size, g): g for g in groups_at(data, size)}
    found = {s.proto.request_id: s for s in client.list_sweeps() if s.proto.request_id in wanted}
    missing = [g["name"] for rid, g in wanted.items() if rid not in found]
    if missing:
        raise ValueError(f"no sweep of study {data['name']!r} at size {size!r} for: {', '.join(missing)} "
                         f"(submit it with: study {data['name']} --size {size})")
    groups = [GroupEntry(g["name"], found[rid].id, rid, list(g.get("figures", [])), len(found[rid].job_ids))
              for rid, g in wanted.items()]
    return Manifest(data["name"], size, groups, data, client.address, "")


def from_sweeps(client: "Client", sweep_ids: Sequence[str], preset: Union[str, os.PathLike, Mapping[str, Any], None] = None,
                size: Optional[str] = None) -> Manifest:
    """A manifest of given sweeps: each is matched to a group by its request id,
    else by its values (the axes it varies)."""
    data = load_preset(preset)
    groups = []
    sizes = set()
    for sid in sweep_ids:
        sweep = client.get_sweep(sid)
        rid = sweep.proto.request_id
        group = _group_of(data, sweep, rid)
        for name in data["sizes"]:
            if rid.startswith(request_prefix(data["name"], name)):
                sizes.add(name)
        groups.append(GroupEntry(group["name"], sweep.id, rid, list(group.get("figures", [])), len(sweep.job_ids)))
    chosen = size or (sizes.pop() if len(sizes) == 1 else None)
    if chosen is None:
        chosen = "reduced" if "reduced" in data["sizes"] else next(iter(data["sizes"]))
    return Manifest(data["name"], chosen, groups, data, client.address, "")


def _group_of(data: Mapping[str, Any], sweep: Sweep, rid: str) -> Mapping[str, Any]:
    for group in data["groups"]:
        if rid.startswith(f"study-{data['name']}-") and f"-{group['name']}-" in rid:
            return group
    for group in data["groups"]:
        if (sorted(group["pressures_kpa"]) == sorted(sweep.pressures_kpa)
                and sorted(group["speeds_rpm"]) == sorted(sweep.speeds_rpm)
                and sorted(group["viscosities_cp"]) == sorted(sweep.viscosities_cp)
                and sorted(group.get("seeds", [])) == sorted(sweep.seeds)):
            return group
    raise ValueError(f"sweep {sweep.id} matches no group of study {data['name']!r} "
                     f"(pressures {sweep.pressures_kpa}, speeds {sweep.speeds_rpm}, "
                     f"viscosities {sweep.viscosities_cp})")


def counts(client: "Client", manifest: Manifest) -> dict[str, Counts]:
    """Each group's jobs by state, now."""
    return {g.name: client.get_sweep(g.sweep_id).counts for g in manifest.groups}


def wait(client: "Client", manifest: Manifest, timeout: Optional[float] = None, poll_interval: float = 1.0,
         on_progress: Optional[Callable[[dict[str, Counts]], None]] = None) -> dict[str, Counts]:
    """Waits until every point of every group is finished; calls ``on_progress``
    with the counts whenever they change. Returns the final counts."""
    deadline = None if timeout is None else time.monotonic() + timeout
    last: Optional[dict[str, Counts]] = None
    while True:
        sweeps = {g.name: client.get_sweep(g.sweep_id) for g in manifest.groups}
        now = {name: s.counts for name, s in sweeps.items()}
        if now != last and on_progress is not None:
            on_progress(now)
        last = now
        if all(s.done for s in sweeps.values()):
            return now
        if deadline is not None and time.monotonic() >= deadline:
            raise WaitTimeout(f"study {manifest.study} ({manifest.size}) did not finish within {timeout:g} s")
        time.sleep(poll_interval)


@dataclasses.dataclass
class StudyRun:
    """One point of the study: its group, the job's state and its result."""

    group: str
    job_id: str
    state: str
    failure_reason: str
    result: Optional["Result"]  # None when it has none (queued, or cancelled before running)

    @property
    def ok(self) -> bool:
        return self.state == "SUCCEEDED" and self.result is not None

    def parameter(self, name: str) -> Optional[float]:
        return self.result.parameter(name) if self.result is not None else None


def collect(client: "Client", manifest: Manifest) -> list[StudyRun]:
    """Every point of every group, in the sweeps' order, with its result."""
    runs = []
    for group in manifest.groups:
        sweep = client.get_sweep(group.sweep_id)
        if not sweep.done:
            c = sweep.counts
            raise ValueError(f"sweep {sweep.id} ({group.name}) is not finished: {c.queued} queued, "
                             f"{c.running} running; wait for it (study {manifest.study} --wait)")
        for jid in sweep.job_ids:
            job = client.get(jid)
            result = client.result(job) if job.state in ("SUCCEEDED", "FAILED") else None
            runs.append(StudyRun(group.name, jid, job.state, job.failure_reason, result))
    return runs


__all__ = ["LETTER_STUDY", "load_preset", "sweep_spec", "request_id", "Manifest", "GroupEntry", "submit",
           "find", "from_sweeps", "counts", "wait", "StudyRun", "collect"]
