#include "gyrocomp/core/hertz_mindlin.h"

#include <cmath>

namespace gyrocomp::core {
double HertzNormalEnergy(double effective_youngs, double effective_radius, double overlap) {
  if (overlap <= 0.0) return 0.0;
  return 0.4 * HertzNormalStiffness(effective_youngs, effective_radius) * overlap * overlap *
         std::sqrt(overlap);
}

}  // namespace gyrocomp::core
