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

// The row of a README table under the heading `section` ("## Validation") whose first cell begins
// with `first_cell`.
inline std::string readme_table_row(const std::string& section, const std::string& first_cell) {
  std::ifstream in(std::string(MPSTOPO_SOURCE_DIR) + "/README.md");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t start = text.find(section + "\n");
  const std::size_t end = text.find("\n#", start + 1);
  const std::size_t row = text.find("\n| " + first_cell, start);
  if (start == std::string::npos || row == std::string::npos || row > end)
    throw std::runtime_error("README.md, " + section + ": no row beginning with '" + first_cell + "'");
  return text.substr(row + 1, text.find('\n', row + 1) - row - 1);
}

inline std::string readme_validation_row(const std::string& check) {
  return readme_table_row("## Validation", check);
}

// Cell k (from 0) of a table row, without its bars and padding.
inline std::string table_cell(const std::string& row, std::size_t k) {
  std::size_t at = row.find('|');
  for (std::size_t n = 0; n < k && at != std::string::npos; ++n) at = row.find('|', at + 1);
  const std::size_t end = row.find('|', at + 1);
  if (at == std::string::npos || end == std::string::npos)
    throw std::runtime_error("README.md: no cell in " + row);
  return row.substr(at + 1, end - at - 1);
}

// The first number a text shows ("**37.47 (+0.7 %)**": 37.47), with the half unit of its last digit.
struct Figure;
inline Figure first_number(const std::string& text);

// A percentage as the README writes it ("+1.1 %", "−0.25 %"), with the half unit of its last
// digit: the measured value is the figure when it is within that of it.
struct Figure {
  double value = 0, half_unit = 0;
  bool shows(double measured) const { return std::abs(measured - value) <= half_unit + 1e-12; }
};

inline Figure first_number(const std::string& text) {
  static const std::regex number(R"((\d+)(?:\.(\d+))?)");
  std::smatch m;
  if (!std::regex_search(text, m, number)) throw std::runtime_error("README.md: no number in " + text);
  const std::string decimals = m[2].matched ? m[2].str() : "";
  Figure f;
  f.value = std::stod(m[1].str() + (decimals.empty() ? "" : "." + decimals));
  f.half_unit = 0.5 * std::pow(10.0, -double(decimals.size()));
  return f;
}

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
