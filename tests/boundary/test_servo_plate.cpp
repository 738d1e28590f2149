// The servo-controlled plate (eq. 29–30) on a confined elastic dry block: it reaches and holds
// its target stress, with the time constant its gain implies, and the block carries that stress.
//
// Eq. 29 moves the plate at v = α A Δt/(2Σm) (σ_g − σ_m): a dashpot. With the block quasi-static
// (σ_m ≈ M u/H, oedometric between free-slip walls, M = λ + 2G) the plate displacement obeys
// du/dt = (αAΔt/(2Σm)) (σ_g − M u/H): σ_m approaches σ_g exponentially with
// τ = 2 Σm H/(α A Δt M), within 1 % after τ ln 100. Choosing τ = N_τ H/c (c = √(M/ρ_s), N_τ of
// a few) keeps the block quasi-static (its first mode has period 4H/c ≪ τ).
#include "common.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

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
