"""Building a JobSpec: from a message, a dict (the JSON form), a JSON file,
and keyword parameters with units that set gyratory fields.

``build_spec("run.json", pressure="100kPa", speed="30rpm")`` reads the file
and sets ``gyratory.pressure_kpa = 100`` and ``gyratory.speed_rpm = 30``.
Parameters are named as in the proto (``pressure_kpa=100``, in the field's
unit) or by the short names of :data:`ALIASES` (``pressure="0.1MPa"``).
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Union

from google.protobuf import json_format
from google.protobuf.descriptor import FieldDescriptor

from gyrocomp import units
from gyrocomp.errors import InvalidSpec
from gyrocomp.v1 import spec_pb2

SpecLike = Union[spec_pb2.JobSpec, spec_pb2.GyratoryScene, Mapping[str, Any], str, os.PathLike, None]

# Gyratory fields that carry a unit: (dimension, the field's unit).
FIELD_UNITS: dict[str, tuple[str, str]] = {
    "mean_diameter_mm": ("length", "mm"),
    "fill_height_mm": ("length", "mm"),
    "mold_diameter_mm": ("length", "mm"),
    "tilt_deg": ("angle", "deg"),
    "speed_rpm": ("speed", "rpm"),
    "pressure_kpa": ("pressure", "kPa"),
    "viscosity_cp": ("viscosity", "cP"),
    "time_step": ("time", "s"),
    "skin": ("length", "m"),
    "duration": ("time", "s"),
    "settle_max_time": ("time", "s"),
    "tilt_time": ("time", "s"),
    "load_time": ("time", "s"),
    "plate_mass": ("mass", "kg"),
    "sample_interval": ("time", "s"),
    "histogram_times": ("time", "s"),
}

# Short names for the fields a lab sets most.
ALIASES: dict[str, str] = {
    "pressure": "pressure_kpa",
    "speed": "speed_rpm",
    "viscosity": "viscosity_cp",
    "angle": "tilt_deg",
    "tilt": "tilt_deg",
    "particles": "particle_count",
    "diameter": "mean_diameter_mm",
    "mold_diameter": "mold_diameter_mm",
    "fill_height": "fill_height_mm",
    "target_phi": "target_solid_fraction",
}

_GYRATORY = spec_pb2.GyratoryScene.DESCRIPTOR

# Parameters that set a field of the JobSpec itself rather than of its scene.
JOB_FIELDS = ("ranks",)


def load_spec(spec: SpecLike) -> spec_pb2.JobSpec:
    """A new JobSpec from a message, a dict in the JSON form, or a JSON file's path.

    None gives an empty gyratory scene (every field at its default; a stop
    criterion such as ``duration`` must still be set). A dict or file that
    does not parse (an unknown field, a wrong type) raises InvalidSpec.
    """
    result = spec_pb2.JobSpec()
    if spec is None:
        result.gyratory.SetInParent()
    elif isinstance(spec, spec_pb2.JobSpec):
        result.CopyFrom(spec)
    elif isinstance(spec, spec_pb2.GyratoryScene):
        result.gyratory.CopyFrom(spec)
    elif isinstance(spec, Mapping):
        _parse_dict(dict(spec), result, "the spec")
    elif isinstance(spec, (str, os.PathLike)):
        with open(spec, encoding="utf-8") as file:
            text = file.read()
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise InvalidSpec(f"{os.fspath(spec)}: not valid JSON: {error}") from None
        _parse_dict(data, result, os.fspath(spec))
    else:
        raise TypeError(f"a spec is a JobSpec, a dict or a JSON file's path, not {type(spec).__name__}")
    return result


def _parse_dict(data: Any, message: Any, where: str) -> None:
    if not isinstance(data, dict):
        raise InvalidSpec(f"{where}: expected a JSON object, got {type(data).__name__}")
    try:
        json_format.ParseDict(data, message)
    except json_format.ParseError as error:
        raise InvalidSpec(f"{where}: {error}") from None


def field_name(parameter: str) -> str:
    """The gyratory field a parameter sets (an alias resolved), or ValueError."""
    if parameter in JOB_FIELDS:
        return parameter
    name = ALIASES.get(parameter, parameter)
    if name not in _GYRATORY.fields_by_name:
        known = ", ".join(sorted(ALIASES))
        raise ValueError(
            f"unknown parameter {parameter!r}: use a gyratory field of the spec "
            f"(e.g. pressure_kpa, duration) or one of: {known}"
        )
    return name


def apply_params(spec: spec_pb2.JobSpec, params: Mapping[str, Any]) -> spec_pb2.JobSpec:
    """Sets gyratory fields of ``spec`` (in place) from keyword parameters;
    ``ranks`` sets the job's MPI ranks (``JobSpec.ranks``)."""
    params = dict(params)
    for name in JOB_FIELDS:
        if name in params:
            setattr(spec, name, units.to_int(name, params.pop(name)))
    if not params:
        return spec
    if spec.WhichOneof("scene") not in (None, "gyratory"):
        raise ValueError(
            f"parameters ({', '.join(params)}) set gyratory fields, but the spec is a "
            f"{spec.WhichOneof('scene')}"
        )
    scene = spec.gyratory
    for parameter, value in params.items():
        name = field_name(parameter)
        set_field(scene, name, value, parameter)
    return spec


