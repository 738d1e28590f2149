// Consolidation with gravity on, started from the geostatic state (setup/geostatic.hpp): the
// consolidation example's layer (make_consolidation_mixture, make_consolidation_step) as a 2 m
// strip (free-slip walls make it 1-D, as the 20 m layer), Δd = 0.5 m, g = 9.81 m/s².
//  - The state itself against the formulas (physics.md §4): p = γ_w z to Tait's compressibility
//    (checked against a numerical integration of dp/dz = ρ̃(p) g), σ′_v = −γ′ d, K₀σ′_v.
//  - No load: the layer must stay at that state; the drift of p and σ′, the plate's travel and
//    measured stress are bounded by a fraction of what the loaded comparison must resolve.
//  - A 15 kPa load ramped over 1 s: the excess pore pressure (above hydrostatic below the
//    drained plate) follows 1-D Biot for the K_f used, Duhamel over the measured plate stress,
//    within 5 % of the load for t ≥ the end of the ramp, and the settlement Biot's, as the
//    paper case does without gravity.
#include <sphmix/analysis/probes.hpp>
#include <sphmix/scenario/consolidation_setup.hpp>
#include <sphmix/setup/geostatic.hpp>
#include <sphmix/verification/biot1d.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace sphmix;

namespace {

ConsolidationScenario gravity_strip(double stress, IntegratorKind integrator) {
  ConsolidationScenario s;
  s.geometry.width = 2.0;
  s.numerics.gravity = 9.81;
  s.numerics.integrator = integrator;
  s.load.stress = stress;
  s.load.ramp_time = 1.0;
  validate(s);
  return s;
}

const char* name_of(IntegratorKind k) { return k == IntegratorKind::velocity_verlet ? "verlet" : "midpoint"; }

/// Hydrostatic pressure at depth z by a fine RK4 integration of dp/dz = ρ̃(p) g: an
/// independent check of the closed form the state uses.
double integrated_hydrostatic(const TaitWater<>& eos, double g, double z) {
  const int n = 2000;
  const double dz = z / n;
  double p = 0;
  auto f = [&](double pp) { return eos.density(pp) * g; };
  for (int k = 0; k < n; ++k) {
    const double k1 = f(p), k2 = f(p + 0.5 * dz * k1), k3 = f(p + 0.5 * dz * k2), k4 = f(p + dz * k3);
    p += dz / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return p;
}

}  // namespace

TEST_CASE("the geostatic state: hydrostatic Tait pore pressure, buoyant effective stress, K0 laterally",
          "[validation][gravity][geostatic]") {
  const ConsolidationScenario s = gravity_strip(0.0, IntegratorKind::velocity_verlet);
  const double g = s.numerics.gravity, h = s.geometry.height, n = s.soil.porosity;
  const double gamma_w = s.water.density * g;
  const double gamma_p = (1 - n) * (s.soil.grain_density - s.water.density) * g;
  const double nu = s.poisson_ratio();
  const double k0 = nu / (1 - nu);
  const TaitWater<> eos(s.water.density, s.water.sound_speed);

  SECTION("the consolidation layer (water table at its top)") {
    const ConsolidationMixture stress_free =
        make_saturated_box<2>(s, Vec<2, double>::Zero(), Vec<2, double>(s.geometry.width, h));
    const ConsolidationMixture m = make_consolidation_mixture(s);
    double p_err = 0, p_lin = 0, sv_err = 0, k0_err = 0, eos_err = 0, vol_err = 0;
    for (index_t a = 0; a < m.water.owned_size(); ++a) {
      const double z = h - m.water.get<field::Position>(a)[1];
      const double p = m.water.get<field::Pressure>(a);
      p_err = std::max(p_err, std::abs(p - integrated_hydrostatic(eos, g, z)));
      p_lin = std::max(p_lin, std::abs(p - gamma_w * z) / (gamma_w * z));
      // The pressure the mixture computes from the density is the one set.
      eos_err = std::max(eos_err, std::abs(eos.pressure(m.water.get<field::Density>(a) / n) - p));
      // Masses scale with the density: the volumes still tile the lattice.
      const double v = m.water.get<field::Mass>(a) / m.water.get<field::Density>(a);
      const double v0 = stress_free.water.get<field::Mass>(a) / stress_free.water.get<field::Density>(a);
      vol_err = std::max(vol_err, std::abs(v - v0) / v0);
    }
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      const double z = h - m.soil.get<field::Position>(i)[1];
      const Mat3<double>& sg = m.soil.get<field::EffectiveStress>(i);
      const double sv_ref = -(1 - n) * (s.soil.grain_density * g * z - integrated_hydrostatic(eos, g, z));
      sv_err = std::max(sv_err, std::abs(sg(1, 1) - sv_ref));
      k0_err = std::max({k0_err, std::abs(sg(0, 0) - k0 * sv_ref), std::abs(sg(2, 2) - k0 * sv_ref)});
      CHECK(sg(0, 1) == 0.0);
      // Within Tait's compressibility of the incompressible −γ′z: 0.5 % at the base.
      CHECK(std::abs(sg(1, 1) + gamma_p * z) <= 0.01 * gamma_p * z);
    }
    std::printf(
        "[gravity] state: |p - p_RK4| %.3g Pa, |p/(gamma_w z) - 1| <= %.3f %%, |sigma'_v - ref| %.3g Pa, "
        "|sigma'_h - K0 sigma'_v| %.3g Pa, EOS round trip %.3g Pa, volume %.3g\n",
        p_err, 100 * p_lin, sv_err, k0_err, eos_err, vol_err);
    CHECK(p_err <= 1e-6 * gamma_w * h);
    CHECK(sv_err <= 1e-6 * gamma_w * h);
    CHECK(k0_err <= 1e-6 * gamma_w * h);
    CHECK(eos_err <= 1e-8 * gamma_w * h);
    CHECK(vol_err <= 1e-12);
    // Tait water is stiffer than linear by p/(2 K_f) at first order: 0.52 % at 9.75 m.
    CHECK(p_lin <= 0.006);
    CHECK(p_lin >= 0.004);
  }

