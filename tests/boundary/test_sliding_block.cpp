// A dry elastic block on a rigid plane (a fixed contact Plate) under gravity tilted by θ,
// Coulomb friction μ (physics.md §4, "Frictional contact"): it sticks when tan θ ≤ μ and
// otherwise slides with the rigid-body acceleration g (sin θ − μ cos θ); the plate carries the
// block's weight, and penetration stays within what the penetration factor ς allows.
#include "common.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <numbers>

using namespace sphmix;
using namespace sphmix::test;

namespace {

template <int Dim>
using SlideStep = SteppingPolicy<Boundaries<Plate<Dim>>, terms::MassAndPorosity, terms::EffectiveStressRate,
                                 terms::EffectiveStressDivergence, terms::SoilArtificialViscosity, terms::Gravity>;

// The block: kLength along the slope (x), kHeight normal to it (y), in 3-D kDepth across (z).
constexpr double kDd = 0.1, kLength = 1.0, kHeight = 0.5, kDepth = 0.3;

struct SlideResult {
  double t_end = 0;
  double v_abs_max = 0;          // largest |mean tangential velocity| over the run [m/s]
  double x_half = 0, x_end = 0;  // mean tangential displacement at t_end/2 and t_end [m]
  double accel = 0;              // fitted mean tangential acceleration after settling [m/s²]
  double mean_stress = 0;        // plate's measured normal stress, averaged after settling [Pa]
  double penetration = 0;        // Plate::max_penetration_ratio()
};

template <int Dim>
SlideResult slide(double theta, double mu, double varsigma, double t_end, double t_fit) {
  using V = Vec<Dim, double>;
  const Material mat;
  const V g = kG * std::sin(theta) * V::UnitX() - kG * std::cos(theta) * V::UnitY();
  // The block's bottom row sits at Δd/2 above the plane y = 0: exactly the contact distance.
  V hi = V::Constant(kDepth);
  hi[0] = kLength;
  hi[1] = kHeight;
  auto m = make_block<Dim>(mat, kDd, V::Zero(), hi, false, g);
  // Start from the block's settled stress (tension positive): σ′_yy = −ρ g cos θ (H − y) from
  // the weight, σ′_xy = ρ g min(sin θ, μ cos θ)(H − y) from the tangential load the base
  // carries (all of it when sticking, μ times the normal load when sliding), σ′_zz = ν σ′_yy
  // in plane strain (a free face in 3-D). Starting stress-free instead drops the block onto the
  // plane and its normal bouncing (±1–2 % of the weight) makes the mean plate stress over the
  // fit window depend on where the window ends.
  {
    const double rho = (1 - kN0) * kRhoS;
    const double tangential = std::min(std::sin(theta), mu * std::cos(theta));
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      const double depth = kHeight - m.soil.template get<field::Position>(i)[1];
      Mat3<double> st = Mat3<double>::Zero();
      st(1, 1) = -rho * kG * std::cos(theta) * depth;
      st(0, 1) = st(1, 0) = rho * kG * tangential * depth;
      if (Dim == 2) st(2, 2) = mat.poisson() * st(1, 1);
      m.soil.template get<field::EffectiveStress>(i) = st;
    }
  }
  typename Plate<Dim>::Options o;
  o.point = V::Zero();
  o.normal = V::UnitY();
  o.area = Dim == 2 ? kLength : kLength * kDepth;
  o.contact_distance = 0.5 * kDd;
  o.penetration_factor = varsigma;
  o.friction = mu;
  o.servo = false;
  o.velocity = V::Zero();
  SlideStep<Dim> step(Boundaries<Plate<Dim>>(Plate<Dim>(o)), terms::MassAndPorosity{}, terms::EffectiveStressRate{},
                      terms::EffectiveStressDivergence{}, terms::SoilArtificialViscosity{}, terms::Gravity{});
  const Plate<Dim>& plate = std::get<0>(step.boundaries().handlers);
  // Dry soil: the CFL step on the skeleton's own P-wave speed √(M/ρ_s).
  const double rho_s = (1 - kN0) * kRhoS;
  const double dt = 0.2 * m.kernel.h() / std::sqrt(mat.p_wave_modulus() / rho_s);
  const std::vector<V> x0(m.soil.template get<field::Position>().begin(), m.soil.template get<field::Position>().end());
  auto mean_dx = [&] {
    double dx = 0;
    for (index_t i = 0; i < m.soil.owned_size(); ++i) dx += m.soil.template get<field::Position>(i)[0] - x0[i][0];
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
template <int Dim>
void check_stick() {
  const double mu = 0.5;
  const double theta = std::atan(0.5 * mu);  // well inside the friction cone
  const double varsigma = 0.01;
  const auto r = slide<Dim>(theta, mu, varsigma, 0.4, 0.1);
  // Free sliding without friction would reach g sin θ t and ½ g sin θ t².
  const double v_free = kG * std::sin(theta) * r.t_end;
  // A stuck elastic layer under the tangential body force ρ g sin θ shears by
  // u(y) = (ρ g sin θ/G)(H y − y²/2), mean ū = ρ g sin θ H²/(3G); under a sudden load the
  // mean oscillates about ū with an amplitude of at most ū, so between any two later times it
  // moves by at most 2ū. A creeping block moves steadily instead.
  const double u_el = rho_s * kG * std::sin(theta) * kHeight * kHeight / (3 * kShear);
  const double late = r.x_end - r.x_half;
  const double weight = rho_s * kLength * kHeight * kG * std::cos(theta) / kLength;
  std::printf(
      "[sliding] %d-D stick: theta = %.2f deg, mu = %.2f: |v|max/(g sin(theta) t) = %.3e; displacement over "
      "the second half %.3e m = %.2f x the elastic bound 2 u_el = %.3e m; plate stress / weight = %.4f; "
      "max penetration/d0 = %.3e (varsigma = %.2f)\n",
      Dim, theta / deg, mu, r.v_abs_max / v_free, late, late / (2 * u_el), 2 * u_el, r.mean_stress / weight,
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

template <int Dim>
void check_slide(std::initializer_list<double> penetration_factors) {
  const double mu = 0.3;
  const double theta = 30 * deg;
  REQUIRE(std::tan(theta) > mu);
  for (const double varsigma : penetration_factors) {
    const auto r = slide<Dim>(theta, mu, varsigma, 0.5, 0.1);
    const double expected = kG * (std::sin(theta) - mu * std::cos(theta));
    const double err = (r.accel - expected) / expected;
    const double weight = rho_s * kLength * kHeight * kG * std::cos(theta) / kLength;
    std::printf(
        "[sliding] %d-D slide: theta = %.1f deg, mu = %.2f, varsigma = %.2f: a = %.5f m/s^2, theory %.5f, "
        "error %+.3f %%; plate stress / weight = %.4f; max penetration/d0 = %.3e\n",
        Dim, theta / deg, mu, varsigma, r.accel, expected, 100 * err, r.mean_stress / weight, r.penetration);
    INFO("varsigma " << varsigma << ": fitted acceleration " << r.accel << " m/s^2, theory " << expected);
    CHECK(std::abs(err) <= 0.02);
    INFO("plate stress " << r.mean_stress << " Pa, weight per area " << weight << " Pa");
    CHECK(std::abs(r.mean_stress - weight) <= 0.01 * weight);
    CHECK(r.penetration <= varsigma);
    CHECK(r.penetration > 0);
  }
}

TEST_CASE("a block on a plane with tan(theta) <= mu sticks", "[boundary][contact][friction]") { check_stick<2>(); }
TEST_CASE("a block on a plane with tan(theta) > mu slides at g (sin - mu cos)", "[boundary][contact][friction]") {
  check_slide<2>({0.01, 0.2});
}
// In 3-D every particle of this block is within a support of a free face: it held only once
// the stress divergence was made the adjoint of the velocity gradient (terms.hpp); with the
// pair-averaged correction it crept 10.9 times its elastic bound and, 0.6 m deep, bounced.
// [long]: the sanitizer build leaves this case out (minutes there); the 2-D stick case runs the
// same contact code on its sticking branch, and the 3-D slide case the same 3-D block.
TEST_CASE("3-D: a block on a plane sticks when tan(theta) <= mu", "[boundary][contact][friction][3d][long]") {
  check_stick<3>();
}
TEST_CASE("3-D: a block on a plane slides at g (sin - mu cos) when tan(theta) > mu",
          "[boundary][contact][friction][3d]") {
  check_slide<3>({0.01});
}
// The other penetration factor in 3-D: the same code with another number (some 80 s under the
// sanitizers), so [long].
TEST_CASE("3-D: a block on a plane slides at g (sin - mu cos) with a penetration factor of 0.2",
          "[boundary][contact][friction][3d][long]") {
  check_slide<3>({0.2});
}
