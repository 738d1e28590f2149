// The servo-controlled plate (eq. 29–30) on a confined elastic dry block: it reaches and holds
// its target stress, with the time constant its gain implies, and the block carries that stress.
//
// Eq. 29 moves the plate at v = α A Δt/(2Σm) (σ_g − σ_m): a dashpot. With the block quasi-static
// (σ_m ≈ M u/H, oedometric between free-slip walls, M = λ + 2G) the plate displacement obeys
// du/dt = (αAΔt/(2Σm)) (σ_g − M u/H): σ_m approaches σ_g exponentially with
// τ = 2 Σm H/(α A Δt M), within 1 % after τ ln 100. Choosing τ = N_τ H/c (c = √(M/ρ_s), N_τ of
// a few) keeps the block quasi-static (its first mode has period 4H/c ≪ τ).
#include "common.hpp"

#include <sphmix/scenario/consolidation_setup.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <string>

using namespace sphmix;
using namespace sphmix::test;

namespace {
using ServoStep = SteppingPolicy<Boundaries<GhostBox<2>>, terms::MassAndPorosity, terms::EffectiveStressRate,
                                 terms::EffectiveStressDivergence, terms::SoilArtificialViscosity>;
}  // namespace

TEST_CASE("a servo plate reaches and holds its target stress with the time constant of its gain", "[boundary][servo]") {
  const Material mat;
  const double dd = 0.1, width = 0.6, height = 2.0;
  const double sigma_g = 20e3;  // target [Pa], compressive positive
  auto m = make_block(mat, dd, Vec<2, double>(0, 0), Vec<2, double>(width, height), false);
  const double rho_s = (1 - kN0) * kRhoS;
  const double modulus = mat.p_wave_modulus();
  const double c = std::sqrt(modulus / rho_s);
  const double dt = 0.2 * m.kernel.h() / c;  // dry soil: CFL on the skeleton's P-wave
  const double transit = height / c;
  const double n_tau = 5;
  const double tau_wanted = n_tau * transit;
  // Σm: the servo's mass, the particles within one spacing of the plate: the top row.
  const double sigma_mass = rho_s * width * dd;
  const double area = width;
  const double alpha = 2 * sigma_mass * height / (area * dt * modulus * tau_wanted);
  const double tau = 2 * sigma_mass * height / (alpha * area * dt * modulus);
  const double t_settle_theory = tau * std::log(100.0);

  std::vector<WallPlane<2>> walls{{Vec<2, double>(0, 0), Vec<2, double>(1, 0)},
                                  {Vec<2, double>(width, 0), Vec<2, double>(-1, 0)},
                                  {Vec<2, double>(0, 0), Vec<2, double>(0, 1)}};
  Plate<2>::Options top;
  top.point = Vec<2, double>(0, height);
  top.normal = Vec<2, double>(0, -1);
  top.area = area;
  top.contact_distance = 0.5 * dd;
  top.penetration_factor = 0.01;
  top.friction = 0;
  top.porous = false;
  top.servo = true;
  top.servo_gain = alpha;
  top.target = [sigma_g](double) { return sigma_g; };
  ServoStep step(Boundaries<GhostBox<2>>(GhostBox<2>(walls, {Plate<2>(top)}, Slip::free)), terms::MassAndPorosity{},
                 terms::EffectiveStressRate{}, terms::EffectiveStressDivergence{}, terms::SoilArtificialViscosity{});
  // The servo mass the plate will use is the top row, as assumed above.
  double top_row = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i)
    if (height - m.soil.get<field::Position>(i)[1] < dd) top_row += m.soil.get<field::Mass>(i);
  REQUIRE(top_row == Approx(sigma_mass).epsilon(1e-12));

  const double t_end = 1.5 * t_settle_theory;
  while (m.time < t_end) step.step(m, dt);
  const auto& hist = std::get<0>(step.boundaries().handlers).plates()[0].history();
  REQUIRE(!hist.empty());

  // Settling time: the first time after which |σ_m − σ_g| ≤ 1 % for good.
  double t_settle = 0;
  for (const auto& rec : hist)
    if (std::abs(rec.stress - sigma_g) > 0.01 * sigma_g) t_settle = rec.time;
  // Hold: mean and spread over the last part (after 1.2 τ ln 100).
  double sum = 0, lo = 1e300, hi = -1e300;
  int count = 0;
  for (const auto& rec : hist) {
    if (rec.time < 1.2 * t_settle_theory) continue;
    sum += rec.stress;
    lo = std::min(lo, rec.stress);
    hi = std::max(hi, rec.stress);
    ++count;
  }
  REQUIRE(count > 0);
  const double mean = sum / count;
  // Interior vertical effective stress (particles more than one support radius from every wall).
  const double reach = m.kernel.support_radius();
  const double plate_y = std::get<0>(step.boundaries().handlers).plates()[0].point()[1];
  double worst = 0, syy_sum = 0;
  int interior = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    const auto& x = m.soil.get<field::Position>(i);
    if (x[0] < reach || width - x[0] < reach || x[1] < reach || plate_y - x[1] < reach) continue;
    const double syy = m.soil.get<field::EffectiveStress>(i)(1, 1);
    worst = std::max(worst, std::abs(syy + sigma_g) / sigma_g);
    syy_sum += syy;
    ++interior;
  }
  REQUIRE(interior > 0);
  const double syy_mean = syy_sum / interior;
  std::printf(
      "[servo] alpha = %.4g, tau = %.4g s = %.1f wave transits; settling time (1 %%) %.4g s, "
      "theory tau ln 100 = %.4g s (ratio %.3f); last part: mean %.5g Pa (%+.3f %%), spread [%+.3f, %+.3f] %%; "
      "interior sigma'_yy mean %+.3f %%, worst %.3f %% off -sigma_g\n",
      alpha, tau, tau / transit, t_settle, t_settle_theory, t_settle / t_settle_theory, mean,
      100 * (mean - sigma_g) / sigma_g, 100 * (lo - sigma_g) / sigma_g, 100 * (hi - sigma_g) / sigma_g,
      100 * (syy_mean + sigma_g) / sigma_g, 100 * worst);
  INFO("settling time " << t_settle << " s, tau ln 100 = " << t_settle_theory << " s");
  CHECK(std::abs(t_settle - t_settle_theory) <= 0.2 * t_settle_theory);
  INFO("held stress mean " << mean << " Pa, range [" << lo << ", " << hi << "] Pa, target " << sigma_g);
  CHECK(std::abs(mean - sigma_g) <= 0.01 * sigma_g);
  CHECK(std::abs(lo - sigma_g) <= 0.01 * sigma_g);
  CHECK(std::abs(hi - sigma_g) <= 0.01 * sigma_g);
  INFO("interior sigma'_yy: mean " << syy_mean << " Pa, worst relative deviation " << worst);
  CHECK(worst <= 0.01);
}

