#include "tools/reference/simp_3d.h"

#include <tbb/parallel_for.h>

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/solve/cholmod_factorise.h"
#include "tools/reference/optimality_criteria.h"

namespace mpstopo::reference {
namespace {

using Matrix24 = Eigen::Matrix<double, 24, 24>;

// Stiffness of a unit cube trilinear brick, unit modulus, 2 x 2 x 2 Gauss points. Local corner a
// at (a & 1, (a >> 1) & 1, (a >> 2) & 1), dofs 3a, 3a + 1, 3a + 2 (x, y, z).
Matrix24 element_stiffness(double nu) {
  const double lambda = nu / ((1 + nu) * (1 - 2 * nu)), mu = 0.5 / (1 + nu);
  Eigen::Matrix<double, 6, 6> d = Eigen::Matrix<double, 6, 6>::Zero();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) d(a, b) = lambda;
    d(a, a) = lambda + 2 * mu;
    d(3 + a, 3 + a) = mu;
  }
  const double g = 0.5 / std::sqrt(3.0);
  Matrix24 k = Matrix24::Zero();
  for (const double gx : {0.5 - g, 0.5 + g})
    for (const double gy : {0.5 - g, 0.5 + g})
      for (const double gz : {0.5 - g, 0.5 + g}) {
        // Strains xx, yy, zz, xy, yz, zx (engineering shear).
        Eigen::Matrix<double, 6, 24> b = Eigen::Matrix<double, 6, 24>::Zero();
        for (int a = 0; a < 8; ++a) {
          const int ax = a & 1, ay = (a >> 1) & 1, az = (a >> 2) & 1;
          const double nx = ax ? gx : 1 - gx, ny = ay ? gy : 1 - gy, nz = az ? gz : 1 - gz;
          const double dx = (ax ? 1 : -1) * ny * nz, dy = (ay ? 1 : -1) * nx * nz,
                       dz = (az ? 1 : -1) * nx * ny;
          b(0, 3 * a) = dx, b(1, 3 * a + 1) = dy, b(2, 3 * a + 2) = dz;
          b(3, 3 * a) = dy, b(3, 3 * a + 1) = dx;
          b(4, 3 * a + 1) = dz, b(4, 3 * a + 2) = dy;
          b(5, 3 * a) = dz, b(5, 3 * a + 2) = dx;
        }
        k += 0.125 * b.transpose() * d * b;  // weight 1/8 each on the unit cube
      }
  return k;
}

struct Mesh {
  int nx, ny, nz;
  int node(int i, int j, int k) const { return (k * (ny + 1) + j) * (nx + 1) + i; }
  std::size_t elements() const { return std::size_t(nx) * std::size_t(ny) * std::size_t(nz); }
  std::array<int, 24> dofs(int ex, int ey, int ez) const {
    std::array<int, 24> d;
    for (int a = 0; a < 8; ++a) {
      const int n = node(ex + (a & 1), ey + ((a >> 1) & 1), ez + ((a >> 2) & 1));
      for (int c = 0; c < 3; ++c) d[std::size_t(3 * a + c)] = 3 * n + c;
    }
    return d;
  }
};

