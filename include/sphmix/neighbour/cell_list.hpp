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
///
/// Performance notes (measurements in docs/performance.md):
///  - The sorted copy of the positions is stored one coordinate array per axis. A query
///    skips the end cells of a row that lie beyond the radius (judged from its distance to
///    the cell faces), then tests each row in blocks: squared distances four at a time (SSE2
///    for double), the passing slots appended to a small list without a branch per
///    candidate, then one callback per hit. The in/out test is unpredictable (two candidates in
///    five pass in 2-D, one in five in 3-D), so a branch per candidate would cost a
///    misprediction every few candidates.
///  - Visits, their order and the x_ij and r handed to the callback are those of the plain
///    loop over the rows (`if ((x - x_k).squaredNorm() < radius²) f(...)`), bit for bit with
///    the default x86-64 flags.
///  - The build runs in parallel: each thread bins a contiguous chunk of the particles into
///    its own histogram, and the scatter gives thread t's particles the slots after those of
///    threads < t in each cell. The result is exactly the serial stable counting sort, for any
///    thread count.

#include <sphmix/neighbour/concepts.hpp>
#include <sphmix/parallel/for_each.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace sphmix {

namespace detail {
/// √v for v ≥ 0, correctly rounded like std::sqrt. On SSE2 it is the bare instruction: without
/// the errno path of std::sqrt (a library call for negative v) the compiler can keep a
/// callback's state in registers across calls, and drop the root when the callback ignores r.
template <class T>
inline T sqrt_nonnegative(T v) {
#if defined(__SSE2__)
  if constexpr (std::is_same_v<T, double>) {
    const __m128d x = _mm_set_sd(v);
    return _mm_cvtsd_f64(_mm_sqrt_sd(x, x));
  } else if constexpr (std::is_same_v<T, float>) {
    return _mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(v)));
  }
