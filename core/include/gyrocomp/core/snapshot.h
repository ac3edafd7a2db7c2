// A snapshot: every particle's state, the contact network and the walls at
// one instant, for pictures and for ParaView and OVITO (docs/snapshots.md).
// Taking one only reads the simulation: a run that takes snapshots gives the
// same bits as one that does not.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

class Simulation;

// A touching particle pair.
struct SnapshotContact {
  std::uint32_t first = 0;   // index into the snapshot's particles
  std::uint32_t second = 0;
  double normal_force = 0.0;  // elastic Hertz normal force k_n delta^(3/2), N
};

// A plane drawn as a disc.
struct SnapshotPlane {
  std::string name;     // "bottom_plate", "top_plate" (gyratory) or "plane[k]"
  Vec3 point;           // the disc's centre, on the plane
  Vec3 normal;          // unit, towards the particles
  double radius = 0.0;  // of the disc, m (covers the mold, or the particles)
};

// A cylinder drawn between two distances along its axis.
struct SnapshotCylinder {
  std::string name;  // "mold" (gyratory) or "cylinder[k]"
  Vec3 center;
  Vec3 axis;  // unit
  double radius = 0.0;
  double bottom = 0.0;  // drawn from center + bottom axis ...
  double top = 0.0;     // ... to center + top axis, m (the planes across it, else the particles)
};

struct Snapshot {
  int index = 0;        // 0, 1, ... in the order a run takes them
  std::string stage;    // "fill", "settle", "tilt", "load_and_gyrate" or "free_scene"
  double time = 0.0;    // s: t of stage IV (0 at loading) in stage IV, else the engine clock
  double scheduled_time = 0.0;  // the time asked for; `time` is the step's, within half a step
  double engine_time = 0.0;     // the engine clock, s
  std::int64_t step = 0;
  // Particles in id order.
  std::vector<std::int64_t> id;
  std::vector<double> radius;
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<Vec3> angular_velocity;
  std::vector<Vec3> force;  // total: contacts, walls, fluid and gravity, N
  std::vector<int> coordination;  // touching particles (walls not counted)
  std::vector<SnapshotContact> contacts;
  std::vector<SnapshotPlane> planes;
  std::vector<SnapshotCylinder> cylinders;
};

// The state of `sim` now. wall_names[w] names wall w (missing or empty:
// "plane[k]" or "cylinder[k]", k counting walls of that kind).
Snapshot CaptureSnapshot(const Simulation& sim, const std::vector<std::string>& wall_names = {});

// At most this many snapshots a run (a spec asking for more is refused).
inline constexpr int kMaxSnapshots = 1000;

// The times a run takes snapshots at: `times` and 0, interval, 2 interval,
// ... up to horizon (<= 0: unknown, then up to kMaxSnapshots of them),
// sorted, without repeats, at most kMaxSnapshots.
std::vector<double> SnapshotSchedule(const std::vector<double>& times, double interval,
                                     double horizon);

}  // namespace gyrocomp::core
