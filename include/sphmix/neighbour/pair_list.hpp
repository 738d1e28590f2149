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
      index_t k = offset_[i];
      search.for_each_neighbour(targets[i], [&](index_t j, const Vec<Dim, T>& xij, T r) {
        pairs_[k++] = Pair{j, r, kernel.value(r), xij, kernel.gradient(xij, r)};
      });
    });
  }

  [[nodiscard]] index_t targets() const { return offset_.empty() ? 0 : offset_.size() - 1; }
  [[nodiscard]] index_t size() const { return pairs_.size(); }

  /// Calls f(pair) for every neighbour of target i, in search order.
  template <class F>
  void for_each(index_t i, F&& f) const {
    const index_t e = offset_[i + 1];
    for (index_t k = offset_[i]; k < e; ++k) f(pairs_[k]);
  }

 private:
  std::vector<index_t> offset_;
  std::vector<Pair> pairs_;
};

}  // namespace sphmix
