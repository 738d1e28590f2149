// The infinite slope on a tilting table: a dry, cohesionless Drucker–Prager layer (plane-strain
// match to Mohr–Coulomb, associated flow) of depth H = 1 m on a rough (no-slip) base, periodic
// along the slope, its top free, starts at rest in its geostatic state (σ′_yy = −γd, the
// horizontal stresses K₀σ′_yy, K₀ = ν/(1 − ν)) and is tilted by turning gravity at ω = 2°/s.
// An infinite slope of friction angle φ stands while tan β < tan φ and slides beyond it
// (its every plane parallel to the surface carries τ/σ′ = tan β). Once sliding, a rigid-plastic
// layer accelerates at g sin(β − φ)/cos φ, so with β = φ + ωt it reaches the mean velocity v*
// after t* = √(2 v* cos φ/(g ω)): the threshold read from the run is the angle at which the
// mean along-slope velocity first exceeds v* = 10 mm/s, less ωt*. Checked for φ = 20°, 30°
// and 40°: the threshold within 1° of φ; held for a second at φ − 1°, the layer comes to rest
// (its mean velocity falls below v*/100, and to a quarter of its creep under the turning
// table). With ψ = 0 the flow does not dilate, and Davis's simple-shear limit (the plane of
// zero extension carries τ/σ′ = sin φ′ cos ψ′/(1 − sin φ′ sin ψ′), here sin φ′ = 3α, the
// plane-strain cone's in-plane friction at ε̇ᵖ_zz = 0) puts the threshold at 25.7° for φ = 30°,
// below the associated one: checked to 2° (the non-associated run oscillates as it nears it).
// The skeleton's hourglass control (physics/terms/hourglass.hpp, on in DrySoilStep) is what
// makes the finer layer right: without it the rows at Δd = H/20 slide alternately and the
// threshold comes 0.9–1.4° early ([long]). Saturated, with the water table at the surface
// and seepage parallel to the slope (PlasticMixtureStep, the paper's terms with the control),
// the threshold moves to tan β = (γ′/γ_sat) tan φ.
#include <sphmix/physics/drucker_prager.hpp>
#include <sphmix/setup/box_faces.hpp>
#include <sphmix/setup/geostatic.hpp>
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/step/run.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

using namespace sphmix;

