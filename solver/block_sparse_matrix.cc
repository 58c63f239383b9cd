#include "solver/block_sparse_matrix.h"

#include <algorithm>

namespace hapfem {

BlockSparseMatrix3::BlockSparseMatrix3(const TetMesh& mesh) {
  const int n = mesh.num_nodes();
  row_offsets_.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    const auto nb = mesh.node_neighbors(i);
    row_offsets_[i + 1] = row_offsets_[i] + static_cast<int32_t>(nb.size());
    columns_.insert(columns_.end(), nb.begin(), nb.end());
  }
  blocks_.assign(columns_.size(), Mat3::Zero());

  const auto find_block = [&](int row, int col) {
    const auto begin = columns_.begin() + row_offsets_[row];
    const auto end = columns_.begin() + row_offsets_[row + 1];
    return static_cast<int32_t>(std::lower_bound(begin, end, col) - columns_.begin());
  };
  diagonal_index_.resize(n);
  for (int i = 0; i < n; ++i) diagonal_index_[i] = find_block(i, i);
  element_blocks_.resize(mesh.num_tets());
  for (int t = 0; t < mesh.num_tets(); ++t) {
    const Tet& e = mesh.tets()[t];
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) element_blocks_[t][4 * a + b] = find_block(e[a], e[b]);
  }
}

void BlockSparseMatrix3::SetZero() {
  for (Mat3& b : blocks_) b.setZero();
}

void BlockSparseMatrix3::Scale(double s) {
  for (Mat3& b : blocks_) b *= s;
}

void BlockSparseMatrix3::AddElementMatrix(int t, const Mat12& k) {
  const auto& index = element_blocks_[t];
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) blocks_[index[4 * a + b]] += k.block<3, 3>(3 * a, 3 * b);
}

void BlockSparseMatrix3::Multiply(const Eigen::VectorXd& x, Eigen::VectorXd* y) const {
  const int n = num_block_rows();
  for (int i = 0; i < n; ++i) {
    Vec3 sum = Vec3::Zero();
    for (int32_t k = row_offsets_[i]; k < row_offsets_[i + 1]; ++k) {
      sum.noalias() += blocks_[k] * NodeOf(x, columns_[k]);
    }
    NodeOf(*y, i) = sum;
  }
}

Eigen::SparseMatrix<double> BlockSparseMatrix3::ToSparse(
    const std::vector<uint8_t>& exclude) const {
  const int n = num_block_rows();
  std::vector<int> free_index(n, -1);
  int free_count = 0;
  for (int i = 0; i < n; ++i)
    if (!exclude[i]) free_index[i] = free_count++;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(9 * blocks_.size());
  for (int i = 0; i < n; ++i) {
    if (free_index[i] < 0) continue;
    for (int32_t k = row_offsets_[i]; k < row_offsets_[i + 1]; ++k) {
      const int j = free_index[columns_[k]];
      if (j < 0) continue;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          entries.emplace_back(3 * free_index[i] + r, 3 * j + c, blocks_[k](r, c));
    }
  }
  Eigen::SparseMatrix<double> sparse(3 * free_count, 3 * free_count);
  sparse.setFromTriplets(entries.begin(), entries.end());
  return sparse;
}

Eigen::MatrixXd BlockSparseMatrix3::ToDense() const {
  const int n = num_block_rows();
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (int i = 0; i < n; ++i)
    for (int32_t k = row_offsets_[i]; k < row_offsets_[i + 1]; ++k)
      dense.block<3, 3>(3 * i, 3 * columns_[k]) = blocks_[k];
  return dense;
}

}  // namespace hapfem
