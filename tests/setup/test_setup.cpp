// The public set-up API: materials and what is derived from them, their validation, the
// saturated box and the matched servo (setup/materials.hpp, saturated_box.hpp, servo.hpp).
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/setup/servo.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

using namespace sphmix;

namespace {

// The message of what `f` throws as std::invalid_argument ("" if it does not throw).
template <class F>
std::string invalid_argument_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("materials: the paper's moduli and undrained wave speed", "[setup][materials]") {
  const SoilMaterial soil;
  const WaterMaterial water;
  // By hand: M = 5.583 + 2 · 8.375 = 22.333 MPa, K_f = 1000 · 97.5² = 9.50625 MPa,
  // M_u = M + K_f/n = 22.333 + 28.8068 = 51.1398 MPa, ρ_mix = 0.67 · 2000 + 0.33 · 1000 = 1670,
  // c_u = √(51.1398e6/1670) = 174.99 m/s; K_f/(nM) = 1.2899; ν = 5.583/(2 · 13.958) = 0.19999.
  CHECK(soil.constrained_modulus() == Approx(22.333e6).epsilon(1e-12));
  CHECK(water.bulk_modulus() == Approx(9.50625e6).epsilon(1e-12));
  CHECK(mixture_density(soil, water) == Approx(1670.0).epsilon(1e-12));
  CHECK(undrained_wave_speed(soil, water) == Approx(174.99).epsilon(1e-4));
  CHECK(stiffness_ratio(soil, water) == Approx(1.2899).epsilon(1e-4));
  CHECK(soil.poisson_ratio() == Approx(0.19999).epsilon(1e-4));
}

TEST_CASE("materials: a value out of its range is an error naming the member and the range", "[setup][materials]") {
  SoilMaterial soil;
  soil.porosity = 1.0;
  const std::string porosity = invalid_argument_message([&] { validate(soil); });
  CHECK(porosity.find("SoilMaterial::porosity = 1") != std::string::npos);
  CHECK(porosity.find("(0, 1)") != std::string::npos);
  soil = SoilMaterial{};
  soil.conductivity = -1e-5;
  CHECK(invalid_argument_message([&] { validate(soil); }).find("SoilMaterial::conductivity = -1e-05") !=
        std::string::npos);
  soil = SoilMaterial{};
  soil.lambda = -soil.shear_modulus;  // ν = −G/(2 · 0) → outside (−1, 0.5)
  CHECK(invalid_argument_message([&] { validate(soil); }).find("SoilMaterial::lambda") != std::string::npos);
  WaterMaterial water;
  water.sound_speed = std::numeric_limits<double>::quiet_NaN();
  CHECK(invalid_argument_message([&] { validate(water); }).find("WaterMaterial::sound_speed = nan") !=
        std::string::npos);
  CHECK(invalid_argument_message([] { validate(SoilMaterial{}); }).empty());
  CHECK(invalid_argument_message([] { validate(WaterMaterial{}); }).empty());
}

TEST_CASE("saturated box: both phases on the lattice with the materials' masses", "[setup][box]") {
  SoilMaterial soil;
  soil.porosity = 0.4;
  soil.conductivity = 2e-4;
  const WaterMaterial water;
  const double dd = 0.25;
  auto m = make_saturated_box<2>(soil, water, {Vec<2, double>(0, 0), Vec<2, double>(2, 1), dd, 1.3}, 9.81);
  REQUIRE(m.soil.owned_size() == 32);  // 8 × 4 sites
  REQUIRE(m.water.owned_size() == 32);
  double ms = 0, mw = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    ms += m.soil.get<field::Mass>(i);
    mw += m.water.get<field::Mass>(i);
    // Cell-centred: half a spacing from each face, the two phases on the same sites.
    const Vec<2, double> x = m.soil.get<field::Position>(i);
    CHECK(std::fmod(x[0] / dd - 0.5, 1.0) == Approx(0.0).margin(1e-12));
    CHECK(std::fmod(x[1] / dd - 0.5, 1.0) == Approx(0.0).margin(1e-12));
    CHECK((m.water.get<field::Position>(i) - x).norm() == 0.0);
    CHECK(m.soil.get<field::Porosity>(i) == 0.4);
  }
  CHECK(ms == Approx(0.6 * 2000.0 * 2.0).epsilon(1e-12));  // (1 − n) ρ̃_s × area
  CHECK(mw == Approx(0.4 * 1000.0 * 2.0).epsilon(1e-12));  // n ρ̃_f × area
  CHECK(m.kernel.h() == Approx(1.3 * dd).epsilon(1e-15));
  CHECK(m.params.conductivity == 2e-4);
  CHECK(m.params.gravity[1] == -9.81);
  CHECK(m.water_eos.sound_speed() == water.sound_speed);

  auto m3 = make_saturated_box<3>(soil, water, {Vec<3, double>(0, 0, 0), Vec<3, double>(1, 0.5, 0.5), dd});
  CHECK(m3.soil.owned_size() == 16);  // 4 × 2 × 2

  soil.porosity = 1.5;
  CHECK(invalid_argument_message([&] {
          (void)make_saturated_box<2>(soil, water, {Vec<2, double>(0, 0), Vec<2, double>(2, 1), dd});
        }).find("SoilMaterial::porosity = 1.5") != std::string::npos);
  soil.porosity = 0.4;
  CHECK(invalid_argument_message([&] {
          (void)make_saturated_box<2>(soil, water, {Vec<2, double>(0, 0), Vec<2, double>(2, 1), 0.3});
        }).find("not a whole number of spacings") != std::string::npos);
  CHECK(invalid_argument_message([&] {
          (void)make_saturated_box<2>(soil, water, {Vec<2, double>(0, 0), Vec<2, double>(2, 1), 0.0});
        }).find("spacing") != std::string::npos);
}

TEST_CASE("matched servo: a dashpot of the layer's impedance through eq. 29's gain", "[setup][servo]") {
  const SoilMaterial soil;
  const WaterMaterial water;
  const double height = 10.0, dd = 0.5, dt = 8.57e-4;
  const double c_u = undrained_wave_speed(soil, water);
  const double rho_mix = mixture_density(soil, water);
  const ServoDesign d = servo_design(soil, water, height);
  CHECK(d.impedance == Approx(rho_mix * c_u).epsilon(1e-14));
  CHECK(d.integral_time == Approx(height / c_u).epsilon(1e-14));  // one transit
  CHECK(d.stiffness == Approx(rho_mix * c_u * c_u / height).epsilon(1e-14));
  CHECK(d.feed_forward_window == Approx(2 * height / c_u).epsilon(1e-14));
  // Eq. 29 moves the plate at α A Δt/(2 Σm) times the stress error; with Σm the top soil row's
  // mass ρ_s A Δd that must be the dashpot's 1/Z.
  const double alpha = matched_servo_gain(soil, water, height, dd, dt);
  const double area = 20.0;
  const double row_mass = soil.partial_density() * area * dd;
  CHECK(alpha * area * dt / (2 * row_mass) == Approx(1 / d.impedance).epsilon(1e-14));
  Plate<2>::Options top;
  set_matched_servo<2>(top, soil, water, height, dd, dt);
  CHECK(top.servo);
  CHECK(top.servo_gain == alpha);
  CHECK(top.servo_impedance == d.impedance);
  CHECK(top.servo_integral_time == d.integral_time);
  CHECK(top.servo_stiffness == d.stiffness);
  CHECK(top.servo_feed_forward_window == d.feed_forward_window);
}
