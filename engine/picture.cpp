#include "engine/picture.h"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/bitmap_font.h"

namespace mpstopo {
namespace {

using Rgb = std::array<std::uint8_t, 3>;

// A perceptually ordered colour map (samples of viridis), linearly interpolated.
Rgb colour_of(double t) {
  static const std::array<std::array<double, 3>, 6> stops = {{{68, 1, 84},
                                                              {65, 68, 135},
                                                              {42, 120, 142},
                                                              {34, 168, 132},
                                                              {122, 209, 81},
                                                              {253, 231, 37}}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * double(stops.size() - 1);
  const std::size_t k = std::min(std::size_t(t), stops.size() - 2);
  const double f = t - double(k);
  Rgb c;
  for (int ch = 0; ch < 3; ++ch)
    c[std::size_t(ch)] = std::uint8_t(std::lround(stops[k][std::size_t(ch)] * (1 - f) + stops[k + 1][std::size_t(ch)] * f));
  return c;
}

class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), pixels_(std::size_t(w) * std::size_t(h), Rgb{255, 255, 255}) {}
  void set(int x, int y, Rgb c) {
    if (x >= 0 && y >= 0 && x < w_ && y < h_) pixels_[std::size_t(y) * std::size_t(w_) + std::size_t(x)] = c;
  }
  void fill(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) set(x, y, c);
  }
  void text(int x, int y, const std::string& s, int scale, Rgb c = {0, 0, 0}) {
    for (char ch : s) {
      const auto g = glyph(ch);
      for (int r = 0; r < glyph_height; ++r)
        for (int col = 0; col < glyph_width; ++col)
          if (g[std::size_t(r)] & (1 << (glyph_width - 1 - col))) fill(x + col * scale, y + r * scale, x + (col + 1) * scale, y + (r + 1) * scale, c);
      x += (glyph_width + 1) * scale;
    }
  }
  static int text_width(const std::string& s, int scale) { return int(s.size()) * (glyph_width + 1) * scale; }
  void write(const std::filesystem::path& file) const {
    FILE* f = std::fopen(file.c_str(), "wb");
    if (!f) throw std::runtime_error(file.string() + ": cannot open for writing");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info || setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      std::fclose(f);
      throw std::runtime_error(file.string() + ": PNG encoding failed");
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, png_uint_32(w_), png_uint_32(h_), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < h_; ++y)
      png_write_row(png, reinterpret_cast<png_const_bytep>(&pixels_[std::size_t(y) * std::size_t(w_)]));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fclose(f) != 0) throw std::runtime_error(file.string() + ": write failed");
  }

 private:
  int w_, h_;
  std::vector<Rgb> pixels_;
};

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
  const int width = std::max(margin + draw_w + 2 * margin + bar_w + 8 + label_w + margin,
                             Canvas::text_width(o.title, 2) + 2 * margin);
  const int height = title_h + bar_h + margin;
  Canvas canvas(width, height);
  canvas.text(margin, margin, o.title, 2);
  const int ox = margin, oy = title_h + (bar_h - draw_h) / 2;
  const double px = per_cell / o.spacing;
  for (const auto& s : squares) {
    const int x0 = int(std::lround((s.x - 0.5 * o.spacing - xmin) * px));
    const int y0 = int(std::lround((ymax - s.y - 0.5 * o.spacing) * px));  // y up
    canvas.fill(ox + x0, oy + y0, ox + x0 + per_cell, oy + y0 + per_cell, colour_of((s.value - vmin) / (vmax - vmin)));
  }
  // The scale: a bar from vmin (bottom) to vmax (top), with its end values.
  const int bx = ox + draw_w + 2 * margin, by = title_h;
  for (int y = 0; y < bar_h; ++y) canvas.fill(bx, by + y, bx + bar_w, by + y + 1, colour_of(1.0 - double(y) / (bar_h - 1)));
  canvas.text(bx + bar_w + 8, by, top, 2);
  canvas.text(bx + bar_w + 8, by + bar_h - 2 * glyph_height, bottom, 2);
  canvas.write(file);
}

}  // namespace mpstopo
