#include "gyrocomp/core/neighbor_list.h"

#include "gyrocomp/core/cell_grid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace gyrocomp::core {
long CellGrid::CellOf(const Vec3& x) const {
  auto clamp_index = [](double v, long n) {
    long k = static_cast<long>(v);
    return k < 0 ? 0 : (k >= n ? n - 1 : k);
  };
  const long ix = clamp_index((x.x - origin.x) / cell, dims[0]);
  const long iy = clamp_index((x.y - origin.y) / cell, dims[1]);
  const long iz = clamp_index((x.z - origin.z) / cell, dims[2]);
  return (iz * dims[1] + iy) * dims[0] + ix;
}

Box BoundsOf(const std::vector<Vec3>& positions) {
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
          std::numeric_limits<double>::max()};
  Vec3 hi = -lo;
  for (const Vec3& x : positions) {
    lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
    hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
  }
  return {lo, hi};
}

CellGrid MakeCellGrid(const Box& box, std::size_t particles, double min_cell) {
  const Vec3& lo = box.lo;
  const Vec3& hi = box.hi;
  CellGrid g;
  g.origin = lo;
  g.cell = min_cell;
  const double max_cells = std::max<double>(64.0, 2.0 * static_cast<double>(particles));
  for (;;) {
    double total = 1.0;
    for (int d = 0; d < 3; ++d) {
      const double extent = d == 0 ? hi.x - lo.x : (d == 1 ? hi.y - lo.y : hi.z - lo.z);
      g.dims[d] = std::max(1L, static_cast<long>(std::floor(extent / g.cell)) + 1);
      total *= static_cast<double>(g.dims[d]);
    }
    if (total <= max_cells) break;
    g.cell *= 1.25;
  }
  return g;
}

NeighborList::NeighborList(double skin, double extra_range)
    : skin_(skin), extra_range_(extra_range) {}

double NeighborList::MinCell(double max_radius) const {
  return 2.0 * max_radius + extra_range_ + skin_;
}

std::vector<std::size_t> NeighborList::Build(Particles& p) {
  double max_radius = 0.0;
  for (double r : p.radius) max_radius = std::max(max_radius, r);
  return Build(p, MakeCellGrid(BoundsOf(p.position), p.size(), MinCell(max_radius)), true);
}

std::vector<std::size_t> NeighborList::Build(Particles& p, const CellGrid& grid, bool carry) {
  const std::size_t n = p.size();

  // Counting sort by cell; stable, so the order is reproducible.
  std::vector<long> cell_of(n);
  std::vector<std::size_t> cell_start(static_cast<std::size_t>(grid.count()) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_of[i] = grid.CellOf(p.position[i]);
    ++cell_start[static_cast<std::size_t>(cell_of[i]) + 1];
  }
  for (std::size_t c = 1; c < cell_start.size(); ++c) cell_start[c] += cell_start[c - 1];
  std::vector<std::size_t> order(n);
  {
    std::vector<std::size_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[static_cast<std::size_t>(cell_of[i])]++] = i;
  }
  p.Reorder(order);
  ApplyOrder(cell_of, order);

  // The old list is in old indices; keep it to carry histories over.
  std::vector<std::uint32_t> old_offsets;
  std::vector<std::uint32_t> old_partners;
  ContactHistories old_histories;
  old_offsets.swap(offsets_);
  old_partners.swap(partners_);
  old_histories.Swap(histories_);
  histories_.set_channels(old_histories.channels());
  const bool has_old = carry && old_offsets.size() == n + 1;
  constexpr std::uint32_t kNone = ~std::uint32_t{0};
  auto find_old = [&](std::size_t oi, std::size_t oj) {
    for (std::uint32_t k = old_offsets[oi]; k < old_offsets[oi + 1]; ++k) {
      if (old_partners[k] == oj) return k;
    }
    return kNone;
  };

  offsets_.assign(n + 1, 0);
  partners_.clear();
  partners_.reserve(n * 8);
  const long nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  for (std::size_t i = 0; i < n; ++i) {
    const long c = cell_of[i];
    const long cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
    const Vec3 xi = p.position[i];
    const double reach_i = p.radius[i] + extra_range_ + skin_;
    auto consider = [&](std::size_t j) {
      const double reach = reach_i + p.radius[j];
      if (SquaredNorm(xi - p.position[j]) < reach * reach) {
        partners_.push_back(static_cast<std::uint32_t>(j));
      }
    };
    // Own cell: the later particles only (half list).
    const auto own = static_cast<std::size_t>(c);
    for (std::size_t j = i + 1; j < cell_start[own + 1]; ++j) consider(j);
    // The 13 forward neighbour cells.
    for (long dz = 0; dz <= 1; ++dz) {
      for (long dy = (dz == 0 ? 0 : -1); dy <= 1; ++dy) {
        for (long dx = (dz == 0 && dy == 0 ? 1 : -1); dx <= 1; ++dx) {
          const long x = cx + dx, y = cy + dy, z = cz + dz;
          if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) continue;
          const auto cell = static_cast<std::size_t>((z * ny + y) * nx + x);
          for (std::size_t j = cell_start[cell]; j < cell_start[cell + 1]; ++j) consider(j);
        }
      }
    }
    offsets_[i + 1] = static_cast<std::uint32_t>(partners_.size());
  }
  PartitionRows(p.position, p.radius);

  // Carry the tangential history: a pair may have been stored in either
  // particle's row before; seen from the other particle it changes sign.
  // The contact models' histories (set_extra_history) go the same way.
  histories_.Assign(partners_.size());
  if (has_old) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
        const std::size_t oi = order[i];
        const std::size_t oj = order[partners_[k]];
        bool flipped = false;
        std::uint32_t old = find_old(oi, oj);
        if (old == kNone) {
          old = find_old(oj, oi);
          flipped = true;
        }
        if (old != kNone) histories_.Carry(old_histories, old, k, flipped);
      }
    }
  }

  reference_positions_ = p.position;
  ++builds_;
  return order;
}