  SECTION("a layer under ponded water (water table above the surface), K0 given") {
    ConsolidationMixture m = make_saturated_box<2>(s, Vec<2, double>::Zero(), Vec<2, double>(s.geometry.width, h));
    GeostaticLayer layer;
    layer.surface = h;
    layer.water_table = h + 2.0;
    layer.k0 = 0.5;
    set_geostatic_state(m, layer);
    const double p_surface = integrated_hydrostatic(eos, g, 2.0);
    double sv_err = 0, p_err = 0;
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      const double y = m.soil.get<field::Position>(i)[1];
      const Mat3<double>& sg = m.soil.get<field::EffectiveStress>(i);
      // The ponded water adds pressure, not effective stress: σ′ carries the buoyant weight of
      // the soil below the surface only.
      const double sv_ref =
          -(1 - n) * (s.soil.grain_density * g * (h - y) - (integrated_hydrostatic(eos, g, h + 2 - y) - p_surface));
      sv_err = std::max({sv_err, std::abs(sg(1, 1) - sv_ref), std::abs(sg(0, 0) - 0.5 * sv_ref)});
    }
    for (index_t a = 0; a < m.water.owned_size(); ++a) {
      const double y = m.water.get<field::Position>(a)[1];
      p_err = std::max(p_err, std::abs(m.water.get<field::Pressure>(a) - integrated_hydrostatic(eos, g, h + 2 - y)));
    }
    CHECK(sv_err <= 1e-6 * gamma_w * h);
    CHECK(p_err <= 1e-6 * gamma_w * h);
    // Setting the state twice gives the same state (masses follow the density).
    const std::vector<double> mass(m.water.get<field::Mass>().begin(), m.water.get<field::Mass>().end());
    set_geostatic_state(m, layer);
    for (index_t a = 0; a < m.water.owned_size(); ++a) CHECK(m.water.get<field::Mass>(a) == Approx(mass[a]));
  }

  SECTION("gravity along any direction: heights and σ′_v along −g, K₀σ′_v across") {
    ConsolidationMixture m = make_saturated_box<2>(s, Vec<2, double>::Zero(), Vec<2, double>(s.geometry.width, h));
    const Vec<2, double> up = Vec<2, double>(1.0, 2.0).normalized();
    m.params.gravity = -g * up;
    GeostaticLayer layer;
    layer.surface = up.dot(Vec<2, double>(s.geometry.width, h));  // the highest corner
    layer.water_table = layer.surface;
    set_geostatic_state(m, layer);
    Vec<3, double> u3 = Vec<3, double>::Zero(), t3 = Vec<3, double>::Zero();
    u3.head<2>() = up;
    t3.head<2>() = Vec<2, double>(-up[1], up[0]);
    double err = 0;
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      const double d = layer.surface - up.dot(m.soil.get<field::Position>(i));
      const double sv = -(1 - n) * (s.soil.grain_density * g * d - integrated_hydrostatic(eos, g, d));
      const Mat3<double>& sg = m.soil.get<field::EffectiveStress>(i);
      const Vec<3, double> su = sg * u3;
      err = std::max({err, (su - sv * u3).norm(), std::abs(t3.dot(sg * t3) - k0 * sv), std::abs(sg(2, 2) - k0 * sv)});
    }
    for (index_t a = 0; a < m.water.owned_size(); ++a) {
      const double d = layer.surface - up.dot(m.water.get<field::Position>(a));
      err = std::max(err, std::abs(m.water.get<field::Pressure>(a) - integrated_hydrostatic(eos, g, d)));
    }
    CHECK(err <= 1e-6 * gamma_w * h);
  }

  SECTION("refused: a water table below the surface") {
    GeostaticLayer layer;
    layer.surface = h;
    layer.water_table = h - 1.0;
    CHECK_THROWS_AS(GeostaticProfile<double>(eos, s.soil.grain_density, g, layer, k0), std::invalid_argument);
  }
}

