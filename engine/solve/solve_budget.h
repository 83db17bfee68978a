// The bounds of one solve besides its iteration count: a wall-clock limit ([solver] max_seconds)
// and a flag that another thread or a signal handler sets to interrupt it. The solvers poll it
// between iterations (Newton, Krylov, time steps), so that a solve ends within one iteration of
// either, and say which bound ended it.
#pragma once

#include <atomic>
#include <chrono>
#include <string>

namespace mpstopo {

class SolveBudget {
 public:
  // max_seconds <= 0: no wall-clock bound. interrupt may be null.
  SolveBudget(double max_seconds, const std::atomic<bool>* interrupt)
      : interrupt_(interrupt), max_seconds_(max_seconds), start_(std::chrono::steady_clock::now()) {}

  bool interrupted() const { return interrupt_ && interrupt_->load(std::memory_order_relaxed); }
  bool out_of_time() const {
    return max_seconds_ > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() > max_seconds_;
  }
  bool exhausted() const { return interrupted() || out_of_time(); }
  // Why the solve must stop now; empty while it may go on.
  std::string reason() const {
    if (interrupted()) return "interrupted";
    if (out_of_time()) return "reached max_seconds (" + std::to_string(max_seconds_) + " s)";
    return {};
  }

 private:
  const std::atomic<bool>* interrupt_;
  double max_seconds_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace mpstopo
