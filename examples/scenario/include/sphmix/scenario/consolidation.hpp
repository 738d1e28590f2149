#pragma once
/// \file
/// The 2-D consolidation scenario (the paper's case: a 20 m × 10 m saturated layer loaded by
/// 15 kPa through a servo-controlled, drained top plate) as a plain struct with the paper's
/// values as defaults, and its TOML form.
///
/// Every member has a key `<table>.<key>` (SI units); the tables are [geometry], [soil],
/// [water], [load], [walls], [numerics] and [output]. A missing key keeps its default; an
/// unknown key or table, a value of the wrong type or out of its range throws ScenarioError
/// naming the file, the line:column, the key, the value and the allowed range.
///
/// Requires toml++ (v3, <toml++/toml.h>). It works header-only as it stands; when linking the
/// Debian/meson shared library, compile with its flags (TOML_HEADER_ONLY=0 TOML_SHARED_LIB=1,
/// which the CMake target tomlplusplus::tomlplusplus adds). Exceptions may be on or off in
/// toml++; this header itself throws ScenarioError.

#include <sphmix/boundary/mirror_wall.hpp>
#include <sphmix/scenario/error.hpp>
#include <sphmix/scenario/toml_text.hpp>
#include <sphmix/setup/materials.hpp>
#include <sphmix/step/stepping.hpp>

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace sphmix {

/// numerics.drained_ghosts: what the soil ghosts at the drained plate continue. `automatic`
/// ("auto") leaves it to the set-up, which picks from the materials and the time step
/// (pick_drained_ghosts in consolidation_setup.hpp); the others fix DrainedGhosts.
enum class DrainedGhostsSetting { automatic, effective_stress, total_stress };

/// The consolidation case. Defaults are the paper's values.
struct ConsolidationScenario {
  struct Geometry {
    double width = 20.0;           ///< geometry.width: layer width [m]
    double height = 10.0;          ///< geometry.height: layer height [m]
    double spacing = 0.5;          ///< geometry.spacing: particle spacing Δd [m]
    double smoothing_ratio = 1.2;  ///< geometry.smoothing_ratio: h/Δd [-]
    bool operator==(const Geometry&) const = default;
  };
  /// [soil] and [water]: soil.lambda, soil.shear_modulus, soil.grain_density, soil.porosity,
  /// soil.conductivity; water.density, water.sound_speed, water.viscosity (setup/materials.hpp).
  using Soil = SoilMaterial;
  using Water = WaterMaterial;
  struct Load {
    double stress = 15e3;              ///< load.stress: target plate stress σ [Pa], compressive
    double servo_gain = 0.0;           ///< load.servo_gain: α_cs; 0 = chosen automatically
    double ramp_time = 0.0;            ///< load.ramp_time: target ramps 0 → σ over this [s]; 0 = step
    double penetration_factor = 0.01;  ///< load.penetration_factor: ς ∈ [0, 1)
    double friction = 0.0;             ///< load.friction: plate–soil Coulomb coefficient ξ
    double plate_gap = 0.0;            ///< load.plate_gap: initial gap above the layer [m], in [0, Δd/2)
    bool operator==(const Load&) const = default;
  };
  struct Walls {
    Slip slip = Slip::free;  ///< walls.slip: "free" or "none" (no-slip) side and base walls
    bool operator==(const Walls&) const = default;
  };
  struct Numerics {
    double cfl = 0.25;                                               ///< numerics.cfl: Courant number C ∈ (0, 0.5]
    IntegratorKind integrator = IntegratorKind::velocity_verlet;     ///< numerics.integrator: "verlet" | "midpoint"
    double end_time = 10.0;                                          ///< numerics.end_time [s]
    terms::DragIntegration drag = terms::DragIntegration::implicit;  ///< numerics.drag: "implicit" | "explicit"
    double density_diffusion = 0.1;                                  ///< numerics.density_diffusion: δ [-]
    terms::DiffusionForm diffusion_form =
        terms::DiffusionForm::antuono;  ///< numerics.diffusion_form: "antuono" | "paper"
    double gravity = 0.0;               ///< numerics.gravity: downward magnitude g [m/s²]
    double time_step = 0.0;             ///< numerics.time_step: fixed requested Δt [s]; 0 = adaptive
    int threads = 0;                    ///< numerics.threads: 0 = automatic (one per 500 particles, at most all cores)
    /// numerics.drained_ghosts: "auto" | "effective" | "total"
    DrainedGhostsSetting drained_ghosts = DrainedGhostsSetting::automatic;
    bool operator==(const Numerics&) const = default;
  };
  struct Output {
    std::string directory = "consolidation-output";                             ///< output.directory
    std::vector<double> profile_times = {0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0};  ///< output.profile_times [s]
    double profile_spacing = 0.5;      ///< output.profile_spacing: sampling interval along depth [m]
    double vtu_interval = 0.5;         ///< output.vtu_interval: time between VTU snapshots [s]
    double history_interval = 0.01;    ///< output.history_interval: time between history rows [s]
    double checkpoint_interval = 0.0;  ///< output.checkpoint_interval: simulated time between checkpoints [s]; 0 = none
    bool operator==(const Output&) const = default;
  };

  Geometry geometry;
  Soil soil;
  Water water;
  Load load;
  Walls walls;
  Numerics numerics;
  Output output;

  bool operator==(const ConsolidationScenario&) const = default;

  /// K_f/(n M) that near_incompressible() guarantees (physics.md §2).
  static constexpr double near_incompressible_stiffness_ratio = 20.0;

  /// Poisson's ratio ν = λ / (2(λ + G)).
  [[nodiscard]] double poisson_ratio() const { return soil.poisson_ratio(); }
  /// Constrained (oedometric, P-wave) modulus M = λ + 2G [Pa].
  [[nodiscard]] double constrained_modulus() const { return soil.constrained_modulus(); }
  /// Water bulk modulus K_f = ρ̃_f0 c_f² [Pa].
  [[nodiscard]] double water_bulk_modulus() const { return water.bulk_modulus(); }
  /// K_f / (n M): how close the mixture is to incompressible constituents (Terzaghi).
  [[nodiscard]] double stiffness_ratio() const { return sphmix::stiffness_ratio(soil, water); }
  /// Smoothing length h = smoothing_ratio · Δd [m].
  [[nodiscard]] double smoothing_length() const { return geometry.smoothing_ratio * geometry.spacing; }
  /// Target plate stress σ_g(t) [Pa]: linear ramp over load.ramp_time, then constant.
  [[nodiscard]] double target_stress(double t) const {
    if (t <= 0.0) return load.ramp_time > 0.0 ? 0.0 : load.stress;
    if (load.ramp_time > 0.0 && t < load.ramp_time) return load.stress * t / load.ramp_time;
    return load.stress;
  }

  /// Smallest sound speed with K_f/(n M) >= ratio, c_f = √(ratio · n M / ρ̃_f0), rounded up
  /// to a tidy number (a multiple of half a power of ten: 383.9 → 400).
  [[nodiscard]] double sound_speed_for_stiffness_ratio(double ratio) const {
    const double c = std::sqrt(ratio * soil.porosity * constrained_modulus() / water.density);
    const double step = 0.5 * std::pow(10.0, std::floor(std::log10(c)));
    return std::ceil(c / step * (1.0 - 1e-12)) * step;
  }

  /// The paper's case with c_f raised so that K_f/(n M) >= 20 (400 m/s for the paper's soil),
  /// approaching Terzaghi's incompressible constituents.
  [[nodiscard]] static ConsolidationScenario near_incompressible() {
    ConsolidationScenario s;
    s.water.sound_speed = s.sound_speed_for_stiffness_ratio(near_incompressible_stiffness_ratio);
    // The stiffer column's loading transient needs the midpoint scheme's damping: under
    // velocity Verlet its error at 0.5 s is 8 % of the load (docs/validation.md).
    s.numerics.integrator = IntegratorKind::midpoint;
    return s;
  }
};

namespace detail::scenario {

template <class E>
struct EnumName {
  std::string_view name;
  E value;
};

inline constexpr std::array<EnumName<Slip>, 2> slip_names{{{"free", Slip::free}, {"none", Slip::none}}};
inline constexpr std::array<EnumName<terms::DragIntegration>, 2> drag_names{
    {{"implicit", terms::DragIntegration::implicit}, {"explicit", terms::DragIntegration::explicit_}}};
inline constexpr std::array<EnumName<terms::DiffusionForm>, 2> diffusion_names{
    {{"antuono", terms::DiffusionForm::antuono}, {"paper", terms::DiffusionForm::paper}}};
inline constexpr std::array<EnumName<DrainedGhostsSetting>, 3> drained_ghost_names{
    {{"auto", DrainedGhostsSetting::automatic},
     {"effective", DrainedGhostsSetting::effective_stress},
     {"total", DrainedGhostsSetting::total_stress}}};
inline constexpr std::array<EnumName<IntegratorKind>, 2> integrator_names{
    {{"verlet", IntegratorKind::velocity_verlet}, {"midpoint", IntegratorKind::midpoint}}};

inline constexpr const auto& names_of(Slip) { return slip_names; }
inline constexpr const auto& names_of(terms::DragIntegration) { return drag_names; }
inline constexpr const auto& names_of(terms::DiffusionForm) { return diffusion_names; }
inline constexpr const auto& names_of(IntegratorKind) { return integrator_names; }
inline constexpr const auto& names_of(DrainedGhostsSetting) { return drained_ghost_names; }

template <class E>
concept ScenarioEnum = requires(E e) { names_of(e); };

template <ScenarioEnum E>
std::string_view enum_name(E e) {
  for (const auto& n : names_of(e)) {
    if (n.value == e) return n.name;
  }
  return "?";
}

/// The tables, in file order, with a one-line description.
struct TableInfo {
  std::string_view name;
  std::string_view comment;
};
inline constexpr std::array<TableInfo, 7> tables{{
    {"geometry", "Layer and lattice."},
    {"soil", "Soil skeleton (linear elastic) and permeability."},
    {"water", "Pore water (Tait equation of state on the intrinsic density)."},
    {"load", "Servo-controlled, drained (porous) top plate."},
    {"walls", "Side and base walls (impermeable mirror walls)."},
    {"numerics", "Time integration and stabilisation."},
    {"output", "What is written where."},
}};

/// Calls f(table, key, member, comment) for every field, in file order.
template <class S, class F>
void for_each_field(S& s, F&& f) {
  f("geometry", "width", s.geometry.width, "layer width [m]");
  f("geometry", "height", s.geometry.height, "layer height [m]");
  f("geometry", "spacing", s.geometry.spacing, "particle spacing [m]; width and height are whole multiples");
  f("geometry", "smoothing_ratio", s.geometry.smoothing_ratio, "h / spacing [-]");
  f("soil", "lambda", s.soil.lambda, "Lame's lambda [Pa]; with G, Poisson's ratio in (-1, 0.5)");
  f("soil", "shear_modulus", s.soil.shear_modulus, "shear modulus G [Pa], > 0");
  f("soil", "grain_density", s.soil.grain_density, "intrinsic grain density [kg/m^3], > 0");
  f("soil", "porosity", s.soil.porosity, "initial porosity n0, in (0, 1)");
  f("soil", "conductivity", s.soil.conductivity, "hydraulic conductivity k [m/s], > 0");
  f("water", "density", s.water.density, "intrinsic reference density [kg/m^3], > 0");
  f("water", "sound_speed", s.water.sound_speed, "c_f [m/s], > 0; bulk modulus K_f = density * c_f^2");
  f("water", "viscosity", s.water.viscosity, "dynamic viscosity [Pa s], >= 0");
  f("load", "stress", s.load.stress, "target plate stress [Pa], compressive, >= 0");
  f("load", "servo_gain", s.load.servo_gain, "servo gain alpha_cs, >= 0; 0 = chosen automatically");
  f("load", "ramp_time", s.load.ramp_time, "target ramps linearly from 0 over this time [s]; 0 = step");
  f("load", "penetration_factor", s.load.penetration_factor, "allowed penetration fraction, in [0, 1)");
  f("load", "friction", s.load.friction, "plate-soil Coulomb friction coefficient, >= 0");
  f("load", "plate_gap", s.load.plate_gap, "initial gap between the layer and the plate [m], in [0, spacing/2)");
  f("walls", "slip", s.walls.slip, "\"free\" (free-slip, 1-D oedometric) or \"none\" (no-slip)");
  f("numerics", "cfl", s.numerics.cfl, "Courant number on the coupled fast wave, in (0, 0.5]");
  f("numerics", "integrator", s.numerics.integrator,
    "time integration: \"verlet\" (velocity Verlet, one rate evaluation per step) or \"midpoint\" (two; damps "
    "the loading transient more)");
  f("numerics", "end_time", s.numerics.end_time, "simulated time [s], > 0");
  f("numerics", "drag", s.numerics.drag, "Darcy drag integration: \"implicit\" or \"explicit\"");
  f("numerics", "density_diffusion", s.numerics.density_diffusion, "delta-SPH coefficient delta, >= 0");
  f("numerics", "diffusion_form", s.numerics.diffusion_form, "delta-SPH form: \"antuono\" or \"paper\"");
  f("numerics", "gravity", s.numerics.gravity, "gravitational acceleration, downward [m/s^2], >= 0");
  f("numerics", "time_step", s.numerics.time_step, "fixed time step [s], >= 0; 0 = adaptive");
  f("numerics", "threads", s.numerics.threads,
    "worker threads, >= 0; 0 = automatic (one per 500 particles, at most all cores)");
  f("numerics", "drained_ghosts", s.numerics.drained_ghosts,
    "what the soil ghosts at the drained plate continue: \"auto\" (the total stress where soil.conductivity is "
    "below the implicit drag's leak conductivity, else the effective stress), \"effective\" or \"total\" "
    "(docs/validation.md, \"Low permeability\")");
  f("output", "directory", s.output.directory, "output directory (relative to the working directory)");
  f("output", "profile_times", s.output.profile_times, "times of depth profiles [s], increasing, in [0, end_time]");
  f("output", "profile_spacing", s.output.profile_spacing, "sampling interval of the profiles along depth [m], > 0");
  f("output", "vtu_interval", s.output.vtu_interval, "time between VTU snapshots [s], > 0");
  f("output", "history_interval", s.output.history_interval, "time between history rows [s], > 0");
  f("output", "checkpoint_interval", s.output.checkpoint_interval,
    "simulated time between checkpoints [s], >= 0; 0 = none");
}

inline std::string describe_range(bool lo_open, double lo, double hi, bool hi_open) {
  return std::string(lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + (hi_open ? ")" : "]");
}

/// Throws unless lo </<= v </<= hi (NaN fails).
inline void check_range(const std::string& key, double v, bool lo_open, double lo, double hi, bool hi_open) {
  const bool lo_ok = lo_open ? v > lo : v >= lo;
  const bool hi_ok = hi_open ? v < hi : v <= hi;
  if (!(lo_ok && hi_ok) || std::isnan(v)) {
    throw ScenarioError(
        key + " = " + format_number(v) + " is outside the allowed range " + describe_range(lo_open, lo, hi, hi_open),
        key);
  }
}

inline constexpr double inf = std::numeric_limits<double>::infinity();
inline void check_positive(const std::string& key, double v) { check_range(key, v, true, 0.0, inf, true); }
inline void check_non_negative(const std::string& key, double v) { check_range(key, v, false, 0.0, inf, true); }

inline void check_multiple(const std::string& key, double length, double spacing) {
  const double cells = length / spacing;
  const double whole = std::round(cells);
  if (!(whole >= 1.0) || !(std::abs(cells - whole) <= 1e-9 * std::max(1.0, cells))) {
    throw ScenarioError(key + " = " + format_number(length) + " is not a whole multiple of geometry.spacing = " +
                            format_number(spacing) + " (" + format_number(cells) +
                            " spacings; allowed: N * spacing with N >= 1 an integer, within 1e-9)",
                        key);
  }
}

}  // namespace detail::scenario

/// Checks every value against its allowed range; throws ScenarioError naming the key, the
/// value and the range. A fixed numerics.time_step is only required to be >= 0 here: the
/// solver checks it against the stability limit.
inline void validate(const ConsolidationScenario& s) {
  using namespace detail::scenario;
  // [geometry]
  check_positive("geometry.spacing", s.geometry.spacing);
  check_positive("geometry.width", s.geometry.width);
  check_positive("geometry.height", s.geometry.height);
  check_positive("geometry.smoothing_ratio", s.geometry.smoothing_ratio);
  check_multiple("geometry.width", s.geometry.width, s.geometry.spacing);
  check_multiple("geometry.height", s.geometry.height, s.geometry.spacing);
  // [soil]
  check_positive("soil.shear_modulus", s.soil.shear_modulus);
  {
    const double g = s.soil.shear_modulus;
    const double nu = s.poisson_ratio();
    // ν ∈ (−1, 0.5) ⇔ λ > −2G/3 (bulk modulus K > 0) for G > 0.
    if (!std::isfinite(s.soil.lambda) || !(nu > -1.0 && nu < 0.5)) {
      throw ScenarioError(
          "soil.lambda = " + format_number(s.soil.lambda) + " with soil.shear_modulus = " + format_number(g) +
              " gives Poisson's ratio lambda/(2(lambda + G)) = " + format_number(nu) +
              ", outside the allowed range (-1, 0.5) (needs lambda > -2G/3 = " + format_number(-2.0 * g / 3.0) + ")",
          "soil.lambda");
    }
  }
  check_positive("soil.grain_density", s.soil.grain_density);
  check_range("soil.porosity", s.soil.porosity, true, 0.0, 1.0, true);
  check_positive("soil.conductivity", s.soil.conductivity);
  // [water]
  check_positive("water.density", s.water.density);
  check_positive("water.sound_speed", s.water.sound_speed);
  check_non_negative("water.viscosity", s.water.viscosity);
  // [load]
  check_non_negative("load.stress", s.load.stress);
  check_non_negative("load.servo_gain", s.load.servo_gain);
  check_non_negative("load.ramp_time", s.load.ramp_time);
  check_range("load.penetration_factor", s.load.penetration_factor, false, 0.0, 1.0, true);
  check_non_negative("load.friction", s.load.friction);
  {
    // The servo moves the plate only while some soil lies within one spacing of it, and the
    // top row's extent reaches geometry.height: a plate starting more than half a spacing
    // above the layer never finds it, one starting inside the layer overlaps it.
    const double g = s.load.plate_gap;
    const double reach = 0.5 * s.geometry.spacing;
    if (!(g >= 0.0 && g < reach)) {
      throw ScenarioError("load.plate_gap = " + format_number(g) +
                              " puts the plate at y = " + format_number(s.geometry.height + g) +
                              ", outside the allowed range " + describe_range(false, 0.0, reach, true) +
                              " (the plate must start at the layer's top y = " + format_number(s.geometry.height) +
                              " or less than half a spacing above it; " +
                              "geometry.spacing = " + format_number(s.geometry.spacing) + ")",
                          "load.plate_gap");
    }
  }
  // [numerics]
  check_range("numerics.cfl", s.numerics.cfl, true, 0.0, 0.5, false);
  check_positive("numerics.end_time", s.numerics.end_time);
  check_non_negative("numerics.density_diffusion", s.numerics.density_diffusion);
  check_non_negative("numerics.gravity", s.numerics.gravity);
  check_non_negative("numerics.time_step", s.numerics.time_step);
  if (s.numerics.threads < 0) {
    throw ScenarioError(
        "numerics.threads = " + std::to_string(s.numerics.threads) +
            " is outside the allowed range [0, inf) (0 = automatic: one per 500 particles, at most all cores)",
        "numerics.threads");
  }
  // [output]
  if (s.output.directory.empty()) {
    throw ScenarioError("output.directory = \"\" is not allowed (must be a non-empty path)", "output.directory");
  }
  const auto& times = s.output.profile_times;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const std::string key = "output.profile_times[" + std::to_string(k) + "]";
    if (!(times[k] >= 0.0 && times[k] <= s.numerics.end_time)) {
      throw ScenarioError(key + " = " + format_number(times[k]) + " is outside the allowed range [0, " +
                              format_number(s.numerics.end_time) + "] ([0, numerics.end_time])",
                          key);
    }
    if (k > 0 && !(times[k] > times[k - 1])) {
      throw ScenarioError(key + " = " + format_number(times[k]) + " is not after output.profile_times[" +
                              std::to_string(k - 1) + "] = " + format_number(times[k - 1]) +
                              " (allowed: strictly increasing times)",
                          key);
    }
  }
  check_positive("output.profile_spacing", s.output.profile_spacing);
  check_positive("output.vtu_interval", s.output.vtu_interval);
  check_positive("output.history_interval", s.output.history_interval);
  check_non_negative("output.checkpoint_interval", s.output.checkpoint_interval);
}

namespace detail::scenario {

inline ScenarioError node_error(std::string_view source, const toml::node& n, const std::string& key,
                                const std::string& what) {
  return ScenarioError(location(source, n.source()) + ": " + key + " " + what, key);
}

inline double read_number(std::string_view source, const toml::node& n, const std::string& key) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) return f->get();
  throw node_error(source, n, key, "= " + node_text(n) + ": expected a number, got " + type_name(n));
}

