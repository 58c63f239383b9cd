#pragma once
// Rotation part of a 3x3 matrix.

#include "solver/types.h"

namespace hapfem {

/// Rotation R of the polar decomposition F = R S (S symmetric), always a proper rotation
/// (det R = +1). For det F <= 0 (an inverted or flat element) the sign of the direction of least
/// stretch is flipped, as in Irving, Teran & Fedkiw 2004, "Invertible Finite Elements", so that
/// R stays continuous through inversion. Realtime-safe (fixed-size SVD, no allocation).
Mat3 PolarRotation(const Mat3& f);

}  // namespace hapfem
