// The rows of a sparse matrix assembled chunk by chunk in parallel (the tangent of
// engine/model/tangent.h), and their joining into one matrix in
// chunk order, so that the matrix does not depend on the number of threads.
#pragma once

#include <algorithm>
#include <vector>

#include "engine/model/tangent.h"

namespace mpstopo {

struct ChunkRows {
  std::vector<int> row_length;  // per equation of the chunk, in order
  std::vector<int> columns;
  std::vector<double> values;
};

// The matrix of `count` x `count` whose rows (stored as K^T's columns) are the chunks' rows in order.
inline SparseTransposed join_chunk_rows(const std::vector<ChunkRows>& chunks, int count) {
  SparseTransposed kt(count, count);
  std::size_t nnz = 0;
  for (const auto& c : chunks) nnz += c.values.size();
  kt.resizeNonZeros(Eigen::Index(nnz));
  int* outer = kt.outerIndexPtr();
  int* inner = kt.innerIndexPtr();
  double* values = kt.valuePtr();
  std::size_t row = 0, at = 0;
  outer[0] = 0;
  for (const auto& c : chunks) {
    std::copy(c.columns.begin(), c.columns.end(), inner + at);
    std::copy(c.values.begin(), c.values.end(), values + at);
    for (const int length : c.row_length) {
      outer[row + 1] = outer[row] + length;
      ++row;
    }
    at += c.values.size();
  }
  return kt;
}

}  // namespace mpstopo
