// Reading a scene from TOML with messages that name the file, line, key and what was expected.
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "engine/io/checksum.h"
#include "engine/io/domain_image.h"
#include "engine/io/scene.h"
#include "engine/io/scene_keys.h"
#include "engine/optimize/optimize_settings.h"

namespace mpstopo {
namespace {

std::string describe(const toml::node& node) {
  std::ostringstream out;
  if (node.is_floating_point()) {
    // The shortest text that reads back as the same number: what the user most likely wrote.
    char buf[32];
    const double v = *node.value<double>();
    const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
    return std::string(buf, end);
  }
  if (node.is_string())
    out << '"' << node.value<std::string>().value_or("") << '"';
  else if (node.is_table())
    out << "a table";
  else if (node.is_array())
    out << "an array";
  else
    node.visit([&out](const auto& value) { out << value; });
  return out.str();
}

// Edit distance with adjacent transpositions (optimal string alignment): "poison" is 1 from
// "poisson", "tolerence" 1 from "tolerance".
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// Whether `written` is close enough to `meant` to be its misspelling.
bool near(const std::string& written, const std::string& meant) {
  const std::size_t allowed = meant.size() <= 4 ? 1 : meant.size() <= 8 ? 2 : 3;
  // The lengths alone rule out most keys, and a megabyte-long key costs nothing.
  if (written.size() > meant.size() + allowed || meant.size() > written.size() + allowed) return false;
  return edit_distance(written, meant) <= allowed;
}

// Reads the keys of one table and remembers which it read, so that a misspelt key is an error
// rather than a silently ignored setting.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string where, const std::string& file)
      : table_(table), where_(std::move(where)), file_(file) {}

  [[noreturn]] void fail(const toml::node* node, const std::string& key, const std::string& expected) const {
    std::ostringstream out;
    out << file_;
    const auto& src = node ? node->source() : table_.source();
    if (src.begin.line > 0) out << ':' << src.begin.line;
    out << ": " << qualified(key);
    if (node) out << " = " << describe(*node);
    out << ": expected " << expected;
    throw InputError(out.str());
  }

  const toml::node* find(const std::string& key) {
    seen_.insert(key);
    return table_.get(key);
  }

  // A required key is missing: if the table has an unknown key that looks like it, that key is
  // the error (misspelt), else the missing one.
  // `shown` is how the message writes the key ("[domain]" for a table), if not as itself.
  [[noreturn]] void fail_missing(const std::string& key, const std::string& expected,
                                 const std::string& shown = "") const {
    for (const auto& [k, node] : table_) {
      const std::string written(k.str());
      if (!seen_.count(written) && near(written, key)) fail_unknown(node, written, key);
    }
    fail(nullptr, shown.empty() ? key : shown,
         expected + (shown.empty() ? " (this key is required)" : " (this table is required)"));
  }

  [[noreturn]] void fail_unknown(const toml::node& node, const std::string& key,
                                 const std::string& suggestion) const {
    std::ostringstream out;
    out << file_;
    if (node.source().begin.line > 0) out << ':' << node.source().begin.line;
    const bool table = node.is_table() || (node.is_array() && node.as_array()->is_array_of_tables());
    const bool tables = node.is_array() && table;
    const auto spelt = [&](const std::string& k) {
      if (!where_.empty()) return "[" + where_ + "] " + k;
      return tables ? "[[" + k + "]]" : table ? "[" + k + "]" : k;
    };
    out << ": " << spelt(key) << ": no such " << (table && where_.empty() ? "table" : "key") << " here";
    if (!suggestion.empty())
      out << " (did you mean " << (where_.empty() ? spelt(suggestion) : suggestion) << "?)";
    else
      out << " (misspelt?)";
    throw InputError(out.str());
  }

  std::string string(const std::string& key, std::optional<std::string> fallback,
                     const std::string& expected) {
    const toml::node* node = find(key);
    if (!node) {
      if (!fallback) fail_missing(key, expected);
      return *fallback;
    }
    if (!node->is_string()) fail(node, key, expected);
    return *node->value<std::string>();
  }

