"""The client's parts that need no daemon: units, specs, errors, results, plots."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import grpc
import numpy as np
import pytest

import gyrocomp
from gyrocomp import errors, exit_codes, plot, units
from gyrocomp.result import SAMPLE_FIELDS
from gyrocomp.spec import build_spec
from gyrocomp.v1 import result_pb2, service_pb2

from conftest import TINY, is_png

EXAMPLES = Path(__file__).resolve().parents[3] / "docs" / "examples"


# Units ----------------------------------------------------------------------

@pytest.mark.parametrize("value, dimension, unit, expected", [
    ("100kPa", "pressure", "kPa", 100), ("0.1 MPa", "pressure", "kPa", 100), ("1e5Pa", "pressure", "kPa", 100),
    ("1bar", "pressure", "kPa", 100), (100, "pressure", "kPa", 100), ("100", "pressure", "kPa", 100),
    ("30rpm", "speed", "rpm", 30), ("0.5rps", "speed", "rpm", 30), ("1 rev/s", "speed", "rpm", 60),
    ("100cP", "viscosity", "cP", 100), ("0.1 Pa s", "viscosity", "cP", 100), ("100 mPa.s", "viscosity", "cP", 100),
    ("0.25deg", "angle", "deg", 0.25), (f"{math.pi / 180}rad", "angle", "deg", 1),
    ("200ms", "time", "s", 0.2), ("2 mm", "length", "mm", 2), ("0.002m", "length", "mm", 2),
])
def test_units_convert(value, dimension, unit, expected):
    assert units.convert("x", value, dimension, unit) == pytest.approx(expected)


@pytest.mark.parametrize("value", ["100psi", "fast", "", "1e5 kPa s", True, [1]])
def test_bad_unit_names_the_parameter_and_the_units(value):
    with pytest.raises(ValueError) as info:
        units.convert("pressure", value, "pressure", "kPa")
    assert "pressure" in str(info.value)


# Specs ----------------------------------------------------------------------

def test_spec_from_message_dict_and_file(tmp_path):
    from_dict = build_spec(TINY)
    assert from_dict.gyratory.particle_count == 150
    path = tmp_path / "spec.json"
    path.write_text(json.dumps(TINY))
    assert build_spec(str(path)) == from_dict
    assert build_spec(path) == from_dict
    assert build_spec(from_dict) == from_dict
    assert build_spec(from_dict) is not from_dict  # a copy
    assert build_spec(from_dict.gyratory) == from_dict
    default = build_spec(EXAMPLES / "default.json")
    assert default.gyratory.material.name == "stone"


def test_params_with_units_override_the_spec():
    spec = build_spec(TINY, pressure="0.1MPa", speed="1rps", viscosity="1 Pa s", angle="1deg",
                      particles=300, gyrations=5, duration="200ms", mold_diameter="20mm",
                      histogram_times=["1ms", 0.002], material={"friction": 0.3}, settle_in_fluid="true")
    g = spec.gyratory
    assert (g.pressure_kpa, g.speed_rpm, g.viscosity_cp, g.tilt_deg) == pytest.approx((100, 60, 1000, 1))
    assert (g.particle_count, g.gyrations, g.duration, g.mold_diameter_mm) == pytest.approx((300, 5, 0.2, 20))
    assert list(g.histogram_times) == pytest.approx([0.001, 0.002])
    assert g.material.friction == pytest.approx(0.3)
    assert g.settle_in_fluid
    assert g.stiffness_scale == pytest.approx(0.005)  # kept from the spec
    # By proto name, in the field's unit; a zero is set (not the default).
    spec = build_spec(None, pressure_kpa=50, viscosity_cp=0, duration=1)
    assert spec.gyratory.HasField("viscosity_cp") and spec.gyratory.viscosity_cp == 0


def test_ranks_sets_the_jobs_field_not_the_scenes():
    spec = build_spec(TINY, ranks=2, pressure="20kPa")
    assert spec.HasField("ranks") and spec.ranks == 2
    assert spec.gyratory.pressure_kpa == pytest.approx(20)
    assert not build_spec(TINY).HasField("ranks")
    assert build_spec(TINY, ranks="3").ranks == 3
    free = build_spec({"free_scene": {"duration": 1}}, ranks=2)  # a free scene takes it too
    assert free.WhichOneof("scene") == "free_scene" and free.ranks == 2
    with pytest.raises(ValueError, match="ranks: expected a whole number"):
        build_spec(TINY, ranks=1.5)
    job = gyrocomp.Job.from_proto(service_pb2.Job(id="j", spec=spec))
    assert job.ranks == 2
    assert gyrocomp.Job.from_proto(service_pb2.Job(id="j")).ranks == 1


def test_bad_params_raise_value_error():
    with pytest.raises(ValueError, match=r"speed: unknown unit 'mph'.*rpm"):
        build_spec(TINY, speed="10mph")
    with pytest.raises(ValueError, match="unknown parameter 'presure'"):
        build_spec(TINY, presure="10kPa")
    with pytest.raises(ValueError, match="particles: expected a whole number"):
        build_spec(TINY, particles=10.5)
    with pytest.raises(ValueError, match="free_scene"):
        build_spec({"free_scene": {"duration": 1}}, pressure="1kPa")


def test_a_spec_that_does_not_parse_is_invalid_spec(tmp_path):
    with pytest.raises(gyrocomp.InvalidSpec, match="presure_kpa"):
        build_spec({"gyratory": {"presure_kpa": 10}})
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(gyrocomp.InvalidSpec, match="not valid JSON"):
        build_spec(bad)
    with pytest.raises(FileNotFoundError):
        build_spec(tmp_path / "missing.json")


# Errors ---------------------------------------------------------------------

class FakeRpcError(grpc.RpcError):
    def __init__(self, code, details):
        self._code, self._details = code, details

    def code(self):
        return self._code

    def details(self):
        return self._details


@pytest.mark.parametrize("code, cls, exit_code", [
    (grpc.StatusCode.INVALID_ARGUMENT, gyrocomp.InvalidSpec, 5),
    (grpc.StatusCode.NOT_FOUND, gyrocomp.NotFound, 4),
    (grpc.StatusCode.UNAVAILABLE, gyrocomp.Unavailable, 69),
    (grpc.StatusCode.FAILED_PRECONDITION, gyrocomp.Refused, 5),
    (grpc.StatusCode.UNAUTHENTICATED, gyrocomp.Unauthenticated, 5),
    (grpc.StatusCode.INTERNAL, gyrocomp.GyrocompError, 1),
])
def test_rpc_errors_are_translated_once(code, cls, exit_code):
    with pytest.raises(cls) as info:
        with errors.translate():
            raise FakeRpcError(code, "details")
    assert type(info.value) is cls and info.value.code == code and info.value.exit_code == exit_code


def test_invalid_spec_parses_the_violations():
    message = ("invalid spec (2 violations):\ngyratory.tilt_deg = 45: allowed >= 0 and <= 10 deg\n"
               "gyratory.particles[0].radius = -1: allowed > 0 m\n")
    error = gyrocomp.InvalidSpec(message)
    assert error.fields == ["gyratory.tilt_deg", "gyratory.particles[0].radius"]
    assert error.violations[0] == gyrocomp.Violation("gyratory.tilt_deg", "45", ">= 0 and <= 10 deg")


def test_exit_codes_are_the_cpp_clis():
    # Both clients promise the same numbers: read them from client/cli/exit_codes.h.
    header = (Path(__file__).resolve().parents[3] / "client/cli/exit_codes.h").read_text()
    cpp = {name: int(value) for name, value in re.findall(r"\b(k\w+) = (\d+),", header)}
    python = {"kOk": exit_codes.OK, "kError": exit_codes.SOFTWARE, "kJobFailed": exit_codes.JOB_FAILED,
              "kJobCancelled": exit_codes.JOB_CANCELLED, "kNotFound": exit_codes.NOT_FOUND,
              "kRefused": exit_codes.REFUSED, "kUsage": exit_codes.USAGE,
              "kUnavailable": exit_codes.UNAVAILABLE}
    assert cpp == python


# Results --------------------------------------------------------------------

def synthetic_result(pressure_kpa: float = 10.0, job_id: str = "synthetic") -> gyrocomp.Result:
    """A GyratoryResult with a Mehta-like curve, fits and histograms."""
    proto = result_pb2.JobResult()
    g = proto.gyratory
    g.status = result_pb2.GyratoryResult.SUCCEEDED
    g.stop_reason = "duration"
    scale = math.sqrt(pressure_kpa / 10)
    for k, t in enumerate(np.arange(0, 0.2001, 0.002)):
        phi = 0.60 - 0.05 * math.exp(-t / 0.03 * scale) - 0.02 * math.exp(-t / 0.2)
        s = g.samples.add(t=t, t_hat=t * 99, t_tilde=t * 970 * scale, gyrations=t / 0.6, height=0.008,
                          solid_fraction=phi, visco_plastic_solid_fraction=phi - 0.006, pressure=pressure_kpa * 1e3,
                          pressure_rms=50, coordination=4 + k / 100, kinetic_energy=1e-6, max_overlap_ratio=0.01,
                          core_solid_fraction=phi + 0.04)
        del s
    g.gyrations.add(gyration=0, t=0, height=0.0081, solid_fraction=0.53, air_voids_percent=47)
    mehta = g.fits.laws.add(law="mehta", converged=True, rmse=1e-4, r_squared=0.999, aic=-900, points=90,
                            window_start=0.02, window_end=0.2)
    for name, value in zip(["a0", "a1", "a3", "a4", "a5"], [0.60, 0.05, scale / 0.03, 0.02, 5]):
        mehta.parameters.add(name=name, value=value, standard_error=value / 100, lower=0, upper=100)
    g.fits.laws.add(law="knight", converged=False, message="did not converge")
    st = g.fits.laws.add(law="stretched_exponential", converged=True, r_squared=0.99, window_start=0.02, window_end=0.2)
    for name, value in zip(["phi_f", "phi_0", "tau", "beta"], [0.595, 0.53, 0.04, 0.8]):
        st.parameters.add(name=name, value=value, standard_error=0.001)
    ll = g.fits.laws.add(law="log_linear", converged=True, r_squared=0.9, window_start=0.02, window_end=0.2)
    ll.parameters.add(name="a", value=0.6)
    ll.parameters.add(name="k", value=0.01)
    g.fits.best = "mehta"
    g.fits.fit_start = 0.02
    edges = np.logspace(-3, 1, 25)
    for t in (0.05, 0.2):
        centers = np.sqrt(edges[:-1] * edges[1:])
        density = np.where(centers < 1, centers ** -0.3, np.exp(-(centers - 1))) / 2
        g.histograms.add(t=t, mean_force=0.01, contacts=300, edges=edges, density=density,
                         counts=[int(d * 10) for d in density])
    g.time_scales.shear_rate = 0.05
    g.statistics.steps = 1000
    g.statistics.time_step.binding = "rayleigh"
    g.elastic.delta_phi = 0.006
    spec = build_spec(TINY, pressure_kpa=pressure_kpa)
    job = gyrocomp.Job.from_proto(service_pb2.Job(id=job_id, state=service_pb2.Job.SUCCEEDED, spec=spec))
    return gyrocomp.Result(proto, job)


def test_result_arrays_match_the_proto(tmp_path):
    result = synthetic_result()
    samples = result.gyratory.samples
    for name in SAMPLE_FIELDS:
        values = getattr(result, name)
        assert isinstance(values, np.ndarray) and len(values) == len(samples) == len(result)
        assert values[7] == pytest.approx(getattr(samples[7], name))
    assert result.phi is result.solid_fraction and result.T_tilde is result.t_tilde
    assert result.phi_core is result.core_solid_fraction
    assert result.delta_phi_e == pytest.approx(np.full(len(result), 0.006))
    assert result.fits["mehta"].parameters["a0"] == 0.60 and result.best_fit == "mehta"
    assert result.fits["mehta"](np.array([0.1]))[0] == pytest.approx(result.phi[50], abs=1e-9)
    assert result.histograms[0].centers.shape == (24,)
    result.to_csv(tmp_path / "curve.csv")
    lines = (tmp_path / "curve.csv").read_text().splitlines()
    assert lines[0].startswith("t_s,t_hat,t_tilde,gyrations,height_mm,solid_fraction")
    assert len(lines) == len(result) + 1
    assert float(lines[2].split(",")[4]) == pytest.approx(8.0)  # mm
    result.to_csv(tmp_path / "gyr.csv", table="gyrations")
    lines = (tmp_path / "gyr.csv").read_text().splitlines()
    assert lines[0] == "gyration,t_s,height_mm,solid_fraction,air_voids_percent"  # as the C++ writer
    assert lines[1] == "0,0.0,8.1,0.53,47.0"


def test_a_fit_without_a_solution_shows_no_scores():
    from gyrocomp.cli import _fit_table
    result = synthetic_result()
    # knight: not converged, no parameters, the scores at the proto's 0 (as
    # results stored before NaN marked them); the stretched exponential made
    # one whose solver failed, as fitted now.
    failed = result.gyratory.fits.laws[2]
    assert failed.law == "stretched_exponential"
    failed.converged, failed.message = False, "the solver failed"
    failed.rmse = failed.r_squared = failed.aic = math.nan
    for p in failed.parameters:
        p.value, p.standard_error = math.nan, math.inf
    result = gyrocomp.Result(result.proto, result.job)
    assert result.fits["mehta"].solved and not result.fits["knight"].solved
    assert not result.fits["stretched_exponential"].solved
    table = _fit_table(result)
    rows = {line.split()[0]: line for line in table.splitlines()[1:-1]}
    assert re.search(r"mehta\s+identified\s+0\.9990\s+0\.0001\s+-900", rows["mehta"]), rows["mehta"]
    assert re.search(r"knight\s+failed\s+-\s+-\s+-\s+did not converge$", rows["knight"]), rows["knight"]
    assert re.search(r"stretched_exponential\s+failed\s+-\s+-\s+-\s+the solver failed$",
                     rows["stretched_exponential"]), rows["stretched_exponential"]
    assert "nan" not in table and "0.0000" not in table


def test_labels_name_what_varies():
    results = [synthetic_result(p, f"job{p}") for p in (10, 100)]
    names, common = plot.labels(results)
    assert names == ["10 kPa", "100 kPa"]
    assert "100 rpm" in common and "0 cP" in common
    names, _ = plot.labels(results[:1])
    assert names == ["10 kPa, 100 rpm, 0 cP"]


def test_every_plot_writes_a_png(tmp_path):
    results = [synthetic_result(p, f"job{p}") for p in (10, 40, 160)]
    for x in ("t", "T_hat", "T_tilde", "gyrations"):
        assert is_png(plot.plot_compaction(results, x=x, path=tmp_path / f"curve_{x}.png"))
    assert is_png(plot.plot_collapse(results, path=tmp_path / "collapse.png"))
    assert is_png(plot.plot_histograms(results[0], path=tmp_path / "hist.png"))
    assert is_png(plot.plot_histograms(results, path=tmp_path / "hists.png"))
    assert is_png(plot.plot_fits(results[0], path=tmp_path / "fits.png"))
    assert is_png(plot.plot_fits(results[:2], path=tmp_path / "fits2.png"))
    with pytest.raises(ValueError, match="x must be one of"):
        plot.plot_compaction(results, x="time")
    with pytest.raises(ValueError, match="kind must be one of"):
        plot.plot(results, kind="pie")
