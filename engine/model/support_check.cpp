#include "engine/model/support_check.h"

#include <Eigen/Dense>
#include <vector>

namespace mpstopo {

template <class Real>
std::string unsupported_piece(const Body<Real, 2>& body) {
  const std::size_t n = body.size();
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
      for (int k = 0; k < body.bonds.slots; ++k) {
        if (!body.bonds.has(k, p)) continue;
        const std::size_t q = std::size_t(body.bonds.at(k, p));
        if (piece[q] < 0) piece[q] = pieces, stack.push_back(q);
      }
    }
    double xc = 0, yc = 0;
    for (std::size_t p : members) xc += body.x0(p), yc += body.y0(p);
    xc /= double(members.size());
    yc /= double(members.size());
    // Gram matrix of the rigid motions on the fixed dofs, lengths in units of l0.
    Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();
    const double l0 = body.spacing();
    for (std::size_t p : members)
      for (int dof = 0; dof < 3; ++dof) {
        if (!body.particles.is_fixed(p, dof)) continue;
        Eigen::Vector3d row;
        if (dof == 0) row << 1, 0, -(body.y0(p) - yc) / l0;
        if (dof == 1) row << 0, 1, (body.x0(p) - xc) / l0;
        if (dof == 2) row << 0, 0, 1;
        gram += row * row.transpose();
      }
    const double smallest = gram.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff();
    if (!(smallest > 1e-9 * std::max(1.0, gram.trace()))) {
      const std::size_t p = members.front();
      return "the supports do not stop every rigid motion of the piece of " + std::to_string(members.size()) +
             " particles that contains cell (" + std::to_string(body.particles.i[p]) + ", " +
             std::to_string(body.particles.j[p]) + ")";
    }
    ++pieces;
  }
  return "";
}

template std::string unsupported_piece(const Body<float, 2>&);
template std::string unsupported_piece(const Body<double, 2>&);

}  // namespace mpstopo