  // One of a fixed set of words.
  template <class E>
  E choice(const std::string& key, E fallback, const std::vector<std::pair<std::string, E>>& options) {
    std::string expected;
    for (const auto& [word, value] : options)
      expected += (expected.empty() ? "" : " | ") + ('"' + word + '"');
    const toml::node* node = find(key);
    if (!node) return fallback;
    if (node->is_string())
      for (const auto& [word, value] : options)
        if (*node->value<std::string>() == word) return value;
    fail(node, key, "one of " + expected);
  }

  std::vector<double> numbers(const toml::node* node, const std::string& key, std::size_t count,
                              const std::string& expected) const {
    const toml::array* arr = node ? node->as_array() : nullptr;
    if (!arr || arr->size() != count) fail(node, key, expected);
    std::vector<double> out;
    for (const auto& item : *arr) {
      const auto v = item.value<double>();
      if (!item.is_number() || !v || !std::isfinite(*v)) fail(node, key, expected);
      out.push_back(*v);
    }
    return out;
  }

  Box<2> box_value(const toml::node* node, const std::string& key) const {
    if (const toml::array* arr = node ? node->as_array() : nullptr; arr && arr->size() == 6)
      fail(node, key,
           "[xmin, ymin, xmax, ymax] (a box of six numbers is a 3D scene's: [lattice] dimension = 3)");
    const auto v = numbers(node, key, 4, "[xmin, ymin, xmax, ymax] with xmin <= xmax, ymin <= ymax");
    if (v[0] > v[2] || v[1] > v[3])
      fail(node, key, "[xmin, ymin, xmax, ymax] with xmin <= xmax, ymin <= ymax");
    return {v[0], v[1], v[2], v[3]};
  }

  Box<2> box(const std::string& key) {
    const toml::node* node = find(key);
    if (!node) fail_missing(key, "a box [xmin, ymin, xmax, ymax]");
    return box_value(node, key);
  }

  Box<3> box3_value(const toml::node* node, const std::string& key) const {
    const std::string expected =
        "[xmin, ymin, zmin, xmax, ymax, zmax] with each min <= max (a 3D scene's box: six numbers)";
    const auto v = numbers(node, key, 6, expected);
    if (v[0] > v[3] || v[1] > v[4] || v[2] > v[5]) fail(node, key, expected);
    return {v[0], v[1], v[2], v[3], v[4], v[5]};
  }

  Box<3> box3(const std::string& key) {
    const toml::node* node = find(key);
    if (!node) fail_missing(key, "a box [xmin, ymin, zmin, xmax, ymax, zmax]");
    return box3_value(node, key);
  }

  // Rejects every key that no reader asked for, suggesting the nearest key that one did.
  void finish() const {
    for (const auto& [k, node] : table_) {
      const std::string key(k.str());
      if (seen_.count(key)) continue;
      std::string best;
      std::size_t best_distance = 0;
      for (const std::string& known : seen_) {
        if (!near(key, known)) continue;
        const std::size_t d = edit_distance(key, known);
        if (best.empty() || d < best_distance) best = known, best_distance = d;
      }
      fail_unknown(node, key, best);
    }
  }

  std::string qualified(const std::string& key) const {
    return where_.empty() ? key : "[" + where_ + "] " + key;
  }

  const std::string& file() const { return file_; }

