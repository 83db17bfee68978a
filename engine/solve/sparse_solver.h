// Direct solution of K x = b for the tangent of engine/model/tangent.h: CHOLMOD's supernodal
// Cholesky when K is symmetric (small kinematics; positive definite when the body is held),
// UMFPACK's LU otherwise (finite kinematics). Both from SuiteSparse: on our stiffness, whose
// rows couple particles two bonds apart, they are 4-5x faster than Eigen's own simplicial LDL^T
// and SparseLU (README, "Dependencies").
#pragma once

#include <memory>

#include "engine/model/tangent.h"

namespace mpstopo {

class SparseSolver {
 public:
  SparseSolver();
  ~SparseSolver();
  // kt holds K^T column by column (= K row by row). False if K is singular (or, symmetric, not
  // positive definite). A body whose supports do not stop its rigid motions is caught before
  // (engine/model/support_check.h).
  bool factor(const SparseTransposed& kt, bool symmetric);
  // False if the solution is not finite.
  bool solve(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) const;

 private:
  struct Factors;
  std::shared_ptr<Factors> factors_;
};

}  // namespace mpstopo
