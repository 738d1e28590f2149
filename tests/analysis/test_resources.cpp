// The memory estimate (analysis/resources.hpp) against what a real mixture allocates: every
// operator new of this executable is counted (bytes live now and the peak since a reset), so
// the comparison covers every container of the mixture and of its stepping policy, whether or
// not the estimate lists it. The allocations are capacities × sizeof; the estimate counts sizes
// × sizeof (what a run makes resident), so the allocated bytes may exceed it by the vectors'
// spare capacity, and the bands below say by how much.
#include <sphmix/analysis/resources.hpp>
#include <sphmix/scenario/oedometer3d.hpp>

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {

std::atomic<long long> g_live{0};
std::atomic<long long> g_peak{0};

// A 16-byte header holds the size, so that unsized deletes know what they free; 16 keeps the
// default new alignment.
constexpr std::size_t kHeader = 16;

void* counted_alloc(std::size_t n, std::size_t align) {
  const std::size_t header = std::max(kHeader, align);
  void* base = align > kHeader ? std::aligned_alloc(align, (n + header + align - 1) / align * align)
                               : std::malloc(n + header);
  if (!base) throw std::bad_alloc();
  char* p = static_cast<char*>(base) + header;
  reinterpret_cast<std::size_t*>(p)[-1] = n;
  const long long live = g_live.fetch_add(static_cast<long long>(n)) + static_cast<long long>(n);
  long long peak = g_peak.load();
  while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {
  }
  return p;
}

void counted_free(void* p, std::size_t align) noexcept {
  if (!p) return;
  const std::size_t header = std::max(kHeader, align);
  g_live.fetch_sub(static_cast<long long>(reinterpret_cast<std::size_t*>(p)[-1]));
  std::free(static_cast<char*>(p) - header);
}

double live_bytes() { return double(g_live.load()); }
void reset_peak() { g_peak.store(g_live.load()); }
double peak_bytes() { return double(g_peak.load()); }

}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n, 0); }
void* operator new[](std::size_t n) { return counted_alloc(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_alloc(n, std::size_t(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_alloc(n, std::size_t(a)); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(n, 0);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(n, 0);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { counted_free(p, 0); }
void operator delete[](void* p) noexcept { counted_free(p, 0); }
void operator delete(void* p, std::size_t) noexcept { counted_free(p, 0); }
void operator delete[](void* p, std::size_t) noexcept { counted_free(p, 0); }
void operator delete(void* p, const std::nothrow_t&) noexcept { counted_free(p, 0); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { counted_free(p, 0); }
void operator delete(void* p, std::align_val_t a) noexcept { counted_free(p, std::size_t(a)); }
void operator delete[](void* p, std::align_val_t a) noexcept { counted_free(p, std::size_t(a)); }
void operator delete(void* p, std::size_t, std::align_val_t a) noexcept { counted_free(p, std::size_t(a)); }
void operator delete[](void* p, std::size_t, std::align_val_t a) noexcept { counted_free(p, std::size_t(a)); }

using namespace sphmix;

// The sizes planned from the geometry alone are those of the built run; targets at the walls
// and the plate see fewer neighbours than the interior's lattice count.
static void check_planned_sizes(const RunSize& actual, const RunSize& planned) {
  CHECK(actual.soil == planned.soil);
  CHECK(actual.water == planned.water);
  CHECK(actual.soil_halo == planned.soil_halo);
  CHECK(actual.water_halo == planned.water_halo);
  CHECK(actual.neighbours <= planned.neighbours);
  CHECK(actual.neighbours >= 0.9 * planned.neighbours);
}

TEST_CASE("lattice neighbours and mirrored halo counts", "[resources]") {
  // 2-D, radius 2.64 spacings (h = 1.2 Δd, support 2h, skin 10 %): the centre, 4 at 1, 4 at √2,
  // 4 at 2, 8 at √5; √8 = 2.83 is beyond.
  CHECK(lattice_neighbours<2>(2.64) == 21);
  CHECK(lattice_neighbours<2>(1.0) == 1);  // strictly within
  CHECK(lattice_neighbours<3>(1.5) == 19);
  // Support 2.4 spacings: rows at 0.5 and 1.5 are imaged, 2.5 is not: two layers per face.
  CHECK(mirrored_box_halo<2>({40, 20}, 2.4) == 44.0 * 24 - 800);
  CHECK(mirrored_box_halo<3>({4, 4, 20}, 2.4) == 8.0 * 8 * 24 - 320);
  CHECK(mirrored_box_halo<2>({1, 1}, 2.4) == 8);  // at most the box's own rows are imaged
}

TEST_CASE("the estimate against the bytes a consolidation mixture allocates", "[resources]") {
  set_threads(1);
  ConsolidationScenario s;
  s.geometry.spacing = 0.25;  // 80 × 40 lattice: 3 200 particles a phase
  const RunSize planned = consolidation_run_size(s);
  const double before = live_bytes();
  double held = 0, peak = 0;
  RunSize actual;
  std::size_t lists = 0, sets = 0;
  {
    ConsolidationMixture m = make_consolidation_mixture(s);
    const double dt = consolidation_time_step(s, m).dt;
    ConsolidationStep step = make_consolidation_step(s, dt);
    reset_peak();
    for (int k = 0; k < 20; ++k) step.step(m, dt);
    held = live_bytes() - before;
    peak = peak_bytes() - before;
    actual = run_size_of(m);
    lists = m.soil_soil.memory_bytes() + m.soil_water.memory_bytes() + m.water_water.memory_bytes() +
            m.water_soil.memory_bytes();
    sets = m.soil.memory_bytes() + m.water.memory_bytes();
  }
  check_planned_sizes(actual, planned);

  const MemoryEstimate e = estimate_memory<ConsolidationMixture>(planned);
  const MemoryEstimate from_actual = estimate_memory<ConsolidationMixture>(actual);
  INFO("estimate " << e.steady() << " B (from the built sizes " << from_actual.steady() << " B), allocated " << held
                   << " B, peak " << peak << " B; pair lists " << lists << " B against " << from_actual.pair_lists
                   << " B, particle sets " << sets << " B against " << from_actual.particles << " B");
  // Pair lists: allocated at their size by the first build, and regrown (with the vectors'
  // growth) only if a later search finds more pairs.
  CHECK(double(lists) >= from_actual.pair_lists);
  CHECK(double(lists) <= 1.1 * from_actual.pair_lists);
  // Particle columns: pushed back one particle at a time, then grown for the halo, so up to
  // twice their size is allocated.
  CHECK(double(sets) >= from_actual.particles);
  CHECK(double(sets) <= 2.0 * from_actual.particles);
  // Everything: the estimate from the built sizes is exceeded only by spare capacity, and the
  // one from the geometry by that and the interior neighbour count at the walls.
  // Measured (g++ 12, release): allocated 1.026 × the estimate, peak during the steps
  // 1.028 × it (the transient the estimate allows for, a checkpoint's buffers, is not in play).
  CHECK(held >= from_actual.steady());
  CHECK(held <= 1.15 * from_actual.steady());
  CHECK(held >= e.steady());
  CHECK(held <= 1.15 * e.steady());
  CHECK(peak <= e.peak());
}

TEST_CASE("the estimate against the bytes a 3-D oedometer mixture allocates", "[resources]") {
  set_threads(1);
  ConsolidationScenario s;
  s.geometry.width = 1.5;  // a 6 × 6 × 12 lattice: 432 particles a phase
  s.geometry.height = 3.0;
  s.geometry.spacing = 0.25;
  using M3 = StandardMixture<3>;
  const double support = double(M3::kernel_type(s.smoothing_length()).support_radius()) / s.geometry.spacing;
  const double search = support * (1 + M3::default_skin_fraction);
  RunSize planned;
  planned.soil = planned.water = 6 * 6 * 12;
  planned.soil_halo = planned.water_halo = mirrored_box_halo<3>({6, 6, 12}, support);  // four sides, base, plate
  planned.neighbours = lattice_neighbours<3>(search);
  planned.search_radius_over_spacing = search;
  const double before = live_bytes();
  double held = 0;
  RunSize actual;
  {
    M3 m = make_saturated_box<3>(s, Vec<3, double>::Zero(), Vec<3, double>(1.5, 1.5, 3.0));
    auto probe = make_paper_step<VelocityVerlet>(make_oedometer3d_boundaries(s, 1.0), s);
    const double dt = probe.time_step(m).dt;
    auto step = make_paper_step<VelocityVerlet>(make_oedometer3d_boundaries(s, dt), s);
    for (int k = 0; k < 5; ++k) step.step(m, dt);
    held = live_bytes() - before;
    actual = run_size_of(m);
  }
  check_planned_sizes(actual, planned);
  const MemoryEstimate e = estimate_memory<M3>(planned);
  INFO("3-D estimate " << e.steady() << " B (" << e.soil_per_particle << " B a soil particle, " << e.water_per_particle
                       << " B a water one), allocated " << held << " B");
  CHECK(held >= 0.95 * e.steady());
  CHECK(held <= 1.15 * e.steady());
}

TEST_CASE("available memory and byte counts for messages", "[resources]") {
  const MemoryAvailable a = available_memory();
  // Linux has MemAvailable, so a finite, positive amount is found, and named.
  CHECK(a.bytes > 0);
  CHECK(std::isfinite(a.bytes));
  CHECK_FALSE(a.source.empty());
  // The peak read after the resident set: the set may grow between the two reads.
  const double resident = resident_bytes();
  CHECK(resident > 0);
  CHECK(peak_resident_bytes() >= resident);
  CHECK(format_bytes(512) == "512 B");
  CHECK(format_bytes(1536) == "1.5 KiB");
  CHECK(format_bytes(3.5 * 1024 * 1024 * 1024) == "3.5 GiB");
  CHECK(format_bytes(std::numeric_limits<double>::infinity()) == "unlimited");
}
