// Two-phase mixture physics: momentum conservation of the pair terms, exact mass and
// porosity–density consistency, Biot's undrained split, Darcy's law (explicit and implicit
// drag), the elastic P-wave speed, and the one-line composition of a stepping policy.
#include <sphmix/boundary/periodic.hpp>
#include <sphmix/kernel/wendland.hpp>
#include <sphmix/setup/lattice.hpp>
#include <sphmix/step/assemblies.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace sphmix;

namespace {

constexpr double kLambda = 5583e3, kShear = 8375e3, kRhoS = 2000, kRhoF = 1000, kN0 = 0.33;

template <int D>
StandardMixture<D> make_mixture(double dd, double cf, double k, const SaturatedBox<D>& box) {
  MixtureParameters<D> p;
  p.spacing = dd;
  p.conductivity = k;
  p.soil_grain_density = kRhoS;
  StandardMixture<D> m(WendlandC2<D>(1.2 * dd), LinearElastic<>::from_lame(kLambda, kShear), TaitWater<>(kRhoF, cf), p);
  global_id_t id = 0;
  fill_saturated_box(box, m.soil, m.water, id);
  return m;
}

template <int D>
SaturatedBox<D> box(Vec<D, double> hi, double dd, bool water = true) {
  SaturatedBox<D> b;
  b.hi = hi;
  b.spacing = dd;
  b.porosity = kN0;
  b.grain_density = kRhoS;
  b.water_density = kRhoF;
  b.water = water;
  return b;
}

template <class M>
Vec<M::dim, double> momentum(const M& m, double* scale = nullptr) {
  Vec<M::dim, double> p = Vec<M::dim, double>::Zero();
  double s = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    p += m.soil.template get<field::Mass>(i) * m.soil.template get<field::Velocity>(i);
    s += m.soil.template get<field::Mass>(i) * m.soil.template get<field::Velocity>(i).norm();
  }
  for (index_t a = 0; a < m.water.owned_size(); ++a) {
    p += m.water.template get<field::Mass>(a) * m.water.template get<field::Velocity>(a);
    s += m.water.template get<field::Mass>(a) * m.water.template get<field::Velocity>(a).norm();
  }
  if (scale) *scale = s;
  return p;
}

// Every term of the paper, no boundary handler (an isolated block).
template <class Integrator>
using IsolatedPaperStep = PaperMixtureStep<Boundaries<>, Integrator>;

template <int D, class Integrator = Midpoint>
void check_momentum(terms::DragIntegration drag) {
  const double dd = 0.5;
  auto m = make_mixture<D>(dd, 97.5, 1e-3, box<D>(Vec<D, double>::Constant(4.0), dd));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& v : m.soil.template get<field::Velocity>())
    for (int d = 0; d < D; ++d) v[d] = 0.05 * u(rng);
  for (auto& v : m.water.template get<field::Velocity>())
    for (int d = 0; d < D; ++d) v[d] = 0.05 * u(rng);
  for (auto& rho : m.water.template get<field::Density>()) rho *= 1.0 + 1e-3 * u(rng);  // p of both signs
  for (auto& s : m.soil.template get<field::EffectiveStress>()) {
    Mat3<double> r = Mat3<double>::Zero();
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) r(a, b) = r(b, a) = 1e4 * u(rng);  // tension too: artificial stress on
    s = r;
  }
  IsolatedPaperStep<Integrator> step;
  step.template term<terms::DarcyDrag>().integration = drag;
  double scale = 0;
  const Vec<D, double> before = momentum(m, &scale);
  const double dt = step.time_step(m).dt;
  step.step(m, dt);
  double scale_after = 0;
  const Vec<D, double> after = momentum(m, &scale_after);
  INFO("momentum change " << (after - before).norm() << " against " << scale);
  CHECK((after - before).norm() <= 1e-13 * scale);
  // Not vacuous: the particles' velocities changed by much more than that.
  CHECK(std::abs(scale_after - scale) > 1e-6 * scale);
}

}  // namespace

