#include "engine/io/results_io.h"

#include <cstdio>
#include <stdexcept>

#include "engine/io/output_file.h"

namespace mpstopo {

// The fewest significant digits (9 to 17) that read back to the same double.
std::string shortest_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  double back = 0;
  for (int digits = 9; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    std::sscanf(buf, "%lf", &back);
    if (back == v) break;
  }
  return buf;
}

void ensure_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw EnvironmentError(dir.string() + ": cannot create the output directory" +
                           (ec ? " (" + ec.message() + ")" : ""));
}

template <class Real>
void write_particles_csv(const std::filesystem::path& file, const Body<Real>& body) {
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  const auto& p = body.particles;
  out << "i,j,x0,y0,ux,uy,rotation,von_mises,hydrostatic\n";
  for (std::size_t q = 0; q < body.size(); ++q)
    out << p.i[q] << ',' << p.j[q] << ',' << shortest_text(body.x0(q)) << ',' << shortest_text(body.y0(q))
        << ',' << shortest_text(p.ux[q]) << ',' << shortest_text(p.uy[q]) << ',' << shortest_text(p.theta[q])
        << ',' << shortest_text(p.von_mises[q]) << ',' << shortest_text(p.sigma_m[q]) << '\n';
  file_out.commit();
}

void write_probes_csv(const std::filesystem::path& file, const std::vector<ProbeSelection>& probes,
                      const ProbeHistory& history) {
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  out << "time";
  for (const auto& probe : probes) out << ',' << probe.name << "_ux," << probe.name << "_uy";
  out << '\n';
  for (std::size_t s = 0; s < history.time.size(); ++s) {
    out << shortest_text(history.time[s]);
    for (const auto& d : history.displacement[s])
      out << ',' << shortest_text(d[0]) << ',' << shortest_text(d[1]);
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

template void write_particles_csv(const std::filesystem::path&, const Body<float>&);
template void write_particles_csv(const std::filesystem::path&, const Body<double>&);

}  // namespace mpstopo
