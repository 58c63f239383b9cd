#pragma once
// Symmetric sparse matrix of 3x3 blocks, one block row per mesh node, with the sparsity of the
// mesh (node i couples to every node it shares a tet with). Pattern fixed at construction;
// values are re-assembled in place, so per-step assembly allocates nothing.

#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "solver/tet_mesh.h"

namespace hapfem {

class BlockSparseMatrix3 {
 public:
  explicit BlockSparseMatrix3(const TetMesh& mesh);

  int num_block_rows() const { return static_cast<int>(diagonal_index_.size()); }

  /// All values to zero. Realtime-safe.
  void SetZero();
  /// Multiplies every value by s. Realtime-safe.
  void Scale(double s);
  /// Adds the 12x12 element matrix of tet t (node-major DOFs) to its 16 blocks. Realtime-safe.
  void AddElementMatrix(int t, const Mat12& k);
  /// Adds value * I to the diagonal block of node i. Realtime-safe.
  void AddToDiagonal(int i, double value) {
    blocks_[diagonal_index_[i]].diagonal().array() += value;
  }
  const Mat3& diagonal_block(int i) const { return blocks_[diagonal_index_[i]]; }

  /// y = A x for (3 * num_block_rows) vectors; y must not alias x. Realtime-safe.
  void Multiply(const Eigen::VectorXd& x, Eigen::VectorXd* y) const;

  /// Calls visit(row, column, block) for every stored block, row by row.
  template <typename Visit>
  void ForEachBlock(Visit visit) const {
    for (int i = 0; i < num_block_rows(); ++i)
      for (int32_t k = row_offsets_[i]; k < row_offsets_[i + 1]; ++k)
        visit(i, columns_[k], blocks_[k]);
  }

  /// The matrix as dense (tests and diagnostics only; allocates).
  Eigen::MatrixXd ToDense() const;

  /// The rows and columns of the nodes with exclude[i] == 0, as a compressed sparse matrix,
  /// free nodes numbered in order (allocates; not for the realtime path).
  Eigen::SparseMatrix<double> ToSparse(const std::vector<uint8_t>& exclude) const;

 private:
  std::vector<int32_t> row_offsets_;
  std::vector<int32_t> columns_;
  std::vector<Mat3> blocks_;
  std::vector<int32_t> diagonal_index_;
  std::vector<std::array<int32_t, 16>> element_blocks_;  // block of (a, b) at [4 a + b]
};

}  // namespace hapfem
