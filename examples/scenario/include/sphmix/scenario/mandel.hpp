#pragma once
/// \file
/// Mandel's problem with sphmix (reference: verification/mandel.hpp). Plane strain, a
/// saturated strip 2a wide and 2b high between rigid, frictionless, impermeable plates that
/// hold a constant total force (mean stress σ over the width), drained traction-free sides.
///
/// By symmetry one quarter, 0 ≤ x ≤ a, 0 ≤ y ≤ b, is modelled: free-slip impermeable ghost
/// walls for both phases at x = 0 and y = 0 (the symmetry planes; y = 0 is also exactly a
/// fixed frictionless plate), a servo-controlled Plate at y = b that is impermeable (it pushes
/// both phases, its water ghosts mirror the pressure) and frictionless, with the target stress
/// σ over its area a: a rigid plate under a constant total force, as Mandel's. The drained side
/// x = a is a plane permeable to the water only (ghosts with −p: p passes through zero there)
/// and no wall for the skeleton, whose surface is free (PhaseGhostBox). Water that drains out
/// by more than half a spacing is removed.
///
/// Because the plates are rigid and frictionless the solution does not depend on y: a strip of
/// a few rows (b ≪ a) has the same physics as a square specimen at a fraction of the cost.
/// The pore pressure at the centre (x = 0) and at half-width (x = a/2), on the mid-height line,
/// is compared with Mandel's series for the K_f, n and skeleton used, superposed (Duhamel) over
/// the measured plate stress.

#include <sphmix/analysis/probes.hpp>
#include <sphmix/scenario/consolidation_setup.hpp>
#include <sphmix/boundary/phase_walls.hpp>
#include <sphmix/scenario/verification_setup.hpp>
#include <sphmix/verification/mandel.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

namespace sphmix {

struct MandelCase {
  /// Materials, numerics, spacing, load.stress = σ (the mean stress the plates apply,
  /// compression positive), load.ramp_time, load.servo_gain (0: matched, see below);
  /// geometry.width = a (half-width), geometry.height = b (half-height).
  ///
  /// Default: the paper's skeleton and water with k = 2e-3 m/s, a = 5 m, b = 0.5 m,
  /// Δd = 0.125 m, σ = 15 kPa applied over 0.75 s by a smooth ramp: c = 2.56 m²/s, a²/c = 9.8 s,
  /// against a lateral ringing period 4a/c_u ≈ 0.15 s. The ramp spans ≈ 5 ringing periods (26
  /// transits a/c_u), which leaves ±0.5 % of p₀ of ringing instead of ±5 % after a 0.3 s ramp;
  /// it is still short enough for the Mandel–Cryer rise of the centre after the ramp to show
  /// (a 1 s ramp absorbs it: the reference peaks at the end of the ramp). See start_undrained
  /// for what a sudden load does.
  ConsolidationScenario base = [] {
    ConsolidationScenario s;
    s.geometry.width = 5.0;
    s.geometry.height = 0.5;
    s.geometry.spacing = 0.125;
    s.soil.conductivity = 2e-3;
    s.load.ramp_time = 0.75;
    return s;
  }();
  double end_time = 6.0;          ///< simulated time [s]
  double sample_interval = 0.01;  ///< time between samples of the probes [s]
  double compare_from = 0.75;     ///< the error is taken over t ≥ this [s] (default: the end of the ramp)
  /// The ramp of load.ramp_time is σ(1 − cos(πt/T))/2 (no kink at either end, so it excites
  /// the lateral ringing far less than a linear ramp); false: linear.
  bool smooth_ramp = true;
  /// Start from the undrained state of Mandel's t = 0⁺ (set_mandel_undrained_state) with the
  /// plate at its target (the ramp is then ignored) instead of loading the strip at rest.
  /// Measured with the paper's k = 1e-2 m/s, a = 10 m, Δd = 0.25–0.5 m: a sudden load makes
  /// the strip ring laterally (the undrained wave across a, period ≈ 0.3 s against a²/c = 8 s)
  /// with ±100 % of p₀ at the centre, hardly damped; the undrained start still rings by
  /// ±15–20 % of p₀, because its effective stress σ′_xx = p₀ at the free, instantly drained
  /// side (the SPH free surface is traction-free in σ′) is released within a row at once
  /// instead of within the boundary layer √(ct).
  bool start_undrained = false;
};

/// Mandel's undrained state at t = 0⁺ under the mean plate stress σ (compression positive):
/// total stress σ_xx = 0, σ_yy = −σ, σ_zz = −ν_u σ (plane strain), pore pressure
/// p₀ = B(1 + ν_u)σ/3, effective stress σ′ = σ_total + p₀ I (tension positive). The water is
/// compressed to ρ̃(p₀) on its lattice, its masses scaled so that the volumes still tile it
/// (see set_geostatic_state); the particles do not move (the law is incremental).
template <class M>
void set_mandel_undrained_state(M& m, double sigma, double p0, double nu_u) {
  Mat3<double> s = Mat3<double>::Zero();
  s(0, 0) = p0;
  s(1, 1) = p0 - sigma;
  s(2, 2) = p0 - nu_u * sigma;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) m.soil.template get<field::EffectiveStress>(i) = s;
  for (index_t a = 0; a < m.water.owned_size(); ++a) {
    auto& rho = m.water.template get<field::Density>(a);
    const double volume = m.water.template get<field::Mass>(a) / rho;
    rho = m.water.template get<field::Porosity>(a) * m.water_eos.density(p0);
    m.water.template get<field::Mass>(a) = rho * volume;
    m.water.template get<field::Pressure>(a) = p0;
  }
}

