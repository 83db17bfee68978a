#include "engine/io/vtk_files.h"

#include <tbb/parallel_for.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "engine/io/output_file.h"
#include "engine/io/results_io.h"
#include "engine/model/lattice_body.h"

namespace mpstopo {
namespace {

template <class T>
const char* vtk_type();
template <>
const char* vtk_type<double>() {
  return "Float64";
}
template <>
const char* vtk_type<std::int64_t>() {
  return "Int64";
}
template <>
const char* vtk_type<std::int32_t>() {
  return "Int32";
}
template <>
const char* vtk_type<std::uint8_t>() {
  return "UInt8";
}

// The arrays of one piece in VTK's appended "raw" encoding, compressed as vtkZLibDataCompressor
// reads it: per array a UInt64 header (number of blocks, block size, size of the last block,
// then each block's compressed size) followed by the compressed blocks. The XML names each
// array with its offset into the appended section.
class AppendedArrays {
 public:
  // Compresses `values` and frees them: a 10^6-cell file holds each array only until it is packed.
  template <class T>
  std::string add(const std::string& name, int components, std::vector<T>& values) {
    const std::size_t offset = data_.size();
    compress(reinterpret_cast<const unsigned char*>(values.data()), values.size() * sizeof(T));
    std::vector<T>().swap(values);
    return "<DataArray type=\"" + std::string(vtk_type<T>()) + "\" Name=\"" + name +
           "\" NumberOfComponents=\"" + std::to_string(components) + "\" format=\"appended\" offset=\"" +
           std::to_string(offset) + "\"/>\n";
  }
  const std::string& data() const { return data_; }

 private:
  static constexpr std::size_t block = std::size_t(1) << 16;

  void compress(const unsigned char* bytes, std::size_t size) {
    const std::size_t blocks = size == 0 ? 0 : (size + block - 1) / block;
    std::vector<std::uint64_t> header{blocks, block, size == 0 ? 0 : size - (blocks - 1) * block};
    // Each block compressed on its own (as the format has it), the blocks in parallel, appended
    // in order: the same bytes as one after the other.
    std::vector<std::vector<unsigned char>> compressed(blocks);
    std::atomic<bool> failed{false};
    tbb::parallel_for(std::size_t(0), blocks, [&](std::size_t b) {
      const std::size_t length = std::min(block, size - b * block);
      std::vector<unsigned char>& buffer = compressed[b];
      buffer.resize(compressBound(uLong(length)));
      uLongf out = uLongf(buffer.size());
      // Level 1: the files are written while the optimiser waits; the higher levels gained
      // little on these arrays.
      if (compress2(buffer.data(), &out, bytes + b * block, uLong(length), 1) != Z_OK) failed = true;
      buffer.resize(out);
    });
    if (failed) throw std::runtime_error("zlib compress2 failed");
    std::size_t total = 0;
    for (const auto& c : compressed) header.push_back(c.size()), total += c.size();
    // Grown to its size at once: doubling would hold up to twice the data.
    data_.reserve(data_.size() + header.size() * sizeof(std::uint64_t) + total);
    data_.append(reinterpret_cast<const char*>(header.data()), header.size() * sizeof(std::uint64_t));
    for (auto& c : compressed) {
      data_.append(reinterpret_cast<const char*>(c.data()), c.size());
      std::vector<unsigned char>().swap(c);
    }
  }

