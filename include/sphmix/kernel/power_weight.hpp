#pragma once
/// \file
/// KernelPowerWeight: g(r) = (W(r)/W(Δd))^ϑ with ϑ = W(0)/W(Δd), the pair weight of Monaghan's
/// artificial pressure and of Gray, Monaghan & Swift's artificial stress, tabulated once.
///
/// Those terms need g for every pair of a list at every rate evaluation, and std::pow was
/// most of their cost (about 30 ns a pair, against ~10 ns for a whole pair of the other
/// terms). g is a smooth function of r on [0, 2h): the table holds, on each of 512 equal
/// intervals of r, the degree-5 polynomial that interpolates g at the interval's Chebyshev
/// nodes (computed in long double with std::pow). Measured against std::pow over the support
/// (WendlandC2 and CubicSpline, h/Δd = 1–2): relative error ≤ 2·10⁻¹⁴ where g > 10⁻³ and
/// ≤ 10⁻¹² where g > 10⁻⁶, absolute error ≤ 5·10⁻¹⁵ g(0), i.e. rounding level; 24 kB, so it
/// stays in the L1/L2 cache next to the fields a pair loop reads.

#include <sphmix/kernel/concepts.hpp>

#include <array>
#include <cmath>
#include <vector>

namespace sphmix {

template <Scalar T = double>
class KernelPowerWeight {
 public:
  /// Intervals of the table over [0, support radius] and coefficients per interval.
  static constexpr int intervals = 512;
  static constexpr int degree = 5;  // operator() is written out for it

  /// Tabulates g for `kernel` and lattice spacing Δd, unless the table already holds it (the
  /// kernel's support, W(0), W(Δd) and W at half the support unchanged): terms call this at
  /// every evaluation and it costs a few comparisons then.
  template <SmoothingKernel K>
  void prepare(const K& kernel, T spacing) {
    const std::array<T, 5> key{T(kernel.support_radius()), spacing, T(kernel.value(T(0))),
                               T(kernel.value(spacing)), T(kernel.value(T(0.5) * kernel.support_radius()))};
    if (!coef_.empty() && key == key_) return;
    key_ = key;
    const long double radius = key[0];
    const long double wdd = key[3];
    theta_ = T(key[2] / key[3]);
    const long double theta = (long double)(key[2]) / wdd;
    scale_ = T(intervals) / key[0];
    coef_.assign(std::size_t(intervals + 1) * (degree + 1), T(0));  // the last interval stays 0
    constexpr int n = degree + 1;
    const long double pi = 3.141592653589793238462643383279502884L;
    const long double dr = radius / intervals;
    for (int k = 0; k < intervals; ++k) {
      // g at the Chebyshev nodes u_m of [−1, 1] (r = (k + (u + 1)/2) dr), its Chebyshev
      // coefficients, and those turned into powers of u for a Horner evaluation.
      long double gm[n], a[n];
      for (int m = 0; m < n; ++m) {
        const long double u = std::cos(pi * (m + 0.5L) / n);
        const T r = T((k + 0.5L * (u + 1)) * dr);
        gm[m] = std::pow((long double)(kernel.value(r)) / wdd, theta);
      }
      for (int j = 0; j < n; ++j) {
        long double s = 0;
        for (int m = 0; m < n; ++m) s += gm[m] * std::cos(pi * j * (m + 0.5L) / n);
        a[j] = s * 2 / n;
      }
      a[0] /= 2;
      long double mono[n] = {}, t0[n] = {}, t1[n] = {}, t2[n] = {};
      t0[0] = 1;
      t1[1] = 1;
      for (int q = 0; q < n; ++q) mono[q] += a[0] * t0[q] + a[1] * t1[q];
      for (int j = 2; j < n; ++j) {  // T_j = 2u T_{j−1} − T_{j−2}
        for (int q = 0; q < n; ++q) t2[q] = (q > 0 ? 2 * t1[q - 1] : 0) - t0[q];
        for (int q = 0; q < n; ++q) {
          mono[q] += a[j] * t2[q];
          t0[q] = t1[q];
          t1[q] = t2[q];
        }
      }
      for (int q = 0; q < n; ++q) coef_[std::size_t(k) * n + q] = T(mono[q]);
    }
  }

  /// ϑ = W(0)/W(Δd) of the prepared kernel and spacing.
  [[nodiscard]] T theta() const { return theta_; }

  /// g at squared distance r² (0 at and beyond the support, and for a NaN); prepare() first.
  [[nodiscard]] T operator()(T r2) const {
    // No branch on the support: a quarter of a list's pairs lie beyond it (the search
    // radius has a skin), in no predictable order, and a mispredicted branch cost more than
    // the lookup. x is clamped onto the extra interval at the end, whose coefficients are 0.
    T x = std::sqrt(r2) * scale_;
    x = x < T(intervals) ? x : T(intervals);
    const int k = int(x);
    const T u = T(2) * (x - T(k)) - T(1);
    const T* c = coef_.data() + std::size_t(k) * (degree + 1);
    // Estrin's scheme rather than Horner's: three dependent multiply-adds instead of five, and
    // the latency of this chain (after the square root) is what bounds the pair loops.
    const T u2 = u * u;
    return (c[0] + u * c[1]) + u2 * ((c[2] + u * c[3]) + u2 * (c[4] + u * c[5]));
  }

 private:
  std::array<T, 5> key_{};
  T theta_ = T(0);
  T scale_ = T(0);
  std::vector<T> coef_;
};

}  // namespace sphmix
