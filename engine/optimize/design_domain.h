// The design domain of an optimisation (docs/MODEL.md section 4): every lattice cell of the scene's
// domain and its role. Supports, loaded particles and frozen boxes are never removed; the other
// cells may be emptied and refilled. The design is the set of cells that hold a particle now.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/box.h"

namespace mpstopo {

enum class CellRole : std::uint8_t { outside, design, support, fixed_material };

struct LatticeCell {
  int i = 0, j = 0;
  bool operator==(const LatticeCell&) const = default;
  bool operator<(const LatticeCell& o) const { return j != o.j ? j < o.j : i < o.i; }  // row-major
};

class DesignDomain {
 public:
  // From the full body (every domain cell filled, supports and loads applied) and the frozen
  // boxes: supports get role `support`, loaded and frozen particles `fixed_material`.
  template <class Real>
  DesignDomain(const Body<Real>& full, const Region& frozen);

  CellRole role(int i, int j) const {
    const long long ci = (long long)i - imin_, cj = (long long)j - jmin_;
    if (ci < 0 || cj < 0 || ci >= width_ || cj >= height_) return CellRole::outside;
    return roles_[std::size_t(cj * width_ + ci)];
  }
  // The bounding box of the domain's cells, inclusive.
  int imin() const { return imin_; }
  int jmin() const { return jmin_; }
  int imax() const { return int(imin_ + width_ - 1); }
  int jmax() const { return int(jmin_ + height_ - 1); }
  // Cells that count in the mass ratio: every domain cell but the supports, which stand for the
  // ground the structure is attached to.
  std::size_t structural_cells() const { return structural_; }
  // Whether the particle of a cell may be removed, and one may be born there.
  bool removable(int i, int j) const { return role(i, j) == CellRole::design; }
  // Flags every particle of role fixed_material (loaded, or in a frozen box) `frozen`, so that
  // the body itself tells which of its particles the optimiser keeps.
  template <class Real>
  void mark_frozen(Body<Real>& body) const;

 private:
  int imin_ = 0, jmin_ = 0;
  long long width_ = 0, height_ = 0;
  std::vector<CellRole> roles_;
  std::size_t structural_ = 0;
};

}  // namespace mpstopo