inline void read_into(std::string_view source, const toml::node& n, const std::string& key, double& out) {
  out = read_number(source, n, key);
}

inline void read_into(std::string_view source, const toml::node& n, const std::string& key, int& out) {
  const auto* i = n.as_integer();
  if (!i) throw node_error(source, n, key, "= " + node_text(n) + ": expected an integer, got " + type_name(n));
  const std::int64_t v = i->get();
  if (v < 0 || v > std::numeric_limits<int>::max()) {
    throw node_error(source, n, key,
                     "= " + std::to_string(v) + " is outside the allowed range [0, " +
                         std::to_string(std::numeric_limits<int>::max()) + "]");
  }
  out = static_cast<int>(v);
}

inline void read_into(std::string_view source, const toml::node& n, const std::string& key, std::string& out) {
  const auto* s = n.as_string();
  if (!s) throw node_error(source, n, key, "= " + node_text(n) + ": expected a string, got " + type_name(n));
  out = s->get();
}

inline void read_into(std::string_view source, const toml::node& n, const std::string& key, std::vector<double>& out) {
  const auto* a = n.as_array();
  if (!a) throw node_error(source, n, key, "= " + node_text(n) + ": expected an array of numbers, got " + type_name(n));
  out.clear();
  for (std::size_t k = 0; k < a->size(); ++k) {
    out.push_back(read_number(source, *a->get(k), key + "[" + std::to_string(k) + "]"));
  }
}

