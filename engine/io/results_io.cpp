#include "engine/io/results_io.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/io/output_file.h"

namespace mpstopo {

// The fewest significant digits (9 to 17) that read back to the same double, as %.Ng prints it.
// That N is the larger of 9 and the digits of the shortest text that reads back (the shortest
// round trip, which std::to_chars finds in one call): with fewer digits than 9 the correctly
// rounded 9 digits are the shortest ones and zeros (the shortest lies within half a double's
// spacing of the value, far inside a rounding interval of 9 digits), which %g drops; with more,
// the correctly rounded k digits are at least as close to the value as any k digits that read
// back. So the text is that of the loop of snprintf and sscanf over N = 9 .. 17 it replaces, the
// same bytes, at a ninth of the calls or fewer.
std::size_t shortest_text(double v, char* out) {
  char digits[40];
  const auto shortest = std::to_chars(digits, digits + sizeof digits, v, std::chars_format::scientific);
  int count = 0;
  for (const char* c = digits; c < shortest.ptr && *c != 'e'; ++c) count += *c >= '0' && *c <= '9';
  const int precision = std::max(9, count);
  return std::size_t(std::to_chars(out, out + 32, v, std::chars_format::general, precision).ptr - out);
}

std::string shortest_text(double v) {
  char buf[32];
  return std::string(buf, shortest_text(v, buf));
}

void ensure_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw EnvironmentError(dir.string() + ": cannot create the output directory" +
                           (ec ? " (" + ec.message() + ")" : ""));
}

namespace {

// Appends numbers to one row of text: integers as they are, reals as their shortest text.
class RowText {
 public:
  explicit RowText(std::string& s) : s_(s) {}
  void put(std::int32_t v, char end = ',') {
    s_.append(buf_, std::size_t(std::to_chars(buf_, buf_ + sizeof buf_, v).ptr - buf_));
    s_.push_back(end);
  }
  void put(double v, char end = ',') {
    s_.append(buf_, shortest_text(v, buf_));
    s_.push_back(end);
  }

 private:
  std::string& s_;
  char buf_[32];
};

// The header, then row(text, q) for every particle q. Rows are formatted into one buffer a chunk
// of particles, 64 chunks at a time in parallel, written in order: the text of a 10^6-particle
// file is never held whole (120 MB).
template <class Row>
void write_rows(const std::filesystem::path& file, const char* header, std::size_t n, const Row& row) {
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  out << header;
  const std::size_t chunk = 4096, batch = 64;
  std::vector<std::string> text(batch);
  for (std::size_t first = 0; first < n; first += chunk * batch) {
    tbb::parallel_for(std::size_t(0), batch, [&](std::size_t c) {
      std::string& s = text[c];
      s.clear();
      RowText t(s);
      const std::size_t begin = std::min(n, first + c * chunk), end = std::min(n, begin + chunk);
      for (std::size_t q = begin; q < end; ++q) row(t, q);
    });
    for (const std::string& s : text) out.write(s.data(), std::streamsize(s.size()));
  }
  file_out.commit();
}

}  // namespace

template <class Real>
void write_particles_csv(const std::filesystem::path& file, const Body<Real, 2>& body) {
  const auto& p = body.particles;
  write_rows(file, "i,j,x0,y0,ux,uy,rotation,von_mises,hydrostatic\n", body.size(),
             [&](RowText& t, std::size_t q) {
               t.put(p.i[q]), t.put(p.j[q]), t.put(body.x0(q)), t.put(body.y0(q)), t.put(double(p.ux[q])),
                   t.put(double(p.uy[q]));
               t.put(double(p.theta[q])), t.put(double(p.von_mises[q])), t.put(double(p.sigma_m[q]), '\n');
             });
}

template <class Real>
void write_particles_csv(const std::filesystem::path& file, const Body<Real, 3>& body) {
  const auto& p = body.particles;
  write_rows(file, "i,j,k,x0,y0,z0,ux,uy,uz,rotation_x,rotation_y,rotation_z,von_mises,hydrostatic\n",
             body.size(), [&](RowText& t, std::size_t q) {
               t.put(p.i[q]), t.put(p.j[q]), t.put(p.k[q]);
               t.put(body.x0(q)), t.put(body.y0(q)), t.put(body.z0(q));
               t.put(double(p.ux[q])), t.put(double(p.uy[q])), t.put(double(p.uz[q]));
               t.put(double(p.tx[q])), t.put(double(p.ty[q])), t.put(double(p.tz[q]));
               t.put(double(p.von_mises[q])), t.put(double(p.sigma_m[q]), '\n');
             });
}

void write_probes_csv(const std::filesystem::path& file, const std::vector<ProbeSelection>& probes,
                      const ProbeHistory& history) {
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  out << "time";
  const bool solid = history.components == 3;
  for (const auto& probe : probes) {
    out << ',' << probe.name << "_ux," << probe.name << "_uy";
    if (solid) out << ',' << probe.name << "_uz";
  }
  out << '\n';
  for (std::size_t s = 0; s < history.time.size(); ++s) {
    out << shortest_text(history.time[s]);
    for (const auto& d : history.displacement[s]) {
      out << ',' << shortest_text(d[0]) << ',' << shortest_text(d[1]);
      if (solid) out << ',' << shortest_text(d[2]);
    }
    out << '\n';
  }
  file_out.commit();
}

void write_json(const std::filesystem::path& file, const nlohmann::json& value) {
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  out << value.dump(2) << '\n';
  file_out.commit();
}

template void write_particles_csv(const std::filesystem::path&, const Body<float, 2>&);
template void write_particles_csv(const std::filesystem::path&, const Body<double, 2>&);
template void write_particles_csv(const std::filesystem::path&, const Body<float, 3>&);
template void write_particles_csv(const std::filesystem::path&, const Body<double, 3>&);

}  // namespace mpstopo
