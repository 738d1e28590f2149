// Drainage through a porous (drained) servo plate: a saturated column between free-slip ghost
// walls is loaded from the top; water leaves through the plate while the skeleton consolidates.
//  - Water mass is conserved exactly: inside the body (Plate::water_mass_inside) + on its way
//    out (owned particles past the plate, not yet removed) + removed (Plate::removed_water_mass)
//    equals the initial mass to round-off.
//  - Once the excess pore pressure has dissipated, the cumulative outflow volume
//    (M₀ − M_inside)/ρ̃_f0 equals the reduction of the pore volume Σ_soil (m/ρ) n: grains are
//    incompressible, so what the skeleton loses in volume the water must have left by. With
//    pressure left in the pores the water inside is compressed; the outflow corrected for it is
//    M₀/ρ̃_f0 − Σ_inside m_a/ρ̃_a ≈ (M₀ − M_inside)/ρ̃_f0 + Σ V n p/K_f.
// Consolidation (physics.md §4): c_v = k/(γ_w S), S = n/K_f + 1/M, 99 % at T = c_v t/H² ≈ 1.8
// (drained top, impermeable base); the final settlement is σ H/M. The servo applies the load
// gradually (its time constant is several wave transits), so the column does not ring.
//
// The settlement is kept at 3 % of a spacing: at twice that the run goes unstable (with the
// pore-pressure coupling of terms.hpp as of commit df0bcad, p_a ∇W_ia in absolute rather than
// difference form, the relative offset of the soil and water lattices is unstable), which is a
// limitation of the mixture terms, not of the plate.
#include "common.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

using namespace sphmix;
using namespace sphmix::test;

namespace {
using DrainStep = PaperMixtureStep<Boundaries<GhostBox<2>>>;

template <class M>
double pore_volume(const M& m) {
  double v = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i)
    v += m.soil.template get<field::Mass>(i) / m.soil.template get<field::Density>(i) *
         m.soil.template get<field::Porosity>(i);
  return v;
}
template <class M>
double owned_water_mass(const M& m) {
  double s = 0;
  for (index_t a = 0; a < m.water.owned_size(); ++a) s += m.water.template get<field::Mass>(a);
  return s;
}
}  // namespace

