#include "engine/io/checkpoint.h"

#include <mpstopo/version.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "engine/io/checksum.h"
#include "engine/io/output_file.h"

namespace mpstopo {
namespace {

constexpr const char* magic = "mpstopo checkpoint\n";
// 2: the birth_stage column, the stage records' solver detail; 3: the best design; 4: the
// checksums of the files the scene reads, the stop reason's value.
constexpr std::uint32_t format = 4;

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put(const std::string& s) {
    put(std::uint64_t(s.size()));
    bytes.append(s);
  }
  template <class Column>
  void column(const Column& c) {
    put(std::uint64_t(c.size()));
    if (!c.empty()) bytes.append(reinterpret_cast<const char*>(c.data()), c.size() * sizeof(c[0]));
  }
  std::string bytes;
};

class Reader {
 public:
  Reader(const std::string& bytes, const std::filesystem::path& file) : bytes_(bytes), file_(file) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_.string() + ": " + what + " (remove it, or run without --resume)");
  }
  void need(std::size_t n) const {
    if (bytes_.size() - at_ < n) fail("truncated: not a whole checkpoint");
  }
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string text() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  template <class Column>
  void column(Column& c, std::size_t expected) {
    const auto n = get<std::uint64_t>();
    if (n != expected) fail("columns of different lengths: a damaged checkpoint");
    need(n * sizeof(c[0]));
    c.resize(n);
    // An empty column's data() may be null, which memcpy may not be given even for no bytes.
    if (n != 0) std::memcpy(c.data(), bytes_.data() + at_, n * sizeof(c[0]));
    at_ += n * sizeof(c[0]);
  }
  std::size_t at() const { return at_; }

 private:
  const std::string& bytes_;
  const std::filesystem::path& file_;
  std::size_t at_ = 0;
};

void put_record(Writer& w, const StageRecord& r) {
  w.put(r.stage), w.put(r.mass_ratio);
  w.put(std::uint64_t(r.stress.count)), w.put(r.stress.mean), w.put(r.stress.std), w.put(r.stress.phi);
  w.put(r.stress.threshold);
  w.put(std::uint64_t(r.removed)), w.put(std::uint64_t(r.born)), w.put(r.ca_radius);
  w.put(r.solve_iterations), w.put(r.krylov_iterations), w.put(r.load_steps), w.put(r.solve_seconds),
      w.put(r.residual), w.put(r.converged), w.put(r.wall_seconds), w.put(r.compliance);
  w.put(std::uint64_t(r.case_compliance.size()));
  for (const double c : r.case_compliance) w.put(c);
}

StageRecord get_record(Reader& in) {
  StageRecord r;
  r.stage = in.get<int>(), r.mass_ratio = in.get<double>();
  r.stress.count = std::size_t(in.get<std::uint64_t>());
  r.stress.mean = in.get<double>(), r.stress.std = in.get<double>(), r.stress.phi = in.get<double>();
  r.stress.threshold = in.get<double>();
  r.removed = std::size_t(in.get<std::uint64_t>()), r.born = std::size_t(in.get<std::uint64_t>());
  r.ca_radius = in.get<double>();
  r.solve_iterations = in.get<long long>(), r.krylov_iterations = in.get<long long>();
  r.load_steps = in.get<int>(), r.solve_seconds = in.get<double>();
  r.residual = in.get<double>(), r.converged = in.get<bool>();
  r.wall_seconds = in.get<double>(), r.compliance = in.get<double>();
  const auto cases = in.get<std::uint64_t>();
  if (cases > 1000) in.fail("a stage record of more than 1000 load cases: a damaged checkpoint");
  for (std::uint64_t c = 0; c < cases; ++c) r.case_compliance.push_back(in.get<double>());
  return r;
}

void put_solve(Writer& w, const StaticResult& s) {
  w.put(s.converged), w.put(s.iterations), w.put(s.load_steps), w.put(s.residual);
  w.put(s.at_working_precision), w.put(s.krylov_iterations), w.put(s.direct_fallbacks);
  w.put(s.wall_seconds), w.put(s.failure), w.put(s.interrupted);
}

StaticResult get_solve(Reader& in) {
  StaticResult s;
  s.converged = in.get<bool>(), s.iterations = in.get<long long>(), s.load_steps = in.get<int>();
  s.residual = in.get<double>(), s.at_working_precision = in.get<bool>();
  s.krylov_iterations = in.get<long long>(), s.direct_fallbacks = in.get<int>();
  s.wall_seconds = in.get<double>(), s.failure = in.text(), s.interrupted = in.get<bool>();
  return s;
}

}  // namespace

