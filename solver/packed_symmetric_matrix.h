#pragma once
// A symmetric matrix in single precision with only its lower triangle stored, column after
// column: the robust bind's interface compliances F_j (grouped_solver.h). Their products stream
// the whole matrix from memory every CG iteration, and the step's substitutions push them out of
// the caches between iterations, so the bytes are the time: the packed triangle halves them.
// Eigen has no packed symmetric product, and from memory its selfadjointView product of the
// full matrix was slower than the full product: eight 486 x 486 products 298 us against 248,
// packed 149 us (hapfem-kernels --benchmark_filter=InterfaceProduct, docs/PERFORMANCE.md).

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
  int size_ = 0;
  Eigen::VectorXf lower_;  // column j holds rows j .. size - 1
};

}  // namespace hapfem
