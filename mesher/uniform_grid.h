#pragma once
// Cells of equal size over a box, each listing the items (triangles, tets) whose bounding boxes
// touch it: the broad phase of the self-intersection check and of the tet embedding. A point
// outside the box belongs to the nearest cell. Built once, read-only after Fill.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "solver/types.h"

namespace hapfem::mesher {

class UniformGrid {
 public:
  UniformGrid(const Vec3& lo, const Vec3& hi, double cell_m) : lo_(lo), cell_m_(cell_m) {
    for (int k = 0; k < 3; ++k)
      dims_[k] = std::max(1, static_cast<int>(std::ceil((hi[k] - lo[k]) / cell_m)));
    offsets_.assign(static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
  }
  double cell_m() const { return cell_m_; }
  int dim(int k) const { return dims_[k]; }
  std::array<int, 3> CellOf(const Vec3& p) const {
    std::array<int, 3> c;
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp(static_cast<int>(std::floor((p[k] - lo_[k]) / cell_m_)), 0, dims_[k] - 1);
    return c;
  }
  size_t Index(int i, int j, int k) const {
    return (static_cast<size_t>(k) * dims_[1] + j) * dims_[0] + i;
  }
  size_t Index(const std::array<int, 3>& c) const { return Index(c[0], c[1], c[2]); }
  size_t cell_count() const { return offsets_.size() - 1; }
  /// Puts items 0 .. items - 1 into every cell their box (box_of(item): a pair of corners)
  /// touches, each cell's in ascending order: two passes, count then fill (compressed rows).
  template <typename BoxOf>
  void Fill(int items, const BoxOf& box_of) {
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<int32_t> cursor;
      if (pass == 1) {
        for (size_t c = 1; c < offsets_.size(); ++c) offsets_[c] += offsets_[c - 1];
        entries_.resize(offsets_.back());
        cursor.assign(offsets_.begin(), offsets_.end() - 1);
      }
      for (int item = 0; item < items; ++item) {
        const auto [lo, hi] = box_of(item);
        const std::array<int, 3> a = CellOf(lo), b = CellOf(hi);
        for (int k = a[2]; k <= b[2]; ++k)
          for (int j = a[1]; j <= b[1]; ++j)
            for (int i = a[0]; i <= b[0]; ++i) {
              if (pass == 0) {
                ++offsets_[Index(i, j, k) + 1];
              } else {
                entries_[cursor[Index(i, j, k)]++] = item;
              }
            }
      }
    }
  }
  std::span<const int32_t> Items(size_t cell) const {
    return {entries_.data() + offsets_[cell],
            static_cast<size_t>(offsets_[cell + 1] - offsets_[cell])};
  }

 private:
  Vec3 lo_;
  double cell_m_;
  std::array<int, 3> dims_{};
  std::vector<int32_t> offsets_, entries_;
};

}  // namespace hapfem::mesher
