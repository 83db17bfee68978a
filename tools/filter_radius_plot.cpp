// Time against design quality for several filter radii: the JSON files of length_scale_study runs
// (one a radius, each at the same spacings), drawn as the volume-normalised compliance CalculiX
// finds against the design's time, one line a radius through its spacings.
//
//   filter_radius_plot OUT.png STUDY.json...
//
// Writes OUT (PNG, SVG or PDF by its extension) and prints the table on stdout.
#include <cstdio>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/io/plot.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: filter_radius_plot OUT.png STUDY.json...\n");
    return 2;
  }
  try {
    std::vector<mpstopo::PlotSeries> series;
    std::printf("%14s %10s %10s %12s %12s %6s\n", "filter radius", "spacing", "seconds", "compliance",
                "smoothed", "holes");
    for (int k = 2; k < argc; ++k) {
      std::ifstream in(argv[k]);
      if (!in) throw std::runtime_error(std::string(argv[k]) + ": cannot open");
      const nlohmann::json study = nlohmann::json::parse(in);
      const double radius = study.at("filter_radius").get<double>();
      mpstopo::PlotSeries s;
      char label[64];
      std::snprintf(label, sizeof label, radius > 0 ? "R = %g" : "no filter", radius);
      s.label = label;
      s.colour = mpstopo::series_colour(std::size_t(k - 2));
      for (const nlohmann::json& row : study.at("mpstopo")) {
        const double seconds = row.at("seconds").get<double>();
        const double compliance = row.at("volume_normalised_compliance").get<double>();
        s.x.push_back(seconds);
        s.y.push_back(compliance);
        std::printf("%14g %10g %10.2f %12.4f %12.4f %6d\n", radius, row.at("spacing").get<double>(), seconds,
                    compliance, row.at("smoothed_volume_normalised_compliance").get<double>(),
                    row.at("holes").get<int>());
      }
      series.push_back(s);
    }
    mpstopo::PlotOptions o;
    o.title = "time against compliance (CalculiX, volume-normalised), one line a filter radius";
    o.x_label = "design time, s";
    o.y_label = "compliance x mass ratio / target";
    o.log_x = true;
    mpstopo::write_plot(argv[1], series, o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "filter_radius_plot: %s\n", e.what());
    return 1;
  }
  return 0;
}
