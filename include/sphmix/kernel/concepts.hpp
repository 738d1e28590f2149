#pragma once
/// \file
/// The SmoothingKernel concept: what the SPH operators need from a kernel.

#include <sphmix/core/types.hpp>

#include <concepts>

namespace sphmix {

/// A radially symmetric smoothing kernel W(r, h) of a fixed dimension and scalar type.
///
/// A model provides
///  - `dim` and `scalar_type`;
///  - `h()`: the smoothing length, and `support_radius()`: the radius beyond which W = 0;
///  - `value(r)`: W at distance r ≥ 0;
///  - `dW_dr(r)`: the radial derivative, so that ∇_i W_ij = dW_dr(r) · x_ij / r;
///  - `gradient(x_ij, r)`: ∇_i W(x_i − x_j) given x_ij = x_i − x_j and r = |x_ij|
///    (zero at r = 0).
template <class K>
concept SmoothingKernel =
    requires { typename K::scalar_type; } && SupportedDimension<K::dim> &&
    requires(const K& k, typename K::scalar_type r, const Vec<K::dim, typename K::scalar_type>& x) {
      { k.h() } -> std::convertible_to<typename K::scalar_type>;
      { k.support_radius() } -> std::convertible_to<typename K::scalar_type>;
      { k.value(r) } -> std::convertible_to<typename K::scalar_type>;
      { k.dW_dr(r) } -> std::convertible_to<typename K::scalar_type>;
      { k.gradient(x, r) } -> std::convertible_to<Vec<K::dim, typename K::scalar_type>>;
    };

/// Checks K against SmoothingKernel one requirement at a time, so that misuse produces one
/// sentence naming the missing piece instead of a page of template backtrace. Call it as
/// `static_assert(check_smoothing_kernel<K>())` or let a constrained API call it.
template <class K>
consteval bool check_smoothing_kernel() {
  static_assert(
      requires { typename K::scalar_type; }, "SmoothingKernel: the type must define 'scalar_type' (float or double)");
  static_assert(
      requires { K::dim; }, "SmoothingKernel: the type must define 'static constexpr int dim'");
  if constexpr (requires {
                  typename K::scalar_type;
                  K::dim;
                }) {
    using T = typename K::scalar_type;
    static_assert(SupportedDimension<K::dim>, "SmoothingKernel: 'dim' must be 2 or 3");
    static_assert(
        requires(const K& k) {
          { k.h() } -> std::convertible_to<T>;
        }, "SmoothingKernel: the type must define 'h()' returning the smoothing length");
    static_assert(
        requires(const K& k) {
          { k.support_radius() } -> std::convertible_to<T>;
        }, "SmoothingKernel: the type must define 'support_radius()' returning the radius beyond which W = 0");
    static_assert(
        requires(const K& k, T r) {
          { k.value(r) } -> std::convertible_to<T>;
        }, "SmoothingKernel: the type must define 'value(r)' returning W at distance r");
    static_assert(
        requires(const K& k, T r) {
          { k.dW_dr(r) } -> std::convertible_to<T>;
        }, "SmoothingKernel: the type must define 'dW_dr(r)' returning the radial derivative of W");
    if constexpr (SupportedDimension<K::dim>) {
      static_assert(
          requires(const K& k, T r, const Vec<K::dim, T>& x) {
            { k.gradient(x, r) } -> std::convertible_to<Vec<K::dim, T>>;
          }, "SmoothingKernel: the type must define 'gradient(x_ij, r)' returning the kernel gradient vector");
    }
  }
  return true;
}

namespace detail {
/// Shared gradient formula: ∇_i W_ij = W'(r) x_ij / r, defined as zero at r = 0.
template <int Dim, class T>
inline Vec<Dim, T> radial_gradient(T dwdr, const Vec<Dim, T>& xij, T r) {
  if (r <= T(0)) return Vec<Dim, T>::Zero();
  return (dwdr / r) * xij;
}
}  // namespace detail

}  // namespace sphmix
