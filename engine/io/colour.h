// Colours of the pictures and plots.
#pragma once

#include <array>
#include <cstdint>

namespace mpstopo {

using Rgb = std::array<std::uint8_t, 3>;

// A perceptually ordered colour map (samples of viridis) at t in [0, 1].
Rgb colour_map(double t);

}  // namespace mpstopo
