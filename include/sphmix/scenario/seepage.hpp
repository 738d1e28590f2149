#pragma once
/// \file
/// Darcy seepage and heave (physics.md §4, "Darcy column"): a saturated column of height H
/// under gravity between smooth walls. Its top y = H is the water table, a drained surface
/// (p = 0) through which water leaves while the skeleton's surface is free; its base y = 0 is
/// a reservoir: a plane permeable to water held at the pressure
///   p_b(t) = p_hydrostatic(H) + γ_w i(t) H,
/// i.e. an excess head i H over the water table, while the skeleton rests on a rigid contact
/// plate there (which pushes the soil only, so its measured stress is the effective stress
/// the skeleton puts on its base). The gradient i(t) ramps from 0 to its target over
/// `ramp_time` and is then held.
///
/// Steady state, upward flow: p = p_hydrostatic + γ_w i (H − y), linear; the relative flux
/// q = n(v_f − v_s) = k i; the seepage force γ_w i per unit volume lifts the skeleton, whose
/// effective stress is σ′_v = −(γ′ − γ_w i)(H − y), so the base carries (γ′ − γ_w i) H. At
/// the critical gradient i_c = γ′/γ_w = (1 − n)(ρ̃_s − ρ̃_f)/ρ̃_f that vanishes: beyond it the
/// column heaves (lifts off its base and rises), below it it only swells elastically, by
/// γ_w i H²/(2M) at the top.

#include <sphmix/boundary/plate.hpp>
#include <sphmix/scenario/phase_walls.hpp>
#include <sphmix/scenario/verification_setup.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix {

/// A rigid plate standing where a PhaseWalls plane mirrors the soil: contact as Plate does,
/// and the force of that plane's ghosts (bit `bit`) counted in its measured stress, as GhostBox
/// does for its own plates.
template <int Dim>
struct GhostPlate {
  static constexpr const char* name = "ghost plate";
  Plate<Dim> plate;
  unsigned bit = 0;
  template <class M>
  void after_evaluate(M& m) {
    plate.measure_ghost_force(m, bit);
  }
  template <class M>
  void constrain(M& m, double dt) {
    plate.constrain(m, dt);
  }
  template <class M>
  void constrain_predicted(M& m, double span) const {
    plate.constrain_predicted(m, span);
  }
  template <class M>
  void after_step(M& m, double dt) {
    plate.after_step(m, dt);
  }
};

struct SeepageCase {
  /// Soil, water, numerics; geometry.height = H, geometry.width = column width, spacing.
  ConsolidationScenario base = [] {
    ConsolidationScenario s;
    s.geometry.width = 0.2;
    s.geometry.height = 1.0;
    s.geometry.spacing = 0.05;
    s.numerics.gravity = 9.81;
    return s;
  }();
  double gradient = 0.5;       ///< target hydraulic gradient i [-]; as a fraction of i_c if `relative`
  bool relative = false;       ///< `gradient` is a multiple of i_c
  double ramp_time = 0.1;      ///< [s]
  double end_time = 0.4;       ///< [s]
  double average_over = 0.1;   ///< the steady measurements average the last this many seconds [s]
  int samples = 200;           ///< history rows over the run
  bool hold_skeleton = false;  ///< a kinematically fixed skeleton (Darcy flow through it only)
};

struct SeepageSample {
  double time, gradient, flux, base_stress, lift, top_rise;
};

