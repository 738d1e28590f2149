// 3-D oedometer, short version: the paper's consolidation case in a narrow 3-D column
// (1 m × 1 m, i.e. 2 × 2 particles of Δd = 0.5 m, the full 10 m height) between free-slip ghost
// walls under the servo-controlled porous Plate<3>: the pore pressure on the column's axis
// follows 1-D Biot for the K_f used (Duhamel over the measured plate stress) within the 2-D
// case's bound, 5 % of the load for t >= 0.5 s. Full run: `verification oedometer-3d`.
#include <sphmix/scenario/oedometer3d.hpp>

#include <catch2/catch.hpp>

#include <cstdio>

using namespace sphmix;

TEST_CASE("3-D oedometer: pore pressure in a narrow column follows 1-D Biot", "[validation][oedometer][3d]") {
  set_threads(1);  // a few hundred particles: threads would only contend on the shared machine
  Oedometer3DCase c;
  c.base.geometry.width = 1.0;
  c.end_time = 1.0;
  c.profile_times = {0.25, 0.5, 1.0};
  const Oedometer3DResult r = run_oedometer3d(c);
  std::printf(
      "[oedometer 3-D] %zu + %zu particles, dt = %.3e s: max |p - p_Biot| / load: t = 0.25 s %.2f %%, "
      "0.5 s %.2f %%, 1 s %.2f %%; settlement %.4e m vs Biot %.4e m (%+.2f %%); %ld steps, %.2f s\n",
      r.soil_particles, r.water_particles, r.dt, 100 * r.profiles.at(0).worst, 100 * r.profiles.at(1).worst,
      100 * r.profiles.at(2).worst, r.settlement, r.settlement_ref, 100 * (r.settlement / r.settlement_ref - 1),
      r.steps, r.wall_seconds);
  REQUIRE(r.profiles.size() == 3);
  CHECK(r.worst_late <= 0.05);
  // The plate carries the load: the measured stress is within 5 % of the target at the end.
  CHECK(r.history.back()[1] >= 0.95 * c.base.load.stress);
  // And the layer settles as Biot's layer does under that stress history.
  CHECK(std::abs(r.settlement / r.settlement_ref - 1) <= 0.05);
}
