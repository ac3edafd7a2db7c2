// The contact histories of a neighbour list's entries, one Vec3 per entry
// in each channel: channel 0 the tangential spring's displacement, then the
// contact models' (contact/contact_model.h). Each is seen by the row
// particle i and negated seen from its partner, so a pair that changes rows
// at a rebuild carries its histories over negated. The list owns the store;
// the force passes read and write the channels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

// A history seen from the pair's other particle: negated, a zero staying
// +0 (a split scene's ranks start zero histories at +0 whichever way the
// pair is seen, domain.h; no force depends on a zero's sign).
inline Vec3 Flipped(const Vec3& h) { return Vec3{} - h; }

class ContactHistories {
 public:
  // The channels, the tangential one included (at least one).
  void set_channels(std::size_t channels);
  std::size_t channels() const { return channels_.size(); }
  std::vector<Vec3>& channel(std::size_t c) { return channels_[c]; }
  const std::vector<Vec3>& channel(std::size_t c) const { return channels_[c]; }
  // `entries` zero entries in every channel.
  void Assign(std::size_t entries);
  // Whether every channel holds `entries` entries.
  bool Fits(std::size_t entries) const;
  // Entry k takes entry `from` of `old`, negated where the pair is seen
  // from the other particle now.
  void Carry(const ContactHistories& old, std::uint32_t from, std::uint32_t k, bool flipped);
  // The entries [begin, begin + order.size()) in the order `order` gives
  // (order[n]: the entry that goes to begin + n).
  void Reorder(std::uint32_t begin, const std::vector<std::uint32_t>& order);
  void Swap(ContactHistories& other) { channels_.swap(other.channels_); }

 private:
  std::vector<std::vector<Vec3>> channels_ = std::vector<std::vector<Vec3>>(1);
  std::vector<Vec3> scratch_;
};

}  // namespace gyrocomp::core