TEST_CASE("pair terms conserve total linear momentum to round-off", "[physics][momentum]") {
  SECTION("2-D, implicit drag") { check_momentum<2>(terms::DragIntegration::implicit); }
  SECTION("2-D, explicit drag") { check_momentum<2>(terms::DragIntegration::explicit_); }
  SECTION("3-D, implicit drag") { check_momentum<3>(terms::DragIntegration::implicit); }
  SECTION("2-D, velocity Verlet integrator") { check_momentum<2, VelocityVerlet>(terms::DragIntegration::implicit); }
}

namespace {
// Only the kinematic rate terms: velocities stay as prescribed (no force term at all). This
// is the policy of the paper minus every force term: removing them is editing this list.
using KinematicStep = SteppingPolicy<Boundaries<>, terms::MassAndPorosity, terms::EffectiveStressRate>;

template <int D>
void compress(StandardMixture<D>& m, const Mat<D, double>& rate, double strain) {
  KinematicStep step;
  for (index_t i = 0; i < m.soil.owned_size(); ++i)
    m.soil.template get<field::Velocity>(i) = rate * m.soil.template get<field::Position>(i);
  for (index_t a = 0; a < m.water.owned_size(); ++a)
    m.water.template get<field::Velocity>(a) = rate * m.water.template get<field::Position>(a);
  const double dt = 1e-3;
  const int steps = static_cast<int>(std::round(strain / (std::abs(rate.trace()) * dt)));
  for (int k = 0; k < steps; ++k) {
    step.step(m, dt);
    step.invalidate();  // the state is changed between steps below
    // Keep the velocity field affine in the current positions.
    for (index_t i = 0; i < m.soil.owned_size(); ++i)
      m.soil.template get<field::Velocity>(i) = rate * m.soil.template get<field::Position>(i);
    for (index_t a = 0; a < m.water.owned_size(); ++a)
      m.water.template get<field::Velocity>(a) = rate * m.water.template get<field::Position>(a);
  }
  step.evaluate(m);  // water porosity and pressure of the final state
}
}  // namespace

TEST_CASE("mass is conserved exactly and rho_s = (1 - n) rho_s~ under uniform compression", "[physics][mass]") {
  const double dd = 0.25;
  auto m = make_mixture<2>(dd, 97.5, 1e-2, box<2>(Vec<2, double>(3.0, 3.0), dd));
  double mass0 = 0;
  for (double mi : m.soil.get<field::Mass>()) mass0 += mi;
  Mat<2, double> rate = Mat<2, double>::Identity() * -0.05;
  compress(m, rate, 0.01);
  double mass1 = 0;
  for (double mi : m.soil.get<field::Mass>()) mass1 += mi;
  CHECK(mass1 == mass0);
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    const double n = m.soil.get<field::Porosity>(i);
    CHECK(m.soil.get<field::Density>(i) / (1 - n) == Approx(kRhoS).epsilon(1e-12));
    CHECK(n < kN0);  // it really was compressed
  }
}

TEST_CASE("undrained confined compression gives Biot's split p/sigma = (Kf/n)/(M + Kf/n)", "[physics][undrained]") {
  const double dd = 0.25, cf = 97.5;
  auto m = make_mixture<2>(dd, cf, 1e-2, box<2>(Vec<2, double>(3.0, 3.0), dd));
  Mat<2, double> rate = Mat<2, double>::Zero();
  rate(1, 1) = -0.01;  // one-dimensional (oedometric) compression, both phases together
  compress(m, rate, 1e-4);
  const double kf = kRhoF * cf * cf;
  const double mod = kLambda + 2 * kShear;
  // Expected fraction of the total vertical stress carried by the water.
  const double expected = (kf / kN0) / (mod + kf / kN0);
  double worst = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    const double p = m.water.get<field::Pressure>(i);
    const double sv = -m.soil.get<field::EffectiveStress>(i)(1, 1);
    const double ratio = p / (p + sv);
    worst = std::max(worst, std::abs(ratio - expected) / expected);
  }
  INFO("expected " << expected << ", worst relative error " << worst);
  CHECK(worst <= 0.01);
}

