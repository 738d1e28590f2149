// The paper's 2-D consolidation case, assembled from sphmix parts:
//   scenario → particles → stepping policy → time loop → profiles, history, VTU, figures,
// with every pore-pressure profile compared against the 1-D Biot solution for the fluid
// stiffness actually used, superposed over the plate stress actually applied.
//
// Exit codes: 0 success, 2 bad input (scenario or command line), 3 the run failed (blew up,
// or a --check bound was exceeded).
#include <sphmix/analysis/probes.hpp>
#include <sphmix/io/csv.hpp>
#include <sphmix/io/vtu.hpp>
#include <sphmix/scenario/consolidation_setup.hpp>
#include <sphmix/verification/biot1d.hpp>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace sphmix;

namespace {

constexpr int kBadInput = 2;
constexpr int kRunFailed = 3;

struct Options {
  std::string scenario;
  std::string output;
  double spacing = 0;
  double end_time = 0;
  int threads = -1;
  bool plots = true;
  bool vtu = true;
  bool quiet = false;
  double check_pressure = 0;  // fail (exit 3) if max |p − p_ref|/σ for t ≥ 0.5 s exceeds this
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

// Excess pore pressure: the pressure above hydrostatic (zero when gravity is off).
double hydrostatic(const ConsolidationScenario& s, double y) {
  return s.water.density * s.numerics.gravity * (s.geometry.height - y);
}

void write_field_csv(const fs::path& path, const ConsolidationMixture& m, const ConsolidationScenario& s) {
  CsvWriter csv(path, {"x_m", "y_m", "p_excess_pa"});
  const auto& x = m.water.get<field::Position>();
  const auto& p = m.water.get<field::Pressure>();
  for (index_t a = 0; a < m.water.owned_size(); ++a) csv.add_row({x[a][0], x[a][1], p[a] - hydrostatic(s, x[a][1])});
  csv.write();
}

// gnuplot script for the figures; run when gnuplot is on the PATH.
void write_plots(const fs::path& dir, const ConsolidationScenario& s) {
  std::ofstream g(dir / "plots.gp");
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
    << s.geometry.width << ") with lines title 'settlement x width'\nunset multiplot\n"
    << "set size ratio -1\nset palette rgbformulae 33,13,10\nunset key\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n";
  for (double t : s.output.profile_times) {
    if (t > s.numerics.end_time + 1e-12) continue;
    g << "set output 'field_" << time_tag(t) << ".png'\nset title 'Excess pore pressure [Pa] at t = " << t
      << " s'\nplot 'field_" << time_tag(t) << ".csv' using 1:2:3 skip 1 with points pt 5 ps 1.2 palette\n";
  }
}

int run(const Options& opt) {
  // ---- scenario --------------------------------------------------------------------------
  ConsolidationScenario s = opt.scenario.empty() ? ConsolidationScenario{} : read_consolidation_scenario(opt.scenario);
  if (!opt.output.empty()) s.output.directory = opt.output;
  if (opt.spacing > 0) s.geometry.spacing = opt.spacing;
  if (opt.end_time > 0) s.numerics.end_time = opt.end_time;
  if (opt.threads >= 0) s.numerics.threads = opt.threads;
  // Keep only the output times the shortened run reaches.
  std::vector<double> times;
  for (double t : s.output.profile_times)
    if (t <= s.numerics.end_time + 1e-12) times.push_back(t);
  s.output.profile_times = times;
  validate(s);
  if (s.numerics.threads > 0) set_threads(s.numerics.threads);
  const fs::path out = s.output.directory;
  fs::create_directories(out);
  write_file_atomically(out / "scenario.toml", to_toml(s));

  // ---- particles and stepping policy ----------------------------------------------------
  ConsolidationMixture m = make_consolidation_mixture(s);
  // The time step: adaptive from the coupled wave speed (and viscosity, drag), or the fixed
  // one requested, which must not exceed the stability limit.
  ConsolidationStep step = make_consolidation_step(s, 1.0);  // provisional, to evaluate limits
  const TimeStepChoice limit = step.time_step(m);
  double dt = limit.dt;
  if (s.numerics.time_step > 0) {
    if (s.numerics.time_step > limit.dt) {
      std::ostringstream msg;
      msg << "numerics.time_step = " << s.numerics.time_step << " s exceeds the stability limit " << limit.dt
          << " s set by the " << limit.binding << " (cfl = " << s.numerics.cfl << ")";
      throw ScenarioError(msg.str(), "numerics.time_step");
    }
    dt = s.numerics.time_step;
  }
  step = make_consolidation_step(s, dt);
  Plate<2>& plate = consolidation_plate(step);

  const double kf = s.water_bulk_modulus();
  const verification::Biot1D biot(s.geometry.height, s.constrained_modulus(), kf, s.soil.porosity, s.soil.conductivity,
                                  s.water.density * 9.81);
  verification::LoadHistory load;
  load.add(0.0, 0.0);

  std::printf("sphmix consolidation: %zu soil + %zu water particles, dd = %g m, h = %g m, %d thread(s)\n",
              m.soil.owned_size(), m.water.owned_size(), s.geometry.spacing, s.smoothing_length(), max_threads());
  std::printf("  K_f = %.4g Pa, M = %.4g Pa, K_f/(n M) = %.3g; Biot: p0 = %.4g Pa, c_v = %.4g m^2/s\n", kf,
              s.constrained_modulus(), s.stiffness_ratio(), biot.loading_efficiency() * s.load.stress,
              biot.consolidation_coefficient());
  std::printf("  dt = %.4g s (%s), servo gain alpha_cs = %.4g, output in %s\n", dt, limit.binding.c_str(),
              plate.options().servo_gain, out.string().c_str());

  // ---- outputs ---------------------------------------------------------------------------
  CsvWriter profiles(out / "profiles.csv",
                         {"time_s", "depth_m", "p_excess_pa", "p_reference_pa", "p_terzaghi_pa", "plate_stress_pa"});
  CsvWriter history(out / "history.csv", {"time_s", "plate_stress_pa", "settlement_m", "outflow_m2", "dt_s",
                                               "target_stress_pa", "settlement_reference_m", "pore_volume_change_m2"});
  PvdSeries pvd(out / "consolidation.pvd");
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

  const index_t ndepth = static_cast<index_t>(std::lround(s.geometry.height / s.output.profile_spacing)) + 1;
  std::vector<double> depths(ndepth);
  std::vector<Vec<2, double>> probes(ndepth);
  for (index_t k = 0; k < ndepth; ++k) {
    depths[k] = std::min(s.geometry.height, double(k) * s.output.profile_spacing);
    probes[k] = Vec<2, double>(0.5 * s.geometry.width, s.geometry.height - depths[k]);
  }
  const verification::Biot1D terzaghi(s.geometry.height, s.constrained_modulus(), std::numeric_limits<double>::infinity(),
                                      s.soil.porosity, s.soil.conductivity, s.water.density * 9.81);

  double worst_late = 0, worst_late_time = 0;  // max |p − p_ref|/σ for t ≥ 0.5 s
  std::vector<std::pair<double, double>> worst_by_time;
  auto write_profile = [&](double t) {
    step.evaluate(m);  // fresh halo, cells and pressures at the current state
    const std::vector<double> p = probe_water_pressure(m, probes);
    const std::vector<double> ref = biot.p_profile(load, depths, t);
    const std::vector<double> tz = terzaghi.p_profile(load, depths, t);
    double worst = 0;
    for (index_t k = 0; k < ndepth; ++k) {
      const double pe = p[k] - hydrostatic(s, probes[k][1]);
      profiles.add_row({t, depths[k], pe, ref[k], tz[k], plate.measured_stress()});
      worst = std::max(worst, std::abs(pe - ref[k]) / s.load.stress);
    }
    profiles.write();
    worst_by_time.emplace_back(t, worst);
    if (t >= 0.5 - 1e-12 && worst > worst_late) {
      worst_late = worst;
      worst_late_time = t;
    }
    write_field_csv(out / ("field_" + time_tag(t) + ".csv"), m, s);
  };
  int vtu_count = 0;
  auto write_snapshot = [&](double t) {
    if (!opt.vtu) return;
    const std::string tag = std::to_string(vtu_count++);
    std::vector<double> pe(m.water.owned_size());
    for (index_t a = 0; a < m.water.owned_size(); ++a)
      pe[a] = m.water.get<field::Pressure>(a) - hydrostatic(s, m.water.get<field::Position>(a)[1]);
    write_vtu(out / ("soil_" + tag + ".vtu"), m.soil);
    write_vtu(out / ("water_" + tag + ".vtu"), m.water, {{"excess_pore_pressure", pe}});
    pvd.add_entry(t, "soil_" + tag + ".vtu", "soil");
    pvd.add(t, "water_" + tag + ".vtu", "water");
  };

  // ---- time loop ---------------------------------------------------------------------------
  std::size_t next_profile = 0;
  double next_vtu = 0, next_history = 0, next_progress = wall_seconds() + 2.0;
  long steps = 0;
  double rise_time = -1;  // first time the plate stress is within 1 % of the target and stays
  const double t_end = s.numerics.end_time;
  const double eps = 1e-9 * dt;
  write_snapshot(0.0);
  next_vtu = s.output.vtu_interval;
  while (m.time < t_end - eps) {
    // Land exactly on the next output time.
    double target_t = t_end;
    if (next_profile < s.output.profile_times.size()) target_t = std::min(target_t, s.output.profile_times[next_profile]);
    const double h = std::min(dt, target_t - m.time);
    step.step(m, h);
    ++steps;
    load.add(m.time, plate.measured_stress());
    const double target = s.load.stress * (s.load.ramp_time > 0 ? std::min(1.0, m.time / s.load.ramp_time) : 1.0);
    const bool within = std::abs(plate.measured_stress() - target) <= 0.01 * s.load.stress;
    if (!within) rise_time = -1;
    if (within && rise_time < 0) rise_time = m.time;
    if (!std::isfinite(plate.measured_stress()) || !std::isfinite(m.soil.get<field::Position>(0)[1])) {
      std::ostringstream msg;
      msg << "the run blew up at t = " << m.time << " s (step " << steps << "): non-finite plate stress or position";
      throw std::runtime_error(msg.str());
    }
    if (m.time >= next_history - eps) {
      history.add_row({m.time, plate.measured_stress(), plate.displacement(), outflow(), h, target,
                       biot.settlement(load, m.time), pore_volume0 - pore_volume()});
      next_history += s.output.history_interval;
    }
    if (next_profile < s.output.profile_times.size() && m.time >= s.output.profile_times[next_profile] - eps) {
      write_profile(m.time);
      history.write();
      ++next_profile;
    }
    if (m.time >= next_vtu - eps) {
      step.evaluate(m);
      write_snapshot(m.time);
      next_vtu += s.output.vtu_interval;
    }
    if (!opt.quiet && wall_seconds() >= next_progress) {
      const double w = wall_seconds();
      std::printf("  step %7ld  t = %8.4f s  dt = %.3e s (%s)  plate %8.1f Pa  wall %6.1f s  ETA %6.1f s\n", steps,
                  m.time, h, limit.binding.c_str(), plate.measured_stress(), w, w / m.time * (t_end - m.time));
      std::fflush(stdout);
      next_progress = w + 2.0;
    }
  }
  history.write();
  const double wall = wall_seconds();

  // ---- summary -------------------------------------------------------------------------------
  const double settle = plate.displacement();
  const double settle_ref = biot.settlement(load, m.time);
  const double vol = settle * s.geometry.width;
  const double q = outflow();
  const double dpore = pore_volume0 - pore_volume();
  std::printf("\nsummary (t = %g s, %ld steps, %.2f s wall, %.3g us per step per particle)\n", m.time, steps, wall,
              1e6 * wall / double(steps) / double(m.soil.owned_size() + m.water.owned_size()));
  for (const auto& [t, w] : worst_by_time)
    std::printf("  t = %6.3f s: max |p - p_Biot| on the centreline = %6.2f %% of the load\n", t, 100 * w);
  std::printf("  worst for t >= 0.5 s: %.2f %% of the load (at t = %g s)\n", 100 * worst_late, worst_late_time);
  std::printf("  settlement %.4e m, Biot for the applied load %.4e m: error %.2f %%\n", settle, settle_ref,
              100 * (settle - settle_ref) / settle_ref);
  std::printf("  outflow %.4e m^2/m, settlement x width %.4e m^2/m (ratio %.4f), pore volume change %.4e (ratio %.4f)\n",
              q, vol, q / vol, dpore, q / dpore);
  std::printf("  plate stress %.1f Pa (target %.1f Pa); within 1 %% of the target from t = %s\n",
              plate.measured_stress(), s.load.stress, rise_time >= 0 ? std::to_string(rise_time).c_str() : "never");
  std::printf("  max plate penetration %.3g of d0 (allowed by the penetration factor: %.3g)\n",
              plate.max_penetration_ratio(), s.load.penetration_factor);
  {
    std::ostringstream sum;
    sum << "time_s = " << m.time << "\nsteps = " << steps << "\nwall_s = " << wall << "\nworst_pressure_error_late = "
        << worst_late << "\nsettlement_m = " << settle << "\nsettlement_reference_m = " << settle_ref
        << "\noutflow_m2 = " << q << "\nsettlement_volume_m2 = " << vol << "\npore_volume_change_m2 = " << dpore
        << "\nplate_rise_time_s = " << rise_time << "\nthreads = " << max_threads() << "\n";
    write_file_atomically(out / "summary.txt", sum.str());
  }

  if (opt.plots) {
    write_plots(out, s);
    const std::string cmd = "cd '" + out.string() + "' && command -v gnuplot >/dev/null 2>&1 && gnuplot plots.gp";
    if (std::system(cmd.c_str()) != 0) std::printf("  (gnuplot not available or failed: no PNG figures)\n");
    else std::printf("  figures: profiles.png, history.png, field_*.png\n");
  }
  if (opt.check_pressure > 0 && worst_late > opt.check_pressure) {
    std::fprintf(stderr, "consolidation: pore pressure error %.2f %% of the load exceeds the bound %.2f %%\n",
                 100 * worst_late, 100 * opt.check_pressure);
    return kRunFailed;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sphmix: 2-D consolidation of a saturated layer (two-phase SPH), compared with Biot's solution"};
  Options opt;
  app.add_option("scenario", opt.scenario, "TOML scenario file (default: the paper's case, built in)")
      ->check(CLI::ExistingFile);
  app.add_option("-o,--output", opt.output, "Output directory (overrides output.directory)");
  app.add_option("--spacing", opt.spacing, "Particle spacing in m (overrides geometry.spacing)")
      ->check(CLI::PositiveNumber);
  app.add_option("--end-time", opt.end_time, "Simulated time in s (overrides numerics.end_time)")
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", opt.threads, "OpenMP threads, 0 = all (overrides numerics.threads)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("!--no-plots", opt.plots, "Do not run gnuplot for the PNG figures");
  app.add_flag("!--no-vtu", opt.vtu, "Do not write VTU snapshots");
  app.add_flag("-q,--quiet", opt.quiet, "No progress lines");
  app.add_option("--check-pressure-error", opt.check_pressure,
                 "Exit with status 3 if max |p - p_Biot| for t >= 0.5 s exceeds this fraction of the load");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kBadInput;
  }
  try {
    return run(opt);
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "consolidation: bad input: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consolidation: run failed: %s\n", e.what());
    return kRunFailed;
  }
}
