// Mandel's problem, short version (scenario/mandel.hpp, reference verification/mandel.hpp):
// the quarter strip a = 5 m, b = 0.5 m at Δd = 0.25 m, k = 2e-3 m/s, 15 kPa applied by the default
// smooth 0.75 s ramp (≈ 5 lateral ringing periods 4a/c_u) through the impermeable frictionless servo
// plate, drained free side. Full run: `verification mandel` (Δd = 0.125 m, 6 s). What it meets and
// what it does not (docs/validation.md):
//  - the Mandel–Cryer signature (the centre rises after the ramp while the half-width falls) and
//    the decay rate follow the series;
//  - the bound, within 5 % of p₀ over the history, from the ramp end and from t = 0: met with
//    the skeleton's artificial stress in the form that exerts no force on an undisturbed
//    lattice (the lattice-free form of terms::SoilArtificialStress, ≈ 0.6–0.8 % of p₀); with
//    the paper's form its truncated sum pulls the free drained side outwards and the centre is
//    5.4 % of p₀ off.
#include <sphmix/scenario/mandel.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>

using namespace sphmix;

namespace {

const MandelCase& mandel_case() {
  static const MandelCase c = [] {
    MandelCase m;
    m.base.geometry.spacing = 0.25;
    m.end_time = 2.6;
    m.sample_interval = 0.05;
    return m;
  }();
  return c;
}

const MandelResult& result() {
  static const MandelResult r = [] {
    set_threads(1);  // a few hundred particles: threads would only contend on the shared machine
    return run_mandel(mandel_case());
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

TEST_CASE("Mandel: Mandel-Cryer rise and decay rate follow the series", "[validation][mandel]") {
  const MandelResult& r = result();
  const double ramp = mandel_case().base.load.ramp_time;
  const MandelSample& end = at(r, ramp);
  const MandelSample& later = at(r, ramp + 0.25);
  const MandelSample& t1 = at(r, 1.5);
  const MandelSample& t2 = at(r, 2.5);
  // The largest centre pressure over the half second after the ramp, SPH and reference.
  // The reference's rise is that of the series for the prescribed load (the case's own
  // Mandel–Cryer effect); over the measured stress it also carries the servo's lag (the
  // measured stress still climbing after the ramp flattens it: 0.26 % here, against 0.73 % for
  // the prescribed load).
  double top_sph = end.p_centre, top_ref = end.p_centre_prescribed;
  for (const auto& s : r.samples)
    if (s.time > end.time && s.time <= end.time + 0.5) {
      top_sph = std::max(top_sph, s.p_centre);
      top_ref = std::max(top_ref, s.p_centre_prescribed);
    }
  const double rise_sph = (top_sph - end.p_centre) / r.p0, rise_ref = (top_ref - end.p_centre_prescribed) / r.p0;
  const double decay_sph = t2.p_centre / t1.p_centre, decay_ref = t2.p_centre_ref / t1.p_centre_ref;
  std::printf(
      "[mandel] nu %.3f nu_u %.3f B %.3f c %.3f m2/s p0 %.0f Pa; ramp end t = %.2f s: centre %.0f vs %.0f Pa; "
      "rise after the ramp %.2f %% vs %.2f %% of p0; half-width %.0f -> %.0f Pa (ref %.0f -> %.0f); decay %.2f -> "
      "%.2f s: %.4f vs %.4f; worst for t >= %.2f s: centre %.2f %% (t = %.2f s), half-width %.2f %% (t = %.2f s); "
      "from t = 0: %.2f %%, %.2f %%; peak %.4f p0 at %.2f s vs %.4f at %.2f s; %ld steps, %.2f s\n",
      r.nu, r.nu_u, r.skempton, r.consolidation, r.p0, end.time, end.p_centre, end.p_centre_ref, 100 * rise_sph,
      100 * rise_ref, end.p_half, later.p_half, end.p_half_ref, later.p_half_ref, t1.time, t2.time, decay_sph,
      decay_ref, ramp, 100 * r.error_centre, r.error_centre_time, 100 * r.error_half, r.error_half_time,
      100 * r.error_centre_all, 100 * r.error_half_all, r.peak_sph, r.peak_sph_time, r.peak_ref, r.peak_ref_time,
      r.steps, r.wall_seconds);
  // Mandel–Cryer: once loaded, the drained side softens and sheds load onto the centre, whose
  // pressure rises while the half-width's falls. The series' rise after this ramp is ≈ 0.7 % of
  // p₀ (prescribed load); both must show a rise of at least 0.5 % of p₀.
  CHECK(rise_ref > 0.005);
  CHECK(rise_sph > 0.005);
  CHECK(later.p_half_ref < end.p_half_ref - 0.01 * r.p0);
  CHECK(later.p_half < end.p_half - 0.01 * r.p0);
  // The drained side: the pressure at half-width is below the centre's.
  CHECK(t1.p_half < t1.p_centre);
  // Consolidation proceeds at Mandel's rate: the decay over 1 s within 5 %.
  CHECK(decay_sph == Approx(decay_ref).epsilon(0.05));
}

TEST_CASE("Mandel: centre and half-width pressure within 5 % of p0 over the history", "[validation][mandel]") {
  const MandelResult& r = result();
  // From the end of the ramp on (this includes the undrained response at the end of the ramp) ...
  CHECK(r.error_centre <= 0.05);
  CHECK(r.error_half <= 0.05);
  // ... and over the ramp as well: the reference follows the measured plate stress throughout.
  CHECK(r.error_centre_all <= 0.05);
  CHECK(r.error_half_all <= 0.05);
}
