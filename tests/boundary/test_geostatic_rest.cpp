// A saturated column at rest under gravity in a walled box (free-slip ghost walls left, right
// and bottom; a fixed, drained, porous plate on top at the water table): the hydrostatic pore
// pressure and the geostatic effective stress (physics.md §4) must stay as initialised, without
// drift: once with the terms whose boundary behaviour is the handlers' (the ghost walls' and
// the plate's extrapolations alone), once with every term of the paper's assembly on.
//
// Rest state of the discrete model: water with the Tait equation on its intrinsic density,
// dp/dz = ρ̃(p) g (z the depth), integrates to p(z) = B[(1 + 6 ρ̃₀ g z/(7B))^{7/6} − 1]
// (B = ρ̃₀ c_f²/7), ≈ γ_w z with γ_w = ρ̃₀ g; the water particles get ρ_f = n ρ̃(p). The
// skeleton carries the rest, ∂σ′_v/∂z = −[(1 − n) ρ̃_s g − (1 − n) dp/dz], so
// σ′_v = −(1 − n)(ρ̃_s g z − p(z)) ≈ −γ′ z, γ′ = (1 − n)(ρ̃_s − ρ̃_f) g; σ′_h = σ′_zz = K₀ σ′_v,
// K₀ = ν/(1 − ν) (no lateral strain).
#include "common.hpp"

#include <sphmix/setup/geostatic.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

using namespace sphmix;
using namespace sphmix::test;

