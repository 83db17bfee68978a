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

// A number as the README writes it ("37.47", "+1.1 %", "−0.25 %"), with the half unit of its
// last digit: the measured value is the figure when it is within that of it.
struct Figure {
  double value = 0, half_unit = 0;
  bool shows(double measured) const { return std::abs(measured - value) <= half_unit + 1e-12; }
};

// The figure of a sign (empty, "+", "-" or U+2212), whole digits and decimal digits.
inline Figure figure_of(const std::string& sign, const std::string& whole, const std::string& decimals) {
  Figure f;
  f.value = std::stod(whole + (decimals.empty() ? "" : "." + decimals));
  if (!sign.empty() && sign != "+") f.value = -f.value;
  f.half_unit = 0.5 * std::pow(10.0, -double(decimals.size()));
  return f;
}

// The first number a text shows, unsigned ("**37.47 (+0.7 %)**": 37.47).
inline Figure first_number(const std::string& text) {
  static const std::regex number(R"((\d+)(?:\.(\d+))?)");
  std::smatch m;
  if (!std::regex_search(text, m, number)) throw std::runtime_error("README.md: no number in " + text);
  return figure_of("", m[1].str(), m[2].str());
}

// The percentages of a text, in order.
inline std::vector<Figure> percentages(const std::string& text) {
  static const std::regex number(R"(([+-]|\xE2\x88\x92)?(\d+)(?:\.(\d+))? %)");
  std::vector<Figure> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number); it != std::sregex_iterator(); ++it)
    out.push_back(figure_of((*it)[1].str(), (*it)[2].str(), (*it)[3].str()));
  return out;
}

}  // namespace mpstopo::test
