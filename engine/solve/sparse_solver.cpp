#include "engine/solve/sparse_solver.h"

#include <Eigen/CholmodSupport>
#include <Eigen/UmfPackSupport>

#include "engine/solve/blas_threads.h"
#include "engine/solve/cholmod_factorise.h"

namespace mpstopo {

struct SparseSolver::Factors {
  bool symmetric = true;
  Eigen::CholmodSupernodalLLT<SparseTransposed, Eigen::Lower> cholesky;
  SparseTransposed k;  // K itself for UMFPACK, which solves with the matrix it factorised
  Eigen::UmfPackLU<SparseTransposed> lu;
};

SparseSolver::SparseSolver() : factors_(std::make_shared<Factors>()) {
  limit_blas_to_one_thread();
  // One ordering, AMD: CHOLMOD's default tries AMD and METIS and keeps the better, which on our
  // stiffness costs more in analysis than it saves in factorisation (measured: 1.1 s against
  // 1.5 s at 48 000 dofs).
  cholmod_common& c = factors_->cholesky.cholmod();
  c.nmethods = 1;
  c.method[0].ordering = CHOLMOD_AMD;
  c.postorder = 1;
}
SparseSolver::~SparseSolver() = default;

bool SparseSolver::factor(const SparseTransposed& kt, bool symmetric) {
  Factors& f = *factors_;
  f.symmetric = symmetric;
  if (symmetric) {
    // A held body has a positive definite K; a mechanism makes it singular and the Cholesky
    // factorisation reports it.
    return factorise_checked(f.cholesky, kt);
  }
  f.k = kt.transpose();
  f.lu.compute(f.k);
  return f.lu.info() == Eigen::Success;
}

bool SparseSolver::solve(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) const {
  const Factors& f = *factors_;
  x = f.symmetric ? Eigen::VectorXd(f.cholesky.solve(rhs)) : Eigen::VectorXd(f.lu.solve(rhs));
  return x.allFinite();
}

}  // namespace mpstopo
