// Direct solution of K x = b for the tangent of engine/tangent.h: a sparse Cholesky-type
// factorisation (LDL^T, AMD ordering) when K is symmetric (small kinematics), a supernodal LU
// (COLAMD ordering) otherwise.
#pragma once

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <memory>

#include "engine/tangent.h"

namespace mpstopo {

class SparseSolver {
 public:
  // kt holds K^T column by column (= K row by row). False if K is singular or not factorable.
  // (A body whose supports do not stop its rigid motions is caught before: see
  // engine/support_check.h.)
  bool factor(const SparseTransposed& kt, bool symmetric);
  // False if the solution is not finite.
  bool solve(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) const;

 private:
  bool symmetric_ = true;
  std::unique_ptr<Eigen::SimplicialLDLT<SparseTransposed, Eigen::Lower, Eigen::AMDOrdering<int>>> ldlt_;
  std::unique_ptr<Eigen::SparseLU<SparseTransposed, Eigen::COLAMDOrdering<int>>> lu_;
};

}  // namespace mpstopo
