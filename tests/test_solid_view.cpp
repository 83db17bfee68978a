// The rendered view of the cubic lattice (engine/io/solid_view.h, engine/io/body_pictures.h): which
// faces it draws and in what order, where it puts a turned body's corners, and what lands in the
// picture.
#include <doctest/doctest.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include "engine/io/body_pictures.h"
#include "engine/io/colour.h"
#include "engine/io/solid_view.h"
#include "engine/model/cell_surface.h"
#include "kernels/bond_model_3d.h"
#include "tests/test_support_3d.h"

using namespace mpstopo;

namespace {

// The cells of an n x n x n block of unit cubes, cells (0..n-1)^3, all of value `value`.
std::vector<SolidCell> unit_block(int n, double value = 1) {
  std::vector<std::int32_t> i, j, k;
  for (int c = 0; c < n; ++c)
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a) i.push_back(a), j.push_back(b), k.push_back(c);
  const std::vector<std::uint8_t> faces = surface_faces(i, j, k);
  std::vector<SolidCell> cells;
  for (std::size_t q = 0; q < i.size(); ++q) {
    SolidCell cell;
    cell.corners = cube_corners({i[q] + 0.5, j[q] + 0.5, k[q] + 0.5}, 1.0);
    cell.value = value;
    cell.surface_faces = faces[q];
    cells.push_back(cell);
  }
  return cells;
}

}  // namespace

TEST_CASE("solid view: the surface faces of a block are its outer faces, none inside") {
  std::vector<std::int32_t> i, j, k;
  for (int c = 0; c < 3; ++c)
    for (int b = 0; b < 3; ++b)
      for (int a = 0; a < 3; ++a) i.push_back(a), j.push_back(b), k.push_back(c);
  i.push_back(5), j.push_back(1), k.push_back(1);  // a cell on its own, apart from the block
  const std::vector<std::uint8_t> faces = surface_faces(i, j, k);
  int total = 0;
  for (const std::uint8_t f : faces)
    for (int d = 0; d < 6; ++d) total += (f >> d) & 1;
  CHECK(total == 6 * 9 + 6);
  CHECK(faces[13] == 0);     // the centre cell (1, 1, 1)
  CHECK(faces[0] == 0x15);   // the corner (0, 0, 0): -x, -y, -z
  CHECK(faces[26] == 0x2a);  // the corner (2, 2, 2): +x, +y, +z
  CHECK(faces[27] == 0x3f);  // the lone cell
}

TEST_CASE("solid view: a block shows the three faces towards the eye, far to near") {
  const std::vector<SolidCell> cells = unit_block(3);
  const ViewBasis view = ViewBasis::oblique();
  // The basis is orthonormal and the eye is on the +x, +y, +z side.
  const auto dot = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  CHECK(dot(view.eye, view.eye) == doctest::Approx(1).epsilon(1e-14));
  CHECK(std::abs(dot(view.eye, view.right)) < 1e-14);
  CHECK(std::abs(dot(view.eye, view.up)) < 1e-14);
  CHECK(view.eye[0] > 0);
  CHECK(view.eye[1] > 0);
  CHECK(view.eye[2] > 0);
  const std::vector<ViewFace> faces = visible_faces(cells, view);
  REQUIRE(faces.size() == 27);  // 9 each of +x, +y and +z
  std::map<double, int> shades;
  for (const ViewFace& f : faces) ++shades[f.shade];
  REQUIRE(shades.size() == 3);
  for (const auto& [shade, count] : shades) CHECK(count == 9);
  for (std::size_t f = 1; f < faces.size(); ++f) CHECK(faces[f - 1].depth <= faces[f].depth);
  CHECK(faces.back().cell == 26);  // the corner nearest the eye is drawn last
  // Seen from the opposite side, the other three.
  const ViewBasis behind = ViewBasis::oblique(0.5236 + M_PI, -0.4363);
  std::set<std::size_t> drawn;
  for (const ViewFace& f : visible_faces(cells, behind)) drawn.insert(f.cell);
  CHECK(drawn.count(0) == 1);
  CHECK(drawn.count(26) == 0);
}

TEST_CASE("solid view: a cell nearer the eye is drawn over one behind it") {
  const ViewBasis view = ViewBasis::oblique();
  SolidCell far, near;
  far.corners = cube_corners({0, 0, 0}, 1.0);
  near.corners = cube_corners({3 * view.eye[0], 3 * view.eye[1], 3 * view.eye[2]}, 1.0);
  // Listed near first: the order drawn is by depth, not by the list.
  const std::vector<ViewFace> faces = visible_faces({near, far}, view);
  REQUIRE(faces.size() == 6);
  for (int f = 0; f < 3; ++f) CHECK(faces[std::size_t(f)].cell == 1);
  for (int f = 3; f < 6; ++f) CHECK(faces[std::size_t(f)].cell == 0);
}

