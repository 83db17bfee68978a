// The README's figures, for the tests that measure them: a test checks that what it measures is
// what the README says, to the digits the README shows, so that the two cannot drift apart.
#pragma once

#include <cmath>
#include <fstream>
#include <iterator>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

namespace mpstopo::test {

// The README's "Validation" table row whose first cell begins with `check`.
inline std::string readme_validation_row(const std::string& check) {
  std::ifstream in(std::string(MPSTOPO_SOURCE_DIR) + "/README.md");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t start = text.find("## Validation");
  const std::size_t end = text.find("\n## ", start + 1);
  const std::size_t row = text.find("\n| " + check, start);
  if (start == std::string::npos || row == std::string::npos || row > end)
    throw std::runtime_error("README.md, Validation: no row beginning with '" + check + "'");
  return text.substr(row + 1, text.find('\n', row + 1) - row - 1);
}

// A percentage as the README writes it ("+1.1 %", "−0.25 %"), with the half unit of its last
// digit: the measured value is the figure when it is within that of it.
struct Figure {
  double value = 0, half_unit = 0;
  bool shows(double measured) const { return std::abs(measured - value) <= half_unit + 1e-12; }
};

// The percentages of a text, in order.
inline std::vector<Figure> percentages(const std::string& text) {
  static const std::regex number(R"(([+-]|\xE2\x88\x92)?(\d+)(?:\.(\d+))? %)");
  std::vector<Figure> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const std::string decimals = m[3].matched ? m[3].str() : "";
    Figure f;
    f.value = std::stod(m[2].str() + (decimals.empty() ? "" : "." + decimals));
    if (m[1].matched && m[1].str() != "+") f.value = -f.value;
    f.half_unit = 0.5 * std::pow(10.0, -double(decimals.size()));
    out.push_back(f);
  }
  return out;
}

}  // namespace mpstopo::test
