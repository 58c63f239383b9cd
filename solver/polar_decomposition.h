#pragma once
// Rotation part of a 3x3 matrix.

#include "solver/types.h"

namespace hapfem {

/// Rotation R of the polar decomposition F = R S (S symmetric), always a proper rotation
/// (det R = +1). For det F <= 0 (an inverted or flat element) the sign of the direction of least
/// stretch is flipped, as in Irving, Teran & Fedkiw 2004, "Invertible Finite Elements", so that
/// R stays continuous through inversion. Realtime-safe (fixed-size SVD, no allocation).
Mat3 PolarRotation(const Mat3& f);

/// Rotation closest to A, by the iteration of Mueller, Bender, Chentanez & Macklin 2016,
/// "A Robust Method to Extract the Rotational Part of Deformations" (eq. 7), warm-started from
/// and written back to *q. Always returns a proper rotation, also for reflections and
/// (near-)singular A, and changes continuously with A. Realtime-safe.
/// @return the iterations used (<= max_iterations).
int ExtractRotation(const Mat3& a, int max_iterations, Eigen::Quaterniond* q);

}  // namespace hapfem
