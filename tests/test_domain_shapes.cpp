// Design domains beyond boxes: circles, polygons and a picture added, void shapes cut away,
// frozen shapes and red pixels (engine/model/region.h, engine/io/domain_image.h), each
// against a count made independently, cell by cell.
#include <doctest/doctest.h>
#include <png.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/io/scene.h"
#include "engine/io/scene_setup.h"
#include "engine/optimize/design_domain.h"

using namespace mpstopo;

namespace {

std::string scene_with(const std::string& domain, const std::string& optimize = "") {
  return R"(
name = "shapes"
[material]
young_modulus = 1e9
poisson_ratio = 0.25
density = 1000
[lattice]
spacing = 0.01
[domain]
)" + domain +
         "\n" + optimize;
}

std::string error_of(const std::string& text) {
  try {
    const Scene s = parse_scene(text, "scene.toml");
    build_body<double>(s);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Cells of the lattice at spacing l0 in [-1, 1]^2 whose centre satisfies `in`.
template <class F>
std::size_t count_cells(double l0, F in) {
  std::size_t n = 0;
  for (int j = -200; j < 200; ++j)
    for (int i = -200; i < 200; ++i) n += in((i + 0.5) * l0, (j + 0.5) * l0) ? 1 : 0;
  return n;
}

}  // namespace

TEST_CASE("domain shapes: a circle, a polygon and void shapes select the cells their centres say") {
  const Scene s = parse_scene(scene_with(R"(
boxes = [[0, 0, 0.4, 0.2]]
circles = [[0.6, 0.1, 0.15]]
polygons = [[[0, 0.2], [0.4, 0.2], [0.2, 0.5]]]
void_circles = [[0.2, 0.1, 0.05]]
void_boxes = [[0.55, 0.05, 0.65, 0.15]]
)"),
                              "scene.toml");
  const Body<double, 2> body = build_body<double>(s);
  // The same set, decided by plain geometry at each centre (a 1e-9 l0 tolerance on the boundary,
  // as the reader has; no centre here lies that close to one).
  const auto in_triangle = [](double x, double y) {
    // Below both slanted edges from (0, 0.2) and (0.4, 0.2) to (0.2, 0.5), above y = 0.2.
    return y >= 0.2 && y - 0.2 <= 1.5 * x && y - 0.2 <= 1.5 * (0.4 - x);
  };
  const std::size_t expected = count_cells(0.01, [&](double x, double y) {
    const bool solid = (x >= 0 && x <= 0.4 && y >= 0 && y <= 0.2) || std::hypot(x - 0.6, y - 0.1) <= 0.15 ||
                       in_triangle(x, y);
    const bool cut =
        std::hypot(x - 0.2, y - 0.1) <= 0.05 || (x >= 0.55 && x <= 0.65 && y >= 0.05 && y <= 0.15);
    return solid && !cut;
  });
  CHECK(body.size() == expected);
  // Close to the areas: 0.08 + pi 0.15^2 + 0.06 - pi 0.05^2 - 0.01, over l0^2 (the triangle
  // shares its base with the box, the void box lies inside the circle).
  const double area = 0.08 + M_PI * 0.0225 + 0.06 - M_PI * 0.0025 - 0.01;
  CHECK(double(body.size()) == doctest::Approx(area / 1e-4).epsilon(0.02));
}

TEST_CASE("domain shapes: frozen circles and polygons keep their cells, void shapes take them") {
  const Scene s =
      parse_scene(scene_with("boxes = [[0, 0, 0.4, 0.2]]\nvoid_circles = [[0.2, 0.1, 0.03]]",
                             "[optimize]\ntarget_mass_ratio = 0.5\nfrozen_circles = [[0.2, 0.1, 0.06]]\n"
                             "frozen_polygons = [[[0.35, 0], [0.4, 0], [0.4, 0.05]]]"),
                  "scene.toml");
  const Body<double, 2> body = build_body<double>(s);
  const DesignDomain domain(body, optimize_settings_of(s).frozen);
  std::size_t frozen = 0, hole = 0;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const double x = body.x0(q), y = body.y0(q);
    const bool ring = std::hypot(x - 0.2, y - 0.1) <= 0.06;
    const bool corner = x >= 0.35 && y <= x - 0.35 && x <= 0.4;
    frozen += domain.role(body.particles.i[q], body.particles.j[q]) == CellRole::fixed_material;
    CHECK((domain.role(body.particles.i[q], body.particles.j[q]) == CellRole::fixed_material) ==
          (ring || corner));
    hole += std::hypot(x - 0.2, y - 0.1) <= 0.03;
  }
  CHECK(hole == 0);  // the void circle is cut out of the domain
  CHECK(frozen > 0);
}