TEST_CASE("solid view: a body turned rigidly is drawn as its cells turned, without seams") {
  Body<double, 3> body = test::block(4, 3, 2, 0.01);
  // A rigid rotation about the origin: u = (R - I) x0 and every particle's rotation vector theta.
  const std::array<double, 3> theta{0.3, -0.5, 0.7};
  const auto r = kernels::quaternion_of(theta[0], theta[1], theta[2]);
  const auto turn = [&](const std::array<double, 3>& x) {
    // x' = x + 2 w (v x x) + 2 v x (v x x), v the quaternion's vector part.
    const double w = r.w, vx = r.x, vy = r.y, vz = r.z;
    const std::array<double, 3> c{vy * x[2] - vz * x[1], vz * x[0] - vx * x[2], vx * x[1] - vy * x[0]};
    const std::array<double, 3> cc{vy * c[2] - vz * c[1], vz * c[0] - vx * c[2], vx * c[1] - vy * c[0]};
    return std::array<double, 3>{x[0] + 2 * (w * c[0] + cc[0]), x[1] + 2 * (w * c[1] + cc[1]),
                                 x[2] + 2 * (w * c[2] + cc[2])};
  };
  auto& p = body.particles;
  for (std::size_t q = 0; q < body.size(); ++q) {
    const std::array<double, 3> x0{body.x0(q), body.y0(q), body.z0(q)}, x = turn(x0);
    p.ux[q] = x[0] - x0[0], p.uy[q] = x[1] - x0[1], p.uz[q] = x[2] - x0[2];
    p.tx[q] = theta[0], p.ty[q] = theta[1], p.tz[q] = theta[2];
  }
  const std::vector<SolidCell> cells = solid_cells(body, 1.0);
  double worst = 0;
  for (std::size_t q = 0; q < body.size(); ++q)
    for (int c = 0; c < 8; ++c) {
      const std::array<double, 3> corner0{(p.i[q] + (c & 1)) * 0.01, (p.j[q] + ((c >> 1) & 1)) * 0.01,
                                          (p.k[q] + ((c >> 2) & 1)) * 0.01};
      const std::array<double, 3> want = turn(corner0);
      for (int a = 0; a < 3; ++a)
        worst = std::max(worst,
                         std::abs(cells[q].corners[std::size_t(c)][std::size_t(a)] - want[std::size_t(a)]));
    }
  // Every cell of a 4 x 3 x 2 block is on its surface; each corner where the rotation puts it.
  CHECK(worst < 1e-15 * 100);
}

TEST_CASE("solid view: the picture holds the block's three shades of its colour") {
  const auto dir = std::filesystem::temp_directory_path() / "mpstopo_solid_view";
  std::filesystem::create_directories(dir);
  const std::vector<SolidCell> cells = unit_block(4, 2.5);
  SolidViewOptions o;
  o.spacing = 1;
  o.title = "block";
  o.box_lo = {0, 0, 0}, o.box_hi = {4, 4, 4};
  o.loads.push_back({{4, 4, 2}, {0, -1, 0}});
  write_solid_view(dir / "block.png", cells, o);
  write_solid_view(dir / "block.svg", cells, o);
  write_solid_view(dir / "block.pdf", cells, o);
  std::ifstream svg(dir / "block.svg"), pdf(dir / "block.pdf");
  std::string svg_head(5, ' '), pdf_head(4, ' ');
  svg.read(svg_head.data(), 5), pdf.read(pdf_head.data(), 4);
  CHECK(svg_head == "<?xml");
  CHECK(pdf_head == "%PDF");

  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  REQUIRE(png_image_begin_read_from_file(&image, (dir / "block.png").c_str()));
  image.format = PNG_FORMAT_RGB;
  std::vector<png_byte> rgb(PNG_IMAGE_SIZE(image));
  REQUIRE(png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr));
  std::map<std::array<int, 3>, int> count;
  for (std::size_t at = 0; at + 2 < rgb.size(); at += 3) ++count[{rgb[at], rgb[at + 1], rgb[at + 2]}];
  // All values equal: the colour of the bottom of the scale, times each face direction's shade.
  const Rgb base = colour_map(0);
  std::set<double> shades;
  for (const ViewFace& f : visible_faces(cells, o.view)) shades.insert(f.shade);
  REQUIRE(shades.size() == 3);
  for (const double shade : shades) {
    const std::array<int, 3> want{int(std::lround(base[0] * shade)), int(std::lround(base[1] * shade)),
                                  int(std::lround(base[2] * shade))};
    // The block is about 400 pixels across: each face direction covers thousands of pixels in its
    // own colour (cell edges and antialiasing take the rest).
    CHECK(count[want] > 5000);
  }
  // And the load's arrow, in red.
  CHECK(count[{214, 39, 40}] > 50);
}