namespace {

constexpr double kDeg = std::numbers::pi / 180;
constexpr double kG = 9.81, kRate = 2.0, kVStar = 0.01;

struct Tilted {
  double threshold = 0;  ///< β at v̄ = v*, less the rigid-plastic lag ωt* [°]
  double reached = 0;    ///< β at v̄ = v* [°]
  double held_from = 0;  ///< |v̄| a degree below the expected threshold, where the table stops [m/s]
  double held_to = 0;    ///< the mean |v̄| over the last quarter of that second [m/s]
};

struct Layer {
  double phi = 30, psi = 30, dd = 0.1;
  double zeta = terms::SoilHourglassControl{}.zeta;
  double conductivity = 0.1;  ///< k [m/s], saturated only
  double expected = 30;       ///< the threshold the hold is placed a degree below [°]
};

// The layer's materials: the paper's soil with its constrained modulus at ν = 0.3.
SoilMaterial slope_soil(double conductivity) {
  const double nu = 0.3;
  SoilMaterial soil;
  const double modulus = soil.constrained_modulus();
  soil.shear_modulus = modulus * (1 - 2 * nu) / (2 * (1 - nu));
  soil.lambda = modulus - 2 * soil.shear_modulus;
  soil.conductivity = conductivity;
  return soil;
}

// Tilts the layer from β = 0 at kRate °/s (holding for a second a degree below the expected
// threshold) until its mean along-slope velocity passes the sliding check's velocity.
template <class M, class Step>
Tilted tilt_table(M& m, Step& step, const Layer& layer, double h) {
  using V = Vec<2, double>;
  RunOptions<2> checks;
  checks.lo = V(-1e6, -1);
  checks.hi = V(1e6, h + 1);
  checks.margin = 1;
  auto mean_velocity = [&] {
    double sum = 0;
    for (index_t i = 0; i < m.soil.owned_size(); ++i) sum += m.soil.template get<field::Velocity>(i)[0];
    return sum / double(m.soil.owned_size());
  };
  // Gravity turns in steps of 0.01° (every 5 ms, some forty time steps each).
  const double chunk = 0.005, hold = 1.0;
  const long hold_at = std::lround((layer.expected - 1) / (kRate * chunk)), hold_chunks = std::lround(hold / chunk);
  Tilted out;
  for (long k = 0;; ++k) {
    const long turned = k < hold_at ? k : std::max(hold_at, k - hold_chunks);
    const double beta = kRate * double(turned) * chunk * kDeg;
    m.params.gravity = V(kG * std::sin(beta), -kG * std::cos(beta));
    (void)run(step, m, double(k + 1) * chunk, NoObserver{}, checks);
    const double v = mean_velocity();
    if (k == hold_at) out.held_from = std::abs(v);
    if (k > hold_at + 3 * hold_chunks / 4 && k <= hold_at + hold_chunks)
      out.held_to += std::abs(v) / double(hold_chunks - 3 * hold_chunks / 4);
    if (out.reached == 0 && v > kVStar) out.reached = beta / kDeg;
    // Past v* by half as much again: enough to see it slide, short of where a saturated
    // layer's large deformation begins.
    if (v > 1.5 * kVStar || beta > (layer.expected + 5) * kDeg) break;
  }
  // The rigid-plastic lag: past β*, a = g sin(β − β*)/cos β* (dry: β* = φ; saturated: the
  // mixture's weight drives and γ′ tan φ resists, with the same derivative g/cos β*).
  const double omega = kRate * kDeg;
  const double lag = omega * std::sqrt(2 * kVStar * std::cos(layer.expected * kDeg) / (kG * omega)) / kDeg;
  out.threshold = out.reached - lag;
  return out;
}

// The dry layer, from its geostatic state (σ′_h = K₀σ′_v).
Tilted tilt(double phi, double psi, double dd, double zeta = terms::SoilHourglassControl{}.zeta) {
  using V = Vec<2, double>;
  const double h = 1.0;
  const SoilMaterial soil = slope_soil(0.01);
  const DruckerPrager<> law(LinearElastic<>::from_lame(soil.lambda, soil.shear_modulus),
                            MohrCoulombStrength<>::from_degrees(0, phi, psi));
  const BoxLattice<2> box{V::Zero(), V(1.0, h), dd};
  auto m = make_dry_box<2>(soil, law, box, kG);
  const double nu = soil.poisson_ratio(), gamma = soil.partial_density() * kG, k0 = nu / (1 - nu);
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    Mat3<double> s = Mat3<double>::Zero();
    s(1, 1) = -gamma * (h - m.soil.get<field::Position>(i)[1]);
    s(0, 0) = s(2, 2) = k0 * s(1, 1);
    m.soil.get<field::EffectiveStress>(i) = law.return_map(s);
  }
  BoxFaces<2> faces;
  faces.lower(0) = faces.upper(0) = face::periodic();
  faces.lower(1) = face::wall(true);
  faces.upper(1) = face::free_surface();
  using B = PeriodicBoxBoundaries<2>;
  DrySoilStep<B> step(B(make_periodic_box_boundaries<2>(faces, box, soil)));
  step.term<terms::SoilHourglassControl>().zeta = zeta;
  Layer layer;
  layer.phi = phi;
  layer.psi = psi;
  layer.dd = dd;
  layer.expected = phi;
  return tilt_table(m, step, layer, h);
}

