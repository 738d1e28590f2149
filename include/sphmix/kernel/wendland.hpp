#pragma once
/// \file
/// Wendland C2 kernel (Wendland 1995; the paper's eq. 3):
///   W(q, h) = α_d (1 − q/2)^4 (2q + 1),  0 ≤ q ≤ 2,  q = r/h,
/// with α_d = 7/(4π h²) in 2-D and 21/(16π h³) in 3-D. Support radius 2h.

#include <sphmix/kernel/concepts.hpp>

namespace sphmix {

template <int Dim, Scalar T = double>
  requires SupportedDimension<Dim>
class WendlandC2 {
 public:
  static constexpr int dim = Dim;
  using scalar_type = T;

  /// \param h smoothing length [m], > 0.
  explicit WendlandC2(T h)
      : h_(h), inv_h_(T(1) / h), alpha_(normalisation(h)), grad_coef_(T(-5) * alpha_ * inv_h_ * inv_h_) {}

  [[nodiscard]] T h() const { return h_; }
  [[nodiscard]] T support_radius() const { return T(2) * h_; }

  [[nodiscard]] T value(T r) const {
    const T q = r * inv_h_;
    if (q >= T(2)) return T(0);
    const T a = T(1) - T(0.5) * q;
    const T a2 = a * a;
    return alpha_ * a2 * a2 * (T(2) * q + T(1));
  }

  /// dW/dr = α_d · (−5 q (1 − q/2)^3) / h.
  [[nodiscard]] T dW_dr(T r) const {
    const T q = r * inv_h_;
    if (q >= T(2)) return T(0);
    const T a = T(1) - T(0.5) * q;
    return alpha_ * T(-5) * q * a * a * a * inv_h_;
  }

  /// (1/r) dW/dr = −5 α_d (1 − q/2)^3 / h², finite at r = 0: the gradient is this times x_ij,
  /// with no division by r and no special case for a particle's own entry (x_ij = 0 gives 0).
  /// Pair lists evaluate it for every pair at every evaluation, so the division mattered.
  [[nodiscard]] T gradient_factor(T r) const {
    const T q = r * inv_h_;
    if (q >= T(2)) return T(0);
    const T a = T(1) - T(0.5) * q;
    return grad_coef_ * a * a * a;
  }

  [[nodiscard]] Vec<Dim, T> gradient(const Vec<Dim, T>& xij, T r) const { return gradient_factor(r) * xij; }

  /// W(r) and gradient_factor(r) from one evaluation of (1 − q/2)^3, for pair lists, which
  /// need both for every pair at every rate evaluation.
  struct ValueAndFactor {
    T w;
    T f;
  };
  [[nodiscard]] ValueAndFactor value_and_factor(T r) const {
    const T q = r * inv_h_;
    if (q >= T(2)) return {T(0), T(0)};
    const T a = T(1) - T(0.5) * q;
    const T a3 = a * a * a;
    return {alpha_ * a3 * a * (T(2) * q + T(1)), grad_coef_ * a3};
  }

 private:
  static T normalisation(T h) {
    if constexpr (Dim == 2) {
      return T(7) / (T(4) * detail::pi<T> * h * h);
    } else {
      return T(21) / (T(16) * detail::pi<T> * h * h * h);
    }
  }

  T h_;
  T inv_h_;
  T alpha_;
  T grad_coef_;  // −5 α_d / h²
};

}  // namespace sphmix