namespace {

template <int Dim>
using Box = Boundaries<GhostBox<Dim>>;
/// The paper's assembly (every term of section 3).
template <int Dim>
using PaperStep = PaperMixtureStep<Box<Dim>>;
/// The same without the terms that act on the ghosts' own extrapolated values (δ-SPH density
/// diffusion; artificial pressure and stress, which the negative ghost pressures and tensile
/// ghost stresses above a drained plate would trigger): the boundary handlers' share alone.
template <int Dim>
using HandlerStep =
    SteppingPolicy<Box<Dim>, terms::MassAndPorosity, terms::EffectiveStressRate, terms::EffectiveStressDivergence,
                   terms::SoilArtificialViscosity, terms::WaterPressureGradient, terms::WaterArtificialViscosity,
                   terms::WaterViscousStress, terms::PorePressureCoupling, terms::DarcyDrag, terms::Gravity>;

enum class Assembly { paper, handlers };

template <Assembly A, int Dim>
auto make_step(Box<Dim> b, terms::PressureGradientForm form) {
  if constexpr (A == Assembly::paper) {
    terms::WaterPressureGradient gradient;
    gradient.form = form;
    return PaperStep<Dim>(
        std::move(b), terms::MassAndPorosity{}, terms::DensityDiffusion{}, terms::EffectiveStressRate{},
        terms::EffectiveStressDivergence{}, terms::SoilArtificialViscosity{}, terms::SoilArtificialStress{}, gradient,
        terms::WaterArtificialViscosity{}, terms::WaterArtificialPressure{}, terms::WaterViscousStress{},
        terms::PorePressureCoupling{}, terms::DarcyDrag{}, terms::Gravity{});
  } else {
    terms::WaterPressureGradient gradient;
    gradient.form = form;
    return HandlerStep<Dim>(std::move(b), terms::MassAndPorosity{}, terms::EffectiveStressRate{},
                            terms::EffectiveStressDivergence{}, terms::SoilArtificialViscosity{}, gradient,
                            terms::WaterArtificialViscosity{}, terms::WaterViscousStress{},
                            terms::PorePressureCoupling{}, terms::DarcyDrag{}, terms::Gravity{});
  }
}

/// A column and how long it rests. `duration` 0: ten transits of the coupled wave. `seed` > 0
/// displaces the deepest water particle of the middle column by seed·Δd in x and y at the start,
/// a perturbation whose fate (decay or growth) the run reports.
struct Column {
  double height = 2.0;
  double width = 0.4;
  double spacing = 0.1;
  double duration = 0;
  double seed = 0;
  terms::PressureGradientForm form = terms::PressureGradientForm::sum;
  DrainedGhosts drained_ghosts = DrainedGhosts::effective_stress;
};

struct Profile {
  double p_err = 0;       // max |p − γ_w z| / max p
  double p_err_tait = 0;  // max |p − p_Tait(z)| / max p
  double sv_err = 0;      // max |σ′_v + γ′ z| / max |σ′_v|
  double k0_err = 0;      // max |σ′_h/σ′_v − K₀| / K₀ (deeper than one support radius)
};

// The column: `width` across (in x, and z in 3-D), `height` along y, gravity along −y; ghost
// walls on every side but the top, where the drained plate is.
template <Assembly A, int Dim>
void check_rest(const char* label, const Column& col) {
  using V = Vec<Dim, double>;
  Material mat;
  const double dd = col.spacing, width = col.width, height = col.height;
  const V gravity = -kG * V::UnitY();
  V hi = V::Constant(width);
  hi[1] = height;
  auto m = make_block<Dim>(mat, dd, V::Zero(), hi, true, gravity);
  const double b_tait = kRhoF * mat.sound_speed * mat.sound_speed / 7;
  auto p_tait = [&](double z) { return b_tait * (std::pow(1 + 6 * kRhoF * kG * z / (7 * b_tait), 7.0 / 6.0) - 1); };
  const double gamma_w = kRhoF * kG;
  const double gamma_p = (1 - kN0) * (kRhoS - kRhoF) * kG;
  const double nu = mat.poisson();
  const double k0 = nu / (1 - nu);
  // Initial rest state: the library's (setup/geostatic.hpp), water table at the top, the
  // heights along −g (y here, in 3-D too). Its water masses scale with the density, so that
  // the volumes m/ρ still tile the lattice (with uncompressed masses the pressure gradient
  // returns ρ̃₀ g instead of ρ̃ g, 1 % short at 10 m depth).
  GeostaticLayer layer;
  layer.surface = height;
  layer.water_table = height;
  layer.k0 = k0;
  set_geostatic_state(m, layer);
  if (col.seed > 0) {
    // The deepest water particle nearest the middle of the column.
    V target = V::Constant(0.5 * width);
    target[1] = 0;
    index_t seeded = 0;
    for (index_t a = 1; a < m.water.owned_size(); ++a) {
      if ((m.water.template get<field::Position>(a) - target).norm() <
          (m.water.template get<field::Position>(seeded) - target).norm())
        seeded = a;
    }
    m.water.template get<field::Position>(seeded) += col.seed * dd * V::Ones();
  }
  std::vector<WallPlane<Dim>> walls;
  for (int d = 0; d < Dim; ++d) {
    walls.push_back({V::Zero(), V::Unit(d)});
    if (d != 1) walls.push_back({width * V::Unit(d), -V::Unit(d)});
  }
  typename Plate<Dim>::Options top;
  top.point = height * V::UnitY();
  top.normal = -V::UnitY();
  top.area = Dim == 2 ? width : width * width;
  top.contact_distance = 0.5 * dd;
  top.porous = true;
  top.servo = false;
  top.velocity = V::Zero();
  auto step = make_step<A, Dim>(Box<Dim>(GhostBox<Dim>(walls, {Plate<Dim>(top)}, Slip::free)), col.form);
  step.drained_ghosts = col.drained_ghosts;

  const double reach = m.kernel.support_radius();
  const double z_max = height - 0.5 * dd;
  const double p_max = gamma_w * z_max;
  const double sv_max = gamma_p * z_max;
  auto profile = [&] {
    step.evaluate(m);  // pressures of the current state
    Profile pr;
    for (index_t a = 0; a < m.water.owned_size(); ++a) {
      const double z = height - m.water.template get<field::Position>(a)[1];
      const double p = m.water.template get<field::Pressure>(a);
      pr.p_err = std::max(pr.p_err, std::abs(p - gamma_w * z) / p_max);
      pr.p_err_tait = std::max(pr.p_err_tait, std::abs(p - p_tait(z)) / p_max);
    }
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      const double z = height - m.soil.template get<field::Position>(i)[1];
      const auto& s = m.soil.template get<field::EffectiveStress>(i);
      pr.sv_err = std::max(pr.sv_err, std::abs(s(1, 1) + gamma_p * z) / sv_max);
      if (z > reach) {
        pr.k0_err = std::max(pr.k0_err, std::abs(s(0, 0) / s(1, 1) - k0) / k0);
        pr.k0_err = std::max(pr.k0_err, std::abs(s(2, 2) / s(1, 1) - k0) / k0);  // σ′_zz (plane strain in 2-D)
      }
    }
    return pr;
  };
  const std::vector<V> xs0(m.soil.template get<field::Position>().begin(),
                           m.soil.template get<field::Position>().end());
  const std::vector<V> xw0(m.water.template get<field::Position>().begin(),
                           m.water.template get<field::Position>().end());
  const std::vector<double> p0(m.water.template get<field::Pressure>().begin(),
                               m.water.template get<field::Pressure>().end());