// The saturated layer: the water table at the surface (a drained free surface), the base
// impermeable, hydrostatic water and the geostatic effective stress at the start; tilted, the
// water seeps parallel to the slope.
Tilted tilt_saturated(const Layer& layer) {
  using V = Vec<2, double>;
  const double h = 1.0;
  const SoilMaterial soil = slope_soil(layer.conductivity);
  const WaterMaterial water;
  const DruckerPrager<> law(LinearElastic<>::from_lame(soil.lambda, soil.shear_modulus),
                            MohrCoulombStrength<>::from_degrees(0, layer.phi, layer.psi));
  const BoxLattice<2> box{V::Zero(), V(1.0, h), layer.dd};
  auto m = make_saturated_box<2>(soil, law, water, box, kG);
  GeostaticLayer rest;
  rest.surface = rest.water_table = h;
  const double nu = soil.poisson_ratio();
  set_geostatic_state<2>(m.soil, m.water, GeostaticProfile<double>(m.water_eos, soil.grain_density, kG, rest,
                                                                    nu / (1 - nu)));
  for (index_t i = 0; i < m.soil.owned_size(); ++i)
    m.soil.get<field::EffectiveStress>(i) = law.return_map(m.soil.get<field::EffectiveStress>(i));
  BoxFaces<2> faces;
  faces.lower(0) = faces.upper(0) = face::periodic();
  faces.lower(1) = face::wall(true);
  faces.upper(1) = face::free_surface();
  using B = PeriodicBoxBoundaries<2>;
  PlasticMixtureStep<B, VelocityVerlet> step(B(make_periodic_box_boundaries<2>(faces, box, soil, water)));
  step.term<terms::SoilHourglassControl>().zeta = layer.zeta;
  return tilt_table(m, step, layer, h);
}

void check_dry_threshold(double phi) {
  {
    const Tilted t = tilt(phi, phi, 0.1);
    std::printf("[slope] phi = %g deg, psi = phi, dd = 0.1 m: v = %g m/s at %.3f deg, threshold %.3f deg; "
                "held at phi - 1 for 1 s: |v| %.3g -> %.3g m/s\n",
                phi, kVStar, t.reached, t.threshold, t.held_from, t.held_to);
    REQUIRE(t.reached > 0);
    CHECK(std::abs(t.threshold - phi) < 1.0);
    // Held a degree below φ, the layer comes to rest: its creep under the turning table stops.
    CHECK(t.held_from < 0.2 * kVStar);
    CHECK(t.held_to < 0.01 * kVStar);
    CHECK(t.held_to < 0.25 * t.held_from);
  }
}

}  // namespace

TEST_CASE("Infinite slope, dry: a tilted layer slides at its friction angle within 1 degree",
          "[physics][plasticity][slope]") {
  check_dry_threshold(30);
}

// [long] (as the cases below): each tilt takes seconds in release, minutes under the sanitizers.
TEST_CASE("Infinite slope, dry, phi = 20 and 40 degrees: within 1 degree of phi",
          "[physics][plasticity][slope][long]") {
  check_dry_threshold(20);
  check_dry_threshold(40);
}

TEST_CASE("Infinite slope, dry, no dilatancy: the threshold falls to Davis's simple-shear limit",
          "[physics][plasticity][slope][long]") {
  const double phi = 30;
  const DruckerPrager<> law(LinearElastic<>::from_lame(1e7, 1e7), MohrCoulombStrength<>::from_degrees(0, phi, 0));
  // ψ = 0: ε̇ᵖ_zz = 0 needs s_zz = 0, so the in-plane Mohr circle has R = k − 3α σ_c: sin φ′ = 3α,
  // and no plastic volume change (ψ′ = 0): Davis's τ/σ′ = sin φ′ on the plane of zero extension.
  const double davis = std::atan(3 * law.alpha()) / kDeg;
  const Tilted t = tilt(phi, 0, 0.1);
  std::printf("[slope] phi = 30 deg, psi = 0, dd = 0.1 m: v = %g m/s at %.3f deg, threshold %.3f deg (Davis %.3f "
              "deg)\n",
              kVStar, t.reached, t.threshold, davis);
  REQUIRE(t.reached > 0);
  CHECK(std::abs(t.threshold - davis) < 2.0);
  CHECK(t.threshold < phi - 2.0);
}

