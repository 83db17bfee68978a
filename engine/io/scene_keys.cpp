#include "engine/io/scene_keys.h"

#include "engine/optimize/optimize_settings.h"
#include "engine/solve/dynamic_solver.h"
#include "engine/solve/static_solver.h"

namespace mpstopo {
namespace {

template <class S>
nlohmann::json echo(const SettingsSchema<S>& schema, const S& s) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& k : schema.keys) {
    const double v = k.get(s);
    if (k.sentinel && v == *k.sentinel)
      j[k.key] = k.default_text;  // a default computed later (the run's summary has the value)
    else if (k.is_words())
      j[k.key] = schema.word(k.key, int(v));
    else if (k.range.whole)
      j[k.key] = static_cast<long long>(v);
    else
      j[k.key] = v;
  }
  return j;
}

}  // namespace

const SettingsSchema<LatticeSettings>& lattice_schema() {
  using L = LatticeSettings;
  static const SettingsSchema<L> schema{
      "lattice",
      {required(number_key("spacing", &L::spacing, ValueRange::positive(), "m",
                           "l0: the side of a particle's cell")),
       number_key("influence_radius", &L::influence_radius, ValueRange::open_closed(1, 6), "",
                  "re / l0 (2: the 8 neighbours)"),
       word_key<L, SurfaceCorrection>(
           "surface_correction", &L::surface_correction,
           {{"directional", SurfaceCorrection::directional}, {"none", SurfaceCorrection::none}},
           "directional: the boundary particles' stiffness corrected (docs/MODEL.md); none: the seed model"),
       number_key(
           "dimension", &L::dimension, ValueRange::counts(2, 3), "",
           "2: the square lattice; 3: the cubic lattice, boxes [xmin, ymin, zmin, xmax, ymax, zmax]")}};
  return schema;
}

const SettingsSchema<SolverSettings>& solver_schema() {
  using S = SolverSettings;
  static const SettingsSchema<S> schema = [] {
    SettingsSchema<S> s{"solver", {}};
    s.keys.push_back(word_key<S, Analysis>(
        "analysis", &S::analysis, {{"static", Analysis::static_equilibrium}, {"dynamic", Analysis::dynamic}},
        "static equilibrium, or a dynamic run to end_time"));
    s.keys.push_back(word_key<S, Precision>(
        "precision", &S::precision,
        {{"double", Precision::double_precision}, {"float", Precision::single_precision}},
        "the particles' numbers (float: see \"Error against resolution\")"));
    s.include(static_settings_schema(), &S::statics);
    s.include(dynamic_settings_schema(), &S::dynamics);
    return s;
  }();
  return schema;
}

std::string settings_table(const std::string& table) {
  if (table == "material") return markdown_table(material_schema());
  if (table == "lattice") return markdown_table(lattice_schema());
  if (table == "solver") return markdown_table(solver_schema());
  if (table == "optimize") return markdown_table(optimize_settings_schema());
  return "";
}

std::string settings_tables() {
  std::string out;
  for (const char* table : {"material", "lattice", "solver", "optimize"})
    out += (out.empty() ? "" : "\n") + settings_table(table);
  return out;
}

nlohmann::json settings_json(const Scene& scene) {
  nlohmann::json j;
  j["material"] = echo(material_schema(), scene.material);
  j["lattice"] = echo(lattice_schema(), scene.lattice);
  j["solver"] = echo(solver_schema(), scene.solver);
  if (scene.optimize) j["optimize"] = echo(optimize_settings_schema(), *scene.optimize);
  return j;
}

std::string word_of(Analysis analysis) { return solver_schema().word("analysis", int(analysis)); }
std::string word_of(Precision precision) { return solver_schema().word("precision", int(precision)); }
std::string word_of(SurfaceCorrection correction) {
  return lattice_schema().word("surface_correction", int(correction));
}

}  // namespace mpstopo
