// A zero-filled array of vectors whose untouched pages cost no memory (a
// large calloc maps fresh zero pages). The threaded force pass keeps one per
// block of rows, each indexed by every particle but written only near the
// block's own rows, and zeroes what it wrote after each pass.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

class ZeroedBuffer {
 public:
  // To n zero entries; the old entries are dropped unless n is unchanged.
  void Resize(std::size_t n) {
    if (n == size_ && data_) return;
    data_.reset(static_cast<Vec3*>(std::calloc(n > 0 ? n : 1, sizeof(Vec3))));
    if (!data_) throw std::bad_alloc();
    size_ = n;
  }
  Vec3* data() { return data_.get(); }
  std::size_t size() const { return size_; }

 private:
  struct Free {
    void operator()(Vec3* p) const { std::free(p); }
  };
  std::unique_ptr<Vec3, Free> data_;
  std::size_t size_ = 0;
};

}  // namespace gyrocomp::core
