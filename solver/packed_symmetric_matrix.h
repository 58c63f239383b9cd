#pragma once
// A symmetric matrix in single precision with only its lower triangle stored: the robust bind's
// interface compliances F_j (grouped_solver.h). Their products stream the whole matrix from
// memory every CG iteration, and the step's substitutions push them out of the caches between
// iterations, so the bytes are the time: the triangle halves them. Eigen has no packed symmetric
// product, and from memory its selfadjointView product of the full matrix was slower than the
// full product (hapfem-kernels --benchmark_filter=InterfaceProduct, docs/PERFORMANCE.md).
//
// The triangle is stored in panels of kPanelColumns columns: a panel's square diagonal block,
// then its rows below in chunks of kChunkRows rows, each chunk holding the panel's columns one
// after another, then the rows left over. The product then reads the matrix in one sequential
// stream (which the hardware prefetcher follows) and loads and stores each entry of y once per
// panel instead of once per column: eight products of 726 rows took 261 us from the caches and
// 339 us from memory column by column, 188 and 232 us in panels (hapfem-kernels
// --benchmark_filter='InterfaceProduct<.*kPacked', one run each, docs/PERFORMANCE.md).

#include <Eigen/Core>

namespace hapfem {

class PackedSymmetricMatrix {
 public:
  PackedSymmetricMatrix() = default;
  /// The lower triangle of `a` (square), rounded to float. Load time.
  explicit PackedSymmetricMatrix(const Eigen::MatrixXd& a);

  int size() const { return size_; }
  /// y = A x, both of size(); y must not alias x. Realtime-safe (allocates nothing), any thread.
  void Multiply(const Eigen::VectorXf& x, Eigen::VectorXf* y) const;

 private:
  static constexpr int kPanelColumns = 4;
  static constexpr int kChunkRows = 8;  // one AVX register of floats
  int size_ = 0;
  Eigen::VectorXf panels_;
};

}  // namespace hapfem
