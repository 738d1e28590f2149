#pragma once
/// \file
/// PairList: the neighbours of a set of targets, found once with any NeighbourSearch and kept
/// with their geometry and kernel values (x_ij, r, W_ij, ∇_i W_ij) in compressed-row form.
///
/// One rate evaluation of the mixture runs about twenty neighbour loops over the same pairs;
/// searching once and reading the cached pairs afterwards is several times cheaper than
/// searching in every loop, and the visit order (that of the search) stays fixed, so sums
/// remain bit-identical for any thread count.

#include <sphmix/kernel/concepts.hpp>
#include <sphmix/neighbour/concepts.hpp>
#include <sphmix/parallel/for_each.hpp>

#include <algorithm>
#include <vector>

namespace sphmix {

template <int Dim, Scalar T = double>
  requires SupportedDimension<Dim>
class PairList {
 public:
  /// One neighbour j of a target i.
  struct Pair {
    index_t j;         ///< index in the source set
    T r;               ///< |x_ij|
    T w;               ///< W(r)
    Vec<Dim, T> xij;   ///< x_i − x_j
    Vec<Dim, T> grad;  ///< ∇_i W_ij
  };

  /// Finds the neighbours of the first `count` targets (Dim × N positions) in `search`.
  /// One search pass: the targets are cut into one contiguous chunk per thread, each chunk
  /// collects its pairs in its own buffer, and the buffers are concatenated in chunk order,
  /// so the result does not depend on the thread count.
  template <SmoothingKernel K, NeighbourSearch S>
  void build(const K& kernel, const S& search, const std::vector<Vec<Dim, T>>& targets, index_t count) {
    offset_.assign(count + 1, 0);
    const index_t chunks = std::max<index_t>(1, std::min<index_t>(static_cast<index_t>(max_threads()), count));
    chunk_.resize(chunks);
    parallel_for(chunks, [&](index_t c) {
      const index_t b = count * c / chunks;
      const index_t e = count * (c + 1) / chunks;
      auto& buf = chunk_[c];
      buf.clear();
      for (index_t i = b; i < e; ++i) {
        search.for_each_neighbour(targets[i], [&](index_t j, const Vec<Dim, T>& xij, T r) {
          buf.push_back(Pair{j, r, kernel.value(r), xij, kernel.gradient(xij, r)});  // 0 beyond 2h
        });
        offset_[i + 1] = buf.size();  // cumulative within the chunk, fixed up below
      }
    });
    // Chunk-local cumulative counts → global offsets.
    index_t base = 0;
    std::vector<index_t> chunk_base(chunks);
    for (index_t c = 0; c < chunks; ++c) {
      chunk_base[c] = base;
      base += chunk_[c].size();
    }
    pairs_.resize(base);
    parallel_for(chunks, [&](index_t c) {
      const index_t b = count * c / chunks;
      const index_t e = count * (c + 1) / chunks;
      for (index_t i = b; i < e; ++i) offset_[i + 1] += chunk_base[c];
      std::copy(chunk_[c].begin(), chunk_[c].end(), pairs_.begin() + static_cast<std::ptrdiff_t>(chunk_base[c]));
    });
  }

  /// Recomputes the geometry and kernel values of the stored pairs from new positions of the
  /// same targets and sources (same indices). Pairs that have moved beyond the support get
  /// W = 0 and ∇W = 0, so a list built with a search radius of support + skin stays exact
  /// until some pair has closed in by more than the skin (Verlet lists).
  template <SmoothingKernel K>
  void refresh(const K& kernel, const std::vector<Vec<Dim, T>>& targets, const std::vector<Vec<Dim, T>>& sources) {
    const index_t n = this->targets();
    parallel_for(n, [&](index_t i) {
      for (index_t k = offset_[i]; k < offset_[i + 1]; ++k) {
        Pair& p = pairs_[k];
        p.xij = targets[i] - sources[p.j];
        p.r = p.xij.norm();
        p.w = kernel.value(p.r);
        p.grad = kernel.gradient(p.xij, p.r);
      }
    });
  }

  [[nodiscard]] index_t targets() const { return offset_.empty() ? 0 : offset_.size() - 1; }
  [[nodiscard]] index_t size() const { return pairs_.size(); }

  /// Pairs of target i are entries [begin(i), end(i)) of the list, for terms that keep
  /// per-pair values of their own in arrays of size().
  [[nodiscard]] index_t begin(index_t i) const { return offset_[i]; }
  [[nodiscard]] index_t end(index_t i) const { return offset_[i + 1]; }
  [[nodiscard]] const Pair& operator[](index_t k) const { return pairs_[k]; }

  /// Calls f(pair) for every neighbour of target i, in search order.
  template <class F>
  void for_each(index_t i, F&& f) const {
    const index_t e = offset_[i + 1];
    for (index_t k = offset_[i]; k < e; ++k) f(pairs_[k]);
  }

 private:
  std::vector<index_t> offset_;
  std::vector<Pair> pairs_;
  std::vector<std::vector<Pair>> chunk_;  // per-thread build buffers, kept to reuse capacity
};

}  // namespace sphmix
