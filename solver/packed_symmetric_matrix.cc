#include "solver/packed_symmetric_matrix.h"

namespace hapfem {

PackedSymmetricMatrix::PackedSymmetricMatrix(const Eigen::MatrixXd& a)
    : size_(static_cast<int>(a.rows())), lower_(size_ * (size_ + 1) / 2) {
  Eigen::Index k = 0;
  for (int j = 0; j < size_; ++j) {
    lower_.segment(k, size_ - j) = a.col(j).tail(size_ - j).cast<float>();
    k += size_ - j;
  }
}

void PackedSymmetricMatrix::Multiply(const Eigen::VectorXf& x, Eigen::VectorXf* y) const {
  // Each stored column once: its part below the diagonal adds to y below (A_ij x_j) and, by
  // symmetry, to y_j (A_ji x_i); the column stays in L1 between the two.
  y->setZero();
  const float* column = lower_.data();
  for (int j = 0; j < size_; ++j) {
    const int below = size_ - j - 1;
    const Eigen::Map<const Eigen::VectorXf> off_diagonal(column + 1, below);
    y->segment(j + 1, below) += x[j] * off_diagonal;
    (*y)[j] += column[0] * x[j] + off_diagonal.dot(x.segment(j + 1, below));
    column += below + 1;
  }
}

}  // namespace hapfem
