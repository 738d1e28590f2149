// One full two-phase time step of the paper's assembly (every term of section 3, ghost walls,
// the servo-controlled porous contact plate of section 4), in 2-D and 3-D, from 10³ to 10⁶
// particles per phase, on one and two threads; and each term's accumulate on its own.
//
// The 2-D case is the consolidation example's layer (make_consolidation_mixture /
// make_consolidation_step) at the paper's Δd = 0.5 m, h = 1.2 Δd, made wider and deeper
// (width = 2 × depth) to reach N particles per phase. The 3-D case is the same oedometer as a
// cube: five impermeable ghost walls (free slip) and the drained servo plate on top, the same
// materials and terms. See docs/performance.md ("The full two-phase step").
//
// Counters:
//   N                   particles per phase
//   updates_per_s       particle updates per second: (soil + water particles) × steps / s
//   s_per_update        its inverse, seconds per particle per step
//   list_bytes_per_particle  capacity of the four pair lists per particle
//   pairs_per_s         (per-term cases) pair interactions the term visits per second
//   bytes_per_particle  peak resident memory of the set-up and the first steps (VmHWM after
//                       resetting it, less the resident size before), per particle of both phases
//   searches, refreshes neighbour searches / list refreshes during the timed steps
#include "bench_main.hpp"

#include <sphmix/scenario/consolidation_setup.hpp>
#include <sphmix/verification/biot1d.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <tuple>
#include <vector>

namespace {

using sphmix::index_t;

// ---- memory -----------------------------------------------------------------------------------

// Resident set size now, and the peak since the last reset, in bytes (Linux /proc).
long status_kib(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(key);
  while (std::getline(in, line)) {
    if (line.compare(0, n, key) == 0) return std::stol(line.substr(n));
  }
  return -1;
}
double rss_bytes() { return 1024.0 * static_cast<double>(status_kib("VmRSS:")); }
double peak_bytes() { return 1024.0 * static_cast<double>(status_kib("VmHWM:")); }
// Writing 5 to clear_refs resets VmHWM to the current RSS (Linux ≥ 4.0).
void reset_peak() { std::ofstream("/proc/self/clear_refs") << "5"; }
double available_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  long kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit) {
    if (key == "MemAvailable:") return 1024.0 * static_cast<double>(kib);
  }
  return 0;
}

// What a set of `particles` (both phases) needs, from the pair lists: each particle is the
// target of two lists (its own phase and the other), each with the neighbours within
// 2h + skin = 2.64 Δd (h = 1.2 Δd, skin 10 % of 2h): π 2.64² ≈ 21.9 in 2-D, 4/3 π 2.64³ ≈ 77
// in 3-D; plus about 1.5 kB of fields and workspace per particle (measured at 10⁴–10⁵: see
// bytes_per_particle).
template <int D>
double estimated_bytes(double particles) {
  const double reach = 2.64;
  const double per_list = D == 2 ? 3.14159265 * reach * reach : 4.18879 * reach * reach * reach;
  const double pair = sizeof(typename sphmix::PairList<D>::Pair);
  return particles * (2 * per_list * pair + 1500.0);
}

// ---- the 2-D case: the consolidation example's assembly on a bigger layer ------------------

// Particles per phase: (2 n) × n lattice sites at the paper's spacing.
int rows_2d(long nominal) { return static_cast<int>(std::lround(std::sqrt(static_cast<double>(nominal) / 2.0))); }

sphmix::ConsolidationScenario scenario_2d(long nominal) {
  sphmix::ConsolidationScenario s;  // the paper's materials and numerics
  const int rows = rows_2d(nominal);
  s.geometry.height = rows * s.geometry.spacing;
  s.geometry.width = 2.0 * s.geometry.height;
  return s;
}

struct Case2 {
  using Mixture = sphmix::ConsolidationMixture;
  using Step = sphmix::ConsolidationStep;
  Mixture m;
  Step step;
  double dt;
  static sphmix::IntegratorKind scheme() { return scenario_2d(1000).numerics.integrator; }
  explicit Case2(long nominal)
      : m(sphmix::make_consolidation_mixture(scenario_2d(nominal))),
        step(sphmix::make_consolidation_step(scenario_2d(nominal), 1.0)),
        dt(0) {
    const auto s = scenario_2d(nominal);
    dt = sphmix::consolidation_time_step(s, m).dt;
    step = sphmix::make_consolidation_step(s, dt);
  }
};

