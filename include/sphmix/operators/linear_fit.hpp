#pragma once
/// \file
/// The first-order weighted least-squares fit of a scalar field around a point, from sums a
/// caller gathers in its own neighbour loop (where it gathers other sums too): the value the
/// fitted plane takes at the point, and its gradient.

#include <sphmix/core/types.hpp>

#include <Eigen/LU>

#include <cmath>

namespace sphmix {

/// Weighted sums over samples f_k at offsets d_k = x_k − x from the point x, weights w_k:
/// W = Σ w, F = Σ w f, R = Σ w d, FR = Σ w f d, RR = Σ w d dᵀ.
template <int Dim, class T>
struct LinearFitSums {
  T w = T(0);
  T f = T(0);
  Vec<Dim, T> r = Vec<Dim, T>::Zero();
  Vec<Dim, T> fr = Vec<Dim, T>::Zero();
  Mat<Dim, T> rr = Mat<Dim, T>::Zero();

  void add(T weight, T value, const Vec<Dim, T>& d) {
    w += weight;
    f += weight * value;
    r += weight * d;
    fr += (weight * value) * d;
    rr += (weight * d) * d.transpose();
  }
};

/// The fitted value at the point, f̄ − g·r̄, with f̄ = F/W and r̄ = R/W the weighted means and
/// g = C⁻¹ (FR/W − f̄ r̄) the fitted gradient, C = RR/W − r̄ r̄ᵀ the weighted covariance of the
/// offsets. Exact for a linear field; the weighted mean alone is biased by the gradient times
/// the offset of the samples' centroid (a point beside a wall, whose samples lie on one side).
/// Where the offsets do not span the space (det C ≤ 10⁻³ (tr C / Dim)^Dim: a single row of
/// samples) it is f̄, and `grad` is left as it is; with no weight at all it is 0.
template <int Dim, class T>
T linear_fit_value(T w, T f, const Vec<Dim, T>& r, const Vec<Dim, T>& fr, const Mat<Dim, T>& rr, Vec<Dim, T>& grad) {
  if (!(w > T(0))) return T(0);
  const T fm = f / w;
  const Vec<Dim, T> rm = r / w;
  const Mat<Dim, T> cov = rr / w - rm * rm.transpose();
  const T scale = cov.trace() / T(Dim);
  if (!(scale > T(0)) || cov.determinant() <= T(1e-3) * std::pow(scale, Dim)) return fm;
  grad = cov.inverse() * (fr / w - fm * rm);
  return fm - grad.dot(rm);
}

/// The same from gathered sums.
template <int Dim, class T>
T linear_fit_value(const LinearFitSums<Dim, T>& s, Vec<Dim, T>& grad) {
  return linear_fit_value<Dim, T>(s.w, s.f, s.r, s.fr, s.rr, grad);
}

}  // namespace sphmix
