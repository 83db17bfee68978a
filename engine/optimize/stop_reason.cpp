#include "engine/optimize/stop_reason.h"

#include <array>
#include <utility>

namespace mpstopo {
namespace {

constexpr std::array<std::pair<StopReason, std::string_view>, 8> words{{
    {StopReason::running, ""},
    {StopReason::settled, "settled"},
    {StopReason::repeated, "repeated"},
    {StopReason::no_better_design, "no better design"},
    {StopReason::max_stages, "max_stages"},
    {StopReason::solve_failed, "solve failed"},
    {StopReason::empty, "empty"},
    {StopReason::interrupted, "interrupted"},
}};

}  // namespace

std::string_view stop_word(StopReason reason) {
  for (const auto& [r, word] : words)
    if (r == reason) return word;
  return "";
}

}  // namespace mpstopo