// Solves K(E) u = f with the clamped dofs eliminated; returns u (all dofs) and F.u.
std::pair<Eigen::VectorXd, double> solve(const SimpProblem3& pr, const Matrix24& ke,
                                         const std::vector<double>& modulus) {
  const Mesh mesh{pr.nx, pr.ny, pr.nz};
  const int dofs = 3 * (pr.nx + 1) * (pr.ny + 1) * (pr.nz + 1);
  std::vector<int> eq(std::size_t(dofs), 0);
  for (const auto& n : pr.clamped_nodes)
    for (int c = 0; c < 3; ++c) eq[std::size_t(3 * mesh.node(n[0], n[1], n[2]) + c)] = -1;
  int free = 0;
  for (int& e : eq) e = e < 0 ? -1 : free++;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(mesh.elements() * 24 * 24);
  for (int ez = 0; ez < pr.nz; ++ez)
    for (int ey = 0; ey < pr.ny; ++ey)
      for (int ex = 0; ex < pr.nx; ++ex) {
        const auto d = mesh.dofs(ex, ey, ez);
        const double e = modulus[std::size_t((ez * pr.ny + ey) * pr.nx + ex)];
        for (int a = 0; a < 24; ++a)
          for (int b = 0; b < 24; ++b) {
            const int ra = eq[std::size_t(d[std::size_t(a)])], cb = eq[std::size_t(d[std::size_t(b)])];
            if (ra >= 0 && cb >= 0) t.emplace_back(ra, cb, e * ke(a, b));
          }
      }
  Eigen::SparseMatrix<double> k(free, free);
  k.setFromTriplets(t.begin(), t.end());
  t = {};
  Eigen::VectorXd f = Eigen::VectorXd::Zero(free);
  for (const auto& [n, force] : pr.point_loads)
    for (int c = 0; c < 3; ++c)
      if (const int e = eq[std::size_t(3 * mesh.node(n[0], n[1], n[2]) + c)]; e >= 0)
        f[e] += force[std::size_t(c)];
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt;
  if (!factorise_checked(llt, k))
    throw std::runtime_error("3D SIMP reference: CHOLMOD could not factorise the stiffness of " +
                             std::to_string(free) + " unknowns (out of memory, or not positive definite)");
  const Eigen::VectorXd uf = llt.solve(f);
  if (llt.info() != Eigen::Success || !uf.allFinite())
    throw std::runtime_error("3D SIMP reference: the solve of " + std::to_string(free) + " unknowns failed");
  Eigen::VectorXd u = Eigen::VectorXd::Zero(dofs);
  for (int d = 0; d < dofs; ++d)
    if (eq[std::size_t(d)] >= 0) u[d] = uf[eq[std::size_t(d)]];
  return {u, f.dot(uf)};
}

}  // namespace

SimpResult3 solve_simp(const SimpProblem3& pr) {
  const Mesh mesh{pr.nx, pr.ny, pr.nz};
  const Matrix24 ke = element_stiffness(pr.poisson_ratio);
  const std::size_t ne = mesh.elements();
  // The filter weights H_ef = max(0, rmin - dist(e, f)), one table of offsets (the mesh is regular).
  const int r = int(std::ceil(pr.filter_radius)) - 1;
  std::vector<std::array<int, 3>> offset;
  std::vector<double> weight;
  for (int dz = -r; dz <= r; ++dz)
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx)
        if (const double w = pr.filter_radius - std::sqrt(double(dx * dx + dy * dy + dz * dz)); w > 0)
          offset.push_back({dx, dy, dz}), weight.push_back(w);
  const auto filter = [&](const std::vector<double>& v, std::vector<double>& out) {
    out.assign(ne, 0.0);
    tbb::parallel_for(0, pr.nz, [&](int ez) {
      for (int ey = 0; ey < pr.ny; ++ey)
        for (int ex = 0; ex < pr.nx; ++ex) {
          double sum = 0;
          for (std::size_t k = 0; k < offset.size(); ++k) {
            const int fx = ex + offset[k][0], fy = ey + offset[k][1], fz = ez + offset[k][2];
            if (fx >= 0 && fx < pr.nx && fy >= 0 && fy < pr.ny && fz >= 0 && fz < pr.nz)
              sum += weight[k] * v[std::size_t((fz * pr.ny + fy) * pr.nx + fx)];
          }
          out[std::size_t((ez * pr.ny + ey) * pr.nx + ex)] = sum;
        }
    });
  };
  std::vector<double> weight_sum, product(ne);
  filter(std::vector<double>(ne, 1.0), weight_sum);
  SimpResult3 res;
  const auto passive = [&](std::size_t e) { return !pr.passive_solid.empty() && pr.passive_solid[e]; };
  std::size_t passive_count = 0;
  for (std::size_t e = 0; e < ne; ++e) passive_count += passive(e);
  const double target_volume = pr.volume_fraction * double(ne);
  const double start =
      std::clamp((target_volume - double(passive_count)) / double(ne - passive_count), 0.0, 1.0);
  std::vector<double> x(ne, start), modulus(ne), dc(ne), dcf(ne);
  for (std::size_t e = 0; e < ne; ++e)
    if (passive(e)) x[e] = 1;
  for (int it = 1; it <= pr.max_iterations; ++it) {
    for (std::size_t e = 0; e < ne; ++e)
      modulus[e] = pr.void_modulus + std::pow(x[e], pr.penalty) * (pr.young_modulus - pr.void_modulus);
    const auto [u, c] = solve(pr, ke, modulus);
    res.compliance = c;
    res.iterations = it;
    for (int ez = 0; ez < pr.nz; ++ez)
      for (int ey = 0; ey < pr.ny; ++ey)
        for (int ex = 0; ex < pr.nx; ++ex) {
          const auto d = mesh.dofs(ex, ey, ez);
          Eigen::Matrix<double, 24, 1> ue;
          for (int a = 0; a < 24; ++a) ue[a] = u[d[std::size_t(a)]];
          const std::size_t e = std::size_t((ez * pr.ny + ey) * pr.nx + ex);
          dc[e] = -pr.penalty * std::pow(x[e], pr.penalty - 1) * (pr.young_modulus - pr.void_modulus) *
                  ue.dot(ke * ue);
        }
    for (std::size_t e = 0; e < ne; ++e) product[e] = x[e] * dc[e];
    filter(product, dcf);
    for (std::size_t e = 0; e < ne; ++e) dcf[e] /= std::max(1e-3, x[e]) * weight_sum[e];
    // Optimality criteria: bisection on the Lagrange multiplier of the volume constraint.
    const double change = optimality_criteria_update(x, dcf, pr.passive_solid, target_volume);
    if (change < pr.change_tolerance) break;
  }
  res.density = x;
  return res;
}

