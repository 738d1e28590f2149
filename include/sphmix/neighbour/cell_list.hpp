#pragma once
/// \file
/// CellList: cell-linked-list neighbour search with a counting-sort build, O(N).
///
/// The bounding box of the built positions is divided into cubic cells of edge ≥ radius, so
/// every neighbour of a point lies in the 3^Dim cells around it. Particles are counting-sorted
/// by cell (row-major, x fastest) and a copy of their positions is kept in that order: a cell,
/// and a whole row of three adjacent cells, is then one contiguous range, which keeps the
/// query loop streaming through memory. `order()` is this cell order; permuting a particle set
/// by it makes later builds and every neighbour loop more cache-friendly.
///
/// Queries may come from any point set (soil → water, water → wall, halo copies included):
/// points outside the box simply see fewer cells.

#include <sphmix/neighbour/concepts.hpp>
#include <sphmix/parallel/for_each.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace sphmix {

template <int Dim, Scalar T = double>
  requires SupportedDimension<Dim>
class CellList {
 public:
  static constexpr int dim = Dim;
  using scalar_type = T;
  using vector_type = Vec<Dim, T>;

  /// \param radius search radius (for SPH, the kernel's support radius), > 0.
  // The cell edge is a hair above the radius, so that rounding in the cell index can never
  // put two points closer than the radius two cells apart.
  explicit CellList(T radius)
      : radius_(radius), inv_cell_(T(1) / (radius * (T(1) + T(64) * std::numeric_limits<T>::epsilon()))) {
    if (!(radius > T(0)) || !std::isfinite(radius)) {
      throw std::invalid_argument("CellList: the search radius must be positive and finite");
    }
  }

  [[nodiscard]] T radius() const { return radius_; }
  [[nodiscard]] index_t size() const { return index_.size(); }
  [[nodiscard]] index_t cell_count() const { return start_.empty() ? 0 : start_.size() - 1; }

  /// Bins the positions (Dim × N). Throws if a position is not finite, naming it, or if the
  /// bounding box would need an unreasonable number of cells (a particle far away).
  void build(const std::vector<vector_type>& x) {
    const index_t n = x.size();
    index_.resize(n);
    sorted_x_.resize(n);
    cell_of_.resize(n);
    if (n == 0) {
      start_.assign(1, 0);
      for (int d = 0; d < Dim; ++d) ncell_[d] = 0;
      return;
    }
    vector_type lo = x[0];
    vector_type hi = x[0];
    for (index_t i = 0; i < n; ++i) {
      if (!x[i].allFinite()) {
        std::ostringstream msg;
        msg << "CellList::build: position of particle " << i << " is not finite";
        throw std::runtime_error(msg.str());
      }
      lo = lo.cwiseMin(x[i]);
      hi = hi.cwiseMax(x[i]);
    }
    lo_ = lo;
    std::size_t total = 1;
    for (int d = 0; d < Dim; ++d) {
      const T extent = (hi[d] - lo[d]) * inv_cell_;
      ncell_[d] = static_cast<long>(std::floor(extent)) + 1;
      total *= static_cast<std::size_t>(ncell_[d]);
      if (total > max_cells(n)) {
        std::ostringstream msg;
        msg << "CellList::build: the particles span a box needing more than " << max_cells(n)
            << " cells of size " << radius_ << " (axis " << d << " from " << lo[d] << " to " << hi[d]
            << "); a particle has probably left the domain";
        throw std::runtime_error(msg.str());
      }
    }
    stride_[0] = 1;
    for (int d = 1; d < Dim; ++d) stride_[d] = stride_[d - 1] * ncell_[d - 1];

    parallel_for(n, [&](index_t i) { cell_of_[i] = linear_cell(cell_coords(x[i])); });

    // Counting sort by cell: counts, exclusive prefix sum, stable scatter.
    start_.assign(total + 1, 0);
    for (index_t i = 0; i < n; ++i) ++start_[cell_of_[i] + 1];
    for (std::size_t c = 0; c < total; ++c) start_[c + 1] += start_[c];
    fill_.assign(start_.begin(), start_.end() - 1);
    for (index_t i = 0; i < n; ++i) index_[fill_[cell_of_[i]]++] = i;
    parallel_for(n, [&](index_t k) { sorted_x_[k] = x[index_[k]]; });
  }

  /// Calls f(j, x_ij, r) for every built particle j with r = |x − x_j| < radius(), where
  /// x_ij = x − x_j. Visits go cell by cell in a fixed order, so sums are reproducible.
  template <class F>
  void for_each_neighbour(const vector_type& x, F&& f) const {
    if (index_.empty()) return;
    std::array<long, Dim> c{};
    for (int d = 0; d < Dim; ++d) c[d] = static_cast<long>(std::floor((x[d] - lo_[d]) * inv_cell_));
    // Cells [c-1, c+1] on each axis, clamped to the grid; along x they are contiguous.
    const long x0 = std::max(c[0] - 1, 0L);
    const long x1 = std::min(c[0] + 1, ncell_[0] - 1);
    if (x0 > x1) return;
    const T r2max = radius_ * radius_;
    auto visit_row = [&](long row_base) {
      const index_t b = start_[static_cast<std::size_t>(row_base + x0)];
      const index_t e = start_[static_cast<std::size_t>(row_base + x1 + 1)];
      for (index_t k = b; k < e; ++k) {
        const vector_type d = x - sorted_x_[k];
        const T r2 = d.squaredNorm();
        if (r2 < r2max) f(index_[k], d, std::sqrt(r2));
      }
    };
    const long y0 = std::max(c[1] - 1, 0L);
    const long y1 = std::min(c[1] + 1, ncell_[1] - 1);
    if constexpr (Dim == 2) {
      for (long y = y0; y <= y1; ++y) visit_row(y * stride_[1]);
    } else {
      const long z0 = std::max(c[2] - 1, 0L);
      const long z1 = std::min(c[2] + 1, ncell_[2] - 1);
      for (long z = z0; z <= z1; ++z) {
        for (long y = y0; y <= y1; ++y) visit_row(z * stride_[2] + y * stride_[1]);
      }
    }
  }

  /// Particle indices in cell order (row-major cells, stable within a cell): the permutation
  /// that sorts a particle set spatially.
  [[nodiscard]] const std::vector<index_t>& order() const { return index_; }

 private:
  static std::size_t max_cells(index_t n) { return std::max<std::size_t>(64 * n, std::size_t(1) << 22); }

  std::array<long, Dim> cell_coords(const vector_type& x) const {
    std::array<long, Dim> c{};
    for (int d = 0; d < Dim; ++d) {
      const long k = static_cast<long>((x[d] - lo_[d]) * inv_cell_);
      c[d] = std::min(std::max(k, 0L), ncell_[d] - 1);
    }
    return c;
  }

  std::size_t linear_cell(const std::array<long, Dim>& c) const {
    long lin = 0;
    for (int d = 0; d < Dim; ++d) lin += c[d] * stride_[d];
    return static_cast<std::size_t>(lin);
  }

  T radius_;
  T inv_cell_;
  vector_type lo_ = vector_type::Zero();
  std::array<long, Dim> ncell_{};
  std::array<long, Dim> stride_{};
  std::vector<index_t> start_;
  std::vector<index_t> fill_;
  std::vector<index_t> index_;
  std::vector<std::size_t> cell_of_;
  std::vector<vector_type> sorted_x_;
};

}  // namespace sphmix