namespace {

template <class Real, int Dimension>
void write_lattice_checkpoint(const std::filesystem::path& file, const Scene& scene,
                              const Body<Real, Dimension>& body,
                              const OptimizerState<Real, Dimension>& state) {
  Writer w;
  w.bytes = magic;
  w.put(format);
  w.put(std::string(version));
  w.put(scene.fingerprint);
  w.put(std::uint64_t(scene.inputs.size()));
  for (const InputFile& f : scene.inputs) w.put(f.checksum);
  w.put(std::uint32_t(sizeof(Real)));
  w.put(state.stage);
  w.put(std::uint64_t(state.seen_at_target.size()));
  for (const std::uint64_t h : state.seen_at_target) w.put(h);
  put_solve(w, state.solve);
  const OptimizeResult& r = state.result;
  w.put(std::uint64_t(r.history.size()));
  for (const StageRecord& rec : r.history) put_record(w, rec);
  w.put(std::uint32_t(r.stop)), w.put(r.stop_reason), w.put(r.converged), w.put(r.rejected_steps),
      w.put(r.wall_seconds);
  w.put(std::uint64_t(body.size()));
  // The columns through the one visitor of every column: none can be forgotten.
  body.particles.for_each_column([&](const auto& column) { w.column(column); });
  // The best design at the target so far.
  put_record(w, state.best_record);
  w.put(std::uint64_t(state.best.size()));
  state.best.for_each_column([&](const auto& column) { w.column(column); });
  w.put(checksum(w.bytes.data(), w.bytes.size()));
  write_file(file, w.bytes);
}

template <class Real, int Dimension>
void read_lattice_checkpoint(const std::filesystem::path& file, const Scene& scene,
                             Body<Real, Dimension>& body, OptimizerState<Real, Dimension>& state) {
  std::ifstream in_file(file, std::ios::binary);
  if (!in_file) throw InputError(file.string() + ": no checkpoint to resume from (was the run started?)");
  std::ostringstream buffer;
  buffer << in_file.rdbuf();
  const std::string bytes = buffer.str();
  Reader in(bytes, file);
  const std::size_t magic_size = std::strlen(magic);
  if (bytes.compare(0, magic_size, magic) != 0) in.fail("not an mpstopo checkpoint");
  if (bytes.size() < magic_size + sizeof(std::uint64_t)) in.fail("truncated: not a whole checkpoint");
  std::uint64_t stored_sum;
  std::memcpy(&stored_sum, bytes.data() + bytes.size() - sizeof stored_sum, sizeof stored_sum);
  if (checksum(bytes.data(), bytes.size() - sizeof stored_sum) != stored_sum)
    in.fail("its checksum does not match: a damaged checkpoint");
  in.need(magic_size);
  for (std::size_t k = 0; k < magic_size; ++k) in.get<char>();
  if (in.get<std::uint32_t>() != format) in.fail("a checkpoint of another format");
  const std::string written_by = in.text();
  if (written_by != version)
    in.fail("written by mpstopo " + written_by + ", not by this version (" + std::string(version) + ")");
  if (in.get<std::uint64_t>() != scene.fingerprint)
    in.fail("a checkpoint of another scene (or of " + scene.source + " before it was edited)");
  if (in.get<std::uint64_t>() != scene.inputs.size())
    in.fail("a checkpoint of a scene that read other files");
  for (const InputFile& f : scene.inputs)
    if (in.get<std::uint64_t>() != f.checksum)
      in.fail("a checkpoint of the scene with another " + f.path + " (it has changed since the run began)");
  if (in.get<std::uint32_t>() != sizeof(Real)) in.fail("a checkpoint of another [solver] precision");
  state = {};
  state.stage = in.get<int>();
  const auto seen = in.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < seen; ++k) state.seen_at_target.push_back(in.get<std::uint64_t>());
  state.solve = get_solve(in);
  OptimizeResult& r = state.result;
  const auto stages = in.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < stages; ++k) r.history.push_back(get_record(in));
  const auto stop = in.get<std::uint32_t>();
  if (stop > std::uint32_t(StopReason::interrupted)) in.fail("an unknown stop reason: a damaged checkpoint");
  r.stop = StopReason(stop);
  r.stop_reason = in.text(), r.converged = in.get<bool>(), r.rejected_steps = in.get<int>();
  r.wall_seconds = in.get<double>();
  const auto n = std::size_t(in.get<std::uint64_t>());
  body.particles.for_each_column([&](auto& column) { in.column(column, n); });
  state.best_record = get_record(in);
  const auto best = std::size_t(in.get<std::uint64_t>());
  state.best.for_each_column([&](auto& column) { in.column(column, best); });
  if (in.at() + sizeof stored_sum != bytes.size()) in.fail("bytes after the columns: a damaged checkpoint");
  body.rebuild_bonds();
}

}  // namespace

template <class Real>
void write_checkpoint(const std::filesystem::path& file, const Scene& scene, const Body<Real, 2>& body,
                      const OptimizerState<Real>& state) {
  write_lattice_checkpoint<Real, 2>(file, scene, body, state);
}
template <class Real>
void write_checkpoint(const std::filesystem::path& file, const Scene& scene, const Body<Real, 3>& body,
                      const OptimizerState<Real, 3>& state) {
  write_lattice_checkpoint<Real, 3>(file, scene, body, state);
}
template <class Real>
void read_checkpoint(const std::filesystem::path& file, const Scene& scene, Body<Real, 2>& body,
                     OptimizerState<Real>& state) {
  read_lattice_checkpoint<Real, 2>(file, scene, body, state);
}
template <class Real>
void read_checkpoint(const std::filesystem::path& file, const Scene& scene, Body<Real, 3>& body,
                     OptimizerState<Real, 3>& state) {
  read_lattice_checkpoint<Real, 3>(file, scene, body, state);
}

template void write_checkpoint(const std::filesystem::path&, const Scene&, const Body<float, 2>&,
                               const OptimizerState<float>&);
template void write_checkpoint(const std::filesystem::path&, const Scene&, const Body<double, 2>&,
                               const OptimizerState<double>&);
template void read_checkpoint(const std::filesystem::path&, const Scene&, Body<float, 2>&,
                              OptimizerState<float>&);
template void read_checkpoint(const std::filesystem::path&, const Scene&, Body<double, 2>&,
                              OptimizerState<double>&);
template void write_checkpoint(const std::filesystem::path&, const Scene&, const Body<float, 3>&,
                               const OptimizerState<float, 3>&);
template void write_checkpoint(const std::filesystem::path&, const Scene&, const Body<double, 3>&,
                               const OptimizerState<double, 3>&);
template void read_checkpoint(const std::filesystem::path&, const Scene&, Body<float, 3>&,
                              OptimizerState<float, 3>&);
template void read_checkpoint(const std::filesystem::path&, const Scene&, Body<double, 3>&,
                              OptimizerState<double, 3>&);

}  // namespace mpstopo
