// One drawing code for PNG, SVG and PDF (cairo): a figure is drawn on a surface of the format
// its file name asks for, with real text (DejaVu Sans). (Not on a recording surface replayed
// into the format: cairo 1.16 leaks the SVG and PDF surfaces' snapshots of one.)
#pragma once

// Internal to the io library: its public headers do not include it (cairo's headers are not a
// dependency of the package's users).
#include <cairo.h>

#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/colour.h"

namespace mpstopo {

enum class FigureFormat { png, svg, pdf };
// By the file's extension: .svg, .pdf, else PNG.
FigureFormat figure_format(const std::filesystem::path& file);

enum class TextAlign { left, centre, right };

class Figure {
 public:
  // Width and height in pixels (PNG) or points (SVG, PDF); a white background. The format is
  // the file's (figure_format), and write() must be given that file.
  Figure(double width, double height, const std::filesystem::path& file);
  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;
  ~Figure();

  cairo_t* context() const { return cr_; }
  double width() const { return width_; }
  double height() const { return height_; }

  void colour(Rgb c, double alpha = 1) const;
  // Text with its baseline at y; returns its width.
  double text(double x, double y, const std::string& s, double size, TextAlign align = TextAlign::left,
              bool bold = false) const;
  double text_width(const std::string& s, double size, bool bold = false) const;
  // `s`, cut and ended with "..." where it would be wider than `width`.
  std::string fitted(const std::string& s, double size, double width, bool bold = false) const;

  // Writes the figure whole to its file (engine/io/output_file.h); throws EnvironmentError naming
  // the file. Once: the surface is finished.
  void write();

 private:
  double width_, height_;
  std::filesystem::path file_;
  std::string bytes_;  // what the SVG or PDF surface streams out
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

// Tick values between lo and hi: a 1-2-5 step giving about `count` ticks, or decades (log).
std::vector<double> axis_ticks(double lo, double hi, int count, bool log = false);
std::string tick_label(double v);

// A red load arrow `length` pixels long ending with its head at (tx, ty), along the unit direction
// (dx, dy) on the page (y down).
void draw_load_arrow(const Figure& f, double tx, double ty, double dx, double dy, double length);

// A vertical bar of colour_map from vmin (bottom) to vmax (top), w x h at (x, y), with ticks on
// its right and `label` turned up beside them, centred label_offset right of the bar's left edge.
void draw_colour_bar(const Figure& f, double x, double y, double w, double h, double vmin, double vmax,
                     const std::string& label, double label_offset);

}  // namespace mpstopo
