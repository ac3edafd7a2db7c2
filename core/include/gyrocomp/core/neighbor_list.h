// Cell list + Verlet list with a skin, stored as a half list in CSR form
// (each pair once; Newton's third law in the force loop). Building sorts the
// particles by cell for locality and carries the tangential contact history
// of every pair across the rebuild. With an extra (lubrication) range each
// row's pairs that cannot touch or leave the range before the next build
// come last, so that a force pass can skip their range tests.
#pragma once

#include <cstdint>
#include <vector>

#include "gyrocomp/core/byte_stream.h"
#include "gyrocomp/core/cell_grid.h"
#include "gyrocomp/core/contact_histories.h"
#include "gyrocomp/core/particles.h"
#include "gyrocomp/core/vec3.h"

namespace gyrocomp::core {

class NeighborList {
 public:
  // skin: extra range beyond the interaction range, m;
  // extra_range: interaction range beyond contact (lubrication h_max), m.
  NeighborList(double skin, double extra_range);

  // Sorts the particles by cell (returns the order applied: new[i] = old[order[i]]),
  // rebuilds the pairs and carries the history over.
  std::vector<std::size_t> Build(Particles& particles);
  // The same on a given grid (a split scene's global one, domain.h); without
  // `carry` the histories start at zero (the caller imports them).
  std::vector<std::size_t> Build(Particles& particles, const CellGrid& grid, bool carry);
  // The narrowest cell for particles up to `max_radius`: the interaction
  // range with the skin.
  double MinCell(double max_radius) const;

  // True once some particle moved more than half the skin since the build.
  bool NeedsRebuild(const Particles& particles) const;
  // The same test split for a thread team: the particle count differs from
  // the build's, or a particle in [begin, end) moved more than half the skin.
  bool CountChanged(const Particles& particles) const;
  bool MovedBeyondHalfSkin(const Particles& particles, std::size_t begin, std::size_t end) const;

  std::size_t pair_count() const { return partners_.size(); }
  std::uint64_t build_count() const { return builds_; }
  double skin() const { return skin_; }
  double extra_range() const { return extra_range_; }

  // Row i holds the partners j of i: partners()[offsets()[i] .. offsets()[i+1]).
  const std::vector<std::uint32_t>& offsets() const { return offsets_; }
  const std::vector<std::uint32_t>& partners() const { return partners_; }
  // With an extra range, each row ends with its sure pairs, from
  // sure_begin()[i] on: those whose gap at the build lay more than a skin
  // inside (0, extra_range). Until the next build no particle moves more
  // than half a skin, so these pairs stay apart and within the extra range,
  // and a force pass need not test them. Empty without an extra range (or
  // between AdoptHistory and the next Build): no row has sure pairs.
  const std::vector<std::uint32_t>& sure_begin() const { return sure_begin_; }
  // The contact histories of the entries (contact_histories.h), and the
  // tangential displacement of each pair as seen by the row particle i.
  const ContactHistories& histories() const { return histories_; }
  std::vector<Vec3>& history() { return histories_.channel(0); }
  const std::vector<Vec3>& history() const { return histories_.channel(0); }
  // The contact models' histories (core/contact/contact_model.h): `channels`
  // more arrays of one Vec3 per entry, zero at first, carried across builds
  // like the tangential one (and negated, seen from the other particle).
  // Set before the first build; the state saves them.
  void set_extra_history(std::size_t channels);
  std::size_t extra_history_channels() const { return histories_.channels() - 1; }
  std::vector<Vec3>& extra_history(std::size_t channel) { return histories_.channel(1 + channel); }
  const std::vector<Vec3>& extra_history(std::size_t channel) const {
    return histories_.channel(1 + channel);
  }
  // The particles' positions at the build (the rebuild test's reference).
  const std::vector<Vec3>& reference_positions() const { return reference_positions_; }

  void SaveState(ByteWriter& out) const;
  // The particles' radii (in the list's order) to find the sure pairs again.
  void RestoreState(ByteReader& in, const std::vector<double>& radius);

  // Takes the rows, their histories (every channel, tangential first), the
  // reference positions and the build count as given: the list a split
  // scene's ranks hold (domain.h), or the whole list gathered from them.
  // The rows' sure pairs are found again from the radii.
  void Assign(std::vector<std::uint32_t> offsets, std::vector<std::uint32_t> partners,
              std::vector<std::vector<Vec3>> histories, std::vector<Vec3> reference_positions,
              std::uint64_t builds, const std::vector<double>& radius);

  // Keeps only the pairs with a particle in [begin, end), in their order
  // (a split scene's rank: the pairs among its ghosts act on ghosts alone).
  void KeepPairsReaching(std::size_t begin, std::size_t end);

  // Takes over another list's pairs and histories (same particles), so that a
  // list with a new range carries the contacts over at its first Build.
  void AdoptHistory(const NeighborList& other);

  // The history of pair (i, j) as seen by i, or zero if not listed or not touching.
  Vec3 HistoryOf(std::size_t i, std::size_t j) const;
  // The same of a contact model's history.
  Vec3 ExtraHistoryOf(std::size_t channel, std::size_t i, std::size_t j) const;

 private:
  // Moves each row's sure pairs (judged at positions x) to its end, in
  // their order, with their histories where the list has them.
  void PartitionRows(const std::vector<Vec3>& x, const std::vector<double>& radius);
  Vec3 HistoryOf(const std::vector<Vec3>& history, std::size_t i, std::size_t j) const;

  double skin_;
  double extra_range_;
  std::uint64_t builds_ = 0;
  std::vector<std::uint32_t> offsets_;
  std::vector<std::uint32_t> partners_;
  std::vector<std::uint32_t> sure_begin_;
  ContactHistories histories_;
  std::vector<Vec3> reference_positions_;
};

}  // namespace gyrocomp::core