namespace {
struct DarcyResult {
  double flux;      // measured mean n (v_f − v_s) [m/s]
  double expected;  // k b / g
  double dt_used;
  double dt_explicit_limit;
};

DarcyResult darcy(double k, terms::DragIntegration drag, int steps) {
  const double dd = 0.25;
  const Vec<2, double> hi(2.0, 2.0);
  auto m = make_mixture<2>(dd, 97.5, k, box<2>(hi, dd));
  const double b = 0.5;  // body force on the water [m/s²]: driving gradient i = b/g
  m.params.gravity = Vec<2, double>(b, 0.0);
  m.soil_held = true;
  using Step = SteppingPolicy<Boundaries<PeriodicBox<2>>, terms::MassAndPorosity, terms::DensityDiffusion,
                              terms::WaterPressureGradient, terms::WaterArtificialViscosity,
                              terms::PorePressureCoupling, terms::DarcyDrag, terms::Gravity>;
  Step step(Boundaries<PeriodicBox<2>>(PeriodicBox<2>(Vec<2, double>::Zero(), hi, {true, true})),
            terms::MassAndPorosity{}, terms::DensityDiffusion{}, terms::WaterPressureGradient{},
            terms::WaterArtificialViscosity{}, terms::PorePressureCoupling{}, terms::DarcyDrag{drag}, terms::Gravity{});
  terms::DarcyDrag explicit_drag{terms::DragIntegration::explicit_};
  const double limit = explicit_drag.time_step_limit(m);
  const double dt = step.time_step(m).dt;
  for (int s = 0; s < steps; ++s) step.step(m, dt);
  double q = 0;
  for (index_t a = 0; a < m.water.owned_size(); ++a)
    q += m.water.get<field::Porosity>(a) * m.water.get<field::Velocity>(a)[0];
  q /= double(m.water.owned_size());
  return {q, k * b / m.params.gravity_for_darcy, dt, limit};
}
}  // namespace

TEST_CASE("Darcy: water driven through a fixed skeleton reaches n(vf - vs) = k i", "[physics][darcy]") {
  SECTION("k = 1e-2 m/s, explicit drag") {
    const auto r = darcy(1e-2, terms::DragIntegration::explicit_, 200);
    INFO("flux " << r.flux << " expected " << r.expected << " dt " << r.dt_used);
    CHECK(std::abs(r.flux - r.expected) <= 0.02 * r.expected);
  }
  SECTION("k = 1e-2 m/s, implicit drag") {
    const auto r = darcy(1e-2, terms::DragIntegration::implicit, 200);
    CHECK(std::abs(r.flux - r.expected) <= 0.02 * r.expected);
  }
  SECTION("k = 1e-5 m/s, explicit drag (time step set by the drag limit)") {
    const auto r = darcy(1e-5, terms::DragIntegration::explicit_, 200);
    INFO("flux " << r.flux << " expected " << r.expected << " dt " << r.dt_used << " limit " << r.dt_explicit_limit);
    CHECK(r.dt_used <= r.dt_explicit_limit);
    CHECK(std::abs(r.flux - r.expected) <= 0.02 * r.expected);
  }
  SECTION("k = 1e-5 m/s, implicit drag") {
    const auto r = darcy(1e-5, terms::DragIntegration::implicit, 50);
    CHECK(std::abs(r.flux - r.expected) <= 0.02 * r.expected);
  }
  SECTION("k = 1e-7 m/s, implicit drag with the wave-limited step") {
    const auto r = darcy(1e-7, terms::DragIntegration::implicit, 50);
    INFO("wave-limited dt " << r.dt_used << " s, explicit drag limit " << r.dt_explicit_limit << " s");
    // The explicit limit is 2/β with β = (n g/k)(1 + n ρ̃_f/((1 − n) ρ̃_s)) (physics.md §3).
    const double beta = kN0 * 9.81 / 1e-7 * (1 + kN0 * kRhoF / ((1 - kN0) * kRhoS));
    CHECK(r.dt_explicit_limit == Approx(2 / beta).epsilon(1e-12));
    // The wave-limited step is thousands of times the explicit drag limit (6.9e3 here).
    CHECK(r.dt_used / r.dt_explicit_limit > 5e3);
    CHECK(std::abs(r.flux - r.expected) <= 0.02 * r.expected);
  }
}

namespace {
// Only the water's continuity rate and the drag: no force moves the water but the drag.
using DragDecayStep = SteppingPolicyWith<VelocityVerlet, Boundaries<>, terms::MassAndPorosity, terms::DarcyDrag>;
}  // namespace

