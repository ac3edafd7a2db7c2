// --gradation "19:100,12.5:95,9.5:89,4.75:63,2.36:39" (sieve opening in mm
// : percent passing, largest first) and --gradation-cut 2.36mm: a sieve
// analysis as a lab writes it down, into gyratory.gradation (docs/spec.md).
#pragma once

#include <string_view>

#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::cli {

// The sieves of the --gradation text. Throws UsageError naming the flag and
// the offending entry; the ranges and order are the server's to check.
void ParseGradationSieves(std::string_view flag, std::string_view text, v1::Gradation* out);

}  // namespace gyrocomp::cli