struct SeepageResult {
  MixtureConstants constants{};
  double gradient = 0;         ///< target i
  double i_c = 0;              ///< critical gradient
  double flux = 0;             ///< mean q = n(v̄_f − v̄_s) over the middle half, last average_over [m/s]
  double flux_ref = 0;         ///< k i
  double base_stress = 0;      ///< mean measured base effective stress, last average_over [Pa]
  double base_stress_ref = 0;  ///< (γ′ − γ_w i) H, or 0 past i_c
  double profile_error = 0;    ///< max |p − p_ref| over the water rows / (γ_w i H), at the end
  double linearity_error = 0;  ///< max deviation of p_excess from its own least-squares line / (γ_w i H)
  double lift = 0;             ///< rise of the bottom soil row at the end [m]
  double lift_rate = 0;        ///< its rate over the last average_over [m/s]
  double swell_ref = 0;        ///< elastic rise of the top at steady state, γ_w i H²/(2M) [m]
  double top_rise = 0;         ///< rise of the top soil row at the end [m]
  std::vector<SeepageSample> history;
  struct Row {
    double y, p_excess, p_excess_ref, v_water;  ///< per water row: height, p − p_hydrostatic, γ_w i (H − y), mean v_y
  };
  std::vector<Row> profile;
  double wall_seconds = 0;
  long steps = 0;
  double dt = 0;
  std::string binding;
  /// Heave: the base no longer carries the skeleton and the column is rising (by more than
  /// ten times the elastic swell, and still rising).
  [[nodiscard]] bool heaved() const { return lift > 10 * swell_ref && lift_rate > 0; }
};