  const double dt = step.time_step(m).dt;
  const double c_u = std::sqrt((mat.p_wave_modulus() + kRhoF * mat.sound_speed * mat.sound_speed / kN0) /
                               ((1 - kN0) * kRhoS + kN0 * kRhoF));
  const double transit = height / c_u;
  const int transits = 10;
  const double duration = col.duration > 0 ? col.duration : transits * transit;
  const Profile start = profile();
  Profile early;
  std::vector<double> p_early;
  std::vector<V> xs_early, xw_early;
  auto water_speed = [&] {
    double v = 0;
    for (index_t a = 0; a < m.water.owned_size(); ++a) v = std::max(v, m.water.template get<field::Velocity>(a).norm());
    return v;
  };
  double speed_early = 0;
  while (m.time < duration) {
    step.step(m, dt);
    if (p_early.empty() && m.time >= 0.25 * duration) {
      early = profile();
      speed_early = water_speed();
      p_early.assign(m.water.template get<field::Pressure>().begin(), m.water.template get<field::Pressure>().end());
      xs_early.assign(m.soil.template get<field::Position>().begin(), m.soil.template get<field::Position>().end());
      xw_early.assign(m.water.template get<field::Position>().begin(), m.water.template get<field::Position>().end());
    }
  }
  const Profile late = profile();
  const double speed_late = water_speed();
  REQUIRE(m.water.owned_size() == xw0.size());  // no water left through the plate
  double drift_p = 0;
  for (index_t a = 0; a < m.water.owned_size(); ++a)
    drift_p = std::max(drift_p, std::abs(m.water.template get<field::Pressure>(a) - p_early[a]) / p_max);
  // Displacement since the start (the settling into the discrete equilibrium, whose pressure
  // differs from the analytic one by the profile errors above) and since the early snapshot
  // (drift: what must not grow).
  double disp_s = 0, disp_w = 0, drift_x = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    disp_s = std::max(disp_s, (m.soil.template get<field::Position>(i) - xs0[i]).norm());
    drift_x = std::max(drift_x, (m.soil.template get<field::Position>(i) - xs_early[i]).norm());
  }
  for (index_t a = 0; a < m.water.owned_size(); ++a) {
    disp_w = std::max(disp_w, (m.water.template get<field::Position>(a) - xw0[a]).norm());
    drift_x = std::max(drift_x, (m.water.template get<field::Position>(a) - xw_early[a]).norm());
  }
  const double disp = std::max(disp_s, disp_w);
  // Scale of a displacement that would matter: the self-weight settlement of the column were
  // its weight not carried by the initial stress, s = γ′ H²/(2M).
  const double settle_scale = gamma_p * height * height / (2 * mat.p_wave_modulus());
  // Each phase settles into the discrete equilibrium, whose pressure and stress differ from the
  // analytic profiles by the errors checked above (≤ 1 %). The displacement that changes them by
  // that 1 % over the column: for the pore water (stiffness K_f/n) 0.01 p_max H n/K_f, for the
  // skeleton (constrained modulus M) 0.01 σ′_max H/M. Larger displacements would mean motion
  // beyond what the profile checks allow.
  const double k_f = kRhoF * mat.sound_speed * mat.sound_speed;
  const double water_scale = 0.01 * p_max * height * kN0 / k_f;
  const double soil_scale = 0.01 * sv_max * height / mat.p_wave_modulus();
  std::printf(
      "[rest] %s: %.4g s (%.3g transits): p vs gamma_w z: start %.3f %%, early %.3f %%, late %.3f %% of max p "
      "(vs compressible Tait profile: late %.3f %%); sigma'_v vs -gamma' z: early %.3f %%, late %.3f %% of max; "
      "K0 ratio: late %.3f %%; p drift early->late %.3f %% of max p; max displacement %.3e m = %.3f x "
      "gamma' H^2/(2M) (soil %.3e m = %.3f x its 1 %% scale, water %.3e m = %.3f x its 1 %% scale), early->late %.3e "
      "m; max water speed at %.3g s %.3e m/s, at the end %.3e m/s\n",
      label, m.time, m.time / transit, 100 * start.p_err, 100 * early.p_err, 100 * late.p_err, 100 * late.p_err_tait,
      100 * early.sv_err, 100 * late.sv_err, 100 * late.k0_err, 100 * drift_p, disp, disp / settle_scale, disp_s,
      disp_s / soil_scale, disp_w, disp_w / water_scale, drift_x, 0.25 * duration, speed_early, speed_late);
  CHECK(late.p_err <= 0.01);
  CHECK(late.sv_err <= 0.01);
  CHECK(late.k0_err <= 0.05);
  CHECK(drift_p <= 0.01);
  CHECK(disp_s <= soil_scale);
  CHECK(disp_w <= water_scale);
  // A seeded perturbation must die out, not grow: at rest nothing drives the water.
  if (col.seed > 0) CHECK(speed_late <= speed_early);
}

}  // namespace

