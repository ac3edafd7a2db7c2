#include "snapshot_proto.h"

namespace gyrocomp::server {
namespace {

void Put(const core::Vec3& v, v1::Vec3* out) {
  out->set_x(v.x);
  out->set_y(v.y);
  out->set_z(v.z);
}

void Append(const std::vector<core::Vec3>& values,
            google::protobuf::RepeatedField<float>* out) {
  out->Reserve(static_cast<int>(3 * values.size()));
  for (const core::Vec3& v : values) {
    out->Add(static_cast<float>(v.x));
    out->Add(static_cast<float>(v.y));
    out->Add(static_cast<float>(v.z));
  }
}

}  // namespace

v1::Snapshot ToProto(const core::Snapshot& s) {
  v1::Snapshot out;
  out.set_index(s.index);
  out.set_stage(s.stage);
  out.set_time(s.time);
  out.set_scheduled_time(s.scheduled_time);
  out.set_engine_time(s.engine_time);
  out.set_step(s.step);
  out.mutable_ids()->Add(s.id.begin(), s.id.end());
  out.mutable_radii()->Reserve(static_cast<int>(s.radius.size()));
  for (double r : s.radius) out.add_radii(static_cast<float>(r));
  Append(s.position, out.mutable_positions());
  Append(s.velocity, out.mutable_velocities());
  Append(s.angular_velocity, out.mutable_angular_velocities());
  Append(s.force, out.mutable_forces());
  for (int c : s.coordination) out.add_coordination(static_cast<std::uint32_t>(c));
  for (const core::SnapshotContact& c : s.contacts) {
    out.add_contact_first(c.first);
    out.add_contact_second(c.second);
    out.add_contact_normal_forces(static_cast<float>(c.normal_force));
  }
  for (const core::SnapshotPlane& p : s.planes) {
    v1::SnapshotPlane* plane = out.add_planes();
    plane->set_name(p.name);
    Put(p.point, plane->mutable_point());
    Put(p.normal, plane->mutable_normal());
    plane->set_radius(p.radius);
  }
  for (const core::SnapshotCylinder& c : s.cylinders) {
    v1::SnapshotCylinder* cylinder = out.add_cylinders();
    cylinder->set_name(c.name);
    Put(c.center, cylinder->mutable_center());
    Put(c.axis, cylinder->mutable_axis());
    cylinder->set_radius(c.radius);
    cylinder->set_bottom(c.bottom);
    cylinder->set_top(c.top);
  }
  return out;
}

}  // namespace gyrocomp::server
