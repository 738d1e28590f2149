// A dry elastic block on a rigid plane (a fixed contact Plate) under gravity tilted by θ,
// Coulomb friction μ (physics.md §4, "Frictional contact"): it sticks when tan θ ≤ μ and
// otherwise slides with the rigid-body acceleration g (sin θ − μ cos θ); the plate carries the
// block's weight, and penetration stays within what the penetration factor ς allows.
#include "common.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace sphmix;
using namespace sphmix::test;

namespace {

using SlideStep = SteppingPolicy<Boundaries<Plate<2>>, terms::MassAndPorosity, terms::EffectiveStressRate,
                                 terms::EffectiveStressDivergence, terms::SoilArtificialViscosity, terms::Gravity>;

constexpr double kDd = 0.1, kLength = 1.0, kHeight = 0.5;

struct SlideResult {
  double t_end = 0;
  double v_abs_max = 0;      // largest |mean tangential velocity| over the run [m/s]
  double x_half = 0, x_end = 0;  // mean tangential displacement at t_end/2 and t_end [m]
  double accel = 0;          // fitted mean tangential acceleration after settling [m/s²]
  double mean_stress = 0;    // plate's measured normal stress, averaged after settling [Pa]
  double penetration = 0;    // Plate::max_penetration_ratio()
};

SlideResult slide(double theta, double mu, double varsigma, double t_end, double t_fit) {
  const Material mat;
  const Vec<2, double> g(kG * std::sin(theta), -kG * std::cos(theta));
  // The block's bottom row sits at Δd/2 above the plane y = 0: exactly the contact distance.
  auto m = make_block(mat, kDd, Vec<2, double>(0, 0), Vec<2, double>(kLength, kHeight), false, g);
  Plate<2>::Options o;
  o.point = Vec<2, double>::Zero();
  o.normal = Vec<2, double>(0, 1);
  o.area = kLength;
  o.contact_distance = 0.5 * kDd;
  o.penetration_factor = varsigma;
  o.friction = mu;
  o.servo = false;
  o.velocity = Vec<2, double>::Zero();
  SlideStep step(Boundaries<Plate<2>>(Plate<2>(o)), terms::MassAndPorosity{}, terms::EffectiveStressRate{},
                 terms::EffectiveStressDivergence{}, terms::SoilArtificialViscosity{}, terms::Gravity{});
  const Plate<2>& plate = std::get<0>(step.boundaries().handlers);
  // Dry soil: the CFL step on the skeleton's own P-wave speed √(M/ρ_s).
  const double rho_s = (1 - kN0) * kRhoS;
  const double dt = 0.2 * m.kernel.h() / std::sqrt(mat.p_wave_modulus() / rho_s);
  const std::vector<Vec<2, double>> x0(m.soil.get<field::Position>().begin(), m.soil.get<field::Position>().end());
  auto mean_dx = [&] {
    double dx = 0;
    for (index_t i = 0; i < m.soil.owned_size(); ++i) dx += m.soil.get<field::Position>(i)[0] - x0[i][0];
    return dx / double(m.soil.owned_size());
  };
  std::vector<double> ts, vs;
  SlideResult r;
  double stress_sum = 0;
  const int steps = int(std::ceil(t_end / dt));
  for (int s = 0; s < steps; ++s) {
    step.step(m, dt);
    const double v = mean_soil_velocity(m)[0];
    r.v_abs_max = std::max(r.v_abs_max, std::abs(v));
    if (s == steps / 2) r.x_half = mean_dx();
    if (m.time >= t_fit) {
      ts.push_back(m.time);
      vs.push_back(v);
      stress_sum += plate.measured_stress();
    }
  }
  r.t_end = m.time;
  r.x_end = mean_dx();
  r.accel = slope(ts, vs);
  r.mean_stress = stress_sum / double(ts.size());
  r.penetration = plate.max_penetration_ratio();
  return r;
}

constexpr double deg = std::numbers::pi / 180;
const double rho_s = (1 - kN0) * kRhoS;

}  // namespace

