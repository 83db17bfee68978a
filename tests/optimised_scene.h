// A scene's design as `mpstopo optimize` makes it, without its files: the full domain built, the
// frozen cells marked, optimised with the scene's settings.
#pragma once

#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/optimize/optimizer.h"

namespace mpstopo::test {

// The final design's body; the run's result in `result` if given.
inline Body<double, 2> optimised(const Scene& s, OptimizeResult* result = nullptr) {
  Body<double, 2> body = build_body<double>(s);
  const OptimizeSettings& o = optimize_settings_of(s);
  const DesignDomain domain(body, o.frozen);
  domain.mark_frozen(body);
  const OptimizeResult r = optimize(body, domain, o, s.solver.statics);
  if (result) *result = r;
  return body;
}

}  // namespace mpstopo::test