 private:
  const toml::table& table_;
  std::string where_;
  const std::string& file_;
  std::set<std::string> seen_;
};

const toml::table& subtable(TableReader& top, const std::string& key, bool required) {
  static const toml::table empty;
  const toml::node* node = top.find(key);
  if (!node) {
    if (required) top.fail_missing(key, "a table", "[" + key + "]");
    return empty;
  }
  if (!node->is_table()) top.fail(node, key, "a table");
  return *node->as_table();
}

// [[name]]: an array of tables (zero or more).
std::vector<const toml::table*> table_array(TableReader& top, const std::string& key) {
  std::vector<const toml::table*> out;
  const toml::node* node = top.find(key);
  if (!node) return out;
  const toml::array* arr = node->as_array();
  if (!arr) top.fail(node, key, "an array of tables, written [[" + key + "]]");
  for (const auto& item : *arr) {
    if (!item.is_table()) top.fail(node, key, "an array of tables, written [[" + key + "]]");
    out.push_back(item.as_table());
  }
  return out;
}

// The keys a schema declares (engine/model/settings_schema.h), into `s`: a key the table does
// not have keeps the struct's default; a required one is an error.
template <class S>
void read_keys(TableReader& t, const SettingsSchema<S>& schema, S& s) {
  for (const SettingKey<S>& k : schema.keys) {
    const toml::node* node = t.find(k.key);
    if (!node) {
      if (k.required) t.fail_missing(k.key, k.expected());
      continue;
    }
    if (k.is_words()) {
      const auto word = node->value<std::string>();
      const auto it = std::find_if(k.words.begin(), k.words.end(),
                                   [&](const auto& w) { return node->is_string() && w.first == *word; });
      if (it == k.words.end()) t.fail(node, k.key, k.expected());
      k.set(s, it->second);
      continue;
    }
    const auto v = node->value<double>();
    if (!node->is_number() || !v || !k.range.holds(*v)) t.fail(node, k.key, k.expected());
    k.set(s, *v);
  }
}

void read_material(TableReader& top, Scene& scene) {
  TableReader t(subtable(top, "material", true), "material", top.file());
  read_keys(t, material_schema(), scene.material);
  t.finish();
}

void read_lattice(TableReader& top, Scene& scene) {
  TableReader t(subtable(top, "lattice", true), "lattice", top.file());
  read_keys(t, lattice_schema(), scene.lattice);
  t.finish();
}

// Whether two segments cross or touch, other than at a shared end of consecutive edges.
bool segments_meet(const std::array<double, 2>& a, const std::array<double, 2>& b,
                   const std::array<double, 2>& c, const std::array<double, 2>& d) {
  const auto side = [](const std::array<double, 2>& p, const std::array<double, 2>& q,
                       const std::array<double, 2>& r) {
    const double v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
    return (v > 0) - (v < 0);
  };
  const auto within = [](const std::array<double, 2>& p, const std::array<double, 2>& q,
                         const std::array<double, 2>& r) {
    return std::min(p[0], q[0]) <= r[0] && r[0] <= std::max(p[0], q[0]) && std::min(p[1], q[1]) <= r[1] &&
           r[1] <= std::max(p[1], q[1]);
  };
  const int s1 = side(a, b, c), s2 = side(a, b, d), s3 = side(c, d, a), s4 = side(c, d, b);
  if (s1 != s2 && s3 != s4) return true;
  return (s1 == 0 && within(a, b, c)) || (s2 == 0 && within(a, b, d)) || (s3 == 0 && within(c, d, a)) ||
         (s4 == 0 && within(c, d, b));
}

// KEY = [[x, y, r], ...] (circles), [[[x, y], [x, y], [x, y], ...], ...] (polygons) or
// [[xmin, ymin, xmax, ymax], ...] (boxes), each optional (an empty name: not read); appended to `out`.
void read_shapes(TableReader& t, const std::string& boxes, const std::string& circles,
                 const std::string& polygons, std::vector<Shape>& out) {
  const auto list = [&](const std::string& key, const std::string& expected) -> const toml::array* {
    const toml::node* node = key.empty() ? nullptr : t.find(key);
    if (!node) return nullptr;
    const toml::array* arr = node->as_array();
    if (!arr || arr->empty()) t.fail(node, key, expected);
    return arr;
  };
  if (const toml::array* arr = list(boxes, "a non-empty list of boxes [[xmin, ymin, xmax, ymax], ...]"))
    for (const auto& item : *arr) out.push_back(t.box_value(&item, boxes));
  if (const toml::array* arr = list(circles, "a non-empty list of circles [[x, y, radius], ...]"))
    for (const auto& item : *arr) {
      const auto v = t.numbers(&item, circles, 3, "a circle [x, y, radius] with radius > 0");
      if (!(v[2] > 0)) t.fail(&item, circles, "a circle [x, y, radius] with radius > 0");
      out.push_back(Circle{v[0], v[1], v[2]});
    }
  // At most 10 000 points: the crossing test compares every pair of edges (0.45 s at the limit).
  const std::string expected =
      "a polygon [[x, y], [x, y], [x, y], ...] of 3 to 10000 points whose edges do not cross";
  if (const toml::array* arr =
          list(polygons, "a non-empty list of polygons [[[x, y], [x, y], [x, y], ...], ...]"))
    for (const auto& item : *arr) {
      const toml::array* points = item.as_array();
      if (!points || points->size() < 3 || points->size() > 10000) t.fail(&item, polygons, expected);
      Polygon poly;
      for (const auto& point : *points) {
        const auto v = t.numbers(&point, polygons, 2, expected);
        poly.points.push_back({v[0], v[1]});
      }
      const std::size_t n = poly.points.size();
      double twice_area = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const auto &a = poly.points[k], &b = poly.points[(k + 1) % n];
        twice_area += a[0] * b[1] - b[0] * a[1];
      }
      if (!(std::abs(twice_area) > 0)) t.fail(&item, polygons, expected + " (this one has no area)");
      for (std::size_t e = 0; e < n; ++e)
        for (std::size_t f = e + 2; f < n; ++f) {
          if (e == 0 && f == n - 1) continue;  // consecutive through the closing edge
          if (segments_meet(poly.points[e], poly.points[(e + 1) % n], poly.points[f],
                            poly.points[(f + 1) % n]))
            t.fail(
                &item, polygons,
                expected + " (edges " + std::to_string(e + 1) + " and " + std::to_string(f + 1) + " cross)");
        }
      out.push_back(std::move(poly));
    }
}

