#include "engine/io/figure.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/io/output_file.h"

namespace mpstopo {
namespace {

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void check(cairo_status_t status, const std::filesystem::path& file) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw EnvironmentError(file.string() + ": cannot draw the figure (" + cairo_status_to_string(status) +
                           ")");
}

}  // namespace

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

FigureFormat figure_format(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".svg") return FigureFormat::svg;
  if (ext == ".pdf") return FigureFormat::pdf;
  return FigureFormat::png;
}

Figure::Figure(double width, double height, const std::filesystem::path& file)
    : width_(width), height_(height), file_(file) {
  switch (figure_format(file)) {
    case FigureFormat::png:
      surface_ =
          cairo_image_surface_create(CAIRO_FORMAT_RGB24, int(std::ceil(width)), int(std::ceil(height)));
      break;
    case FigureFormat::svg:
      surface_ = cairo_svg_surface_create_for_stream(append, &bytes_, width, height);
      break;
    case FigureFormat::pdf:
      surface_ = cairo_pdf_surface_create_for_stream(append, &bytes_, width, height);
      break;
  }
  cr_ = cairo_create(surface_);
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_rectangle(cr_, 0, 0, width, height);
  cairo_fill(cr_);
}

Figure::~Figure() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

void Figure::colour(Rgb c, double alpha) const {
  cairo_set_source_rgba(cr_, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, alpha);
}

double Figure::text_width(const std::string& s, double size, bool bold) const {
  cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr_, s.c_str(), &e);
  return e.x_advance;
}

double Figure::text(double x, double y, const std::string& s, double size, TextAlign align, bool bold) const {
  const double w = text_width(s, size, bold);
  const double x0 = align == TextAlign::left ? x : align == TextAlign::centre ? x - w / 2 : x - w;
  cairo_move_to(cr_, x0, y);
  cairo_show_text(cr_, s.c_str());
  return w;
}

std::string Figure::fitted(const std::string& s, double size, double width, bool bold) const {
  if (text_width(s, size, bold) <= width) return s;
  // Halve the length until it fits, then grow it back a character at a time: a long title costs
  // a few dozen measurements, not one per character.
  std::size_t n = s.size();
  while (n > 0 && text_width(s.substr(0, n) + "...", size, bold) > width) n /= 2;
  while (n + 1 < s.size() && text_width(s.substr(0, n + 1) + "...", size, bold) <= width) ++n;
  // Do not cut a UTF-8 character.
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return s.substr(0, n) + "...";
}

void Figure::write() {
  const cairo_status_t drawn = cairo_status(cr_);
  if (drawn == CAIRO_STATUS_SUCCESS && figure_format(file_) == FigureFormat::png)
    check(cairo_surface_write_to_png_stream(surface_, append, &bytes_), file_);
  cairo_surface_finish(surface_);  // an SVG or PDF surface writes its end now
  check(drawn, file_);
  check(cairo_surface_status(surface_), file_);
  write_file(file_, bytes_);
}

std::vector<double> axis_ticks(double lo, double hi, int count, bool log) {
  std::vector<double> t;
  if (!(hi > lo)) return {lo};
  if (log) {
    for (double d = std::floor(std::log10(lo)); d <= std::ceil(std::log10(hi)); ++d) {
      const double v = std::pow(10.0, d);
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.push_back(v);
    }
    return t;
  }
  const double raw = (hi - lo) / std::max(count, 1), mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / mag < 1.5   ? mag
                      : raw / mag < 3.5 ? 2 * mag
                      : raw / mag < 7.5 ? 5 * mag
                                        : 10 * mag;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < 1e-12 * step ? 0 : v);
  return t;
}

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

void draw_load_arrow(const Figure& f, double tx, double ty, double dx, double dy, double length) {
  cairo_t* cr = f.context();
  const double head = 10;
  f.colour({214, 39, 40});
  cairo_set_line_width(cr, 3);
  cairo_move_to(cr, tx - dx * length, ty - dy * length);
  cairo_line_to(cr, tx - dx * head, ty - dy * head);
  cairo_stroke(cr);
  cairo_move_to(cr, tx, ty);
  cairo_line_to(cr, tx - dx * head - dy * head * 0.5, ty - dy * head + dx * head * 0.5);
  cairo_line_to(cr, tx - dx * head + dy * head * 0.5, ty - dy * head - dx * head * 0.5);
  cairo_close_path(cr);
  cairo_fill(cr);
}

void draw_colour_bar(const Figure& f, double x, double y, double w, double h, double vmin, double vmax,
                     const std::string& label, double label_offset) {
  cairo_t* cr = f.context();
  for (int k = 0; k < int(h); ++k) {
    f.colour(colour_map(1.0 - double(k) / (h - 1)));
    cairo_rectangle(cr, x, y + k, w, 1.5);
    cairo_fill(cr);
  }
  f.colour({0, 0, 0});
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, x - 0.5, y - 0.5, w + 1, h + 1);
  cairo_stroke(cr);
  for (const double t : axis_ticks(vmin, vmax, 5)) {
    const double ty = y + h * (1 - (t - vmin) / (vmax - vmin));
    cairo_move_to(cr, x + w, ty);
    cairo_line_to(cr, x + w + 4, ty);
    cairo_stroke(cr);
    f.text(x + w + 7, ty + 4, tick_label(t), 11);
  }
  cairo_save(cr);
  cairo_translate(cr, x + label_offset, y + h / 2);
  cairo_rotate(cr, -M_PI / 2);
  f.text(0, 0, label, 12, TextAlign::centre);
  cairo_restore(cr);
}

}  // namespace mpstopo
