// A raster image with the few drawing operations the pictures and plots need: filled
// rectangles, lines, 5 x 7 bitmap text, and PNG output (libpng).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace mpstopo {

using Rgb = std::array<std::uint8_t, 3>;

// A perceptually ordered colour map (samples of viridis) at t in [0, 1].
Rgb colour_map(double t);

class Canvas {
 public:
  Canvas(int width, int height);
  int width() const { return w_; }
  int height() const { return h_; }
  void set(int x, int y, Rgb c);
  void fill(int x0, int y0, int x1, int y1, Rgb c);
  void line(int x0, int y0, int x1, int y1, Rgb c, int thickness = 1);
  void text(int x, int y, const std::string& s, int scale, Rgb c = {0, 0, 0});
  static int text_width(const std::string& s, int scale);
  // `s`, cut and ended with "..." where it would be wider than `width` pixels.
  static std::string fitted_text(const std::string& s, int scale, int width);
  // Throws EnvironmentError naming the file when it cannot write it.
  void write_png(const std::filesystem::path& file) const;

 private:
  int w_, h_;
  std::vector<Rgb> pixels_;
};

}  // namespace mpstopo