// [domain] of a 3D scene: boxes and void_boxes of six numbers.
void read_domain_3d(TableReader& top, Scene& scene) {
  TableReader t(subtable(top, "domain", true), "domain", top.file());
  for (const char* key : {"boxes", "void_boxes"}) {
    const toml::node* node = t.find(key);
    if (!node) continue;
    const toml::array* arr = node->as_array();
    if (!arr || arr->empty()) t.fail(node, key, "a list of boxes [xmin, ymin, zmin, xmax, ymax, zmax]");
    auto& out = std::string(key) == "boxes" ? scene.domain_boxes : scene.void_boxes;
    for (const auto& item : *arr) out.push_back(t.box3_value(&item, key));
  }
  if (scene.domain_boxes.empty())
    t.fail_missing("boxes", "boxes = [[xmin, ymin, zmin, xmax, ymax, zmax], ...]");
  t.finish();
}

void read_domain(TableReader& top, Scene& scene) {
  if (scene.lattice.dimension == 3) return read_domain_3d(top, scene);
  TableReader t(subtable(top, "domain", true), "domain", top.file());
  read_shapes(t, "boxes", "circles", "polygons", scene.domain.shapes);
  read_shapes(t, "void_boxes", "void_circles", "void_polygons", scene.domain.cut);
  if (const toml::node* image = t.find("image")) {
    const std::string name = t.string("image", std::nullopt, "the file name of a PNG picture of the domain");
    const double l0 = scene.lattice.spacing;
    std::array<std::int32_t, 2> corner{0, 0};
    if (const toml::node* origin = t.find("image_origin")) {
      const std::string expected = "[x, y], a corner of the lattice (multiples of [lattice] spacing), m";
      const auto v = t.numbers(origin, "image_origin", 2, expected);
      for (int k = 0; k < 2; ++k) {
        const double cells = std::round(v[std::size_t(k)] / l0);
        if (!(std::abs(v[std::size_t(k)] / l0 - cells) < 1e-6) || std::abs(cells) > 1e9)
          t.fail(origin, "image_origin", expected);
        corner[std::size_t(k)] = std::int32_t(cells);
      }
    }
    // A relative name is the scene file's neighbour.
    std::filesystem::path file(name);
    if (file.is_relative()) file = std::filesystem::path(top.file()).parent_path() / file;
    DomainImage picture;
    try {
      picture = read_domain_image(file, corner[0], corner[1]);
    } catch (const InputError& e) {
      t.fail(image, "image", std::string("a PNG picture of the domain: ") + e.what());
    }
    if (picture.solid.cells.empty())
      t.fail(image, "image",
             "a picture with material (dark or red pixels) in it: " + file.string() + " has none");
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    scene.inputs.push_back({file.string(), checksum(bytes.data(), bytes.size())});
    scene.domain.cells = std::move(picture.solid.cells);
    scene.domain_frozen_cells = std::move(picture.frozen.cells);
  }
  if (scene.domain.empty()) t.fail_missing("boxes", "at least one of boxes, circles, polygons or image");
  t.finish();
}

