#pragma once
/// \file
/// SPH operators over a neighbour search: interpolation (eq. 1, optionally Shepard-normalised),
/// difference-form gradient and divergence (the forms of eq. 13 and 22), the symmetric
/// momentum-conserving gradient of eq. 14, and the kernel-gradient correction matrix that
/// restores first-order consistency where the support is truncated (walls, free surfaces).
///
/// Conventions: i is a target point, j a particle of the searched (source) set, V_j = m_j/ρ_j
/// its volume, x_ij = x_i − x_j, ∇_i W_ij the kernel gradient with respect to x_i. Every
/// operator is a gather: out[i] depends only on i's own neighbours, so results do not depend on
/// the thread count. Gradients of vector fields are Jacobians, (∇v)_{αβ} = ∂v_α/∂x_β.

#include <sphmix/kernel/concepts.hpp>
#include <sphmix/neighbour/concepts.hpp>
#include <sphmix/parallel/for_each.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

namespace sphmix {

/// How interpolation is normalised.
///  - none: the raw sum Σ_j V_j f_j W_ij (eq. 1);
///  - shepard: divided by Σ_j V_j W_ij, exact for constants even where the support is truncated;
///  - linear: first-order (moving-least-squares) correction of the kernel, exact for linear
///    fields wherever the neighbours span the space (falls back to Shepard where they do not).
enum class Normalisation { none, shepard, linear };

namespace detail {
/// Outer product f ⊗ g, giving a vector for a scalar f and a Jacobian for a vector f.
template <int Dim, class T, class V>
auto outer(const V& f, const Vec<Dim, T>& g) {
  if constexpr (std::is_arithmetic_v<V>) {
    return Vec<Dim, T>(f * g);
  } else {
    return Mat<Dim, T>(f * g.transpose());
  }
}

template <int Dim, class T, class V>
using gradient_t = std::conditional_t<std::is_arithmetic_v<V>, Vec<Dim, T>, Mat<Dim, T>>;
}  // namespace detail

/// <f>_i = Σ_j V_j f_j W_ij with the chosen normalisation, for every target position.
/// Points with no neighbour get `empty_value` (unless `norm` is none, which gives zero).
template <SmoothingKernel K, NeighbourSearch S, class V>
void interpolate(const K& kernel, const S& search, const std::vector<Vec<K::dim, typename K::scalar_type>>& x_target,
                 const std::vector<typename K::scalar_type>& volume, const std::vector<V>& f, std::vector<V>& out,
                 Normalisation norm = Normalisation::shepard, const V& empty_value = detail::zero_value<V>()) {
  using T = typename K::scalar_type;
  constexpr int D = K::dim;
  using Moments = Eigen::Matrix<T, D + 1, D + 1>;
  out.resize(x_target.size());
  parallel_for(x_target.size(), [&](index_t i) {
    V sum = detail::zero_value<V>();
    T wsum = T(0);
    if (norm != Normalisation::linear) {
      search.for_each_neighbour(x_target[i], [&](index_t j, const Vec<D, T>&, T r) {
        const T w = volume[j] * kernel.value(r);
        sum += w * f[j];
        wsum += w;
      });
      if (norm == Normalisation::none) {
        out[i] = sum;
      } else {
        out[i] = wsum > T(0) ? V(sum / wsum) : empty_value;
      }
      return;
    }
    // Linear: find the kernel correction a + b·(x_j − x_i) reproducing 1 and x; the result is
    // row 0 of A⁻¹ applied to the moments Σ V_j W_ij p_j f_j, with p_j = (1, x_j − x_i).
    Moments a = Moments::Zero();
    std::array<V, D + 1> moment;
    moment.fill(detail::zero_value<V>());
    search.for_each_neighbour(x_target[i], [&](index_t j, const Vec<D, T>& xij, T r) {
      const T w = volume[j] * kernel.value(r);
      Eigen::Matrix<T, D + 1, 1> p;
      p[0] = T(1);
      p.template tail<D>() = -xij;
      a.noalias() += w * p * p.transpose();
      for (int k = 0; k <= D; ++k) moment[static_cast<std::size_t>(k)] += (w * p[k]) * f[j];
      wsum += w;
    });
    if (!(wsum > T(0))) {
      out[i] = empty_value;
      return;
    }
    // Scale-free singularity test: det of A normalised by its diagonal.
    const T scale = a.diagonal().prod();
    if (!(scale > T(0)) || std::abs(a.determinant()) < T(1e-6) * scale) {
      out[i] = V(moment[0] / wsum);
      return;
    }
    const Moments inv = a.inverse();
    V result = detail::zero_value<V>();
    for (int k = 0; k <= D; ++k) result += inv(0, k) * moment[static_cast<std::size_t>(k)];
    out[i] = result;
  });
}

/// Kernel-gradient correction matrices L_i = [Σ_j V_j ∇_i W_ij ⊗ (x_j − x_i)]⁻¹ (Bonet & Lok
/// 1999). With them the difference-form gradient is exact for linear fields at any point whose
/// neighbours span the space. Where the moment matrix is near-singular (|det| below
/// `min_det`, e.g. an isolated particle) L = I is kept instead. Only the first `count` targets
/// are computed (all by default), so that halo copies can be skipped.
template <SmoothingKernel K, NeighbourSearch S>
void correction_matrices(const K& kernel, const S& search,
                         const std::vector<Vec<K::dim, typename K::scalar_type>>& x_target,
                         const std::vector<typename K::scalar_type>& volume,
                         std::vector<Mat<K::dim, typename K::scalar_type>>& out,
                         typename K::scalar_type min_det = typename K::scalar_type(1e-3),
                         index_t count = static_cast<index_t>(-1)) {
  using T = typename K::scalar_type;
  constexpr int D = K::dim;
  const index_t n = std::min(count, x_target.size());
  out.resize(n);
  parallel_for(n, [&](index_t i) {
    Mat<D, T> m = Mat<D, T>::Zero();
    search.for_each_neighbour(x_target[i], [&](index_t j, const Vec<D, T>& xij, T r) {
      m.noalias() -= volume[j] * kernel.gradient(xij, r) * xij.transpose();
    });
    out[i] = std::abs(m.determinant()) > min_det ? Mat<D, T>(m.inverse()) : Mat<D, T>::Identity();
  });
}

/// Difference-form gradient ∇f_i = Σ_j V_j (f_j − f_i) ⊗ L_i ∇_i W_ij. Exact (zero) for a
/// constant field everywhere; with `correction` (from correction_matrices) exact for linear
/// fields too. `f_target` is f at the target points (the source field itself when target and
/// source are one set). Pass an empty `correction` for none.
template <SmoothingKernel K, NeighbourSearch S, class V>
void gradient(const K& kernel, const S& search, const std::vector<Vec<K::dim, typename K::scalar_type>>& x_target,
              const std::vector<V>& f_target, const std::vector<typename K::scalar_type>& volume,
              const std::vector<V>& f, const std::vector<Mat<K::dim, typename K::scalar_type>>& correction,
              std::vector<detail::gradient_t<K::dim, typename K::scalar_type, V>>& out) {
  using T = typename K::scalar_type;
  constexpr int D = K::dim;
  using G = detail::gradient_t<D, T, V>;
  out.resize(x_target.size());
  const bool corrected = !correction.empty();
  parallel_for(x_target.size(), [&](index_t i) {
    G sum = G::Zero();
    search.for_each_neighbour(x_target[i], [&](index_t j, const Vec<D, T>& xij, T r) {
      const Vec<D, T> g = kernel.gradient(xij, r);
      const V df = f[j] - f_target[i];
      sum += volume[j] * detail::outer<D, T, V>(df, g);
    });
    if (corrected) {
      if constexpr (std::is_arithmetic_v<V>) {
        out[i] = correction[i] * sum;
      } else {
        out[i] = sum * correction[i].transpose();
      }
    } else {
      out[i] = sum;
    }
  });
}

/// Difference-form divergence ∇·v_i = Σ_j V_j (v_j − v_i) · L_i ∇_i W_ij (eq. 13's form).
template <SmoothingKernel K, NeighbourSearch S>
void divergence(const K& kernel, const S& search, const std::vector<Vec<K::dim, typename K::scalar_type>>& x_target,
                const std::vector<Vec<K::dim, typename K::scalar_type>>& v_target,
                const std::vector<typename K::scalar_type>& volume,
                const std::vector<Vec<K::dim, typename K::scalar_type>>& v,
                const std::vector<Mat<K::dim, typename K::scalar_type>>& correction,
                std::vector<typename K::scalar_type>& out) {
  using T = typename K::scalar_type;
  constexpr int D = K::dim;
  out.resize(x_target.size());
  const bool corrected = !correction.empty();
  parallel_for(x_target.size(), [&](index_t i) {
    T sum = T(0);
    search.for_each_neighbour(x_target[i], [&](index_t j, const Vec<D, T>& xij, T r) {
      const Vec<D, T> g = corrected ? Vec<D, T>(correction[i] * kernel.gradient(xij, r)) : kernel.gradient(xij, r);
      sum += volume[j] * (v[j] - v_target[i]).dot(g);
    });
    out[i] = sum;
  });
}

/// Symmetric gradient ∇f_i = ρ_i Σ_j m_j (f_i/ρ_i² + f_j/ρ_j²) ∇_i W_ij, the form of eq. 14
/// whose pairwise terms are antisymmetric, so forces built from it conserve momentum exactly.
/// Target and source are one set.
template <SmoothingKernel K, NeighbourSearch S>
void symmetric_gradient(const K& kernel, const S& search, const std::vector<Vec<K::dim, typename K::scalar_type>>& x,
                        const std::vector<typename K::scalar_type>& mass,
                        const std::vector<typename K::scalar_type>& density,
                        const std::vector<typename K::scalar_type>& f,
                        std::vector<Vec<K::dim, typename K::scalar_type>>& out) {
  using T = typename K::scalar_type;
  constexpr int D = K::dim;
  out.resize(x.size());
  parallel_for(x.size(), [&](index_t i) {
    Vec<D, T> sum = Vec<D, T>::Zero();
    const T ai = f[i] / (density[i] * density[i]);
    search.for_each_neighbour(x[i], [&](index_t j, const Vec<D, T>& xij, T r) {
      sum += mass[j] * (ai + f[j] / (density[j] * density[j])) * kernel.gradient(xij, r);
    });
    out[i] = density[i] * sum;
  });
}

}  // namespace sphmix
