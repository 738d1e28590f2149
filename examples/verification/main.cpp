// sphmix verification suite beyond the paper (docs/validation.md, "Verification suite"): each
// subcommand runs one classical problem, writes its time series as CSV, a summary and PNG
// figures (through gnuplot, when it is on the PATH), and compares with the reference solution
// computed from the formulas of physics.md §4.
//
//   verification step-load [--spacing 0.25] [--periods 10] [--integrator verlet] -o DIR
//   verification geostatic [--spacing 0.25] [--consolidation-time 5] -o DIR
//   verification seepage   [--gradient 0.5] [--relative] [--hold-skeleton] [--heave] [--body-force] -o DIR
//   verification oedometer-3d [--spacing 0.5] [--width 2] [--end-time 10] -o DIR
//   verification mandel    [--spacing 0.125] [--half-width 5] [--end-time 6] [--undrained-start] -o DIR
//
// Materials and numerics come from a consolidation scenario file (`--materials FILE.toml`,
// default: the paper's values), so every case can be rerun with other soils or water.
// Exit codes: 0 success, 2 bad input, 3 the run failed or a --check bound was exceeded.
#include <sphmix/io/atomic_file.hpp>
#include <sphmix/io/csv.hpp>
#include <sphmix/scenario/geostatic.hpp>
#include <sphmix/scenario/mandel.hpp>
#include <sphmix/scenario/oedometer3d.hpp>
#include <sphmix/scenario/seepage.hpp>
#include <sphmix/scenario/step_load.hpp>

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using namespace sphmix;