template <ScenarioEnum E>
void read_into(std::string_view source, const toml::node& n, const std::string& key, E& out) {
  const auto& names = names_of(out);
  std::string allowed;
  std::vector<std::string_view> list;
  for (const auto& nm : names) {
    allowed += (allowed.empty() ? "" : ", ") + toml_string(nm.name);
    list.push_back(nm.name);
  }
  const auto* s = n.as_string();
  if (!s) {
    throw node_error(source, n, key,
                     "= " + node_text(n) + ": expected a string, one of " + allowed + ", got " + type_name(n));
  }
  for (const auto& nm : names) {
    if (nm.name == s->get()) {
      out = nm.value;
      return;
    }
  }
  throw node_error(source, n, key,
                   "= " + toml_string(s->get()) + " is not one of the allowed values " + allowed + " (did you mean " +
                       toml_string(nearest(s->get(), list)) + "?)");
}

}  // namespace detail::scenario

/// Parses a scenario from TOML text; source_name names it in messages (usually the file).
/// Missing keys keep the paper's defaults; the result is validated.
inline ConsolidationScenario parse_consolidation_scenario(std::string_view text, std::string_view source_name) {
  using namespace detail::scenario;
  const std::string ascii = ascii_toml(text, source_name);
  toml::table root;
#if TOML_EXCEPTIONS
  try {
    root = toml::parse(ascii, source_name);
  } catch (const toml::parse_error& e) {
    throw ScenarioError(location(source_name, e.source()) + ": TOML syntax error: " + std::string(e.description()));
  }
#else
  {
    toml::parse_result res = toml::parse(ascii, source_name);
    if (!res) {
      throw ScenarioError(location(source_name, res.error().source()) +
                          ": TOML syntax error: " + std::string(res.error().description()));
    }
    root = std::move(res).table();
  }
#endif

  // Unknown tables and keys.
  std::vector<std::string> table_names;
  std::vector<std::string> qualified;
  for (const auto& t : tables) table_names.emplace_back(t.name);
  {
    ConsolidationScenario probe;
    for_each_field(probe, [&](std::string_view t, std::string_view k, auto&, std::string_view) {
      qualified.push_back(std::string(t) + "." + std::string(k));
    });
  }
  for (auto&& [tkey, tnode] : root) {
    const std::string tname(tkey.str());
    const bool known = std::find(table_names.begin(), table_names.end(), tname) != table_names.end();
    if (!known) {
      if (tnode.is_table()) {
        throw ScenarioError(location(source_name, tkey.source()) + ": unknown table '" + tname + "' (did you mean '" +
                                nearest(tname, table_names) + "'?)",
                            tname);
      }
      // A key at the top level: suggest the nearest table-qualified key by its leaf name.
      std::string best;
      std::size_t best_d = std::numeric_limits<std::size_t>::max();
      for (const auto& q : qualified) {
        const std::size_t d = levenshtein(tname, std::string_view(q).substr(q.find('.') + 1));
        if (d < best_d) {
          best_d = d;
          best = q;
        }
      }
      throw ScenarioError(location(source_name, tkey.source()) + ": unknown top-level key '" + tname +
                              "' (did you mean '" + best + "'?)",
                          tname);
    }
    const auto* tbl = tnode.as_table();
    if (!tbl) {
      throw ScenarioError(
          location(source_name, tnode.source()) + ": '" + tname + "' must be a table, got " + type_name(tnode), tname);
    }
    std::vector<std::string> keys;
    for (const auto& q : qualified) {
      if (q.compare(0, tname.size() + 1, tname + ".") == 0) keys.push_back(q.substr(tname.size() + 1));
    }
    for (auto&& [k, v] : *tbl) {
      (void)v;
      const std::string kname(k.str());
      if (std::find(keys.begin(), keys.end(), kname) == keys.end()) {
        throw ScenarioError(location(source_name, k.source()) + ": unknown key '" + tname + "." + kname +
                                "' (did you mean '" + tname + "." + nearest(kname, keys) + "'?)",
                            tname + "." + kname);
      }
    }
  }

  ConsolidationScenario s;
  for_each_field(s, [&](std::string_view t, std::string_view k, auto& member, std::string_view) {
    const auto* tbl = root[t].as_table();
    if (!tbl) return;
    const toml::node* n = tbl->get(k);
    if (!n) return;
    read_into(source_name, *n, std::string(t) + "." + std::string(k), member);
  });

  try {
    validate(s);
  } catch (const ScenarioError& e) {
    // Point at the key; if the file does not set it, at the key it was checked against.
    const toml::node* n = e.key().empty() ? nullptr : toml::at_path(root, e.key()).node();
    std::string_view related;
    if (e.key() == "geometry.width" || e.key() == "geometry.height") related = "geometry.spacing";
    if (e.key() == "soil.lambda") related = "soil.shear_modulus";
    if (e.key() == "load.plate_gap") related = "geometry.spacing";
    if (e.key().rfind("output.profile_times[", 0) == 0) related = "numerics.end_time";
    if (!n && !related.empty()) n = toml::at_path(root, related).node();
    const std::string where = n ? location(source_name, n->source()) : std::string(source_name);
    throw ScenarioError(where + ": " + e.what(), e.key());
  }
  return s;
}

