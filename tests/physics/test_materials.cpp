// Constitutive laws: linear elastic moduli and rate law, Tait equation of state.
#include <sphmix/physics/materials.hpp>

#include <catch2/catch.hpp>

using namespace sphmix;

TEST_CASE("linear elastic moduli from Lame and from Young/Poisson agree", "[materials]") {
  const auto a = LinearElastic<>::from_lame(5583e3, 8375e3);
  CHECK(a.p_wave_modulus() == Approx(5583e3 + 2 * 8375e3));
  CHECK(a.poisson_ratio() == Approx(5583.0 / (2 * (5583.0 + 8375.0))));
  const double e = 2 * 8375e3 * (1 + a.poisson_ratio());
  const auto b = LinearElastic<>::from_young(e, a.poisson_ratio());
  CHECK(b.lambda() == Approx(a.lambda()).epsilon(1e-12));
  CHECK(b.shear_modulus() == Approx(a.shear_modulus()).epsilon(1e-12));
  CHECK_THROWS_WITH(LinearElastic<>::from_young(1e6, 0.5), Catch::Contains("outside (-1, 0.5)"));
  CHECK_THROWS_WITH(LinearElastic<>::from_lame(1e6, -1.0), Catch::Contains("G > 0"));
}

TEST_CASE("elastic rate: oedometric, plane-strain sigma_zz, shear and rotation", "[materials]") {
  const auto law = LinearElastic<>::from_lame(5583e3, 8375e3);
  const double lam = law.lambda(), g = law.shear_modulus();
  Mat3<double> l = Mat3<double>::Zero();
  l(1, 1) = -1e-3;  // vertical compression rate, plane strain
  const Mat3<double> r = law.stress_rate(Mat3<double>::Zero(), l);
  CHECK(r(1, 1) == Approx((lam + 2 * g) * -1e-3));  // constrained modulus M
  CHECK(r(0, 0) == Approx(lam * -1e-3));            // lateral: K0 = λ/(λ+2G) = ν/(1−ν)
  CHECK(r(2, 2) == Approx(lam * -1e-3));            // σ_zz tracked in plane strain
  // Simple shear rate γ̇: τ̇ = G γ̇.
  l.setZero();
  l(0, 1) = 2e-3;
  CHECK(law.stress_rate(Mat3<double>::Zero(), l)(0, 1) == Approx(g * 2e-3));
  // Rigid rotation of a stressed body only rotates the stress (Jaumann): σ̇ = Wσ − σW.
  Mat3<double> s = Mat3<double>::Zero();
  s(0, 0) = -1e4;
  l.setZero();
  l(0, 1) = -0.5;
  l(1, 0) = 0.5;  // spin, zero strain rate
  const Mat3<double> rr = law.stress_rate(s, l);
  const Mat3<double> w = 0.5 * (l - l.transpose());
  CHECK((rr - (w * s - s * w)).norm() <= 1e-12 * 1e4);
  CHECK(rr.trace() == Approx(0.0).margin(1e-9));
}

TEST_CASE("Tait water: B = rho0 c^2 / 7, tangent bulk modulus, inverse", "[materials]") {
  const TaitWater<> eos(1000.0, 97.5);
  CHECK(eos.pressure(1000.0) == 0.0);
  CHECK(eos.bulk_modulus() == Approx(1000.0 * 97.5 * 97.5));
  const double d = 1e-6;
  const double k = 1000.0 * (eos.pressure(1000.0 * (1 + d)) - eos.pressure(1000.0 * (1 - d))) / (2000.0 * d);
  CHECK(k == Approx(eos.bulk_modulus()).epsilon(1e-8));
  CHECK(eos.density(eos.pressure(1003.0)) == Approx(1003.0).epsilon(1e-13));
  CHECK(eos.pressure(999.0) < 0.0);
}
