// The closed surface of a set of cells of the cubic lattice: every face between a cell and an
// empty cell, two triangles a face, counter-clockwise seen from outside (outward normals).
//
// Where two cells meet only along an edge (the other two cells around it empty), four faces share
// that edge and a mesh reader sees it as not manifold. There each cell's two faces get a point of
// their own in place of the edge's middle, moved split_offset l0 into the cell, and are drawn as
// fans from their centres: each cell's side of the edge becomes two edges of its own two faces.
// So every edge of the result has exactly two triangles, in opposite directions, and the enclosed
// volume is the cells' less at most split_offset l0^3 / 2 a split edge. (Cells meeting at a corner
// only share a vertex, not an edge: the surface touches itself there, as the cells do.)
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace mpstopo {

struct SurfaceTriangle {
  std::array<std::array<double, 3>, 3> vertex;  // m
  std::array<double, 3> normal;                 // outward, unit
};

// How far the point of a split edge moves into its cell, in l0: small beside a cell, large beside
// the rounding of a float coordinate (an STL's) of a part a metre across with cells of a millimetre.
inline constexpr double split_offset = 1e-3;

struct CellSurface {
  std::vector<SurfaceTriangle> triangles;
  std::size_t split_edges = 0;  // edges of four faces, split into two
};

// The faces of each cell that no neighbour covers: bit d of the result for cell c says that the
// cell beside c across face d (-x, +x, -y, +y, -z, +z) is empty. Throws std::invalid_argument for a
// cell listed twice or columns of different lengths.
std::vector<std::uint8_t> surface_faces(std::span<const std::int32_t> i, std::span<const std::int32_t> j,
                                        std::span<const std::int32_t> k);

// Cell (i[c], j[c], k[c]) spans [i l0, (i + 1) l0] x [j l0, (j + 1) l0] x [k l0, (k + 1) l0]. Each
// cell at most once. The triangles come in the cells' order, faces -x, +x, -y, +y, -z, +z.
CellSurface cell_surface(const std::vector<std::int32_t>& i, const std::vector<std::int32_t>& j,
                         const std::vector<std::int32_t>& k, double spacing);

}  // namespace mpstopo