TEST_CASE("velocity Verlet: the water's density follows its positions while implicit drag slows it",
          "[physics][darcy][verlet]") {
  // Water leaving the centre of a held skeleton with v = ε (x − c), stopped by the drag alone.
  // The field stays affine, so the integrated density must match the particles' spread:
  // ln(ρ/ρ₀) = −ln J, J = det ∂x/∂X. Per step, with z = Δt/2 · (drag rate) the implicit
  // half-kicks give v½ = v_n/(1+z), v_{n+1} = v_n/(1+z)²; positions move Δt v½, and the
  // trapezoidal density rate with the predicted v_{n+1} integrates Δt/2 (v_n + v_{n+1}):
  // summed over the decay the two differ by the factor 1 + z²/(2 + 2z). A prediction that
  // skips the implicit drag (v½ + Δt/2 a_n with a_n = 0) gives (2 + z)/2 instead.
  const double dd = 0.25, side = 4.0, eps = 1.0;
  auto m = make_mixture<2>(dd, 97.5, 1e-2, box<2>(Vec<2, double>(side, side), dd));
  m.soil_held = true;
  const Vec<2, double> c(0.5 * side, 0.5 * side);
  auto& xw = m.water.get<field::Position>();
  auto& vw = m.water.get<field::Velocity>();
  for (index_t a = 0; a < m.water.owned_size(); ++a) vw[a] = eps * (xw[a] - c);
  // The particle nearest the centre and its four lattice neighbours.
  auto nearest = [&](const Vec<2, double>& p) {
    index_t best = 0;
    for (index_t a = 1; a < m.water.owned_size(); ++a)
      if ((xw[a] - p).norm() < (xw[best] - p).norm()) best = a;
    return best;
  };
  const index_t a0 = nearest(c);
  const Vec<2, double> x0 = xw[a0];
  const index_t right = nearest(x0 + Vec<2, double>(dd, 0)), left = nearest(x0 - Vec<2, double>(dd, 0));
  const index_t up = nearest(x0 + Vec<2, double>(0, dd)), down = nearest(x0 - Vec<2, double>(0, dd));
  const double rho0 = m.water.get<field::Density>(a0);
  const double v0 = vw[right][0];
  DragDecayStep step;
  const double dt = 1e-3;
  step.step(m, dt);
  // The drag rate from the first step's decay of one particle: v₁ = v₀/(1 + z)².
  const double z = std::sqrt(v0 / vw[right][0]) - 1;
  for (int k = 1; k < 60; ++k) step.step(m, dt);
  const double jac = (xw[right][0] - xw[left][0]) / (2 * dd) * (xw[up][1] - xw[down][1]) / (2 * dd);
  const double from_density = -std::log(m.water.get<field::Density>(a0) / rho0);
  const double from_positions = std::log(jac);
  const double mismatch = from_density / from_positions - 1;
  INFO("z = " << z << ", ln J = " << from_positions << ", -ln(rho/rho0) = " << from_density << ", mismatch "
              << mismatch << ", scheme's own " << z * z / (2 + 2 * z));
  REQUIRE(z > 0.1);                                 // the drag matters within a step
  REQUIRE(vw[right][0] < 1e-3 * v0);                // and has stopped the flow
  // The scheme's own factor, to within the nonlinearity of ln and of the current-volume
  // divergence (≈ 1 % of it here). A prediction that skips the implicit drag gives z/2 (8 %),
  // a first step without the trapezoidal correction 6 %.
  const double own = z * z / (2 + 2 * z);
  CHECK(std::abs(mismatch - own) <= 0.2 * own);
}

