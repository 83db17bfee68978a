#include "engine/model/lattice_index.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace mpstopo {

void LatticeIndex::build(const std::int32_t* i, const std::int32_t* j, std::size_t n, int margin) {
  build(i, j, nullptr, n, margin);
}

void LatticeIndex::build(const std::int32_t* i, const std::int32_t* j, const std::int32_t* k, std::size_t n,
                         int margin) {
  cells_.clear();
  width_ = height_ = 0;
  depth_ = 1;
  kmin_ = 0;
  if (n == 0) return;
  int imax = std::numeric_limits<int>::min(), jmax = imax, kmax = imax;
  imin_ = jmin_ = kmin_ = std::numeric_limits<int>::max();
  for (std::size_t p = 0; p < n; ++p) {
    imin_ = std::min(imin_, i[p]);
    jmin_ = std::min(jmin_, j[p]);
    imax = std::max(imax, i[p]);
    jmax = std::max(jmax, j[p]);
    if (k) kmin_ = std::min(kmin_, k[p]), kmax = std::max(kmax, k[p]);
  }
  imin_ -= margin;
  jmin_ -= margin;
  width_ = (long long)imax + margin - imin_ + 1;
  height_ = (long long)jmax + margin - jmin_ + 1;
  if (k) {
    kmin_ -= margin;
    depth_ = (long long)kmax + margin - kmin_ + 1;
  } else {
    kmin_ = 0;
  }
  if (width_ * height_ * depth_ > (long long)1 << 32)
    throw std::length_error("lattice bounding box too large to index");
  cells_.assign(std::size_t(width_ * height_ * depth_), -1);
  for (std::size_t p = 0; p < n; ++p) {
    const long long ck = k ? k[p] - kmin_ : 0;
    auto& cell = cells_[std::size_t((ck * height_ + (j[p] - jmin_)) * width_ + (i[p] - imin_))];
    if (cell != -1) throw std::logic_error("two particles in one lattice cell");
    cell = std::int32_t(p);
  }
}

}  // namespace mpstopo
