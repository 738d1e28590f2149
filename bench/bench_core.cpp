// Core benchmarks: kernel evaluation, cell-list build and neighbour visits, an SPH density
// sum, and nanoflann's KD-tree radius search over the same particles as a baseline.
//
// Particles: a jittered lattice of spacing Δd = 1 (uniform jitter ±0.25 Δd per axis),
// h = 1.2 Δd, search radius 2h = 2.4 Δd (about 18 neighbours per particle in 2-D, 58 in 3-D,
// self included). Inputs come in two orders:
//   shuffled - the lattice in a random order (what a code gets before it ever sorts);
//   sorted   - the shuffled set permuted once by CellList::order() (cell order).
// Names: BM_<what>/<dim>D/N:<nominal N>/<order>/threads:<OpenMP threads>; the exact particle
// count is the counter `N`. Every rate is per second of wall-clock time (UseRealTime).
//
// Full run:  ./bench_core                       (about 3 minutes on 2 cores)
// CI smoke:  ./bench_core --benchmark_filter='N:1e3/|BM_kernel|BM_loop' --benchmark_min_time=0.01
#include "bench_main.hpp"

#include <sphmix/kernel/cubic_spline.hpp>
#include <sphmix/kernel/wendland.hpp>
#include <sphmix/neighbour/cell_list.hpp>
#include <sphmix/parallel/for_each.hpp>

#include <nanoflann.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace {

using sphmix::index_t;
template <int D>
using Vec = sphmix::Vec<D, double>;

constexpr double kSpacing = 1.0;
constexpr double kH = 1.2 * kSpacing;
constexpr double kRadius = 2.0 * kH;
constexpr double kJitter = 0.25;  // fraction of Δd, each axis

enum class Order { shuffled, sorted };
const char* order_name(Order o) { return o == Order::shuffled ? "shuffled" : "sorted"; }

// ---- particle sets ---------------------------------------------------------------------------

template <int D>
std::vector<Vec<D>> make_particles(long nominal, Order order) {
  const int side = static_cast<int>(std::lround(std::pow(static_cast<double>(nominal), 1.0 / D)));
  std::mt19937_64 rng(12345 + static_cast<std::uint64_t>(nominal) * D);
  std::uniform_real_distribution<double> u(-kJitter * kSpacing, kJitter * kSpacing);
  std::vector<Vec<D>> x;
  const int nz = D == 3 ? side : 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) {
        Vec<D> p;
        p[0] = i * kSpacing + u(rng);
        p[1] = j * kSpacing + u(rng);
        if constexpr (D == 3) p[2] = k * kSpacing + u(rng);
        x.push_back(p);
      }
  std::shuffle(x.begin(), x.end(), rng);
  if (order == Order::sorted) {
    sphmix::CellList<D> cells(kRadius);
    cells.build(x);
    std::vector<Vec<D>> y;
    y.reserve(x.size());
    for (index_t k : cells.order()) y.push_back(x[k]);
    x.swap(y);
  }
  return x;
}

// Generated once per (dim, N, order) and kept for the whole run.
template <int D>
const std::vector<Vec<D>>& particles(long nominal, Order order) {
  static std::map<std::pair<long, Order>, std::vector<Vec<D>>> cache;
  auto it = cache.find({nominal, order});
  if (it == cache.end()) it = cache.emplace(std::make_pair(nominal, order), make_particles<D>(nominal, order)).first;
  return it->second;
}

// Sum of f(i) over i in [0, n), split statically between the OpenMP threads.
template <class F>
std::size_t parallel_sum(index_t n, F&& f) {
  const auto count = static_cast<std::ptrdiff_t>(n);
  std::size_t total = 0;
#if defined(_OPENMP)
#pragma omp parallel for schedule(static) reduction(+ : total)
#endif
  for (std::ptrdiff_t i = 0; i < count; ++i) total += f(static_cast<index_t>(i));
  return total;
}

// Every pair (i, j) with |x_i − x_j| < radius, self pairs included, through the cell list.
template <int D>
std::size_t cell_list_pairs(const sphmix::CellList<D>& cells, const std::vector<Vec<D>>& x) {
  return parallel_sum(x.size(), [&](index_t i) {
    std::size_t c = 0;
    cells.for_each_neighbour(x[i], [&c](index_t, const Vec<D>&, double) { ++c; });
    return c;
  });
}

