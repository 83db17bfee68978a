// The pieces of a body's .vtu that the ranks of a distributed run write (engine/io/vtk_files.h):
// each holds its own cells and the corners they reach, an empty one no cell and no corner, and
// the parallel file names them in order. The values inside are read back by VTK's own reader in
// tests/distributed_test.sh (tests/check_pvtu.py); here what runs without MPI, under the
// sanitizers too.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/io/vtk_files.h"
#include "tests/test_support.h"
#include "tests/test_support_3d.h"

using namespace mpstopo;

namespace {

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The piece's counts as its XML head declares them.
std::pair<long, long> points_and_cells(const std::filesystem::path& file) {
  const std::string text = read_text(file);
  const auto number = [&](const std::string& key) {
    const std::size_t at = text.find(key + "=\"");
    REQUIRE(at != std::string::npos);
    return std::stol(text.substr(at + key.size() + 2));
  };
  return {number("NumberOfPoints"), number("NumberOfCells")};
}

// The body's particles whose cell satisfies `keep`.
template <class B, class Keep>
std::vector<std::size_t> cells_where(const B& body, Keep keep) {
  std::vector<std::size_t> cells;
  for (std::size_t q = 0; q < body.size(); ++q)
    if (keep(q)) cells.push_back(q);
  return cells;
}

}  // namespace

TEST_CASE("vtu pieces: a 4 x 2 body cut at i = 2 and an empty piece, and the .pvtu naming them") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "mpstopo_test_vtu_pieces";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Body<double, 2> body = test::rectangle(4, 2);
  const auto left = cells_where(body, [&](std::size_t q) { return body.particles.i[q] < 2; });
  const auto right = cells_where(body, [&](std::size_t q) { return body.particles.i[q] >= 2; });
  REQUIRE(left.size() == 4);
  REQUIRE(right.size() == 4);
  write_vtu(dir / "whole.vtu", body);
  write_vtu_piece(dir / "state_0000.vtu", body, left);
  write_vtu_piece(dir / "state_0001.vtu", body, right);
  write_vtu_piece(dir / "state_0002.vtu", body, {});
  write_pvtu<2>(dir / "state.pvtu", {"state_0000.vtu", "state_0001.vtu", "state_0002.vtu"});
  // 5 x 3 corners in all; each half 3 x 3, the column at i = 2 in both.
  CHECK(points_and_cells(dir / "whole.vtu") == std::pair<long, long>{15, 8});
  CHECK(points_and_cells(dir / "state_0000.vtu") == std::pair<long, long>{9, 4});
  CHECK(points_and_cells(dir / "state_0001.vtu") == std::pair<long, long>{9, 4});
  CHECK(points_and_cells(dir / "state_0002.vtu") == std::pair<long, long>{0, 0});
  const std::string pvtu = read_text(dir / "state.pvtu");
  CHECK(pvtu.find("type=\"PUnstructuredGrid\"") != std::string::npos);
  const std::size_t a = pvtu.find("Source=\"state_0000.vtu\""), b = pvtu.find("Source=\"state_0001.vtu\""),
                    c = pvtu.find("Source=\"state_0002.vtu\"");
  CHECK((a != std::string::npos && b != std::string::npos && c != std::string::npos && a < b && b < c));
  // The square lattice's rotation is one component, as in the pieces.
  CHECK(pvtu.find("Name=\"rotation\" NumberOfComponents=\"1\"") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("vtu pieces: a 2 x 2 x 2 block cut at k = 1") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "mpstopo_test_vtu_pieces_3d";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Body<double, 3> body = test::block<double>(2, 2, 2);
  const auto lower = cells_where(body, [&](std::size_t q) { return body.particles.k[q] == 0; });
  REQUIRE(lower.size() == 4);
  write_vtu_piece(dir / "lower.vtu", body, lower);
  write_pvtu<3>(dir / "state.pvtu", {"lower.vtu"});
  CHECK(points_and_cells(dir / "lower.vtu") == std::pair<long, long>{18, 4});  // 3 x 3 x 2 corners
  CHECK(read_text(dir / "state.pvtu").find("Name=\"rotation\" NumberOfComponents=\"3\"") !=
        std::string::npos);
  std::filesystem::remove_all(dir);
}
