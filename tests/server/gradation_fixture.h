// A GyratoryScene with the 12.5 mm blend's gradation (docs/examples/
// superpave_12_5.json), for the conversion tests.
#pragma once

#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::server {

inline v1::Gradation Blend125(double cut_mm) {
  v1::Gradation g;
  for (const auto& [size, passing] :
       {std::pair{19.0, 100.0}, {12.5, 95.0}, {9.5, 89.0}, {4.75, 63.0}, {2.36, 39.0}}) {
    v1::Sieve* s = g.add_sieves();
    s->set_size_mm(size);
    s->set_percent_passing(passing);
  }
  g.set_cut_mm(cut_mm);
  return g;
}

inline v1::GyratoryScene WithGradation(v1::GyratoryScene scene, double cut_mm = 2.36) {
  *scene.mutable_gradation() = Blend125(cut_mm);
  return scene;
}

}  // namespace gyrocomp::server
