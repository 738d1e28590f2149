#pragma once
/// \file
/// PairList: the neighbours of a set of targets, found once with any NeighbourSearch and kept
/// with their kernel values (W_ij and the factor of ∇_i W_ij) in compressed-row form.
///
/// One rate evaluation of the mixture runs about twenty neighbour loops over the same pairs;
/// searching once and reading the cached pairs afterwards is several times cheaper than
/// searching in every loop, and the visit order (that of the search) stays fixed, so sums
/// remain bit-identical for any thread count.

#include <sphmix/kernel/concepts.hpp>
#include <sphmix/neighbour/concepts.hpp>
#include <sphmix/parallel/for_each.hpp>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <vector>

namespace sphmix {

template <int Dim, Scalar T = double>
  requires SupportedDimension<Dim>
class PairList {
 public:
  /// One neighbour j of a target i, as stored: its index and kernel values, and no x_ij. The
  /// gradient is kept as its radial factor, ∇_i W_ij = f · x_ij with f = (1/r) dW/dr. Every
  /// pass over a list streams it, some twenty passes per step, so each byte counts: 24 bytes
  /// a pair in 2-D and 3-D, where keeping x_ij made 40 and 48 (at 10⁶ particles per phase in
  /// 3-D the lists are most of the memory). x_ij is recomputed from the positions instead (see
  /// Neighbour): one more gather of 16 bytes per pair, from an array that sits in cache like
  /// the other fields of j a loop reads (docs/performance.md, "Design choices that matter
  /// for speed").
  struct Pair {
    index_t j;  ///< index in the source set
    T w;        ///< W(|x_ij|)
    T f;        ///< (1/r) dW/dr at r = |x_ij| (0 beyond the support)
  };

  /// What a loop over positions sees: the stored pair and x_ij = x_i − x_j, recomputed by the
  /// same subtraction refresh() made, so it has the same bits as the x_ij that W and f were
  /// evaluated at, provided the positions are those the list was last built or refreshed with.
  struct Neighbour {
    index_t j;        ///< index in the source set
    T w;              ///< W(|x_ij|)
    T f;              ///< (1/r) dW/dr
    Vec<Dim, T> xij;  ///< x_i − x_j
    /// ∇_i W_ij.
    [[nodiscard]] Vec<Dim, T> grad() const { return f * xij; }
  };

  /// Finds the neighbours of the first `count` targets (Dim × N positions) in `search`.
  /// Two passes: the first counts each target's neighbours, the second writes them straight
  /// into their place in the list (in parallel, each target in search order), so the list is
  /// the same for any thread count and no second copy of it is ever held (at 10⁶ particles a
  /// 3-D list takes gigabytes).
  template <SmoothingKernel K, NeighbourSearch S>
  void build(const K& kernel, const S& search, const std::vector<Vec<Dim, T>>& targets, index_t count) {
    offset_.assign(count + 1, 0);
    parallel_for(count, [&](index_t i) {
      index_t c = 0;
      search.for_each_neighbour(targets[i], [&c](index_t, const Vec<Dim, T>&, T) { ++c; });
      offset_[i + 1] = c;
    });
    for (index_t i = 0; i < count; ++i) offset_[i + 1] += offset_[i];
    pairs_.resize(offset_[count]);
    parallel_for(count, [&](index_t i) {
      Pair* out = pairs_.data() + offset_[i];
      // x_ij is not kept: the loops that need it recompute it from the positions.
      search.for_each_neighbour(targets[i], [&](index_t j, const Vec<Dim, T>&, T r) {
        *out = Pair{j, T(0), T(0)};
        set_kernel(kernel, *out++, r);  // 0 beyond 2h
      });
    });
  }