// [[load]] case: the name of the load case the load belongs to, or empty. Either every load names
// its case or none does: a load without one would belong nowhere. `first` is the scene's first
// load, if this is not it.
std::string read_load_case(TableReader& t, const std::string* first) {
  std::string name;
  if (t.find("case")) {
    name = t.string("case", std::nullopt, "the name of a load case, letters, digits and _");
    bool ok = !name.empty() && name.size() <= 64;
    for (const char ch : name) ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_');
    if (!ok) t.fail(t.find("case"), "case", "the name of a load case, letters, digits and _");
  }
  if (first && first->empty() != name.empty())
    t.fail(t.find("case"), "case",  // a load without the key: the message names the table's line
           "a case on every [[load]] or on none (the first load " +
               std::string(first->empty() ? "has none" : "has one") + ")");
  return name;
}

// A box of the scene's lattice: four numbers, or six on the cubic one.
template <int Dimension>
Box<Dimension> read_box(TableReader& t, const char* key) {
  if constexpr (Dimension == 3)
    return t.box3(key);
  else
    return t.box(key);
}

template <int Dimension>
void read_supports(TableReader& top, SceneConditions<Dimension>& conditions) {
  // The words of `fix` and the unknowns each holds.
  const std::vector<std::pair<const char*, unsigned>> words =
      Dimension == 3
          ? std::vector<std::pair<const char*, unsigned>>{{"x", 1u},        {"y", 2u},   {"z", 4u},
                                                          {"rx", 8u},       {"ry", 16u}, {"rz", 32u},
                                                          {"rotation", 56u}}
          : std::vector<std::pair<const char*, unsigned>>{{"x", 1u}, {"y", 2u}, {"rotation", 4u}};
  const std::string expected = Dimension == 3
                                   ? R"(a list of "x", "y", "z", "rx", "ry", "rz" or "rotation" (all three))"
                                   : R"(a list of "x", "y", "rotation")";
  for (const toml::table* table : table_array(top, "support")) {
    TableReader t(*table, "[support]", top.file());
    Support<Dimension> s;
    s.box = read_box<Dimension>(t, "box");
    if (const toml::node* fix = t.find("fix")) {
      const toml::array* arr = fix->as_array();
      if (!arr || arr->empty()) t.fail(fix, "fix", expected);
      s.fix = 0;
      for (const auto& item : *arr) {
        const auto word = item.value<std::string>();
        if (!item.is_string() || !word) t.fail(fix, "fix", expected);
        unsigned bits = 0;
        for (const auto& [w, b] : words)
          if (*word == w) bits = b;
        if (bits == 0) t.fail(fix, "fix", expected);
        s.fix |= bits;
      }
    }
    t.finish();
    conditions.supports.push_back(s);
  }
}