// The contact is a velocity correction at the end of the step; the stepping policy also puts
// the last step's contact force into the velocities it predicts inside the step
// (Plate::constrain_predicted). Without that the mid-step evaluation sees the resting row
// unconstrained and the block creeps at a rate ∝ Δt (measured: 4.25 times the elastic bound
// over the second half of this run); with it, it holds.
TEST_CASE("a block on a plane with tan(theta) <= mu sticks", "[boundary][contact][friction]") {
  const double mu = 0.5;
  const double theta = std::atan(0.5 * mu);  // well inside the friction cone
  const double varsigma = 0.01;
  const auto r = slide(theta, mu, varsigma, 0.4, 0.1);
  // Free sliding without friction would reach g sin θ t and ½ g sin θ t².
  const double v_free = kG * std::sin(theta) * r.t_end;
  // A stuck elastic layer under the tangential body force ρ g sin θ shears by
  // u(y) = (ρ g sin θ/G)(H y − y²/2), mean ū = ρ g sin θ H²/(3G); under a sudden load the
  // mean oscillates about ū with an amplitude of at most ū, so between any two later times it
  // moves by at most 2ū. A creeping block moves steadily instead.
  const double u_el = rho_s * kG * std::sin(theta) * kHeight * kHeight / (3 * kShear);
  const double late = r.x_end - r.x_half;
  const double weight = rho_s * kLength * kHeight * kG * std::cos(theta) / kLength;
  std::printf("[sliding] stick: theta = %.2f deg, mu = %.2f: |v|max/(g sin(theta) t) = %.3e; displacement over "
              "the second half %.3e m = %.2f x the elastic bound 2 u_el = %.3e m; plate stress / weight = %.4f; "
              "max penetration/d0 = %.3e (varsigma = %.2f)\n",
              theta / deg, mu, r.v_abs_max / v_free, late, late / (2 * u_el), 2 * u_el, r.mean_stress / weight,
              r.penetration, varsigma);
  INFO("max |v| " << r.v_abs_max << " m/s against g sin(theta) t = " << v_free);
  CHECK(r.v_abs_max <= 1e-2 * v_free);
  INFO("mean displacement over the second half " << late << " m, elastic bound 2 u_el = " << 2 * u_el << " m");
  CHECK(std::abs(late) <= 2 * u_el);
  INFO("plate stress " << r.mean_stress << " Pa, weight per area " << weight << " Pa");
  CHECK(std::abs(r.mean_stress - weight) <= 0.01 * weight);
  CHECK(r.penetration <= varsigma);
  CHECK(r.penetration > 0);  // the block really rests on the plate
}

TEST_CASE("a block on a plane with tan(theta) > mu slides at g (sin - mu cos)", "[boundary][contact][friction]") {
  const double mu = 0.3;
  const double theta = 30 * deg;
  REQUIRE(std::tan(theta) > mu);
  for (const double varsigma : {0.01, 0.2}) {
    const auto r = slide(theta, mu, varsigma, 0.5, 0.1);
    const double expected = kG * (std::sin(theta) - mu * std::cos(theta));
    const double err = (r.accel - expected) / expected;
    const double weight = rho_s * kLength * kHeight * kG * std::cos(theta) / kLength;
    std::printf("[sliding] slide: theta = %.1f deg, mu = %.2f, varsigma = %.2f: a = %.5f m/s^2, theory %.5f, "
                "error %+.3f %%; plate stress / weight = %.4f; max penetration/d0 = %.3e\n",
                theta / deg, mu, varsigma, r.accel, expected, 100 * err, r.mean_stress / weight, r.penetration);
    INFO("varsigma " << varsigma << ": fitted acceleration " << r.accel << " m/s^2, theory " << expected);
    CHECK(std::abs(err) <= 0.02);
    INFO("plate stress " << r.mean_stress << " Pa, weight per area " << weight << " Pa");
    CHECK(std::abs(r.mean_stress - weight) <= 0.01 * weight);
    CHECK(r.penetration <= varsigma);
    CHECK(r.penetration > 0);
  }
}