  std::string data_;
};

// The file's head up to and including the point data (the corners' displacements).
std::string grid_head(double l0, std::size_t corners, std::size_t cells, AppendedArrays& arrays,
                      std::vector<double>& corner_u) {
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" "
      "compressor=\"vtkZLibDataCompressor\">\n<UnstructuredGrid>\n<FieldData>\n"
      "<DataArray type=\"Float64\" Name=\"spacing\" NumberOfTuples=\"1\" format=\"ascii\">" +
      shortest_text(l0) + "</DataArray>\n</FieldData>\n";
  xml += "<Piece NumberOfPoints=\"" + std::to_string(corners) + "\" NumberOfCells=\"" +
         std::to_string(cells) + "\">\n";
  xml +=
      "<PointData Vectors=\"displacement\">\n" + arrays.add("displacement", 3, corner_u) + "</PointData>\n";
  return xml;
}

// After the cell data: the points and cells, then the appended arrays; the file written whole.
void write_grid(const std::filesystem::path& file, std::string& xml, AppendedArrays& arrays,
                std::vector<double>& points, std::vector<std::int64_t>& connectivity,
                std::vector<std::int64_t>& offsets, std::vector<std::uint8_t>& types) {
  xml += "</CellData>\n<Points>\n" + arrays.add("points", 3, points) + "</Points>\n<Cells>\n";
  xml += arrays.add("connectivity", 1, connectivity);
  xml += arrays.add("offsets", 1, offsets);
  xml += arrays.add("types", 1, types);
  xml += "</Cells>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  out << xml;
  out.write(arrays.data().data(), std::streamsize(arrays.data().size()));
  out << "\n</AppendedData>\n</VTKFile>\n";
  file_out.commit();
}

// What a particle is besides material: the highest of its roles (a loaded support is a support).
template <int Dimension>
ParticleRole role_of(std::uint8_t flags) {
  using F = ParticleFlags<Dimension>;
  if (flags & F::support) return ParticleRole::support;
  if (flags & F::loaded) return ParticleRole::load;
  if (flags & F::frozen) return ParticleRole::frozen;
  return ParticleRole::design;
}

template <class Real, int Dimension>
void write_piece(const std::filesystem::path& file, const Body<Real, Dimension>& body,
                 const std::vector<std::size_t>* selection) {
  using L = Lattice<Body<Real, Dimension>>;
  constexpr std::size_t per_cell = std::size_t(1) << Dimension;  // a cell's corners
  const auto& p = body.particles;
  const std::size_t n = selection ? selection->size() : body.size();
  const auto particle = [&](std::size_t c) { return selection ? (*selection)[c] : c; };
  const double l0 = body.spacing();

  // Corners numbered in the order the cells first reach them, found on a dense grid of the
  // cells' bounding box (a hash table of 4 n lookups took a second at 10^6 cells).
  LatticeCell lo{0, 0, 0}, hi{-1, -1, -1};
  if (n > 0) cell_bounds(body, n, particle, lo, hi);
  const std::size_t wx = std::size_t(std::int64_t(hi.i) - lo.i + 2),
                    wy = std::size_t(std::int64_t(hi.j) - lo.j + 2),
                    wz = Dimension == 3 ? std::size_t(std::int64_t(hi.k) - lo.k + 2) : 1;
  std::vector<std::int64_t> corner_id(n > 0 ? wx * wy * wz : 0, -1);
  const auto slot = [&](const LatticeCell& c) -> std::int64_t* {
    if (corner_id.empty() || c.i < lo.i || c.j < lo.j || c.k < lo.k ||
        std::size_t(std::int64_t(c.i) - lo.i) >= wx || std::size_t(std::int64_t(c.j) - lo.j) >= wy ||
        std::size_t(std::int64_t(c.k) - lo.k) >= wz)
      return nullptr;
    return &corner_id[(std::size_t(c.k - lo.k) * wy + std::size_t(c.j - lo.j)) * wx +
                      std::size_t(c.i - lo.i)];
  };
  // VTK_PIXEL's and VTK_VOXEL's order of the corners: x fastest, then y, then z.
  const auto corner_of = [](const LatticeCell& c, std::size_t v) {
    return LatticeCell{c.i + int(v & 1), c.j + int((v >> 1) & 1),
                       Dimension == 3 ? c.k + int((v >> 2) & 1) : 0};
  };
  std::vector<LatticeCell> corner_at;
  std::vector<std::int64_t> connectivity(per_cell * n), offsets(n);
  for (std::size_t c = 0; c < n; ++c) {
    const LatticeCell at = L::cell(p, particle(c));
    for (std::size_t v = 0; v < per_cell; ++v) {
      const LatticeCell corner = corner_of(at, v);
      std::int64_t& id = *slot(corner);
      if (id < 0) id = std::int64_t(corner_at.size()), corner_at.push_back(corner);
      connectivity[per_cell * c + v] = id;
    }
    offsets[c] = std::int64_t(per_cell * (c + 1));
  }
  const std::size_t corners = corner_at.size();
  std::vector<double> points(3 * corners), corner_u(3 * corners, 0.0);
  for (std::size_t c = 0; c < corners; ++c)
    points[3 * c] = corner_at[c].i * l0, points[3 * c + 1] = corner_at[c].j * l0,
               points[3 * c + 2] = corner_at[c].k * l0;
  std::vector<LatticeCell>().swap(corner_at);
  const auto displacement = [&](std::size_t q) {
    if constexpr (Dimension == 3)
      return std::array<double, 3>{double(p.ux[q]), double(p.uy[q]), double(p.uz[q])};
    else
      return std::array<double, 3>{double(p.ux[q]), double(p.uy[q]), 0.0};
  };
  // A corner's displacement is the mean of every cell of the body that meets it, of this piece or
  // another, so that the pieces of one body join without a seam.
  std::vector<int> cells_at(corners, 0);
  for (std::size_t q = 0; q < body.size(); ++q) {
    const LatticeCell at = L::cell(p, q);
    const std::array<double, 3> u = displacement(q);
    for (std::size_t v = 0; v < per_cell; ++v) {
      const std::int64_t* id = slot(corner_of(at, v));
      if (!id || *id < 0) continue;
      const std::size_t c = std::size_t(*id);
      for (std::size_t a = 0; a < 3; ++a) corner_u[3 * c + a] += u[a];
      ++cells_at[c];
    }
  }
  for (std::size_t c = 0; c < corners; ++c)
    for (std::size_t a = 0; a < 3; ++a) corner_u[3 * c + a] /= cells_at[c];
  std::vector<std::int64_t>().swap(corner_id);
  std::vector<int>().swap(cells_at);

  constexpr std::size_t rotations = Dimension == 3 ? 3 : 1;
  std::vector<double> u(3 * n), rotation(rotations * n), von_mises(n), hydrostatic(n);
  std::vector<std::uint8_t> role(n), types(n, Dimension == 3 ? 11 : 8);  // VTK_VOXEL, VTK_PIXEL
  std::vector<std::int32_t> birth(n);
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t q = particle(c);
    const std::array<double, 3> uq = displacement(q);
    for (std::size_t a = 0; a < 3; ++a) u[3 * c + a] = uq[a];
    if constexpr (Dimension == 3)
      rotation[3 * c] = double(p.tx[q]), rotation[3 * c + 1] = double(p.ty[q]),
                   rotation[3 * c + 2] = double(p.tz[q]);
    else
      rotation[c] = double(p.theta[q]);
    von_mises[c] = double(p.von_mises[q]), hydrostatic[c] = double(p.sigma_m[q]);
    role[c] = std::uint8_t(role_of<Dimension>(p.flags[q]));
    birth[c] = p.birth_stage[q];
  }