namespace {

/// A run of the gravity strip: the time loop of the consolidation example (full steps, the
/// matched servo, the scenario's time step), sampling the centreline at `times`.
struct GravityRun {
  struct Sample {
    double t;
    std::vector<double> p_excess, p_ref;
    double worst;  ///< max |p_excess − p_ref| / σ (σ = 15 kPa when unloaded: the load scale)
    double settlement, settlement_ref;
  };
  std::vector<Sample> samples;
  double p_change = 0;      ///< max over the samples and water particles of |p − p(0)| [Pa]
  double sigma_change = 0;  ///< max over the samples, soil particles and components of |σ′ − σ′(0)| [Pa]
  double p_drift = 0;       ///< max over water particles of |p(end) − p(settled)| [Pa]
  double sigma_drift = 0;   ///< the same for σ′ [Pa]
  double plate_stress = 0;  ///< max |measured plate stress − target| [Pa]
  double max_travel = 0;    ///< max |settlement| [m]
  double speed_settled = 0, speed_end = 0;  ///< max water speed at `settled` and at the end [m/s]
  long steps = 0;
};

/// `settled`: the sample time from which on the state must not drift.
GravityRun run_strip(const ConsolidationScenario& s, const std::vector<double>& times, double load_scale,
                     double settled = 1.0) {
  ConsolidationMixture m = make_consolidation_mixture(s);
  const TimeStepChoice limit = consolidation_time_step(s, m);
  ConsolidationStep step = make_consolidation_step(s, limit.dt);
  Plate<2>& plate = consolidation_plate(step);
  const double h = s.geometry.height, w = s.geometry.width;
  const TaitWater<> eos(s.water.density, s.water.sound_speed);
  const verification::Biot1D biot(h, s.constrained_modulus(), s.water_bulk_modulus(), s.soil.porosity,
                                  s.soil.conductivity, s.water.density * 9.81);
  std::vector<double> depths;
  std::vector<Vec<2, double>> probes;
  for (double z = 0; z <= h + 1e-9; z += 0.5) {
    depths.push_back(std::min(z, h));
    probes.push_back(Vec<2, double>(0.5 * w, h - std::min(z, h)));
  }
  const std::vector<double> p0(m.water.get<field::Pressure>().begin(), m.water.get<field::Pressure>().end());
  const std::vector<Mat3<double>> s0(m.soil.get<field::EffectiveStress>().begin(),
                                     m.soil.get<field::EffectiveStress>().end());
  verification::LoadHistory load;
  load.add(0.0, 0.0);
  GravityRun r;
  std::vector<double> p_settled;
  std::vector<Mat3<double>> s_settled;
  auto water_speed = [&] {
    double v = 0;
    for (index_t a = 0; a < m.water.owned_size(); ++a) v = std::max(v, m.water.get<field::Velocity>(a).norm());
    return v;
  };
  std::size_t next = 0;
  const double t_end = times.back();
  const double eps = 1e-9 * limit.dt;
  while (m.time < t_end - eps) {
    step.step(m, std::min(limit.dt, t_end - m.time));
    ++r.steps;
    REQUIRE(std::isfinite(plate.measured_stress()));
    load.add(m.time, plate.measured_stress());
    const double target = s.load.stress * std::min(1.0, m.time / s.load.ramp_time);
    r.plate_stress = std::max(r.plate_stress, std::abs(plate.measured_stress() - target));
    const double settlement = plate.displacement();
    r.max_travel = std::max(r.max_travel, std::abs(settlement));
    if (next < times.size() && m.time >= times[next] - eps) {
      step.evaluate(m);
      const std::vector<double> p = probe_water_pressure(m, probes);
      GravityRun::Sample smp;
      smp.t = m.time;
      smp.p_ref = biot.p_profile(load, depths, m.time);
      smp.worst = 0;
      for (std::size_t k = 0; k < depths.size(); ++k) {
        // Hydrostatic below the drained plate, which has moved down by the settlement.
        const double pe = p[k] - tait_hydrostatic_pressure(eos, s.numerics.gravity, h - settlement - probes[k][1]);
        smp.p_excess.push_back(pe);
        smp.worst = std::max(smp.worst, std::abs(pe - smp.p_ref[k]) / load_scale);
      }
      smp.settlement = settlement;
      smp.settlement_ref = biot.settlement(load, m.time);
      r.samples.push_back(std::move(smp));
      REQUIRE(m.water.owned_size() == p0.size());
      for (index_t a = 0; a < m.water.owned_size(); ++a)
        r.p_change = std::max(r.p_change, std::abs(m.water.get<field::Pressure>(a) - p0[a]));
      for (index_t i = 0; i < m.soil.owned_size(); ++i)
        r.sigma_change =
            std::max(r.sigma_change, (m.soil.get<field::EffectiveStress>(i) - s0[i]).cwiseAbs().maxCoeff());
      if (p_settled.empty() && m.time >= settled - eps) {
        p_settled.assign(m.water.get<field::Pressure>().begin(), m.water.get<field::Pressure>().end());
        s_settled.assign(m.soil.get<field::EffectiveStress>().begin(), m.soil.get<field::EffectiveStress>().end());
        r.speed_settled = water_speed();
      }
      ++next;
    }
  }
  REQUIRE(!p_settled.empty());
  for (index_t a = 0; a < m.water.owned_size(); ++a)
    r.p_drift = std::max(r.p_drift, std::abs(m.water.get<field::Pressure>(a) - p_settled[a]));
  for (index_t i = 0; i < m.soil.owned_size(); ++i)
    r.sigma_drift =
        std::max(r.sigma_drift, (m.soil.get<field::EffectiveStress>(i) - s_settled[i]).cwiseAbs().maxCoeff());
  r.speed_end = water_speed();
  return r;
}

}  // namespace

