// The checkpoint of an optimisation: `checkpoint.bin` in the output folder, written whole (an
// OutputFile) after every stage. It holds the design, every particle column bit for bit, and
// the optimiser's state (engine/optimize/optimizer.h), so that `mpstopo optimize --resume` goes
// on from the last finished stage and reaches the final design of a run that never stopped, to
// the bit.
//
// Format (little-endian, as the machine writes it): the magic line, a format number, the program
// version, the fingerprint of the scene's text, the checksums of the other files it reads (the
// domain's picture), the size of Real; then the state and the columns; then a checksum
// (engine/io/checksum.h) of everything before it. A checkpoint of another scene (any change to
// its text or to a file it reads), another version or precision, or a damaged file is refused
// with a message naming what differs.
#pragma once

#include <filesystem>

#include "engine/io/scene.h"
#include "engine/model/body.h"
#include "engine/optimize/optimizer.h"

namespace mpstopo {

inline constexpr const char* checkpoint_file_name = "checkpoint.bin";

template <class Real>
void write_checkpoint(const std::filesystem::path& file, const Scene& scene, const Body<Real, 2>& body,
                      const OptimizerState<Real>& state);

// Reads `file` into `body` (a body of the scene as build_body makes it: its columns are replaced
// and its bonds rebuilt) and `state`. Throws InputError naming the file and what is wrong.
template <class Real>
void read_checkpoint(const std::filesystem::path& file, const Scene& scene, Body<Real, 2>& body,
                     OptimizerState<Real>& state);

// The same of a design on the cubic lattice (a Body<Real, 3> and its optimiser's state).
template <class Real>
void write_checkpoint(const std::filesystem::path& file, const Scene& scene, const Body<Real, 3>& body,
                      const OptimizerState<Real, 3>& state);
template <class Real>
void read_checkpoint(const std::filesystem::path& file, const Scene& scene, Body<Real, 3>& body,
                     OptimizerState<Real, 3>& state);

}  // namespace mpstopo
