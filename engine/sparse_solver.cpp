#include "engine/sparse_solver.h"

namespace mpstopo {

bool SparseSolver::factor(const SparseTransposed& kt, bool symmetric) {
  symmetric_ = symmetric;
  if (symmetric) {
    if (!ldlt_) ldlt_ = std::make_unique<decltype(ldlt_)::element_type>();
    ldlt_->compute(kt);
    if (ldlt_->info() != Eigen::Success) return false;
    // A singular K (a mechanism) shows as a zero pivot; a tiny one relative to the largest
    // means the structure can move without resistance.
    const auto& d = ldlt_->vectorD();
    const double largest = d.cwiseAbs().maxCoeff();
    return d.size() == 0 || d.cwiseAbs().minCoeff() > 1e-13 * largest;
  }
  if (!lu_) lu_ = std::make_unique<decltype(lu_)::element_type>();
  lu_->compute(kt);
  return lu_->info() == Eigen::Success;
}

bool SparseSolver::solve(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) const {
  // kt = K^T: LDL^T of a symmetric K is the same; the LU of K^T solves K x = b transposed.
  if (symmetric_)
    x = ldlt_->solve(rhs);
  else
    x = lu_->transpose().solve(rhs);
  return x.allFinite();
}

}  // namespace mpstopo
