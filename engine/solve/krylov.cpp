#include "engine/solve/krylov.h"

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "engine/model/force_evaluator.h"

namespace mpstopo {
namespace {

// f(begin, count) over fixed chunks of [0, n) in parallel: for the vector updates of the largest
// solves, whose elements do not depend on each other (so neither on the thread count). The dot
// products stay serial: a reduction's order is its result.
template <class F>
void elementwise(Eigen::Index n, F&& f) {
  for_each_chunk(std::size_t(n), [&](std::size_t begin, std::size_t end) {
    f(Eigen::Index(begin), Eigen::Index(end - begin));
  });
}

}  // namespace

KrylovResult gmres(const LinearOperator& a, const LinearOperator& m, const Eigen::VectorXd& b,
                   Eigen::VectorXd& x, const KrylovSettings& s) {
  KrylovResult res;
  const double bnorm = b.norm();
  if (bnorm == 0) {
    x.setZero(b.size());
    res.converged = true;
    return res;
  }
  if (x.size() != b.size()) x = Eigen::VectorXd::Zero(b.size());
  const int k = s.restart;
  std::vector<Eigen::VectorXd> v(std::size_t(k + 1));
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(k + 1, k);
  Eigen::VectorXd cs(k), sn(k), g(k + 1), w, z, ax;
  double cycle_start = 0;  // the relative residual at the start of the last cycle
  while (res.iterations < s.max_iterations) {
    a(x, ax);
    Eigen::VectorXd r = b - ax;
    double beta = r.norm();
    res.relative_residual = beta / bnorm;
    res.residual_is_true = true;
    if (res.relative_residual <= s.relative_tolerance) {
      res.converged = true;
      return res;
    }
    if (res.iterations > 0 && res.relative_residual > (1 - s.stagnation) * cycle_start) {
      res.stagnated = true;
      return res;
    }
    cycle_start = res.relative_residual;
    res.residual_is_true = false;
    v[0] = r / beta;
    g.setZero();
    g[0] = beta;
    int j = 0;
    for (; j < k && res.iterations < s.max_iterations; ++j) {
      if (s.stop && s.stop()) {
        res.stopped = true;
        break;
      }
      ++res.iterations;
      m(v[std::size_t(j)], z);  // right preconditioning: A M^-1
      a(z, w);
      for (int i = 0; i <= j; ++i) {  // modified Gram-Schmidt
        const Eigen::VectorXd& vi = v[std::size_t(i)];
        const double hij = h(i, j) = w.dot(vi);
        elementwise(w.size(),
                    [&](Eigen::Index at, Eigen::Index n) { w.segment(at, n) -= hij * vi.segment(at, n); });
      }
      h(j + 1, j) = w.norm();
      if (h(j + 1, j) > 0) v[std::size_t(j + 1)] = w / h(j + 1, j);
      for (int i = 0; i < j; ++i) {  // apply the earlier rotations
        const double t = cs[i] * h(i, j) + sn[i] * h(i + 1, j);
        h(i + 1, j) = -sn[i] * h(i, j) + cs[i] * h(i + 1, j);
        h(i, j) = t;
      }
      const double d = std::hypot(h(j, j), h(j + 1, j));
      cs[j] = h(j, j) / d;
      sn[j] = h(j + 1, j) / d;
      h(j, j) = d;
      h(j + 1, j) = 0;
      g[j + 1] = -sn[j] * g[j];
      g[j] = cs[j] * g[j];
      res.relative_residual = std::abs(g[j + 1]) / bnorm;
      if (res.relative_residual <= s.relative_tolerance || !(d > 0)) {
        ++j;
        break;
      }
    }
    // x += M^-1 V y, H y = g (upper triangular j x j).
    const Eigen::VectorXd y = h.topLeftCorner(j, j).triangularView<Eigen::Upper>().solve(g.head(j));
    Eigen::VectorXd update = Eigen::VectorXd::Zero(b.size());
    for (int i = 0; i < j; ++i) {
      const Eigen::VectorXd& vi = v[std::size_t(i)];
      elementwise(update.size(), [&](Eigen::Index at, Eigen::Index n) {
        update.segment(at, n) += y[i] * vi.segment(at, n);
      });
    }
    m(update, z);
    x += z;
    if (!x.allFinite() || res.stopped) return res;
    if (res.relative_residual <= s.relative_tolerance) {
      a(x, ax);  // the true residual, not the recurrence's
      res.relative_residual = (b - ax).norm() / bnorm;
      res.residual_is_true = true;
      res.converged = res.relative_residual <= 10 * s.relative_tolerance;
      return res;
    }
  }
  return res;
}

KrylovResult conjugate_gradients(const LinearOperator& a, const LinearOperator& m, Eigen::VectorXd b,
                                 Eigen::VectorXd& x, const KrylovSettings& s) {
  KrylovResult res;
  const auto norm = [&s](const Eigen::VectorXd& v) { return s.norm ? s.norm(v) : v.norm(); };
  const double bnorm = norm(b);
  if (x.size() != b.size()) x = Eigen::VectorXd::Zero(b.size());
  if (bnorm == 0) {
    x.setZero();
    res.converged = true;
    return res;
  }
  Eigen::VectorXd& r = b;  // the right-hand side becomes the residual
  Eigen::VectorXd w, p;
  if (x.squaredNorm() > 0) {
    a(x, w);
    r -= w;
  }
  m(r, p);
  double rz = r.dot(p);
  for (; res.iterations < s.max_iterations; ++res.iterations) {
    res.relative_residual = norm(r) / bnorm;
    if (res.relative_residual <= s.relative_tolerance) {
      res.converged = true;
      return res;
    }
    if (s.stop && s.stop()) {
      res.stopped = true;
      return res;
    }
    a(p, w);
    const double pap = p.dot(w);
    if (!(pap > 0)) return res;  // not positive definite
    const double alpha = rz / pap;
    elementwise(x.size(), [&](Eigen::Index at, Eigen::Index n) {
      x.segment(at, n) += alpha * p.segment(at, n);
      r.segment(at, n) -= alpha * w.segment(at, n);
    });
    m(r, w);  // w: the preconditioned residual from here on
    const double next = r.dot(w);
    const double beta = next / rz;
    elementwise(x.size(), [&](Eigen::Index at, Eigen::Index n) {
      p.segment(at, n) = w.segment(at, n) + beta * p.segment(at, n);
    });
    rz = next;
  }
  res.relative_residual = norm(r) / bnorm;
  res.converged = res.relative_residual <= s.relative_tolerance;
  return res;
}

}  // namespace mpstopo