// The 2-D case with its particles numbered at random (both phases; a fixed seed), as a set
// generated in an arbitrary order or mixed by a flow would be; and that set put back in
// spatial order (SteppingPolicyWith::sort_particles) before its first step.
void shuffle_particles(sphmix::ConsolidationMixture& m) {
  std::mt19937 rng(2026);
  auto order = [&rng](index_t n) {
    std::vector<index_t> o(n);
    std::iota(o.begin(), o.end(), index_t(0));
    std::shuffle(o.begin(), o.end(), rng);
    return o;
  };
  m.reorder(order(m.soil.owned_size()), order(m.water.owned_size()));
}
struct Case2Shuffled : Case2 {
  explicit Case2Shuffled(long nominal) : Case2(nominal) { shuffle_particles(m); }
};
struct Case2Sorted : Case2 {
  explicit Case2Sorted(long nominal) : Case2(nominal) {
    shuffle_particles(m);
    step.sort_particles(m);
  }
};

// ---- the 3-D case: the same oedometer as a cube -------------------------------------------------

using Mixture3 = sphmix::StandardMixture<3>;
using Boundaries3 = sphmix::WallsAndPlates<3>;
using Step3 = sphmix::PaperMixtureStep<Boundaries3>;
using V3 = sphmix::Vec<3, double>;

struct Case3 {
  using Mixture = Mixture3;
  using Step = Step3;
  Mixture m;
  Step step;
  double dt;
  static sphmix::IntegratorKind scheme() { return sphmix::IntegratorKind::midpoint; }  // Step3's tag
  explicit Case3(long nominal) : m(make_mixture(nominal)), step(make_step(nominal, 1.0)), dt(0) {
    dt = step.time_step(m).dt;
    step = make_step(nominal, dt);
  }

  static int side(long nominal) { return static_cast<int>(std::lround(std::cbrt(static_cast<double>(nominal)))); }

  static Mixture make_mixture(long nominal) {
    const sphmix::ConsolidationScenario s;
    sphmix::MixtureParameters<3> p;
    p.soil_grain_density = s.soil.grain_density;
    p.conductivity = s.soil.conductivity;
    p.water_viscosity = s.water.viscosity;
    p.spacing = s.geometry.spacing;
    Mixture m(sphmix::WendlandC2<3>(s.smoothing_length()),
              sphmix::LinearElastic<>::from_lame(s.soil.lambda, s.soil.shear_modulus),
              sphmix::TaitWater<>(s.water.density, s.water.sound_speed), p);
    sphmix::SaturatedBox<3> box;
    box.hi = V3::Constant(side(nominal) * s.geometry.spacing);
    box.spacing = s.geometry.spacing;
    box.porosity = s.soil.porosity;
    box.grain_density = s.soil.grain_density;
    box.water_density = s.water.density;
    sphmix::global_id_t id = 0;
    sphmix::fill_saturated_box(box, m.soil, m.water, id);
    return m;
  }

  static Step make_step(long nominal, double dt) {
    const sphmix::ConsolidationScenario s;
    const double w = side(nominal) * s.geometry.spacing;
    std::vector<sphmix::WallPlane<3>> walls{{V3(0, 0, 0), V3(1, 0, 0)},
                                            {V3(w, 0, 0), V3(-1, 0, 0)},
                                            {V3(0, 0, 0), V3(0, 1, 0)},
                                            {V3(0, w, 0), V3(0, -1, 0)},
                                            {V3(0, 0, 0), V3(0, 0, 1)}};
    sphmix::Plate<3>::Options top;
    top.point = V3(0, 0, w + s.load.plate_gap);
    top.normal = V3(0, 0, -1);
    top.area = w * w;
    top.contact_distance = 0.5 * s.geometry.spacing;
    top.penetration_factor = s.load.penetration_factor;
    top.porous = true;
    top.servo = true;
    top.servo_gain = sphmix::matched_servo_gain(s, dt);  // the same dashpot per unit area
    const double stress = s.load.stress;
    top.target = [stress](double) { return stress; };
    Boundaries3 b(sphmix::GhostBox<3>(walls, {sphmix::Plate<3>(top)}, sphmix::Slip::free));
    sphmix::terms::DensityDiffusion diffusion;
    diffusion.delta = s.numerics.density_diffusion;
    diffusion.form = s.numerics.diffusion_form;
    Step step(std::move(b), sphmix::terms::MassAndPorosity{}, diffusion, sphmix::terms::EffectiveStressRate{},
              sphmix::terms::EffectiveStressDivergence{}, sphmix::terms::SoilArtificialViscosity{},
              sphmix::terms::SoilArtificialStress{}, sphmix::terms::WaterPressureGradient{},
              sphmix::terms::WaterArtificialViscosity{}, sphmix::terms::WaterArtificialPressure{},
              sphmix::terms::WaterViscousStress{}, sphmix::terms::PorePressureCoupling{},
              sphmix::terms::DarcyDrag(s.numerics.drag), sphmix::terms::Gravity{});
    step.cfl = s.numerics.cfl;
    return step;
  }
};

