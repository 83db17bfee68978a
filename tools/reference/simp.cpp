#include "tools/reference/simp.h"

#include <tbb/parallel_for.h>

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "engine/solve/cholmod_factorise.h"
#include "tools/reference/optimality_criteria.h"

namespace mpstopo::reference {
namespace {

using Matrix8 = Eigen::Matrix<double, 8, 8>;

// Stiffness of a unit square bilinear element, unit modulus, plane stress, 2 x 2 Gauss points.
// Local dofs: (x, y) of corners (0,0), (1,0), (1,1), (0,1).
Matrix8 element_stiffness(double nu) {
  Eigen::Matrix3d d;
  d << 1, nu, 0, nu, 1, 0, 0, 0, (1 - nu) / 2;
  d /= 1 - nu * nu;
  const double corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const double g = 0.5 / std::sqrt(3.0);
  Matrix8 k = Matrix8::Zero();
  for (double gx : {0.5 - g, 0.5 + g})
    for (double gy : {0.5 - g, 0.5 + g}) {
      Eigen::Matrix<double, 3, 8> b = Eigen::Matrix<double, 3, 8>::Zero();
      for (int a = 0; a < 4; ++a) {
        // N_a = (1 - |x - xa|)(1 - |y - ya|) on the unit square.
        const double sx = corner[a][0] > 0 ? 1 : -1, sy = corner[a][1] > 0 ? 1 : -1;
        const double nx = corner[a][0] > 0 ? gx : 1 - gx, ny = corner[a][1] > 0 ? gy : 1 - gy;
        const double dndx = sx * ny, dndy = sy * nx;
        b(0, 2 * a) = dndx;
        b(1, 2 * a + 1) = dndy;
        b(2, 2 * a) = dndy;
        b(2, 2 * a + 1) = dndx;
      }
      k += 0.25 * b.transpose() * d * b;  // weight 1/4 each on the unit square
    }
  return k;
}

struct Mesh {
  int nx, ny;
  int node(int i, int j) const { return j * (nx + 1) + i; }
  std::array<int, 8> dofs(int ex, int ey) const {
    const int n[4] = {node(ex, ey), node(ex + 1, ey), node(ex + 1, ey + 1), node(ex, ey + 1)};
    std::array<int, 8> d;
    for (int a = 0; a < 4; ++a) d[std::size_t(2 * a)] = 2 * n[a], d[std::size_t(2 * a + 1)] = 2 * n[a] + 1;
    return d;
  }
};

// Solves K(E) u = f with the clamped dofs eliminated; returns u (all dofs) and F.u.
std::pair<Eigen::VectorXd, double> solve(const SimpProblem& pr, const Matrix8& ke,
                                         const std::vector<double>& modulus) {
  const Mesh mesh{pr.nx, pr.ny};
  const int dofs = 2 * (pr.nx + 1) * (pr.ny + 1);
  std::vector<int> eq(std::size_t(dofs), 0);
  for (const auto& n : pr.clamped_nodes)
    eq[std::size_t(2 * mesh.node(n[0], n[1]))] = eq[std::size_t(2 * mesh.node(n[0], n[1]) + 1)] = -1;
  for (const auto& [n, fix] : pr.fixed_nodes)
    for (int c = 0; c < 2; ++c)
      if (fix[std::size_t(c)]) eq[std::size_t(2 * mesh.node(n[0], n[1]) + c)] = -1;
  int free = 0;
  for (int& e : eq) e = e < 0 ? -1 : free++;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(std::size_t(pr.nx * pr.ny * 64));
  for (int ey = 0; ey < pr.ny; ++ey)
    for (int ex = 0; ex < pr.nx; ++ex) {
      const auto d = mesh.dofs(ex, ey);
      const double e = modulus[std::size_t(ey * pr.nx + ex)];
      for (int a = 0; a < 8; ++a)
        for (int b = 0; b < 8; ++b) {
          const int ra = eq[std::size_t(d[std::size_t(a)])], cb = eq[std::size_t(d[std::size_t(b)])];
          if (ra >= 0 && cb >= 0) t.emplace_back(ra, cb, e * ke(a, b));
        }
    }
  Eigen::SparseMatrix<double> k(free, free);
  k.setFromTriplets(t.begin(), t.end());
  Eigen::VectorXd f = Eigen::VectorXd::Zero(free);
  for (const auto& [n, force] : pr.point_loads)
    for (int c = 0; c < 2; ++c)
      if (const int e = eq[std::size_t(2 * mesh.node(n[0], n[1]) + c)]; e >= 0) f[e] += force[std::size_t(c)];
  // CHOLMOD's supernodal Cholesky, as the published code's sparse solve in Octave uses.
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt;
  if (!factorise_checked(llt, k))
    throw std::runtime_error("SIMP reference: CHOLMOD could not factorise the stiffness of " +
                             std::to_string(free) + " unknowns (out of memory, or not positive definite)");
  const Eigen::VectorXd uf = llt.solve(f);
  if (llt.info() != Eigen::Success || !uf.allFinite())
    throw std::runtime_error("SIMP reference: the solve of " + std::to_string(free) + " unknowns failed");
  Eigen::VectorXd u = Eigen::VectorXd::Zero(dofs);
  for (int d = 0; d < dofs; ++d)
    if (eq[std::size_t(d)] >= 0) u[d] = uf[eq[std::size_t(d)]];
  return {u, f.dot(uf)};
}

}  // namespace

SimpResult solve_simp(const SimpProblem& pr) {
  const Mesh mesh{pr.nx, pr.ny};
  const Matrix8 ke = element_stiffness(pr.poisson_ratio);
  const std::size_t ne = std::size_t(pr.nx * pr.ny);
  // The filter weights H_ef = max(0, rmin - dist(e, f)) over the neighbours within rmin: one table
  // of the offsets, since the mesh is regular (a list per element would take gigabytes at large
  // radii), and each element's sum of its weights inside the mesh.
  const int r = int(std::ceil(pr.filter_radius)) - 1;
  std::vector<std::array<int, 2>> offset;
  std::vector<double> weight;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (const double w = pr.filter_radius - std::hypot(double(dx), double(dy)); w > 0)
        offset.push_back({dx, dy}), weight.push_back(w);
  // sum_f H_ef v_f over the elements f of the mesh, for every e.
  const auto filter = [&](const std::vector<double>& v, std::vector<double>& out) {
    out.assign(ne, 0.0);
    tbb::parallel_for(0, pr.ny, [&](int ey) {
      for (int ex = 0; ex < pr.nx; ++ex) {
        double sum = 0;
        for (std::size_t k = 0; k < offset.size(); ++k) {
          const int fx = ex + offset[k][0], fy = ey + offset[k][1];
          if (fx >= 0 && fx < pr.nx && fy >= 0 && fy < pr.ny)
            sum += weight[k] * v[std::size_t(fy * pr.nx + fx)];
        }
        out[std::size_t(ey * pr.nx + ex)] = sum;
      }
    });
  };
  std::vector<double> weight_sum, product(ne);
  filter(std::vector<double>(ne, 1.0), weight_sum);
  SimpResult res;
  const auto passive = [&](std::size_t e) { return !pr.passive_solid.empty() && pr.passive_solid[e]; };
  std::size_t passive_count = 0;
  for (std::size_t e = 0; e < ne; ++e) passive_count += passive(e);
  // The designed elements start at the density that, with the passive ones solid, is the volume.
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
    for (int ey = 0; ey < pr.ny; ++ey)
      for (int ex = 0; ex < pr.nx; ++ex) {
        const auto d = mesh.dofs(ex, ey);
        Eigen::Matrix<double, 8, 1> ue;
        for (int a = 0; a < 8; ++a) ue[a] = u[d[std::size_t(a)]];
        const std::size_t e = std::size_t(ey * pr.nx + ex);
        dc[e] = -pr.penalty * std::pow(x[e], pr.penalty - 1) * (pr.young_modulus - pr.void_modulus) *
                ue.dot(ke * ue);
      }
    // Sensitivity filter.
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

double design_compliance(const SimpProblem& pr, const std::vector<bool>& solid) {
  std::vector<double> modulus(solid.size());
  for (std::size_t e = 0; e < solid.size(); ++e) modulus[e] = solid[e] ? pr.young_modulus : pr.void_modulus;
  return solve(pr, element_stiffness(pr.poisson_ratio), modulus).second;
}

std::vector<bool> attached_to_clamp(const SimpProblem& pr, const std::vector<bool>& solid) {
  const Mesh mesh{pr.nx, pr.ny};
  std::vector<bool> clamped(std::size_t((pr.nx + 1) * (pr.ny + 1)), false);
  for (const auto& n : pr.clamped_nodes) clamped[std::size_t(mesh.node(n[0], n[1]))] = true;
  for (const auto& [n, fix] : pr.fixed_nodes)
    if (fix[0] || fix[1]) clamped[std::size_t(mesh.node(n[0], n[1]))] = true;
  std::vector<bool> seen(solid.size(), false);
  std::vector<int> stack;
  for (int ey = 0; ey < pr.ny; ++ey)
    for (int ex = 0; ex < pr.nx; ++ex) {
      const std::size_t e = std::size_t(ey * pr.nx + ex);
      const bool held =
          clamped[std::size_t(mesh.node(ex, ey))] || clamped[std::size_t(mesh.node(ex + 1, ey))] ||
          clamped[std::size_t(mesh.node(ex, ey + 1))] || clamped[std::size_t(mesh.node(ex + 1, ey + 1))];
      if (solid[e] && held) seen[e] = true, stack.push_back(int(e));
    }
  while (!stack.empty()) {
    const int e = stack.back();
    stack.pop_back();
    const int ex = e % pr.nx, ey = e / pr.nx;
    const int next[4][2] = {{ex + 1, ey}, {ex - 1, ey}, {ex, ey + 1}, {ex, ey - 1}};
    for (const auto& n : next) {
      if (n[0] < 0 || n[0] >= pr.nx || n[1] < 0 || n[1] >= pr.ny) continue;
      const std::size_t f = std::size_t(n[1] * pr.nx + n[0]);
      if (solid[f] && !seen[f]) seen[f] = true, stack.push_back(int(f));
    }
  }
  return seen;
}

std::vector<bool> round_to_volume(const std::vector<double>& density, std::size_t count) {
  std::vector<std::size_t> order(density.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return density[a] > density[b]; });
  std::vector<bool> solid(density.size(), false);
  for (std::size_t k = 0; k < std::min(count, order.size()); ++k) solid[order[k]] = true;
  return solid;
}

}  // namespace mpstopo::reference