template <int Dimension>
void read_loads(TableReader& top, SceneConditions<Dimension>& conditions) {
  const char* const forms = Dimension == 3
                                ? "exactly one of force = [fx, fy, fz] (N) or traction = [tx, ty, tz] (Pa)"
                                : "exactly one of force = [fx, fy] (N) or traction = [tx, ty] (Pa)";
  for (const toml::table* table : table_array(top, "load")) {
    TableReader t(*table, "[load]", top.file());
    Load<Dimension> load;
    load.box = read_box<Dimension>(t, "box");
    const toml::node* force = t.find("force");
    const toml::node* traction = t.find("traction");
    if ((force != nullptr) == (traction != nullptr))
      t.fail(force ? force : traction, force ? "force" : "force / traction", forms);
    const auto v = t.numbers(force ? force : traction, force ? "force" : "traction", Dimension,
                             Dimension == 3 ? "three numbers [x, y, z]" : "two numbers [x, y]");
    load.kind = force ? LoadKind::force : LoadKind::traction;
    for (int d = 0; d < Dimension; ++d) load.value[std::size_t(d)] = v[std::size_t(d)];
    const auto& loads = conditions.loads;
    load.load_case = read_load_case(t, loads.empty() ? nullptr : &loads.front().load_case);
    t.finish();
    conditions.loads.push_back(load);
  }
}

template <int Dimension>
void read_probes(TableReader& top, SceneConditions<Dimension>& conditions) {
  std::set<std::string> names;
  for (const toml::table* table : table_array(top, "probe")) {
    TableReader t(*table, "[probe]", top.file());
    Probe<Dimension> p;
    p.name = t.string("name", std::nullopt, "a name of letters, digits and _");
    bool ok = !p.name.empty();
    for (char ch : p.name) ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_');
    if (!ok) t.fail(t.find("name"), "name", "a name of letters, digits and _");
    if (!names.insert(p.name).second) t.fail(t.find("name"), "name", "a name not used before");
    p.box = read_box<Dimension>(t, "box");
    t.finish();
    conditions.probes.push_back(p);
  }
}

// [[support]], [[load]] and [[probe]] on the scene's lattice.
template <int Dimension>
void read_conditions(TableReader& top, Scene& scene) {
  SceneConditions<Dimension>& conditions = scene.lattice_conditions.emplace<SceneConditions<Dimension>>();
  read_supports(top, conditions);
  read_loads(top, conditions);
  read_probes(top, conditions);
}

void read_solver(TableReader& top, Scene& scene) {
  TableReader t(subtable(top, "solver", false), "solver", top.file());
  SolverSettings& s = scene.solver;
  read_keys(t, solver_schema(), s);
  DynamicSettings& d = s.dynamics;
  const bool dynamic = s.analysis == Analysis::dynamic;
  if (dynamic) {
    if (!t.find("end_time")) t.fail_missing("end_time", "a positive number (s) for a dynamic analysis");
    if (!(d.end_time > 0))
      t.fail(t.find("end_time"), "end_time", "a positive number (s) for a dynamic analysis");
    if (!t.find("output_interval")) d.output_interval = d.end_time / 1000;
    if (!(d.output_interval > 0))
      t.fail(t.find("output_interval"), "output_interval", "a positive number (s)");
    if (d.output_interval > d.end_time)
      t.fail(t.find("output_interval"), "output_interval",
             "an interval no longer than end_time = " + describe(*t.find("end_time")) + " s");
  }
  for (const char* key : {"end_time", "output_interval", "damping"})
    if (!dynamic && t.find(key))
      scene.warnings.push_back(scene.source + ": [solver] " + key +
                               " is read only by a dynamic analysis, and this one is static (analysis = "
                               "\"static\"): it has no effect");
  t.finish();
}

