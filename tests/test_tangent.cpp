// The assembled tangent is the derivative of the kernels' forces: every column of K against a
// central finite difference of the scalar kernel, on a small deformed lattice with surfaces.
#include <doctest/doctest.h>

#include <cmath>

#include "engine/model/force_evaluator.h"
#include "engine/model/tangent.h"
#include "tests/test_support.h"

using namespace mpstopo;

namespace {

// -dF/dq of dof (p, dof) by central differences of the scalar kernel, as a dense column.
Eigen::VectorXd fd_column(Body<double, 2> body, Kinematics kin, const DofMap<2>& dofs, std::size_t p, int dof,
                          double h) {
  auto& s = body.particles;
  Column<double>* col = dof == 0 ? &s.ux : dof == 1 ? &s.uy : &s.theta;
  const double v0 = (*col)[p];
  Eigen::VectorXd out = Eigen::VectorXd::Zero(dofs.count);
  for (int side : {1, -1}) {
    (*col)[p] = v0 + side * h;
    evaluate_forces(body, kin, KernelPath::scalar);
    for (std::size_t q = 0; q < body.size(); ++q) {
      const double f[3] = {s.fx[q], s.fy[q], s.torque[q]};
      for (int d = 0; d < 3; ++d)
        if (const int e = dofs.at(q, d); e >= 0) out[e] -= side * f[d] / (2 * h);
    }
  }
  (*col)[p] = v0;
  return out;
}

void check_tangent(Kinematics kin, double strain, double angle) {
  Body<double, 2> body = test::rectangle(6, 5, 0.01);
  test::randomise_state(body, strain, angle);
  body.particles.flags[0] = fixed_x | fixed_y | fixed_rotation;  // a few fixed dofs
  body.particles.flags[7] = fixed_y;
  const DofMap<2> dofs = DofMap<2>::of(body.particles);
  const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_tangent(body, kin, dofs)).transpose();
  double worst = 0, scale = k.cwiseAbs().maxCoeff();
  for (std::size_t p = 0; p < body.size(); ++p)
    for (int dof = 0; dof < 3; ++dof) {
      const int e = dofs.at(p, dof);
      if (e < 0) continue;
      const double h = dof < 2 ? 1e-7 * body.spacing() : 1e-7;
      const Eigen::VectorXd fd = fd_column(body, kin, dofs, p, dof, h);
      // Columns of theta have units N/rad; compare each against its own magnitude.
      const double col_scale = std::max(fd.cwiseAbs().maxCoeff(), 1e-30);
      worst = std::max(worst, (k.col(e) - fd).cwiseAbs().maxCoeff() / col_scale);
    }
  INFO("largest |K - K_fd| / |column| = " << worst << ", |K| max " << scale);
  // Central differences at h = 1e-7 l0 are accurate to about 1e-7 relative.
  CHECK(worst < 1e-5);
}

}  // namespace

TEST_CASE("the diagonal blocks equal the assembled tangent's") {
  for (Kinematics kin : {Kinematics::small, Kinematics::finite}) {
    Body<double, 2> body = test::rectangle(6, 5, 0.01);
    test::randomise_state(body, 0.02, 0.4);
    DofMap<2> all;  // every dof free, so that every block appears in K
    all.equation.resize(3 * body.size());
    for (std::size_t e = 0; e < all.equation.size(); ++e) all.equation[e] = int(e);
    all.count = int(all.equation.size());
    const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_tangent(body, kin, all)).transpose();
    double worst = 0;
    tangent_diagonal_blocks(body, kin, [&](std::size_t p, const double* b) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          worst =
              std::max(worst, std::abs(b[3 * r + c] - k(Eigen::Index(3 * p) + r, Eigen::Index(3 * p) + c)));
    });
    CHECK(worst < 1e-12 * k.cwiseAbs().maxCoeff());
  }
}

TEST_CASE("tangent equals finite differences of the forces: small kinematics") {
  check_tangent(Kinematics::small, 1e-3, 1e-3);
}

TEST_CASE("tangent equals finite differences of the forces: finite kinematics, large rotation") {
  check_tangent(Kinematics::finite, 0.05, 0.8);
}