// No load, 3 s (the span of the loaded comparison below, 137 transits of the coupled wave).
// Bounds from what the loaded comparison must resolve: the excess pressure to 5 % of the 15 kPa
// load for t ≥ 1 s, the end of the ramp (≈ 1 % reached without gravity), and the settlement
// to 5 % of σH/M. At rest, the excess pressure on the centreline for t ≥ 1 s, the change of p
// on any water particle and the plate's measured stress stay within 0.5 % of the load (75 Pa,
// 0.08 % of the 98 kPa at the base), the top within 1 % of σH/M (67 µm), and from 1 s to 3 s
// neither p nor σ′ changes by more than 0.5 % of the load.
// The initial state is not exactly the discrete model's equilibrium: the soil artificial
// stress acts on the plate's soil ghosts, whose stress continues σ′_v ≈ −γ′d through zero
// into tension above the drained surface, and pushes the top row down by 178 N/m³ (2.7 % of
// its buoyant weight; every other term balances to 0.02 N/m³ in the interior, 34 N/m³ on the
// bottom row). The skeleton takes that up within ≈ 0.2 s as an odd–even pattern of σ′_v along
// the rows, up to 180 Pa near the top (0.27 % of the geostatic σ′_v at the base,
// γ′H = 66 kPa: bounded by 0.5 % of it), with 36 µm of travel; the small excess pressure it
// raises dissipates over the consolidation time H²/c_v ≈ 8 s (the drift from 1 s to 3 s), and
// the water slows down.
TEST_CASE("with gravity and no load the consolidation layer stays at its geostatic state",
          "[validation][gravity][geostatic]") {
  set_threads(1);
  const ConsolidationScenario s = gravity_strip(0.0, IntegratorKind::velocity_verlet);
  const double load = 15e3;
  const double s_final = load * s.geometry.height / s.constrained_modulus();
  const double n = s.soil.porosity;
  const double sv_base = (1 - n) * (s.soil.grain_density - s.water.density) * s.numerics.gravity * s.geometry.height;
  const GravityRun r = run_strip(s, {0.1, 0.2, 0.5, 1.0, 2.0, 3.0}, load);
  double worst = 0, worst_early = 0;
  for (const auto& smp : r.samples) {
    double& w = smp.t >= 1.0 - 1e-9 ? worst : worst_early;
    w = std::max(w, smp.worst);
  }
  std::printf(
      "[gravity] rest, 3 s (%ld steps): excess p on the centreline <= %.3f %% of 15 kPa for t >= 1 s (%.3f %% "
      "before); change from the initial "
      "state: p %.3g Pa, sigma' %.3g Pa (%.3f %% of gamma' H), plate stress %.3g Pa, travel %.3g m (%.3f %% of "
      "sigma H/M); drift 1 s -> 3 s: p %.3g Pa, sigma' %.3g Pa; max water speed %.3g m/s at 1 s, %.3g at 3 s\n",
      r.steps, 100 * worst, 100 * worst_early, r.p_change, r.sigma_change, 100 * r.sigma_change / sv_base, r.plate_stress, r.max_travel,
      100 * r.max_travel / s_final, r.p_drift, r.sigma_drift, r.speed_settled, r.speed_end);
  CHECK(worst <= 0.005);
  CHECK(r.p_change <= 0.005 * load);
  CHECK(r.plate_stress <= 0.005 * load);
  CHECK(r.max_travel <= 0.01 * s_final);
  CHECK(r.sigma_change <= 0.005 * sv_base);
  CHECK(r.sigma_drift <= 0.005 * load);
  CHECK(r.p_drift <= 0.005 * load);
  CHECK(r.speed_end < r.speed_settled);
}

TEST_CASE("with gravity, the excess pore pressure and settlement under a ramped load follow Biot",
          "[validation][gravity][geostatic][long]") {
  set_threads(1);
  const IntegratorKind kind = GENERATE(IntegratorKind::velocity_verlet, IntegratorKind::midpoint);
  const ConsolidationScenario s = gravity_strip(15e3, kind);
  const GravityRun r = run_strip(s, {1.0, 2.0, 3.0}, s.load.stress);
  REQUIRE(r.samples.size() == 3);
  for (const auto& smp : r.samples) {
    const double settle_err = (smp.settlement - smp.settlement_ref) / smp.settlement_ref;
    std::printf("[gravity] %s, t = %.3f s: max |p_excess - p_Biot| %.2f %% of the load, settlement %.4e m vs Biot "
                "%.4e m (%+.2f %%)\n",
                name_of(kind), smp.t, 100 * smp.worst, smp.settlement, smp.settlement_ref, 100 * settle_err);
    CHECK(smp.worst <= 0.05);
    CHECK(std::abs(settle_err) <= 0.05);
  }
}