TEST_CASE("Infinite slope, dry: the threshold converges as the spacing halves, with the hourglass control",
          "[physics][plasticity][slope][long]") {
  const Tilted coarse = tilt(30, 30, 0.1);
  const Tilted fine = tilt(30, 30, 0.05);
  const Tilted fine_off = tilt(30, 30, 0.05, 0.0);
  std::printf("[slope] phi = 30 deg: threshold %.3f deg at dd = 0.1 m, %.3f deg at 0.05 m; %.3f deg at 0.05 m "
              "without hourglass control\n",
              coarse.threshold, fine.threshold, fine_off.threshold);
  CHECK(std::abs(fine.threshold - 30) < 1.0);
  CHECK(std::abs(fine.threshold - coarse.threshold) < 0.25);
  // Without the control, the zigzag of alternate rows makes it fail early.
  CHECK(fine_off.threshold < fine.threshold - 0.5);
}

// Saturated, seepage parallel to the slope: the pore pressure γ_w d cos β takes γ_w of the
// normal stress, the seepage force puts the water's weight on the skeleton along the slope, so
// τ/σ′ = (γ_sat/γ′) tan β on every plane parallel to the surface and the slope slides at
// tan β = (γ′/γ_sat) tan φ (13.04° for φ = 30°, n = 0.33, ρ̃_s = 2000 kg/m³). k = 0.1 m/s:
// a dilatant (ψ = φ) skeleton sucks water in as it shears, and the suction is what a lower
// permeability leaves to stop it (at k = 1e-3 m/s the layer still stood at 38°).
TEST_CASE("Infinite slope, saturated with seepage parallel to it: it slides at (gamma'/gamma_sat) tan phi within "
          "1 degree",
          "[physics][plasticity][slope][long]") {
  const SoilMaterial soil = slope_soil(0.1);
  const WaterMaterial water;
  const double n = soil.porosity;
  const double buoyant = (1 - n) * (soil.grain_density - water.density);
  const double saturated = (1 - n) * soil.grain_density + n * water.density;
  Layer layer;
  layer.expected = std::atan(buoyant / saturated * std::tan(layer.phi * kDeg)) / kDeg;
  const Tilted t = tilt_saturated(layer);
  std::printf("[slope] saturated, phi = psi = 30 deg, k = 0.1 m/s, dd = 0.1 m: v = %g m/s at %.3f deg, threshold "
              "%.3f deg (expected %.3f deg); held a degree below for 1 s: |v| %.3g -> %.3g m/s\n",
              kVStar, t.reached, t.threshold, layer.expected, t.held_from, t.held_to);
  REQUIRE(t.reached > 0);
  CHECK(std::abs(t.threshold - layer.expected) < 1.0);
  CHECK(t.held_to < 0.25 * t.held_from);
}

// Without dilatancy there is no suction, the permeability does not hold the layer up, and the
// saturated threshold is Davis's in-plane friction scaled as above: tan β = (γ′/γ_sat) 3α.
TEST_CASE("Infinite slope, saturated, no dilatancy: Davis's angle scaled by gamma'/gamma_sat, within 1 degree",
          "[physics][plasticity][slope][long]") {
  const SoilMaterial soil = slope_soil(1e-3);
  const WaterMaterial water;
  const double n = soil.porosity;
  const double buoyant = (1 - n) * (soil.grain_density - water.density);
  const double ratio = buoyant / ((1 - n) * soil.grain_density + n * water.density);
  Layer layer;
  layer.psi = 0;
  layer.conductivity = 1e-3;
  const DruckerPrager<> law(LinearElastic<>::from_lame(1e7, 1e7), MohrCoulombStrength<>::from_degrees(0, 30, 0));
  layer.expected = std::atan(ratio * 3 * law.alpha()) / kDeg;
  const Tilted t = tilt_saturated(layer);
  std::printf("[slope] saturated, phi = 30 deg, psi = 0, k = 1e-3 m/s, dd = 0.1 m: v = %g m/s at %.3f deg, "
              "threshold %.3f deg (expected %.3f deg)\n",
              kVStar, t.reached, t.threshold, layer.expected);
  REQUIRE(t.reached > 0);
  CHECK(std::abs(t.threshold - layer.expected) < 1.0);
}