def set_field(scene: spec_pb2.GyratoryScene, name: str, value: Any, parameter: str | None = None) -> None:
    """Sets one gyratory field from a number, a quantity string, a list or a dict."""
    shown = parameter or name
    field = _GYRATORY.fields_by_name[name]
    if field.type == FieldDescriptor.TYPE_MESSAGE:
        sub = getattr(scene, name)
        if isinstance(value, Mapping):
            _parse_dict(dict(value), sub, shown)
        elif type(value).DESCRIPTOR is sub.DESCRIPTOR:
            sub.CopyFrom(value)
        else:
            raise ValueError(f"{shown}: expected a dict of {field.message_type.name} fields")
        return
    if field.label == FieldDescriptor.LABEL_REPEATED:
        values = [value] if isinstance(value, (str, int, float)) else list(value)
        del getattr(scene, name)[:]
        getattr(scene, name).extend(_scalar(field, name, v, shown) for v in values)
        return
    setattr(scene, name, _scalar(field, name, value, shown))


def _scalar(field: FieldDescriptor, name: str, value: Any, shown: str) -> Any:
    if field.type == FieldDescriptor.TYPE_BOOL:
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.lower() in ("true", "false", "1", "0", "yes", "no"):
            return value.lower() in ("true", "1", "yes")
        raise ValueError(f"{shown}: expected true or false, got {value!r}")
    if field.cpp_type in (
        FieldDescriptor.CPPTYPE_INT32,
        FieldDescriptor.CPPTYPE_INT64,
        FieldDescriptor.CPPTYPE_UINT32,
        FieldDescriptor.CPPTYPE_UINT64,
    ):
        return units.to_int(shown, value)
    if field.cpp_type in (FieldDescriptor.CPPTYPE_DOUBLE, FieldDescriptor.CPPTYPE_FLOAT):
        if name in FIELD_UNITS:
            dimension, unit = FIELD_UNITS[name]
            return units.convert(shown, value, dimension, unit)
        return units.convert(shown, value, "count", "")
    raise ValueError(f"{shown}: cannot set a field of this type from {value!r}")


def build_spec(spec: SpecLike = None, **params: Any) -> spec_pb2.JobSpec:
    """:func:`load_spec` then :func:`apply_params`."""
    return apply_params(load_spec(spec), params)


def describe(value: float | None) -> str:
    """A number without trailing zeros (``100`` rather than ``100.0``)."""
    return "?" if value is None else f"{value:g}"


def gyratory_value(spec: spec_pb2.JobSpec, name: str) -> float | None:
    """A gyratory field that ``spec`` sets, or None. Defaults are the daemon's:
    a job's ``effective_spec`` sets every field (the client restates none)."""
    if spec.WhichOneof("scene") != "gyratory":
        return None
    scene = spec.gyratory
    if name not in scene.DESCRIPTOR.fields_by_name:
        return None
    try:
        return float(getattr(scene, name)) if scene.HasField(name) else None
    except ValueError:  # a field without presence: its value is what the spec says
        return float(getattr(scene, name))