TEST_CASE("a compression pulse in dry soil travels at sqrt(M / rho_s)", "[physics][wave]") {
  // A laterally periodic column (so the wave is a P-wave with modulus M = λ + 2G), no water.
  const double dd = 0.2, width = 1.0, len = 40.0;
  const Vec<2, double> hi(width, len);
  auto m = make_mixture<2>(dd, 97.5, 1e-2, box<2>(hi, dd, false));
  const double rho_s = (1 - kN0) * kRhoS;
  const double c = std::sqrt((kLambda + 2 * kShear) / rho_s);
  // A smooth velocity pulse centred at y0: it splits into two pulses moving at ±c.
  const double y0 = 0.5 * len, w = 1.5, amp = 1e-3;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    const double y = m.soil.get<field::Position>(i)[1];
    const double s = std::exp(-std::pow((y - y0) / w, 2));
    m.soil.get<field::Velocity>(i) = Vec<2, double>(0, amp * s);
    // Matching stress so that only the upward pulse is launched: σ_yy = −ρ c v.
    m.soil.get<field::EffectiveStress>(i)(1, 1) = -rho_s * c * amp * s;
    m.soil.get<field::EffectiveStress>(i)(0, 0) = -rho_s * c * amp * s * kLambda / (kLambda + 2 * kShear);
    m.soil.get<field::EffectiveStress>(i)(2, 2) = m.soil.get<field::EffectiveStress>(i)(0, 0);
  }
  using Step = SteppingPolicy<Boundaries<PeriodicBox<2>>, terms::MassAndPorosity, terms::EffectiveStressRate,
                              terms::EffectiveStressDivergence, terms::SoilArtificialViscosity>;
  Step step(Boundaries<PeriodicBox<2>>(PeriodicBox<2>(Vec<2, double>::Zero(), hi, {true, false})),
            terms::MassAndPorosity{}, terms::EffectiveStressRate{}, terms::EffectiveStressDivergence{},
            terms::SoilArtificialViscosity{});
  // Kinetic-energy-weighted centroid of the pulse at two times.
  auto centroid = [&] {
    double s = 0, sy = 0;
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      const double e = m.soil.get<field::Mass>(i) * m.soil.get<field::Velocity>(i).squaredNorm();
      s += e;
      sy += e * m.soil.get<field::Position>(i)[1];
    }
    return sy / s;
  };
  const double dt = step.time_step(m).dt;
  const double t1 = 0.02, t2 = 0.1;
  double y1 = 0;
  while (m.time < t1) step.step(m, dt);
  y1 = centroid();
  const double time1 = m.time;
  while (m.time < t2) step.step(m, dt);
  const double speed = (centroid() - y1) / (m.time - time1);
  INFO("measured " << speed << " m/s, theory " << c << " m/s");
  CHECK(std::abs(speed - c) <= 0.02 * c);
}

namespace {
using PressureOnlyStep = SteppingPolicy<Boundaries<>, terms::WaterPressureGradient>;

// Water accelerations from WaterPressureGradient alone on a jittered 3 × 3 m block (Δd = 0.25 m,
// positions moved by up to 0.2 Δd) with the pressure p(x) = p0 + G·x, at the owned water
// particles farther than one support radius from the block's edges (complete supports).
// Returns the largest |a + G/ρ_f| there, in units of p0/(ρ_f Δd) (the size of the background
// force on a disordered particle).
double pressure_gradient_error(terms::PressureGradientForm form, double p0, const Vec<2, double>& grad) {
  const double dd = 0.25, side = 3.0;
  auto m = make_mixture<2>(dd, 97.5, 1e-2, box<2>(Vec<2, double>::Constant(side), dd));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.2 * dd, 0.2 * dd);
  for (auto& x : m.water.get<field::Position>()) x += Vec<2, double>(u(rng), u(rng));
  const TaitWater<> eos(kRhoF, 97.5);
  for (index_t a = 0; a < m.water.owned_size(); ++a)
    m.water.get<field::Density>(a) = kN0 * eos.density(p0 + grad.dot(m.water.get<field::Position>(a)));
  PressureOnlyStep step;
  step.term<terms::WaterPressureGradient>().form = form;
  step.evaluate(m);
  const double reach = m.kernel.support_radius();
  double worst = 0;
  int interior = 0;
  for (index_t a = 0; a < m.water.owned_size(); ++a) {
    const Vec<2, double>& x = m.water.get<field::Position>(a);
    if (x.minCoeff() < reach || x.maxCoeff() > side - reach) continue;
    ++interior;
    const double rho = m.water.get<field::Density>(a);
    worst = std::max(worst, (m.water_acc[a] + grad / rho).norm() * rho * dd / p0);
  }
  REQUIRE(interior > 20);
  return worst;
}
}  // namespace