template <class C>
double particles(const C& c) {
  return static_cast<double>(c.m.soil.owned_size() + c.m.water.owned_size());
}

// One set-up per (case, N), kept while the cases of that size run (both thread counts), so
// that the set-up's memory is measured once, on a fresh heap, and the big sets are built once.
template <class C>
struct Cached {
  std::unique_ptr<C> c;
  long nominal = -1;
  double bytes_per_particle = 0;
};

// Frees whichever set-up is cached (at most one at a time: the 10⁶ sets take gigabytes).
void (*release_cached)() = nullptr;

template <class C>
C* setup(benchmark::State& state, long nominal, double& bytes_per_particle) {
  static Cached<C> cache;
  if (cache.nominal != nominal) {
    // A set that cannot fit is reported, not attempted (a 3-D set of 10⁶ per phase needs
    // about 18 GB with 48-byte pairs): the estimate and what the machine has are in the error
    // message. 90 %: the estimate's 1.5 kB of fields per particle is already generous.
    constexpr int D = C::Mixture::dim;
    const double need = estimated_bytes<D>(2.0 * static_cast<double>(nominal));
    const double have = available_bytes();
    if (need > 0.9 * have) {
      char msg[200];
      std::snprintf(msg, sizeof msg, "needs about %.1f GB (%.0f bytes per particle), %.1f GB available", need * 1e-9,
                    need / (2.0 * static_cast<double>(nominal)), have * 1e-9);
      state.SkipWithError(msg);
      return nullptr;
    }
    if (release_cached) release_cached();
    release_cached = [] {
      cache.c.reset();
      cache.nominal = -1;
    };
    const double before = rss_bytes();
    reset_peak();
    cache.c = std::make_unique<C>(nominal);
    // Two steps: lists searched, halos and the contact rows in place, every workspace grown.
    cache.c->step.step(cache.c->m, cache.c->dt);
    cache.c->step.step(cache.c->m, cache.c->dt);
    cache.bytes_per_particle = (peak_bytes() - before) / particles(*cache.c);
    cache.nominal = nominal;
  }
  bytes_per_particle = cache.bytes_per_particle;
  return cache.c.get();
}

template <class C>
void set_size_counters(benchmark::State& state, const C& c, double bytes) {
  state.counters["N"] = static_cast<double>(c.m.soil.owned_size());
  state.counters["bytes_per_particle"] = bytes;
  const auto& m = c.m;
  const double lists = static_cast<double>(m.soil_soil.memory_bytes() + m.water_water.memory_bytes() +
                                           m.soil_water.memory_bytes() + m.water_soil.memory_bytes());
  state.counters["list_bytes_per_particle"] = lists / particles(c);
}

// ---- one full step -------------------------------------------------------------------------

