#include "engine/model/lattice_stencil.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mpstopo {

namespace {

double length_of(const LatticeOffset& o) {
  // hypot of two for 2D, so that a 2D stencil's distances and weights are those it always had.
  return o.dk == 0 ? std::hypot(double(o.di), double(o.dj))
                   : std::sqrt(double(o.di * o.di + o.dj * o.dj + o.dk * o.dk));
}

}  // namespace

LatticeStencil::LatticeStencil(double influence_radius, int dimension)
    : influence_radius_(influence_radius), dimension_(dimension) {
  if (!(influence_radius > 1.0) || !std::isfinite(influence_radius))
    throw std::invalid_argument("influence radius must be a finite number > 1 (in units of l0)");
  if (dimension != 2 && dimension != 3) throw std::invalid_argument("a lattice has 2 or 3 dimensions");
  const int r = int(std::ceil(influence_radius));
  const int rk = dimension == 3 ? r : 0;
  for (int dk = -rk; dk <= rk; ++dk)
    for (int dj = -r; dj <= r; ++dj)
      for (int di = -r; di <= r; ++di) {
        if (di == 0 && dj == 0 && dk == 0) continue;
        const double w = influence_radius / length_of({di, dj, dk}) - 1.0;
        // w(re) = 0 exactly: a bond of zero weight carries nothing and is not stored.
        if (w <= 1e-12) continue;
        offsets_.push_back({di, dj, dk});
      }
  // Nearest bonds first, then by plane (dk), then by angle in the plane: a fixed order makes the
  // sums in the kernels reproducible and puts the strongest bonds in the first slots.
  std::stable_sort(offsets_.begin(), offsets_.end(), [](const LatticeOffset& a, const LatticeOffset& b) {
    const int ra = a.di * a.di + a.dj * a.dj + a.dk * a.dk, rb = b.di * b.di + b.dj * b.dj + b.dk * b.dk;
    if (ra != rb) return ra < rb;
    if (a.dk != b.dk) return a.dk < b.dk;
    return std::atan2(double(a.dj), double(a.di)) < std::atan2(double(b.dj), double(b.di));
  });
  for (const auto& o : offsets_) {
    const double dist = length_of(o);
    distance_.push_back(dist);
    weight_.push_back(influence_radius / dist - 1.0);
    n0_ += weight_.back();
    reach_ = std::max({reach_, std::abs(o.di), std::abs(o.dj), std::abs(o.dk)});
  }
  // Slots by offset on a (2 reach + 1)^d table: the rigidity test looks slots up by offset for
  // every pair of bonds of every particle (a linear search was 4 % of a design's instructions).
  const int side = 2 * reach_ + 1;
  slot_table_.assign(std::size_t(side * side * side), -1);
  for (int k = 0; k < size(); ++k) {
    const LatticeOffset& o = offsets_[std::size_t(k)];
    slot_table_[std::size_t(((o.dk + reach_) * side + (o.dj + reach_)) * side + (o.di + reach_))] = k;
  }
  for (int k = 0; k < size(); ++k) {
    const LatticeOffset& o = offsets_[std::size_t(k)];
    opposite_.push_back(slot_of(-o.di, -o.dj, -o.dk));
  }
}

}  // namespace mpstopo