// The background pressure of deep water (~100 kPa at 10 m) must exert no force: the sum form's
// does on a disordered lattice and lets a compressed lattice buckle (terms.hpp,
// WaterPressureGradient); the difference form is free of it and exact for a linear pressure.
TEST_CASE("difference-form water pressure gradient: no force from a uniform pressure, exact for a linear one",
          "[physics][pressure]") {
  const double p0 = 9e4;
  const Vec<2, double> none = Vec<2, double>::Zero();
  const Vec<2, double> hydro(0, -kRhoF * 9.81);  // dp/dy of water at rest
  const double diff_uniform = pressure_gradient_error(terms::PressureGradientForm::difference, p0, none);
  const double diff_linear = pressure_gradient_error(terms::PressureGradientForm::difference, p0, hydro);
  const double sum_uniform = pressure_gradient_error(terms::PressureGradientForm::sum, p0, none);
  INFO("max |a + grad p/rho| in units of p0/(rho dd): difference " << diff_uniform << " (uniform), " << diff_linear
                                                                   << " (linear); sum " << sum_uniform << " (uniform)");
  CHECK(diff_uniform <= 1e-12);
  CHECK(diff_linear <= 1e-9);  // exact up to the round-off of the Tait inversion
  // Not vacuous: on this lattice the sum form's background force is of order p0/(ρ Δd).
  CHECK(sum_uniform > 1e-2);
}

namespace {
// The pore-pressure coupling alone, no boundary handler: accelerations are its forces only.
using CouplingOnly = SteppingPolicy<Boundaries<>, terms::PorePressureCoupling>;

struct CouplingBalance {
  double soil_error = 0;   // max |f_i/V_i + (1 − n)∇p| over interior soil [Pa/m]
  double water_error = 0;  // max |f_a/V_a − (1 − n)∇p| over interior water [Pa/m]
  double expected = 0;     // |(1 − n)∇p| [Pa/m]
  double net = 0;          // |Σ of all forces| [N/m or N]
  double gross = 0;        // Σ |forces|
  index_t interior_soil = 0, interior_water = 0;
};

// Soil and water lattices offset by `offset` (in spacings), water pressure p = p0 + G·x. Both
// phases have the volume Δd^D (the water mass follows its density), so that the soil's cross-phase
// correction C_i is also the inverse of the water's moment over its soil neighbours and the coupling is exact for the
// linear p: −(1 − n)G per unit volume on the soil, +(1 − n)G on the water.
template <int D>
CouplingBalance coupling_balance(const Vec<D, double>& offset, const Vec<D, double>& grad_p) {
  const double dd = 0.25;
  const double side = 16 * dd;
  auto m = make_mixture<D>(dd, 97.5, 1e-2, box<D>(Vec<D, double>::Constant(side), dd));
  const double p0 = 2000;
  const double vol = std::pow(dd, D);
  for (index_t a = 0; a < m.water.owned_size(); ++a) {
    auto& x = m.water.template get<field::Position>(a);
    x += dd * offset;
    const double p = p0 + grad_p.dot(x);
    m.water.template get<field::Density>(a) = kN0 * m.water_eos.density(p);
    m.water.template get<field::Mass>(a) = m.water.template get<field::Density>(a) * vol;
  }
  CouplingOnly step;
  step.evaluate(m);
  // Interior: every neighbour of the other phase is present, and so are the neighbours of
  // those neighbours (their p̄ and C enter the pairs).
  const double margin = 2 * m.kernel.support_radius() + dd;
  auto interior = [&](const Vec<D, double>& x) {
    return (x.array() > margin).all() && (x.array() < side - margin).all();
  };
  CouplingBalance r;
  const Vec<D, double> expected = (1 - kN0) * grad_p;
  r.expected = expected.norm();
  Vec<D, double> net = Vec<D, double>::Zero();
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    const Vec<D, double> f = m.soil.template get<field::Mass>(i) * m.soil_acc[i];
    net += f;
    r.gross += f.norm();
    if (!interior(m.soil.template get<field::Position>(i))) continue;
    REQUIRE(m.soil_volume[i] == Approx(vol).epsilon(1e-12));
    r.soil_error = std::max(r.soil_error, (f / m.soil_volume[i] + expected).norm());
    ++r.interior_soil;
  }
  for (index_t a = 0; a < m.water.owned_size(); ++a) {
    const Vec<D, double> f = m.water.template get<field::Mass>(a) * m.water_acc[a];
    net += f;
    r.gross += f.norm();
    if (!interior(m.water.template get<field::Position>(a))) continue;
    r.water_error = std::max(r.water_error, (f / m.water_volume[a] - expected).norm());
    ++r.interior_water;
  }
  r.net = net.norm();
  return r;
}