template <class C>
void BM_step(benchmark::State& state, long nominal, int threads, sphmix::IntegratorKind kind) {
  sphmix::set_threads(threads);
  double bytes = 0;
  C* cp = setup<C>(state, nominal, bytes);
  if (!cp) return;
  C& c = *cp;
  // The case is shared between benchmarks: the scheme is set for this one and put back.
  const sphmix::IntegratorKind saved = c.step.integrator;
  c.step.integrator = kind;
  c.step.invalidate();
  struct Restore {
    C& c;
    sphmix::IntegratorKind saved;
    ~Restore() {
      c.step.integrator = saved;
      c.step.invalidate();
    }
  } restore{c, saved};
  // One untimed step first: after invalidate() velocity Verlet evaluates the rates at the
  // start of its next step as well (they carry from step to step otherwise), so timing from
  // here counted one evaluation too many in the first iteration (4 evaluations for 3 steps at
  // 10⁶, where only 3 iterations run). Every timed step is a steady one.
  c.step.step(c.m, c.dt);
  const index_t searches = c.m.soil_search.searches + c.m.water_search.searches;
  const index_t refreshes = c.m.soil_search.refreshes + c.m.water_search.refreshes;
  double updates = 0;
  for (auto _ : state) {
    updates += particles(c);  // before the step: water leaving through the plate is still counted
    c.step.step(c.m, c.dt);
  }
  set_size_counters(state, c, bytes);
  state.counters["updates_per_s"] = benchmark::Counter(updates, benchmark::Counter::kIsRate);
  state.counters["s_per_update"] =
      benchmark::Counter(updates, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["searches"] = static_cast<double>(c.m.soil_search.searches + c.m.water_search.searches - searches);
  state.counters["refreshes"] = static_cast<double>(c.m.soil_search.refreshes + c.m.water_search.refreshes - refreshes);
}

// ---- the pieces of one evaluation ------------------------------------------------------------

// Pairs a term (or a stage) visits per call: how many passes over which lists.
template <class M>
struct ListSizes {
  double ss, ww, sw, ws;
  explicit ListSizes(const M& m)
      : ss(static_cast<double>(m.soil_soil.size())),
        ww(static_cast<double>(m.water_water.size())),
        sw(static_cast<double>(m.soil_water.size())),
        ws(static_cast<double>(m.water_soil.size())) {}
};

// True when some soil particle carries a tensile principal stress: only then does the
// artificial stress visit its pairs.
template <class M>
bool any_tension(const M& m) {
  constexpr int D = M::dim;
  const auto& s = m.soil.template get<sphmix::field::EffectiveStress>();
  for (const auto& si : s) {
    const sphmix::Mat<D, double> a = si.template topLeftCorner<D, D>();
    if (sphmix::positive_part(a).cwiseAbs().maxCoeff() > 0) return true;
  }
  return false;
}

template <class Term, class M>
double term_pairs(const M& m) {
  namespace t = sphmix::terms;
  const ListSizes<M> n(m);
  if constexpr (std::is_same_v<Term, t::DensityDiffusion>) return 2 * n.ww;  // gradients, then fluxes (Antuono)
  if constexpr (std::is_same_v<Term, t::EffectiveStressDivergence>) return n.ss;
  if constexpr (std::is_same_v<Term, t::SoilArtificialViscosity>) return n.ss;
  if constexpr (std::is_same_v<Term, t::SoilArtificialStress>) return any_tension(m) ? n.ss : 0.0;
  if constexpr (std::is_same_v<Term, t::WaterPressureGradient>) return n.ww;
  if constexpr (std::is_same_v<Term, t::WaterArtificialViscosity>) return n.ww;
  if constexpr (std::is_same_v<Term, t::WaterArtificialPressure>) return n.ww;
  if constexpr (std::is_same_v<Term, t::WaterViscousStress>) return 2 * n.ww;           // velocity gradient, divergence
  if constexpr (std::is_same_v<Term, t::PorePressureCoupling>) return 2 * n.sw + n.ws;  // p̄, soil side, water side
  if constexpr (std::is_same_v<Term, t::DarcyDrag>) return 2 * n.sw + 2 * n.ws;         // kernel sums, coefficients
  return 0.0;                                                                           // particle loops only
}

void set_rate_counters(benchmark::State& state, double particles_per_call, double pairs_per_call) {
  const double it = static_cast<double>(state.iterations());
  state.counters["updates_per_s"] = benchmark::Counter(particles_per_call * it, benchmark::Counter::kIsRate);
  if (pairs_per_call > 0) {
    state.counters["pairs_per_s"] = benchmark::Counter(pairs_per_call * it, benchmark::Counter::kIsRate);
    state.counters["pairs_per_call"] = pairs_per_call;
  }
}

// One term's accumulate, at the state of a full evaluation (halo, lists, kinematics in place).
template <class C, class Term>
void BM_term(benchmark::State& state, long nominal, int threads) {
  sphmix::set_threads(threads);
  double bytes = 0;
  C* cp = setup<C>(state, nominal, bytes);
  if (!cp) return;
  C& c = *cp;
  c.step.evaluate(c.m);
  const Term& term = c.step.template term<Term>();
  for (auto _ : state) {
    term.accumulate(c.m);
    benchmark::ClobberMemory();
  }
  set_size_counters(state, c, bytes);
  set_rate_counters(state, particles(c), term_pairs<Term>(c.m));
  c.m.clear_rates();
}

// The stages of an evaluation that are not terms.
enum class Stage { evaluate, lists_refresh, lists_build, kinematics, porosity };

template <class C>
void BM_stage(benchmark::State& state, long nominal, int threads, Stage stage) {
  sphmix::set_threads(threads);
  double bytes = 0;
  C* cp = setup<C>(state, nominal, bytes);
  if (!cp) return;
  C& c = *cp;
  auto& m = c.m;
  c.step.evaluate(m);
  const auto& xs = m.soil.template get<sphmix::field::Position>();
  const auto& xw = m.water.template get<sphmix::field::Position>();
  const ListSizes<typename C::Mixture> n(m);
  double pairs = 0;
  for (auto _ : state) {
    switch (stage) {
      case Stage::evaluate:
        c.step.evaluate(m);
        break;
      case Stage::lists_refresh:
        m.soil_soil.refresh(m.kernel, xs, xs);
        m.water_soil.refresh(m.kernel, xw, xs);
        m.water_water.refresh(m.kernel, xw, xw);
        m.soil_water.refresh(m.kernel, xs, xw);
        pairs = n.ss + n.ww + n.sw + n.ws;
        break;
      case Stage::lists_build:
        m.soil_cells.build(xs);
        m.soil_soil.build(m.kernel, m.soil_cells, xs, m.soil.owned_size());
        m.water_soil.build(m.kernel, m.soil_cells, xw, m.water.owned_size());
        m.water_cells.build(xw);
        m.water_water.build(m.kernel, m.water_cells, xw, m.water.owned_size());
        m.soil_water.build(m.kernel, m.water_cells, xs, m.soil.owned_size());
        pairs = n.ss + n.ww + n.sw + n.ws;
        break;
      case Stage::kinematics:
        m.update_kinematics();
        pairs = n.ss + n.ww;
        break;
      case Stage::porosity:
        m.update_water_porosity();
        pairs = n.ws;
        break;
    }
    benchmark::ClobberMemory();
  }
  set_size_counters(state, c, bytes);
  set_rate_counters(state, particles(c), pairs);
}

// ---- registration ----------------------------------------------------------------------------

using sphmix_bench::nominal_name;

std::string case_name(const std::string& what, int dim, long n, int threads) {
  return what + "/" + std::to_string(dim) + "D/N:" + nominal_name(n) + "/threads:" + std::to_string(threads);
}

// Big sets run a fixed, small number of iterations (one 3-D step at 10⁶ takes tens of seconds).
void size_run(benchmark::internal::Benchmark* b, int dim, long n) {
  b->UseRealTime()->Unit(benchmark::kMillisecond);
  if (n >= 1000000) {
    b->Iterations(dim == 3 ? 1 : 3);
  } else if (n >= 100000) {
    b->Iterations(dim == 3 ? 3 : 10);
  }
}

template <class C, class Term>
void register_term(int dim, long n, int t) {
  std::string name = std::string("BM_term/") + Term::name;
  std::replace(name.begin(), name.end(), ' ', '_');
  size_run(benchmark::RegisterBenchmark(case_name(name, dim, n, t).c_str(), BM_term<C, Term>, n, t), dim, n);
}

template <class C, class Integrator, class... Terms>
void register_terms(int dim, long n, int t, sphmix::SteppingPolicyWith<Integrator, Terms...>*) {
  // The first pack element is the boundary type; the rest are the terms.
  [&]<class B, class... Ts>(std::tuple<B, Ts...>*) {
    (register_term<C, Ts>(dim, n, t), ...);
  }(static_cast<std::tuple<Terms...>*>(nullptr));
}

template <class C>
void register_dim(int dim) {
  constexpr long sizes[] = {1000, 10000, 100000, 1000000};
  const std::pair<Stage, const char*> stages[] = {{Stage::evaluate, "BM_evaluate"},
                                                  {Stage::lists_refresh, "BM_stage/lists_refresh"},
                                                  {Stage::lists_build, "BM_stage/lists_build"},
                                                  {Stage::kinematics, "BM_stage/kinematics"},
                                                  {Stage::porosity, "BM_stage/water_porosity"}};
  for (long n : sizes) {
    for (int t : {1, 2}) {
      // The case's own scheme (2-D: the consolidation example's velocity Verlet, one rate
      // evaluation per step; 3-D: the midpoint scheme, two), and in 2-D the midpoint as well.
      const sphmix::IntegratorKind own = C::scheme();
      size_run(benchmark::RegisterBenchmark(case_name("BM_step", dim, n, t).c_str(), BM_step<C>, n, t, own), dim, n);
      if (own != sphmix::IntegratorKind::midpoint)
        size_run(benchmark::RegisterBenchmark(case_name("BM_step_midpoint", dim, n, t).c_str(), BM_step<C>, n, t,
                                              sphmix::IntegratorKind::midpoint),
                 dim, n);
    }
    // The pieces: at 10⁶ only the step itself (the pieces scale like 10⁵).
    if (n >= 1000000) continue;
    for (int t : {1, 2}) {
      for (const auto& [stage, name] : stages) {
        size_run(benchmark::RegisterBenchmark(case_name(name, dim, n, t).c_str(), BM_stage<C>, n, t, stage), dim, n);
      }
      register_terms<C>(dim, n, t, static_cast<typename C::Step*>(nullptr));
    }
  }
}

}  // namespace

