#include "engine/io/solid_view.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "engine/io/figure.h"

namespace mpstopo {
namespace {

using Vec3 = std::array<double, 3>;

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Vec3 normalised(const Vec3& a) {
  const double n = std::sqrt(dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

// The rotation matrix of a rotation vector (Rodrigues), rows.
std::array<Vec3, 3> rotation_matrix(const Vec3& r) {
  const double angle = std::sqrt(dot(r, r));
  if (!(angle > 1e-12)) return {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  const Vec3 a{r[0] / angle, r[1] / angle, r[2] / angle};
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  return {{{t * a[0] * a[0] + c, t * a[0] * a[1] - s * a[2], t * a[0] * a[2] + s * a[1]},
           {t * a[0] * a[1] + s * a[2], t * a[1] * a[1] + c, t * a[1] * a[2] - s * a[0]},
           {t * a[0] * a[2] - s * a[1], t * a[1] * a[2] + s * a[0], t * a[2] * a[2] + c}}};
}

Vec3 times(const std::array<Vec3, 3>& m, const Vec3& v) { return {dot(m[0], v), dot(m[1], v), dot(m[2], v)}; }

// The light comes from above, a little from the left and from the eye's side, so that the three
// face directions a view shows get three clearly different shades.
Vec3 light_of(const ViewBasis& v) {
  Vec3 l;
  for (int a = 0; a < 3; ++a) l[std::size_t(a)] = -0.35 * v.right[a] + 0.75 * v.up[a] + 0.55 * v.eye[a];
  return normalised(l);
}

}  // namespace

ViewBasis ViewBasis::oblique(double azimuth, double elevation) {
  ViewBasis v;
  v.eye = {std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
           std::cos(elevation) * std::cos(azimuth)};
  v.right = normalised({v.eye[2], 0, -v.eye[0]});  // +y cross eye: horizontal on the page
  v.up = {v.eye[1] * v.right[2] - v.eye[2] * v.right[1], v.eye[2] * v.right[0] - v.eye[0] * v.right[2],
          v.eye[0] * v.right[1] - v.eye[1] * v.right[0]};  // eye cross right
  return v;
}

double ViewBasis::depth(const std::array<double, 3>& x) const { return dot(eye, x); }

std::array<double, 2> ViewBasis::page(const std::array<double, 3>& x) const {
  return {dot(right, x), dot(up, x)};
}

std::array<std::array<double, 3>, 8> cube_corners(const std::array<double, 3>& centre, double spacing,
                                                  const std::array<double, 3>& rotation) {
  const std::array<Vec3, 3> turn = rotation_matrix(rotation);
  std::array<Vec3, 8> corners;
  for (int c = 0; c < 8; ++c) {
    const Vec3 offset =
        times(turn, {c & 1 ? 0.5 * spacing : -0.5 * spacing, c & 2 ? 0.5 * spacing : -0.5 * spacing,
                     c & 4 ? 0.5 * spacing : -0.5 * spacing});
    for (int a = 0; a < 3; ++a)
      corners[std::size_t(c)][std::size_t(a)] = centre[std::size_t(a)] + offset[std::size_t(a)];
  }
  return corners;
}

std::vector<ViewFace> visible_faces(const std::vector<SolidCell>& cells, const ViewBasis& view) {
  const Vec3 light = light_of(view);
  std::vector<ViewFace> faces;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const SolidCell& cell = cells[c];
    for (int d = 0; d < 6; ++d) {
      if (!(cell.surface_faces & (1u << d))) continue;
      // The face's corners, counter-clockwise seen from outside the cell: at the low or high side
      // of axis a, around the other two axes b and e in the order that makes the outward normal.
      const int a = d / 2, b = (a + 1) % 3, e = (a + 2) % 3;
      const int side = d % 2 ? 1 << a : 0;
      constexpr int around[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      std::array<int, 4> corner;
      for (int v = 0; v < 4; ++v) {
        const int w = d % 2 ? v : 3 - v;  // the low side's face is the high side's seen from behind
        corner[std::size_t(v)] = side | (around[w][0] << b) | (around[w][1] << e);
      }
      const auto& x = cell.corners;
      const auto at = [&](int v) { return x[std::size_t(corner[std::size_t(v)])]; };
      // The normal of the (possibly warped) quadrilateral: the cross product of its diagonals.
      const Vec3 p = at(0), q = at(1), r = at(2), s = at(3);
      const Vec3 d1{r[0] - p[0], r[1] - p[1], r[2] - p[2]}, d2{s[0] - q[0], s[1] - q[1], s[2] - q[2]};
      const Vec3 cross{d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2],
                       d1[0] * d2[1] - d1[1] * d2[0]};
      const double length = std::sqrt(dot(cross, cross));
      if (!(length > 0)) continue;
      const Vec3 normal{cross[0] / length, cross[1] / length, cross[2] / length};
      if (!(dot(normal, view.eye) > 1e-9)) continue;  // turned away from the eye
      ViewFace f;
      f.cell = c;
      f.shade = 0.5 + 0.5 * std::max(0.0, dot(normal, light));
      Vec3 mean{0, 0, 0};
      for (int v = 0; v < 4; ++v) {
        f.corners[std::size_t(v)] = view.page(at(v));
        for (int m = 0; m < 3; ++m) mean[std::size_t(m)] += 0.25 * at(v)[std::size_t(m)];
      }
      f.depth = view.depth(mean);
      faces.push_back(f);
    }
  }
  // Far to near; equal depths in the cells' order, so that the picture is the same every time.
  std::stable_sort(faces.begin(), faces.end(),
                   [](const ViewFace& x, const ViewFace& y) { return x.depth < y.depth; });
  return faces;
}

void write_solid_view(const std::filesystem::path& file, const std::vector<SolidCell>& cells,
                      const SolidViewOptions& o) {
  if (!(o.spacing > 0)) throw std::invalid_argument("write_solid_view: spacing must be positive");
  const ViewBasis& view = o.view;
  const std::vector<ViewFace> faces = visible_faces(cells, view);
  double vmin = HUGE_VAL, vmax = -HUGE_VAL;
  for (const SolidCell& c : cells)
    if (!c.support && std::isfinite(c.value)) vmin = std::min(vmin, c.value), vmax = std::max(vmax, c.value);
  if (!(vmax > vmin)) vmin = std::isfinite(vmin) ? vmin : 0, vmax = vmin + 1;

  // The wire frame's corners and edges (corner bits: x, y, z at the box's high side).
  const bool box = o.box_lo[0] < o.box_hi[0] && o.box_lo[1] < o.box_hi[1] && o.box_lo[2] < o.box_hi[2];
  std::array<std::array<double, 2>, 8> frame{};
  for (int v = 0; v < 8; ++v)
    frame[std::size_t(v)] = view.page({v & 1 ? o.box_hi[0] : o.box_lo[0], v & 2 ? o.box_hi[1] : o.box_lo[1],
                                       v & 4 ? o.box_hi[2] : o.box_lo[2]});
  double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL;
  const auto extend = [&](const std::array<double, 2>& p) {
    xmin = std::min(xmin, p[0]), xmax = std::max(xmax, p[0]), ymin = std::min(ymin, p[1]),
    ymax = std::max(ymax, p[1]);
  };
  for (const ViewFace& f : faces)
    for (const auto& p : f.corners) extend(p);
  if (box)
    for (const auto& p : frame) extend(p);
  if (!(xmax > xmin) || !(ymax > ymin)) xmin = ymin = 0, xmax = ymax = o.spacing;

  const double scale = std::min(o.max_width / (xmax - xmin), o.max_height / (ymax - ymin));  // pixels a metre
  const double draw_w = std::ceil((xmax - xmin) * scale), draw_h = std::ceil((ymax - ymin) * scale);
  // Room around the drawing for the load arrows, below the title, and for the axes' directions.
  const double margin = 56, top = 60 + margin, bar_gap = 24, bar_w = 18, bar_labels = 90;
  const double bar_h = std::max(draw_h, 160.0);
  const double width = margin + draw_w + margin + bar_gap + bar_w + bar_labels;
  const double height = top + bar_h + margin;
  Figure f(width, height, file);
  cairo_t* cr = f.context();
  const double oy = top + (bar_h - draw_h) / 2;
  const auto X = [&](double x) { return margin + (x - xmin) * scale; };
  const auto Y = [&](double y) { return oy + (ymax - y) * scale; };  // up on the page

  f.colour({0, 0, 0});
  f.text(16, 28, f.fitted(o.title, 15, width - 26, true), 15, TextAlign::left, true);
  if (box) {
    f.colour({190, 190, 190});
    cairo_set_line_width(cr, 1);
    for (int v = 0; v < 8; ++v)
      for (int bit = 1; bit < 8; bit <<= 1)
        if (!(v & bit)) {
          cairo_move_to(cr, X(frame[std::size_t(v)][0]), Y(frame[std::size_t(v)][1]));
          cairo_line_to(cr, X(frame[std::size_t(v | bit)][0]), Y(frame[std::size_t(v | bit)][1]));
        }
    cairo_stroke(cr);
  }
  // Each face filled and traced in its own colour, so that neighbours leave no seam; with an edge
  // a little darker where a cell is large enough on the page for its edges to help.
  const double cell_pixels = o.spacing * scale;
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (const ViewFace& face : faces) {
    const SolidCell& cell = cells[face.cell];
    const Rgb base = cell.support ? Rgb{90, 90, 90} : colour_map((cell.value - vmin) / (vmax - vmin));
    Rgb shaded;
    for (int m = 0; m < 3; ++m)
      shaded[std::size_t(m)] = std::uint8_t(std::lround(base[std::size_t(m)] * face.shade));
    cairo_move_to(cr, X(face.corners[0][0]), Y(face.corners[0][1]));
    for (int v = 1; v < 4; ++v)
      cairo_line_to(cr, X(face.corners[std::size_t(v)][0]), Y(face.corners[std::size_t(v)][1]));
    cairo_close_path(cr);
    f.colour(shaded);
    cairo_fill_preserve(cr);
    cairo_set_line_width(cr, 0.6);
    cairo_stroke_preserve(cr);
    if (cell_pixels >= 6) {
      f.colour({0, 0, 0}, 0.22);
      cairo_set_line_width(cr, 0.5);
      cairo_stroke_preserve(cr);
    }
    cairo_new_path(cr);
  }
  // Loads: an arrow into the point where each acts, along its direction on the page.
  for (const SolidArrow& a : o.loads) {
    const std::array<double, 2> d = view.page(a.direction);
    const double n = std::hypot(d[0], d[1]);
    if (!(n > 1e-9 * std::sqrt(dot(a.direction, a.direction)))) continue;  // along the line of sight
    const std::array<double, 2> p = view.page(a.at);
    draw_load_arrow(f, X(p[0]), Y(p[1]), d[0] / n, -d[1] / n, 46);
  }
  // The axes' directions, bottom left.
  const double ox = 30, oyy = height - 24;
  cairo_set_line_width(cr, 1.5);
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 e{0, 0, 0};
    e[std::size_t(axis)] = 1;
    const std::array<double, 2> d = view.page(e);
    f.colour({0, 0, 0});
    cairo_move_to(cr, ox, oyy);
    cairo_line_to(cr, ox + 22 * d[0], oyy - 22 * d[1]);
    cairo_stroke(cr);
    f.text(ox + 30 * d[0], oyy - 30 * d[1] + 4,
           axis == 0   ? "x"
           : axis == 1 ? "y"
                       : "z",
           11, TextAlign::centre);
  }
  draw_colour_bar(f, margin + draw_w + margin + bar_gap, top, bar_w, bar_h, vmin, vmax,
                  o.quantity + (o.unit.empty() ? "" : " (" + o.unit + ")"), bar_w + bar_labels - 10);
  f.write();
}

}  // namespace mpstopo