#endif
  return std::sqrt(v);
}
}  // namespace detail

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
    for (auto& s : sorted_) {
      s.resize(n + kSpare);  // spare slots for the grouped loads of visit_range
      std::fill(s.begin() + static_cast<std::ptrdiff_t>(n), s.end(), T(0));
    }
    cell_of_.resize(n);
    if (n == 0) {
      start_.assign(1, 0);
      for (int d = 0; d < Dim; ++d) ncell_[d] = 0;
      return;
    }

    // Bounding box and finiteness, one chunk of particles per thread. Min and max are exact,
    // so the box does not depend on the split; the first bad particle is reported.
    index_t chunks =
        std::min<index_t>(static_cast<index_t>(std::max(max_threads(), 1)), (n + kMinChunk - 1) / kMinChunk);
    std::vector<vector_type> chunk_lo(chunks, x[0]);
    std::vector<vector_type> chunk_hi(chunks, x[0]);
    std::vector<index_t> chunk_bad(chunks, n);
    for_chunks(chunks, [&](index_t t) {
      const index_t b = chunk_begin(t, chunks, n);
      const index_t e = chunk_begin(t + 1, chunks, n);
      vector_type lo = x[b];
      vector_type hi = x[b];
      for (index_t i = b; i < e; ++i) {
        if (!x[i].allFinite()) {
          chunk_bad[t] = i;
          break;
        }
        lo = lo.cwiseMin(x[i]);
        hi = hi.cwiseMax(x[i]);
      }
      chunk_lo[t] = lo;
      chunk_hi[t] = hi;
    });
    const index_t bad = *std::min_element(chunk_bad.begin(), chunk_bad.end());
    if (bad < n) {
      std::ostringstream msg;
      msg << "CellList::build: position of particle " << bad << " is not finite";
      throw std::runtime_error(msg.str());
    }
    vector_type lo = chunk_lo[0];
    vector_type hi = chunk_hi[0];
    for (index_t t = 1; t < chunks; ++t) {
      lo = lo.cwiseMin(chunk_lo[t]);
      hi = hi.cwiseMax(chunk_hi[t]);
    }
    lo_ = lo;
    std::size_t total = 1;
    for (int d = 0; d < Dim; ++d) {
      const T extent = (hi[d] - lo[d]) * inv_cell_;
      ncell_[d] = static_cast<long>(std::floor(extent)) + 1;
      total *= static_cast<std::size_t>(ncell_[d]);
      if (total > max_cells(n)) {
        std::ostringstream msg;
        msg << "CellList::build: the particles span a box needing more than " << max_cells(n) << " cells of size "
            << radius_ << " (axis " << d << " from " << lo[d] << " to " << hi[d]
            << "); a particle has probably left the domain";
        throw std::runtime_error(msg.str());
      }
    }
    stride_[0] = 1;
    for (int d = 1; d < Dim; ++d) stride_[d] = stride_[d - 1] * ncell_[d - 1];

    // Counting sort by cell. One histogram per chunk, unless the grid is so sparse that the
    // histograms would outweigh the particles.
    while (chunks > 1 && chunks * total > 4 * n + 4096) --chunks;
    counts_.resize(chunks * total);
    for_chunks(chunks, [&](index_t t) {
      index_t* count = counts_.data() + t * total;
      std::fill(count, count + total, index_t(0));
      const index_t e = chunk_begin(t + 1, chunks, n);
      for (index_t i = chunk_begin(t, chunks, n); i < e; ++i) {
        const std::size_t c = linear_cell(cell_coords(x[i]));
        cell_of_[i] = c;
        ++count[c];
      }
    });
    // Exclusive prefix sum over (cell, chunk): start_[c] is the first slot of cell c, and
    // counts_ becomes each chunk's first slot in each cell.
    start_.resize(total + 1);
    index_t running = 0;
    for (std::size_t c = 0; c < total; ++c) {
      start_[c] = running;
      for (index_t t = 0; t < chunks; ++t) {
        index_t& slot = counts_[t * total + c];
        const index_t k = slot;
        slot = running;
        running += k;
      }
    }
    start_[total] = running;
    // Stable scatter of each chunk into its slots.
    for_chunks(chunks, [&](index_t t) {
      index_t* next = counts_.data() + t * total;
      const index_t e = chunk_begin(t + 1, chunks, n);
      for (index_t i = chunk_begin(t, chunks, n); i < e; ++i) index_[next[cell_of_[i]]++] = i;
    });
    // Sorted coordinates: a gather, so that every thread writes its own contiguous range.
    auto gather = [&](index_t k) {
      const vector_type& p = x[index_[k]];
      for (int d = 0; d < Dim; ++d) sorted_[d][k] = p[d];
    };
    if (chunks > 1) {
      parallel_for(n, gather);
    } else {
      for (index_t k = 0; k < n; ++k) gather(k);
    }
  }

  /// Calls f(j, x_ij, r) for every built particle j with r = |x − x_j| < radius(), where
  /// x_ij = x − x_j. Visits go cell by cell in a fixed order, so sums are reproducible.
  template <class F>
  void for_each_neighbour(const vector_type& x, F&& f) const {
    if (index_.empty()) return;
    // Position in cell units, its cell, and the gaps (in cell units) to the cells below and
    // above on each axis, shrunk by an allowance for rounding in the cell arithmetic.
    std::array<long, Dim> c{};
    std::array<T, Dim> gap_lo{};
    std::array<T, Dim> gap_hi{};
    for (int d = 0; d < Dim; ++d) {
      const T v = (x[d] - lo_[d]) * inv_cell_;
      c[d] = query_cell(v, ncell_[d]);
      const T frac = v - static_cast<T>(c[d]);
      const T slack = T(8) * std::numeric_limits<T>::epsilon() * (std::abs(v) + T(1));
      gap_lo[d] = std::max(frac - slack, T(0));
      gap_hi[d] = std::max(T(1) - frac - slack, T(0));
    }
    // Cells [c-1, c+1] on each axis, clamped to the grid; along x they are contiguous.
    const long x0 = std::max(c[0] - 1, 0L);
    const long x1 = std::min(c[0] + 1, ncell_[0] - 1);
    if (x0 > x1) return;
    const T r2max = radius_ * radius_;
    auto gap = [&](int d, long k) { return k < c[d] ? gap_lo[d] : (k > c[d] ? gap_hi[d] : T(0)); };
    // One row of cells along x. `reach` is what is left of the (cell-unit) radius squared
    // after the gaps on the other axes; cells at either end that lie beyond it are skipped.
    // The cell edge exceeds the radius, so a gap² ≥ reach (of 1) cannot hide a neighbour.
    auto visit_row = [&](long row_base, T reach) {
      if (!(reach > T(0))) return;
      long a = x0;
      long b = x1;
      if (a < c[0] && gap_lo[0] * gap_lo[0] >= reach) ++a;
      if (b > c[0] && gap_hi[0] * gap_hi[0] >= reach) --b;
      if (a > b) return;
      visit_range(start_[static_cast<std::size_t>(row_base + a)], start_[static_cast<std::size_t>(row_base + b + 1)], x,
                  r2max, f);
    };
    const long y0 = std::max(c[1] - 1, 0L);
    const long y1 = std::min(c[1] + 1, ncell_[1] - 1);
    if constexpr (Dim == 2) {
      for (long y = y0; y <= y1; ++y) {
        const T gy = gap(1, y);
        visit_row(y * stride_[1], T(1) - gy * gy);
      }
    } else {
      const long z0 = std::max(c[2] - 1, 0L);
      const long z1 = std::min(c[2] + 1, ncell_[2] - 1);
      for (long z = z0; z <= z1; ++z) {
        const T gz = gap(2, z);
        for (long y = y0; y <= y1; ++y) {
          const T gy = gap(1, y);
          visit_row(z * stride_[2] + y * stride_[1], T(1) - gz * gz - gy * gy);
        }
      }
    }
  }

  /// Particle indices in cell order (row-major cells, stable within a cell): the permutation
  /// that sorts a particle set spatially.
  [[nodiscard]] const std::vector<index_t>& order() const { return index_; }

  /// The cell of built particle i, as its position in the row-major order of cells.
  [[nodiscard]] std::size_t cell_index(index_t i) const { return cell_of_[i]; }

  /// Bytes held (capacities of the per-particle arrays, the sorted coordinates and the cells).
  [[nodiscard]] std::size_t memory_bytes() const {
    std::size_t bytes = (start_.capacity() + counts_.capacity() + index_.capacity()) * sizeof(index_t) +
                        cell_of_.capacity() * sizeof(std::size_t);
    for (const auto& s : sorted_) bytes += s.capacity() * sizeof(T);
    return bytes;
  }

 private:
  /// Particles per build chunk below which another thread is not worth waking.
  static constexpr index_t kMinChunk = 16384;
  /// Candidates tested per block of a query (at most 256: block offsets are bytes).
  static constexpr index_t kBlock = 64;
  /// Spare slots after the sorted coordinates, and after a block's buffers.
  static constexpr index_t kSpare = 4;
  /// For each 4-bit set of passing lanes, their offsets packed as bytes, lowest first.
  static constexpr std::array<std::uint32_t, 16> kCompactLanes = [] {
    std::array<std::uint32_t, 16> t{};
    for (unsigned bits = 0; bits < 16; ++bits) {
      unsigned at = 0;
      for (unsigned lane = 0; lane < 4; ++lane) {
        if (bits & (1u << lane)) t[bits] |= lane << (8 * at++);
      }
    }
    return t;
  }();
  static constexpr std::array<unsigned, 16> kCompactCount = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};

  static std::size_t max_cells(index_t n) { return std::max<std::size_t>(64 * n, std::size_t(1) << 22); }

  /// f(t) for every chunk t, in parallel when there is more than one (a loop of a couple of
  /// iterations, so parallel_for's threshold is 2, not the particle loops' kParallelMin).
  template <class F>
  static void for_chunks(index_t chunks, F&& f) {
    if (chunks == 1) {
      f(index_t(0));
    } else {
      parallel_for(chunks, f, 2);
    }
  }

  static index_t chunk_begin(index_t t, index_t chunks, index_t n) { return n / chunks * t + std::min(t, n % chunks); }

  /// floor(v) for a query coordinate in cell units, saturated to [-2, n + 1] (NaN gives -2):
  /// anything beyond the first cell outside the grid sees no cell at all.
  static long query_cell(T v, long n) {
    if (!(v > T(-2))) return -2;
    if (!(v < static_cast<T>(n + 1))) return n + 1;
    const long k = static_cast<long>(v);  // truncates towards zero
    return static_cast<T>(k) > v ? k - 1 : k;
  }

  /// Squared length of (d0, d1, d2), associated as Eigen 3.4's squaredNorm() does on x86-64
  /// (SSE2 packets for double, a pairwise unrolled sum for float), so that with the default
  /// flags r and the in/out test agree bit for bit with `xij.norm()`. Where the compiler
  /// contracts to FMA (-march with FMA) they may differ from it in the last bit; r is always
  /// the root of the r² the in/out test used.
  static T squared_norm(T d0, T d1, T d2) {
    if constexpr (std::is_same_v<T, float>) {
      return d0 * d0 + (d1 * d1 + d2 * d2);
    } else {
      return (d0 * d0 + d1 * d1) + d2 * d2;
    }
  }

  /// Visits the built particles in slots [b, e) that lie within the radius of x, in slot order.
  template <class F>
  void visit_range(index_t b, index_t e, const vector_type& x, T r2max, F& f) const {
    std::array<const T*, Dim> s{};
    for (int d = 0; d < Dim; ++d) s[d] = sorted_[d].data();
    T r2[kBlock + kSpare];
    std::uint8_t hit[kBlock + kSpare];
    while (b < e) {
      const index_t m = std::min(kBlock, e - b);
      unsigned hits = 0;
      index_t i = 0;
#if defined(__SSE2__)
      if constexpr (std::is_same_v<T, double>) {
        const __m128d q0 = _mm_set1_pd(x[0]);
        const __m128d q1 = _mm_set1_pd(x[1]);
        const __m128d cut = _mm_set1_pd(r2max);
        auto pair = [&](index_t at) {
          const __m128d d0 = _mm_sub_pd(q0, _mm_loadu_pd(s[0] + b + at));
          const __m128d d1 = _mm_sub_pd(q1, _mm_loadu_pd(s[1] + b + at));
          __m128d sum = _mm_add_pd(_mm_mul_pd(d0, d0), _mm_mul_pd(d1, d1));
          if constexpr (Dim == 3) {
            const __m128d d2 = _mm_sub_pd(_mm_set1_pd(x[2]), _mm_loadu_pd(s[2] + b + at));
            sum = _mm_add_pd(sum, _mm_mul_pd(d2, d2));
          }
          _mm_storeu_pd(r2 + at, sum);
          return static_cast<unsigned>(_mm_movemask_pd(_mm_cmplt_pd(sum, cut)));
        };
        // Four slots at a time; the last group may read up to three slots past e (sorted_
        // keeps spare slots at the end) and those lanes are masked off. The lanes that pass
        // are appended to `hit` with one 4-byte store from a table.
        for (; i < m; i += 4) {
          unsigned bits = pair(i) | (pair(i + 2) << 2);
          if (m - i < 4) bits &= (1u << (m - i)) - 1u;
          const std::uint32_t lanes = kCompactLanes[bits] + static_cast<std::uint32_t>(i) * 0x01010101u;
          std::memcpy(hit + hits, &lanes, sizeof lanes);
          hits += kCompactCount[bits];
        }
      }
#endif
      for (; i < m; ++i) {
        const T d0 = x[0] - s[0][b + i];
        const T d1 = x[1] - s[1][b + i];
        if constexpr (Dim == 2) {
          r2[i] = d0 * d0 + d1 * d1;
        } else {
          r2[i] = squared_norm(d0, d1, x[2] - s[2][b + i]);
        }
        hit[hits] = static_cast<std::uint8_t>(i);
        hits += r2[i] < r2max ? 1u : 0u;
      }
      for (unsigned h = 0; h < hits; ++h) {
        const index_t k = b + hit[h];
        vector_type xij;
        for (int d = 0; d < Dim; ++d) xij[d] = x[d] - s[d][k];
        const vector_type& cxij = xij;
        f(index_[k], cxij, detail::sqrt_nonnegative(r2[hit[h]]));
      }
      b += m;
    }
  }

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
  std::vector<index_t> start_;              ///< first slot of each cell, and the total
  std::vector<index_t> counts_;             ///< per-chunk histograms, then next slots
  std::vector<index_t> index_;              ///< particle in each slot: order()
  std::vector<std::size_t> cell_of_;        ///< cell of each particle
  std::array<std::vector<T>, Dim> sorted_;  ///< coordinates in slot order, one array per axis
};

}  // namespace sphmix
