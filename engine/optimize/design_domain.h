// The design domain of an optimisation (docs/MODEL.md section 4): every lattice cell of the scene's
// domain and its role. Supports, loaded particles and frozen boxes are never removed; the other
// cells may be emptied and refilled. The design is the set of cells that hold a particle now.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/model/body.h"
#include "engine/model/box.h"
#include "engine/model/lattice_index.h"

namespace mpstopo {

enum class CellRole : std::uint8_t { outside, design, support, fixed_material };

class DesignDomain {
 public:
  // From the full body (every domain cell filled, supports and loads applied) and the frozen
  // boxes: supports get role `support`, loaded and frozen particles `fixed_material`.
  template <class Real>
  DesignDomain(const Body<Real, 2>& full, const Region& frozen);
  // The same on the cubic lattice, the frozen material given as boxes.
  template <class Real>
  DesignDomain(const Body<Real, 3>& full, const std::vector<Box<3>>& frozen);

  CellRole role(int i, int j, int k = 0) const {
    const long long ci = (long long)i - imin_, cj = (long long)j - jmin_, ck = (long long)k - kmin_;
    if (ci < 0 || cj < 0 || ck < 0 || ci >= width_ || cj >= height_ || ck >= depth_) return CellRole::outside;
    return roles_[std::size_t((ck * height_ + cj) * width_ + ci)];
  }
  CellRole role(const LatticeCell& c) const { return role(c.i, c.j, c.k); }
  // The bounding box of the domain's cells, inclusive (kmin = kmax = 0 on the square lattice).
  int imin() const { return imin_; }
  int jmin() const { return jmin_; }
  int kmin() const { return kmin_; }
  int imax() const { return int(imin_ + width_ - 1); }
  int jmax() const { return int(jmin_ + height_ - 1); }
  int kmax() const { return int(kmin_ + depth_ - 1); }
  int dimension() const { return dimension_; }
  // Cells that count in the mass ratio: every domain cell but the supports, which stand for the
  // ground the structure is attached to.
  std::size_t structural_cells() const { return structural_; }
  // Whether the particle of a cell may be removed, and one may be born there.
  bool removable(int i, int j, int k = 0) const { return role(i, j, k) == CellRole::design; }
  bool removable(const LatticeCell& c) const { return role(c) == CellRole::design; }
  // Flags every particle of role fixed_material (loaded, or in a frozen box) `frozen`, so that
  // the body itself tells which of its particles the optimiser keeps. B: a Body of either lattice.
  template <class B>
  void mark_frozen(B& body) const;

 private:
  // The bounding box and roles of the full body's cells; `frozen(q)` says whether particle q is in
  // frozen material.
  template <class B, class Frozen>
  void assign(const B& full, const Frozen& frozen);

  int imin_ = 0, jmin_ = 0, kmin_ = 0;
  long long width_ = 0, height_ = 0, depth_ = 1;
  int dimension_ = 2;
  std::vector<CellRole> roles_;
  std::size_t structural_ = 0;
};

// A field over the cells of the domain's bounding box (depth 1 on the square lattice).
struct CellField {
  int imin = 0, jmin = 0, kmin = 0, width = 0, height = 0, depth = 1;
  std::vector<double> value;  // [((k - kmin) height + (j - jmin)) width + (i - imin)]
  double at(int i, int j, int k = 0) const {
    const long long ci = (long long)i - imin, cj = (long long)j - jmin, ck = (long long)k - kmin;
    if (ci < 0 || cj < 0 || ck < 0 || ci >= width || cj >= height || ck >= depth) return 0;
    return value[std::size_t((ck * height + cj) * width + ci)];
  }
  double at(const LatticeCell& c) const { return at(c.i, c.j, c.k); }
  std::size_t cells() const { return std::size_t(width) * std::size_t(height) * std::size_t(depth); }
};

}  // namespace mpstopo
