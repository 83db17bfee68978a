// The bond directions of the square (2D) or cubic (3D) lattice within the influence radius
// (docs/MODEL.md section 1).
//
// Weight (1): w(r) = re / r - 1 for 0 < r <= re, 0 beyond. w(re) = 0, so only offsets with
// |r| < re are bonds. For re = 2 l0 these are the 8 neighbours at l0 and sqrt(2) l0 in 2D, and the
// 26 at l0, sqrt(2) l0 and sqrt(3) l0 in 3D.
#pragma once

#include <vector>

namespace mpstopo {

struct LatticeOffset {
  int di = 0;
  int dj = 0;
  int dk = 0;  // 0 in 2D
};

class LatticeStencil {
 public:
  // influence_radius is re / l0; it must be > 1 so that the nearest neighbours bond. dimension is
  // 2 or 3; the 2D stencil is the 3D one's dk = 0 plane, in the same slot order as before 3D.
  explicit LatticeStencil(double influence_radius, int dimension = 2);

  int dimension() const { return dimension_; }
  int size() const { return int(offsets_.size()); }
  const LatticeOffset& offset(int k) const { return offsets_[std::size_t(k)]; }
  // |r0| / l0 and w(|r0|) of slot k.
  double distance(int k) const { return distance_[std::size_t(k)]; }
  double weight(int k) const { return weight_[std::size_t(k)]; }
  // The slot pointing the other way: offset(opposite(k)) == -offset(k).
  int opposite(int k) const { return opposite_[std::size_t(k)]; }
  // n0 (2): the number density of a particle with every bond, sum of w.
  double n0() const { return n0_; }
  // The largest |di|, |dj| or |dk| of any slot.
  int reach() const { return reach_; }
  double influence_radius() const { return influence_radius_; }
  // Slot of an offset, or -1 if that offset is not a bond.
  int slot_of(int di, int dj, int dk = 0) const {
    if (di < -reach_ || di > reach_ || dj < -reach_ || dj > reach_ || dk < -reach_ || dk > reach_) return -1;
    const int side = 2 * reach_ + 1;
    return slot_table_[std::size_t(((dk + reach_) * side + (dj + reach_)) * side + (di + reach_))];
  }

 private:
  double influence_radius_;
  int dimension_;
  std::vector<LatticeOffset> offsets_;
  std::vector<double> distance_, weight_;
  std::vector<int> opposite_;
  std::vector<int> slot_table_;  // [((dk + reach) side + dj + reach) side + di + reach], side = 2 reach + 1
  double n0_ = 0;
  int reach_ = 0;
};

}  // namespace mpstopo
