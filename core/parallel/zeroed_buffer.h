// A zero-filled array whose untouched pages cost no memory (a large calloc
// maps fresh zero pages). The threaded force pass keeps one per block of
// rows, each indexed by every particle but written only near the block's
// own rows, and zeroes what it wrote after each pass. T must be trivial
// with all-zero bytes meaning zero; entries are aligned to alignof(T).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

template <typename T>
class ZeroedArray {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  // To n zero entries; the old entries are dropped unless n is unchanged.
  void Resize(std::size_t n) {
    if (n == size_ && raw_) return;
    // One entry more than asked, so that the first can start at T's
    // alignment (calloc promises only the fundamental alignment).
    raw_.reset(std::calloc((n > 0 ? n : 1) + 1, sizeof(T)));
    if (!raw_) throw std::bad_alloc();
    const auto at = reinterpret_cast<std::uintptr_t>(raw_.get());
    const std::uintptr_t aligned = (at + alignof(T) - 1) / alignof(T) * alignof(T);
    data_ = reinterpret_cast<T*>(aligned);
    size_ = n;
  }
  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  struct Free {
    void operator()(void* p) const { std::free(p); }
  };
  std::unique_ptr<void, Free> raw_;
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

using ZeroedBuffer = ZeroedArray<Vec3>;

}  // namespace gyrocomp::core
