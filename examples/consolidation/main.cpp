// The paper's 2-D consolidation case, assembled from sphmix parts:
//   scenario → particles → stepping policy → time loop → profiles, history, VTU, figures,
// with every pore-pressure profile compared against the 1-D Biot solution for the fluid
// stiffness actually used, superposed over the plate stress actually applied.
//
// Exit codes: 0 success; 2 bad input (scenario, command line or restart checkpoint); 3 the run
// failed (blew up: the last good state is written as last_good.ckpt and last_good_*.vtu; or a
// --check bound was exceeded); 4 interrupted by SIGINT or SIGTERM after finishing the current
// step and writing checkpoint.ckpt, from which --restart continues.
//
// Reliability (docs/reliability.md): every step is checked for non-finite fields, particles
// outside the domain and a collapsing stable time step; checkpoints (every
// output.checkpoint_interval or --checkpoint-interval simulated seconds, and on a signal) hold
// the whole state of the run, so that a restarted run writes bit for bit the files an
// uninterrupted one does.
#include <sphmix/analysis/energy.hpp>
#include <sphmix/analysis/probes.hpp>
#include <sphmix/analysis/resources.hpp>
#include <sphmix/io/checkpoint.hpp>
#include <sphmix/io/csv.hpp>
#include <sphmix/io/vtu.hpp>
#include <sphmix/scenario/consolidation_setup.hpp>
#include <sphmix/setup/geostatic.hpp>
#include <sphmix/step/health.hpp>
#include <sphmix/step/watch.hpp>
#include <sphmix/verification/biot1d.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace sphmix;

