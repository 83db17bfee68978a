#include "engine/model/support_check.h"

#include <Eigen/Dense>
#include <array>
#include <vector>

#include "engine/model/cell_neighbours.h"

namespace mpstopo {

template <class Real, int Dimension>
std::string unsupported_piece(const Body<Real, Dimension>& body) {
  constexpr int dofs = ParticleFlags<Dimension>::dofs;  // as many rigid motions as unknowns
  using Gram = Eigen::Matrix<double, dofs, dofs>;
  using Row = Eigen::Matrix<double, dofs, 1>;
  const std::size_t n = body.size();
  // The bonds' pairs from the cells: the body's bond table need not be built.
  const CellNeighbours<Body<Real, Dimension>> neighbours(body);
  std::vector<int> piece(n, -1);
  std::vector<std::size_t> stack;
  int pieces = 0;
  for (std::size_t start = 0; start < n; ++start) {
    if (piece[start] >= 0) continue;
    // Collect the piece by walking its bonds.
    std::vector<std::size_t> members;
    piece[start] = pieces;
    stack.push_back(start);
    while (!stack.empty()) {
      const std::size_t p = stack.back();
      stack.pop_back();
      members.push_back(p);
      neighbours.for_each(p, [&](std::size_t q) {
        if (piece[q] < 0) piece[q] = pieces, stack.push_back(q);
      });
    }
    std::array<double, 3> centre{0, 0, 0};
    for (std::size_t p : members) {
      const auto x = body.reference(p);
      for (int a = 0; a < Dimension; ++a) centre[std::size_t(a)] += x[std::size_t(a)];
    }
    for (double& c : centre) c /= double(members.size());
    // Gram matrix of the rigid motions on the fixed dofs, lengths in units of l0.
    Gram gram = Gram::Zero();
    const double l0 = body.spacing();
    for (std::size_t p : members) {
      const auto x = body.reference(p);
      for (int dof = 0; dof < dofs; ++dof) {
        if (!body.particles.is_fixed(p, dof)) continue;
        Row row = Row::Zero();
        if constexpr (Dimension == 2) {
          if (dof == 0) row << 1, 0, -(x[1] - centre[1]) / l0;
          if (dof == 1) row << 0, 1, (x[0] - centre[0]) / l0;
          if (dof == 2) row << 0, 0, 1;
        } else if (dof < 3) {
          // Translation e_dof, and the rotations' displacement (e_a x r)_dof, r = (x - xc) / l0.
          const double r[3] = {(x[0] - centre[0]) / l0, (x[1] - centre[1]) / l0, (x[2] - centre[2]) / l0};
          row[dof] = 1;
          const int next = (dof + 1) % 3, after = (dof + 2) % 3;
          row[3 + next] = r[after];
          row[3 + after] = -r[next];
        } else {
          row[dof] = 1;  // the rotation about axis dof - 3
        }
        gram += row * row.transpose();
      }
    }
    const double smallest = gram.template selfadjointView<Eigen::Lower>().eigenvalues().minCoeff();
    if (!(smallest > 1e-9 * std::max(1.0, gram.trace()))) {
      const std::size_t p = members.front();
      std::string cell = std::to_string(body.particles.i[p]) + ", " + std::to_string(body.particles.j[p]);
      if constexpr (Dimension == 3) cell += ", " + std::to_string(body.particles.k[p]);
      return "the supports do not stop every rigid motion of the piece of " + std::to_string(members.size()) +
             " particles that contains cell (" + cell + ")";
    }
    ++pieces;
  }
  return "";
}

template std::string unsupported_piece(const Body<float, 2>&);
template std::string unsupported_piece(const Body<double, 2>&);
template std::string unsupported_piece(const Body<float, 3>&);
template std::string unsupported_piece(const Body<double, 3>&);

}  // namespace mpstopo
