// Blocks of work shared out among a team's members while they run. Each
// member takes its own contiguous group first, then goes on to the others':
// even members work upwards, odd ones downwards, so that two members meet
// in the middle and each mostly touches its own data. A member slowed down
// for any reason is helped instead of waited for. Which member does a block
// must not change the result: the caller gives each block its own output.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace gyrocomp::core {

class BlockClaims {
 public:
  // Before the team runs: all blocks unclaimed.
  void Reset(std::size_t blocks, int members) {
    if (blocks != blocks_ || !claimed_) {
      claimed_ = std::make_unique<std::atomic<std::uint8_t>[]>(blocks > 0 ? blocks : 1);
    }
    blocks_ = blocks;
    members_ = members < 1 ? 1 : members;
    for (std::size_t b = 0; b < blocks_; ++b) claimed_[b].store(0, std::memory_order_relaxed);
  }

  // Member `member`'s share of the blocks: work(b) for each block it claims.
  template <class Work>
  void ForEach(int member, Work&& work) {
    const auto m = static_cast<std::size_t>(member);
    const auto members = static_cast<std::size_t>(members_);
    const std::size_t first = blocks_ * m / members, last = blocks_ * (m + 1) / members;
    for (std::size_t t = 0; t < blocks_; ++t) {
      // Upwards from `first`, or downwards from `last - 1`, wrapping around.
      const std::size_t b =
          m % 2 == 0 ? (first + t) % blocks_ : (last + 2 * blocks_ - 1 - t) % blocks_;
      if (Claim(b)) work(b);
    }
  }

 private:
  bool Claim(std::size_t b) {
    return claimed_[b].load(std::memory_order_relaxed) == 0 &&
           claimed_[b].exchange(1, std::memory_order_relaxed) == 0;
  }

  std::size_t blocks_ = 0;
  int members_ = 1;
  std::unique_ptr<std::atomic<std::uint8_t>[]> claimed_;
};

}  // namespace gyrocomp::core
