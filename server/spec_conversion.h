// Conversion between the API messages (gyrocomp.v1) and core's plain structs,
// done once at the edge so that core never sees protobuf.
#pragma once

#include <vector>

#include "gyrocomp/core/analysis/compaction_analysis.h"
#include "gyrocomp/core/free_scene.h"
#include "gyrocomp/core/gyratory_scene.h"
#include "gyrocomp/core/lubrication.h"
#include "gyrocomp/core/validation.h"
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

// The core spec of a GyratoryScene message, units converted at this edge
// (mm -> m, kPa -> Pa, cP -> Pa s, rpm -> rev/s, degrees -> rad, cut-offs
// x d). An unset `optional` field takes core's default; nothing is validated.
core::GyratorySpec FromProto(const v1::GyratoryScene& scene);

// How the GyratoryScene message names and scales core's fields, for
// core::ValidateGyratory: "tilt" (rad) is shown as "tilt_deg" (degrees),
// "pressure" (Pa) as "pressure_kpa", the cut-offs as multiples of the
// spec's mean diameter, and so on. Fields named alike in both need no entry.
core::FieldDisplays GyratoryFieldDisplays(const core::GyratorySpec& spec);

// The scene as its run uses it, in the API's units (Job.effective_spec):
// every scalar field of gyratory_proto_fields.h set (unset ones at core's
// defaults, the multiples of d resolved), wall_friction at the material's
// when unset, the material's every field. load_time stays unset when it is
// (the run takes tau_i / 4). What the scene sets is kept as written.
v1::GyratoryScene EffectiveGyratory(const v1::GyratoryScene& scene);
// The same, given FromProto(scene) already.
v1::GyratoryScene EffectiveGyratory(const v1::GyratoryScene& scene,
                                    const core::GyratorySpec& converted);

// Validates a GyratoryScene (FromProto, then core::ValidateGyratory with the
// displays above): every violation, named and valued as the JSON has it,
// e.g. "gyratory.pressure_kpa = 0: allowed >= 0.001 and <= 1e+06 kPa".
std::vector<core::Violation> ValidateGyratoryScene(const v1::GyratoryScene& scene);

// The result message. status is FAILED when a guard stopped the run,
// CANCELLED when the caller did, SUCCEEDED otherwise. `analysis` may be null
// (a failed run is not analysed): then the elastic correction, the fits and
// each sample's visco_plastic_solid_fraction are left unset.
// A finished stage, both ways (a remote worker reports its stages).
void ToProto(const core::StageReport& stage, v1::StageReport* out);
core::StageReport FromProto(const v1::StageReport& stage);

// One stage IV sample (also what the daemon stores and streams).
v1::CompactionSample ToProto(const core::CompactionSample& sample);

v1::GyratoryResult ToProto(const core::GyratoryResult& result,
                           const core::analysis::CompactionAnalysis* analysis);

}  // namespace gyrocomp::server
