#include "gyrocomp/core/lubrication.h"

#include <cmath>
#include <numbers>

namespace gyrocomp::core {


double LubricationMaxDamping(double effective_radius, const LubricationParams& p) {
  if (!p.enabled()) return 0.0;
  return 6.0 * std::numbers::pi * p.viscosity * effective_radius * effective_radius /
         p.cutoff_min;
}

}  // namespace gyrocomp::core
