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

template <int Dimension>
constexpr int corners = 1 << Dimension;
template <int Dimension>
constexpr int element_dofs = Dimension* corners<Dimension>;
template <int Dimension>
using ElementMatrix = Eigen::Matrix<double, element_dofs<Dimension>, element_dofs<Dimension>>;
template <int Dimension>
using Cell = std::array<int, Dimension>;

// The offset of an element's local corner a: counterclockwise on the square, (0,0), (1,0), (1,1),
// (0,1); by the bits of a on the cube, (a & 1, (a >> 1) & 1, (a >> 2) & 1). Local dofs
// Dimension a + c.
template <int Dimension>
Cell<Dimension> corner(int a) {
  if constexpr (Dimension == 2) {
    constexpr int square[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    return {square[a][0], square[a][1]};
  } else {
    return {a & 1, (a >> 1) & 1, (a >> 2) & 1};
  }
}

// Stiffness of a unit bilinear square (plane stress) or trilinear brick, unit modulus, 2 points
// a direction of Gauss integration.
template <int Dimension>
ElementMatrix<Dimension> element_stiffness(double nu) {
  constexpr int strains = Dimension == 2 ? 3 : 6;
  Eigen::Matrix<double, strains, strains> d = Eigen::Matrix<double, strains, strains>::Zero();
  if constexpr (Dimension == 2) {
    d << 1, nu, 0, nu, 1, 0, 0, 0, (1 - nu) / 2;
    d /= 1 - nu * nu;
  } else {
    const double lambda = nu / ((1 + nu) * (1 - 2 * nu)), mu = 0.5 / (1 + nu);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) d(a, b) = lambda;
      d(a, a) = lambda + 2 * mu;
      d(3 + a, 3 + a) = mu;
    }
  }
  const double g = 0.5 / std::sqrt(3.0);
  const double points[2] = {0.5 - g, 0.5 + g};
  ElementMatrix<Dimension> k = ElementMatrix<Dimension>::Zero();
  for (int p = 0; p < corners<Dimension>; ++p) {
    // Gauss point p, x slowest as the loops of the square's and the cube's codes ran.
    double at[Dimension];
    for (int c = 0; c < Dimension; ++c) at[c] = points[(p >> (Dimension - 1 - c)) & 1];
    // Strains xx, yy, xy on the square; xx, yy, zz, xy, yz, zx on the cube (engineering shear).
    Eigen::Matrix<double, strains, element_dofs<Dimension>> b =
        Eigen::Matrix<double, strains, element_dofs<Dimension>>::Zero();
    for (int a = 0; a < corners<Dimension>; ++a) {
      // N_a = prod_c (1 - |x_c - corner_c|) on the unit element, and its derivatives.
      const Cell<Dimension> o = corner<Dimension>(a);
      double n[Dimension], dn[Dimension];
      for (int c = 0; c < Dimension; ++c) n[c] = o[std::size_t(c)] ? at[c] : 1 - at[c];
      if constexpr (Dimension == 2) {
        dn[0] = (o[0] ? 1 : -1) * n[1], dn[1] = (o[1] ? 1 : -1) * n[0];
        b(0, 2 * a) = dn[0];
        b(1, 2 * a + 1) = dn[1];
        b(2, 2 * a) = dn[1];
        b(2, 2 * a + 1) = dn[0];
      } else {
        dn[0] = (o[0] ? 1 : -1) * n[1] * n[2], dn[1] = (o[1] ? 1 : -1) * n[0] * n[2],
        dn[2] = (o[2] ? 1 : -1) * n[0] * n[1];
        b(0, 3 * a) = dn[0], b(1, 3 * a + 1) = dn[1], b(2, 3 * a + 2) = dn[2];
        b(3, 3 * a) = dn[1], b(3, 3 * a + 1) = dn[0];
        b(4, 3 * a + 1) = dn[2], b(4, 3 * a + 2) = dn[1];
        b(5, 3 * a) = dn[2], b(5, 3 * a + 2) = dn[0];
      }
    }
    k += (1.0 / corners<Dimension>)*b.transpose() * d * b;  // equal weights on the unit element
  }
  return k;
}

template <int Dimension>
struct Mesh {
  Cell<Dimension> n;  // elements along each axis

