#include "solver/packed_symmetric_matrix.h"

#include <algorithm>
#include <vector>

namespace hapfem {

PackedSymmetricMatrix::PackedSymmetricMatrix(const Eigen::MatrixXd& a)
    : size_(static_cast<int>(a.rows())) {
  // Lower triangle only: a panel's diagonal block is stored whole, its entries above the diagonal
  // mirrored from below, and a last panel narrower than kPanelColumns is padded with zeros.
  const auto lower = [&](int i, int j) { return static_cast<float>(i >= j ? a(i, j) : a(j, i)); };
  std::vector<float> stored;
  for (int j = 0; j < size_; j += kPanelColumns) {
    const int width = std::min(kPanelColumns, size_ - j);
    for (int c = 0; c < kPanelColumns; ++c)
      for (int r = 0; r < kPanelColumns; ++r)
        stored.push_back(r < width && c < width ? lower(j + r, j + c) : 0.0f);
    int i = j + kPanelColumns;
    for (; i + kChunkRows <= size_; i += kChunkRows)
      for (int c = 0; c < kPanelColumns; ++c)
        for (int r = 0; r < kChunkRows; ++r) stored.push_back(lower(i + r, j + c));
    for (int c = 0; c < kPanelColumns; ++c)
      for (int r = i; r < size_; ++r) stored.push_back(lower(r, j + c));
  }
  panels_ =
      Eigen::Map<const Eigen::VectorXf>(stored.data(), static_cast<Eigen::Index>(stored.size()));
}

void PackedSymmetricMatrix::Multiply(const Eigen::VectorXf& x, Eigen::VectorXf* y) const {
  // Each stored entry once: below a panel's diagonal block it adds to y below (A_ij x_j) and, by
  // symmetry, to y_j (A_ji x_i), summed in one accumulator per column of the panel.
  using Square = Eigen::Matrix<float, kPanelColumns, kPanelColumns>;
  using Column = Eigen::Matrix<float, kChunkRows, 1>;
  using Chunk = Eigen::Matrix<float, kChunkRows, kPanelColumns>;
  y->setZero();
  const float* p = panels_.data();
  int j = 0;
  for (; j + kPanelColumns <= size_; j += kPanelColumns) {
    const Eigen::Map<const Eigen::Vector4f> xj(x.data() + j);
    const Eigen::Map<const Square> diagonal(p);
    Eigen::Vector4f yj = diagonal * xj;
    p += kPanelColumns * kPanelColumns;
    Chunk sums = Chunk::Zero();
    int i = j + kPanelColumns;
    for (; i + kChunkRows <= size_; i += kChunkRows, p += kChunkRows * kPanelColumns) {
      const Eigen::Map<const Chunk> a(p);
      const Eigen::Map<const Column> xi(x.data() + i);
      y->segment<kChunkRows>(i) +=
          a.col(0) * xj[0] + a.col(1) * xj[1] + a.col(2) * xj[2] + a.col(3) * xj[3];
      for (int c = 0; c < kPanelColumns; ++c) sums.col(c) += a.col(c).cwiseProduct(xi);
    }
    yj += sums.colwise().sum().transpose();
    // The rows left over, fewer than kChunkRows: plain loops (Eigen's dynamic-size segments of
    // a few entries cost more than their arithmetic).
    for (int c = 0; c < kPanelColumns; ++c) {
      for (int r = i; r < size_; ++r, ++p) {
        (*y)[r] += *p * xj[c];
        yj[c] += *p * x[r];
      }
    }
    y->segment<kPanelColumns>(j) += yj;
  }
  // A last panel narrower than kPanelColumns: its diagonal block only, padded.
  const int width = size_ - j;
  for (int r = 0; r < width; ++r)
    for (int c = 0; c < width; ++c) (*y)[j + r] += p[c * kPanelColumns + r] * x[j + c];
}

}  // namespace hapfem
