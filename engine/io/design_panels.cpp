#include "engine/io/design_panels.h"

#include <algorithm>
#include <cmath>

#include "engine/io/figure.h"

namespace mpstopo {

void write_design_panels(const std::filesystem::path& file, const std::vector<DesignPanel>& panels,
                         const std::string& title, int columns, double panel_width) {
  // One extent for all panels: the union of their domains.
  double xmin = HUGE_VAL, xmax = -HUGE_VAL, ymin = HUGE_VAL, ymax = -HUGE_VAL;
  for (const DesignPanel& p : panels)
    for (std::size_t k = 0; k < p.domain.i.size(); ++k) {
      const double l0 = p.domain.spacing;
      xmin = std::min(xmin, p.domain.i[k] * l0), xmax = std::max(xmax, (p.domain.i[k] + 1) * l0);
      ymin = std::min(ymin, p.domain.j[k] * l0), ymax = std::max(ymax, (p.domain.j[k] + 1) * l0);
    }
  if (!(xmax > xmin) || !(ymax > ymin)) xmin = ymin = 0, xmax = ymax = 1;
  columns = std::max(1, std::min(columns, int(panels.size())));
  const int rows = int((panels.size() + std::size_t(columns) - 1) / std::size_t(columns));
  const double scale = panel_width / (xmax - xmin), panel_height = (ymax - ymin) * scale;
  const double gap = 16, caption = 26, top = 44;
  const double width = gap + columns * (panel_width + gap);
  const double height = top + rows * (caption + panel_height + gap);
  Figure f(width, height, file);
  cairo_t* cr = f.context();
  f.colour({0, 0, 0});
  f.text(gap, 28, f.fitted(title, 15, width - 2 * gap, true), 15, TextAlign::left, true);
  for (std::size_t n = 0; n < panels.size(); ++n) {
    const DesignPanel& p = panels[n];
    const double ox = gap + double(n % std::size_t(columns)) * (panel_width + gap);
    const double oy = top + double(n / std::size_t(columns)) * (caption + panel_height + gap);
    f.colour({0, 0, 0});
    f.text(ox, oy + 18, f.fitted(p.title, 12, panel_width), 12);
    const auto rectangles = [&](const DesignCells& cells) {
      const double l0 = cells.spacing, side = l0 * scale;
      for (std::size_t k = 0; k < cells.i.size(); ++k)
        cairo_rectangle(cr, ox + (cells.i[k] * l0 - xmin) * scale,
                        oy + caption + (ymax - (cells.j[k] + 1) * l0) * scale, side, side);
    };
    // Cells of one colour as one path: neighbours leave no seam.
    f.colour({225, 225, 225});
    rectangles(p.domain);
    cairo_fill(cr);
    f.colour({40, 40, 40});
    rectangles(p.design);
    cairo_fill(cr);
  }
  f.write();
}

}  // namespace mpstopo
