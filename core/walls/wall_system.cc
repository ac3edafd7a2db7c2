#include "gyrocomp/core/wall_system.h"

#include <stdexcept>

#include "gyrocomp/core/particles.h"

namespace gyrocomp::core {
namespace {

template <typename T>
void PutOptional(ByteWriter& out, const std::optional<T>& v) {
  out.Put<std::uint8_t>(v ? 1 : 0);
  if (v) out.Put(*v);
}
template <typename T>
std::optional<T> GetOptional(ByteReader& in) {
  if (in.Get<std::uint8_t>() == 0) return std::nullopt;
  return in.Get<T>();
}

void PutWall(ByteWriter& out, const Wall& w) {
  out.Put(w.kind);
  out.Put(w.material);
  out.Put(w.friction);
  out.Put(w.point);
  out.Put(w.normal);
  out.Put(w.velocity);
  PutOptional(out, w.servo);
  out.Put(w.center);
  out.Put(w.axis);
  out.Put(w.initial_axis);
  out.Put(w.radius);
  out.Put(w.angular_velocity);
  PutOptional(out, w.rotation);
  PutOptional(out, w.gyration);
  out.Put(w.load);
  out.Put(w.normal_load);
  out.Put(w.contact_stiffness);
  out.Put(w.contacts);
  out.Put(w.servo_integral);
}

Wall GetWall(ByteReader& in, bool with_integral) {
  Wall w;
  w.kind = in.Get<WallKind>();
  w.material = in.Get<int>();
  w.friction = in.Get<double>();
  w.point = in.Get<Vec3>();
  w.normal = in.Get<Vec3>();
  w.velocity = in.Get<Vec3>();
  w.servo = GetOptional<ServoControl>(in);
  w.center = in.Get<Vec3>();
  w.axis = in.Get<Vec3>();
  w.initial_axis = in.Get<Vec3>();
  w.radius = in.Get<double>();
  w.angular_velocity = in.Get<Vec3>();
  w.rotation = GetOptional<SteadyRotation>(in);
  w.gyration = GetOptional<Gyration>(in);
  w.load = in.Get<Vec3>();
  w.normal_load = in.Get<double>();
  w.contact_stiffness = in.Get<double>();
  w.contacts = in.Get<int>();
  if (with_integral) w.servo_integral = in.Get<double>();
  return w;
}

}  // namespace

std::size_t WallSystem::Add(const Wall& wall) {
  walls_.push_back(wall);
  return walls_.size() - 1;
}

void WallSystem::Initialize(const std::vector<Material>& materials, std::size_t particles,
                            std::size_t model_history_size,
                            const std::function<double(double)>& damping) {
  params_.assign(walls_.size(), {});
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Material& mw = materials.at(static_cast<std::size_t>(walls_[w].material));
    const bool rigid = walls_[w].rigid;
    for (const Material& ma : materials) {
      params_[w].push_back(
          {rigid ? EffectiveYoungsModulusOnRigid(ma) : EffectiveYoungsModulus(ma, mw),
           rigid ? EffectiveShearModulusOnRigid(ma) : EffectiveShearModulus(ma, mw),
           damping(PairRestitution(ma, mw)), walls_[w].friction});
    }
  }
  history_.assign(walls_.size(), std::vector<Vec3>(particles));
  model_history_size_ = model_history_size;
  model_history_.assign(walls_.size() * model_history_size, std::vector<Vec3>(particles));
}

bool WallSystem::any_friction() const {
  for (const Wall& w : walls_) {
    if (w.friction > 0.0) return true;
  }
  return false;
}

bool WallSystem::any_damping() const {
  for (const auto& wall : params_) {
    for (const auto& q : wall) {
      if (q.damping_factor > 0.0) return true;
    }
  }
  return false;
}

void WallSystem::ApplyOrder(const std::vector<std::size_t>& order) {
  for (auto& h : history_) core::ApplyOrder(h, order);
  for (auto& h : model_history_) core::ApplyOrder(h, order);
}

void WallSystem::SumLoads(const std::vector<std::vector<WallLoad>>& parts) {
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    wall.load = Vec3{};
    wall.normal_load = 0.0;
    wall.contact_stiffness = 0.0;
    wall.contacts = 0;
    for (const auto& part : parts) {
      wall.load += part[w].load;
      wall.normal_load += part[w].normal_load;
      wall.contact_stiffness += part[w].contact_stiffness;
      wall.contacts += part[w].contacts;
    }
  }
}

bool WallSystem::driven() const {
  for (const Wall& w : walls_) {
    if (w.servo || w.rotation || w.gyration || SquaredNorm(w.velocity) > 0.0) return true;
  }
  return false;
}

void WallSystem::ServoHalfKick(double time, double half_step) {
  for (Wall& w : walls_) core::ServoHalfKick(w, time, half_step);
}

void WallSystem::Move(double time, double dt) {
  for (Wall& w : walls_) {
    if (w.kind == WallKind::kPlane) {
      w.point += w.velocity * dt;
    } else {
      UpdateCylinderMotion(w, time);
    }
  }
}

void WallSystem::UpdateMotion(double time) {
  for (Wall& w : walls_) UpdateCylinderMotion(w, time);
}

void WallSystem::SaveState(ByteWriter& out) const {
  out.Put<std::uint64_t>(walls_.size());
  for (const Wall& w : walls_) PutWall(out, w);
  for (const auto& h : history_) out.PutVector(h);
  // Only where a contact model keeps history: a state without is as before.
  for (const auto& h : model_history_) out.PutVector(h);
}

void WallSystem::RestoreState(ByteReader& in, std::size_t particles, bool with_servo_integral) {
  const auto count = in.Get<std::uint64_t>();
  if (count != walls_.size()) throw std::runtime_error("engine state has another wall count");
  for (Wall& w : walls_) {
    // Rigidity is set up with the scene (its contact constants are), not state.
    const bool rigid = w.rigid;
    w = GetWall(in, with_servo_integral);
    w.rigid = rigid;
  }
  for (auto& h : history_) {
    h = in.GetVector<Vec3>();
    if (h.size() != particles) throw std::runtime_error("engine state has another particle count");
  }
  for (auto& h : model_history_) {
    h = in.GetVector<Vec3>();
    if (h.size() != particles) {
      throw std::runtime_error("engine state has another contact model history");
    }
  }
}

}  // namespace gyrocomp::core