/// Reads and parses a scenario file.
inline ConsolidationScenario read_consolidation_scenario(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ScenarioError(file.string() + ": cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(file.string() + ": error reading the scenario file");
  return parse_consolidation_scenario(text.str(), file.string());
}

/// "file:line:column" of `key` (a `table.key` path) in scenario file `file`, or just the file
/// name when the file does not set it or cannot be parsed: for messages about values checked
/// after reading (against command-line overrides or the solver's stability limit).
inline std::string scenario_key_location(const std::filesystem::path& file, std::string_view key) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  std::string ascii;
  try {
    ascii = detail::scenario::ascii_toml(text.str(), file.string());
  } catch (const ScenarioError&) {
    return file.string();
  }
#if TOML_EXCEPTIONS
  try {
    const toml::table root = toml::parse(ascii, file.string());
    if (const toml::node* n = toml::at_path(root, key).node())
      return detail::scenario::location(file.string(), n->source());
  } catch (const toml::parse_error&) {
  }
#else
  toml::parse_result res = toml::parse(ascii, file.string());
  if (res) {
    if (const toml::node* n = toml::at_path(res.table(), key).node()) {
      return detail::scenario::location(file.string(), n->source());
    }
  }
#endif
  return file.string();
}

namespace detail::scenario {

template <class M>
std::string toml_value(const M& member) {
  if constexpr (std::is_same_v<M, double>) {
    return toml_float(member);
  } else if constexpr (std::is_same_v<M, int>) {
    return std::to_string(member);
  } else if constexpr (std::is_same_v<M, std::string>) {
    return toml_string(member);
  } else if constexpr (std::is_same_v<M, std::vector<double>>) {
    std::string value = "[";
    for (std::size_t i = 0; i < member.size(); ++i) value += (i ? ", " : "") + toml_float(member[i]);
    return value + "]";
  } else {
    return toml_string(enum_name(member));
  }
}

/// (table.key, value as TOML) of every field, in file order.
inline std::vector<std::pair<std::string, std::string>> key_values(const ConsolidationScenario& s) {
  std::vector<std::pair<std::string, std::string>> out;
  for_each_field(s, [&](std::string_view t, std::string_view k, const auto& member, std::string_view) {
    out.emplace_back(std::string(t) + "." + std::string(k), toml_value(member));
  });
  return out;
}

}  // namespace detail::scenario

