#include "engine/io/canvas.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "engine/io/bitmap_font.h"
#include "engine/io/output_file.h"

namespace mpstopo {

Rgb colour_map(double t) {
  static const std::array<std::array<double, 3>, 6> stops = {
      {{68, 1, 84}, {65, 68, 135}, {42, 120, 142}, {34, 168, 132}, {122, 209, 81}, {253, 231, 37}}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * double(stops.size() - 1);
  const std::size_t k = std::min(std::size_t(t), stops.size() - 2);
  const double f = t - double(k);
  Rgb c;
  for (std::size_t ch = 0; ch < 3; ++ch)
    c[ch] = std::uint8_t(std::lround(stops[k][ch] * (1 - f) + stops[k + 1][ch] * f));
  return c;
}

Canvas::Canvas(int w, int h) : w_(w), h_(h), pixels_(std::size_t(w) * std::size_t(h), Rgb{255, 255, 255}) {}

void Canvas::set(int x, int y, Rgb c) {
  if (x >= 0 && y >= 0 && x < w_ && y < h_) pixels_[std::size_t(y) * std::size_t(w_) + std::size_t(x)] = c;
}

void Canvas::fill(int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = std::max(0, y0); y < std::min(h_, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(w_, x1); ++x) set(x, y, c);
}

void Canvas::line(int x0, int y0, int x1, int y1, Rgb c, int thickness) {
  const int steps = std::max({std::abs(x1 - x0), std::abs(y1 - y0), 1});
  for (int s = 0; s <= steps; ++s) {
    const int x = x0 + (x1 - x0) * s / steps, y = y0 + (y1 - y0) * s / steps;
    fill(x - thickness / 2, y - thickness / 2, x - thickness / 2 + thickness, y - thickness / 2 + thickness,
         c);
  }
}

void Canvas::text(int x, int y, const std::string& s, int scale, Rgb c) {
  for (char ch : s) {
    const auto g = glyph(ch);
    for (int r = 0; r < glyph_height; ++r)
      for (int col = 0; col < glyph_width; ++col)
        if (g[std::size_t(r)] & (1 << (glyph_width - 1 - col)))
          fill(x + col * scale, y + r * scale, x + (col + 1) * scale, y + (r + 1) * scale, c);
    x += (glyph_width + 1) * scale;
  }
}

int Canvas::text_width(const std::string& s, int scale) { return int(s.size()) * (glyph_width + 1) * scale; }

std::string Canvas::fitted_text(const std::string& s, int scale, int width) {
  if (text_width(s, scale) <= width) return s;
  const int room = width / text_width(".", scale) - 3;
  return room > 0 ? s.substr(0, std::size_t(room)) + "..." : std::string();
}

namespace {

void append_png_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* bytes = static_cast<std::string*>(png_get_io_ptr(png));
  bytes->append(reinterpret_cast<const char*>(data), length);
}

void ignore_png_flush(png_structp) {}

// libpng reports through longjmp; its default handler would also print to stderr.
[[noreturn]] void png_failure(png_structp png, png_const_charp message) {
  *static_cast<std::string*>(png_get_error_ptr(png)) = message;
  png_longjmp(png, 1);
}

}  // namespace

void Canvas::write_png(const std::filesystem::path& file) const {
  // Encoded in memory and written through an OutputFile: the file is whole or absent.
  std::string bytes, error;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, png_failure, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error(file.string() + ": PNG encoding failed" + (error.empty() ? "" : ": " + error));
  }
  png_set_write_fn(png, &bytes, append_png_bytes, ignore_png_flush);
  png_set_IHDR(png, info, png_uint_32(w_), png_uint_32(h_), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < h_; ++y)
    png_write_row(png, reinterpret_cast<png_const_bytep>(&pixels_[std::size_t(y) * std::size_t(w_)]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  write_file(file, bytes);
}

}  // namespace mpstopo
