#pragma once
/// \file
/// Step-load dynamics (physics.md §2, "Step loads ring"): a saturated column, H high, on a
/// rigid impermeable base between smooth walls, loaded at t = 0 by a sudden uniform traction σ
/// on its drained top surface. With compressible water the load travels as the undrained
/// (coupled) P wave, c_u = √((M + K_f/n)/ρ_mix); the traction-loaded top and the rigid base
/// make the column a quarter-wave resonator, which rings at f = c_u/(4H) about the
/// quasi-static (Biot) consolidation response, with base pressure swinging towards 2p₀.
///
/// The load is a pure traction on the top soil row (terms::SurfaceTraction): unlike the servo
/// plate, which is a dashpot at the top (matched to ρ_mix c_u by default, so that it absorbs
/// the wave), a traction neither adds nor removes energy, so whatever decay the ringing shows
/// is what the model applies: Darcy drag (Biot's physical damping of the fast wave), drainage
/// through the top, artificial viscosity and the integrator's own numerical damping.
///
/// The signal analysed is the excess over the quasi-static solution, e.g.
/// p_base(t) − σ p_step^Biot(z_base, t): it oscillates about zero, and its zero crossings give
/// the frequency and its half-cycle peaks the logarithmic decrement (verification/oscillation.hpp).

#include <sphmix/boundary/phase_walls.hpp>
#include <sphmix/scenario/verification_setup.hpp>
#include <sphmix/verification/biot1d.hpp>
#include <sphmix/verification/oscillation.hpp>

#include <chrono>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix {

/// Phase speed [m/s] and logarithmic decrement per period [-] of Biot's fast (undrained) P
/// wave at angular frequency ω in an unbounded 1-D mixture (incompressible grains, no added
/// mass): for u (skeleton) and w = n(U − u) (relative displacement) ∝ e^{i(κz − ωt)},
///   [κ²(M + K_f/n) − ω²ρ      κ² K_f/n − ω² ρ̃_f              ] [u]
///   [κ² K_f/n − ω² ρ̃_f        κ² K_f/n − ω² ρ̃_f/n − iω γ_w/k ] [w] = 0,
/// a quadratic in κ²; the fast root gives c = ω/Re κ and δ = 2π Im κ/Re κ (a standing wave
/// decays by e^{−δ} per period when δ ≪ 1). The bulk damping the Darcy drag gives the ringing.
struct BiotWave {
  double speed, log_decrement;
};
inline BiotWave biot_fast_wave(const MixtureConstants& c, double conductivity, double omega) {
  using C = std::complex<double>;
  const double rho_f0 = c.rho_f / c.n;
  const double w2 = omega * omega;
  const C a11 = -w2 * c.rho_mix, b11 = c.M + c.K_f / c.n, a12 = -w2 * rho_f0, b12 = c.K_f / c.n;
  const C a22 = C(-w2 * rho_f0 / c.n, -omega * c.gamma_w / conductivity), b22 = c.K_f / c.n;
  const C qa = b11 * b22 - b12 * b12, qb = a11 * b22 + b11 * a22 - 2.0 * a12 * b12, qc = a11 * a22 - a12 * a12;
  const C d = std::sqrt(qb * qb - 4.0 * qa * qc);
  BiotWave best{0, 0};
  for (const C kk : {(-qb + d) / (2.0 * qa), (-qb - d) / (2.0 * qa)}) {
    C q = std::sqrt(kk);
    if (q.real() < 0) q = -q;
    const double speed = omega / q.real();
    if (speed > best.speed) best = {speed, 2 * std::numbers::pi * std::abs(q.imag()) / q.real()};
  }
  return best;
}

struct StepLoadCase {
  /// Soil, water, numerics, spacing and height H; geometry.width is the column width (the
  /// smooth walls make the problem 1-D, so two spacings suffice). Gravity is ignored.
  ConsolidationScenario base = [] {
    ConsolidationScenario s;
    s.geometry.width = 1.0;
    return s;
  }();
  double stress = 15e3;  ///< sudden traction σ [Pa], compression positive
  double periods = 6;    ///< simulated time in periods of c_u/(4H)
  int samples_per_period = 40;
};

struct StepLoadSample {
  double time, settlement, p_base, p_mid, settlement_biot, p_base_biot, p_mid_biot;
};

