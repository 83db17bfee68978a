// The bond directions of the square lattice within the influence radius (docs/MODEL.md section 1).
//
// Weight (1): w(r) = re / r - 1 for 0 < r <= re, 0 beyond. w(re) = 0, so only offsets with
// |r| < re are bonds. For re = 2 l0 these are the 8 neighbours at l0 and sqrt(2) l0.
#pragma once

#include <vector>

namespace mpstopo {

struct LatticeOffset {
  int di = 0;
  int dj = 0;
};

class LatticeStencil {
 public:
  // influence_radius is re / l0; it must be > 1 so that the nearest neighbours bond.
  explicit LatticeStencil(double influence_radius);

  int size() const { return int(offsets_.size()); }
  const LatticeOffset& offset(int k) const { return offsets_[std::size_t(k)]; }
  // |r0| / l0 and w(|r0|) of slot k.
  double distance(int k) const { return distance_[std::size_t(k)]; }
  double weight(int k) const { return weight_[std::size_t(k)]; }
  // The slot pointing the other way: offset(opposite(k)) == -offset(k).
  int opposite(int k) const { return opposite_[std::size_t(k)]; }
  // n0 (2): the number density of a particle with every bond, sum of w.
  double n0() const { return n0_; }
  // The largest |di| or |dj| of any slot.
  int reach() const { return reach_; }
  double influence_radius() const { return influence_radius_; }
  // Slot of an offset, or -1 if that offset is not a bond.
  int slot_of(int di, int dj) const {
    if (di < -reach_ || di > reach_ || dj < -reach_ || dj > reach_) return -1;
    return slot_table_[std::size_t((dj + reach_) * (2 * reach_ + 1) + (di + reach_))];
  }

 private:
  double influence_radius_;
  std::vector<LatticeOffset> offsets_;
  std::vector<double> distance_, weight_;
  std::vector<int> opposite_;
  std::vector<int> slot_table_;  // [(dj + reach) (2 reach + 1) + di + reach]
  double n0_ = 0;
  int reach_ = 0;
};

}  // namespace mpstopo