namespace {

// Number validators that say which mistake was made: not a number at all, or a number out of
// range (CLI11's PositiveNumber prints the whole range of double on failure, and a range check
// alone called "abc" out of range).
CLI::Validator number_in(const char* name, const char* range, bool (*ok)(double), bool integer = false) {
  return CLI::Validator(
      [range, ok, integer](std::string& text) -> std::string {
        double v = 0;
        std::istringstream in(text);
        if (!(in >> v) || !(in >> std::ws).eof())
          return "'" + text + "' is not " + (integer ? "a whole number" : "a number");
        if (integer && v != std::floor(v)) return "'" + text + "' is not a whole number";
        if (!std::isfinite(v) || !ok(v)) return "'" + text + "' is outside the allowed range " + range;
        return {};
      },
      name);
}
const CLI::Validator positive = number_in("POSITIVE", "(0, inf)", [](double v) { return v > 0; });
const CLI::Validator non_negative = number_in("NON-NEGATIVE", "[0, inf)", [](double v) { return v >= 0; });
const CLI::Validator non_negative_integer =
    number_in("NON-NEGATIVE INTEGER", "[0, inf)", [](double v) { return v >= 0 && v <= 1e9; }, true);

constexpr int kBadInput = 2;
constexpr int kRunFailed = 3;
constexpr int kInterrupted = 4;

struct Options {
  std::string scenario;
  std::string output;
  double spacing = 0;
  double end_time = 0;
  int threads = -1;
  bool plots = true;
  bool vtu = true;
  bool quiet = false;
  double check_pressure = 0;        // fail (exit 3) if max |p − p_ref|/σ for t ≥ 0.5 s exceeds this
  double checkpoint_interval = -1;  // < 0: output.checkpoint_interval
  std::string restart;
  long raise_signal_at_step = 0;  // test hook: raise SIGTERM after this step
  long poison_at_step = 0;        // test hook: make a water density NaN after this step
};

// The first SIGINT/SIGTERM sets the flag; the loop finishes its step, checkpoints and exits.
// A second one while that happens terminates at once (the default action).
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal flag must be async-signal-safe");

extern "C" void on_signal(int sig) {
  if (g_signal.exchange(sig) != 0) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// What the time loop carries from step to step besides the mixture and the plate.
struct LoopState {
  long steps = 0;
  std::uint64_t next_profile = 0;
  double next_vtu = 0;
  double next_history = 0;
  double rise_time = -1;  // first time the plate stress is within 1 % of the target and stays
  double worst_late = 0;  // max |p − p_ref|/σ for t ≥ 0.5 s, and when
  double worst_late_time = 0;
  std::vector<double> worst_by_time;  // (t, worst) pairs, flattened
  std::uint64_t vtu_count = 0;
  double wall = 0;  // wall-clock seconds of earlier runs of this simulation (before a restart)
  RunWatch::State watch;  // what the run watch has seen (step/watch.hpp)
  double initial_energy = 0;
};

// Wall-clock seconds since the first call.
double wall_seconds() {
  static const auto start = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string time_tag(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%09.4f", t);
  return buf;
}

// Excess pore pressure: the pressure above the hydrostatic one of the geostatic rest state the
// layer starts from (setup/geostatic.hpp, Tait water), below the water table at the drained
// plate, the layer's top less the settlement; zero when gravity is off.
double hydrostatic(const ConsolidationScenario& s, double water_table, double y) {
  return tait_hydrostatic_pressure(TaitWater<double>(s.water.density, s.water.sound_speed), s.numerics.gravity,
                                   water_table - y);
}

void write_field_csv(const fs::path& path, const ConsolidationMixture& m, const ConsolidationScenario& s,
                     double water_table) {
  CsvWriter csv(path, {"x_m", "y_m", "p_excess_pa"});
  const auto& x = m.water.get<field::Position>();
  const auto& p = m.water.get<field::Pressure>();
  for (index_t a = 0; a < m.water.owned_size(); ++a)
    csv.add_row({x[a][0], x[a][1], p[a] - hydrostatic(s, water_table, x[a][1])});
  csv.write();
}

// gnuplot script for the figures; run when gnuplot is on the PATH.
void write_plots(const fs::path& dir, const ConsolidationScenario& s) {
  std::ostringstream g;
  g << "set datafile separator ','\nset terminal pngcairo size 1000,700 font ',11'\n"
    << "set output 'profiles.png'\nset title 'Excess pore pressure on the centreline: SPH (points) vs Biot (lines)'\n"
    << "set xlabel 'excess pore pressure [kPa]'\nset ylabel 'depth [m]'\nset yrange [*:*] reverse\nset key outside\n"
    << "plot ";
  for (std::size_t k = 0; k < s.output.profile_times.size(); ++k) {
    const double t = s.output.profile_times[k];
    if (t > s.numerics.end_time + 1e-12) continue;
    if (k) g << ", ";
    g << "'profiles.csv' using ($1==" << t << " ? $3/1e3 : 1/0):2 with points pt 7 lc " << k + 1 << " title 't = " << t
      << " s', '' using ($1==" << t << " ? $4/1e3 : 1/0):2 with lines lc " << k + 1 << " notitle";
  }
  g << "\nunset yrange\nset yrange [*:*] noreverse\n"
    << "set output 'history.png'\nunset title\nset multiplot layout 3,1 title 'Plate stress, settlement and outflow'\n"
    << "set key inside\nset xlabel 'time [s]'\n"
    << "set ylabel 'stress [kPa]'\nplot 'history.csv' using 1:($2/1e3) with lines title 'plate (measured)', '' using "
       "1:($6/1e3) with lines title 'target'\n"
    << "set ylabel 'settlement [mm]'\nplot 'history.csv' using 1:($3*1e3) with lines title 'SPH', '' using 1:($7*1e3) "
       "with lines title 'Biot (applied load)'\n"
    << "set ylabel 'volume [m^2 per m]'\nplot 'history.csv' using 1:4 with lines title 'outflow', '' using 1:($3*"
    << s.geometry.width << ") with lines title 'settlement x width', '' using 1:9 with lines title 'outflow, Biot'\n"
    << "unset multiplot\n"
    << "set size ratio -1\nset palette rgbformulae 33,13,10\nunset key\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n";
  for (double t : s.output.profile_times) {
    if (t > s.numerics.end_time + 1e-12) continue;
    g << "set output 'field_" << time_tag(t) << ".png'\nset title 'Excess pore pressure [Pa] at t = " << t
      << " s'\nplot 'field_" << time_tag(t) << ".csv' using 1:2:3 skip 1 with points pt 5 ps 1.2 palette\n";
  }
  write_file_atomically(dir / "plots.gp", g.str());
}

// The scenario's fingerprint for checkpoints: every key that can change the results.
std::uint64_t scenario_hash(const ConsolidationScenario& s) { return fnv1a64(results_fingerprint_text(s)); }

int run(const Options& opt) {
  // ---- scenario --------------------------------------------------------------------------
  ConsolidationScenario s = opt.scenario.empty() ? ConsolidationScenario{} : read_consolidation_scenario(opt.scenario);
  // Command-line overrides, remembered by key for messages about the values they set.
  std::vector<std::pair<std::string, std::string>> overrides;  // (key, "--option value")
  auto override_text = [](const char* option, double v) {
    return std::string(option) + " " + detail::scenario::format_number(v);
  };
  if (!opt.output.empty()) {
    s.output.directory = opt.output;
    overrides.emplace_back("output.directory", "--output " + opt.output);
  }
  if (opt.spacing > 0) {
    s.geometry.spacing = opt.spacing;
    overrides.emplace_back("geometry.spacing", override_text("--spacing", opt.spacing));
  }
  if (opt.end_time > 0) {
    s.numerics.end_time = opt.end_time;
    overrides.emplace_back("numerics.end_time", override_text("--end-time", opt.end_time));
  }
  if (opt.threads >= 0) {
    s.numerics.threads = opt.threads;
    overrides.emplace_back("numerics.threads", "--threads " + std::to_string(opt.threads));
  }
  if (opt.checkpoint_interval >= 0) s.output.checkpoint_interval = opt.checkpoint_interval;
  // Keep only the output times the shortened run reaches.
  std::vector<double> times;
  for (double t : s.output.profile_times)
    if (t <= s.numerics.end_time + 1e-12) times.push_back(t);
  s.output.profile_times = times;
  // Checks after the overrides, and against the stability limit: point into the file where it
  // sets the key.
  auto where_set = [&](std::string_view key) {
    std::string where =
        opt.scenario.empty() ? std::string("built-in scenario") : scenario_key_location(opt.scenario, key);
    for (const auto& [k, text] : overrides)
      if (k == key) where = "command line (" + text + ")";
    return where;
  };
  auto located = [&](const ScenarioError& e) {
    // The overrides that change results are listed too: a limit may bind because of them.
    std::string also;
    for (const auto& [key, text] : overrides) {
      if (std::find(result_neutral_keys.begin(), result_neutral_keys.end(), key) != result_neutral_keys.end()) continue;
      also += (also.empty() ? " (command-line overrides: " : ", ") + text;
    }
    return ScenarioError(where_set(e.key()) + ": " + e.what() + (also.empty() ? "" : also + ")"), e.key());
  };
  try {
    validate(s);
  } catch (const ScenarioError& e) {
    throw located(e);
  }
  // More threads than the cores this process may use only make every loop wait at its join for
  // a descheduled thread, and a mistyped count (100000 for 10) would exhaust the machine's
  // threads: the count is capped at the cores, with a warning that says where it was set.
  // (A scenario written for a bigger machine still runs here, hence a warning, not a refusal.)
  if (const int cores = available_cores(); s.numerics.threads > cores) {
    std::fprintf(stderr,
                 "consolidation: warning: %s: numerics.threads = %d is above the %d core(s) this process may use "
                 "(allowed range [0, %d], 0 = automatic): using %d\n",
                 where_set("numerics.threads").c_str(), s.numerics.threads, cores, cores, cores);
    s.numerics.threads = cores;
  }
  // The memory the run will need, from the particle counts the geometry and spacing give,
  // before anything is built or written: a run that cannot fit is a bad input (exit 2), not a
  // machine that pages for minutes and then kills the run. The estimate (analysis/resources.hpp)
  // counts the containers the run keeps, the last good state this loop copies every step and a
  // checkpoint's buffers; a quarter of it is kept spare for what it leaves out (output rows, the
  // plate's history, heap blocks the allocator keeps: the measured 2-D runs without checkpoints
  // peaked 4-5 % above its between-steps figure, docs/performance.md, "Memory") and because the
  // kernel's MemAvailable is itself an estimate that other processes draw on.
  RunSize run_size = consolidation_run_size(s);
  run_size.threads = s.numerics.threads > 0 ? s.numerics.threads : available_cores();
  run_size.last_good_copy = true;
  const MemoryEstimate memory = estimate_memory<ConsolidationMixture>(run_size);
  const MemoryAvailable available = available_memory();
  const double resident_before = resident_bytes();  // code, libraries, scenario: not in the estimate
  constexpr double kMemorySpare = 1.25;
  if (kMemorySpare * memory.peak() > available.bytes) {
    using detail::scenario::format_number;
    // Memory grows as 1/spacing^2 (both counts), so this spacing would just fit.
    const double fits = s.geometry.spacing * std::sqrt(kMemorySpare * memory.peak() / available.bytes);
    std::ostringstream msg;
    msg << "geometry.spacing = " << format_number(s.geometry.spacing) << " needs an estimated "
        << format_bytes(memory.peak()) << " (" << format_number(std::round(memory.peak())) << " bytes) of memory for "
        << format_number(run_size.soil) << " soil + " << format_number(run_size.water) << " water particles and "
        << format_number(run_size.soil_halo) << " + " << format_number(run_size.water_halo) << " ghosts ("
        << format_number(std::round(memory.soil_per_particle)) << " and "
        << format_number(std::round(memory.water_per_particle)) << " bytes a particle, "
        << format_number(run_size.neighbours) << " neighbours), but " << format_bytes(available.bytes) << " ("
        << format_number(std::round(available.bytes)) << " bytes) is available (" << available.source
        << "; the estimate must fit with a quarter spare): allowed range on this machine [" << format_number(fits)
        << ", inf)";
    throw located(ScenarioError(msg.str(), "geometry.spacing"));
  }
  // The output directory, before anything runs: one that cannot be created or written is a bad
  // input (exit 2), not a failure after the set-up.
  const fs::path out = s.output.directory;
  try {
    fs::create_directories(out);
    write_file_atomically(out / "scenario.toml", to_toml(s));
  } catch (const std::exception& e) {
    throw located(ScenarioError("output directory '" + out.string() + "' cannot be used: " + e.what(),
                                "output.directory"));
  }
  // ---- particles and stepping policy ----------------------------------------------------
  ConsolidationMixture m = make_consolidation_mixture(s);
  // numerics.threads = 0: at most as many threads as the problem size repays (two at the paper's
  // 1 600 particles on a 2-core machine; see threads_for), and each loop on the count the thread
  // team measures to be fastest now (parallel/governor.hpp: fewer when other processes take the
  // cores); a count given explicitly is used as it is.
  if (s.numerics.threads > 0) {
    set_threads(s.numerics.threads);
  } else {
    set_adaptive_threads(threads_for(m.soil.owned_size() + m.water.owned_size()));
  }
  // The time step: adaptive from the coupled wave speed (and viscosity, drag), or the fixed
  // one requested, which must not exceed the stability limit.
  TimeStepChoice limit;
  try {
    limit = consolidation_time_step(s, m);
  } catch (const ScenarioError& e) {
    throw located(e);
  }
  // Whole steps that end on numerics.end_time: the limit's step, shortened by less than one part
  // in the number of steps. A last step cut short instead made the plate's stress jump on that
  // step alone (+2.2 % of the load at 0.44 of a step, docs/validation.md): the contact removes
  // the penetration left from the step before within the step it is given (stiffness 2/Δt²).
  const double dt = [&] {
    const double n = std::ceil(s.numerics.end_time / limit.dt * (1.0 - 1e-12));
    return s.numerics.end_time / std::max(1.0, n);
  }();
  // Below 10 k_leak (DarcyDrag::leak_conductivity, the conductivity the pairwise implicit
  // update alone would leak at the drained plate) the drag is stiff over a step; it locks the
  // local kicks there, but the pore pressure near the plate is known to come out low by more
  // than the validated bounds, so the run says so (figures of the sweep, docs/validation.md).
  const DrainedGhostsPick ghosts = pick_drained_ghosts(s, dt);
  if (s.numerics.drag == terms::DragIntegration::implicit) {
    const double leak = terms::DarcyDrag::leak_conductivity(s.soil.porosity, s.water.density, s.soil.grain_density,
                                                            9.81, dt);
    if (s.soil.conductivity < 10.0 * leak) {
      const bool total = ghosts.ghosts == DrainedGhosts::total_stress;
      std::fprintf(stderr,
                   "consolidation: warning: %s: soil.conductivity = %.3g m/s is below 10 times the %.3g m/s the "
                   "pairwise implicit drag would leak at the drained plate with dt = %.3g s: the pore pressure within "
                   "a few metres of the plate is known to come out too low, by up to %s of the load at "
                   "k <= 1e-4 m/s and dd = H/20 with the %s stress continued at the plate (%s)%s "
                   "(docs/validation.md, \"Low permeability\")\n",
                   where_set("soil.conductivity").c_str(), s.soil.conductivity, leak, dt, total ? "11-13 %" : "16-39 %",
                   total ? "total" : "effective", ghosts.why.c_str(),
                   total ? ", less at a finer spacing"
                         : "; numerics.drained_ghosts = \"total\" brings that to 11-13 %");
    }
  }
  ConsolidationStep step = make_consolidation_step(s, dt);
  Plate<2>& plate = consolidation_plate(step);

  const double kf = s.water_bulk_modulus();
  const verification::Biot1D biot(s.geometry.height, s.constrained_modulus(), kf, s.soil.porosity, s.soil.conductivity,
                                  s.water.density * 9.81);
  // Where Biot's drained layer stays thinner than a spacing, a particle row carries its cell's
  // mean: the top row then lies p₀·2√(c_v t/π)/Δd below Biot's pressure at its centre however
  // exact the drainage, and a pointwise comparison there says more about Δd than about the run.
  {
    const double t_end = s.numerics.end_time;
    const double layer = 2.0 * std::sqrt(biot.consolidation_coefficient() * t_end);
    if (layer < s.geometry.spacing) {
      const double share = biot.loading_efficiency() * 2.0 *
                           std::sqrt(biot.consolidation_coefficient() * t_end / std::numbers::pi) / s.geometry.spacing;
      std::fprintf(stderr,
                   "consolidation: note: Biot's drained layer at t = %.3g s, 2 sqrt(c_v t) = %.3g m, is thinner than "
                   "the spacing %.3g m: the top particle row carries its cell's mean pressure, %.2f %% of the load "
                   "below Biot's at the row's centre even with exact drainage, so the pressure error near the plate "
                   "cannot fall below about that at this spacing (docs/validation.md, \"Low permeability\")\n",
                   t_end, layer, s.geometry.spacing, 100.0 * share);
    }
  }
  verification::LoadHistory load;
  // The history rows' Biot reference, folded forward row by row (O(steps) over a run, not
  // O(steps²)); it starts afresh by itself after a restart or a rollback of `load`.
  verification::Biot1D::ResponseCache biot_cache;
  load.add(0.0, 0.0);

  // ---- outputs ---------------------------------------------------------------------------
  CsvWriter profiles(out / "profiles.csv",
                     {"time_s", "depth_m", "p_excess_pa", "p_reference_pa", "p_terzaghi_pa", "plate_stress_pa"});
  CsvWriter history(out / "history.csv", {"time_s", "plate_stress_pa", "settlement_m", "outflow_m2", "dt_s",
                                          "target_stress_pa", "settlement_reference_m", "pore_volume_change_m2",
                                          "outflow_reference_m2", "stored_energy_gain_j_per_m"});
  PvdSeries pvd(out / "consolidation.pvd");
  // Reference quantities of the initial state (recomputed identically on a restart).
  double water_mass0 = 0;
  for (double mw : m.water.get<field::Mass>()) water_mass0 += mw;
  double pore_volume0 = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i)
    pore_volume0 += m.soil.get<field::Mass>(i) / m.soil.get<field::Density>(i) * m.soil.get<field::Porosity>(i);
  auto pore_volume = [&] {
    double v = 0;
    for (index_t i = 0; i < m.soil.owned_size(); ++i)
      v += m.soil.get<field::Mass>(i) / m.soil.get<field::Density>(i) * m.soil.get<field::Porosity>(i);
    return v;
  };
  auto outflow = [&] { return (water_mass0 - plate.water_mass_inside(m)) / s.water.density; };
  // Settlement of the layer's top: the plate's travel after closing the initial gap.
  auto settlement = [&] { return plate.displacement() - s.load.plate_gap; };
  auto water_table = [&] { return s.geometry.height - settlement(); };

  // ---- checkpoints -----------------------------------------------------------------------
  LoopState ls;
  const std::uint64_t hash = scenario_hash(s);
  auto write_checkpoint = [&](const fs::path& path) {
    CheckpointWriter w(mixture_checkpoint_header(m, hash));
    w.put_text("scenario.fingerprint", results_fingerprint_text(s));
    w.put("run.dt", dt);
    save_mixture(w, m);
    save_plate<2, double>(w, "plate", plate.state());
    save_integrator(w, step, m);
    save_load_history(w, "biot.load", load);
    w.put_text("csv.profiles", profiles.rows_text());
    w.put_text("csv.history", history.rows_text());
    std::vector<double> pvd_times;
    std::string pvd_parts, pvd_files;
    for (const auto& e : pvd.entries()) {
      pvd_times.push_back(e.time);
      pvd_parts += e.part + "\n";
      pvd_files += e.file + "\n";
    }
    w.put_array("pvd.times", pvd_times);
    w.put_text("pvd.parts", pvd_parts);
    w.put_text("pvd.files", pvd_files);
    w.put("loop.steps", static_cast<std::int64_t>(ls.steps));
    w.put("loop.next_profile", ls.next_profile);
    w.put("loop.next_vtu", ls.next_vtu);
    w.put("loop.next_history", ls.next_history);
    w.put("loop.rise_time", ls.rise_time);
    w.put("loop.worst_late", ls.worst_late);
    w.put("loop.worst_late_time", ls.worst_late_time);
    w.put_array("loop.worst_by_time", ls.worst_by_time);
    w.put("loop.vtu_count", ls.vtu_count);
    w.put("loop.wall", ls.wall + wall_seconds());
    w.put("watch.risen", std::uint64_t(ls.watch.risen ? 1 : 0));
    w.put("watch.departed_since", ls.watch.departed_since);
    w.put("watch.rise_energy", ls.watch.rise_energy);
    w.put("watch.work", ls.watch.work);
    w.put("watch.last_target", ls.watch.last_target);
    w.put("watch.last_settlement", ls.watch.last_settlement);
    w.put("watch.initial_energy", ls.initial_energy);
    w.write(path);
  };
  auto read_checkpoint = [&](const fs::path& path) {
    CheckpointReader::Expect expect = mixture_checkpoint_expect<ConsolidationMixture>(hash);
    expect.check_scenario_hash = false;  // compared below, naming the key that differs
    const CheckpointReader r = CheckpointReader::open(path, expect);
    if (r.header().scenario_hash != hash) {
      const std::string diff = r.has("scenario.fingerprint")
                                   ? fingerprint_difference(r.text("scenario.fingerprint"), results_fingerprint_text(s))
                                   : std::string();
      r.fail("written for a different scenario (scenario hash differs" + (diff.empty() ? "" : ": " + diff) + ")");
    }
    if (r.get<double>("run.dt") != dt) {
      r.fail("written with dt = " + detail::scenario::format_number(r.get<double>("run.dt")) + " s, this run's is " +
             detail::scenario::format_number(dt) + " s");
    }
    // Everything is read and checked before the state is replaced.
    Plate<2>::State plate_state = load_plate<2, double>(r, "plate");
    auto rates = read_integrator<ConsolidationMixture>(r);
    verification::LoadHistory restored_load = load_load_history(r, "biot.load");
    const std::vector<double> pvd_times = r.get_array<double>("pvd.times");
    auto split = [&](const std::string& name) {
      std::vector<std::string> v;
      std::istringstream in(r.text(name));
      for (std::string line; std::getline(in, line);) v.push_back(line);
      if (v.size() != pvd_times.size()) r.fail("section '" + name + "' does not match 'pvd.times'");
      return v;
    };
    const std::vector<std::string> parts = split("pvd.parts");
    const std::vector<std::string> files = split("pvd.files");
    LoopState st;
    st.steps = static_cast<long>(r.get<std::int64_t>("loop.steps"));
    st.next_profile = r.get<std::uint64_t>("loop.next_profile");
    st.next_vtu = r.get<double>("loop.next_vtu");
    st.next_history = r.get<double>("loop.next_history");
    st.rise_time = r.get<double>("loop.rise_time");
    st.worst_late = r.get<double>("loop.worst_late");
    st.worst_late_time = r.get<double>("loop.worst_late_time");
    st.worst_by_time = r.get_array<double>("loop.worst_by_time");
    st.vtu_count = r.get<std::uint64_t>("loop.vtu_count");
    st.wall = r.get<double>("loop.wall");
    st.watch.risen = r.get<std::uint64_t>("watch.risen") != 0;
    st.watch.departed_since = r.get<double>("watch.departed_since");
    st.watch.rise_energy = r.get<double>("watch.rise_energy");
    st.watch.work = r.get<double>("watch.work");
    st.watch.last_target = r.get<double>("watch.last_target");
    st.watch.last_settlement = r.get<double>("watch.last_settlement");
    st.initial_energy = r.get<double>("watch.initial_energy");
    if (st.next_profile > s.output.profile_times.size() || st.worst_by_time.size() % 2 != 0) {
      r.fail("section 'loop.next_profile' or 'loop.worst_by_time' does not fit the scenario's profile times");
    }
    try {
      profiles.restore_rows(r.text("csv.profiles"));
      history.restore_rows(r.text("csv.history"));
    } catch (const std::invalid_argument& e) {
      r.fail(e.what());
    }
    load_mixture(r, m);
    plate.set_state(std::move(plate_state));
    restore_integrator(step, m, std::move(rates));  // velocity Verlet's carried rates, with the plate restored
    load = std::move(restored_load);
    for (std::size_t k = 0; k < pvd_times.size(); ++k) pvd.add_entry(pvd_times[k], files[k], parts[k]);
    ls = st;
  };

  std::printf("sphmix consolidation: %zu soil + %zu water particles, dd = %g m, h = %g m, %d thread(s)\n",
              m.soil.owned_size(), m.water.owned_size(), s.geometry.spacing, s.smoothing_length(), max_threads());
  std::printf("  memory: estimated %s peak, %s between steps (%.0f bytes a soil particle, %.0f a water one, %.0f "
              "neighbours), %s available (%s)\n",
              format_bytes(memory.peak()).c_str(), format_bytes(memory.steady()).c_str(), memory.soil_per_particle,
              memory.water_per_particle, run_size.neighbours, format_bytes(available.bytes).c_str(),
              available.source.c_str());
  std::printf("  K_f = %.4g Pa, M = %.4g Pa, K_f/(n M) = %.3g; Biot: p0 = %.4g Pa, c_v = %.4g m^2/s\n", kf,
              s.constrained_modulus(), s.stiffness_ratio(), biot.loading_efficiency() * s.load.stress,
              biot.consolidation_coefficient());
  std::printf("  dt = %.6g s (%s), %s integrator, %.0f steps, output in %s\n", dt, limit.binding.c_str(),
              step.kind() == IntegratorKind::velocity_verlet ? "velocity Verlet" : "midpoint",
              std::round(s.numerics.end_time / dt), out.string().c_str());
  std::printf("  drained plate: the soil ghosts continue the %s stress (%s)\n",
              ghosts.ghosts == DrainedGhosts::total_stress ? "total" : "effective", ghosts.why.c_str());
  if (plate.options().servo_impedance > 0) {
    std::printf("  servo: impedance Z = %.4g Pa s/m, integral time %.4g s, feed-forward stiffness %.4g Pa/m\n",
                plate.options().servo_impedance, plate.options().servo_integral_time, plate.options().servo_stiffness);
  } else {
    std::printf("  servo gain alpha_cs = %.4g (eq. 29)\n", plate.options().servo_gain);
  }

  const index_t ndepth = static_cast<index_t>(std::lround(s.geometry.height / s.output.profile_spacing)) + 1;
  std::vector<double> depths(ndepth);
  std::vector<Vec<2, double>> probes(ndepth);
  for (index_t k = 0; k < ndepth; ++k) {
    depths[k] = std::min(s.geometry.height, double(k) * s.output.profile_spacing);
    probes[k] = Vec<2, double>(0.5 * s.geometry.width, s.geometry.height - depths[k]);
  }
  const verification::Biot1D terzaghi(s.geometry.height, s.constrained_modulus(),
                                      std::numeric_limits<double>::infinity(), s.soil.porosity, s.soil.conductivity,
                                      s.water.density * 9.81);

  // Profiles at output times that fall inside a step are interpolated linearly in time
  // between the pressures sampled at the two ends of that step (second order, like the
  // integrator), instead of cutting the step short to land on the time: a shorter step makes
  // the plate's contact remove a whole step's penetration at once, the measured stress spikes
  // and the servo answers it (a 3-D column's error at 0.5 s went from 0.7 % to 4.4 % of the
  // load after one cut step). The field CSV is the state at the end of that step (≤ Δt later).
  auto sample_profile = [&] {
    step.evaluate(m);  // fresh halo, cells and pressures at the current state
    return probe_water_pressure(m, probes);
  };
  auto write_profile = [&](double t, const std::vector<double>& p) {
    const std::vector<double> ref = biot.p_profile(load, depths, t);
    const std::vector<double> tz = terzaghi.p_profile(load, depths, t);
    double worst = 0;
    for (index_t k = 0; k < ndepth; ++k) {
      const double pe = p[k] - hydrostatic(s, water_table(), probes[k][1]);
      profiles.add_row({t, depths[k], pe, ref[k], tz[k], plate.measured_stress()});
      worst = std::max(worst, std::abs(pe - ref[k]) / s.load.stress);
    }
    profiles.write();
    ls.worst_by_time.insert(ls.worst_by_time.end(), {t, worst});
    if (t >= 0.5 - 1e-12 && worst > ls.worst_late) {
      ls.worst_late = worst;
      ls.worst_late_time = t;
    }
    write_field_csv(out / ("field_" + time_tag(t) + ".csv"), m, s, water_table());
  };
  auto write_water_vtu = [&](const fs::path& path) {
    std::vector<double> pe(m.water.owned_size());
    for (index_t a = 0; a < m.water.owned_size(); ++a)
      pe[a] = m.water.get<field::Pressure>(a) - hydrostatic(s, water_table(), m.water.get<field::Position>(a)[1]);
    write_vtu(path, m.water, {{"excess_pore_pressure", pe}});
  };
  auto write_snapshot = [&](double t) {
    if (!opt.vtu) return;
    const std::string tag = std::to_string(ls.vtu_count++);
    write_vtu(out / ("soil_" + tag + ".vtu"), m.soil);
    write_water_vtu(out / ("water_" + tag + ".vtu"));
    pvd.add_entry(t, "soil_" + tag + ".vtu", "soil");
    pvd.add(t, "water_" + tag + ".vtu", "water");
  };

  // ---- start or restart ------------------------------------------------------------------
  const double t_end = s.numerics.end_time;
  const double eps = 1e-9 * dt;
  if (!opt.restart.empty()) {
    read_checkpoint(opt.restart);
    if (!pvd.entries().empty()) pvd.write();
    std::printf("  restarted from %s at t = %.9g s, step %ld\n", opt.restart.c_str(), m.time, ls.steps);
  } else {
    write_snapshot(0.0);
    ls.next_vtu = s.output.vtu_interval;
  }
  const double ckpt_interval = s.output.checkpoint_interval;
  double next_checkpoint = ckpt_interval > 0 ? (std::floor(m.time / ckpt_interval + 1e-9) + 1.0) * ckpt_interval : 0.0;
  const fs::path checkpoint_path = out / "checkpoint.ckpt";

  // Blow-up detection: every field finite, every particle within the domain enlarged by the
  // kernel support, and the stability limit above half the step in use (the run steps with a
  // fixed Δt, so a limit below half of it means the step is twice beyond stability).
  HealthCriteria<2> health;
  health.lo = Vec<2, double>(0.0, 0.0);
  health.hi = Vec<2, double>(s.geometry.width, s.geometry.height + s.load.plate_gap);
  health.margin = m.kernel.support_radius();
  health.initial_dt = dt;
  health.min_dt_fraction = 0.5;
  // Slow failures (step/watch.hpp): once the plate has reached its target, a departure of more
  // than a quarter of the load held for five undrained wave transits (the servo answers within
  // one or two), a heave of more than half the undrained settlement under the load (the
  // loading transient's ringing stays above zero), or stored energy growing beyond the load's
  // work by a quarter of |work| + the load's undrained work (drag and artificial viscosity only
  // take energy out).
  const double undrained_settlement =
      s.load.stress * s.geometry.height / (s.constrained_modulus() + kf / s.soil.porosity);
  WatchCriteria watch_criteria;
  watch_criteria.hold_time = 5.0 * s.geometry.height / undrained_wave_speed(s);
  watch_criteria.heave_tolerance = 0.5 * undrained_settlement;
  watch_criteria.area = s.geometry.width;
  watch_criteria.energy_scale = s.load.stress * s.geometry.width * undrained_settlement;
  RunWatch watch(watch_criteria);
  double energy_gain = 0;  // stored energy less the initial state's, at the last history row
  // The initial state's pressures are those it was built with (a restart reads the energy).
  if (opt.restart.empty()) ls.initial_energy = mixture_energy(m).total();
  // The last state that passed the check (the one before the current step), so that what a
  // blow-up writes is really healthy. Copies of the owned particles and the plate; the pair
  // lists and velocity Verlet's cached rates are not kept (a restart from it searches and
  // evaluates afresh).
  ConsolidationMixture::SearchRecord no_record;
  decltype(m.soil) good_soil;
  decltype(m.water) good_water;
  double good_time = 0;
  Plate<2>::State good_plate;  // without its history: good_history records of the current one
  std::size_t good_history = 0;
  auto keep_good = [&] {
    good_soil = m.soil;
    good_water = m.water;
    good_time = m.time;
    good_plate = plate.state_without_history();
    good_history = plate.history().size();
  };
  auto fail_with_last_good = [&](const std::string& what) {
    m.soil = good_soil;
    m.water = good_water;
    m.soil.clear_halo();
    m.water.clear_halo();
    m.time = good_time;
    good_plate.history.assign(plate.history().begin(),
                              plate.history().begin() + static_cast<std::ptrdiff_t>(good_history));
    plate.set_state(good_plate);
    m.soil_search = no_record;
    m.water_search = no_record;
    step.invalidate();  // the cached rates are the failed step's: a restart evaluates afresh
    history.write();
    const fs::path ckpt = out / "last_good.ckpt";
    write_checkpoint(ckpt);
    std::string vtus = "no VTU";
    try {
      step.evaluate(m);  // pressures of the good state itself, for the VTU
      write_vtu(out / "last_good_soil.vtu", m.soil);
      write_water_vtu(out / "last_good_water.vtu");
      vtus = (out / "last_good_soil.vtu").string() + ", " + (out / "last_good_water.vtu").string();
    } catch (const std::exception& e) {
      vtus = std::string("no VTU (") + e.what() + ")";
    }
    std::fprintf(stderr,
                 "consolidation: run failed: %s\n  last good state (t = %.9g s, step %ld) written to %s and %s\n",
                 what.c_str(), good_time, ls.steps - 1, ckpt.string().c_str(), vtus.c_str());
    return kRunFailed;
  };

  // ---- time loop ---------------------------------------------------------------------------
  install_signal_handlers();
  double next_progress = wall_seconds() + 2.0;
  // One early estimate of the wall time, printed with -q too (the progress lines are not): the
  // mean cost of the steps after the first that fill 2 s of wall time (one step, if a step takes
  // longer), times the steps left (the step is fixed). The first step is left out: it also
  // makes the first neighbour search and allocates every array. A count of steps instead of a
  // time measured too early in small runs: the paper case's steps 2 to 21 took 2.3 times the
  // mean step of its first 0.5 s (numerics.threads = 0, the thread governor then still trying
  // its counts).
  double timing_start = 0;
  const long timing_first_step = ls.steps + 1;
  bool wall_estimated = false;
  while (m.time < t_end - eps) {
    // Whole steps; the last one ends on t_end (min: the sum of the steps carries round-off).
    const double h = std::min(dt, t_end - m.time);
    const double t_start = m.time;
    const bool profile_inside =
        ls.next_profile < s.output.profile_times.size() && s.output.profile_times[ls.next_profile] < m.time + h - eps;
    std::vector<double> p_start;
    if (profile_inside) p_start = sample_profile();
    keep_good();
    try {
      step.step(m, h);
    } catch (const std::exception& e) {
      ++ls.steps;
      std::ostringstream msg;
      msg.precision(10);
      msg << "step " << ls.steps << " from t = " << good_time << " s threw: " << e.what();
      return fail_with_last_good(msg.str());
    }
    ++ls.steps;
    if (opt.poison_at_step > 0 && ls.steps == opt.poison_at_step && m.water.owned_size() > 7)
      m.water.get<field::Density>(7) = std::numeric_limits<double>::quiet_NaN();
    if (const auto problem = check_health(m, health, ls.steps, step.time_step(m).dt)) {
      return fail_with_last_good("blow-up " + problem->message());
    }
    if (!std::isfinite(plate.measured_stress())) {
      std::ostringstream msg;
      msg.precision(10);
      msg << "blow-up at t = " << m.time << " s (step " << ls.steps << "): plate stress = " << plate.measured_stress()
          << " is not finite";
      return fail_with_last_good(msg.str());
    }
    load.add(m.time, plate.measured_stress());
    const double target = s.load.stress * (s.load.ramp_time > 0 ? std::min(1.0, m.time / s.load.ramp_time) : 1.0);
    const bool within = std::abs(plate.measured_stress() - target) <= 0.01 * s.load.stress;
    if (!within) ls.rise_time = -1;
    if (within && ls.rise_time < 0) ls.rise_time = m.time;
    {
      // The energy pass at history rows only: one more pass over the particles.
      const bool row = m.time >= ls.next_history - eps;
      if (row) energy_gain = mixture_energy(m).total() - ls.initial_energy;
      watch.set_state(ls.watch);
      const auto problem =
          watch.check(m.time, plate.measured_stress(), target, s.load.stress, settlement(),
                      row ? std::optional<double>(energy_gain + ls.initial_energy) : std::nullopt);
      ls.watch = watch.state();
      if (problem) {
        history.write();
        return fail_with_last_good("run went wrong " + *problem);
      }
    }
    if (m.time >= ls.next_history - eps) {
      const auto ref = biot.response(load, m.time, biot_cache);
      history.add_row({m.time, plate.measured_stress(), settlement(), outflow(), h, target, ref.settlement,
                       pore_volume0 - pore_volume(), s.geometry.width * ref.drained_volume, energy_gain});
      ls.next_history += s.output.history_interval;
    }
    if (ls.next_profile < s.output.profile_times.size() && m.time >= s.output.profile_times[ls.next_profile] - eps) {
      const std::vector<double> p_end = sample_profile();
      while (ls.next_profile < s.output.profile_times.size() &&
             m.time >= s.output.profile_times[ls.next_profile] - eps) {
        const double t_out = s.output.profile_times[ls.next_profile];
        std::vector<double> p = p_end;
        if (t_out < m.time - eps && !p_start.empty()) {
          const double f = (t_out - t_start) / (m.time - t_start);
          for (std::size_t k = 0; k < p.size(); ++k) p[k] = p_start[k] + f * (p_end[k] - p_start[k]);
        }
        write_profile(t_out, p);
        ++ls.next_profile;
      }
      history.write();
    }
    if (m.time >= ls.next_vtu - eps) {
      step.evaluate(m);
      write_snapshot(m.time);
      ls.next_vtu += s.output.vtu_interval;
    }
    if (ckpt_interval > 0 && m.time >= next_checkpoint - eps && m.time < t_end - eps) {
      write_checkpoint(checkpoint_path);
      next_checkpoint += ckpt_interval;
    }
    if (opt.raise_signal_at_step > 0 && ls.steps == opt.raise_signal_at_step) std::raise(SIGTERM);
    if (const int sig = g_signal.load(); sig != 0) {
      history.write();
      write_checkpoint(checkpoint_path);
      std::fprintf(stderr,
                   "consolidation: interrupted by %s at t = %.9g s (step %ld): checkpoint written to %s; continue "
                   "with --restart %s\n",
                   sig == SIGINT ? "SIGINT" : "SIGTERM", m.time, ls.steps, checkpoint_path.string().c_str(),
                   checkpoint_path.string().c_str());
      return kInterrupted;
    }
    if (ls.steps == timing_first_step) timing_start = wall_seconds();
    if (const long timed = ls.steps - timing_first_step;
        !wall_estimated && timed > 0 && wall_seconds() - timing_start >= 2.0) {
      const double per_step = (wall_seconds() - timing_start) / double(timed);
      const double left = std::max(0.0, std::ceil((t_end - m.time) / dt - 1e-6));
      std::printf("  estimated wall time: %.3g s more, %.0f steps left at %.3g s a step (the mean of steps %ld to %ld; "
                  "an estimate: steps cost more or less as contacts and neighbour searches change)\n",
                  per_step * left, left, per_step, timing_first_step + 1, ls.steps);
      std::fflush(stdout);
      wall_estimated = true;
    }
    if (!opt.quiet && wall_seconds() >= next_progress) {
      const double w = wall_seconds();
      std::printf("  step %7ld  t = %8.4f s  dt = %.3e s (%s)  plate %8.1f Pa  wall %6.1f s  ETA %6.1f s\n", ls.steps,
                  m.time, h, limit.binding.c_str(), plate.measured_stress(), w, w / m.time * (t_end - m.time));
      std::fflush(stdout);
      next_progress = w + 2.0;
    }
  }
  history.write();
  const double wall = ls.wall + wall_seconds();

  // ---- summary -------------------------------------------------------------------------------
  const double settle = settlement();
  const double settle_ref = biot.settlement(load, m.time);
  const double vol = settle * s.geometry.width;
  const double q = outflow();
  const double dpore = pore_volume0 - pore_volume();
  // Biot's outflow: the settlement volume less what the still-compressed water holds.
  const double q_ref = s.geometry.width * biot.drained_volume(load, m.time);
  std::printf("\nsummary (t = %g s, %ld steps, %.2f s wall, %.3g us per step per particle)\n", m.time, ls.steps, wall,
              1e6 * wall / double(ls.steps) / double(m.soil.owned_size() + m.water.owned_size()));
  std::printf("  memory: peak resident set %s (VmHWM), estimated %s + the %s resident before the particles were made\n",
              format_bytes(peak_resident_bytes()).c_str(), format_bytes(memory.peak()).c_str(),
              format_bytes(resident_before).c_str());
  std::printf("  neighbour lists: soil %ld searches / %ld refreshes, water %ld / %ld (skin %.3g m)\n",
              long(m.soil_search.searches), long(m.soil_search.refreshes), long(m.water_search.searches),
              long(m.water_search.refreshes), double(m.skin));
  for (std::size_t k = 0; k + 1 < ls.worst_by_time.size(); k += 2)
    std::printf("  t = %6.3f s: max |p - p_Biot| on the centreline = %6.2f %% of the load\n", ls.worst_by_time[k],
                100 * ls.worst_by_time[k + 1]);
  std::printf("  worst for t >= 0.5 s: %.2f %% of the load (at t = %g s)\n", 100 * ls.worst_late, ls.worst_late_time);
  std::printf("  settlement %.4e m, Biot for the applied load %.4e m: error %.2f %%\n", settle, settle_ref,
              100 * (settle - settle_ref) / settle_ref);
  std::printf(
      "  outflow %.4e m^2/m, settlement x width %.4e m^2/m (ratio %.4f), pore volume change %.4e (ratio %.4f)\n", q,
      vol, q / vol, dpore, q / dpore);
  std::printf("  outflow against Biot's (settlement volume less the water's compression, %.2f %% of it): ratio %.4f\n",
              100 * (1 - q_ref / vol), q / q_ref);
  std::printf("  plate stress %.1f Pa (target %.1f Pa); within 1 %% of the target from t = %s\n",
              plate.measured_stress(), s.load.stress,
              ls.rise_time >= 0 ? std::to_string(ls.rise_time).c_str() : "never");
  std::printf("  max plate penetration %.3g of d0 (allowed by the penetration factor: %.3g)\n",
              plate.max_penetration_ratio(), s.load.penetration_factor);
  {
    std::ostringstream sum;
    sum << "time_s = " << m.time << "\nsteps = " << ls.steps << "\nwall_s = " << wall
        << "\nworst_pressure_error_late = " << ls.worst_late << "\nsettlement_m = " << settle
        << "\nsettlement_reference_m = " << settle_ref << "\noutflow_m2 = " << q << "\nsettlement_volume_m2 = " << vol
        << "\npore_volume_change_m2 = " << dpore << "\noutflow_reference_m2 = " << q_ref << "\nplate_rise_time_s = " << ls.rise_time
        << "\nthreads = " << max_threads() << "\ndrained_ghosts = \""
        << (ghosts.ghosts == DrainedGhosts::total_stress ? "total" : "effective") << "\"\n";
    write_file_atomically(out / "summary.txt", sum.str());
  }

  if (opt.plots) {
    write_plots(out, s);
    const std::string cmd = "cd '" + out.string() + "' && command -v gnuplot >/dev/null 2>&1 && gnuplot plots.gp";
    if (std::system(cmd.c_str()) != 0)
      std::printf("  (gnuplot not available or failed: no PNG figures)\n");
    else
      std::printf("  figures: profiles.png, history.png, field_*.png\n");
  }
  if (opt.check_pressure > 0 && ls.worst_late > opt.check_pressure) {
    std::fprintf(stderr, "consolidation: pore pressure error %.2f %% of the load exceeds the bound %.2f %%\n",
                 100 * ls.worst_late, 100 * opt.check_pressure);
    return kRunFailed;
  }
  return 0;
}

// The arguments CLI11 left over (allow_extras), as a message: an unknown option with the nearest
// known one, or a second positional argument. Empty if there are none.
std::string unknown_arguments(const CLI::App& app) {
  std::vector<std::string> known;
  for (const CLI::Option* o : app.get_options()) {
    if (o->get_group().empty()) continue;  // the hidden test hooks are not suggested
    for (const std::string& l : o->get_lnames()) known.push_back("--" + l);
    for (const std::string& c : o->get_snames()) known.push_back("-" + c);
  }
  std::string msg;
  for (const std::string& arg : app.remaining()) {
    if (!msg.empty()) msg += "; ";
    if (arg.size() > 1 && arg[0] == '-') {
      const std::string name = arg.substr(0, arg.find('='));
      msg += "unknown option '" + name + "' (did you mean '" + detail::scenario::nearest(name, known) + "'?)";
    } else {
      msg += "unexpected argument '" + arg + "' (only one scenario file is taken)";
    }
  }
  return msg;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sphmix: 2-D consolidation of a saturated layer (two-phase SPH), compared with Biot's solution"};
  Options opt;
  // The scenario file is checked after the parse, once no option is left unknown: a misspelt
  // option's value ("--spacng 0.5") would otherwise land here and be reported as a missing file.
  app.add_option("scenario", opt.scenario, "TOML scenario file (default: the paper's case, built in)");
  app.add_option("-o,--output", opt.output, "Output directory (overrides output.directory)");
  app.add_option("--spacing", opt.spacing, "Particle spacing in m (overrides geometry.spacing)")->check(positive);
  app.add_option("--end-time", opt.end_time, "Simulated time in s (overrides numerics.end_time)")->check(positive);
  app.add_option("--threads", opt.threads,
                 "OpenMP threads, 0 = automatic: one per 500 particles, at most all cores (overrides numerics.threads)")
      ->check(non_negative_integer);
  app.add_flag("!--no-plots", opt.plots, "Do not run gnuplot for the PNG figures");
  app.add_flag("!--no-vtu", opt.vtu, "Do not write VTU snapshots");
  app.add_flag("-q,--quiet", opt.quiet, "No progress lines");
  app.add_option("--check-pressure-error", opt.check_pressure,
                 "Exit with status 3 if max |p - p_Biot| for t >= 0.5 s exceeds this fraction of the load");
  app.add_option("--checkpoint-interval", opt.checkpoint_interval,
                 "Simulated seconds between checkpoints (OUTPUT/checkpoint.ckpt), 0 = none "
                 "(overrides output.checkpoint_interval)")
      ->check(non_negative);
  app.add_option("--restart", opt.restart,
                 "Continue from this checkpoint (same scenario and overrides; results are bit-identical to an "
                 "uninterrupted run)")
      ->check(CLI::ExistingFile);
  // Test hooks (hidden): exercise the signal and blow-up paths deterministically.
  app.add_option("--raise-signal-at-step", opt.raise_signal_at_step, "Raise SIGTERM after this step")->group("");
  app.add_option("--poison-at-step", opt.poison_at_step, "Make one water density NaN after this step")->group("");
  app.allow_extras();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kBadInput;
  }
  if (const std::string unknown = unknown_arguments(app); !unknown.empty()) {
    std::fprintf(stderr, "consolidation: bad input: %s\nRun with --help for the options.\n", unknown.c_str());
    return kBadInput;
  }
  if (!opt.scenario.empty() && !fs::is_regular_file(opt.scenario)) {
    std::fprintf(stderr, "consolidation: bad input: scenario file '%s' %s\n", opt.scenario.c_str(),
                 fs::exists(opt.scenario) ? "is not a regular file" : "does not exist");
    return kBadInput;
  }
  try {
    return run(opt);
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "consolidation: bad input: %s\n", e.what());
    return kBadInput;
  } catch (const CheckpointError& e) {
    std::fprintf(stderr, "consolidation: bad checkpoint: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consolidation: run failed: %s\n", e.what());
    return kRunFailed;
  }
}
