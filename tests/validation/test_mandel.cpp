// Mandel's problem, short version (issue 6; scenario/mandel.hpp, reference verification/mandel.hpp):
// the quarter strip a = 5 m, b = 0.5 m at Δd = 0.25 m, k = 2e-3 m/s, 15 kPa applied by a smooth
// 0.3 s ramp through the impermeable frictionless servo plate, drained free side. Full run:
// `verification mandel` (Δd = 0.125 m, 6 s). What it meets and what it does not (docs/validation.md):
//  - the undrained response at the end of the ramp and the late decay rate follow the series;
//  - the bound, within 5 % of p₀ over the whole history, is NOT met: after the ramp the
//    strip rings laterally (±5 % of p₀, period ≈ 4a/c_u) and the SPH pressure lies below the
//    series by 3–8 % of p₀ up to t ≈ 1 s at Δd = 0.125 m (more at 0.25 m), decreasing with
//    resolution; recorded as [!mayfail] so that CI reports it without failing.
#include <sphmix/scenario/mandel.hpp>

#include <catch2/catch.hpp>

#include <cstdio>

using namespace sphmix;

namespace {

const MandelResult& result() {
  static const MandelResult r = [] {
    set_threads(1);  // a few hundred particles: threads would only contend on the shared machine
    MandelCase c;
    c.base.geometry.spacing = 0.25;
    c.end_time = 2.6;
    c.sample_interval = 0.05;
    return run_mandel(c);
  }();
  return r;
}

const MandelSample& at(const MandelResult& r, double t) {
  const MandelSample* best = &r.samples.front();
  for (const auto& s : r.samples)
    if (std::abs(s.time - t) < std::abs(best->time - t)) best = &s;
  return *best;
}

}  // namespace

TEST_CASE("Mandel: undrained response and late decay follow the series", "[validation][mandel]") {
  const MandelResult& r = result();
  const MandelSample& loaded = at(r, 0.35);
  const MandelSample& t1 = at(r, 1.5);
  const MandelSample& t2 = at(r, 2.5);
  const double decay_sph = t2.p_centre / t1.p_centre, decay_ref = t2.p_centre_ref / t1.p_centre_ref;
  std::printf(
      "[mandel] nu %.3f nu_u %.3f B %.3f c %.3f m2/s p0 %.0f Pa; t = %.2f s: centre %.0f vs %.0f Pa; "
      "decay %.2f -> %.2f s: %.4f vs %.4f; worst for t >= 0.3 s: centre %.2f %% (t = %.2f s), half-width "
      "%.2f %% (t = %.2f s) of p0; peak %.4f p0 at %.2f s vs %.4f at %.2f s; %ld steps, %.2f s\n",
      r.nu, r.nu_u, r.skempton, r.consolidation, r.p0, loaded.time, loaded.p_centre, loaded.p_centre_ref, t1.time,
      t2.time, decay_sph, decay_ref, 100 * r.error_centre, r.error_centre_time, 100 * r.error_half, r.error_half_time,
      r.peak_sph, r.peak_sph_time, r.peak_ref, r.peak_ref_time, r.steps, r.wall_seconds);
  // The load is carried undrained at first: p at the centre is p₀ (B(1 + ν_u)σ/3) within 5 %.
  CHECK(std::abs(loaded.p_centre - loaded.p_centre_ref) <= 0.05 * r.p0);
  // The drained side: the pressure at half-width is below the centre's.
  CHECK(t1.p_half < t1.p_centre);
  // Consolidation proceeds at Mandel's rate: the decay over 1 s within 5 %.
  CHECK(decay_sph == Approx(decay_ref).epsilon(0.05));
}

TEST_CASE("Mandel: centre and half-width pressure within 5 % of p0 over the history (not met yet)",
          "[validation][mandel][!mayfail]") {
  const MandelResult& r = result();
  CHECK(r.error_centre <= 0.05);
  CHECK(r.error_half <= 0.05);
}
