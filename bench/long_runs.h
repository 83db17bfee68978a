// Whether the benchmarks that take minutes to an hour each are registered: only with
// MPSTOPO_BENCH_LONG=1, so that a plain run of mpstopo_bench stays a few minutes.
#pragma once

#include <cstdlib>
#include <string>

inline bool long_runs() {
  const char* v = std::getenv("MPSTOPO_BENCH_LONG");
  return v && std::string(v) == "1";
}
