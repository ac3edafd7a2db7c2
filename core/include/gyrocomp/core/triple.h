// Three numbers of any type: a vector's x, y and z when the number is a
// double, a float or a register of lanes (the lane code's V3 is one).
#pragma once

namespace gyrocomp::core {

template <class N>
struct Triple {
  N x, y, z;
};

}  // namespace gyrocomp::core
