#pragma once
/// \file
/// The positive (tensile) part S₊ = Σ_{λ_k > 0} λ_k v_k v_kᵀ of a symmetric 2×2 or 3×3 matrix,
/// in closed form.
///
/// The soil's artificial stress needs S₊ of every particle's stress in tension. A general
/// iterative eigen-solver (Eigen's SelfAdjointEigenSolver) cost about 1.4 µs a particle in 3-D
/// and, instantiated in every program that assembles a step, several seconds of compile time;
/// the closed forms below need no iteration and only the one eigenvector that is not implied:
///  - 2-D: λ± = m ± r; with one positive eigenvalue S₊ = λ₊ (S − λ₋ I)/(2r), the spectral
///    projector, exact for any r > 0.
///  - 3-D: the eigenvalues by the trigonometric solution of the characteristic cubic (Smith
///    1961); with one positive eigenvalue S₊ = λ₁ v₁v₁ᵀ, with two S₊ = S − λ₃ v₃v₃ᵀ, the vector
///    from the largest cross product of two rows of S − λI.
/// Accuracy: the eigenvector's error is ~e/g for an eigenvalue error e and the gap g between
/// its eigenvalue and the others, and the eigenvalue that scales it is at most g (the others lie
/// on the other side of zero), so the error in S₊ is ~e however close the eigenvalues are. The
/// cubic's solution loses accuracy through acos near ±1 where two eigenvalues nearly coincide;
/// measured against Eigen's iterative solver (tests/core/test_positive_part.cpp), S₊ is within
/// 2.5e-15 ‖S‖ for random matrices, with or without two eigenvalues within 1e-9 ‖S‖.
#include <sphmix/core/types.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sphmix {

namespace detail {

// Written out rather than through Eigen's Geometry and LU modules, which this header would
// otherwise pull into every program that assembles a step.
template <class T>
Vec<3, T> cross(const Vec<3, T>& a, const Vec<3, T>& b) {
  return Vec<3, T>(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

// λ v vᵀ with each off-diagonal entry computed once, so that the result is symmetric to the last
// bit (Eigen folds the scalar into one factor of the outer product: (λv_i)v_j ≠ (λv_j)v_i).
template <class T>
Mat<3, T> scaled_outer(T lambda, const Vec<3, T>& v) {
  Mat<3, T> out;
  for (int r = 0; r < 3; ++r) {
    out(r, r) = lambda * v[r] * v[r];
    for (int c = r + 1; c < 3; ++c) out(r, c) = out(c, r) = lambda * v[r] * v[c];
  }
  return out;
}

template <class T>
T determinant(const Mat<3, T>& b) {
  return b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1)) - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0)) +
         b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
}

// Unit eigenvector of the symmetric 3×3 s for its simple eigenvalue lambda: the rows of
// s − λI span the plane normal to it, so the largest of their pairwise cross products points
// along it. If all three vanish (λ numerically a double eigenvalue, possible only when λ is
// ~ε‖S‖, see above) any unit vector does.
template <class T>
Vec<3, T> simple_eigenvector(const Mat<3, T>& s, T lambda) {
  Mat<3, T> a = s;
  a.diagonal().array() -= lambda;
  const Vec<3, T> r0 = a.row(0).transpose(), r1 = a.row(1).transpose(), r2 = a.row(2).transpose();
  const Vec<3, T> c[3] = {cross(r0, r1), cross(r0, r2), cross(r1, r2)};
  int best = 0;
  T best_norm = c[0].squaredNorm();
  for (int k = 1; k < 3; ++k) {
    const T nk = c[k].squaredNorm();
    if (nk > best_norm) {
      best = k;
      best_norm = nk;
    }
  }
  if (!(best_norm > T(0))) return Vec<3, T>::UnitX();
  return c[best] / std::sqrt(best_norm);
}

}  // namespace detail

/// Eigenvalues of the symmetric 3×3 s, largest first (trigonometric solution of the cubic).
template <class T>
Vec<3, T> symmetric_eigenvalues(const Mat<3, T>& s) {
  const T q = s.trace() / T(3);
  const T off = s(0, 1) * s(0, 1) + s(0, 2) * s(0, 2) + s(1, 2) * s(1, 2);
  const T d0 = s(0, 0) - q, d1 = s(1, 1) - q, d2 = s(2, 2) - q;
  const T p2 = d0 * d0 + d1 * d1 + d2 * d2 + T(2) * off;
  if (!(p2 > T(0))) return Vec<3, T>::Constant(q);  // a multiple of I
  const T p = std::sqrt(p2 / T(6));
  Mat<3, T> b = s;
  b.diagonal().array() -= q;
  b /= p;
  const T half_det = std::clamp(detail::determinant(b) / T(2), T(-1), T(1));
  const T phi = std::acos(half_det) / T(3);
  const T l1 = q + T(2) * p * std::cos(phi);
  const T l3 = q + T(2) * p * std::cos(phi + T(2) * std::numbers::pi_v<T> / T(3));
  return Vec<3, T>(l1, T(3) * q - l1 - l3, l3);
}

/// S₊ of a symmetric 2×2 matrix (see the file comment).
template <class T>
Mat<2, T> positive_part(const Mat<2, T>& s) {
  const T m = T(0.5) * (s(0, 0) + s(1, 1));
  const T h = T(0.5) * (s(0, 0) - s(1, 1));
  const T r = std::hypot(h, s(0, 1));
  const T hi = m + r, lo = m - r;
  if (!(hi > T(0))) return Mat<2, T>::Zero();
  if (lo >= T(0)) return s;
  // One positive eigenvalue, so r ≥ hi > 0: the projector (S − λ₋ I)/(λ₊ − λ₋) is defined.
  Mat<2, T> proj = s;
  proj.diagonal().array() -= lo;
  return (hi / (T(2) * r)) * proj;
}

/// S₊ of a symmetric 3×3 matrix (see the file comment).
template <class T>
Mat<3, T> positive_part(const Mat<3, T>& s) {
  const Vec<3, T> l = symmetric_eigenvalues(s);
  if (!(l[0] > T(0))) return Mat<3, T>::Zero();
  if (l[2] >= T(0)) return s;
  if (!(l[1] > T(0))) {
    const Vec<3, T> v = detail::simple_eigenvector(s, l[0]);
    return detail::scaled_outer(l[0], v);
  }
  const Vec<3, T> v = detail::simple_eigenvector(s, l[2]);
  return s - detail::scaled_outer(l[2], v);
}

}  // namespace sphmix