namespace {

constexpr int kBadInput = 2;
constexpr int kRunFailed = 3;

struct Common {
  std::string materials;
  std::string output = "verification-output";
  double spacing = 0;
  int threads = 0;
  bool plots = true;
  bool check = false;
};

ConsolidationScenario materials(const Common& c) {
  ConsolidationScenario s = c.materials.empty() ? ConsolidationScenario{} : read_consolidation_scenario(c.materials);
  if (c.spacing > 0) s.geometry.spacing = c.spacing;
  if (c.threads > 0) set_threads(c.threads);
  return s;
}

void run_gnuplot(const fs::path& dir, const std::string& script, bool plots) {
  std::ofstream(dir / "plots.gp") << script;
  if (!plots) return;
  const std::string cmd = "cd '" + dir.string() + "' && command -v gnuplot >/dev/null 2>&1 && gnuplot plots.gp";
  if (std::system(cmd.c_str()) != 0) std::printf("  (gnuplot not available or failed: no PNG figures)\n");
}

// summary.txt (atomically) and the same on stdout.
void write_summary(const fs::path& dir, const std::string& text) {
  write_file_atomically(dir / "summary.txt", text);
  std::printf("%s", text.c_str());
}

void progress_line(double fraction) {
  static double next = 0;
  if (fraction >= next) {
    std::printf("  ... %3.0f %%\n", 100 * fraction);
    std::fflush(stdout);
    next = fraction + 0.1;
  }
}

// ---- step load ---------------------------------------------------------------------------

struct StepLoadOptions {
  double periods = 6;
  double width = 1.0;
  double height = 0;
  double conductivity = 0;
  std::string integrator = "midpoint";
};

int step_load(const Common& c, const StepLoadOptions& o) {
  StepLoadCase sc;
  sc.base = materials(c);
  sc.base.geometry.width = o.width;
  if (o.height > 0) sc.base.geometry.height = o.height;
  if (o.conductivity > 0) sc.base.soil.conductivity = o.conductivity;
  sc.periods = o.periods;
  const fs::path out = c.output;
  fs::create_directories(out);
  std::printf("step load: H = %g m, width %g m, dd = %g m, k = %g m/s, %s integrator, %g periods\n",
              sc.base.geometry.height, o.width, sc.base.geometry.spacing, sc.base.soil.conductivity,
              o.integrator.c_str(), o.periods);
  const StepLoadResult r = o.integrator == "verlet" ? run_step_load<VelocityVerlet>(sc, progress_line)
                                                    : run_step_load<Midpoint>(sc, progress_line);
  CsvWriter csv(out / "step_load.csv", {"time_s", "settlement_m", "p_base_pa", "p_mid_pa", "settlement_biot_m",
                                        "p_base_biot_pa", "p_mid_biot_pa"});
  for (const auto& x : r.samples)
    csv.add_row({x.time, x.settlement, x.p_base, x.p_mid, x.settlement_biot, x.p_base_biot, x.p_mid_biot});
  csv.write();
  const double err_p = r.base_pressure.frequency / r.f_ref - 1;
  const double err_s = r.settlement.frequency / r.f_ref - 1;
  std::ostringstream sum;
  sum << "c_u_m_s = " << r.c_u << "\nf_ref_hz = " << r.f_ref << "\np0_pa = " << r.p0
      << "\nf_base_pressure_hz = " << r.base_pressure.frequency << "\nf_base_pressure_error = " << err_p
      << "\nlog_decrement_base_pressure = " << r.base_pressure.log_decrement
      << "\nf_settlement_hz = " << r.settlement.frequency << "\nf_settlement_error = " << err_s
      << "\nlog_decrement_settlement = " << r.settlement.log_decrement
      << "\nbiot_bulk_log_decrement = " << r.bulk.log_decrement << "\np_base_max_over_p0 = " << r.p_base_max / r.p0
      << "\ndt_s = " << r.dt << "\ndt_binding = \"" << r.binding << "\"\nsteps = " << r.steps
      << "\nwall_s = " << r.wall_seconds << "\nparticles = " << r.particles << "\n";
  write_summary(out, sum.str());
  std::ostringstream g;
  g << "set datafile separator ','\nset terminal pngcairo size 1000,800 font ',11'\nset output 'step_load.png'\n"
    << "set multiplot layout 2,1 title 'Step load on a saturated column: SPH vs quasi-static Biot (f_ref = c_u/4H = "
    << r.f_ref << " Hz)'\nset xlabel 'time [s]'\nset key outside\n"
    << "set ylabel 'base pore pressure [kPa]'\nplot 'step_load.csv' using 1:($3/1e3) skip 1 with lines title 'SPH', "
       "'' using 1:($6/1e3) skip 1 with lines title 'Biot (quasi-static)'\n"
    << "set ylabel 'settlement [mm]'\nplot 'step_load.csv' using 1:($2*1e3) skip 1 with lines title 'SPH', '' using "
       "1:($5*1e3) skip 1 with lines title 'Biot (quasi-static)'\nunset multiplot\n";
  run_gnuplot(out, g.str(), c.plots);
  if (c.check && (std::abs(err_p) > 0.05 || std::abs(err_s) > 0.05)) {
    std::fprintf(stderr, "step-load: frequency error above 5 %%\n");
    return kRunFailed;
  }
  return 0;
}

// ---- geostatic + two-stage --------------------------------------------------------------

struct GeostaticOptions {
  double width = 2.0;
  double geostatic_time = 0.5;
  double consolidation_time = 5.0;
  std::string pressure_form = "difference";
};

int geostatic(const Common& c, const GeostaticOptions& o) {
  GeostaticCase gc;
  gc.base = materials(c);
  gc.base.numerics.gravity = 9.81;
  gc.base.geometry.width = o.width;
  gc.geostatic_time = o.geostatic_time;
  gc.consolidation_time = o.consolidation_time;
  gc.pressure_form =
      o.pressure_form == "sum" ? terms::PressureGradientForm::sum : terms::PressureGradientForm::difference;
  gc.profile_times.clear();
  for (double t : {0.1, 0.5, 1.0, 2.0, 5.0, 10.0})
    if (t <= o.consolidation_time + 1e-9) gc.profile_times.push_back(t);
  const fs::path out = c.output;
  fs::create_directories(out);
  std::printf("geostatic + two-stage: %g m x %g m, dd = %g m, stage 1 %g s, stage 2 %g s, %s-form pressure gradient\n",
              o.width, gc.base.geometry.height, gc.base.geometry.spacing, o.geostatic_time, o.consolidation_time,
              o.pressure_form.c_str());
  const GeostaticResult r = run_geostatic(gc, progress_line);
  CsvWriter csv(out / "profiles.csv", {"time_s", "depth_m", "p_excess_pa", "p_biot_pa"});
  for (const auto& p : r.profiles)
    for (std::size_t j = 0; j < p.depth.size(); ++j) csv.add_row({p.time, p.depth[j], p.p_excess[j], p.p_ref[j]});
  csv.write();
  CsvWriter plate(out / "plate.csv", {"time_s", "plate_stress_pa"});
  for (const auto& x : r.plate_history) plate.add_row({x[0], x[1]});
  plate.write();
  std::ostringstream sum;
  sum << "stage1_p_error = " << r.p_error << "\nstage1_sigma_v_error = " << r.sv_error
      << "\nstage1_k0_error = " << r.k0_error << "\nstage1_p_drift = " << r.p_drift
      << "\nstage1_max_displacement_m = " << r.displacement << "\nstage1_max_water_speed_m_s = " << r.water_speed
      << "\nstage1_displacement_over_self_weight_settlement = " << r.displacement / r.settle_scale << "\n";
  for (const auto& p : r.profiles) sum << "stage2_error_t" << p.time << " = " << p.worst << "\n";
  sum << "stage2_worst_late = " << r.worst_late << "\nsteps = " << r.steps << "\nwall_s = " << r.wall_seconds << "\n";
  write_summary(out, sum.str());
  std::ostringstream g;
  g << "set datafile separator ','\nset terminal pngcairo size 900,700 font ',11'\nset output 'profiles.png'\n"
    << "set title 'Two-stage run: excess pore pressure over the geostatic state, SPH (points) vs Biot (lines)'\n"
    << "set xlabel 'excess pore pressure [kPa]'\nset ylabel 'depth [m]'\nset yrange [*:*] reverse\nset key "
       "outside\nplot ";
  for (std::size_t k = 0; k < r.profiles.size(); ++k) {
    const double t = r.profiles[k].time;
    g << (k ? ", " : "") << "'profiles.csv' using ($1>" << t - 1e-3 << " && $1<" << t + 1e-3
      << " ? $3/1e3 : 1/0):2 skip 1 with points pt 7 lc " << k + 1 << " title 't = " << t << " s', '' using ($1>"
      << t - 1e-3 << " && $1<" << t + 1e-3 << " ? $4/1e3 : 1/0):2 skip 1 with lines lc " << k + 1 << " notitle";
  }
  g << "\n";
  run_gnuplot(out, g.str(), c.plots);
  if (c.check && (r.worst_late > 0.05 || r.p_error > 0.01 || r.sv_error > 0.01)) {
    std::fprintf(stderr, "geostatic: bound exceeded\n");
    return kRunFailed;
  }
  return 0;
}

// ---- seepage ---------------------------------------------------------------------------

struct SeepageOptions {
  double gradient = 0.5;
  bool relative = false;
  double end_time = 0.3;
  bool hold = false;
  bool heave = false;
  bool body_force = false;
};

// The seepage cases keep their own geometry and gravity; soil, water and CFL come from --materials.
void seepage_materials(const Common& c, ConsolidationScenario& base) {
  const ConsolidationScenario s = materials(c);
  base.soil = s.soil;
  base.water = s.water;
  base.numerics.cfl = s.numerics.cfl;
  if (c.spacing > 0) base.geometry.spacing = c.spacing;
}

int heave(const Common& c, const SeepageOptions&) {
  HeaveCase hc;
  seepage_materials(c, hc.base);
  const fs::path out = c.output;
  fs::create_directories(out);
  const HeaveResult r = run_heave(hc, progress_line);
  CsvWriter hist(out / "heave.csv", {"time_s", "gradient", "base_stress_pa", "lift_m", "flux_m_s"});
  for (const auto& x : r.history) hist.add_row({x.time, x.gradient, x.base_stress, x.lift, x.flux});
  hist.write();
  std::printf(
      "heave: i_c = %.4f; base stress reaches 0 at i = %.4f (%+.2f %% of i_c), lift-off (0.01 dd) at i = %.4f "
      "(%+.2f %%); base stress at the sweep start %.1f Pa vs %.1f Pa\n",
      r.i_c, r.onset_stress, 100 * (r.onset_stress / r.i_c - 1), r.onset_lift, 100 * (r.onset_lift / r.i_c - 1),
      r.base_stress_start, r.base_stress_start_ref);
  if (c.check && !(std::abs(r.onset_stress / r.i_c - 1) <= 0.05)) return kRunFailed;
  return 0;
}

// Fallback check, not the head-difference test: body-force-driven flux in a periodic box.
int body_force_darcy(const Common& c, const SeepageOptions& o) {
  BodyForceDarcyCase bc;
  seepage_materials(c, bc.base);
  bc.gradient = o.gradient;
  const BodyForceDarcyResult r = run_body_force_darcy(bc);
  std::printf(
      "FALLBACK (body force g i on the water, periodic box, held skeleton; not the head-difference test): "
      "q = %.5e m/s vs k i = %.5e (%+.3f %%)\n",
      r.flux, r.flux_ref, 100 * (r.flux / r.flux_ref - 1));
  if (c.check && std::abs(r.flux / r.flux_ref - 1) > 0.02) return kRunFailed;
  return 0;
}

int seepage(const Common& c, const SeepageOptions& o) {
  if (o.heave) return heave(c, o);
  if (o.body_force) return body_force_darcy(c, o);
  SeepageCase sc;
  seepage_materials(c, sc.base);
  sc.gradient = o.gradient;
  sc.relative = o.relative;
  sc.end_time = o.end_time;
  sc.hold_skeleton = o.hold;
  const fs::path out = c.output;
  fs::create_directories(out);
  const SeepageResult r = run_seepage(sc, progress_line);
  CsvWriter hist(out / "history.csv", {"time_s", "gradient", "flux_m_s", "base_stress_pa", "lift_m", "top_rise_m"});
  for (const auto& x : r.history) hist.add_row({x.time, x.gradient, x.flux, x.base_stress, x.lift, x.top_rise});
  hist.write();
  CsvWriter prof(out / "profile.csv", {"y_m", "p_excess_pa", "p_excess_ref_pa", "v_water_m_s"});
  for (const auto& x : r.profile) prof.add_row({x.y, x.p_excess, x.p_excess_ref, x.v_water});
  prof.write();
  std::printf(
      "seepage: i = %g (i_c = %g): q = %.5e m/s vs k i = %.5e (%+.2f %%); profile error %.2f %%, "
      "linearity %.2f %% (slope %.4f of gamma_w i); inflow %.5e, outflow %.5e m/s; base stress %.1f Pa vs %.1f Pa; "
      "lift %.3e m; heaved: %s\n",
      r.gradient, r.i_c, r.flux, r.flux_ref, 100 * (r.flux / r.flux_ref - 1), 100 * r.profile_error,
      100 * r.linearity_error, r.profile_slope, r.inflow, r.outflow, r.base_stress, r.base_stress_ref, r.lift,
      r.heaved() ? "yes" : "no");
  if (c.check && std::abs(r.flux / r.flux_ref - 1) > 0.02) return kRunFailed;
  return 0;
}

// ---- 3-D oedometer ----------------------------------------------------------------------

struct OedometerOptions {
  double width = 2.0;
  double end_time = 10.0;
};

int oedometer3d(const Common& c, const OedometerOptions& o) {
  Oedometer3DCase oc;
  oc.base = materials(c);
  oc.base.geometry.width = o.width;
  oc.end_time = o.end_time;
  oc.profile_times.clear();
  for (double t : {0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0})
    if (t <= o.end_time + 1e-9) oc.profile_times.push_back(t);
  const fs::path out = c.output;
  fs::create_directories(out);
  std::printf("3-D oedometer: %g m x %g m x %g m column, dd = %g m, %g s\n", o.width, o.width, oc.base.geometry.height,
              oc.base.geometry.spacing, o.end_time);
  const Oedometer3DResult r = run_oedometer3d(oc, progress_line);
  CsvWriter csv(out / "profiles.csv", {"time_s", "depth_m", "p_pa", "p_biot_pa"});
  for (const auto& p : r.profiles)
    for (std::size_t j = 0; j < p.depth.size(); ++j) csv.add_row({p.time, p.depth[j], p.p[j], p.p_ref[j]});
  csv.write();
  CsvWriter plate(out / "plate.csv", {"time_s", "plate_stress_pa", "plate_displacement_m"});
  for (const auto& x : r.history) plate.add_row({x[0], x[1], x[2]});
  plate.write();
  std::ostringstream sum;
  sum << "soil_particles = " << r.soil_particles << "\nwater_particles = " << r.water_particles << "\n";
  for (const auto& p : r.profiles) sum << "error_t" << p.time << " = " << p.worst << "\n";
  sum << "worst_late = " << r.worst_late << "\nworst_late_time_s = " << r.worst_late_time
      << "\nsettlement_m = " << r.settlement << "\nsettlement_biot_m = " << r.settlement_ref
      << "\nsettlement_error = " << r.settlement / r.settlement_ref - 1 << "\noutflow_m3 = " << r.outflow
      << "\noutflow_over_settlement_volume = " << r.outflow / (r.settlement * o.width * o.width)
      << "\nplate_stress_end_pa = " << r.history.back()[1] << "\ndt_s = " << r.dt << "\nsteps = " << r.steps
      << "\nwall_s = " << r.wall_seconds << "\n";
  write_summary(out, sum.str());
  std::ostringstream g;
  g << "set datafile separator ','\nset terminal pngcairo size 900,700 font ',11'\nset output 'profiles.png'\n"
    << "set title '3-D oedometer (" << o.width << " m x " << o.width << " m column, dd = " << oc.base.geometry.spacing
    << " m): pore pressure on the axis, SPH (points) vs 1-D Biot (lines)'\n"
    << "set xlabel 'pore pressure [kPa]'\nset ylabel 'depth [m]'\nset yrange [*:*] reverse\nset key outside\nplot ";
  for (std::size_t k = 0; k < r.profiles.size(); ++k) {
    const double t = r.profiles[k].time;
    g << (k ? ", " : "") << "'profiles.csv' using ($1>" << t - 1e-3 << " && $1<" << t + 1e-3
      << " ? $3/1e3 : 1/0):2 skip 1 with points pt 7 lc " << k + 1 << " title 't = " << t << " s', '' using ($1>"
      << t - 1e-3 << " && $1<" << t + 1e-3 << " ? $4/1e3 : 1/0):2 skip 1 with lines lc " << k + 1 << " notitle";
  }
  g << "\n";
  run_gnuplot(out, g.str(), c.plots);
  if (c.check && r.worst_late > 0.05) {
    std::fprintf(stderr, "oedometer-3d: pore pressure error above 5 %% of the load for t >= 0.5 s\n");
    return kRunFailed;
  }
  return 0;
}

// ---- Mandel ------------------------------------------------------------------------------

struct MandelOptions {
  double half_width = 0;
  double half_height = 0;
  double end_time = 6.0;
  double conductivity = 0;
  double ramp = -1;
  bool undrained_start = false;
};

int mandel(const Common& c, const MandelOptions& o) {
  MandelCase mc;
  if (!c.materials.empty()) {
    const ConsolidationScenario s = materials(c);
    mc.base.soil = s.soil;
    mc.base.water = s.water;
    mc.base.numerics = s.numerics;
    mc.base.load.stress = s.load.stress;
  } else if (c.threads > 0) {
    set_threads(c.threads);
  }
  if (c.spacing > 0) mc.base.geometry.spacing = c.spacing;
  if (o.half_width > 0) mc.base.geometry.width = o.half_width;
  if (o.half_height > 0) mc.base.geometry.height = o.half_height;
  if (o.conductivity > 0) mc.base.soil.conductivity = o.conductivity;
  if (o.ramp >= 0) mc.base.load.ramp_time = o.ramp;
  // The error is taken from the end of the ramp on (error_*_all: over the whole history).
  mc.compare_from = mc.base.load.ramp_time;
  mc.start_undrained = o.undrained_start;
  mc.end_time = o.end_time;
  const fs::path out = c.output;
  fs::create_directories(out);
  std::printf("Mandel: quarter %g m x %g m, dd = %g m, k = %g m/s, load %g Pa over %g s, %g s\n",
              mc.base.geometry.width, mc.base.geometry.height, mc.base.geometry.spacing, mc.base.soil.conductivity,
              mc.base.load.stress, mc.base.load.ramp_time, mc.end_time);
  const MandelResult r = run_mandel(mc, progress_line);
  CsvWriter csv(out / "history.csv",
                {"time_s", "p_centre_pa", "p_centre_mandel_pa", "p_half_pa", "p_half_mandel_pa", "plate_stress_pa"});
  for (const auto& x : r.samples)
    csv.add_row({x.time, x.p_centre, x.p_centre_ref, x.p_half, x.p_half_ref, x.plate_stress});
  csv.write();
  std::ostringstream sum;
  sum << "nu = " << r.nu << "\nnu_u = " << r.nu_u << "\nskempton_B = " << r.skempton
      << "\nconsolidation_m2_s = " << r.consolidation << "\np0_pa = " << r.p0
      << "\ncompare_from_s = " << mc.compare_from << "\nerror_centre = " << r.error_centre
      << "\nerror_centre_time_s = " << r.error_centre_time << "\nerror_half = " << r.error_half
      << "\nerror_half_time_s = " << r.error_half_time << "\nerror_centre_from_start = " << r.error_centre_all
      << "\nerror_half_from_start = " << r.error_half_all << "\npeak_sph_over_p0 = " << r.peak_sph
      << "\npeak_sph_time_s = " << r.peak_sph_time << "\npeak_reference_over_p0 = " << r.peak_ref
      << "\npeak_reference_time_s = " << r.peak_ref_time << "\npeak_step_series_over_p0 = " << r.peak_step
      << "\npeak_step_series_time_s = " << r.peak_step_time << "\nremoved_water_kg_per_m = " << r.removed_water
      << "\nparticles = " << r.particles << "\ndt_s = " << r.dt << "\nsteps = " << r.steps
      << "\nwall_s = " << r.wall_seconds << "\n";
  write_summary(out, sum.str());
  std::ostringstream g;
  g << "set datafile separator ','\nset terminal pngcairo size 1000,700 font ',11'\nset output 'mandel.png'\n"
    << "set title \"Mandel's problem: pore pressure / p0 (p0 = " << r.p0 << " Pa), SPH vs series (Duhamel over the "
    << "measured plate stress)\"\nset xlabel 'time [s]'\nset ylabel 'p / p0'\nset key outside\n"
    << "plot 'history.csv' using 1:($2/" << r.p0 << ") skip 1 with lines lw 2 title 'SPH, centre', '' using 1:($3/"
    << r.p0 << ") skip 1 with lines dt 2 lw 2 title 'Mandel, centre', '' using 1:($4/" << r.p0
    << ") skip 1 with lines lw 2 title 'SPH, x = a/2', '' using 1:($5/" << r.p0
    << ") skip 1 with lines dt 2 lw 2 title 'Mandel, x = a/2'\n";
  run_gnuplot(out, g.str(), c.plots);
  if (c.check && std::max(r.error_centre, r.error_half) > 0.05) {
    std::fprintf(stderr, "mandel: pore pressure error above 5 %% of p0\n");
    return kRunFailed;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sphmix verification suite: classical solutions beyond the paper's consolidation case"};
  app.require_subcommand(1);
  Common c;
  auto common = [&c](CLI::App* sub) {
    sub->add_option("--materials", c.materials, "Consolidation scenario TOML supplying soil, water and numerics")
        ->check(CLI::ExistingFile);
    sub->add_option("-o,--output", c.output, "Output directory");
    sub->add_option("--spacing", c.spacing, "Particle spacing [m]")->check(CLI::PositiveNumber);
    sub->add_option("--threads", c.threads, "Worker threads (0 = all)")->check(CLI::NonNegativeNumber);
    sub->add_flag("!--no-plots", c.plots, "Do not run gnuplot");
    sub->add_flag("--check", c.check, "Exit with status 3 if the case's bound is exceeded");
  };
  StepLoadOptions sl;
  auto* step = app.add_subcommand("step-load", "Sudden load on a saturated column: ringing at c_u/(4H)");
  common(step);
  step->add_option("--periods", sl.periods, "Simulated time in periods of c_u/(4H)")->check(CLI::PositiveNumber);
  step->add_option("--width", sl.width, "Column width [m]")->check(CLI::PositiveNumber);
  step->add_option("--height", sl.height, "Column height H [m] (default: the scenario's)")->check(CLI::PositiveNumber);
  step->add_option("--conductivity", sl.conductivity, "Hydraulic conductivity k [m/s]")->check(CLI::PositiveNumber);
  step->add_option("--integrator", sl.integrator, "midpoint or verlet")->check(CLI::IsMember({"midpoint", "verlet"}));
  GeostaticOptions geo;
  auto* gsub = app.add_subcommand("geostatic", "Geostatic rest under gravity, then the load on the equilibrated state");
  common(gsub);
  gsub->add_option("--width", geo.width, "Layer width [m]")->check(CLI::PositiveNumber);
  gsub->add_option("--geostatic-time", geo.geostatic_time, "Stage 1 length [s]")->check(CLI::PositiveNumber);
  gsub->add_option("--consolidation-time", geo.consolidation_time, "Stage 2 length [s]")->check(CLI::PositiveNumber);
  gsub->add_option("--pressure-form", geo.pressure_form, "Water pressure gradient: difference (default) or sum")
      ->check(CLI::IsMember({"difference", "sum"}));
  SeepageOptions sp;
  auto* seep = app.add_subcommand("seepage",
                                  "Darcy seepage through a column with a head difference (inflow buffer); "
                                  "--heave sweeps the gradient past i_c; --body-force runs the periodic fallback");
  common(seep);
  seep->add_option("--gradient", sp.gradient, "Hydraulic gradient i")->check(CLI::PositiveNumber);
  seep->add_flag("--relative", sp.relative, "The gradient is a multiple of i_c");
  seep->add_option("--end-time", sp.end_time, "Simulated time [s]")->check(CLI::PositiveNumber);
  seep->add_flag("--hold-skeleton", sp.hold, "Kinematically fixed skeleton");
  seep->add_flag("--heave", sp.heave, "Sweep the gradient from 0.85 to 1.15 i_c and detect heave");
  seep->add_flag("--body-force", sp.body_force,
                 "Fallback check: periodic box, water driven by the body force g i (not a head difference)");
  OedometerOptions oe;
  auto* oed = app.add_subcommand("oedometer-3d",
                                 "The consolidation case in a 3-D column (free-slip walls, servo porous "
                                 "Plate<3>) against 1-D Biot");
  common(oed);
  oed->add_option("--width", oe.width, "Side of the square cross-section [m]")->check(CLI::PositiveNumber);
  oed->add_option("--end-time", oe.end_time, "Simulated time [s]")->check(CLI::PositiveNumber);
  MandelOptions mo;
  auto* man = app.add_subcommand("mandel",
                                 "Mandel's problem (plane strain, servo plates, drained free sides) against "
                                 "the Mandel series");
  common(man);
  man->add_option("--half-width", mo.half_width, "Half-width a [m] (default 5)")->check(CLI::PositiveNumber);
  man->add_option("--half-height", mo.half_height, "Half-height b [m] (default 0.5)")->check(CLI::PositiveNumber);
  man->add_option("--end-time", mo.end_time, "Simulated time [s]")->check(CLI::PositiveNumber);
  man->add_option("--conductivity", mo.conductivity, "Hydraulic conductivity k [m/s] (default 2e-3)")
      ->check(CLI::PositiveNumber);
  man->add_option("--ramp", mo.ramp, "Smooth load ramp duration [s] (default 0.75)")->check(CLI::NonNegativeNumber);
  man->add_flag("--undrained-start", mo.undrained_start, "Start from Mandel's undrained t = 0+ state");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kBadInput;
  }
  try {
    if (*step) return step_load(c, sl);
    if (*gsub) return geostatic(c, geo);
    if (*seep) return seepage(c, sp);
    if (*oed) return oedometer3d(c, oe);
    if (*man) return mandel(c, mo);
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "verification: bad input: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "verification: run failed: %s\n", e.what());
    return kRunFailed;
  }
  return 0;
}
