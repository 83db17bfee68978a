#include "engine/model/lattice_stencil.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mpstopo {

LatticeStencil::LatticeStencil(double influence_radius) : influence_radius_(influence_radius) {
  if (!(influence_radius > 1.0) || !std::isfinite(influence_radius))
    throw std::invalid_argument("influence radius must be a finite number > 1 (in units of l0)");
  const int r = int(std::ceil(influence_radius));
  for (int dj = -r; dj <= r; ++dj)
    for (int di = -r; di <= r; ++di) {
      if (di == 0 && dj == 0) continue;
      const double dist = std::hypot(double(di), double(dj));
      const double w = influence_radius / dist - 1.0;
      // w(re) = 0 exactly: a bond of zero weight carries nothing and is not stored.
      if (w <= 1e-12) continue;
      offsets_.push_back({di, dj});
    }
  // Nearest bonds first, then by angle: a fixed order makes the sums in the kernels
  // reproducible and puts the strongest bonds in the first slots.
  std::stable_sort(offsets_.begin(), offsets_.end(), [](const LatticeOffset& a, const LatticeOffset& b) {
    const int ra = a.di * a.di + a.dj * a.dj, rb = b.di * b.di + b.dj * b.dj;
    if (ra != rb) return ra < rb;
    return std::atan2(double(a.dj), double(a.di)) < std::atan2(double(b.dj), double(b.di));
  });
  for (const auto& o : offsets_) {
    const double dist = std::hypot(double(o.di), double(o.dj));
    distance_.push_back(dist);
    weight_.push_back(influence_radius / dist - 1.0);
    n0_ += weight_.back();
    reach_ = std::max({reach_, std::abs(o.di), std::abs(o.dj)});
  }
  // Slots by offset on a (2 reach + 1)^2 table: the rigidity test looks slots up by offset for
  // every pair of bonds of every particle (a linear search was 4 % of a design's instructions).
  const int side = 2 * reach_ + 1;
  slot_table_.assign(std::size_t(side * side), -1);
  for (int k = 0; k < size(); ++k) {
    const LatticeOffset& o = offsets_[std::size_t(k)];
    slot_table_[std::size_t((o.dj + reach_) * side + (o.di + reach_))] = k;
  }
  for (int k = 0; k < size(); ++k)
    opposite_.push_back(slot_of(-offsets_[std::size_t(k)].di, -offsets_[std::size_t(k)].dj));
}

}  // namespace mpstopo
