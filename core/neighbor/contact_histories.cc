#include "gyrocomp/core/contact_histories.h"

#include <algorithm>

namespace gyrocomp::core {

void ContactHistories::set_channels(std::size_t channels) {
  const std::size_t entries = channels_.empty() ? 0 : channels_[0].size();
  channels_.assign(std::max<std::size_t>(channels, 1), std::vector<Vec3>(entries));
}

void ContactHistories::Assign(std::size_t entries) {
  for (auto& c : channels_) c.assign(entries, Vec3{});
}

bool ContactHistories::Fits(std::size_t entries) const {
  return std::all_of(channels_.begin(), channels_.end(),
                     [&](const std::vector<Vec3>& c) { return c.size() == entries; });
}

void ContactHistories::Carry(const ContactHistories& old, std::uint32_t from, std::uint32_t k,
                             bool flipped) {
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const Vec3& h = old.channels_[c][from];
    channels_[c][k] = flipped ? Flipped(h) : h;
  }
}

void ContactHistories::Reorder(std::uint32_t begin, const std::vector<std::uint32_t>& order) {
  for (auto& c : channels_) {
    scratch_.clear();
    for (const std::uint32_t k : order) scratch_.push_back(c[k]);
    std::copy(scratch_.begin(), scratch_.end(), c.begin() + begin);
  }
}

}  // namespace gyrocomp::core