// [optimize], read with the rest of the scene when it is there.
void read_optimize(TableReader& top, Scene& scene) {
  const toml::node* node = top.find("optimize");
  if (!node) return;
  if (!node->is_table()) top.fail(node, "optimize", "a table");
  TableReader t(*node->as_table(), "optimize", top.file());
  OptimizeSettings o;
  read_keys(t, optimize_settings_schema(), o);
  if (scene.lattice.dimension == 3) {
    // The cubic lattice's rule: frozen boxes of six numbers, the invariant von Mises stress.
    if (o.rule.von_mises != BondVonMises::invariant)
      t.fail(t.find("von_mises"), "von_mises",
             "\"invariant\" in a 3D scene (the printed form (18) is the square lattice's)");
    if (const toml::node* f = t.find("frozen")) {
      const toml::array* arr = f->as_array();
      if (!arr) t.fail(f, "frozen", "a list of boxes [[xmin, ymin, zmin, xmax, ymax, zmax], ...]");
      for (const auto& item : *arr) {
        const Box<3> b = t.box3_value(&item, "frozen");
        if (!(b.xmax > b.xmin && b.ymax > b.ymin && b.zmax > b.zmin))
          t.fail(&item, "frozen",
                 "a box [xmin, ymin, zmin, xmax, ymax, zmax] with each min < max (not empty)");
        o.frozen_boxes.push_back(b);
      }
    }
    for (const char* key : {"frozen_circles", "frozen_polygons"})
      if (const toml::node* f = t.find(key))
        t.fail(
            f, key,
            "no frozen circles or polygons in a 3D scene: frozen = [[xmin, ymin, zmin, xmax, ymax, zmax], ...]");
    t.finish();
    scene.optimize = std::move(o);
    return;
  }
  if (int(o.symmetry) & int(Symmetry::z))
    t.fail(t.find("symmetry"), "symmetry",
           "\"none\", \"x\", \"y\" or \"xy\" in a 2D scene (a mirror normal to z is the cubic lattice's)");
  if (const toml::node* f = t.find("frozen")) {
    const toml::array* arr = f->as_array();
    if (!arr) t.fail(f, "frozen", "a list of boxes [[xmin, ymin, xmax, ymax], ...]");
    for (const auto& item : *arr) {
      const Box<2> b = t.box_value(&item, "frozen");
      // An empty box freezes nothing: most likely a typing error (README: an error).
      if (!(b.xmax > b.xmin && b.ymax > b.ymin))
        t.fail(&item, "frozen",
               "a box [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax (not empty)");
      o.frozen.shapes.push_back(b);
    }
  }
  read_shapes(t, "", "frozen_circles", "frozen_polygons", o.frozen.shapes);
  o.frozen.cells = scene.domain_frozen_cells;
  t.finish();
  scene.optimize = std::move(o);
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream out;
    out << source << ':' << e.source().begin.line << ": not valid TOML: " << e.description();
    throw InputError(out.str());
  }
  Scene scene;
  scene.source = source;
  scene.fingerprint = text_fingerprint(text);
  TableReader top(root, "", scene.source);
  scene.name = top.string("name", std::string("scene"), "a string");
  scene.units = top.choice<Units>("units", Units::si, {{"SI", Units::si}, {"none", Units::none}});
  read_material(top, scene);
  read_lattice(top, scene);
  read_domain(top, scene);
  if (scene.lattice.dimension == 3)
    read_conditions<3>(top, scene);
  else
    read_conditions<2>(top, scene);
  read_solver(top, scene);
  read_optimize(top, scene);
  top.finish();
  return scene;
}

std::string unit_of(const Scene& scene, const char* si_unit) {
  return scene.units == Units::si ? si_unit : "";
}

std::uint64_t text_fingerprint(const std::string& text) { return checksum(text.data(), text.size()); }

const OptimizeSettings& optimize_settings_of(const Scene& scene) {
  if (!scene.optimize)
    throw InputError(scene.source +
                     ": [optimize]: expected a table (the optimiser needs at least target_mass_ratio)");
  return *scene.optimize;
}

Scene load_scene(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status))
    throw InputError(path + ": is a directory, not a scene file (expected a .toml file)");
  if (!std::filesystem::exists(status)) throw InputError(path + ": no such scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the scene file");
  // Read no more than one chunk beyond the limit, so that /dev/zero or a huge file costs nothing.
  std::string text;
  char chunk[65536];
  while (text.size() <= max_scene_bytes && in.read(chunk, sizeof chunk).gcount() > 0)
    text.append(chunk, std::size_t(in.gcount()));
  if (text.size() > max_scene_bytes)
    throw InputError(path + ": larger than " + std::to_string(max_scene_bytes / (1024 * 1024)) +
                     " MiB: not a scene file (a scene is a few kB of TOML)");
  if (text.find('\0') != std::string::npos) throw InputError(path + ": a binary file, not a TOML scene");
  return parse_scene(text, path);
}

}  // namespace mpstopo
