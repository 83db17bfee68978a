#include "engine/io/picture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/io/bitmap_font.h"
#include "engine/io/canvas.h"

namespace mpstopo {
namespace {

std::string format_value(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

void write_picture(const std::filesystem::path& file, const std::vector<ParticleSquare>& squares,
                   const PictureOptions& o) {
  if (!(o.spacing > 0)) throw std::invalid_argument("write_picture: spacing must be positive");
  double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL;
  double vmin = HUGE_VAL, vmax = -HUGE_VAL;
  for (const auto& s : squares) {
    xmin = std::min(xmin, s.x - 0.5 * o.spacing);
    xmax = std::max(xmax, s.x + 0.5 * o.spacing);
    ymin = std::min(ymin, s.y - 0.5 * o.spacing);
    ymax = std::max(ymax, s.y + 0.5 * o.spacing);
    if (std::isfinite(s.value)) vmin = std::min(vmin, s.value), vmax = std::max(vmax, s.value);
  }
  if (squares.empty()) xmin = ymin = 0, xmax = ymax = o.spacing;
  if (o.fixed_range) vmin = o.range_min, vmax = o.range_max;
  if (!(vmax > vmin)) vmin = std::isfinite(vmin) ? vmin : 0, vmax = vmin + 1;
  // Whole pixels per cell keep the squares crisp: no grey seams between particles.
  const double cells_x = (xmax - xmin) / o.spacing, cells_y = (ymax - ymin) / o.spacing;
  const int per_cell = std::max(2, int(std::floor(std::min(o.max_width / cells_x, o.max_height / cells_y))));
  const int draw_w = int(std::ceil(cells_x * per_cell)), draw_h = int(std::ceil(cells_y * per_cell));
  const int margin = 16, title_h = 2 * glyph_height + 2 * margin, bar_w = 24;
  const std::string top = format_value(vmax) + " " + o.unit, bottom = format_value(vmin) + " " + o.unit;
  const int label_w = std::max(Canvas::text_width(top, 2), Canvas::text_width(bottom, 2));
  const int bar_h = std::max(draw_h, 160);
  // A long title is cut to the picture, never the picture widened to the title: a cosmetic input
  // cannot make the picture too large to encode after the work is done.
  const int width = std::max(margin + draw_w + 2 * margin + bar_w + 8 + label_w + margin,
                             std::min(Canvas::text_width(o.title, 2), o.max_width) + 2 * margin);
  const int height = title_h + bar_h + margin;
  Canvas canvas(width, height);
  canvas.text(margin, margin, Canvas::fitted_text(o.title, 2, width - 2 * margin), 2);
  const int ox = margin, oy = title_h + (bar_h - draw_h) / 2;
  const double px = per_cell / o.spacing;
  for (const auto& s : squares) {
    const int x0 = int(std::lround((s.x - 0.5 * o.spacing - xmin) * px));
    const int y0 = int(std::lround((ymax - s.y - 0.5 * o.spacing) * px));  // y up
    canvas.fill(ox + x0, oy + y0, ox + x0 + per_cell, oy + y0 + per_cell,
                colour_map((s.value - vmin) / (vmax - vmin)));
  }
  // The scale: a bar from vmin (bottom) to vmax (top), with its end values.
  const int bx = ox + draw_w + 2 * margin, by = title_h;
  for (int y = 0; y < bar_h; ++y)
    canvas.fill(bx, by + y, bx + bar_w, by + y + 1, colour_map(1.0 - double(y) / (bar_h - 1)));
  canvas.text(bx + bar_w + 8, by, top, 2);
  canvas.text(bx + bar_w + 8, by + bar_h - 2 * glyph_height, bottom, 2);
  canvas.write_png(file);
}

}  // namespace mpstopo