struct MandelSample {
  double time, p_centre, p_half, plate_stress;  ///< [s], [Pa], [Pa], [Pa]
  double p_centre_ref = 0, p_half_ref = 0;      ///< Mandel, Duhamel over the measured stress [Pa]
  /// Mandel at the centre for the PRESCRIBED load history (the plate's target): a property of
  /// the case alone, independent of how the servo followed it [Pa].
  double p_centre_prescribed = 0;
};

struct MandelResult {
  double nu = 0, nu_u = 0, skempton = 0, consolidation = 0;  ///< of the reference
  double p0 = 0;                                             ///< B(1 + ν_u)σ/3 [Pa]
  std::vector<MandelSample> samples;
  double error_centre = 0, error_half = 0;  ///< max |p − p_ref|/p₀ for t ≥ compare_from
  double error_centre_time = 0, error_half_time = 0;
  /// The same over the whole history, the ramp included (the reference follows the measured
  /// stress during the ramp too, so this is a fair comparison as well).
  double error_centre_all = 0, error_half_all = 0;
  double peak_sph = 0, peak_sph_time = 0;    ///< max of the SPH centre pressure / p₀, and when
  double peak_ref = 0, peak_ref_time = 0;    ///< the same of the reference (measured load)
  double peak_step = 0, peak_step_time = 0;  ///< the step-load series' peak / p₀ and time
  double removed_water = 0;                  ///< drained through the side and removed [kg/m]
  std::size_t particles = 0;
  long steps = 0;
  double dt = 0, wall_seconds = 0;
};

using MandelBoundaries = Boundaries<PhaseGhostBox<2>>;

/// The symmetry walls, the drained side and the servo plate of case `s` for time step `dt`.
/// Matched servo gain for an impermeable plate: eq. 29's dashpot 2Σm/(α A Δt) with Σm the
/// top row of both phases, ρ_mix A Δd, equal to the mixture's impedance ρ_mix c_u, gives
/// α = 2Δd/(Δt c_u).
inline std::function<double(double)> mandel_target(double stress, double ramp, bool smooth) {
  return [stress, ramp, smooth](double t) {
    if (!(ramp > 0) || t >= ramp) return stress;
    if (t <= 0) return 0.0;
    return smooth ? 0.5 * stress * (1 - std::cos(std::numbers::pi * t / ramp)) : stress * t / ramp;
  };
}

inline MandelBoundaries make_mandel_boundaries(const ConsolidationScenario& s, double dt, bool smooth) {
  using V = Vec<2, double>;
  const double a = s.geometry.width, b = s.geometry.height;
  std::vector<PhasePlane<2>> walls(3);
  walls[0].plane = {V(0, 0), V(1, 0)};   // x = 0, symmetry
  walls[1].plane = {V(0, 0), V(0, 1)};   // y = 0, symmetry
  walls[2].plane = {V(a, 0), V(-1, 0)};  // x = a: drained, water only
  walls[2].plane.permeable = true;
  walls[2].soil = false;
  Plate<2>::Options top;
  top.point = V(0, b + s.load.plate_gap);
  top.normal = V(0, -1);
  top.area = a;
  top.contact_distance = 0.5 * s.geometry.spacing;
  top.penetration_factor = s.load.penetration_factor;
  top.friction = 0;
  top.porous = false;
  top.servo = true;
  top.servo_gain = s.load.servo_gain > 0 ? s.load.servo_gain : 2 * s.geometry.spacing / (dt * undrained_wave_speed(s));
  top.target = mandel_target(s.load.stress, s.load.ramp_time, smooth);
  return MandelBoundaries(PhaseGhostBox<2>(walls, {Plate<2>(top)}, Slip::free, 0.5 * s.geometry.spacing));
}

