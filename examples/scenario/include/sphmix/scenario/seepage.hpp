#pragma once
/// \file
/// Darcy seepage and heave (physics.md §4, "Darcy column"): a saturated column of height H
/// under gravity between smooth walls. Its top y = H is the water table, a drained surface
/// (p = 0) through which water leaves while the skeleton's surface is free; its base y = 0 is
/// a reservoir at the pressure
///   p_b(t) = p_hydrostatic(H) + γ_w i(t) H,
/// i.e. an excess head i H over the water table, fed through an InflowBuffer (owned reservoir
/// water behind the plane, which enters the column as it flows), while the skeleton rests on a
/// rigid contact plate there (a mirror plane for the soil only, whose measured stress is the
/// effective stress the skeleton puts on its base).
///
/// Steady state, upward flow: p = p_hydrostatic + γ_w i (H − y), linear; the relative flux
/// q = n(v_f − v_s) = k i; the seepage force γ_w i per unit volume lifts the skeleton, whose
/// effective stress is σ′_v = −(γ′ − γ_w i)(H − y), so the base carries (γ′ − γ_w i) H. At
/// the critical gradient i_c = γ′/γ_w = (1 − n)(ρ̃_s − ρ̃_f)/ρ̃_f that vanishes: beyond it the
/// column heaves (lifts off its base and rises), below it it only swells elastically, by
/// γ_w i H²/(2M) at the top.
///
/// run_seepage: i ramps from 0 to its target over `ramp_time` and is held; the steady flux,
/// base stress and pressure profile are measured at the end. run_heave: i ramps to a fraction
/// of i_c, is held until the flow is steady, then rises slowly past i_c; the onset of heave is
/// the gradient at which the base stops carrying the skeleton and it lifts off.
///
/// SeepageForcing::body_force is a different, clearly separate check (a fallback to the
/// head-difference test): a column periodic in y with no head difference, whose water is driven by a uniform
/// body force γ_w i/ρ̃_f per unit mass (no gravity), with the skeleton held. Darcy's law then
/// gives q = k i exactly and tests the drag alone, not the inflow boundary.

