// Conversion between the API messages (gyrocomp.v1) and core's plain structs,
// done once at the edge so that core never sees protobuf (DESIGN.md).
#pragma once

#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/lubrication.h"
#include "gyrocomp/v1/result.pb.h"
#include "gyrocomp/v1/spec.pb.h"

namespace gyrocomp::server {

// The core spec of a FreeScene message. An unset `optional` field, or an
// unset message, takes core's default; nothing is validated here (that is
// core::ValidateFreeScene, which names fields as the JSON does).
core::FreeSceneSpec FromProto(const v1::FreeScene& scene);

// The result message; status is FAILED when a guard stopped the run and
// SUCCEEDED otherwise.
v1::FreeSceneResult ToProto(const core::FreeSceneResult& result);

// Mean diameter over the explicit particles and the random fill (radii
// uniform in [radius_min, radius_max]), weighted by count; 0 with no particles.
double MeanParticleDiameter(const v1::FreeScene& scene);

// Core's lubrication parameters, with the cut-offs that are unset defaulting
// to h_max = mean_diameter and h_min = 0.1 mean_diameter.
core::LubricationParams LubricationFromProto(const v1::Lubrication& lubrication,
                                             double mean_diameter);

}  // namespace gyrocomp::server
