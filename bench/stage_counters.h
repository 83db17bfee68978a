// What the design benchmarks (bench_designs.cpp, bench_designs_3d.cpp) report of a run: where its
// stages' time went, summed by an observer and set as counters in ms a stage, and the process's
// peak resident memory.
#pragma once

#include <benchmark/benchmark.h>

#include <fstream>
#include <string>

#include "engine/optimize/optimizer.h"

namespace mpstopo::bench {

// Sums the StageTimes and Krylov iterations of the stages an observer sees.
struct StageSums {
  StageTimes sum;
  long long krylov = 0;
  void add(const StageRecord& rec) {
    krylov += rec.krylov_iterations;
    sum.stresses += rec.times.stresses, sum.rule += rec.times.rule;
    sum.compaction += rec.times.compaction, sum.cleanup += rec.times.cleanup;
    sum.solve_setup += rec.times.solve_setup, sum.solve_rest += rec.times.solve_rest;
  }
  // The counters stages, stresses_ms ... solve_rest_ms, stage_ms and krylov_per_stage.
  void set_counters(benchmark::State& state, const OptimizeResult& r) const {
    const double stages = double(r.history.size());
    const auto per_stage_ms = [&](double seconds) { return 1e3 * seconds / stages; };
    state.counters["stages"] = stages;
    state.counters["stresses_ms"] = per_stage_ms(sum.stresses);
    state.counters["rule_ms"] = per_stage_ms(sum.rule);
    state.counters["compaction_ms"] = per_stage_ms(sum.compaction);
    state.counters["cleanup_ms"] = per_stage_ms(sum.cleanup);
    state.counters["solve_setup_ms"] = per_stage_ms(sum.solve_setup);
    state.counters["solve_rest_ms"] = per_stage_ms(sum.solve_rest);
    state.counters["stage_ms"] = per_stage_ms(r.wall_seconds);
    state.counters["krylov_per_stage"] = double(krylov) / stages;
  }
};

// The process's peak resident memory so far (VmHWM), bytes.
inline double peak_resident_bytes() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      double kb = 0;
      status >> kb;
      return kb * 1024;
    }
    status.ignore(1 << 10, '\n');
  }
  return 0;
}

}  // namespace mpstopo::bench
