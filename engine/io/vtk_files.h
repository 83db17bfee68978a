// ParaView files: the state of a body as a VTK unstructured grid (.vtu), in pieces with a parallel
// file (.pvtu) when several processes write it, and a collection of such files over time or stages
// (.pvd).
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

// The body as one cell per particle in the reference configuration, a square (VTK_PIXEL) on the
// square lattice and a cube (VTK_VOXEL) on the cubic one, of side l0, the corners shared between
// neighbouring cells. Cell data: displacement, rotation (one component, or the rotation vector's
// three), von_mises, hydrostatic, role (ParticleRole), birth_stage. Point data: displacement, the
// mean of the cells that meet at the corner, so that Warp By Vector shows the deformed shape.
// Field data: spacing. Appended binary data, zlib-compressed: a 10^6-particle file is tens of MB.
template <class Real, int Dimension>
void write_vtu(const std::filesystem::path& file, const Body<Real, Dimension>& body);

// One piece of a body that several processes write together (a run across MPI ranks): the cells
// `cells` of `body` (indices into its columns), in write_vtu's format; a corner's displacement is
// the mean over every cell of the body that meets it, in this piece or another, so that the pieces
// join without a seam.
template <class Real, int Dimension>
void write_vtu_piece(const std::filesystem::path& file, const Body<Real, Dimension>& body,
                     const std::vector<std::size_t>& cells);
// The parallel file (.pvtu) that ParaView opens as one grid: the pieces' names, relative to its
// folder, each written by write_vtu_piece on a body of this dimension.
template <int Dimension>
void write_pvtu(const std::filesystem::path& file, const std::vector<std::string>& pieces);

// A ParaView collection of (time or stage, file) pairs.
void write_pvd(const std::filesystem::path& file, const std::vector<std::pair<double, std::string>>& entries);

}  // namespace mpstopo
