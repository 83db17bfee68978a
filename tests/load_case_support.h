// What the load-case tests of both lattices (tests/test_load_cases.cpp, test_load_cases_3d.cpp)
// measure a design by: each case acting alone on it, solved from rest.
#pragma once

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "engine/model/energy.h"
#include "engine/model/lattice_body.h"
#include "engine/optimize/optimizer.h"
#include "engine/solve/static_solver.h"

namespace mpstopo::test {

// The body's loads replaced by those of one case. Unlike the optimiser's own, on any cell of the
// body, flagged loaded or not: a design is also judged under the other design's load.
template <class B>
void set_loads(B& body, const LoadCase& c) {
  constexpr bool solid = Lattice<B>::dimension == 3;
  auto& p = body.particles;
  std::fill(p.load_x.begin(), p.load_x.end(), 0);
  std::fill(p.load_y.begin(), p.load_y.end(), 0);
  if constexpr (solid) std::fill(p.load_z.begin(), p.load_z.end(), 0);
  for (const CellLoad& l : c.loads) {
    const std::int32_t q = find_cell(body, {l.i, l.j, solid ? l.k : 0});
    REQUIRE(q >= 0);
    p.load_x[std::size_t(q)] += l.x, p.load_y[std::size_t(q)] += l.y;
    if constexpr (solid) p.load_z[std::size_t(q)] += l.z;
  }
}

// The compliance F.u of each case acting alone on `design` (a Body of either lattice), solved from rest.
template <class B>
std::vector<double> case_compliances(const B& design, const std::vector<LoadCase>& cases,
                                     const StaticSettings& solver) {
  std::vector<double> out;
  for (const LoadCase& c : cases) {
    B b = design;
    Lattice<B>::for_each_state_column(b.particles,
                                      [](auto& column) { std::fill(column.begin(), column.end(), 0); });
    set_loads(b, c);
    REQUIRE(solve_static(b, solver).converged);
    out.push_back(load_work(b));
  }
  return out;
}

}  // namespace mpstopo::test
