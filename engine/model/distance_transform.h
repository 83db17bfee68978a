// The exact Euclidean distance transform of a lattice (Felzenszwalb and Huttenlocher, "Distance
// transforms of sampled functions", 2012): for every cell of a width x height grid, the squared
// distance in cells to the nearest marked cell, in two passes of lower envelopes of parabolas
// (columns, then rows), O(cells) whatever the distances. The values are sums of squares of whole
// numbers, exact in double; columns and rows run in parallel and the result does not depend on
// the number of threads.
#pragma once

#include <vector>

namespace mpstopo {

// The value of a cell with no marked cell anywhere: larger than any squared distance of a grid.
inline constexpr double no_marked_cell = 1e30;

// marked[j * width + i] != 0 marks cell (i, j).
std::vector<double> squared_distance_to_marked(const std::vector<char>& marked, int width, int height);
// The same on a width x height x depth grid, marked[(k * height + j) * width + i], in three passes.
std::vector<double> squared_distance_to_marked(const std::vector<char>& marked, int width, int height,
                                               int depth);

}  // namespace mpstopo
