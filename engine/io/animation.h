// An animated PNG (APNG) of the stage pictures: browsers and image viewers play it, and a viewer
// without APNG shows its first frame.
#pragma once

#include <filesystem>
#include <vector>

namespace mpstopo {

// Joins PNG files of one size and colour type into `file`, each frame shown `delay_ms`, the
// last one `last_delay_ms`, looping. Frames that differ from the first in size or type are left
// out; returns how many frames it holds. Throws EnvironmentError naming a file that cannot be
// read or written, InputError naming one that is not a PNG.
std::size_t write_animation(const std::filesystem::path& file,
                            const std::vector<std::filesystem::path>& frames, int delay_ms,
                            int last_delay_ms);

}  // namespace mpstopo
