// A CHOLMOD Cholesky factorisation that reports running out of memory instead of crashing.
//
// Eigen's wrapper (Eigen/CholmodSupport, 3.4) reads the factor that cholmod_analyze returned
// without checking that there is one: when CHOLMOD cannot allocate it (a large 3D mesh), that is a
// null pointer, and compute() dereferences it (measured: the 3D SIMP reference at 128 x 64 x 64,
// a segmentation fault at 9.8 GB). Analysing and factorising apart, asking CHOLMOD's status after
// each, does what compute() does and fails cleanly.
#pragma once

#include <Eigen/CholmodSupport>

namespace mpstopo {

// False if CHOLMOD failed (out of memory) or the matrix is not positive definite.
template <class Cholesky, class Matrix>
bool factorise_checked(Cholesky& cholesky, const Matrix& k) {
  cholesky.analyzePattern(k);
  if (cholesky.cholmod().status < CHOLMOD_OK) return false;
  cholesky.factorize(k);
  return cholesky.cholmod().status >= CHOLMOD_OK && cholesky.info() == Eigen::Success;
}

}  // namespace mpstopo