// The consolidation set-up's automatic servo (servo_design: a dashpot matched to the undrained
// impedance ρ_mix c_u, integral time H/c_u, feed-forward stiffness M_u/H) on a drained
// saturated layer under a step load. A 2 m wide strip between free-slip walls is the same 1-D
// problem as the paper's 20 m layer. With the matched dashpot the top carries half the load
// while the first wave crosses the layer and back (2H/c_u), then the load up to the
// consolidation lag, which the integral removes within a few integral times. Bounds: the stress
// never exceeds the target by more than 10 %, the first step carries less than the target
// (it was 2.6 times the target when the plate's speed came from last step's stress), 90 % of
// the target is reached by 3 transits H/c_u and 1 % for good by 12, and the last stretch holds
// within ±1 % (no undamped oscillation). The two material sets differ in stiffness ratio
// K_f/(n M) (1.29 and 7.0), porosity, layer height and load.
TEST_CASE("the automatic servo loads a drained layer without overshoot within a few wave transits",
          "[boundary][servo]") {
  struct Set {
    std::string name;
    ConsolidationScenario s;
  };
  std::vector<Set> sets;
  {
    ConsolidationScenario s;  // the paper's materials and layer
    s.geometry.width = 2.0;
    sets.push_back({"paper", s});
  }
  {
    ConsolidationScenario s;  // a softer skeleton with stiffer water
    s.geometry.width = 2.0;
    s.geometry.height = 6.0;
    s.soil.lambda = 2e6;
    s.soil.shear_modulus = 3e6;
    s.soil.porosity = 0.4;
    s.soil.conductivity = 2e-3;
    s.water.sound_speed = 150.0;
    s.load.stress = 40e3;
    sets.push_back({"soft skeleton, stiff water", s});
  }
  for (auto& set : sets) {
    const ConsolidationScenario& s = set.s;
    auto m = make_consolidation_mixture(s);
    const double dt = consolidation_time_step(s, m).dt;
    auto step = make_consolidation_step(s, dt);
    const double transit = s.geometry.height / undrained_wave_speed(s);
    const double sigma_g = s.load.stress;
    const double t_end = 16 * transit;
    while (m.time < t_end) step.step(m, dt);
    const auto& hist = consolidation_plate(step).history();
    REQUIRE(!hist.empty());
    double peak = 0, t90 = -1, t_settle = 0, lo = 1e300, hi = -1e300;
    for (const auto& rec : hist) {
      peak = std::max(peak, rec.stress);
      if (t90 < 0 && rec.stress >= 0.9 * sigma_g) t90 = rec.time;
      if (std::abs(rec.stress - sigma_g) > 0.01 * sigma_g) t_settle = rec.time;
      if (rec.time > 13 * transit) {
        lo = std::min(lo, rec.stress);
        hi = std::max(hi, rec.stress);
      }
    }
    std::printf(
        "[servo auto] %s: transit %.4g s; first step %.3f of the target, peak %+.2f %%, 90 %% at %.2f transits, "
        "within 1 %% from %.2f transits; last 3 transits [%+.2f, %+.2f] %%\n",
        set.name.c_str(), transit, hist.front().stress / sigma_g, 100 * (peak / sigma_g - 1), t90 / transit,
        t_settle / transit, 100 * (lo / sigma_g - 1), 100 * (hi / sigma_g - 1));
    INFO(set.name);
    CHECK(hist.front().stress < sigma_g);
    CHECK(peak <= 1.10 * sigma_g);
    CHECK(t90 > 0);
    CHECK(t90 <= 3 * transit);
    CHECK(t_settle <= 12 * transit);
    CHECK(lo >= 0.99 * sigma_g);
    CHECK(hi <= 1.01 * sigma_g);
  }
}

