#include "daemon/sample_proto.h"

#include <limits>

#include "spec_conversion.h"

namespace gyrocomp::server::daemon {

v1::CompactionSample SampleToProto(const core::CompactionSample& s) { return ToProto(s); }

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
  out.core_solid_fraction = s.has_core_solid_fraction() ? s.core_solid_fraction()
                                                        : std::numeric_limits<double>::quiet_NaN();
  return out;
}

}  // namespace gyrocomp::server::daemon