  /// Recomputes the geometry and kernel values of the stored pairs from new positions of the
  /// same targets and sources (same indices). Pairs that have moved beyond the support get
  /// W = 0 and ∇W = 0, so a list built with a search radius of support + skin stays exact
  /// until some pair has closed in by more than the skin (Verlet lists).
  /// (Computing each pair of a phase with itself once and copying its reverse with x_ij and
  /// ∇W negated gives the same bits, but measured 2× slower at 10⁵ particles: the copies
  /// read another row of the list, far away in memory; docs/performance.md, "Measured not
  /// to pay".)
  template <SmoothingKernel K>
  void refresh(const K& kernel, const std::vector<Vec<Dim, T>>& targets, const std::vector<Vec<Dim, T>>& sources) {
    const index_t n = this->targets();
    parallel_for(n, [&](index_t i) {
      // In chunks of a row: the distances first, then their square roots as one packed
      // (SIMD) operation, then the kernel. The square root is what bounds this loop, and
      // a packed root gives the same, correctly rounded, bits as the scalar one.
      constexpr index_t chunk = 32;
      alignas(64) T r[chunk];
      const Vec<Dim, T> xi = targets[i];
      for (index_t k0 = offset_[i]; k0 < offset_[i + 1]; k0 += chunk) {
        const index_t len = std::min<index_t>(chunk, offset_[i + 1] - k0);
        for (index_t c = 0; c < len; ++c) {
          const Vec<Dim, T> xij = xi - sources[pairs_[k0 + c].j];
          r[c] = xij.squaredNorm();
        }
        Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>, Eigen::Aligned64> rr(r, Eigen::Index(len));
        rr = rr.sqrt();
        for (index_t c = 0; c < len; ++c) set_kernel(kernel, pairs_[k0 + c], r[c]);
      }
    });
  }

  [[nodiscard]] index_t targets() const { return offset_.empty() ? 0 : offset_.size() - 1; }
  [[nodiscard]] index_t size() const { return pairs_.size(); }
  /// Bytes held (capacities of the offsets and the pairs).
  [[nodiscard]] std::size_t memory_bytes() const {
    return offset_.capacity() * sizeof(index_t) + pairs_.capacity() * sizeof(Pair);
  }

  /// Pairs of target i are entries [begin(i), end(i)) of the list, for terms that keep
  /// per-pair values of their own in arrays of size().
  [[nodiscard]] index_t begin(index_t i) const { return offset_[i]; }
  [[nodiscard]] index_t end(index_t i) const { return offset_[i + 1]; }
  [[nodiscard]] const Pair& operator[](index_t k) const { return pairs_[k]; }

  /// Asks the processor to start loading entries [k, k + n) of the list (any k, past the end
  /// too; no effect on any result), for loops that work on a row a chunk at a time: their work
  /// on a chunk is too long for the processor to reach the next chunk's loads by itself, and
  /// they then wait for the list at every chunk.
  void prefetch(index_t k, index_t n) const {
#if defined(__GNUC__)
    const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(pairs_.data()) + k * sizeof(Pair);
    for (std::uintptr_t b = 0; b < n * sizeof(Pair); b += 64) __builtin_prefetch(reinterpret_cast<const void*>(a + b));
#else
    (void)k;
    (void)n;
#endif
  }

  /// Calls f(pair) for every neighbour of target i, in search order, with the stored pair
  /// (index and kernel values; for loops that need no x_ij or ∇W).
  template <class F>
  void for_each(index_t i, F&& f) const {
    const index_t e = offset_[i + 1];
    for (index_t k = offset_[i]; k < e; ++k) f(pairs_[k]);
  }

  /// Calls f(neighbour) for every neighbour of target i, in search order, with x_ij and ∇_i W_ij:
  /// `targets` and `sources` must be the positions the list was last built or refreshed with
  /// (the sources may have grown since, e.g. by a halo appended after the list's refresh).
  template <class F>
  void for_each(index_t i, const std::vector<Vec<Dim, T>>& targets, const std::vector<Vec<Dim, T>>& sources,
                F&& f) const {
    assert(i < targets.size());
    const Vec<Dim, T> xi = targets[i];
    const index_t e = offset_[i + 1];
    for (index_t k = offset_[i]; k < e; ++k) {
      const Pair& p = pairs_[k];
      assert(p.j < sources.size());
      f(Neighbour{p.j, p.w, p.f, Vec<Dim, T>(xi - sources[p.j])});
    }
  }

 private:
  // W and ∇W of a pair at distance r; one kernel evaluation where the kernel offers both.
  template <SmoothingKernel K>
  static void set_kernel(const K& kernel, Pair& p, T r) {
    if constexpr (requires { kernel.value_and_factor(r); }) {
      const auto [w, f] = kernel.value_and_factor(r);
      p.w = w;
      p.f = f;
    } else {
      p.w = kernel.value(r);
      p.f = r > T(0) ? kernel.dW_dr(r) / r : T(0);
    }
  }

  std::vector<index_t> offset_;
  std::vector<Pair> pairs_;
};

}  // namespace sphmix