double design_compliance(const SimpProblem3& pr, const std::vector<bool>& solid) {
  std::vector<double> modulus(solid.size());
  for (std::size_t e = 0; e < solid.size(); ++e) modulus[e] = solid[e] ? pr.young_modulus : pr.void_modulus;
  return solve(pr, element_stiffness(pr.poisson_ratio), modulus).second;
}

std::vector<bool> attached_to_clamp(const SimpProblem3& pr, const std::vector<bool>& solid) {
  const Mesh mesh{pr.nx, pr.ny, pr.nz};
  std::vector<bool> clamped(std::size_t((pr.nx + 1) * (pr.ny + 1) * (pr.nz + 1)), false);
  for (const auto& n : pr.clamped_nodes) clamped[std::size_t(mesh.node(n[0], n[1], n[2]))] = true;
  std::vector<bool> seen(solid.size(), false);
  std::vector<std::size_t> stack;
  for (int ez = 0; ez < pr.nz; ++ez)
    for (int ey = 0; ey < pr.ny; ++ey)
      for (int ex = 0; ex < pr.nx; ++ex) {
        const std::size_t e = std::size_t((ez * pr.ny + ey) * pr.nx + ex);
        bool held = false;
        for (int a = 0; a < 8 && !held; ++a)
          held = clamped[std::size_t(mesh.node(ex + (a & 1), ey + ((a >> 1) & 1), ez + ((a >> 2) & 1)))];
        if (solid[e] && held) seen[e] = true, stack.push_back(e);
      }
  while (!stack.empty()) {
    const std::size_t e = stack.back();
    stack.pop_back();
    const int ex = int(e % std::size_t(pr.nx)), ey = int(e / std::size_t(pr.nx) % std::size_t(pr.ny)),
              ez = int(e / (std::size_t(pr.nx) * std::size_t(pr.ny)));
    const int next[6][3] = {{ex + 1, ey, ez}, {ex - 1, ey, ez}, {ex, ey + 1, ez},
                            {ex, ey - 1, ez}, {ex, ey, ez + 1}, {ex, ey, ez - 1}};
    for (const auto& n : next) {
      if (n[0] < 0 || n[0] >= pr.nx || n[1] < 0 || n[1] >= pr.ny || n[2] < 0 || n[2] >= pr.nz) continue;
      const std::size_t f = std::size_t((n[2] * pr.ny + n[1]) * pr.nx + n[0]);
      if (solid[f] && !seen[f]) seen[f] = true, stack.push_back(f);
    }
  }
  return seen;
}

}  // namespace mpstopo::reference
