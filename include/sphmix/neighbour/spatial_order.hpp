#pragma once
/// \file
/// Spatial order of particles: the permutation that stores them cell by cell (the cell order
/// of CellList: row-major cells, x fastest, stable within a cell), and a measure of how far a
/// set is from it. SteppingPolicyWith::sort_particles applies it to a mixture between steps.
///
/// Every neighbour loop reads the neighbours' fields by index. When particles that are close
/// in space are close in memory, those reads hit cache lines the previous targets brought in;
/// when they are not (particles generated in an arbitrary order, or mixed by a flow), most
/// neighbours are cache misses: the two-phase step at 10⁴–10⁵ particles per phase ran 1.4–1.9×
/// slower numbered at random than in lattice order (docs/performance.md, "Design choices that
/// matter for speed"). The cells are
/// those of the neighbour search (edge = the search radius), so a sorted set's rows of cells
/// are contiguous ranges; a Z (Morton) order of the same cells measured the same within noise.

#include <sphmix/neighbour/cell_list.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace sphmix {

namespace detail::spatial {
template <int Dim, class T>
CellList<Dim, T> cells_of(const std::vector<Vec<Dim, T>>& x, index_t count, T cell) {
  if (!(cell > T(0)) || !std::isfinite(double(cell)))
    throw std::invalid_argument("sphmix: spatial order: the cell size must be positive and finite");
  if (count > x.size()) throw std::invalid_argument("sphmix: spatial order: count exceeds the number of positions");
  CellList<Dim, T> cells(cell);
  if (count == x.size()) {
    cells.build(x);
  } else {
    cells.build(std::vector<Vec<Dim, T>>(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(count)));
  }
  return cells;
}
}  // namespace detail::spatial

/// The permutation that puts the first `count` positions in cell order (cells of edge
/// `cell`; the search radius is the natural choice): afterwards particle k is the old
/// particle order[k] (ParticleSet::permute's convention). Sorting a sorted set gives the
/// identity. Throws like CellList::build for a non-finite or runaway position.
template <int Dim, class T>
std::vector<index_t> spatial_order(const std::vector<Vec<Dim, T>>& x, index_t count, T cell) {
  return detail::spatial::cells_of(x, count, cell).order();
}

/// How far the first `count` positions are from cell order: the fraction of consecutive
/// particles whose cell comes before the previous particle's (0 when sorted, about ½ for a
/// random order; a lattice numbered row by row, as the scenarios make them, steps back at
/// the end of each lattice row that shares its row of cells with the next).
template <int Dim, class T>
double spatial_disorder(const std::vector<Vec<Dim, T>>& x, index_t count, T cell) {
  if (count < 2) return 0.0;
  const CellList<Dim, T> cells = detail::spatial::cells_of(x, count, cell);
  index_t breaks = 0;
  for (index_t i = 1; i < count; ++i) breaks += cells.cell_index(i) < cells.cell_index(i - 1) ? 1 : 0;
  return double(breaks) / double(count - 1);
}

/// new_index[old] for an `order` as spatial_order returns (the inverse permutation), for
/// holders of particle indices that must follow a reorder.
inline std::vector<index_t> inverse_order(const std::vector<index_t>& order) {
  std::vector<index_t> inv(order.size(), std::numeric_limits<index_t>::max());
  for (index_t k = 0; k < order.size(); ++k) inv[order[k]] = k;
  return inv;
}

}  // namespace sphmix
