// Why an optimisation stops (engine/optimize/optimizer.h gives each rule): one value a reason,
// and one word a value, the word that summary.json, the messages and the checkpoint carry.
#pragma once

#include <string_view>

namespace mpstopo {

enum class StopReason {
  running,           // not stopped (yet)
  settled,           // at the target, and the rule changes nothing or the compliance settled
  repeated,          // at the target, a design already seen there
  no_better_design,  // ten stages at the target have not bettered the best design
  max_stages,        // the stage limit
  solve_failed,      // the first solve, or the next design's at every fraction of its changes
  empty,             // no design particle remains
  interrupted,       // the solver settings' interrupt flag was set during a solve
};

// "settled", "repeated", "no better design", "max_stages", "solve failed", "empty",
// "interrupted" ("" for running).
std::string_view stop_word(StopReason reason);

}  // namespace mpstopo
