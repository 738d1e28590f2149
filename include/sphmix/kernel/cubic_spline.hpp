#pragma once
/// \file
/// Cubic B-spline kernel (Monaghan & Lattanzio 1985), support 2h:
///   W = σ_d · { 1 − 1.5q² + 0.75q³  (0 ≤ q < 1);  0.25(2 − q)³  (1 ≤ q < 2);  0 },
/// with σ_d = 10/(7π h²) in 2-D and 1/(π h³) in 3-D.

#include <sphmix/kernel/concepts.hpp>

namespace sphmix {

template <int Dim, Scalar T = double>
  requires SupportedDimension<Dim>
class CubicSpline {
 public:
  static constexpr int dim = Dim;
  using scalar_type = T;

  explicit CubicSpline(T h) : h_(h), inv_h_(T(1) / h), sigma_(normalisation(h)) {}

  [[nodiscard]] T h() const { return h_; }
  [[nodiscard]] T support_radius() const { return T(2) * h_; }

  [[nodiscard]] T value(T r) const {
    const T q = r * inv_h_;
    if (q >= T(2)) return T(0);
    if (q < T(1)) return sigma_ * (T(1) - T(1.5) * q * q + T(0.75) * q * q * q);
    const T a = T(2) - q;
    return sigma_ * T(0.25) * a * a * a;
  }

  [[nodiscard]] T dW_dr(T r) const {
    const T q = r * inv_h_;
    if (q >= T(2)) return T(0);
    if (q < T(1)) return sigma_ * (T(-3) * q + T(2.25) * q * q) * inv_h_;
    const T a = T(2) - q;
    return sigma_ * T(-0.75) * a * a * inv_h_;
  }

  [[nodiscard]] Vec<Dim, T> gradient(const Vec<Dim, T>& xij, T r) const {
    return detail::radial_gradient<Dim, T>(dW_dr(r), xij, r);
  }

 private:
  static T normalisation(T h) {
    if constexpr (Dim == 2) {
      return T(10) / (T(7) * detail::pi<T> * h * h);
    } else {
      return T(1) / (detail::pi<T> * h * h * h);
    }
  }

  T h_;
  T inv_h_;
  T sigma_;
};

}  // namespace sphmix