  int node(const Cell<Dimension>& c) const {
    int at = c[Dimension - 1];
    for (int d = Dimension - 2; d >= 0; --d) at = at * (n[std::size_t(d)] + 1) + c[std::size_t(d)];
    return at;
  }
  std::size_t nodes() const {
    std::size_t count = 1;
    for (const int e : n) count *= std::size_t(e + 1);
    return count;
  }
  std::size_t elements() const {
    std::size_t count = 1;
    for (const int e : n) count *= std::size_t(e);
    return count;
  }
  Cell<Dimension> cell(std::size_t e) const {
    Cell<Dimension> c;
    for (int d = 0; d < Dimension; ++d)
      c[std::size_t(d)] = int(e % std::size_t(n[std::size_t(d)])), e /= std::size_t(n[std::size_t(d)]);
    return c;
  }
  // The element at c, or -1 outside the mesh.
  long long element(const Cell<Dimension>& c) const {
    long long at = 0;
    for (int d = Dimension - 1; d >= 0; --d) {
      if (c[std::size_t(d)] < 0 || c[std::size_t(d)] >= n[std::size_t(d)]) return -1;
      at = at * n[std::size_t(d)] + c[std::size_t(d)];
    }
    return at;
  }
  Cell<Dimension> corner_node(const Cell<Dimension>& element, int a) const {
    Cell<Dimension> c = corner<Dimension>(a);
    for (int d = 0; d < Dimension; ++d) c[std::size_t(d)] += element[std::size_t(d)];
    return c;
  }
  std::array<int, element_dofs<Dimension>> dofs(const Cell<Dimension>& element) const {
    std::array<int, element_dofs<Dimension>> out;
    for (int a = 0; a < corners<Dimension>; ++a) {
      const int at = node(corner_node(element, a));
      for (int c = 0; c < Dimension; ++c) out[std::size_t(Dimension * a + c)] = Dimension * at + c;
    }
    return out;
  }
};

template <int Dimension>
std::string simp_name() {
  return Dimension == 3 ? "3D SIMP reference" : "SIMP reference";
}

// Solves K(E) u = f with the fixed dofs eliminated; returns u (all dofs) and F.u.
template <int Dimension>
std::pair<Eigen::VectorXd, double> solve(const SimpProblem<Dimension>& pr, const ElementMatrix<Dimension>& ke,
                                         const std::vector<double>& modulus) {
  const Mesh<Dimension> mesh{pr.extent()};
  const int dofs = int(Dimension * mesh.nodes());
  std::vector<int> eq(std::size_t(dofs), 0);
  for (const auto& n : pr.clamped_nodes)
    for (int c = 0; c < Dimension; ++c) eq[std::size_t(Dimension * mesh.node(n) + c)] = -1;
  for (const auto& [n, fix] : pr.fixed_nodes)
    for (int c = 0; c < Dimension; ++c)
      if (fix[std::size_t(c)]) eq[std::size_t(Dimension * mesh.node(n) + c)] = -1;
  int free = 0;
  for (int& e : eq) e = e < 0 ? -1 : free++;
  constexpr int m = element_dofs<Dimension>;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(mesh.elements() * std::size_t(m * m));
  for (std::size_t el = 0; el < mesh.elements(); ++el) {
    const auto d = mesh.dofs(mesh.cell(el));
    const double e = modulus[el];
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) {
        const int ra = eq[std::size_t(d[std::size_t(a)])], cb = eq[std::size_t(d[std::size_t(b)])];
        if (ra >= 0 && cb >= 0) t.emplace_back(ra, cb, e * ke(a, b));
      }
  }
  Eigen::SparseMatrix<double> k(free, free);
  k.setFromTriplets(t.begin(), t.end());
  t = {};
  Eigen::VectorXd f = Eigen::VectorXd::Zero(free);
  for (const auto& [n, force] : pr.point_loads)
    for (int c = 0; c < Dimension; ++c)
      if (const int e = eq[std::size_t(Dimension * mesh.node(n) + c)]; e >= 0) f[e] += force[std::size_t(c)];
  // CHOLMOD's supernodal Cholesky, as the published code's sparse solve in Octave uses.
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> llt;
  if (!factorise_checked(llt, k))
    throw std::runtime_error(simp_name<Dimension>() + ": CHOLMOD could not factorise the stiffness of " +
                             std::to_string(free) + " unknowns (out of memory, or not positive definite)");
  const Eigen::VectorXd uf = llt.solve(f);
  if (llt.info() != Eigen::Success || !uf.allFinite())
    throw std::runtime_error(simp_name<Dimension>() + ": the solve of " + std::to_string(free) +
                             " unknowns failed");
  Eigen::VectorXd u = Eigen::VectorXd::Zero(dofs);
  for (int d = 0; d < dofs; ++d)
    if (eq[std::size_t(d)] >= 0) u[d] = uf[eq[std::size_t(d)]];
  return {u, f.dot(uf)};
}

}  // namespace

