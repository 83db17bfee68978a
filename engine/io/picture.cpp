#include "engine/io/picture.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/io/figure.h"

namespace mpstopo {

void write_picture(const std::filesystem::path& file, const std::vector<ParticleSquare>& squares,
                   const PictureOptions& o) {
  if (!(o.spacing > 0)) throw std::invalid_argument("write_picture: spacing must be positive");
  const double h = 0.5 * o.spacing;
  double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL;
  double vmin = HUGE_VAL, vmax = -HUGE_VAL;
  const auto extend = [&](double x, double y, double r) {
    xmin = std::min(xmin, x - r), xmax = std::max(xmax, x + r), ymin = std::min(ymin, y - r),
    ymax = std::max(ymax, y + r);
  };
  // A rotated square reaches sqrt(2) half sides out.
  for (const auto& s : squares) {
    extend(s.x, s.y, s.rotation == 0 ? h : h * std::sqrt(2.0));
    if (std::isfinite(s.value)) vmin = std::min(vmin, s.value), vmax = std::max(vmax, s.value);
  }
  for (const auto& c : o.domain) extend(c[0], c[1], h);
  if (!(xmax > xmin)) xmin = ymin = 0, xmax = ymax = o.spacing;
  if (o.fixed_range) vmin = o.range_min, vmax = o.range_max;
  if (!(vmax > vmin)) vmin = std::isfinite(vmin) ? vmin : 0, vmax = vmin + 1;

  // Whole pixels a cell keep the squares crisp in a PNG: no grey seams between particles.
  const double cells_x = (xmax - xmin) / o.spacing, cells_y = (ymax - ymin) / o.spacing;
  const double per_cell = std::max(1.0, std::floor(std::min(o.max_width / cells_x, o.max_height / cells_y)));
  const double draw_w = std::ceil(cells_x * per_cell), draw_h = std::ceil(cells_y * per_cell);
  // The top margin leaves room for a load arrow at the top edge below the title.
  const double left = 70, top = 72, bottom = 52, bar_gap = 24, bar_w = 18, bar_labels = 90;
  const double bar_h = std::max(draw_h, 160.0);
  const double width = left + draw_w + bar_gap + bar_w + bar_labels, height = top + bar_h + bottom;
  Figure f(width, height, file);
  cairo_t* cr = f.context();
  const double px = per_cell / o.spacing;  // pixels a metre
  const double oy = top + (bar_h - draw_h) / 2;
  const auto X = [&](double x) { return left + (x - xmin) * px; };
  const auto Y = [&](double y) { return oy + (ymax - y) * px; };  // y up

  f.colour({0, 0, 0});
  f.text(left, 28, f.fitted(o.title, 15, width - left - 10, true), 15, TextAlign::left, true);
  // Removed material: the domain's cells, light grey under the design.
  f.colour({221, 221, 221});
  for (const auto& c : o.domain) cairo_rectangle(cr, X(c[0] - h), Y(c[1] + h), per_cell, per_cell);
  cairo_fill(cr);
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  for (const auto& s : squares) {
    f.colour(colour_map((s.value - vmin) / (vmax - vmin)));
    if (s.rotation == 0) {
      cairo_rectangle(cr, X(s.x - h), Y(s.y + h), per_cell, per_cell);
    } else {
      // A turned square, a little larger so that neighbours turned alike leave no seam.
      cairo_save(cr);
      cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
      cairo_translate(cr, X(s.x), Y(s.y));
      cairo_rotate(cr, -s.rotation);  // y is down on the page
      cairo_rectangle(cr, -0.55 * per_cell, -0.55 * per_cell, 1.1 * per_cell, 1.1 * per_cell);
      cairo_fill(cr);
      cairo_restore(cr);
      continue;
    }
    cairo_fill(cr);
  }
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
  // Supports: dark cells with a white hatch.
  for (const auto& c : o.supports) {
    f.colour({60, 60, 60});
    cairo_rectangle(cr, X(c[0] - h), Y(c[1] + h), per_cell, per_cell);
    cairo_fill(cr);
    if (per_cell >= 4) {
      f.colour({255, 255, 255});
      cairo_set_line_width(cr, std::clamp(per_cell / 8, 0.5, 2.0));
      cairo_move_to(cr, X(c[0] - h), Y(c[1] - h));
      cairo_line_to(cr, X(c[0] + h), Y(c[1] + h));
      cairo_stroke(cr);
    }
  }
  // Loads: an arrow into the point where each acts.
  for (const LoadArrow& a : o.loads) {
    const double n = std::hypot(a.fx, a.fy);
    if (!(n > 0)) continue;
    draw_load_arrow(f, X(a.x), Y(a.y), a.fx / n, -a.fy / n, 42);
  }
  // Axes in the length unit, below and left of the drawing.
  f.colour({0, 0, 0});
  cairo_set_line_width(cr, 1);
  const std::string lu = o.length_unit.empty() ? "" : " (" + o.length_unit + ")";
  for (const double t : axis_ticks(xmin, xmax, int(std::max(2.0, draw_w / 110)))) {
    cairo_move_to(cr, std::round(X(t)) + 0.5, oy + draw_h);
    cairo_line_to(cr, std::round(X(t)) + 0.5, oy + draw_h + 5);
    cairo_stroke(cr);
    f.text(X(t), oy + draw_h + 18, tick_label(t), 11, TextAlign::centre);
  }
  f.text(left + draw_w / 2, oy + draw_h + 36, o.x_axis + lu, 12, TextAlign::centre);
  for (const double t : axis_ticks(ymin, ymax, int(std::max(2.0, draw_h / 70)))) {
    cairo_move_to(cr, left - 5, std::round(Y(t)) + 0.5);
    cairo_line_to(cr, left, std::round(Y(t)) + 0.5);
    cairo_stroke(cr);
    f.text(left - 8, Y(t) + 4, tick_label(t), 11, TextAlign::right);
  }
  cairo_save(cr);
  cairo_translate(cr, 16, oy + draw_h / 2);
  cairo_rotate(cr, -M_PI / 2);
  f.text(0, 0, o.y_axis + lu, 12, TextAlign::centre);
  cairo_restore(cr);
  cairo_rectangle(cr, left - 0.5, oy - 0.5, draw_w + 1, draw_h + 1);
  cairo_stroke(cr);

  draw_colour_bar(f, left + draw_w + bar_gap, top, bar_w, bar_h, vmin, vmax,
                  o.quantity + (o.unit.empty() ? "" : " (" + o.unit + ")"), bar_w + bar_labels - 10);
  f.write();
}

}  // namespace mpstopo
