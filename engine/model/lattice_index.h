// A lattice cell, and the map (i, j) or (i, j, k) lattice cell -> particle index, as a dense grid
// over the bounding box of the cells in use. Building bonds, births and island checks look
// neighbours up here; a solve never does.
#pragma once

#include <cstdint>
#include <vector>

namespace mpstopo {

// A cell of the square or cubic lattice: (i, j) or (i, j, k), k = 0 on the square lattice.
struct LatticeCell {
  int i = 0, j = 0, k = 0;
  bool operator==(const LatticeCell&) const = default;
  // Row-major: by k, then j, then i (the order in which Body::fill places particles).
  bool operator<(const LatticeCell& o) const { return k != o.k ? k < o.k : j != o.j ? j < o.j : i < o.i; }
};

class LatticeIndex {
 public:
  // Indexes cells (i[p], j[p]) for p in [0, n); `margin` extra cells around the bounding box
  // let lookups of neighbours outside it answer -1 without a range check at the call site.
  void build(const std::int32_t* i, const std::int32_t* j, std::size_t n, int margin);
  // The same for cells (i[p], j[p], k[p]) of a cubic lattice.
  void build(const std::int32_t* i, const std::int32_t* j, const std::int32_t* k, std::size_t n, int margin);

  std::int32_t find(int i, int j) const {
    const long long ci = (long long)i - imin_, cj = (long long)j - jmin_;
    if (ci < 0 || cj < 0 || ci >= width_ || cj >= height_) return -1;
    return cells_[std::size_t(cj * width_ + ci)];
  }
  std::int32_t find(int i, int j, int k) const {
    const long long ci = (long long)i - imin_, cj = (long long)j - jmin_, ck = (long long)k - kmin_;
    if (ci < 0 || cj < 0 || ck < 0 || ci >= width_ || cj >= height_ || ck >= depth_) return -1;
    return cells_[std::size_t((ck * height_ + cj) * width_ + ci)];
  }

 private:
  int imin_ = 0, jmin_ = 0, kmin_ = 0;
  long long width_ = 0, height_ = 0, depth_ = 1;
  std::vector<std::int32_t> cells_;
};

}  // namespace mpstopo