TEST_CASE("water drained through a porous plate accounts for the pore volume lost by the skeleton",
          "[boundary][drainage][servo]") {
  Material mat;
  mat.conductivity = 0.1;
  const double dd = 0.05, width = 0.15, height = 1.0;
  auto m = make_block(mat, dd, Vec<2, double>(0, 0), Vec<2, double>(width, height), true);
  const double modulus = mat.p_wave_modulus();
  const double kf = kRhoF * mat.sound_speed * mat.sound_speed;
  const double sigma_g = 0.03 * modulus * dd / height;  // final settlement σH/M = 0.03 Δd
  const double storage = kN0 / kf + 1 / modulus;
  const double c_v = mat.conductivity / (kRhoF * kG * storage);
  const double t_consolidation = 1.8 * height * height / c_v;  // U ≈ 99 %
  const double rho_s = (1 - kN0) * kRhoS;

  std::vector<WallPlane<2>> walls{{Vec<2, double>(0, 0), Vec<2, double>(1, 0)},
                                  {Vec<2, double>(width, 0), Vec<2, double>(-1, 0)},
                                  {Vec<2, double>(0, 0), Vec<2, double>(0, 1)}};
  PaperMixtureStep<Boundaries<>> probe;  // the same time-step rule, before the plate exists
  const double dt = probe.time_step(m).dt;
  // Servo: τ = 2 Σm H/(α A Δt M) (drained, quasi-static), Σm the top soil row; four drained
  // wave transits H/√(M/ρ_s) (a quasi-static, overdamped servo).
  const double tau_servo = 4 * height / std::sqrt(modulus / rho_s);
  const double alpha = 2 * rho_s * width * dd * height / (width * dt * modulus * tau_servo);
  Plate<2>::Options top;
  top.point = Vec<2, double>(0, height);
  top.normal = Vec<2, double>(0, -1);
  top.area = width;
  top.contact_distance = 0.5 * dd;
  top.porous = true;
  top.servo = true;
  top.servo_gain = alpha;
  top.target = [sigma_g](double) { return sigma_g; };
  DrainStep step(Boundaries<GhostBox<2>>(GhostBox<2>(walls, {Plate<2>(top)}, Slip::free)), terms::MassAndPorosity{},
                 terms::DensityDiffusion{}, terms::EffectiveStressRate{}, terms::EffectiveStressDivergence{},
                 terms::SoilArtificialViscosity{}, terms::SoilArtificialStress{}, terms::WaterPressureGradient{},
                 terms::WaterArtificialViscosity{}, terms::WaterArtificialPressure{}, terms::WaterViscousStress{},
                 terms::PorePressureCoupling{}, terms::DarcyDrag{}, terms::Gravity{});
  const Plate<2>& plate = std::get<0>(step.boundaries().handlers).plates()[0];

  const double mass0 = owned_water_mass(m);
  const double pv0 = pore_volume(m);
  // Servo settled (e^-8 of the load left) and the last increments consolidated.
  const double t_end = 8 * tau_servo + 2 * t_consolidation;
  double worst_balance = 0;
  while (m.time < t_end) {
    step.step(m, dt);
    const double inside = plate.water_mass_inside(m);
    const double partial = owned_water_mass(m) - inside;
    const double total = inside + partial + plate.removed_water_mass();
    worst_balance = std::max(worst_balance, std::abs(total - mass0) / mass0);
  }
  step.evaluate(m);  // porosity, intrinsic density and pressure of the final state
  const double inside = plate.water_mass_inside(m);
  const double outflow = (mass0 - inside) / kRhoF;
  // The water left inside at its own intrinsic density: outflow corrected for compression.
  const double width_in = 2 * top.contact_distance;
  double v_in = 0, p_max = 0, linear_corr = 0;
  for (index_t a = 0; a < m.water.owned_size(); ++a) {
    const double gap = (m.water.get<field::Position>(a) - plate.point()).dot(top.normal);
    const double w = std::clamp(gap / width_in + 0.5, 0.0, 1.0);
    const double vw = m.water.get<field::Mass>(a) / m.intrinsic_water_density(a);
    v_in += w * vw;
    linear_corr += w * vw * m.water.get<field::Pressure>(a) / kf;
    p_max = std::max(p_max, std::abs(m.water.get<field::Pressure>(a)));
  }
  const double outflow_corrected = mass0 / kRhoF - v_in;
  const double dpv = pv0 - pore_volume(m);
  const double settlement = plate.displacement();
  std::printf(
      "[drainage] t = %.3f s (consolidation 99 %% at %.3f s), sigma_g = %.4g Pa, measured %.4g Pa; settlement "
      "%.5g m (sigma H/M = %.5g m); removed mass %.4g kg/m; max |p| %.3g Pa = %.2e sigma_g; "
      "outflow %.6g m^2, corrected %.6g m^2 (linearised correction %.3g), pore-volume loss %.6g m^2: "
      "error %+.3f %% raw, %+.3f %% corrected; mass balance %.2e\n",
      m.time, t_consolidation, sigma_g, plate.measured_stress(), settlement, sigma_g * height / modulus,
      plate.removed_water_mass(), p_max, p_max / sigma_g, outflow, outflow_corrected, linear_corr, dpv,
      100 * (outflow - dpv) / dpv, 100 * (outflow_corrected - dpv) / dpv, worst_balance);
  CHECK(worst_balance <= 1e-13);
  CHECK(p_max <= 0.01 * sigma_g);  // the excess pore pressure has dissipated
  CHECK(std::abs(outflow - dpv) <= 0.01 * dpv);
  CHECK(std::abs(outflow_corrected - dpv) <= 0.01 * dpv);
  // Not vacuous: the skeleton really settled and the water really left (σH/M over the width).
  CHECK(dpv >= 0.9 * width * sigma_g * height / modulus);
}
