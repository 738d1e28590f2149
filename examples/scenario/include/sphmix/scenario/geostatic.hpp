#pragma once
/// \file
/// Geostatic stage and two-stage consolidation (physics.md §4, "Hydrostatic / geostatic"):
/// the consolidation layer of a ConsolidationScenario, with gravity, in the walled box under
/// its servo-controlled porous plate.
///
/// Stage 1 (geostatic): the layer starts at the rest state (hydrostatic p ≈ γ_w depth,
/// σ′_v ≈ −γ′ depth, σ′_h = K₀ σ′_v; see set_geostatic_state) with the plate's target stress at
/// 0 and must stay there: no drift of p or σ′, no motion.
/// Stage 2 (consolidation): on the equilibrated state, in memory, the plate's target steps to
/// the load σ (the scenario's load, its ramp counted from the stage start). The plate carries
/// its state over (Plate::State). The excess pore pressure — the pressure above the stage-1
/// state, measured at the same probes — is compared with 1-D Biot for the fluid stiffness used,
/// superposed (Duhamel) over the plate stress measured from the stage start, as in the
/// single-stage case.

#include <sphmix/analysis/probes.hpp>
#include <sphmix/scenario/consolidation_setup.hpp>
#include <sphmix/scenario/verification_setup.hpp>
#include <sphmix/verification/biot1d.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix {

struct GeostaticCase {
  /// The consolidation scenario (geometry, materials, load, numerics); gravity is forced on.
  ConsolidationScenario base = [] {
    ConsolidationScenario s;
    s.geometry.width = 2.0;
    s.numerics.gravity = 9.81;
    return s;
  }();
  double geostatic_time = 0.5;                          ///< length of stage 1 [s]
  double consolidation_time = 2.0;                      ///< length of stage 2 [s]
  std::vector<double> profile_times = {0.5, 1.0, 2.0};  ///< stage-2 times of the comparisons [s]
  /// Form of the water pressure gradient. The difference form, because the sum form's force
  /// from the ~100 kPa background pressure at depth lets the water lattice buckle under
  /// compression (terms::WaterPressureGradient): at Δd = 0.25 m single deep water particles
  /// drifted at a rate growing e-fold every ≈ 0.5 s and the error at 5 s after loading was 7 % of
  /// the load. Every water surface here is a ghost wall or the drained plate.
  terms::PressureGradientForm pressure_form = terms::PressureGradientForm::difference;
};

struct GeostaticResult {
  MixtureConstants constants{};
  // Stage 1, at its end: errors as fractions of the largest value of each field.
  double p_error = 0;       ///< max |p − p_hydrostatic| / p_max over the water particles
  double sv_error = 0;      ///< max |σ′_v + σ′_v,ref| / |σ′_v|_max over the soil particles
  double k0_error = 0;      ///< max |σ′_h/σ′_v − K₀|/K₀, deeper than one support radius
  double p_drift = 0;       ///< max |p(end) − p(mid-stage)| / p_max
  double displacement = 0;  ///< max particle displacement over stage 1 [m]
  double water_speed = 0;   ///< max water particle speed at the end of stage 1 [m/s]
  double settle_scale = 0;  ///< γ′H²/(2M): the self-weight settlement, the scale of a displacement that matters
  // Stage 2.
  struct Profile {
    double time;  ///< from the stage start [s]
    std::vector<double> depth, p_excess, p_ref;
    double worst = 0;  ///< max |p_excess − p_ref| / σ
  };
  std::vector<Profile> profiles;
  double worst_late = 0;                             ///< max over the profiles with t ≥ 0.5 s
  std::vector<std::array<double, 2>> plate_history;  ///< (t from the stage start, measured stress)
  double wall_seconds = 0;
  long steps = 0;
  double dt = 0;
};

