// Whether the benchmarks that take minutes to an hour each are registered: only with
// MPSTOPO_BENCH_LONG=1 (or 2), so that a plain run of mpstopo_bench stays a few minutes; and the
// few sizes that take most of the machine's memory only with MPSTOPO_BENCH_LONG=2.
#pragma once

#include <cstdlib>
#include <string>

inline bool long_runs() {
  const char* v = std::getenv("MPSTOPO_BENCH_LONG");
  return v && (std::string(v) == "1" || std::string(v) == "2");
}

inline bool largest_runs() {
  const char* v = std::getenv("MPSTOPO_BENCH_LONG");
  return v && std::string(v) == "2";
}
