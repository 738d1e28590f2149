// The run watch (step/watch.hpp) and the mixture's energies (analysis/energy.hpp): a plate that
// leaves its target for longer than the hold time, a heave under a compressive load and stored
// energy beyond the load's work are each named; a run that behaves trips none of them. The
// elastic energy density equals ½ σ:ε for a state of oedometric strain, from the formula.
#include "common.hpp"

#include <sphmix/analysis/energy.hpp>
#include <sphmix/step/watch.hpp>

#include <catch2/catch.hpp>

using namespace sphmix;
using Catch::Matchers::Contains;

namespace {
WatchCriteria criteria() {
  WatchCriteria c;
  c.hold_time = 0.1;
  c.heave_tolerance = 1e-3;
  c.area = 20.0;
  c.energy_scale = 1000.0;
  return c;
}
}  // namespace

TEST_CASE("watch: a plate that holds its load trips nothing, one that leaves it is named after the hold time",
          "[watch]") {
  const double load = 15e3;
  RunWatch w(criteria());
  // Rising (not yet watched: the servo's transient may overshoot), then at the target.
  CHECK_FALSE(w.check(0.00, 40e3, load, load, 0.0));
  CHECK_FALSE(w.risen());
  CHECK_FALSE(w.check(0.01, 15.1e3, load, load, 1e-4));
  CHECK(w.risen());
  // Off by 20 % of the load: within the 25 % allowed.
  CHECK_FALSE(w.check(0.02, 18e3, load, load, 2e-4));
  // Off by 40 % for less than the hold time, then back: nothing.
  CHECK_FALSE(w.check(0.03, 21e3, load, load, 2e-4));
  CHECK_FALSE(w.check(0.12, 21e3, load, load, 2e-4));
  CHECK_FALSE(w.check(0.13, 15e3, load, load, 2e-4));
  // Off again, held past the hold time: named, with when it started.
  CHECK_FALSE(w.check(0.20, 40e3, load, load, 2e-4));
  const auto p = w.check(0.31, 41e3, load, load, 2e-4);
  REQUIRE(p);
  CHECK_THAT(*p, Contains("the plate no longer holds the load") && Contains("since t = 0.2 s"));
}

TEST_CASE("watch: a heave under a compressive load is named once the plate has risen", "[watch]") {
  const double load = 15e3;
  RunWatch w(criteria());
  CHECK_FALSE(w.check(0.0, 2e3, load, load, -5e-3));  // not yet risen
  CHECK_FALSE(w.check(0.1, load, load, load, -0.9e-3));
  const auto p = w.check(0.2, load, load, load, -1.1e-3);
  REQUIRE(p);
  CHECK_THAT(*p, Contains("heaves under a compressive load"));
}

TEST_CASE("watch: stored energy beyond the load's work is named, energy below it is not", "[watch]") {
  const double load = 15e3;
  const WatchCriteria c = criteria();
  RunWatch w(c);
  CHECK_FALSE(w.check(0.0, load, load, load, 1e-3, 500.0));  // risen here: energy 500 J/m
  // The load works 15e3 × 20 × 2e-3 = 600 J/m over 2 mm more settlement; half is stored.
  CHECK_FALSE(w.check(0.1, load, load, load, 3e-3, 500.0 + 300.0));
  // Allowed: the work (600) + 25 % of (600 + 1000) = 1000 J/m gained; 1001 is named.
  CHECK_FALSE(w.check(0.2, load, load, load, 3e-3, 500.0 + 999.0));
  const auto p = w.check(0.3, load, load, load, 3e-3, 500.0 + 1001.0);
  REQUIRE(p);
  CHECK_THAT(*p, Contains("the scheme is feeding energy into the mixture"));
}

TEST_CASE("energy: the elastic energy of oedometric strain is σ²/(2M), and kinetic energy is ½ m v²", "[watch]") {
  sphmix_test::Run r(sphmix_test::coarse_scenario());
  const LinearElastic<double> law = LinearElastic<double>::from_lame(5.583e6, 8.375e6);
  // Oedometric compression by ε (strain ε_yy = −ε only): σ_yy = −Mε, σ_xx = σ_zz = −λε, and
  // ½ σ:ε = ½ M ε².
  const double eps = 1e-3, lam = law.lambda(), M = law.p_wave_modulus();
  Mat3<double> sigma = Mat3<double>::Zero();
  sigma(0, 0) = sigma(2, 2) = -lam * eps;
  sigma(1, 1) = -M * eps;
  CHECK(elastic_energy_density(law, sigma) == Approx(0.5 * M * eps * eps).epsilon(1e-12));
  // A mixture at rest, unstressed, without gravity: no energy; then a soil particle moving
  // at 2 m/s and a stressed one.
  auto& m = r.m;
  REQUIRE(mixture_energy(m).total() == Approx(0.0).margin(1e-9));
  m.soil.get<field::Velocity>(3) = Vec<2, double>(0.0, 2.0);
  const double ms = m.soil.get<field::Mass>(3);
  CHECK(mixture_energy(m).kinetic == Approx(0.5 * ms * 4.0).epsilon(1e-12));
  m.soil.get<field::EffectiveStress>(5) = sigma;
  const double v5 = m.soil.get<field::Mass>(5) / m.soil.get<field::Density>(5);
  CHECK(mixture_energy(m).elastic ==
        Approx(v5 * elastic_energy_density(m.soil_law, sigma)).epsilon(1e-12));
}
