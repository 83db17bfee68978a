#include "engine/io/design_files.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "engine/io/output_file.h"

namespace mpstopo {
namespace {

// Twelve digits, not the shortest exact text: the coordinates are multiples of l0 / 2, and
// 35 x 0.0025 should reach a CAD program as 0.0875, not as the 0.08750000000000001 the double is.
std::string cad_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

std::string xml_escaped(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

using Vertex = std::array<float, 3>;

void put_triangle(std::string& out, const Vertex& normal, const Vertex& a, const Vertex& b, const Vertex& c) {
  char record[50] = {};
  std::memcpy(record, normal.data(), 12);
  std::memcpy(record + 12, a.data(), 12);
  std::memcpy(record + 24, b.data(), 12);
  std::memcpy(record + 36, c.data(), 12);
  out.append(record, 50);
}

}  // namespace

void write_outline_svg(const std::filesystem::path& file, const CellOutline& outline, double spacing,
                       const std::string& title) {
  std::int64_t xmin = std::numeric_limits<std::int64_t>::max(), ymin = xmin;
  std::int64_t xmax = std::numeric_limits<std::int64_t>::min(), ymax = xmax;
  for (const OutlineLoop& loop : outline.loops)
    for (const OutlinePoint& p : loop.points)
      xmin = std::min(xmin, p.x), xmax = std::max(xmax, p.x), ymin = std::min(ymin, p.y),
      ymax = std::max(ymax, p.y);
  if (outline.loops.empty()) xmin = xmax = ymin = ymax = 0;
  const double mm = 1000 * spacing / 2;  // millimetres per half cell
  const double width = (xmax - xmin) * mm, height = (ymax - ymin) * mm;
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << cad_number(width) << "mm\" height=\""
      << cad_number(height) << "mm\" viewBox=\"" << cad_number(xmin * mm) << ' ' << cad_number(-ymax * mm)
      << ' ' << cad_number(width) << ' ' << cad_number(height) << "\">\n<title>" << xml_escaped(title)
      << "</title>\n"
      << "<path fill=\"#3b528b\" fill-rule=\"evenodd\" stroke=\"none\" d=\"";
  // y up: the SVG's y is the scene's -y.
  for (const OutlineLoop& loop : outline.loops) {
    char command = 'M';
    for (const OutlinePoint& p : loop.points) {
      out << command << cad_number(p.x * mm) << ',' << cad_number(-p.y * mm) << ' ';
      command = 'L';
    }
    out << "Z ";
  }
  out << "\"/>\n</svg>\n";
  file_out.commit();
}

void write_outline_dxf(const std::filesystem::path& file, const CellOutline& outline, double spacing) {
  const double m = spacing / 2;
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  // Group code, then value, each on its own line.
  const auto group = [&](int code, const std::string& value) { out << code << '\n' << value << '\n'; };
  group(0, "SECTION"), group(2, "HEADER");
  group(9, "$ACADVER"), group(1, "AC1009");
  group(9, "$INSUNITS"), group(70, "6");
  group(0, "ENDSEC");
  group(0, "SECTION"), group(2, "TABLES");
  group(0, "TABLE"), group(2, "LAYER"), group(70, "2");
  for (const char* layer : {"OUTLINE", "HOLES"})
    group(0, "LAYER"), group(2, layer), group(70, "0"), group(62, layer[0] == 'O' ? "7" : "1"),
        group(6, "CONTINUOUS");
  group(0, "ENDTAB"), group(0, "ENDSEC");
  group(0, "SECTION"), group(2, "ENTITIES");
  for (const OutlineLoop& loop : outline.loops) {
    const std::string layer = loop.hole ? "HOLES" : "OUTLINE";
    group(0, "POLYLINE"), group(8, layer), group(66, "1"), group(70, "1");  // closed
    group(10, "0"), group(20, "0"), group(30, "0");
    for (const OutlinePoint& p : loop.points)
      group(0, "VERTEX"), group(8, layer), group(10, cad_number(p.x * m)), group(20, cad_number(p.y * m)),
          group(30, "0");
    group(0, "SEQEND"), group(8, layer);
  }
  group(0, "ENDSEC"), group(0, "EOF");
  file_out.commit();
}

void write_design_stl(const std::filesystem::path& file, const DesignCells& cells,
                      const CellOutline& outline) {
  const std::size_t n = cells.i.size();
  const float l0 = float(cells.spacing), t = float(cells.thickness);
  // The walls follow the unsmoothed outline's unit edges: walk each loop's long edges in steps
  // of a cell, so the walls' vertices are the cells' corners.
  std::string body;
  std::uint32_t triangles = 0;
  const auto corner = [&](std::int64_t x2, std::int64_t y2, float z) {
    return Vertex{float(x2 / 2) * l0, float(y2 / 2) * l0, z};
  };
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t x = 2 * std::int64_t(cells.i[k]), y = 2 * std::int64_t(cells.j[k]);
    const Vertex a0 = corner(x, y, 0), b0 = corner(x + 2, y, 0), c0 = corner(x + 2, y + 2, 0),
                 d0 = corner(x, y + 2, 0);
    const Vertex a1 = corner(x, y, t), b1 = corner(x + 2, y, t), c1 = corner(x + 2, y + 2, t),
                 d1 = corner(x, y + 2, t);
    put_triangle(body, {0, 0, -1}, a0, c0, b0), put_triangle(body, {0, 0, -1}, a0, d0, c0);
    put_triangle(body, {0, 0, 1}, a1, b1, c1), put_triangle(body, {0, 0, 1}, a1, c1, d1);
    triangles += 4;
  }
  for (const OutlineLoop& loop : outline.loops) {
    const std::size_t m = loop.points.size();
    for (std::size_t k = 0; k < m; ++k) {
      const OutlinePoint p = loop.points[k], q = loop.points[(k + 1) % m];
      const std::int64_t sx = (q.x > p.x) - (q.x < p.x), sy = (q.y > p.y) - (q.y < p.y);
      // Material on the left of the direction (sx, sy): the outward normal is (sy, -sx).
      const Vertex normal{float(sy), float(-sx), 0};
      for (std::int64_t x = p.x, y = p.y; x != q.x || y != q.y; x += 2 * sx, y += 2 * sy) {
        const Vertex a0 = corner(x, y, 0), b0 = corner(x + 2 * sx, y + 2 * sy, 0);
        const Vertex a1 = corner(x, y, t), b1 = corner(x + 2 * sx, y + 2 * sy, t);
        put_triangle(body, normal, a0, b0, b1), put_triangle(body, normal, a0, b1, a1);
        triangles += 2;
      }
    }
  }
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  char header[80] = {};
  std::snprintf(header, sizeof header, "mpstopo design: %zu cells of %g m, %g m thick", n, cells.spacing,
                cells.thickness);
  out.write(header, 80);
  out.write(reinterpret_cast<const char*>(&triangles), 4);
  out.write(body.data(), std::streamsize(body.size()));
  file_out.commit();
}

namespace {

void write_triangles_stl(const std::filesystem::path& file, const std::vector<SurfaceTriangle>& triangles,
                         const std::string& title) {
  std::string body;
  body.reserve(50 * triangles.size());
  const auto as_float = [](const std::array<double, 3>& v) {
    return Vertex{float(v[0]), float(v[1]), float(v[2])};
  };
  for (const SurfaceTriangle& t : triangles)
    put_triangle(body, as_float(t.normal), as_float(t.vertex[0]), as_float(t.vertex[1]),
                 as_float(t.vertex[2]));
  const std::uint32_t count = std::uint32_t(triangles.size());
  OutputFile file_out(file);
  std::ostream& out = file_out.stream();
  char header[80] = {};
  std::snprintf(header, sizeof header, "%s", title.c_str());
  out.write(header, 80);
  out.write(reinterpret_cast<const char*>(&count), 4);
  out.write(body.data(), std::streamsize(body.size()));
  file_out.commit();
}

std::string cells_title(const DesignCells& cells, const char* what) {
  char title[80];
  std::snprintf(title, sizeof title, "mpstopo design%s: %zu cells of %g m", what, cells.i.size(),
                cells.spacing);
  return title;
}

}  // namespace

CellSurface write_cells_stl(const std::filesystem::path& file, const DesignCells& cells) {
  CellSurface surface = cell_surface(cells.i, cells.j, cells.k, cells.spacing);
  write_triangles_stl(file, surface.triangles, cells_title(cells, ""));
  return surface;
}

SmoothSurface write_smooth_stl(const std::filesystem::path& file, const DesignCells& cells) {
  SmoothSurface surface = smooth_surface(cells.i, cells.j, cells.k, cells.spacing);
  write_triangles_stl(file, surface.triangles, cells_title(cells, ", smoothed"));
  return surface;
}

GeometryFormat geometry_format(const std::string& text) {
  if (text == "svg") return GeometryFormat::svg;
  if (text == "dxf") return GeometryFormat::dxf;
  if (text == "stl") return GeometryFormat::stl;
  throw std::invalid_argument("--format " + text + ": expected svg, dxf or stl");
}

std::vector<std::filesystem::path> write_design_files(const std::filesystem::path& dir,
                                                      const DesignCells& cells,
                                                      const std::vector<GeometryFormat>& formats, bool smooth,
                                                      const std::string& title) {
  const bool solid = std::find(formats.begin(), formats.end(), GeometryFormat::stl) != formats.end();
  const bool drawn =
      std::any_of(formats.begin(), formats.end(), [](GeometryFormat f) { return f != GeometryFormat::stl; });
  const auto outline_of = [&](bool smoothed) {
    return cell_outline(cells.i.data(), cells.j.data(), cells.i.size(), smoothed);
  };
  // The cells' own outline (the STL's walls, and the drawing unless smoothed), and the smoothed one.
  const CellOutline exact = solid || (drawn && !smooth) ? outline_of(false) : CellOutline{};
  const CellOutline smoothed = drawn && smooth ? outline_of(true) : CellOutline{};
  const CellOutline& outline = smooth ? smoothed : exact;
  std::vector<std::filesystem::path> files;
  for (const GeometryFormat format : formats) {
    switch (format) {
      case GeometryFormat::svg:
        files.push_back(dir / "design.svg");
        write_outline_svg(files.back(), outline, cells.spacing, title);
        break;
      case GeometryFormat::dxf:
        files.push_back(dir / "design.dxf");
        write_outline_dxf(files.back(), outline, cells.spacing);
        break;
      case GeometryFormat::stl:
        files.push_back(dir / "design.stl");
        write_design_stl(files.back(), cells, exact);
        break;
    }
  }
  return files;
}

}  // namespace mpstopo
