#include "engine/model/surface_correction.h"

#include <cmath>

#include "engine/model/force_evaluator.h"

namespace mpstopo {
namespace {

// N_i = sum w e (x) e. In 2D the z terms are sums of zeros and add exact zeros to along(), so a
// 2D factor is what it was before the cubic lattice.
struct Density {
  double xx = 0, xy = 0, yy = 0, xz = 0, yz = 0, zz = 0;
  int bonds = 0;
  double along(double ex, double ey, double ez) const {
    return ex * ex * xx + 2 * ex * ey * xy + ey * ey * yy +
           (ez * ez * zz + 2 * ex * ez * xz + 2 * ey * ez * yz);
  }
};

template <class Real>
void correct(const CorrectionRecipe& recipe, const LatticeStencil& stencil, std::size_t n,
             BondTable<Real>& bonds) {
  std::vector<Density> density(n);
  std::vector<double> ex(std::size_t(stencil.size())), ey(ex.size()), ez(ex.size());
  for (int k = 0; k < stencil.size(); ++k) {
    ex[std::size_t(k)] = stencil.offset(k).di / stencil.distance(k);
    ey[std::size_t(k)] = stencil.offset(k).dj / stencil.distance(k);
    ez[std::size_t(k)] = stencil.offset(k).dk / stencil.distance(k);
  }
  // Particle by particle in parallel: each sum is one particle's own, in slot order.
  for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p)
      for (int k = 0; k < stencil.size(); ++k) {
        if (!bonds.has(k, p)) continue;
        const double w = stencil.weight(k), x = ex[std::size_t(k)], y = ey[std::size_t(k)],
                     z = ez[std::size_t(k)];
        Density& d = density[p];
        d.xx += w * x * x;
        d.xy += w * x * y;
        d.yy += w * y * y;
        d.xz += w * x * z;
        d.yz += w * y * z;
        d.zz += w * z * z;
        ++d.bonds;
      }
  });
  const double bulk = stencil.n0() / stencil.dimension();
  // A particle with every bond is bulk by definition: its factor is exactly 1, so the bulk is
  // exactly the seed model rather than the seed model to rounding.
  const auto factor = [&](std::size_t p, double x, double y, double z) {
    return density[p].bonds == stencil.size() ? 1.0 : bulk / density[p].along(x, y, z);
  };
  for (int k = 0; k < stencil.size(); ++k)
    for_each_chunk(n, [&](std::size_t begin, std::size_t end) {
      for (std::size_t p = begin; p < end; ++p) {
        if (!bonds.has(k, p)) continue;
        const std::size_t q = std::size_t(bonds.at(k, p));
        double g = 1;
        if (recipe.pair_factor) {
          const double x = ex[std::size_t(k)], y = ey[std::size_t(k)], z = ez[std::size_t(k)];
          const double fp = factor(p, x, y, z), fq = factor(q, x, y, z);
          switch (recipe.mean) {
            case PairMean::arithmetic:
              g = 0.5 * (fp + fq);
              break;
            case PairMean::harmonic:
              g = 2 / (1 / fp + 1 / fq);
              break;
            case PairMean::geometric:
              g = std::sqrt(fp * fq);
              break;
          }
        }
        bonds.pair_factor[std::size_t(k) * bonds.stride + p] = float(g);
      }
    });
}

}  // namespace

template <class Real>
void apply_surface_correction(const CorrectionRecipe& recipe, const LatticeStencil& stencil,
                              Particles<Real, 2>& particles, BondTable<Real>& bonds) {
  correct(recipe, stencil, particles.size(), bonds);
}

template <class Real>
void apply_surface_correction(SurfaceCorrection correction, const LatticeStencil& stencil,
                              Particles<Real, 2>& particles, BondTable<Real>& bonds) {
  CorrectionRecipe recipe;
  if (correction == SurfaceCorrection::none) recipe.pair_factor = false;
  apply_surface_correction(recipe, stencil, particles, bonds);
}

template <class Real>
void apply_surface_correction(SurfaceCorrection correction, const LatticeStencil& stencil,
                              Particles<Real, 3>& particles, BondTable<Real>& bonds) {
  CorrectionRecipe recipe;
  if (correction == SurfaceCorrection::none) recipe.pair_factor = false;
  correct(recipe, stencil, particles.size(), bonds);
}

template void apply_surface_correction(const CorrectionRecipe&, const LatticeStencil&, Particles<float, 2>&,
                                       BondTable<float>&);
template void apply_surface_correction(const CorrectionRecipe&, const LatticeStencil&, Particles<double, 2>&,
                                       BondTable<double>&);
template void apply_surface_correction(SurfaceCorrection, const LatticeStencil&, Particles<float, 2>&,
                                       BondTable<float>&);
template void apply_surface_correction(SurfaceCorrection, const LatticeStencil&, Particles<double, 2>&,
                                       BondTable<double>&);
template void apply_surface_correction(SurfaceCorrection, const LatticeStencil&, Particles<float, 3>&,
                                       BondTable<float>&);
template void apply_surface_correction(SurfaceCorrection, const LatticeStencil&, Particles<double, 3>&,
                                       BondTable<double>&);

}  // namespace mpstopo
