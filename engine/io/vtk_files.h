// ParaView files: the state of a body as a VTK unstructured grid (.vtu) and a collection of
// such files over time or stages (.pvd).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "engine/model/body.h"

namespace mpstopo {

// Codes of the cell array "role": what a particle is besides material. Where a particle is
// several, the highest code is written (a loaded support is a support).
enum class ParticleRole : unsigned char { design = 0, frozen = 1, load = 2, support = 3 };
ParticleRole particle_role(std::uint8_t flags);

// The body as one square cell (VTK_PIXEL, side l0) per particle in the reference configuration,
// the corners shared between neighbouring cells. Cell data: displacement, rotation, von_mises,
// hydrostatic, role (ParticleRole), birth_stage. Point data: displacement, the mean of the cells
// that meet at the corner, so that Warp By Vector shows the deformed shape. Field data: spacing.
// Appended binary data, zlib-compressed: a 10^6-particle file is tens of MB.
template <class Real>
void write_vtu(const std::filesystem::path& file, const Body<Real, 2>& body);
// The same for the cubic lattice: one cube (VTK_VOXEL) per particle; the rotation has three
// components (the rotation vector).
template <class Real>
void write_vtu(const std::filesystem::path& file, const Body<Real, 3>& body);

// A ParaView collection of (time or stage, file) pairs.
void write_pvd(const std::filesystem::path& file, const std::vector<std::pair<double, std::string>>& entries);

}  // namespace mpstopo