TEST_CASE("the ghost walls and a drained plate keep a saturated column at hydrostatic and geostatic rest",
          "[boundary][rest][gravity]") {
  check_rest<Assembly::handlers, 2>("2-D, boundary handlers", Column{});
}

// With every term of the paper's assembly: δ-SPH diffuses the non-hydrostatic density, with
// ghost densities from the ghosts' own pressures, and the artificial pressure of a ghost is its
// source's (see terms.hpp). Before both fixes this case drifted: 1.01 % pressure error and
// 0.53 % pressure drift after 10 transits, displacements 15 times the handlers' own.
TEST_CASE("the paper's assembly keeps a saturated column at hydrostatic and geostatic rest in a walled box",
          "[boundary][rest][gravity]") {
  check_rest<Assembly::paper, 2>("2-D, paper assembly", Column{});
}

// The same in 3-D (a 0.4 × 0.4 m column, 1 m deep to keep it cheap): ghost walls on four sides
// and the bottom, with edge and corner images, and the drained plate as a plane.
TEST_CASE("3-D: the paper's assembly keeps a saturated column at hydrostatic and geostatic rest",
          "[boundary][rest][gravity][3d]") {
  Column col;
  col.height = 1.0;
  check_rest<Assembly::paper, 3>("3-D, paper assembly", col);
}

// With the total stress continued through the drained plate (DrainedGhosts::total_stress) the
// rest state is the same: the plate is the water table, so the water ghosts' −p is the
// hydrostatic continuation and the soil ghosts' stress does not change (up to the fit of p).
TEST_CASE("the paper's assembly keeps a column at rest with the total stress continued through the drained plate",
          "[boundary][rest][gravity]") {
  Column col;
  col.drained_ghosts = DrainedGhosts::total_stress;
  check_rest<Assembly::paper, 2>("2-D, paper assembly, total-stress ghosts", col);
}

// The 3-D column with the total stress: some two minutes under the sanitizers, where the 3-D
// case above and the 2-D case here step the same code (the fit is dimension-generic and has its
// own 3-D test), so it is tagged [long] and runs in the release build.
TEST_CASE("3-D: the paper's assembly keeps a column at rest with the total stress continued through the drained plate",
          "[boundary][rest][gravity][3d][long]") {
  Column col;
  col.drained_ghosts = DrainedGhosts::total_stress;
  col.height = 1.0;
  check_rest<Assembly::paper, 3>("3-D, paper assembly, total-stress ghosts", col);
}

// The paper's 10 m layer at its resolution, Δd = 0.25 m, in a 1 m strip, for 3 s, with one deep
// water particle displaced by 2e-4 Δd. The pressure there is about 90 kPa, and with the sum
// form of the water pressure gradient its background force lets the compressed water lattice
// buckle in shear (terms::WaterPressureGradient): the overdamped mode grows e-fold about every
// 0.5 s (the geostatic two-stage run drifted by 7 % of its load after 5 s). The difference form
// has no background force; the perturbation decays.
namespace {
Column deep_column(terms::PressureGradientForm form) {
  Column col;
  col.height = 10.0;
  col.width = 1.0;
  col.spacing = 0.25;
  col.duration = 3.0;
  col.seed = 2e-4;
  col.form = form;
  return col;
}
}  // namespace

TEST_CASE("a 10 m deep column stays at rest with the difference-form water pressure gradient",
          "[boundary][rest][gravity][deep][long]") {
  check_rest<Assembly::paper, 2>("2-D, 10 m, paper assembly, difference form",
                                 deep_column(terms::PressureGradientForm::difference));
}

// The same with the sum form: the defect above, kept as evidence and hidden from the default
// run (it fails, and costs as much as the case above): `test_boundary_rest "[sum-form]"`.
// Measured: max water speed 8.9e-6 m/s at 0.75 s, 1.9e-4 m/s at 3 s.
TEST_CASE("a 10 m deep column at rest with the sum-form water pressure gradient", "[.][sum-form][!mayfail]") {
  check_rest<Assembly::paper, 2>("2-D, 10 m, paper assembly, sum form", deep_column(terms::PressureGradientForm::sum));
}
