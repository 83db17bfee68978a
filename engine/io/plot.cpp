#include "engine/io/plot.h"

#include <algorithm>
#include <cmath>

#include "engine/io/figure.h"

namespace mpstopo {

Rgb series_colour(std::size_t k) {
  static const Rgb palette[] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44},   {148, 103, 189},
                                {255, 127, 14}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127}};
  return palette[k % (sizeof palette / sizeof palette[0])];
}

void write_plot(const std::filesystem::path& file, const std::vector<PlotSeries>& series,
                const PlotOptions& o) {
  const auto usable = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && !(o.log_x && x <= 0) && !(o.log_y && y <= 0);
  };
  double xlo = HUGE_VAL, xhi = -HUGE_VAL, ylo = HUGE_VAL, yhi = -HUGE_VAL;
  for (const auto& s : series)
    for (std::size_t k = 0; k < s.x.size(); ++k)
      if (usable(s.x[k], s.y[k]))
        xlo = std::min(xlo, s.x[k]), xhi = std::max(xhi, s.x[k]), ylo = std::min(ylo, s.y[k]),
        yhi = std::max(yhi, s.y[k]);
  if (!(xhi >= xlo)) xlo = 0, xhi = 1;
  if (!(yhi >= ylo)) ylo = 0, yhi = 1;
  const auto widen = [](double& lo, double& hi, bool log) {
    if (log) {
      lo = std::pow(10.0, std::floor(std::log10(lo)));
      hi = std::pow(10.0, std::ceil(std::log10(hi)));
      if (hi <= lo) hi = lo * 10;
    } else {
      if (hi <= lo) lo -= 0.5, hi += 0.5;
      const double pad = 0.05 * (hi - lo);
      lo -= pad, hi += pad;
    }
  };
  widen(xlo, xhi, o.log_x);
  widen(ylo, yhi, o.log_y);
  Figure f(o.width, o.height, file);
  cairo_t* cr = f.context();
  const double left = 84, right = 20, top = 44, bottom = 58;
  const double pw = o.width - left - right, ph = o.height - top - bottom;
  const auto fx = [&](double x) {
    const double t = o.log_x ? (std::log10(x) - std::log10(xlo)) / (std::log10(xhi) - std::log10(xlo))
                             : (x - xlo) / (xhi - xlo);
    return left + t * pw;
  };
  const auto fy = [&](double y) {
    const double t = o.log_y ? (std::log10(y) - std::log10(ylo)) / (std::log10(yhi) - std::log10(ylo))
                             : (y - ylo) / (yhi - ylo);
    return top + ph - t * ph;
  };
  cairo_set_line_width(cr, 1);
  for (const double t : axis_ticks(xlo, xhi, 6, o.log_x)) {
    f.colour({225, 225, 225});
    cairo_move_to(cr, std::round(fx(t)) + 0.5, top);
    cairo_line_to(cr, std::round(fx(t)) + 0.5, top + ph);
    cairo_stroke(cr);
    f.colour({0, 0, 0});
    f.text(fx(t), top + ph + 18, tick_label(t), 12, TextAlign::centre);
  }
  for (const double t : axis_ticks(ylo, yhi, 6, o.log_y)) {
    f.colour({225, 225, 225});
    cairo_move_to(cr, left, std::round(fy(t)) + 0.5);
    cairo_line_to(cr, left + pw, std::round(fy(t)) + 0.5);
    cairo_stroke(cr);
    f.colour({0, 0, 0});
    f.text(left - 8, fy(t) + 4, tick_label(t), 12, TextAlign::right);
  }
  f.colour({0, 0, 0});
  cairo_rectangle(cr, left + 0.5, top + 0.5, pw, ph);
  cairo_stroke(cr);
  f.text(left, 26, f.fitted(o.title, 15, o.width - left - right, true), 15, TextAlign::left, true);
  f.text(left + pw / 2, o.height - 16, o.x_label, 13, TextAlign::centre);
  cairo_save(cr);
  cairo_translate(cr, 20, top + ph / 2);
  cairo_rotate(cr, -M_PI / 2);
  f.text(0, 0, o.y_label, 13, TextAlign::centre);
  cairo_restore(cr);
  // The series, clipped to the plot area.
  cairo_save(cr);
  cairo_rectangle(cr, left, top, pw, ph);
  cairo_clip(cr);
  for (const auto& s : series) {
    f.colour(s.colour);
    cairo_set_line_width(cr, 2);
    bool have = false;
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (!usable(s.x[k], s.y[k])) {
        have = false;
        continue;
      }
      if (s.lines)
        have ? cairo_line_to(cr, fx(s.x[k]), fy(s.y[k])) : cairo_move_to(cr, fx(s.x[k]), fy(s.y[k]));
      have = true;
    }
    if (s.lines) cairo_stroke(cr);
    if (s.markers)
      for (std::size_t k = 0; k < s.x.size(); ++k)
        if (usable(s.x[k], s.y[k])) {
          cairo_arc(cr, fx(s.x[k]), fy(s.y[k]), 3, 0, 2 * M_PI);
          cairo_fill(cr);
        }
  }
  cairo_restore(cr);
  double ly = top + 22;
  for (const auto& s : series) {
    if (s.label.empty()) continue;
    const double lx = left + pw - 16 - f.text_width(s.label, 12) - 30;
    f.colour(s.colour);
    cairo_rectangle(cr, lx, ly - 8, 22, 4);
    cairo_fill(cr);
    f.colour({0, 0, 0});
    f.text(lx + 30, ly - 2, s.label, 12);
    ly += 20;
  }
  f.write();
}

}  // namespace mpstopo
