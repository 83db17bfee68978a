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

}  // namespace

ParticleRole particle_role(std::uint8_t flags) {
  if (flags & (fixed_x | fixed_y | fixed_rotation)) return ParticleRole::support;
  if (flags & loaded) return ParticleRole::load;
  if (flags & frozen) return ParticleRole::frozen;
  return ParticleRole::design;
}

template <class Real>
void write_vtu(const std::filesystem::path& file, const Body<Real, 2>& body) {
  const auto& p = body.particles;
  const std::size_t n = body.size();
  const double l0 = body.spacing();

  // Corners numbered in the order the cells first reach them, found on a dense grid of the
  // cells' bounding box (a hash table of 4 n lookups took a second at 10^6 cells).
  std::int32_t imin = 0, imax = -1, jmin = 0, jmax = -1;
  if (n > 0) {
    imin = *std::min_element(p.i.begin(), p.i.end()), imax = *std::max_element(p.i.begin(), p.i.end());
    jmin = *std::min_element(p.j.begin(), p.j.end()), jmax = *std::max_element(p.j.begin(), p.j.end());
  }
  const std::size_t grid_width = std::size_t(std::int64_t(imax) - imin + 2);
  std::vector<std::int64_t> corner_id(n > 0 ? grid_width * std::size_t(std::int64_t(jmax) - jmin + 2) : 0,
                                      -1);
  std::vector<std::int32_t> corner_i, corner_j;
  std::vector<std::int64_t> connectivity(4 * n), offsets(n);
  const auto corner = [&](std::int32_t i, std::int32_t j) {
    std::int64_t& id = corner_id[std::size_t(j - jmin) * grid_width + std::size_t(i - imin)];
    if (id < 0) id = std::int64_t(corner_i.size()), corner_i.push_back(i), corner_j.push_back(j);
    return id;
  };
  for (std::size_t q = 0; q < n; ++q) {
    // VTK_PIXEL's order: (x0, y0), (x1, y0), (x0, y1), (x1, y1).
    connectivity[4 * q + 0] = corner(p.i[q], p.j[q]);
    connectivity[4 * q + 1] = corner(p.i[q] + 1, p.j[q]);
    connectivity[4 * q + 2] = corner(p.i[q], p.j[q] + 1);
    connectivity[4 * q + 3] = corner(p.i[q] + 1, p.j[q] + 1);
    offsets[q] = std::int64_t(4 * (q + 1));
  }
  const std::size_t corners = corner_i.size();
  std::vector<double> points(3 * corners), corner_u(3 * corners, 0.0);
  std::vector<int> cells_at(corners, 0);
  for (std::size_t c = 0; c < corners; ++c)
    points[3 * c] = corner_i[c] * l0, points[3 * c + 1] = corner_j[c] * l0;
  std::vector<double> u(3 * n), rotation(n), von_mises(n), hydrostatic(n);
  std::vector<std::uint8_t> role(n), types(n, 8);  // VTK_PIXEL
  std::vector<std::int32_t> birth(p.birth_stage.begin(), p.birth_stage.end());
  for (std::size_t q = 0; q < n; ++q) {
    u[3 * q] = double(p.ux[q]), u[3 * q + 1] = double(p.uy[q]), u[3 * q + 2] = 0;
    rotation[q] = double(p.theta[q]), von_mises[q] = double(p.von_mises[q]),
    hydrostatic[q] = double(p.sigma_m[q]);
    role[q] = std::uint8_t(particle_role(p.flags[q]));
    for (int k = 0; k < 4; ++k) {
      const std::size_t c = std::size_t(connectivity[4 * q + k]);
      corner_u[3 * c] += u[3 * q], corner_u[3 * c + 1] += u[3 * q + 1], ++cells_at[c];
    }
  }
  for (std::size_t c = 0; c < corners; ++c)
    corner_u[3 * c] /= cells_at[c], corner_u[3 * c + 1] /= cells_at[c];
  std::vector<std::int64_t>().swap(corner_id);
  std::vector<int>().swap(cells_at);

  AppendedArrays arrays;
  std::string xml = grid_head(l0, corners, n, arrays, corner_u);
  xml += "<CellData Vectors=\"displacement\" Scalars=\"von_mises\">\n";
  xml += arrays.add("displacement", 3, u);
  xml += arrays.add("rotation", 1, rotation);
  xml += arrays.add("von_mises", 1, von_mises);
  xml += arrays.add("hydrostatic", 1, hydrostatic);
  xml += arrays.add("role", 1, role);
  xml += arrays.add("birth_stage", 1, birth);
  write_grid(file, xml, arrays, points, connectivity, offsets, types);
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

template <class Real>
void write_vtu(const std::filesystem::path& file, const Body<Real, 3>& body) {
  const auto& p = body.particles;
  const std::size_t n = body.size();
  const double l0 = body.spacing();
  // Corners numbered in the order the cells first reach them, on a dense grid of the bounding box.
  std::int32_t lo[3] = {0, 0, 0}, hi[3] = {-1, -1, -1};
  const Column<std::int32_t>* cell[3] = {&p.i, &p.j, &p.k};
  if (n > 0)
    for (int a = 0; a < 3; ++a)
      lo[a] = *std::min_element(cell[a]->begin(), cell[a]->end()),
      hi[a] = *std::max_element(cell[a]->begin(), cell[a]->end());
  const std::size_t wx = std::size_t(std::int64_t(hi[0]) - lo[0] + 2),
                    wy = std::size_t(std::int64_t(hi[1]) - lo[1] + 2);
  const std::size_t wz = std::size_t(std::int64_t(hi[2]) - lo[2] + 2);
  std::vector<std::int64_t> corner_id(n > 0 ? wx * wy * wz : 0, -1);
  std::vector<std::array<std::int32_t, 3>> corner_at;
  std::vector<std::int64_t> connectivity(8 * n), offsets(n);
  const auto corner = [&](std::int32_t i, std::int32_t j, std::int32_t k) {
    std::int64_t& id =
        corner_id[(std::size_t(k - lo[2]) * wy + std::size_t(j - lo[1])) * wx + std::size_t(i - lo[0])];
    if (id < 0) id = std::int64_t(corner_at.size()), corner_at.push_back({i, j, k});
    return id;
  };
  for (std::size_t q = 0; q < n; ++q) {
    // VTK_VOXEL's order: x fastest, then y, then z.
    for (int c = 0; c < 8; ++c)
      connectivity[8 * q + std::size_t(c)] =
          corner(p.i[q] + (c & 1), p.j[q] + ((c >> 1) & 1), p.k[q] + ((c >> 2) & 1));
    offsets[q] = std::int64_t(8 * (q + 1));
  }
  const std::size_t corners = corner_at.size();
  std::vector<double> points(3 * corners), corner_u(3 * corners, 0.0);
  std::vector<int> cells_at(corners, 0);
  for (std::size_t c = 0; c < corners; ++c)
    for (int a = 0; a < 3; ++a) points[3 * c + std::size_t(a)] = corner_at[c][std::size_t(a)] * l0;
  std::vector<double> u(3 * n), rotation(3 * n), von_mises(n), hydrostatic(n);
  std::vector<std::uint8_t> role(n), types(n, 11);  // VTK_VOXEL
  for (std::size_t q = 0; q < n; ++q) {
    u[3 * q] = double(p.ux[q]), u[3 * q + 1] = double(p.uy[q]), u[3 * q + 2] = double(p.uz[q]);
    rotation[3 * q] = double(p.tx[q]), rotation[3 * q + 1] = double(p.ty[q]),
                 rotation[3 * q + 2] = double(p.tz[q]);
    von_mises[q] = double(p.von_mises[q]), hydrostatic[q] = double(p.sigma_m[q]);
    const std::uint8_t f = p.flags[q];
    role[q] = std::uint8_t((f & ParticleFlags<3>::support)  ? ParticleRole::support
                           : (f & ParticleFlags<3>::loaded) ? ParticleRole::load
                           : (f & ParticleFlags<3>::frozen) ? ParticleRole::frozen
                                                            : ParticleRole::design);
    for (int k = 0; k < 8; ++k) {
      const std::size_t c = std::size_t(connectivity[8 * q + std::size_t(k)]);
      for (int a = 0; a < 3; ++a) corner_u[3 * c + std::size_t(a)] += u[3 * q + std::size_t(a)];
      ++cells_at[c];
    }
  }
  for (std::size_t c = 0; c < corners; ++c)
    for (int a = 0; a < 3; ++a) corner_u[3 * c + std::size_t(a)] /= cells_at[c];
  std::vector<std::int64_t>().swap(corner_id);

  AppendedArrays arrays;
  std::string xml = grid_head(l0, corners, n, arrays, corner_u);
  xml += "<CellData Vectors=\"displacement\" Scalars=\"von_mises\">\n";
  xml += arrays.add("displacement", 3, u);
  xml += arrays.add("rotation", 3, rotation);
  xml += arrays.add("von_mises", 1, von_mises);
  xml += arrays.add("hydrostatic", 1, hydrostatic);
  xml += arrays.add("role", 1, role);
  write_grid(file, xml, arrays, points, connectivity, offsets, types);
}

template void write_vtu(const std::filesystem::path&, const Body<float, 3>&);
template void write_vtu(const std::filesystem::path&, const Body<double, 3>&);
template void write_vtu(const std::filesystem::path&, const Body<float, 2>&);
template void write_vtu(const std::filesystem::path&, const Body<double, 2>&);

}  // namespace mpstopo
