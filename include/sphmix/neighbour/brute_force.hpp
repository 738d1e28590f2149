#pragma once
/// \file
/// BruteForceSearch: O(N) per query, the reference the cell list is tested against.

#include <sphmix/neighbour/concepts.hpp>

#include <vector>

namespace sphmix {

template <int Dim, Scalar T = double>
  requires SupportedDimension<Dim>
class BruteForceSearch {
 public:
  static constexpr int dim = Dim;
  using scalar_type = T;

  explicit BruteForceSearch(T radius) : radius_(radius) {}

  /// Keeps a copy of the positions (Dim × N).
  void build(const std::vector<Vec<Dim, T>>& x) { x_ = x; }

  [[nodiscard]] T radius() const { return radius_; }
  [[nodiscard]] index_t size() const { return x_.size(); }

  template <class F>
  void for_each_neighbour(const Vec<Dim, T>& xi, F&& f) const {
    const T r2max = radius_ * radius_;
    for (index_t j = 0; j < x_.size(); ++j) {
      const Vec<Dim, T> d = xi - x_[j];
      const T r2 = d.squaredNorm();
      if (r2 < r2max) f(j, d, std::sqrt(r2));
    }
  }

 private:
  T radius_;
  std::vector<Vec<Dim, T>> x_;
};

}  // namespace sphmix