template <int Dimension>
SimpResult solve_simp(const SimpProblem<Dimension>& pr) {
  const Mesh<Dimension> mesh{pr.extent()};
  const ElementMatrix<Dimension> ke = element_stiffness<Dimension>(pr.poisson_ratio);
  const std::size_t ne = mesh.elements();
  // The filter weights H_ef = max(0, rmin - dist(e, f)) over the neighbours within rmin: one table
  // of the offsets, since the mesh is regular (a list per element would take gigabytes at large
  // radii), and each element's sum of its weights inside the mesh. Offsets x fastest.
  const int r = int(std::ceil(pr.filter_radius)) - 1, side = 2 * r + 1;
  std::vector<Cell<Dimension>> offset;
  std::vector<double> weight;
  const int combinations = Dimension == 3 ? side * side * side : side * side;
  for (int at = 0; at < combinations; ++at) {
    Cell<Dimension> o;
    for (int d = 0, rest = at; d < Dimension; ++d, rest /= side) o[std::size_t(d)] = rest % side - r;
    const double distance =
        Dimension == 2 ? std::hypot(double(o[0]), double(o[1]))
                       : std::sqrt(double(o[0] * o[0] + o[1] * o[1] + o[Dimension - 1] * o[Dimension - 1]));
    if (const double w = pr.filter_radius - distance; w > 0) offset.push_back(o), weight.push_back(w);
  }
  // sum_f H_ef v_f over the elements f of the mesh, for every e; in parallel over the slowest axis.
  const int slowest = mesh.n[Dimension - 1];
  const std::size_t per_layer = ne / std::size_t(slowest);
  const auto filter = [&](const std::vector<double>& v, std::vector<double>& out) {
    out.assign(ne, 0.0);
    tbb::parallel_for(0, slowest, [&](int layer) {
      for (std::size_t e = std::size_t(layer) * per_layer; e < std::size_t(layer + 1) * per_layer; ++e) {
        const Cell<Dimension> c = mesh.cell(e);
        double sum = 0;
        for (std::size_t k = 0; k < offset.size(); ++k) {
          Cell<Dimension> f = c;
          for (int d = 0; d < Dimension; ++d) f[std::size_t(d)] += offset[k][std::size_t(d)];
          if (const long long at = mesh.element(f); at >= 0) sum += weight[k] * v[std::size_t(at)];
        }
        out[e] = sum;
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
    for (std::size_t e = 0; e < ne; ++e) {
      const auto d = mesh.dofs(mesh.cell(e));
      Eigen::Matrix<double, element_dofs<Dimension>, 1> ue;
      for (int a = 0; a < element_dofs<Dimension>; ++a) ue[a] = u[d[std::size_t(a)]];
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

template <int Dimension>
double design_compliance(const SimpProblem<Dimension>& pr, const std::vector<bool>& solid) {
  std::vector<double> modulus(solid.size());
  for (std::size_t e = 0; e < solid.size(); ++e) modulus[e] = solid[e] ? pr.young_modulus : pr.void_modulus;
  return solve(pr, element_stiffness<Dimension>(pr.poisson_ratio), modulus).second;
}

template <int Dimension>
std::vector<bool> attached_to_clamp(const SimpProblem<Dimension>& pr, const std::vector<bool>& solid) {
  const Mesh<Dimension> mesh{pr.extent()};
  std::vector<bool> clamped(mesh.nodes(), false);
  for (const auto& n : pr.clamped_nodes) clamped[std::size_t(mesh.node(n))] = true;
  for (const auto& [n, fix] : pr.fixed_nodes)
    if (std::find(fix.begin(), fix.end(), true) != fix.end()) clamped[std::size_t(mesh.node(n))] = true;
  std::vector<bool> seen(solid.size(), false);
  std::vector<std::size_t> stack;
  for (std::size_t e = 0; e < mesh.elements(); ++e) {
    const Cell<Dimension> c = mesh.cell(e);
    bool held = false;
    for (int a = 0; a < corners<Dimension> && !held; ++a)
      held = clamped[std::size_t(mesh.node(mesh.corner_node(c, a)))];
    if (solid[e] && held) seen[e] = true, stack.push_back(e);
  }
  while (!stack.empty()) {
    const Cell<Dimension> c = mesh.cell(stack.back());
    stack.pop_back();
    for (int d = 0; d < Dimension; ++d)
      for (const int step : {1, -1}) {
        Cell<Dimension> next = c;
        next[std::size_t(d)] += step;
        if (const long long f = mesh.element(next); f >= 0 && solid[std::size_t(f)] && !seen[std::size_t(f)])
          seen[std::size_t(f)] = true, stack.push_back(std::size_t(f));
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

template SimpResult solve_simp(const SimpProblem<2>&);
template SimpResult solve_simp(const SimpProblem<3>&);
template double design_compliance(const SimpProblem<2>&, const std::vector<bool>&);
template double design_compliance(const SimpProblem<3>&, const std::vector<bool>&);
template std::vector<bool> attached_to_clamp(const SimpProblem<2>&, const std::vector<bool>&);
template std::vector<bool> attached_to_clamp(const SimpProblem<3>&, const std::vector<bool>&);

}  // namespace mpstopo::reference