  AppendedArrays arrays;
  std::string xml = grid_head(l0, corners, n, arrays, corner_u);
  xml += "<CellData Vectors=\"displacement\" Scalars=\"von_mises\">\n";
  xml += arrays.add("displacement", 3, u);
  xml += arrays.add("rotation", int(rotations), rotation);
  xml += arrays.add("von_mises", 1, von_mises);
  xml += arrays.add("hydrostatic", 1, hydrostatic);
  xml += arrays.add("role", 1, role);
  xml += arrays.add("birth_stage", 1, birth);
  write_grid(file, xml, arrays, points, connectivity, offsets, types);
}

}  // namespace

ParticleRole particle_role(std::uint8_t flags) { return role_of<2>(flags); }

template <class Real, int Dimension>
void write_vtu(const std::filesystem::path& file, const Body<Real, Dimension>& body) {
  write_piece(file, body, nullptr);
}

template <class Real, int Dimension>
void write_vtu_piece(const std::filesystem::path& file, const Body<Real, Dimension>& body,
                     const std::vector<std::size_t>& cells) {
  write_piece(file, body, &cells);
}

template <int Dimension>
void write_pvtu(const std::filesystem::path& file, const std::vector<std::string>& pieces) {
  // The arrays of every piece, as write_piece writes them.
  const auto array = [](const char* type, const char* name, int components) {
    return std::string("<PDataArray type=\"") + type + "\" Name=\"" + name + "\" NumberOfComponents=\"" +
           std::to_string(components) + "\"/>\n";
  };
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" "
         "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PUnstructuredGrid GhostLevel=\"0\">\n"
      << "<PPointData Vectors=\"displacement\">\n"
      << array("Float64", "displacement", 3) << "</PPointData>\n"
      << "<PCellData Vectors=\"displacement\" Scalars=\"von_mises\">\n"
      << array("Float64", "displacement", 3) << array("Float64", "rotation", Dimension == 3 ? 3 : 1)
      << array("Float64", "von_mises", 1) << array("Float64", "hydrostatic", 1) << array("UInt8", "role", 1)
      << array("Int32", "birth_stage", 1) << "</PCellData>\n<PPoints>\n"
      << array("Float64", "points", 3) << "</PPoints>\n";
  for (const std::string& piece : pieces) out << "<Piece Source=\"" << piece << "\"/>\n";
  out << "</PUnstructuredGrid>\n</VTKFile>\n";
  file_out.commit();
}

void write_pvd(const std::filesystem::path& file,
               const std::vector<std::pair<double, std::string>>& entries) {
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, name] : entries)
    out << "<DataSet timestep=\"" << shortest_text(t) << "\" file=\"" << name << "\"/>\n";
  out << "</Collection>\n</VTKFile>\n";
  file_out.commit();
}

template void write_vtu(const std::filesystem::path&, const Body<float, 2>&);
template void write_vtu(const std::filesystem::path&, const Body<double, 2>&);
template void write_vtu(const std::filesystem::path&, const Body<float, 3>&);
template void write_vtu(const std::filesystem::path&, const Body<double, 3>&);
template void write_vtu_piece(const std::filesystem::path&, const Body<float, 2>&,
                              const std::vector<std::size_t>&);
template void write_vtu_piece(const std::filesystem::path&, const Body<double, 2>&,
                              const std::vector<std::size_t>&);
template void write_vtu_piece(const std::filesystem::path&, const Body<float, 3>&,
                              const std::vector<std::size_t>&);
template void write_vtu_piece(const std::filesystem::path&, const Body<double, 3>&,
                              const std::vector<std::size_t>&);
template void write_pvtu<2>(const std::filesystem::path&, const std::vector<std::string>&);
template void write_pvtu<3>(const std::filesystem::path&, const std::vector<std::string>&);

}  // namespace mpstopo
