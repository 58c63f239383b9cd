#include "solver/packed_symmetric_matrix.h"

#include <algorithm>
#include <type_traits>
#include <vector>

#ifdef __F16C__
#include <immintrin.h>
#endif

namespace hapfem {

template <typename Entry>
PackedSymmetricMatrix<Entry>::PackedSymmetricMatrix(const Eigen::MatrixXd& a)
    : size_(static_cast<int>(a.rows())) {
  if constexpr (!std::is_same_v<Entry, float>) {
    double largest = 0.0;
    for (int j = 0; j < size_; ++j)
      largest = std::max(largest, a.col(j).tail(size_ - j).cwiseAbs().maxCoeff());
    if (largest > 0) scale_ = static_cast<float>(largest);
  }
  // Lower triangle only: a panel's diagonal block is stored whole, its entries above the diagonal
  // mirrored from below, and a last panel narrower than kPanelColumns is padded with zeros.
  const auto lower = [&](int i, int j) {
    return static_cast<Entry>(static_cast<float>((i >= j ? a(i, j) : a(j, i)) / scale_));
  };
  std::vector<Entry> stored;
  for (int j = 0; j < size_; j += kPanelColumns) {
    const int width = std::min(kPanelColumns, size_ - j);
    for (int c = 0; c < kPanelColumns; ++c)
      for (int r = 0; r < kPanelColumns; ++r)
        stored.push_back(r < width && c < width ? lower(j + r, j + c) : Entry(0.0f));
    int i = j + kPanelColumns;
    for (; i + kChunkRows <= size_; i += kChunkRows)
      for (int c = 0; c < kPanelColumns; ++c)
        for (int r = 0; r < kChunkRows; ++r) stored.push_back(lower(i + r, j + c));
    for (int c = 0; c < kPanelColumns; ++c)
      for (int r = i; r < size_; ++r) stored.push_back(lower(r, j + c));
  }
  panels_ = Eigen::Map<const Eigen::Matrix<Entry, Eigen::Dynamic, 1>>(
      stored.data(), static_cast<Eigen::Index>(stored.size()));
}

template <>
void PackedSymmetricMatrix<float>::Multiply(const Eigen::VectorXf& x, Eigen::VectorXf* y) const {
  // Each stored entry once: below a panel's diagonal block it adds to y below (A_ij x_j) and, by
  // symmetry, to y_j (A_ji x_i), summed in one accumulator per column of the panel.
  using Square = Eigen::Matrix<float, kPanelColumns, kPanelColumns>;
  using Column = Eigen::Matrix<float, kChunkRows, 1>;
  using Chunk = Eigen::Matrix<float, kChunkRows, kPanelColumns>;
  y->setZero();
  const float* p = panels_.data();
  int j = 0;
  for (; j + kPanelColumns <= size_; j += kPanelColumns) {
    const Eigen::Map<const Eigen::Matrix<float, kPanelColumns, 1>> xj(x.data() + j);
    const Eigen::Map<const Square> diagonal(p);
    Eigen::Matrix<float, kPanelColumns, 1> yj = diagonal * xj;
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

template class PackedSymmetricMatrix<float>;

#ifdef __F16C__
namespace {

float ToFloat(const Eigen::half& h) { return _cvtsh_ss(h.x); }

// Eight half entries as floats. Eigen 3.4 converts Eigen::half one at a time in software: the
// same product took 480 us against 30 us with this conversion (a probe of 4 F_j, 2,178 rows).
__m256 Load8(const Eigen::half* p) {
  return _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

float Sum8(__m256 v) {
  __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_hadd_ps(s, s);
  return _mm_cvtss_f32(_mm_hadd_ps(s, s));
}

}  // namespace

template <>
void PackedSymmetricMatrix<Eigen::half>::Multiply(const Eigen::VectorXf& x,
                                                  Eigen::VectorXf* y) const {
  // As the float product, with the chunks in AVX registers (Eigen's packets do not take half).
  y->setZero();
  const Eigen::half* p = panels_.data();
  const float* xs = x.data();
  float* ys = y->data();
  int j = 0;
  for (; j + kPanelColumns <= size_; j += kPanelColumns) {
    float yj[kPanelColumns];
    for (int r = 0; r < kPanelColumns; ++r) {
      yj[r] = 0.0f;
      for (int c = 0; c < kPanelColumns; ++c)
        yj[r] += ToFloat(p[c * kPanelColumns + r]) * xs[j + c];
    }
    p += kPanelColumns * kPanelColumns;
    const __m256 x0 = _mm256_set1_ps(xs[j]), x1 = _mm256_set1_ps(xs[j + 1]),
                 x2 = _mm256_set1_ps(xs[j + 2]), x3 = _mm256_set1_ps(xs[j + 3]);
    __m256 s0 = _mm256_setzero_ps(), s1 = s0, s2 = s0, s3 = s0;
    int i = j + kPanelColumns;
    for (; i + kChunkRows <= size_; i += kChunkRows, p += kChunkRows * kPanelColumns) {
      const __m256 a0 = Load8(p), a1 = Load8(p + 8), a2 = Load8(p + 16), a3 = Load8(p + 24);
      const __m256 xi = _mm256_loadu_ps(xs + i);
      __m256 yi = _mm256_loadu_ps(ys + i);
      yi = _mm256_fmadd_ps(a0, x0, yi);
      yi = _mm256_fmadd_ps(a1, x1, yi);
      yi = _mm256_fmadd_ps(a2, x2, yi);
      yi = _mm256_fmadd_ps(a3, x3, yi);
      _mm256_storeu_ps(ys + i, yi);
      s0 = _mm256_fmadd_ps(a0, xi, s0);
      s1 = _mm256_fmadd_ps(a1, xi, s1);
      s2 = _mm256_fmadd_ps(a2, xi, s2);
      s3 = _mm256_fmadd_ps(a3, xi, s3);
    }
    yj[0] += Sum8(s0);
    yj[1] += Sum8(s1);
    yj[2] += Sum8(s2);
    yj[3] += Sum8(s3);
    for (int c = 0; c < kPanelColumns; ++c) {
      for (int r = i; r < size_; ++r, ++p) {
        const float a = ToFloat(*p);
        ys[r] += a * xs[j + c];
        yj[c] += a * xs[r];
      }
    }
    for (int r = 0; r < kPanelColumns; ++r) ys[j + r] += yj[r];
  }
  const int width = size_ - j;
  for (int r = 0; r < width; ++r)
    for (int c = 0; c < width; ++c) ys[j + r] += ToFloat(p[c * kPanelColumns + r]) * xs[j + c];
  *y *= scale_;
}

template class PackedSymmetricMatrix<Eigen::half>;
#endif

}  // namespace hapfem
