#pragma once
// A symmetric matrix with only its lower triangle stored, in float or in IEEE half precision
// (Eigen::half): the robust bind's interface compliances F_j (grouped_solver.h). Their products
// stream the whole matrix from memory every CG iteration, and the step's substitutions push them
// out of the caches between iterations, so the bytes are the time: the triangle halves them, half
// precision halves them again. Eigen has no packed symmetric product, and from memory its
// selfadjointView product of the full matrix was slower than the full product
// (hapfem-kernels --benchmark_filter=InterfaceProduct, docs/PERFORMANCE.md).
//
// The triangle is stored in panels of kPanelColumns columns: a panel's square diagonal block,
// then its rows below in chunks of kChunkRows rows, each chunk holding the panel's columns one
// after another, then the rows left over. The product then reads the matrix in one sequential
// stream (which the hardware prefetcher follows) and loads and stores each entry of y once per
// panel instead of once per column: eight products of 726 rows took 261 us from the caches and
// 339 us from memory column by column, 188 and 232 us in panels (hapfem-kernels
// --benchmark_filter='InterfaceProduct<.*kPacked', one run each, docs/PERFORMANCE.md).
//
// Half entries are stored divided by the largest |entry| (kept as a float scale), so that no
// matrix leaves half's range (6e-5 .. 65504); each keeps 11 significant bits, a relative error
// below 2^-11. Their product converts eight entries per instruction (F16C, part of x86-64-v3):
// PackedSymmetricMatrix<Eigen::half> exists only where the compiler targets it (kHalfProducts).

#include <Eigen/Core>

namespace hapfem {

#ifdef __F16C__
inline constexpr bool kHalfProducts = true;
#else
inline constexpr bool kHalfProducts = false;
#endif

template <typename Entry>  // float or Eigen::half
class PackedSymmetricMatrix {
 public:
  PackedSymmetricMatrix() = default;
  /// The lower triangle of `a` (square), rounded to Entry. Load time.
  explicit PackedSymmetricMatrix(const Eigen::MatrixXd& a);

  int size() const { return size_; }
  /// y = A x, both of size(); y must not alias x. Realtime-safe (allocates nothing), any thread.
  void Multiply(const Eigen::VectorXf& x, Eigen::VectorXf* y) const;

 private:
  static constexpr int kPanelColumns = 4;
  static constexpr int kChunkRows = 8;  // one AVX register of floats
  static_assert(kPanelColumns == 4 && kChunkRows == 8,
                "the products spell out a panel's 4 columns and keep a chunk in one register");
  int size_ = 0;
  float scale_ = 1.0f;  // stored entries are A / scale_
  Eigen::Matrix<Entry, Eigen::Dynamic, 1> panels_;
};

}  // namespace hapfem
