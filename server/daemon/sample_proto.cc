#include "daemon/sample_proto.h"

namespace gyrocomp::server::daemon {

// The same mapping as spec_conversion.cc's (private) one: t is core's time.
v1::CompactionSample SampleToProto(const core::CompactionSample& s) {
  v1::CompactionSample out;
  out.set_t(s.time);
  out.set_t_hat(s.t_hat);
  out.set_t_tilde(s.t_tilde);
  out.set_gyrations(s.gyrations);
  out.set_height(s.height);
  out.set_solid_fraction(s.solid_fraction);
  out.set_pressure(s.pressure);
  out.set_pressure_rms(s.pressure_rms);
  out.set_coordination(s.coordination);
  out.set_kinetic_energy(s.kinetic_energy);
  out.set_max_overlap_ratio(s.max_overlap_ratio);
  return out;
}

core::CompactionSample SampleFromProto(const v1::CompactionSample& s) {
  core::CompactionSample out;
  out.time = s.t();
  out.t_hat = s.t_hat();
  out.t_tilde = s.t_tilde();
  out.gyrations = s.gyrations();
  out.height = s.height();
  out.solid_fraction = s.solid_fraction();
  out.pressure = s.pressure();
  out.pressure_rms = s.pressure_rms();
  out.coordination = s.coordination();
  out.kinetic_energy = s.kinetic_energy();
  out.max_overlap_ratio = s.max_overlap_ratio();
  return out;
}

}  // namespace gyrocomp::server::daemon