// A ramp a few transits long (3.5 H/c_u, 0.2 s in the paper case) is the servo's hardest
// target: the feed-forward's rate must start without kicking a column that has not yet felt the
// ramp, and stop without carrying the plate past the target. Bounds (as for the step load): the
// plate never exceeds its ramping target by more than 10 % of the load, the first step
// included, and it holds the target within 1 % for good by 12 transits after the ramp's end.
TEST_CASE("the automatic servo follows a short ramp without overshoot", "[boundary][servo]") {
  ConsolidationScenario s;  // the paper's materials and layer
  s.geometry.width = 2.0;
  const double transit = s.geometry.height / undrained_wave_speed(s);
  s.load.ramp_time = 3.5 * transit;
  auto m = make_consolidation_mixture(s);
  const double dt = consolidation_time_step(s, m).dt;
  auto step = make_consolidation_step(s, dt);
  const double sigma = s.load.stress;
  const double t_end = s.load.ramp_time + 14 * transit;
  while (m.time < t_end) step.step(m, dt);
  const auto& hist = consolidation_plate(step).history();
  REQUIRE(!hist.empty());
  double worst = -1e300, t_settle = 0;
  for (const auto& rec : hist) {
    worst = std::max(worst, (rec.stress - rec.target) / sigma);
    if (std::abs(rec.stress - sigma) > 0.01 * sigma) t_settle = rec.time;
  }
  std::printf("[servo ramp] ramp %.4g s: first step %.1f Pa on a %.1f Pa target, worst excess %+.2f %% of the load, "
              "within 1 %% from %.2f transits after the ramp\n",
              s.load.ramp_time, hist.front().stress, hist.front().target, 100 * worst,
              (t_settle - s.load.ramp_time) / transit);
  CHECK(worst <= 0.10);
  CHECK(t_settle <= s.load.ramp_time + 12 * transit);
}
