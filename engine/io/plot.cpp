#include "engine/io/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/io/bitmap_font.h"

namespace mpstopo {
namespace {

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Tick values: decades for a log axis, a 1-2-5 step for a linear one.
std::vector<double> ticks(double lo, double hi, bool log) {
  std::vector<double> t;
  if (log) {
    for (double d = std::floor(std::log10(lo)); d <= std::ceil(std::log10(hi)); ++d) {
      const double v = std::pow(10.0, d);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.push_back(v);
    }
    return t;
  }
  const double raw = (hi - lo) / 5, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / mag < 1.5   ? mag
                      : raw / mag < 3.5 ? 2 * mag
                      : raw / mag < 7.5 ? 5 * mag
                                        : 10 * mag;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < 1e-12 * step ? 0 : v);
  return t;
}

}  // namespace

Rgb series_colour(std::size_t k) {
  static const Rgb palette[] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44},   {148, 103, 189},
                                {255, 127, 14}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127}};
  return palette[k % (sizeof palette / sizeof palette[0])];
}

void write_plot(const std::filesystem::path& file, const std::vector<PlotSeries>& series,
                const PlotOptions& o) {
  double xlo = HUGE_VAL, xhi = -HUGE_VAL, ylo = HUGE_VAL, yhi = -HUGE_VAL;
  for (const auto& s : series)
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      const double x = s.x[k], y = s.y[k];
      if (!std::isfinite(x) || !std::isfinite(y) || (o.log_x && x <= 0) || (o.log_y && y <= 0)) continue;
      xlo = std::min(xlo, x), xhi = std::max(xhi, x), ylo = std::min(ylo, y), yhi = std::max(yhi, y);
    }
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
  Canvas c(o.width, o.height);
  const int left = 90, right = 20, top = 40, bottom = 60;
  const int pw = o.width - left - right, ph = o.height - top - bottom;
  const auto fx = [&](double x) {
    const double t = o.log_x ? (std::log10(x) - std::log10(xlo)) / (std::log10(xhi) - std::log10(xlo))
                             : (x - xlo) / (xhi - xlo);
    return left + int(std::lround(t * pw));
  };
  const auto fy = [&](double y) {
    const double t = o.log_y ? (std::log10(y) - std::log10(ylo)) / (std::log10(yhi) - std::log10(ylo))
                             : (y - ylo) / (yhi - ylo);
    return top + ph - int(std::lround(t * ph));
  };
  const Rgb grid{225, 225, 225}, ink{0, 0, 0};
  for (double t : ticks(xlo, xhi, o.log_x)) {
    c.line(fx(t), top, fx(t), top + ph, grid);
    const std::string s = tick_label(t);
    c.text(fx(t) - Canvas::text_width(s, 1), top + ph + 8, s, 2);
  }
  for (double t : ticks(ylo, yhi, o.log_y)) {
    c.line(left, fy(t), left + pw, fy(t), grid);
    const std::string s = tick_label(t);
    c.text(left - 8 - Canvas::text_width(s, 2), fy(t) - glyph_height, s, 2);
  }
  c.line(left, top, left, top + ph, ink);
  c.line(left, top + ph, left + pw, top + ph, ink);
  c.line(left + pw, top, left + pw, top + ph, ink);
  c.line(left, top, left + pw, top, ink);
  c.text(left, 6, Canvas::fitted_text(o.title, 2, o.width - left), 2);
  c.text(left + pw / 2 - Canvas::text_width(o.x_label, 2) / 2, o.height - 24, o.x_label, 2);
  c.text(8, top - 12, o.y_label, 1);
  for (const auto& s : series) {
    int px = 0, py = 0;
    bool have = false;
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      const double x = s.x[k], y = s.y[k];
      if (!std::isfinite(x) || !std::isfinite(y) || (o.log_x && x <= 0) || (o.log_y && y <= 0)) {
        have = false;
        continue;
      }
      const int qx = fx(x), qy = fy(y);
      if (have && s.lines) c.line(px, py, qx, qy, s.colour, 2);
      if (s.markers) c.fill(qx - 3, qy - 3, qx + 4, qy + 4, s.colour);
      px = qx, py = qy, have = true;
    }
  }
  int ly = top + 10;
  for (const auto& s : series) {
    if (s.label.empty()) continue;
    const int lx = left + pw - 20 - Canvas::text_width(s.label, 2) - 30;
    c.fill(lx, ly + 4, lx + 20, ly + 10, s.colour);
    c.text(lx + 28, ly, s.label, 2);
    ly += 22;
  }
  c.write_png(file);
}

}  // namespace mpstopo