/// Keys that cannot change a run's results: where it writes, how many threads compute
/// (results do not depend on the thread count) and how often it checkpoints (a checkpoint
/// does not perturb the run). A restart may change them.
inline constexpr std::array<std::string_view, 3> result_neutral_keys{"output.directory", "numerics.threads",
                                                                     "output.checkpoint_interval"};

/// "table.key = value" lines of every key that can change the results (all but
/// result_neutral_keys): the text a checkpoint's scenario fingerprint is taken of.
inline std::string results_fingerprint_text(const ConsolidationScenario& s) {
  std::string out;
  for (const auto& [key, value] : detail::scenario::key_values(s)) {
    if (std::find(result_neutral_keys.begin(), result_neutral_keys.end(), key) != result_neutral_keys.end()) continue;
    out += key + " = " + value + "\n";
  }
  return out;
}

/// The first key whose value differs between fingerprint texts `was` and `now`, as
/// "key = <was> in the checkpoint, <now> in this run", or "" when they are equal.
inline std::string fingerprint_difference(std::string_view was, std::string_view now) {
  auto lines = [](std::string_view text) {
    std::vector<std::string_view> out;
    while (!text.empty()) {
      const std::size_t e = text.find('\n');
      out.push_back(text.substr(0, e));
      text = e == std::string_view::npos ? std::string_view() : text.substr(e + 1);
    }
    return out;
  };
  const auto a = lines(was);
  const auto b = lines(now);
  for (std::size_t k = 0; k < std::max(a.size(), b.size()); ++k) {
    const std::string_view la = k < a.size() ? a[k] : std::string_view("(nothing)");
    const std::string_view lb = k < b.size() ? b[k] : std::string_view("(nothing)");
    if (la == lb) continue;
    const std::size_t eq = la.find(" = ");
    if (eq != std::string_view::npos && lb.substr(0, eq + 3) == la.substr(0, eq + 3)) {
      return std::string(la.substr(0, eq)) + " = " + std::string(la.substr(eq + 3)) + " in the checkpoint, " +
             std::string(lb.substr(eq + 3)) + " in this run";
    }
    return "'" + std::string(la) + "' in the checkpoint, '" + std::string(lb) + "' in this run";
  }
  return {};
}

/// The scenario as commented TOML; parse_consolidation_scenario(to_toml(s), ...) == s.
inline std::string to_toml(const ConsolidationScenario& s) {
  using namespace detail::scenario;
  std::string out;
  std::string_view current;
  for_each_field(s, [&](std::string_view t, std::string_view k, const auto& member, std::string_view comment) {
    if (t != current) {
      if (!current.empty()) out += "\n";
      for (const auto& ti : tables) {
        if (ti.name == t) out += "# " + std::string(ti.comment) + "\n";
      }
      out += "[" + std::string(t) + "]\n";
      current = t;
    }
    std::string line = std::string(k) + " = " + toml_value(member);
    if (line.size() < 32) line.resize(32, ' ');
    out += line + "  # " + std::string(comment) + "\n";
  });
  return out;
}

}  // namespace sphmix