void set_common_counters(benchmark::State& state, std::size_t n, std::size_t pairs_per_iteration,
                         std::size_t total_pairs) {
  state.counters["N"] = static_cast<double>(n);
  state.counters["pairs_per_particle"] = static_cast<double>(pairs_per_iteration) / static_cast<double>(n);
  state.counters["pairs_per_s"] = benchmark::Counter(static_cast<double>(total_pairs), benchmark::Counter::kIsRate);
  state.counters["particles_per_s"] =
      benchmark::Counter(static_cast<double>(n) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// ---- kernels ---------------------------------------------------------------------------------

template <class K>
void BM_kernel(benchmark::State& state) {
  constexpr int D = K::dim;
  const K kernel(kH);
  constexpr int kSamples = 4096;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-kernel.support_radius(), kernel.support_radius());
  std::vector<Vec<D>> xij(kSamples);
  std::vector<double> r(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    for (int d = 0; d < D; ++d) xij[k][d] = u(rng) / std::sqrt(double(D));
    r[k] = xij[k].norm();
  }
  for (auto _ : state) {
    double w = 0.0;
    Vec<D> g = Vec<D>::Zero();
    for (int k = 0; k < kSamples; ++k) {
      w += kernel.value(r[k]);
      g += kernel.gradient(xij[k], r[k]);
    }
    benchmark::DoNotOptimize(w);
    benchmark::DoNotOptimize(g);
  }
  state.counters["evals_per_s"] = benchmark::Counter(
      static_cast<double>(kSamples) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// ---- cell list -------------------------------------------------------------------------------

template <int D>
void BM_cell_list_build(benchmark::State& state, long nominal, Order order, int threads) {
  sphmix::set_threads(threads);
  const auto& x = particles<D>(nominal, order);
  sphmix::CellList<D> cells(kRadius);
  cells.build(x);  // allocate outside the timing, as a time-stepping code would
  for (auto _ : state) {
    cells.build(x);
    benchmark::DoNotOptimize(cells.order().data());
    benchmark::ClobberMemory();
  }
  state.counters["N"] = static_cast<double>(x.size());
  state.counters["particles_per_s"] = benchmark::Counter(
      static_cast<double>(x.size()) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Visits only: the list is built once, outside the timing.
template <int D>
void BM_cell_list_visit(benchmark::State& state, long nominal, Order order, int threads) {
  sphmix::set_threads(threads);
  const auto& x = particles<D>(nominal, order);
  sphmix::CellList<D> cells(kRadius);
  cells.build(x);
  std::size_t pairs = 0;
  std::size_t total = 0;
  for (auto _ : state) {
    pairs = cell_list_pairs<D>(cells, x);
    benchmark::DoNotOptimize(pairs);
    total += pairs;
  }
  set_common_counters(state, x.size(), pairs, total);
}

// The neighbour search as a time step needs it: build, then visit every pair.
template <int D>
void BM_cell_list_search(benchmark::State& state, long nominal, Order order, int threads) {
  sphmix::set_threads(threads);
  const auto& x = particles<D>(nominal, order);
  sphmix::CellList<D> cells(kRadius);
  cells.build(x);  // allocate outside the timing
  std::size_t pairs = 0;
  std::size_t total = 0;
  for (auto _ : state) {
    cells.build(x);
    pairs = cell_list_pairs<D>(cells, x);
    benchmark::DoNotOptimize(pairs);
    total += pairs;
  }
  set_common_counters(state, x.size(), pairs, total);
}

// A representative SPH sum: ρ_i = Σ_j m_j W_ij (Wendland C2), list built outside the timing.
template <int D>
void BM_density(benchmark::State& state, long nominal, Order order, int threads) {
  sphmix::set_threads(threads);
  const auto& x = particles<D>(nominal, order);
  const sphmix::WendlandC2<D> kernel(kH);
  sphmix::CellList<D> cells(kernel.support_radius());
  cells.build(x);
  const std::vector<double> mass(x.size(), 1000.0 * std::pow(kSpacing, D));
  std::vector<double> rho(x.size());
  auto density = [&] {
    sphmix::parallel_for(x.size(), [&](index_t i) {
      double sum = 0.0;
      cells.for_each_neighbour(x[i], [&](index_t j, const Vec<D>&, double r) { sum += mass[j] * kernel.value(r); });
      rho[i] = sum;
    });
  };
  const std::size_t pairs = cell_list_pairs<D>(cells, x);
  for (auto _ : state) {
    density();
    benchmark::DoNotOptimize(rho.data());
    benchmark::ClobberMemory();
  }
  set_common_counters(state, x.size(), pairs, pairs * static_cast<std::size_t>(state.iterations()));
  state.counters["rho_mean"] = std::accumulate(rho.begin(), rho.end(), 0.0) / static_cast<double>(rho.size());
}

// ---- nanoflann baseline ----------------------------------------------------------------------
// nanoflann 1.4.3 (Debian 12) API: nanoflann::SearchParams (not SearchParameters, which is
// 1.5+), radiusSearch(query, radius², std::vector<std::pair<IndexType, DistanceType>>&,
// SearchParams) (not ResultItem, 1.5+); for the L2 metrics the radius is the *squared*
// distance, and a point is kept when dist² < radius², matching the cell list's r < radius.
// The tree build is serial in 1.4.3 (concurrent builds arrived in 1.5); queries run in
// parallel here, each thread with its own result vector.

template <int D>
struct PointCloud {
  const std::vector<Vec<D>>* x;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return x->size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return (*x)[i][static_cast<Eigen::Index>(d)];
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

template <int D>
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud<D>>, PointCloud<D>, D>;

// Leaf size 20: of 4, 10 (nanoflann's default), 20, 40, 64, 128 and 256, the fastest for
// build + search on these sets, 2-D and 3-D, about 15 % faster than 10.
constexpr std::size_t kLeafSize = 20;

template <int D>
std::size_t nanoflann_pairs(const KdTree<D>& tree, const std::vector<Vec<D>>& x) {
  const nanoflann::SearchParams params(32, 0.0f, /*sorted=*/false);
  const double r2 = kRadius * kRadius;
  std::size_t total = 0;
  const auto count = static_cast<std::ptrdiff_t>(x.size());
#if defined(_OPENMP)
#pragma omp parallel reduction(+ : total)
#endif
  {
    std::vector<std::pair<std::uint32_t, double>> matches;
    matches.reserve(128);
#if defined(_OPENMP)
#pragma omp for schedule(static)
#endif
    for (std::ptrdiff_t i = 0; i < count; ++i) {
      total += tree.radiusSearch(x[static_cast<index_t>(i)].data(), r2, matches, params);
    }
  }
  return total;
}

template <int D>
void BM_nanoflann_build(benchmark::State& state, long nominal, Order order) {
  const auto& x = particles<D>(nominal, order);
  const PointCloud<D> cloud{&x};
  KdTree<D> tree(D, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
  for (auto _ : state) {
    tree.buildIndex();
    benchmark::ClobberMemory();
  }
  state.counters["N"] = static_cast<double>(x.size());
  state.counters["particles_per_s"] = benchmark::Counter(
      static_cast<double>(x.size()) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Build the index, then a radius search around every particle: the same work as
// BM_cell_list_search. Fails if it does not find exactly the cell list's pairs.
template <int D>
void BM_nanoflann_search(benchmark::State& state, long nominal, Order order, int threads) {
  sphmix::set_threads(threads);
  const auto& x = particles<D>(nominal, order);
  const PointCloud<D> cloud{&x};
  KdTree<D> tree(D, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));  // builds once
  std::size_t pairs = 0;
  std::size_t total = 0;
  for (auto _ : state) {
    tree.buildIndex();
    pairs = nanoflann_pairs<D>(tree, x);
    benchmark::DoNotOptimize(pairs);
    total += pairs;
  }
  set_common_counters(state, x.size(), pairs, total);
  sphmix::CellList<D> cells(kRadius);
  cells.build(x);
  if (cell_list_pairs<D>(cells, x) != pairs)
    state.SkipWithError("nanoflann and the cell list disagree on the pair count");
}

// ---- registration ----------------------------------------------------------------------------

using sphmix_bench::nominal_name;

std::string case_name(const char* what, int dim, long n, Order order, int threads) {
  std::string s = std::string(what) + "/" + std::to_string(dim) + "D/N:" + nominal_name(n) + "/" + order_name(order);
  if (threads > 0) s += "/threads:" + std::to_string(threads);
  return s;
}

// Large cases run a fixed, small number of iterations so that the whole binary stays within a
// few minutes; small ones run for the default (or --benchmark_min_time) time.
void size_run(benchmark::internal::Benchmark* b, long n, int big_iterations) {
  b->UseRealTime()->Unit(benchmark::kMillisecond);
  if (n >= 1000000) {
    b->Iterations(big_iterations);
  } else if (n >= 100000) {
    b->Iterations(3 * big_iterations);
  }
}

template <int D>
void register_dim() {
  constexpr long sizes[] = {1000, 10000, 100000, 1000000};
  constexpr Order orders[] = {Order::shuffled, Order::sorted};
  for (long n : sizes) {
    for (Order o : orders) {
      // The shuffled 10^6 sets take seconds per pass (every query misses the cache): only the
      // search itself is compared there, to keep the whole run to a few minutes.
      const bool search_only = n >= 1000000 && o == Order::shuffled;
      for (int t : {1, 2}) {
        size_run(benchmark::RegisterBenchmark(case_name("BM_cell_list_build", D, n, o, t).c_str(),
                                              BM_cell_list_build<D>, n, o, t),
                 n, 5);
        if (!search_only) {
          size_run(benchmark::RegisterBenchmark(case_name("BM_cell_list_visit", D, n, o, t).c_str(),
                                                BM_cell_list_visit<D>, n, o, t),
                   n, 3);
        }
        size_run(benchmark::RegisterBenchmark(case_name("BM_cell_list_search", D, n, o, t).c_str(),
                                              BM_cell_list_search<D>, n, o, t),
                 n, 3);
        if (!search_only) {
          size_run(benchmark::RegisterBenchmark(case_name("BM_density", D, n, o, t).c_str(), BM_density<D>, n, o, t), n,
                   2);
        }
        size_run(benchmark::RegisterBenchmark(case_name("BM_nanoflann_search", D, n, o, t).c_str(),
                                              BM_nanoflann_search<D>, n, o, t),
                 n, 1);
      }
      size_run(benchmark::RegisterBenchmark(case_name("BM_nanoflann_build", D, n, o, 0).c_str(), BM_nanoflann_build<D>,
                                            n, o),
               n, 2);
    }
  }
}

// The cost of starting and joining one parallel loop: 1 000 iterations of a multiply-add
// (about 0.3 µs of work on one thread), through parallel_for (the thread team) and through
// an OpenMP region with the same static split. The difference per iteration of the benchmark
// is what each of a step's ~40 loops pays on top of its work.
void BM_loop_start_join(benchmark::State& state, bool openmp_region, int threads) {
  sphmix::set_threads(threads);
  std::vector<double> a(1000, 1.0), b(1000, 2.0);
  const auto n = static_cast<sphmix::index_t>(a.size());
  for (auto _ : state) {
    if (openmp_region) {
#if defined(_OPENMP)
#pragma omp parallel for schedule(static)
#endif
      for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i)
        a[static_cast<std::size_t>(i)] += 1e-9 * b[static_cast<std::size_t>(i)];
    } else {
      sphmix::parallel_for(n, [&](sphmix::index_t i) { a[i] += 1e-9 * b[i]; });
    }
    benchmark::ClobberMemory();
  }
  state.counters["threads"] = sphmix::max_threads();
}

}  // namespace

BENCHMARK_CAPTURE(BM_loop_start_join, team/threads:1, false, 1)->UseRealTime();
BENCHMARK_CAPTURE(BM_loop_start_join, team/threads:2, false, 2)->UseRealTime();
BENCHMARK_CAPTURE(BM_loop_start_join, openmp_region/threads:1, true, 1)->UseRealTime();
BENCHMARK_CAPTURE(BM_loop_start_join, openmp_region/threads:2, true, 2)->UseRealTime();

BENCHMARK_TEMPLATE(BM_kernel, sphmix::WendlandC2<2>)->Name("BM_kernel/wendland_c2/2D");
BENCHMARK_TEMPLATE(BM_kernel, sphmix::WendlandC2<3>)->Name("BM_kernel/wendland_c2/3D");
BENCHMARK_TEMPLATE(BM_kernel, sphmix::CubicSpline<2>)->Name("BM_kernel/cubic_spline/2D");
BENCHMARK_TEMPLATE(BM_kernel, sphmix::CubicSpline<3>)->Name("BM_kernel/cubic_spline/3D");

int main(int argc, char** argv) {
  return sphmix_bench::run(argc, argv, "0.1", [] {
    register_dim<2>();
    register_dim<3>();
  });
}
