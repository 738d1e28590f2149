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
#include <type_traits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

  /// Pairs a call of evaluate() takes at most.
  static constexpr int batch = 32;

  /// v[c] ← (*this)(v[c]) for c < n ≤ batch (squared distances in, weights out; the same bits),
  /// for the pair loops that take a row of a list a chunk at a time. The roots, the clamp and
  /// the interval and offset of every pair come first, then the polynomials, both two pairs an
  /// instruction (SSE2, the same operations in the same order per pair) and each pair
  /// independent of the others: in operator() a pair waits for its root, and g++ compiles its
  /// clamp, inlined in a pair loop, to a branch that the pairs beyond the support (a quarter of
  /// a list, in no order) mispredict. `v` aligned to 16 bytes.
  void evaluate(T* v, int n) const {
    alignas(64) int k[batch];
    alignas(64) T u[batch];
    int c = 0;
#if defined(__SSE2__)
    if constexpr (std::is_same_v<T, double>) {
      // The packed root is correctly rounded like std::sqrt; min(x, top) is x < top ? x : top,
      // a NaN included (it gives top); the truncation is int(x)'s.
      const __m128d scale = _mm_set1_pd(scale_), top = _mm_set1_pd(double(intervals));
      const __m128d two = _mm_set1_pd(2.0), one = _mm_set1_pd(1.0);
      for (; c + 2 <= n; c += 2) {
        const __m128d x = _mm_min_pd(_mm_mul_pd(_mm_sqrt_pd(_mm_load_pd(v + c)), scale), top);
        const __m128i kc = _mm_cvttpd_epi32(x);
        _mm_storel_epi64(reinterpret_cast<__m128i*>(k + c), kc);
        _mm_store_pd(u + c, _mm_sub_pd(_mm_mul_pd(two, _mm_sub_pd(x, _mm_cvtepi32_pd(kc))), one));
      }
    }
#endif
    for (; c < n; ++c) {
      T x = std::sqrt(v[c]) * scale_;
      x = x < T(intervals) ? x : T(intervals);
      k[c] = int(x);
      u[c] = T(2) * (x - T(k[c])) - T(1);
    }
    c = 0;
#if defined(__SSE2__)
    if constexpr (std::is_same_v<T, double>) {
      for (; c + 2 <= n; c += 2) {
        const double* a = coef_.data() + std::size_t(k[c]) * (degree + 1);
        const double* b = coef_.data() + std::size_t(k[c + 1]) * (degree + 1);
        const __m128d uu = _mm_load_pd(u + c);
        const __m128d u2 = _mm_mul_pd(uu, uu);
        const __m128d c0 = _mm_loadh_pd(_mm_load_sd(a), b);
        const __m128d c1 = _mm_loadh_pd(_mm_load_sd(a + 1), b + 1);
        const __m128d c2 = _mm_loadh_pd(_mm_load_sd(a + 2), b + 2);
        const __m128d c3 = _mm_loadh_pd(_mm_load_sd(a + 3), b + 3);
        const __m128d c4 = _mm_loadh_pd(_mm_load_sd(a + 4), b + 4);
        const __m128d c5 = _mm_loadh_pd(_mm_load_sd(a + 5), b + 5);
        const __m128d lo = _mm_add_pd(c0, _mm_mul_pd(uu, c1));
        const __m128d mid = _mm_add_pd(c2, _mm_mul_pd(uu, c3));
        const __m128d hi = _mm_add_pd(c4, _mm_mul_pd(uu, c5));
        _mm_store_pd(v + c, _mm_add_pd(lo, _mm_mul_pd(u2, _mm_add_pd(mid, _mm_mul_pd(u2, hi)))));
      }
    }
#endif
    for (; c < n; ++c) {
      const T uc = u[c];
      const T* cf = coef_.data() + std::size_t(k[c]) * (degree + 1);
      const T u2 = uc * uc;
      v[c] = (cf[0] + uc * cf[1]) + u2 * ((cf[2] + uc * cf[3]) + u2 * (cf[4] + uc * cf[5]));
    }
  }

 private:
  std::array<T, 5> key_{};
  T theta_ = T(0);
  T scale_ = T(0);
  std::vector<T> coef_;
};

}  // namespace sphmix