void NeighborList::PartitionRows(const std::vector<Vec3>& x, const std::vector<double>& radius) {
  sure_begin_.clear();
  if (extra_range_ <= 0.0 || offsets_.empty()) return;
  // A hundredth of a skin more, so that rounding cannot matter.
  const double margin = 1.01 * skin_;
  const double low = margin, high = extra_range_ - margin;
  // The histories move with the partners (where the list has them).
  const bool with_history = histories_.Fits(partners_.size());
  const std::size_t n = offsets_.size() - 1;
  sure_begin_.resize(n);
  std::vector<std::uint32_t> order, sure, row;
  for (std::size_t i = 0; i < n; ++i) {
    order.clear();
    sure.clear();
    for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
      const std::uint32_t j = partners_[k];
      const double gap = Norm(x[i] - x[j]) - radius[i] - radius[j];
      (gap > low && gap < high ? sure : order).push_back(k);
    }
    sure_begin_[i] = offsets_[i] + static_cast<std::uint32_t>(order.size());
    order.insert(order.end(), sure.begin(), sure.end());
    row.clear();
    for (const std::uint32_t k : order) row.push_back(partners_[k]);
    std::copy(row.begin(), row.end(), partners_.begin() + offsets_[i]);
    if (with_history) histories_.Reorder(offsets_[i], order);
  }
}

void NeighborList::Assign(std::vector<std::uint32_t> offsets, std::vector<std::uint32_t> partners,
                          std::vector<std::vector<Vec3>> histories,
                          std::vector<Vec3> reference_positions, std::uint64_t builds,
                          const std::vector<double>& radius) {
  offsets_ = std::move(offsets);
  partners_ = std::move(partners);
  histories_.set_channels(histories.size());
  for (std::size_t c = 0; c < histories.size(); ++c) histories_.channel(c) = std::move(histories[c]);
  reference_positions_ = std::move(reference_positions);
  builds_ = builds;
  PartitionRows(reference_positions_, radius);
}

void NeighborList::KeepPairsReaching(std::size_t begin, std::size_t end) {
  // In place: the entries kept keep their order, and each row's sure pairs
  // stay at its end.
  const std::size_t n = offsets_.size() - 1;
  const bool sure = !sure_begin_.empty();
  std::uint32_t to = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool row_inside = i >= begin && i < end;
    const std::uint32_t from = offsets_[i], last = offsets_[i + 1];
    offsets_[i] = to;
    for (std::uint32_t k = from; k < last; ++k) {
      if (sure && k == sure_begin_[i]) sure_begin_[i] = to;
      const std::size_t j = partners_[k];
      if (!row_inside && (j < begin || j >= end)) continue;
      partners_[to] = partners_[k];
      for (std::size_t c = 0; c < histories_.channels(); ++c) {
        histories_.channel(c)[to] = histories_.channel(c)[k];
      }
      ++to;
    }
    if (sure && sure_begin_[i] == last) sure_begin_[i] = to;
  }
  offsets_[n] = to;
  partners_.resize(to);
  for (std::size_t c = 0; c < histories_.channels(); ++c) histories_.channel(c).resize(to);
}

void NeighborList::AdoptHistory(const NeighborList& other) {
  offsets_ = other.offsets_;
  partners_ = other.partners_;
  histories_ = other.histories_;
  sure_begin_.clear();
}

bool NeighborList::NeedsRebuild(const Particles& p) const {
  return CountChanged(p) || MovedBeyondHalfSkin(p, 0, p.size());
}

bool NeighborList::CountChanged(const Particles& p) const {
  return reference_positions_.size() != p.size();
}

bool NeighborList::MovedBeyondHalfSkin(const Particles& p, std::size_t begin,
                                       std::size_t end) const {
  const double limit2 = 0.25 * skin_ * skin_;
  for (std::size_t i = begin; i < end; ++i) {
    if (SquaredNorm(p.position[i] - reference_positions_[i]) > limit2) return true;
  }
  return false;
}

Vec3 NeighborList::HistoryOf(std::size_t i, std::size_t j) const {
  return HistoryOf(histories_.channel(0), i, j);
}

Vec3 NeighborList::ExtraHistoryOf(std::size_t channel, std::size_t i, std::size_t j) const {
  return HistoryOf(histories_.channel(1 + channel), i, j);
}

Vec3 NeighborList::HistoryOf(const std::vector<Vec3>& history, std::size_t i,
                             std::size_t j) const {
  if (history.size() != partners_.size()) return {};
  for (std::uint32_t k = offsets_[i]; k < offsets_[i + 1]; ++k) {
    if (partners_[k] == j) return history[k];
  }
  for (std::uint32_t k = offsets_[j]; k < offsets_[j + 1]; ++k) {
    if (partners_[k] == i) return -history[k];
  }
  return {};
}

void NeighborList::set_extra_history(std::size_t channels) {
  histories_.set_channels(1 + channels);
  histories_.Assign(partners_.size());
}

}  // namespace gyrocomp::core