// Spatial order: the shuffled and the re-sorted 2-D sets (10³, the smoke test's size, to 10⁵).
void register_order() {
  for (long n : {1000L, 10000L, 100000L}) {
    for (int t : {1, 2}) {
      size_run(benchmark::RegisterBenchmark(case_name("BM_step_shuffled", 2, n, t).c_str(), BM_step<Case2Shuffled>, n,
                                            t, Case2::scheme()),
               2, n);
      size_run(benchmark::RegisterBenchmark(case_name("BM_step_sorted", 2, n, t).c_str(), BM_step<Case2Sorted>, n, t,
                                            Case2::scheme()),
               2, n);
    }
  }
}

// The consolidation example's Biot reference for one history row, at the end of a record of N
// samples of the plate stress (one a step: the paper case's Δt, a lagging 15 kPa with servo
// noise): `direct` sums every sample (Biot1D::response(load, t)), `cached` only those after the
// last complete block of the ResponseCache, whose blocks the first call reduced (each later
// block is reduced once, on the row after it completes: 1/64 of a block's cost per sample).
// At the paper's k = 0.01 m/s and at k = 1e-6 m/s (`k:1e-6`), where c_v t/H² is some 1e-6 and
// the modal sums need about 10⁴ modes (the cached one takes the short-time form instead).
void BM_reference_row(benchmark::State& state, long samples, bool cached, double conductivity) {
  namespace v = sphmix::verification;
  const double dt = 8.572e-4;
  const v::Biot1D biot(10.0, 2.233e7, 1000.0 * 97.5 * 97.5, 0.33, conductivity, 1000.0 * 9.81);
  v::LoadHistory load;
  load.reserve(static_cast<std::size_t>(samples));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> noise(-50.0, 50.0);
  load.add(0.0, 0.0);
  for (long k = 1; k < samples; ++k) {
    const double t = static_cast<double>(k) * dt;
    load.add(t, 15e3 * (1.0 - std::exp(-t / 0.5)) + noise(rng));
  }
  const double t = static_cast<double>(samples - 1) * dt;
  v::Biot1D::ResponseCache cache;
  if (cached) benchmark::DoNotOptimize(biot.response(load, t, cache));
  for (auto _ : state) {
    const v::Biot1D::TopResponse r = cached ? biot.response(load, t, cache) : biot.response(load, t);
    benchmark::DoNotOptimize(r);
  }
  state.counters["samples"] = static_cast<double>(samples);
}

void register_reference() {
  for (const double k : {0.01, 1e-6}) {
    for (long n : {1000L, 10000L, 100000L}) {
      for (bool cached : {false, true}) {
        const std::string name = std::string("BM_reference_row/") + (cached ? "cached" : "direct") +
                                 (k < 0.01 ? "/k:1e-6" : "") + "/samples:1e" +
                                 std::to_string(static_cast<int>(std::lround(std::log10(n))));
        benchmark::RegisterBenchmark(name.c_str(), BM_reference_row, n, cached, k)->Unit(benchmark::kMicrosecond);
      }
    }
  }
}

int main(int argc, char** argv) {
  return sphmix_bench::run(argc, argv, "0.2", [] {
    register_dim<Case2>(2);
    register_order();
    register_dim<Case3>(3);
    register_reference();
  });
}