template <int D>
void check_coupling_balance(const Vec<D, double>& offset, const Vec<D, double>& grad_p) {
  const CouplingBalance r = coupling_balance<D>(offset, grad_p);
  INFO("offset " << offset.transpose() << " Δd: soil error " << r.soil_error << ", water error " << r.water_error
                 << " against (1 - n)|grad p| = " << r.expected << " Pa/m (" << r.interior_soil << " soil, "
                 << r.interior_water << " water interior); net force " << r.net << " of " << r.gross);
  REQUIRE(r.interior_soil > 0);
  REQUIRE(r.interior_water > 0);
  // Exact up to round-off: the pressures are ~2e3 Pa and the force a difference of them over Δd.
  CHECK(r.soil_error <= 1e-9 * r.expected);
  CHECK(r.water_error <= 1e-9 * r.expected);
  // Each pair is evaluated with the same bits from both sides: momentum to round-off.
  CHECK(r.net <= 1e-13 * r.gross);
}
}  // namespace

TEST_CASE("pore-pressure coupling is exact for a linear pressure at any offset of the lattices",
          "[physics][coupling]") {
  // Own-phase corrections and a Shepard p̄ (the earlier form) are off by several per cent at
  // these offsets: the cross moment of Wendland C2, h = 1.2 Δd, is 0.964 at no offset and
  // 1.047 at 0.5 Δd, and a Shepard p̄ lags the linear field by G·r̂.
  SECTION("2-D, no offset") { check_coupling_balance<2>(Vec<2, double>(0.0, 0.0), Vec<2, double>(300.0, -1000.0)); }
  SECTION("2-D, offset 0.3 Δd along the gradient") {
    check_coupling_balance<2>(Vec<2, double>(0.0, 0.3), Vec<2, double>(0.0, -1000.0));
  }
  SECTION("2-D, oblique offset (0.3, 0.17) Δd") {
    check_coupling_balance<2>(Vec<2, double>(0.3, 0.17), Vec<2, double>(300.0, -1000.0));
  }
  SECTION("2-D, offset 0.5 Δd") { check_coupling_balance<2>(Vec<2, double>(0.5, 0.5), Vec<2, double>(300.0, -1000.0)); }
  SECTION("3-D, oblique offset") {
    check_coupling_balance<3>(Vec<3, double>(0.3, 0.17, 0.41), Vec<3, double>(300.0, -1000.0, 200.0));
  }
}

namespace {
// The drag alone on a periodic saturated block: evaluate once (lists, coefficients), then kick
// by dt·a and run the implicit update, as the integrators do.
using DragOnlyStep = SteppingPolicy<Boundaries<PeriodicBox<2>>, terms::DarcyDrag>;

struct KickResult {
  Vec<2, double> momentum_change;
  double momentum_scale = 0;
  double relative = 0;  // kicked water particle against the soil interpolated at it, along the kick
  std::vector<Vec<2, double>> vs, vw;
};

KickResult kick_one(double k, terms::LocalKicks mode, bool uniform) {
  const double dd = 0.5;
  const Vec<2, double> hi(4.0, 4.0);
  auto m = make_mixture<2>(dd, 97.5, k, box<2>(hi, dd));
  DragOnlyStep step(Boundaries<PeriodicBox<2>>(PeriodicBox<2>(Vec<2, double>::Zero(), hi, {true, true})));
  step.term<terms::DarcyDrag>().local_kicks = mode;
  step.evaluate(m);
  const double dt = 8.6e-4;  // the paper case's step
  const Vec<2, double> a(0.0, 30.0);
  const index_t a0 = m.water.owned_size() / 2 + 4;
  for (index_t b = 0; b < m.water.owned_size(); ++b) m.water_acc[b] = (uniform || b == a0) ? a : Vec<2, double>::Zero();
  auto& vs = m.soil.get<field::Velocity>();
  auto& vw = m.water.get<field::Velocity>();
  for (index_t b = 0; b < m.water.owned_size(); ++b) vw[b] += dt * m.water_acc[b];
  double scale = 0;
  const Vec<2, double> before = momentum(m, &scale);
  step.term<terms::DarcyDrag>().implicit_update(m, dt, vs, vw);
  KickResult r;
  r.momentum_change = momentum(m) - before;
  r.momentum_scale = scale;
  Vec<2, double> sum = Vec<2, double>::Zero();
  double wsum = 0;
  m.water_soil.for_each(a0, [&](const auto& pr) {
    if (pr.j >= m.soil.owned_size()) return;
    sum += m.soil_volume[pr.j] * pr.w * vs[pr.j];
    wsum += m.soil_volume[pr.j] * pr.w;
  });
  r.relative = (vw[a0] - sum / wsum).dot(a.normalized()) / (dt * a.norm());
  r.vs.assign(vs.begin(), vs.begin() + std::ptrdiff_t(m.soil.owned_size()));
  r.vw.assign(vw.begin(), vw.begin() + std::ptrdiff_t(m.water.owned_size()));
  return r;
}
}  // namespace