TEST_CASE("domain shapes: bad shapes are errors naming the key") {
  CHECK(error_of(scene_with("circles = [[0, 0, -1]]")).find("[domain] circles") != std::string::npos);
  CHECK(error_of(scene_with("polygons = [[[0, 0], [1, 1], [1, 0], [0, 1]]]")).find("cross") !=
        std::string::npos);
  CHECK(error_of(scene_with("polygons = [[[0, 0], [1, 1]]]")).find("of 3 to 10000 points") !=
        std::string::npos);
  CHECK(error_of(scene_with("polygons = [[[0, 0], [1, 1], [2, 2]]]")).find("no area") != std::string::npos);
  CHECK(error_of(scene_with("void_boxes = [[0, 0, 1, 1]]"))
            .find("at least one of boxes, circles, polygons or image") != std::string::npos);
  CHECK(error_of(scene_with("boxes = [[0, 0, 0.1, 0.1]]\nvoid_boxes = [[0, 0, 1, 1]]"))
            .find("expected shapes that contain at least one cell centre") != std::string::npos);
  CHECK(error_of(scene_with("image = \"/nonexistent/domain.png\"")).find("/nonexistent/domain.png") !=
        std::string::npos);
  CHECK(error_of(scene_with("boxes = [[0, 0, 0.1, 0.1]]\nimage = \"x.png\"\nimage_origin = [0.005, 0]"))
            .find("image_origin") != std::string::npos);
}

TEST_CASE("domain picture: one pixel a cell, dark material, red frozen, the rest void") {
  // 6 x 4 pixels: a dark frame with a white hole in it, and a red pixel at the top right.
  const auto dir = std::filesystem::temp_directory_path() / "mpstopo_domain_picture";
  std::filesystem::create_directories(dir);
  std::vector<png_byte> rgb(6 * 4 * 3, 20);
  const auto set = [&](int c, int r, png_byte red, png_byte green, png_byte blue) {
    rgb[std::size_t((r * 6 + c) * 3)] = red, rgb[std::size_t((r * 6 + c) * 3 + 1)] = green,
                                  rgb[std::size_t((r * 6 + c) * 3 + 2)] = blue;
  };
  for (int r = 1; r <= 2; ++r)
    for (int c = 2; c <= 3; ++c) set(c, r, 255, 255, 255);  // columns 2, 3 of rows 1, 2 (from the top)
  set(5, 0, 230, 10, 10);
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = 6, image.height = 4, image.format = PNG_FORMAT_RGB;
  REQUIRE(png_image_write_to_file(&image, (dir / "domain.png").c_str(), 0, rgb.data(), 0, nullptr));
  std::ofstream(dir / "scene.toml") << scene_with("image = \"domain.png\"\nimage_origin = [0.1, -0.02]",
                                                  "[optimize]\ntarget_mass_ratio = 0.5");
  const Scene s = load_scene((dir / "scene.toml").string());
  const Body<double, 2> body = build_body<double>(s);
  CHECK(body.size() == 24 - 4);
  const DesignDomain domain(body, optimize_settings_of(s).frozen);
  for (std::size_t q = 0; q < body.size(); ++q) {
    const int c = body.particles.i[q] - 10, r = 3 - (body.particles.j[q] + 2);  // column, row from the top
    CHECK(!(c >= 2 && c <= 3 && r >= 1 && r <= 2));
    CHECK((domain.role(body.particles.i[q], body.particles.j[q]) == CellRole::fixed_material) ==
          (c == 5 && r == 0));
  }
  std::filesystem::remove_all(dir);
}