template <class Integrator = Midpoint>
SeepageResult run_seepage(const SeepageCase& c, const std::function<void(double)>& progress = {}) {
  ConsolidationScenario s = c.base;
  if (!(s.numerics.gravity > 0)) throw ScenarioError("seepage: numerics.gravity must be > 0", "numerics.gravity");
  validate(s);
  const double w = s.geometry.width, h = s.geometry.height, dd = s.geometry.spacing;
  auto m = make_saturated_box<2>(s, Vec<2, double>(0, 0), Vec<2, double>(w, h));
  const MixtureConstants k = mixture_constants(s, s.numerics.gravity);
  set_geostatic_state(m, h, k.k0());
  m.soil_held = c.hold_skeleton;

  SeepageResult r;
  r.constants = k;
  r.i_c = k.critical_gradient();
  r.gradient = c.relative ? c.gradient * r.i_c : c.gradient;
  const double i_target = r.gradient;
  const double p_hydro_base = hydrostatic_pressure(m, h);
  auto gradient_at = [&](double t) { return c.ramp_time > 0 ? i_target * std::min(1.0, t / c.ramp_time) : i_target; };

  using V = Vec<2, double>;
  const std::vector<PhasePlane<2>> planes{
      {{V(0, 0), V(1, 0)}, true, true},
      {{V(w, 0), V(-1, 0)}, true, true},
      {{V(0, 0), V(0, 1), V::Zero(), true}, false, true, p_hydro_base},  // reservoir (index 2)
      {{V(0, h), V(0, -1), V::Zero(), true}, false, true},               // water table (index 3)
      // The base for the skeleton, a separate plane so that its ghosts' pore pressure is
      // extrapolated hydrostatically, not through p = 0 (index 4).
      {{V(0, 0), V(0, 1)}, true, false}};
  Plate<2>::Options base;
  base.point = V(0, 0);
  base.normal = V(0, 1);
  base.area = w;
  base.contact_distance = 0.5 * dd;
  base.porous = true;  // a screen: it holds the skeleton, the water is the reservoir's
  base.servo = false;
  using B = Boundaries<PhaseWalls<2>, GhostPlate<2>>;
  auto step =
      make_paper_step<Integrator>(B(PhaseWalls<2>(planes, Slip::free), GhostPlate<2>{Plate<2>(base), 1u << 4}), s);
  PhaseWalls<2>& walls = std::get<0>(step.boundaries().handlers);
  const Plate<2>& plate = std::get<1>(step.boundaries().handlers).plate;

  const TimeStepChoice choice = step.time_step(m);
  r.dt = choice.dt;
  r.binding = choice.binding;
  const std::vector<index_t> bottom = particles_in_layer<2>(m.soil, 0.0, dd);
  const std::vector<index_t> top = top_soil_row(m);
  const std::vector<index_t> middle_soil = particles_in_layer<2>(m.soil, 0.25 * h, 0.75 * h);
  const std::vector<index_t> middle_water = particles_in_layer<2>(m.water, 0.25 * h, 0.75 * h);
  const double y_bottom0 = mean_coordinate(m.soil, bottom, 1);
  const double y_top0 = mean_coordinate(m.soil, top, 1);
  auto flux = [&] {
    double vf = 0, vs = 0, n = 0;
    for (index_t a : middle_water) {
      vf += m.water.get<field::Velocity>(a)[1];
      n += m.water.get<field::Porosity>(a);
    }
    for (index_t i : middle_soil) vs += m.soil.get<field::Velocity>(i)[1];
    const double nw = double(middle_water.size());
    return n / nw * (vf / nw - vs / double(middle_soil.size()));
  };

  const double sample_dt = c.end_time / c.samples;
  double next_sample = 0;
  double sum_q = 0, sum_base = 0, count = 0;
  double lift_start = std::numeric_limits<double>::quiet_NaN();
  const double avg_from = c.end_time - c.average_over;
  const auto start = std::chrono::steady_clock::now();
  const double eps = 1e-9 * r.dt;
  while (m.time < c.end_time - eps) {
    const double i_now = gradient_at(m.time + 0.5 * r.dt);
    walls.set_pressure(2, p_hydro_base + k.gamma_w * i_now * h);
    step.step(m, std::min(r.dt, c.end_time - m.time));
    ++r.steps;
    const double lift = mean_coordinate(m.soil, bottom, 1) - y_bottom0;
    if (!std::isfinite(lift)) throw std::runtime_error("seepage: the run blew up at t = " + std::to_string(m.time));
    if (m.time >= avg_from - eps) {
      if (std::isnan(lift_start)) lift_start = lift;
      sum_q += flux();
      sum_base += plate.measured_stress();
      count += 1;
    }
    if (m.time >= next_sample - eps) {
      r.history.push_back(
          {m.time, i_now, flux(), plate.measured_stress(), lift, mean_coordinate(m.soil, top, 1) - y_top0});
      next_sample += sample_dt;
      if (progress) progress(m.time / c.end_time);
    }
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.flux = sum_q / count;
  r.base_stress = sum_base / count;
  r.flux_ref = s.soil.conductivity * i_target;
  r.base_stress_ref = std::max(0.0, (k.gamma_buoyant - k.gamma_w * i_target) * h);
  r.lift = mean_coordinate(m.soil, bottom, 1) - y_bottom0;
  r.lift_rate = (r.lift - lift_start) / c.average_over;
  r.top_rise = mean_coordinate(m.soil, top, 1) - y_top0;
  r.swell_ref = k.gamma_w * i_target * h * h / (2 * k.M);

  // Pressure profile: mean over each water row (current positions), against the linear profile.
  step.evaluate(m);
  const long rows = std::lround(h / dd);
  const double scale = k.gamma_w * i_target * h;
  std::vector<double> ys, pe;
  for (long row = 0; row < rows; ++row) {
    const double lo = row * dd, hi = lo + dd;
    const std::vector<index_t> idx = particles_in_layer<2>(m.water, lo, hi);
    if (idx.empty()) continue;
    const double y = mean_coordinate(m.water, idx, 1);
    const double p_exc = mean_of<field::Pressure>(m.water, idx) - hydrostatic_pressure(m, h - y);
    const double ref = k.gamma_w * i_target * (h - y);
    double v = 0;
    for (index_t a : idx) v += m.water.get<field::Velocity>(a)[1];
    r.profile.push_back({y, p_exc, ref, v / double(idx.size())});
    r.profile_error = std::max(r.profile_error, std::abs(p_exc - ref) / scale);
    ys.push_back(y);
    pe.push_back(p_exc);
  }
  // Linearity: deviation from the least-squares line through the rows.
  {
    const double n = double(ys.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t j = 0; j < ys.size(); ++j) {
      sx += ys[j];
      sy += pe[j];
      sxx += ys[j] * ys[j];
      sxy += ys[j] * pe[j];
    }
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    const double icpt = (sy - slope * sx) / n;
    for (std::size_t j = 0; j < ys.size(); ++j)
      r.linearity_error = std::max(r.linearity_error, std::abs(pe[j] - (icpt + slope * ys[j])) / scale);
  }
  return r;
}

}  // namespace sphmix