TEST_CASE("solid view: drawing the faces far to near shows the nearest cell everywhere") {
  // The painter's order is exact for cells on the lattice: at every point of the page the face
  // drawn last is one of the cell that a ray from the eye meets first. Checked on random sets of
  // unit cells from many directions, at a grid of points on the page (those within 1e-6 of a
  // face's edge, or where two cells are met at the same depth, are passed over).
  std::mt19937 rng(5);
  std::bernoulli_distribution filled(0.5);
  std::vector<std::int32_t> i, j, k;
  for (int c = 0; c < 5; ++c)
    for (int b = 0; b < 6; ++b)
      for (int a = 0; a < 7; ++a)
        if (filled(rng)) i.push_back(a), j.push_back(b), k.push_back(c);
  const std::vector<std::uint8_t> surface = surface_faces(i, j, k);
  std::vector<SolidCell> cells(i.size());
  for (std::size_t q = 0; q < i.size(); ++q) {
    cells[q].corners = cube_corners({i[q] + 0.5, j[q] + 0.5, k[q] + 0.5}, 1.0);
    cells[q].surface_faces = surface[q];
  }
  // Strictly inside a convex quadrilateral of the page, by more than `margin`; `near` is set when
  // the point is within the margin of one of its edges.
  const auto inside = [](const std::array<std::array<double, 2>, 4>& p, double x, double y, bool& near) {
    constexpr double margin = 1e-6;
    int positive = 0, negative = 0;
    for (int e = 0; e < 4; ++e) {
      const auto& a = p[std::size_t(e)];
      const auto& b = p[std::size_t((e + 1) % 4)];
      const double length = std::hypot(b[0] - a[0], b[1] - a[1]);
      const double side = ((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])) / length;
      if (std::abs(side) < margin) near = true;
      positive += side > margin, negative += side < -margin;
    }
    return positive == 4 || negative == 4;
  };
  std::size_t checked = 0, wrong = 0;
  for (const double azimuth : {0.3, 0.5236, 1.1, 2.0, 3.5, 5.0})
    for (const double elevation : {-0.5, 0.2, 0.4363, 0.9}) {
      const ViewBasis view = ViewBasis::oblique(azimuth, elevation);
      const std::vector<ViewFace> faces = visible_faces(cells, view);
      double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
      for (const ViewFace& f : faces)
        for (const auto& c : f.corners)
          for (int a = 0; a < 2; ++a)
            lo[a] = std::min(lo[a], c[std::size_t(a)]), hi[a] = std::max(hi[a], c[std::size_t(a)]);
      constexpr int samples = 80;
      for (int sx = 0; sx < samples; ++sx)
        for (int sy = 0; sy < samples; ++sy) {
          const double x = lo[0] + (hi[0] - lo[0]) * (sx + 0.5) / samples;
          const double y = lo[1] + (hi[1] - lo[1]) * (sy + 0.5) / samples;
          bool near = false;
          std::size_t painted = cells.size();
          for (const ViewFace& f : faces)
            if (inside(f.corners, x, y, near)) painted = f.cell;
          // The ray x right + y up + t eye: each cube it crosses, entered at the largest t of its
          // slabs' far ends; the nearest cell is the one entered at the largest t.
          std::size_t truth = cells.size();
          double best = -HUGE_VAL, second = -HUGE_VAL;
          const std::array<double, 3> origin{x * view.right[0] + y * view.up[0],
                                             x * view.right[1] + y * view.up[1],
                                             x * view.right[2] + y * view.up[2]};
          for (std::size_t q = 0; q < cells.size(); ++q) {
            double enter = HUGE_VAL, leave = -HUGE_VAL;
            const double low[3] = {double(i[q]), double(j[q]), double(k[q])};
            for (int a = 0; a < 3; ++a) {
              const double d = view.eye[std::size_t(a)], o = origin[std::size_t(a)];
              if (std::abs(d) < 1e-12) {
                if (o <= low[a] || o >= low[a] + 1) enter = -HUGE_VAL, leave = HUGE_VAL;
                continue;
              }
              const double t0 = (low[a] - o) / d, t1 = (low[a] + 1 - o) / d;
              enter = std::min(enter, std::max(t0, t1)), leave = std::max(leave, std::min(t0, t1));
            }
            if (!(enter > leave)) continue;  // the ray misses the cube
            if (enter > best)
              second = best, best = enter, truth = q;
            else
              second = std::max(second, enter);
          }
          if (near || (truth < cells.size() && best - second < 1e-9)) continue;
          if (painted == cells.size() && truth == cells.size()) continue;
          ++checked;
          if (painted != truth) ++wrong;
        }
    }
  MESSAGE(cells.size() << " cells, " << checked << " points of the page from 24 directions, " << wrong
                       << " showing a cell behind the nearest");
  CHECK(checked > 50000);
  CHECK(wrong == 0);
}