#include <sphmix/boundary/inflow_buffer.hpp>
#include <sphmix/boundary/periodic.hpp>
#include <sphmix/boundary/plate.hpp>
#include <sphmix/boundary/phase_walls.hpp>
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
/// does for its own plates. With `keeps_water` the plate's outflow removal is skipped (the
/// water behind it is an inflow buffer's reservoir, not outflow); its penetration record then
/// is not kept either.
template <int Dim>
struct GhostPlate {
  static constexpr const char* name = "ghost plate";
  static constexpr BoundaryHooks hooks =
      BoundaryHooks::after_evaluate | BoundaryHooks::contact | BoundaryHooks::constrain_predicted |
      BoundaryHooks::after_step;
  Plate<Dim> plate;
  unsigned bit = 0;
  bool keeps_water = false;
  template <class M>
  void after_evaluate(M& m) {
    plate.measure_ghost_force(m, bit);
  }
  template <class M>
  void contact(M& m, double dt) {
    plate.contact(m, dt);
  }
  template <class M>
  void constrain_predicted(M& m, double span) const {
    plate.constrain_predicted(m, span);
  }
  template <class M>
  void after_step(M& m, double dt) {
    if (!keeps_water) plate.after_step(m, dt);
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
  double inflow = 0;           ///< mean n v of the inflow buffer (flux entering the column), last average_over [m/s]
  double outflow = 0;          ///< the same for the outflow buffer at the water table [m/s]
  double base_stress = 0;      ///< mean measured base effective stress, last average_over [Pa]
  double base_stress_ref = 0;  ///< (γ′ − γ_w i) H, or 0 past i_c
  double profile_error = 0;    ///< max |p − p_ref| over the water rows / (γ_w i H), at the end
  double linearity_error = 0;  ///< max deviation of p_excess from its own least-squares line / (γ_w i H)
  double profile_slope = 0;    ///< slope of that line / (−γ_w i) (1 for the reference)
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

namespace detail {

/// The seepage column: mixture, walls, inflow buffer and base plate, stepped under a gradient
/// history i(t). `observe(m, i)` runs after every step.
template <class Integrator>
class SeepageColumn {
 public:
  SeepageColumn(const ConsolidationScenario& scenario, bool hold)
      : s_(checked(scenario)),
        m_(make_saturated_box<2>(s_, Vec<2, double>(0, 0), Vec<2, double>(s_.geometry.width, s_.geometry.height))),
        k_(mixture_constants(s_, s_.numerics.gravity)),
        step_(make_step(s_)) {
    set_geostatic_state(m_, s_.geometry.height, k_.k0());
    m_.soil_held = hold;
    p_hydro_base_ = hydrostatic_pressure(m_, s_.geometry.height);
    buffer().set_pressure(p_hydro_base_);
    buffer().fill(m_);
    outflow().fill(m_);
    choice_ = step_.time_step(m_);
  }

  using V = Vec<2, double>;
  using B = Boundaries<InflowBuffer<2>, InflowBuffer<2>, PhaseWalls<2>, GhostPlate<2>>;
  using Step = PaperStepPlus<B, Integrator>;

  [[nodiscard]] StandardMixture<2>& mixture() { return m_; }
  [[nodiscard]] const MixtureConstants& constants() const { return k_; }
  [[nodiscard]] const ConsolidationScenario& scenario() const { return s_; }
  [[nodiscard]] const TimeStepChoice& time_step() const { return choice_; }
  [[nodiscard]] Step& step() { return step_; }
  [[nodiscard]] InflowBuffer<2>& buffer() { return std::get<0>(step_.boundaries().handlers); }
  [[nodiscard]] InflowBuffer<2>& outflow() { return std::get<1>(step_.boundaries().handlers); }
  [[nodiscard]] PhaseWalls<2>& walls() { return std::get<2>(step_.boundaries().handlers); }
  [[nodiscard]] const Plate<2>& plate() { return std::get<3>(step_.boundaries().handlers).plate; }

  /// Advances to `end` with the reservoir pressure of gradient i(t) at each step's middle.
  template <class F, class Obs>
  void run(double end, F&& gradient_at, Obs&& observe) {
    const double dt = choice_.dt;
    const double eps = 1e-9 * dt;
    const double h = s_.geometry.height;
    while (m_.time < end - eps) {
      const double i_now = gradient_at(m_.time + 0.5 * dt);
      buffer().set_pressure(p_hydro_base_ + k_.gamma_w * i_now * h);
      step_.step(m_, std::min(dt, end - m_.time));
      ++steps_;
      observe(m_, i_now);
    }
  }
  [[nodiscard]] long steps() const { return steps_; }

  /// q = n(v̄_f − v̄_s) over the water and soil currently in [lo, hi) (the water set changes
  /// as water enters and leaves, so the layer is selected afresh).
  [[nodiscard]] double flux(double lo, double hi) const {
    double vf = 0, vs = 0, n = 0;
    std::size_t nw = 0, ns = 0;
    const auto& xw = m_.water.get<field::Position>();
    const auto& xs = m_.soil.get<field::Position>();
    for (index_t a = 0; a < m_.water.owned_size(); ++a) {
      if (xw[a][1] < lo || xw[a][1] >= hi) continue;
      vf += m_.water.get<field::Velocity>(a)[1];
      n += m_.water.get<field::Porosity>(a);
      ++nw;
    }
    for (index_t i = 0; i < m_.soil.owned_size(); ++i) {
      if (xs[i][1] < lo || xs[i][1] >= hi) continue;
      vs += m_.soil.get<field::Velocity>(i)[1];
      ++ns;
    }
    if (nw == 0 || ns == 0) return 0;
    return n / double(nw) * (vf / double(nw) - vs / double(ns));
  }

 private:
  static ConsolidationScenario checked(ConsolidationScenario s) {
    if (!(s.numerics.gravity > 0)) throw ScenarioError("seepage: numerics.gravity must be > 0", "numerics.gravity");
    validate(s);
    return s;
  }
  static Step make_step(const ConsolidationScenario& s) {
    const double w = s.geometry.width, h = s.geometry.height, dd = s.geometry.spacing;
    const std::vector<PhasePlane<2>> planes{
        {{V(0, 0), V(1, 0)}, true, true},
        {{V(w, 0), V(-1, 0)}, true, true},
        // The skeleton's drained free surface (index 2); the water there is the outflow buffer's.
        {{V(0, h), V(0, -1), V::Zero(), true}, true, false, 0.0, true},
        // The base for the skeleton only (index 3): the water below it is the buffer's.
        {{V(0, 0), V(0, 1)}, true, false}};
    Plate<2>::Options base;
    base.point = V(0, 0);
    base.normal = V(0, 1);
    base.area = w;
    base.contact_distance = 0.5 * dd;
    base.porous = true;  // a screen: it holds the skeleton, the water is the reservoir's
    base.servo = false;
    InflowBuffer<2>::Options in;
    in.point = V(0, 0);
    in.normal = V(0, 1);
    in.spacing = dd;
    InflowBuffer<2>::Options out = in;  // the water table: an open boundary at p = 0
    out.point = V(0, h);
    out.normal = V(0, -1);
    return make_paper_step<Integrator>(B(InflowBuffer<2>(in), InflowBuffer<2>(out), PhaseWalls<2>(planes, Slip::free),
                                         GhostPlate<2>{Plate<2>(base), 1u << 3, true}),
                                       s);
  }

  ConsolidationScenario s_;
  StandardMixture<2> m_;
  MixtureConstants k_;
  Step step_;
  TimeStepChoice choice_;
  double p_hydro_base_ = 0;
  long steps_ = 0;
};

}  // namespace detail

template <class Integrator = Midpoint>
SeepageResult run_seepage(const SeepageCase& c, const std::function<void(double)>& progress = {}) {
  detail::SeepageColumn<Integrator> col(c.base, c.hold_skeleton);
  StandardMixture<2>& m = col.mixture();
  const MixtureConstants& k = col.constants();
  const ConsolidationScenario& s = col.scenario();
  const double h = s.geometry.height, dd = s.geometry.spacing;

  SeepageResult r;
  r.constants = k;
  r.i_c = k.critical_gradient();
  r.gradient = c.relative ? c.gradient * r.i_c : c.gradient;
  const double i_target = r.gradient;
  r.dt = col.time_step().dt;
  r.binding = col.time_step().binding;
  auto gradient_at = [&](double t) { return c.ramp_time > 0 ? i_target * std::min(1.0, t / c.ramp_time) : i_target; };

  const std::vector<index_t> bottom = particles_in_layer<2>(m.soil, 0.0, dd);
  const std::vector<index_t> top = top_soil_row(m);
  const double y_bottom0 = mean_coordinate(m.soil, bottom, 1);
  const double y_top0 = mean_coordinate(m.soil, top, 1);
  const double sample_dt = c.end_time / c.samples;
  const double avg_from = c.end_time - c.average_over;
  double next_sample = 0;
  double sum_q = 0, sum_base = 0, count = 0;
  double lift_start = std::numeric_limits<double>::quiet_NaN();
  double sum_in = 0, sum_out = 0;
  const double eps = 1e-9 * r.dt;
  const auto start = std::chrono::steady_clock::now();
  col.run(c.end_time, gradient_at, [&](auto& mm, double i_now) {
    const double lift = mean_coordinate(mm.soil, bottom, 1) - y_bottom0;
    if (!std::isfinite(lift)) throw std::runtime_error("seepage: the run blew up at t = " + std::to_string(mm.time));
    if (mm.time >= avg_from - eps) {
      if (std::isnan(lift_start)) lift_start = lift;
      // Volume flux across the open planes: porosity × the buffers' normal velocity.
      sum_in += k.n * col.buffer().velocity();
      sum_out -= k.n * col.outflow().velocity();
      sum_q += col.flux(0.25 * h, 0.75 * h);
      sum_base += col.plate().measured_stress();
      count += 1;
    }
    if (mm.time >= next_sample - eps) {
      r.history.push_back({mm.time, i_now, col.flux(0.25 * h, 0.75 * h), col.plate().measured_stress(), lift,
                           mean_coordinate(mm.soil, top, 1) - y_top0});
      next_sample += sample_dt;
      if (progress) progress(mm.time / c.end_time);
    }
  });
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.steps = col.steps();
  r.flux = sum_q / count;
  r.base_stress = sum_base / count;
  r.inflow = sum_in / count;
  r.outflow = sum_out / count;
  r.flux_ref = s.soil.conductivity * i_target;
  r.base_stress_ref = std::max(0.0, (k.gamma_buoyant - k.gamma_w * i_target) * h);
  r.lift = mean_coordinate(m.soil, bottom, 1) - y_bottom0;
  r.lift_rate = (r.lift - lift_start) / c.average_over;
  r.top_rise = mean_coordinate(m.soil, top, 1) - y_top0;
  r.swell_ref = k.gamma_w * i_target * h * h / (2 * k.M);

  // Pressure profile: mean over each water row (current positions), against the linear profile.
  col.step().evaluate(m);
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
    r.profile_slope = slope / (-k.gamma_w * i_target);
    for (std::size_t j = 0; j < ys.size(); ++j)
      r.linearity_error = std::max(r.linearity_error, std::abs(pe[j] - (icpt + slope * ys[j])) / scale);
  }
  return r;
}

// ---- heave ----------------------------------------------------------------------------

struct HeaveCase {
  ConsolidationScenario base = SeepageCase{}.base;
  double start = 0.85;        ///< the sweep starts at this multiple of i_c
  double stop = 1.15;         ///< and ends at this one
  double ramp_time = 0.1;     ///< 0 → start · i_c over this [s]
  double settle_time = 0.15;  ///< then held for this long, to steady flow [s]
  double sweep_time = 1.0;    ///< start → stop over this [s]
  /// Lift-off: the bottom soil row has risen by this fraction of the spacing.
  double lift_fraction = 0.01;
  int samples = 400;
};

struct HeaveSample {
  double time, gradient, base_stress, lift, flux;
};

struct HeaveResult {
  double i_c = 0;
  double onset_lift =
      std::numeric_limits<double>::quiet_NaN();  ///< i at lift-off (bottom row risen by lift_fraction Δd)
  double onset_stress =
      std::numeric_limits<double>::quiet_NaN();  ///< i at which the base stress (mean over 0.02 s) reaches 0
  double base_stress_start = 0;                  ///< base stress at the start of the sweep [Pa]
  double base_stress_start_ref = 0;              ///< (γ′ − γ_w i) H there
  std::vector<HeaveSample> history;
  double wall_seconds = 0;
  double dt = 0;
  long steps = 0;
};

/// Raises the gradient slowly past i_c and records when the skeleton lifts off its base.
template <class Integrator = Midpoint>
HeaveResult run_heave(const HeaveCase& c, const std::function<void(double)>& progress = {}) {
  if (!(c.start > 0 && c.stop > c.start && c.sweep_time > 0 && c.lift_fraction > 0))
    throw ScenarioError("heave: need 0 < start < stop, sweep_time > 0 and lift_fraction > 0", "heave");
  detail::SeepageColumn<Integrator> col(c.base, false);
  StandardMixture<2>& m = col.mixture();
  const MixtureConstants& k = col.constants();
  const double h = c.base.geometry.height, dd = c.base.geometry.spacing;
  HeaveResult r;
  r.i_c = k.critical_gradient();
  r.dt = col.time_step().dt;
  const double i0 = c.start * r.i_c, i1 = c.stop * r.i_c;
  const double t_sweep = c.ramp_time + c.settle_time;
  const double end = t_sweep + c.sweep_time;
  auto gradient_at = [&](double t) {
    if (t < c.ramp_time) return i0 * t / c.ramp_time;
    if (t < t_sweep) return i0;
    return i0 + (i1 - i0) * std::min(1.0, (t - t_sweep) / c.sweep_time);
  };
  const std::vector<index_t> bottom = particles_in_layer<2>(m.soil, 0.0, dd);
  const double y0 = mean_coordinate(m.soil, bottom, 1);
  // Running mean of the base stress over the last 0.02 s (the contact stress is noisy per step).
  const long window = std::max(1L, std::lround(0.02 / r.dt));
  std::vector<double> recent;
  double sum = 0;
  double next_sample = 0;
  const double sample_dt = end / c.samples;
  const auto started = std::chrono::steady_clock::now();
  bool at_start = false;
  col.run(end, gradient_at, [&](auto& mm, double i_now) {
    const double stress = col.plate().measured_stress();
    recent.push_back(stress);
    sum += stress;
    if (long(recent.size()) > window) {
      sum -= recent[recent.size() - std::size_t(window) - 1];
    }
    const double mean = sum / double(std::min<long>(window, long(recent.size())));
    const double lift = mean_coordinate(mm.soil, bottom, 1) - y0;
    if (!std::isfinite(lift)) throw std::runtime_error("heave: the run blew up at t = " + std::to_string(mm.time));
    if (!at_start && mm.time >= t_sweep) {
      at_start = true;
      r.base_stress_start = mean;
      r.base_stress_start_ref = (k.gamma_buoyant - k.gamma_w * i0) * h;
    }
    if (mm.time >= t_sweep) {
      if (std::isnan(r.onset_stress) && mean <= 0) r.onset_stress = i_now;
      if (std::isnan(r.onset_lift) && lift > c.lift_fraction * dd) r.onset_lift = i_now;
    }
    if (mm.time >= next_sample - 1e-9 * r.dt) {
      r.history.push_back({mm.time, i_now, mean, lift, col.flux(0.25 * h, 0.75 * h)});
      next_sample += sample_dt;
      if (progress) progress(mm.time / end);
    }
  });
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  r.steps = col.steps();
  return r;
}

// ---- fallback: Darcy flux under a body force (periodic, no head difference) --------------

namespace terms {
/// A uniform body force per unit mass on the water only (e.g. g i along +y: the force a
/// hydraulic gradient i exerts, without the pressure field that carries it).
struct WaterBodyForce {
  static constexpr const char* name = "water body force";
  static constexpr TermHooks hooks = TermHooks::none;
  Vec<2, double> acceleration = Vec<2, double>::Zero();
  template <class M>
  void accumulate(M& m) const {
    for (index_t a = 0; a < m.water.owned_size(); ++a) m.water_acc[a] += acceleration;
  }
};
}  // namespace terms

struct BodyForceDarcyCase {
  ConsolidationScenario base = [] {
    ConsolidationScenario s;
    s.geometry.width = 0.2;
    s.geometry.height = 0.2;
    s.geometry.spacing = 0.05;
    s.numerics.gravity = 0;
    return s;
  }();
  double gradient = 0.5;  ///< equivalent hydraulic gradient i: body force g i on the water
  double end_time = 0.1;  ///< [s]
};

struct BodyForceDarcyResult {
  double flux = 0, flux_ref = 0;  ///< q = n(v̄_f − v̄_s) at the end and k i [m/s]
  double relaxation = 0;          ///< 1/β of the drag [s]
  long steps = 0;
};

/// FALLBACK CHECK, not the head-difference test: a doubly periodic saturated box with a held
/// skeleton, no gravity and no pressure gradient, its water pushed by the body force g i per
/// unit mass (n ρ̃_f g i per unit volume, what −n∇p is in a column with gradient i). Darcy's
/// law (drag n²γ_w w/k) then gives q = n w = k i exactly in the steady state.
template <class Integrator = Midpoint>
BodyForceDarcyResult run_body_force_darcy(const BodyForceDarcyCase& c) {
  ConsolidationScenario s = c.base;
  validate(s);
  const double w = s.geometry.width, h = s.geometry.height;
  auto m = make_saturated_box<2>(s, Vec<2, double>(0, 0), Vec<2, double>(w, h));
  m.soil_held = true;
  terms::WaterBodyForce force;
  force.acceleration = Vec<2, double>(0, m.params.gravity_for_darcy * c.gradient);
  using B = Boundaries<PeriodicBox<2>>;
  auto step = make_paper_step<Integrator>(B(PeriodicBox<2>(Vec<2, double>(0, 0), Vec<2, double>(w, h), {true, true})),
                                          s, force);
  const double dt = step.time_step(m).dt;
  BodyForceDarcyResult r;
  while (m.time < c.end_time - 1e-9 * dt) {
    step.step(m, std::min(dt, c.end_time - m.time));
    ++r.steps;
  }
  double vf = 0, n = 0;
  for (index_t a = 0; a < m.water.owned_size(); ++a) {
    vf += m.water.get<field::Velocity>(a)[1];
    n += m.water.get<field::Porosity>(a);
  }
  const double nw = double(m.water.owned_size());
  r.flux = n / nw * vf / nw;  // the skeleton is held: v_s = 0
  r.flux_ref = s.soil.conductivity * c.gradient;
  r.relaxation = s.soil.conductivity / (s.soil.porosity * m.params.gravity_for_darcy);
  return r;
}

}  // namespace sphmix