inline GeostaticResult run_geostatic(const GeostaticCase& c, const std::function<void(double)>& progress = {}) {
  ConsolidationScenario s1 = c.base;
  if (!(s1.numerics.gravity > 0)) s1.numerics.gravity = 9.81;
  // The two-stage case is validated with the midpoint scheme (docs/validation.md), whatever
  // the base scenario's integrator.
  s1.numerics.integrator = IntegratorKind::midpoint;
  ConsolidationScenario s2 = s1;
  s1.load.stress = 0;
  // The plate's target is a function of the absolute time: a ramp would count from t = 0,
  // not from the stage start, so stage 2 is a step load (the servo's own rise is measured
  // and enters the Biot reference through the Duhamel superposition).
  s2.load.ramp_time = 0;
  validate(s2);
  const double h = s1.geometry.height, w = s1.geometry.width;
  ConsolidationMixture m = make_consolidation_mixture(s1);
  GeostaticResult r;
  const MixtureConstants k = mixture_constants(s1, s1.numerics.gravity);
  r.constants = k;
  set_geostatic_state(m, h, k.k0());

  ConsolidationStep provisional = make_consolidation_step(s1, 1.0);
  r.dt = provisional.time_step(m).dt;
  if (s1.numerics.time_step > 0) r.dt = std::min(r.dt, s1.numerics.time_step);
  ConsolidationStep step1 = make_consolidation_step(s1, r.dt);
  step1.term<terms::WaterPressureGradient>().form = c.pressure_form;

  const auto start = std::chrono::steady_clock::now();
  const double total = c.geostatic_time + c.consolidation_time;
  const double eps = 1e-9 * r.dt;
  const std::vector<Vec<2, double>> xs0(m.soil.get<field::Position>().begin(), m.soil.get<field::Position>().end());
  const std::vector<Vec<2, double>> xw0(m.water.get<field::Position>().begin(), m.water.get<field::Position>().end());
  const double z_max = h - 0.5 * s1.geometry.spacing;
  const double p_max = hydrostatic_pressure(m, z_max);
  const double sv_max = k.gamma_buoyant * z_max;
  std::vector<double> p_mid;

  // ---- stage 1 --------------------------------------------------------------------------
  while (m.time < c.geostatic_time - eps) {
    step1.step(m, std::min(r.dt, c.geostatic_time - m.time));
    ++r.steps;
    if (p_mid.empty() && m.time >= 0.5 * c.geostatic_time) {
      const auto& p = m.water.get<field::Pressure>();
      p_mid.assign(p.begin(), p.begin() + std::ptrdiff_t(m.water.owned_size()));
    }
    if (progress) progress(m.time / total);
  }
  step1.evaluate(m);
  const double reach = m.kernel.support_radius();
  for (index_t a = 0; a < m.water.owned_size(); ++a) {
    const double z = h - m.water.get<field::Position>(a)[1];
    const double p = m.water.get<field::Pressure>(a);
    r.p_error = std::max(r.p_error, std::abs(p - hydrostatic_pressure(m, z)) / p_max);
    if (a < p_mid.size()) r.p_drift = std::max(r.p_drift, std::abs(p - p_mid[a]) / p_max);
    if (a < xw0.size()) r.displacement = std::max(r.displacement, (m.water.get<field::Position>(a) - xw0[a]).norm());
    r.water_speed = std::max(r.water_speed, m.water.get<field::Velocity>(a).norm());
  }
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    const double z = h - m.soil.get<field::Position>(i)[1];
    const auto& sg = m.soil.get<field::EffectiveStress>(i);
    const double sv_ref = -(1 - k.n) * (s1.soil.grain_density * s1.numerics.gravity * z - hydrostatic_pressure(m, z));
    r.sv_error = std::max(r.sv_error, std::abs(sg(1, 1) - sv_ref) / sv_max);
    if (z > reach) r.k0_error = std::max(r.k0_error, std::abs(sg(0, 0) / sg(1, 1) - k.k0()) / k.k0());
    r.displacement = std::max(r.displacement, (m.soil.get<field::Position>(i) - xs0[i]).norm());
  }
  r.settle_scale = k.gamma_buoyant * h * h / (2 * k.M);

  // ---- stage 2: the load on the equilibrated state, in memory -------------------------
  const double t1 = m.time;
  // The scenario's load with its ramp counted from the stage start.
  ConsolidationStep step2 = make_consolidation_step(s2, r.dt);
  step2.term<terms::WaterPressureGradient>().form = c.pressure_form;
  {
    Plate<2>::State st = consolidation_plate(step1).state();
    consolidation_plate(step2).set_state(std::move(st));
  }
  Plate<2>& plate = consolidation_plate(step2);
  const double sigma = s2.load.stress;
  const double step_dt = r.dt;
  // Probes on the centreline every spacing, with their pressure at the end of stage 1.
  std::vector<double> depth;
  std::vector<Vec<2, double>> probes;
  for (double z = 0; z <= h + 1e-9; z += s2.output.profile_spacing) {
    depth.push_back(std::min(z, h));
    probes.push_back(Vec<2, double>(0.5 * w, h - std::min(z, h)));
  }
  const std::vector<double> p_rest = probe_water_pressure(m, probes);
  const verification::Biot1D biot(h, k.M, k.K_f, k.n, s2.soil.conductivity, k.gamma_w);
  verification::LoadHistory load;
  load.add(0.0, 0.0);
  std::size_t next = 0;
  const double t_end = t1 + c.consolidation_time;
  while (m.time < t_end - eps) {
    double target = t_end;
    if (next < c.profile_times.size()) target = std::min(target, t1 + c.profile_times[next]);
    step2.step(m, std::min(step_dt, target - m.time));
    ++r.steps;
    load.add(m.time - t1, plate.measured_stress());
    r.plate_history.push_back({m.time - t1, plate.measured_stress()});
    if (!std::isfinite(plate.measured_stress())) throw std::runtime_error("geostatic: the run blew up");
    if (next < c.profile_times.size() && m.time >= t1 + c.profile_times[next] - eps) {
      step2.evaluate(m);
      const std::vector<double> p = probe_water_pressure(m, probes);
      GeostaticResult::Profile pr;
      pr.time = m.time - t1;
      pr.depth = depth;
      pr.p_ref = biot.p_profile(load, depth, pr.time);
      for (std::size_t j = 0; j < depth.size(); ++j) {
        pr.p_excess.push_back(p[j] - p_rest[j]);
        pr.worst = std::max(pr.worst, std::abs(pr.p_excess[j] - pr.p_ref[j]) / sigma);
      }
      if (pr.time >= 0.5 - 1e-9) r.worst_late = std::max(r.worst_late, pr.worst);
      r.profiles.push_back(std::move(pr));
      ++next;
    }
    if (progress) progress(m.time / total);
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace sphmix
