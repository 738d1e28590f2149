// sphmix verification suite beyond the paper (docs/validation.md, "Verification suite"): each
// subcommand runs one classical problem, writes its time series as CSV, a summary and PNG
// figures (through gnuplot, when it is on the PATH), and compares with the reference solution
// computed from the formulas of physics.md §4.
//
//   verification step-load [--spacing 0.25] [--periods 10] [--integrator verlet] -o DIR
//   verification seepage   ...
//
// Materials and numerics come from a consolidation scenario file (`--materials FILE.toml`,
// default: the paper's values), so every case can be rerun with other soils or water.
// Exit codes: 0 success, 2 bad input, 3 the run failed or a --check bound was exceeded.
#include <sphmix/io/atomic_file.hpp>
#include <sphmix/io/csv.hpp>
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
  write_file_atomically(out / "summary.txt", sum.str());
  std::printf("%s", sum.str().c_str());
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kBadInput;
  }
  try {
    if (*step) return step_load(c, sl);
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "verification: bad input: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "verification: run failed: %s\n", e.what());
    return kRunFailed;
  }
  return 0;
}