inline MandelResult run_mandel(const MandelCase& c, const std::function<void(double)>& progress = {}) {
  const ConsolidationScenario& s = c.base;
  validate(s);
  if (s.numerics.gravity != 0) {
    throw ScenarioError("Mandel's problem is solved without gravity; numerics.gravity must be 0", "numerics.gravity");
  }
  if (!(c.end_time > 0) || !(c.sample_interval > 0)) {
    throw std::invalid_argument("mandel: the end time and the sample interval must be positive");
  }
  using V = Vec<2, double>;
  const double a = s.geometry.width, b = s.geometry.height;
  StandardMixture<2> m = make_saturated_box<2>(s, V::Zero(), V(a, b));
  MandelResult r;
  r.particles = m.soil.owned_size() + m.water.owned_size();
  const MixtureConstants k = mixture_constants(s);
  const verification::Mandel ref = verification::Mandel::from_materials(a, s.soil.lambda, s.soil.shear_modulus, k.K_f,
                                                                        k.n, s.soil.conductivity, k.gamma_w);
  r.nu = ref.drained_poisson();
  r.nu_u = ref.undrained_poisson();
  r.skempton = ref.skempton();
  r.consolidation = ref.consolidation_coefficient();
  r.p0 = ref.initial_ratio() * s.load.stress;
  const auto pk = ref.peak();
  r.peak_step = pk.ratio;
  r.peak_step_time = pk.time;

  const auto provisional = make_paper_step<Midpoint>(make_mandel_boundaries(s, 1.0, c.smooth_ramp), s);
  r.dt = provisional.time_step(m).dt;
  if (s.numerics.time_step > 0) r.dt = std::min(r.dt, s.numerics.time_step);
  ConsolidationScenario s_run = s;
  if (c.start_undrained) s_run.load.ramp_time = 0;  // the plate holds σ from the start
  auto step = make_paper_step<Midpoint>(make_mandel_boundaries(s_run, r.dt, c.smooth_ramp), s);
  // The drained free sides are under tension: the paper's artificial stress would pull them
  // outwards (terms::SoilArtificialStress, 5.4–5.9 % of p₀ at the centre); this form does not.
  step.template term<terms::SoilArtificialStress>() = terms::SoilArtificialStress::lattice_free();
  auto& box = std::get<0>(step.boundaries().handlers);
  Plate<2>& plate = box.plates()[0];

  const std::vector<V> probes = {V(0, 0.5 * b), V(0.5 * a, 0.5 * b)};
  double sigma0 = 0;
  if (c.start_undrained) {
    set_mandel_undrained_state(m, s.load.stress, r.p0, r.nu_u);
    sigma0 = s.load.stress;  // the state is the undrained response to a step at t = 0
  }
  // The reference over the measured stress, updated every step.
  verification::MandelDuhamel duhamel(ref, 0.0, sigma0, r.dt);
  verification::MandelDuhamel prescribed(ref, 0.0, sigma0, r.dt);
  const std::function<double(double)> target =
      c.start_undrained ? std::function<double(double)>([&](double) { return s.load.stress; })
                        : mandel_target(s.load.stress, s.load.ramp_time, c.smooth_ramp);
  const auto start = std::chrono::steady_clock::now();
  double next = c.sample_interval;
  const double eps = 1e-6 * r.dt;
  // Full steps only; samples at the first step end at or after each sample time (a shortened
  // step kicks a servo plate, see oedometer3d.hpp).
  while (m.time < c.end_time - eps) {
    step.step(m, r.dt);
    ++r.steps;
    const double stress = plate.measured_stress();
    if (!std::isfinite(stress)) throw std::runtime_error("mandel: the run blew up (plate stress not finite)");
    duhamel.add(m.time, stress);
    prescribed.add(m.time, target(m.time));
    if (m.time >= next - eps) {
      step.evaluate(m);
      const std::vector<double> p = probe_water_pressure(m, probes);
      r.samples.push_back({m.time, p[0], p[1], stress, duhamel.p(0.0), duhamel.p(0.5 * a), prescribed.p(0.0)});
      while (next <= m.time + eps) next += c.sample_interval;
    }
    if (progress) progress(m.time / c.end_time);
  }
  r.removed_water = box.removed_water_mass();
  for (auto& smp : r.samples) {
    const double ec = std::abs(smp.p_centre - smp.p_centre_ref) / r.p0;
    const double eh = std::abs(smp.p_half - smp.p_half_ref) / r.p0;
    r.error_centre_all = std::max(r.error_centre_all, ec);
    r.error_half_all = std::max(r.error_half_all, eh);
    if (smp.time >= c.compare_from - eps) {
      if (ec > r.error_centre) {
        r.error_centre = ec;
        r.error_centre_time = smp.time;
      }
      if (eh > r.error_half) {
        r.error_half = eh;
        r.error_half_time = smp.time;
      }
    }
    if (smp.p_centre / r.p0 > r.peak_sph) {
      r.peak_sph = smp.p_centre / r.p0;
      r.peak_sph_time = smp.time;
    }
    if (smp.p_centre_ref / r.p0 > r.peak_ref) {
      r.peak_ref = smp.p_centre_ref / r.p0;
      r.peak_ref_time = smp.time;
    }
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace sphmix