TEST_CASE("implicit drag: a kick one water particle gets alone is locked to the skeleton when the drag is stiff",
          "[physics][darcy]") {
  // At k = 1e-6 m/s the drag relaxes a pair in Δt C/m = Δt n g/k ≈ 2 800 times less than the
  // step, so backward Euler leaves the kicked particle moving with the skeleton around it. The
  // pairwise update alone leaves it a share f = m_a/(m_a + m_i) of the kick whatever k is (the
  // skeleton's share is spread over all of its soil neighbours): f = n ρ̃_f/(n ρ̃_f + (1 − n) ρ̃_s).
  const double f = kN0 * kRhoF / (kN0 * kRhoF + (1 - kN0) * kRhoS);
  const KickResult pairwise = kick_one(1e-6, terms::LocalKicks::pairwise, false);
  const KickResult locked = kick_one(1e-6, terms::LocalKicks::automatic, false);
  INFO("relative velocity left, per unit kick: pairwise " << pairwise.relative << ", locked " << locked.relative
                                                          << ", f = " << f);
  // The pairwise leftover is f less the share the soil neighbours pass back (1/N of it, N ≈ 5).
  CHECK(pairwise.relative > 0.7 * f);
  CHECK(pairwise.relative < f);
  // Locked: of the kick, only the part of its Shepard mean the pairwise update still sees is left
  // (the particle's own kernel weight W(0) against Σ_b W_ab ≈ 2.6 W(0) on this lattice, times the
  // same f): at most (W(0)/Σ_b W_ab) f.
  const WendlandC2<2> kernel(1.2 * 0.5);
  double wsum = 0;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j) wsum += kernel.value(0.5 * std::hypot(double(i), double(j)));
  const double self_share = kernel.value(0.0) / wsum;
  CHECK(std::abs(locked.relative) <= self_share * f);
  for (const KickResult* r : {&pairwise, &locked}) {
    INFO("momentum change " << r->momentum_change.norm() << " against " << r->momentum_scale);
    CHECK(r->momentum_change.norm() <= 1e-13 * r->momentum_scale);
  }
}

TEST_CASE("implicit drag: a uniform kick has no local part, so the lock leaves the pairwise update as it is",
          "[physics][darcy]") {
  const KickResult pairwise = kick_one(1e-6, terms::LocalKicks::pairwise, true);
  const KickResult locked = kick_one(1e-6, terms::LocalKicks::locked, true);
  double worst = 0;
  for (std::size_t i = 0; i < pairwise.vw.size(); ++i) worst = std::max(worst, (pairwise.vw[i] - locked.vw[i]).norm());
  for (std::size_t i = 0; i < pairwise.vs.size(); ++i) worst = std::max(worst, (pairwise.vs[i] - locked.vs[i]).norm());
  // Round-off of the Shepard means of a uniform field (δ = Δt (a − ⟨a⟩) = O(ε Δt a)).
  CHECK(worst <= 1e-12 * 8.6e-4 * 30.0);
}