struct StepLoadResult {
  double c_u = 0, f_ref = 0, p0 = 0, dt = 0;
  std::string binding;
  std::vector<StepLoadSample> samples;
  verification::OscillationFit base_pressure, settlement;  ///< fits of the excess over Biot
  double p_base_max = 0;                                   ///< largest base pressure [Pa]
  BiotWave bulk;  ///< Biot's fast wave at 2π f_ref: speed and bulk (drag) decrement
  double wall_seconds = 0;
  long steps = 0;
  index_t particles = 0;
};

template <class Integrator = Midpoint>
StepLoadResult run_step_load(const StepLoadCase& c, const std::function<void(double)>& progress = {}) {
  ConsolidationScenario s = c.base;
  s.numerics.gravity = 0;
  validate(s);
  const double w = s.geometry.width, h = s.geometry.height, dd = s.geometry.spacing;
  auto m = make_saturated_box<2>(s, Vec<2, double>(0, 0), Vec<2, double>(w, h));
  using V = Vec<2, double>;
  std::vector<PhasePlane<2>> planes{{{V(0, 0), V(1, 0)}, true, true},
                                    {{V(w, 0), V(-1, 0)}, true, true},
                                    {{V(0, 0), V(0, 1)}, true, true},
                                    // drained top for the water only: the skeleton surface is free
                                    {{V(0, h), V(0, -1), V::Zero(), true}, false, true}};
  terms::SurfaceTraction<2> load;
  load.particles = top_soil_row(m);
  load.outward = V(0, 1);
  load.area = w;
  const double sigma = c.stress;
  load.stress = [sigma](double) { return sigma; };
  auto step = make_paper_step<Integrator>(Boundaries<PhaseWalls<2>>(PhaseWalls<2>(planes, Slip::free)), s, load);

  const MixtureConstants k = mixture_constants(s);
  const verification::Biot1D biot(h, k.M, k.K_f, k.n, s.soil.conductivity, k.gamma_w);
  StepLoadResult r;
  r.c_u = k.c_u;
  r.f_ref = k.c_u / (4 * h);
  r.p0 = biot.loading_efficiency() * sigma;
  r.bulk = biot_fast_wave(k, s.soil.conductivity, 2 * std::numbers::pi * r.f_ref);
  const TimeStepChoice choice = step.time_step(m);
  r.dt = choice.dt;
  r.binding = choice.binding;
  r.particles = m.soil.owned_size() + m.water.owned_size();

  const std::vector<index_t> top = load.particles;
  const std::vector<index_t> base_row = particles_in_layer<2>(m.water, 0.0, dd);
  const std::vector<index_t> mid_row = particles_in_layer<2>(m.water, 0.5 * h - 0.5 * dd, 0.5 * h + 0.5 * dd);
  const double y_top0 = mean_coordinate(m.soil, top, 1);
  const double z_base = h - mean_coordinate(m.water, base_row, 1);
  const double z_mid = h - mean_coordinate(m.water, mid_row, 1);

  const double t_end = c.periods / r.f_ref;
  const double sample_dt = 1.0 / (r.f_ref * c.samples_per_period);
  double next_sample = 0;
  const auto start = std::chrono::steady_clock::now();
  auto record = [&] {
    // Pressures are those of the step's last rate evaluation (at most one step old): sampling
    // must not evaluate again, which would change velocity Verlet's cached rates.
    const double t = m.time;
    r.samples.push_back({t, y_top0 - mean_coordinate(m.soil, top, 1), mean_of<field::Pressure>(m.water, base_row),
                         mean_of<field::Pressure>(m.water, mid_row), sigma * biot.settlement_step(t),
                         sigma * biot.p_step(z_base, t), sigma * biot.p_step(z_mid, t)});
    r.p_base_max = std::max(r.p_base_max, r.samples.back().p_base);
  };
  const double eps = 1e-9 * r.dt;
  while (m.time < t_end - eps) {
    if (m.time >= next_sample - eps) {
      record();
      next_sample += sample_dt;
      if (progress) progress(m.time / t_end);
    }
    step.step(m, std::min(r.dt, t_end - m.time));
    ++r.steps;
    if (!std::isfinite(m.soil.get<field::Position>(top.front())[1])) {
      throw std::runtime_error("step load: the run blew up at t = " + std::to_string(m.time) + " s");
    }
  }
  record();
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::vector<double> t, dp, ds;
  for (const auto& x : r.samples) {
    t.push_back(x.time);
    dp.push_back(x.p_base - x.p_base_biot);
    ds.push_back(x.settlement - x.settlement_biot);
  }
  r.base_pressure = verification::fit_oscillation(t, dp);
  r.settlement = verification::fit_oscillation(t, ds);
  return r;
}

}  // namespace sphmix
