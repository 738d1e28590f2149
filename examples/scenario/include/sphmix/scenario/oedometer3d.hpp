#pragma once
/// \file
/// 3-D oedometer: the consolidation case of a ConsolidationScenario built from the
/// 3-D templates — StandardMixture<3>, GhostBox<3> with free-slip (or no-slip) walls on the
/// four sides and the base, a servo-controlled porous Plate<3> on top — compared with 1-D Biot
/// for the fluid stiffness used, superposed (Duhamel) over the measured plate stress, as the
/// 2-D case is.
///
/// With free-slip walls the problem is exactly 1-D whatever the cross-section, so a narrow
/// column (geometry.width × geometry.width, a few spacings) of the full height carries the same
/// physics as a wide box at a fraction of the cost. z is up; the plate's normal is −z.
/// Gravity is not part of this case (the scenario's must be 0): the pore pressure is then the
/// excess pore pressure.

#include <sphmix/analysis/probes.hpp>
#include <sphmix/scenario/consolidation_setup.hpp>
#include <sphmix/scenario/verification_setup.hpp>
#include <sphmix/verification/biot1d.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace sphmix {

struct Oedometer3DCase {
  /// Soil, water, load, numerics; geometry.width is the side of the square cross-section and
  /// geometry.height the column height H. Default: the paper's case in a 2 m × 2 m column.
  ConsolidationScenario base = [] {
    ConsolidationScenario s;
    s.geometry.width = 2.0;
    return s;
  }();
  double end_time = 5.0;  ///< simulated time [s] (the run ends at the first step end at or after it)
  std::vector<double> profile_times = {0.5, 1.0, 2.0, 5.0};  ///< comparison times [s], increasing
};

struct Oedometer3DResult {
  MixtureConstants constants{};
  struct Profile {
    double time;  ///< [s]
    std::vector<double> depth, p, p_ref;
    double worst = 0;  ///< max |p − p_ref| / σ over the centreline
  };
  std::vector<Profile> profiles;
  double worst_late = 0;                       ///< max over the profiles with t ≥ 0.5 s
  double worst_late_time = 0;                  ///< when
  std::vector<std::array<double, 3>> history;  ///< (t, measured plate stress, plate displacement)
  double settlement = 0, settlement_ref = 0;   ///< at the end: plate displacement and Biot's [m]
  double outflow =
      0;  ///< water volume that left through the plate by the end, at ρ̃₀ [m³] (see Plate::water_mass_inside)
  std::size_t soil_particles = 0, water_particles = 0;
  long steps = 0;
  double dt = 0;
  double wall_seconds = 0;
};

using Oedometer3DBoundaries = WallsAndPlates<3>;

/// The walls (x = 0, x = w, y = 0, y = w, z = 0) and the servo porous top plate of scenario
/// `s`, for time step `dt` (the automatic servo gain is per unit area, as in 2-D).
inline Oedometer3DBoundaries make_oedometer3d_boundaries(const ConsolidationScenario& s, double dt) {
  using V = Vec<3, double>;
  const double w = s.geometry.width, h = s.geometry.height;
  std::vector<WallPlane<3>> walls{{V(0, 0, 0), V(1, 0, 0)},
                                  {V(w, 0, 0), V(-1, 0, 0)},
                                  {V(0, 0, 0), V(0, 1, 0)},
                                  {V(0, w, 0), V(0, -1, 0)},
                                  {V(0, 0, 0), V(0, 0, 1)}};
  Plate<3>::Options top;
  top.point = V(0, 0, h + s.load.plate_gap);
  top.normal = V(0, 0, -1);
  top.area = w * w;
  top.contact_distance = 0.5 * s.geometry.spacing;
  top.penetration_factor = s.load.penetration_factor;
  top.friction = s.load.friction;
  top.porous = true;
  top.servo = true;
  top.servo_gain = s.load.servo_gain > 0 ? s.load.servo_gain : matched_servo_gain(s, dt);
  const double stress = s.load.stress, ramp = s.load.ramp_time;
  top.target = [stress, ramp](double t) { return ramp > 0 ? stress * std::min(1.0, t / ramp) : stress; };
  return Oedometer3DBoundaries(GhostBox<3>(walls, {Plate<3>(top)}, s.walls.slip));
}

inline Oedometer3DResult run_oedometer3d(const Oedometer3DCase& c, const std::function<void(double)>& progress = {}) {
  const ConsolidationScenario& s = c.base;
  validate(s);
  if (s.numerics.gravity != 0) {
    throw ScenarioError("the 3-D oedometer compares excess pore pressure without gravity; numerics.gravity must be 0",
                        "numerics.gravity");
  }
  if (!(c.end_time > 0)) throw std::invalid_argument("oedometer-3d: the end time must be positive");
  if (!std::is_sorted(c.profile_times.begin(), c.profile_times.end())) {
    throw std::invalid_argument("oedometer-3d: the profile times must be increasing");
  }
  using V = Vec<3, double>;
  const double w = s.geometry.width, h = s.geometry.height;
  StandardMixture<3> m = make_saturated_box<3>(s, V::Zero(), V(w, w, h));
  Oedometer3DResult r;
  r.constants = mixture_constants(s);
  r.soil_particles = m.soil.owned_size();
  r.water_particles = m.water.owned_size();

  const auto provisional = make_paper_step<Midpoint>(make_oedometer3d_boundaries(s, 1.0), s);
  r.dt = provisional.time_step(m).dt;
  if (s.numerics.time_step > 0) r.dt = std::min(r.dt, s.numerics.time_step);
  auto step = make_paper_step<Midpoint>(make_oedometer3d_boundaries(s, r.dt), s);
  Plate<3>& plate = std::get<0>(step.boundaries().handlers).plates()[0];

  // Probes on the vertical axis of the column, every output.profile_spacing of depth.
  std::vector<double> depth;
  std::vector<V> probes;
  for (double z = 0; z <= h + 1e-9; z += s.output.profile_spacing) {
    depth.push_back(std::min(z, h));
    probes.push_back(V(0.5 * w, 0.5 * w, h - std::min(z, h)));
  }
  const MixtureConstants& k = r.constants;
  const verification::Biot1D biot(h, k.M, k.K_f, k.n, s.soil.conductivity, k.gamma_w);
  verification::LoadHistory load;
  load.add(0.0, 0.0);
  const double sigma = s.load.stress;
  const double eps = 1e-6 * r.dt;
  const double water_mass0 = plate.water_mass_inside(m);
  const auto start = std::chrono::steady_clock::now();
  std::size_t next = 0;
  // Every step is a full one: the profiles are taken at the first step end at or after their
  // time (and compared with Biot at that time). A shortened step to land on an output time
  // kicks the servo plate (its contact removes the step's penetration within the shorter step,
  // so the measured stress spikes and the servo answers it): with a step cut at 0.25 s the
  // error at 0.5 s was 4.4 % of the load instead of 0.7 %.
  while (m.time < c.end_time - eps) {
    step.step(m, r.dt);
    ++r.steps;
    const double stress = plate.measured_stress();
    if (!std::isfinite(stress)) throw std::runtime_error("oedometer-3d: the run blew up (plate stress not finite)");
    load.add(m.time, stress);
    r.history.push_back({m.time, stress, plate.displacement()});
    if (next < c.profile_times.size() && m.time >= c.profile_times[next] - eps) {
      step.evaluate(m);
      Oedometer3DResult::Profile pr;
      pr.time = m.time;
      pr.depth = depth;
      pr.p = probe_water_pressure(m, probes);
      pr.p_ref = biot.p_profile(load, depth, pr.time);
      for (std::size_t j = 0; j < depth.size(); ++j)
        pr.worst = std::max(pr.worst, std::abs(pr.p[j] - pr.p_ref[j]) / sigma);
      if (pr.time >= 0.5 - 1e-9 && pr.worst > r.worst_late) {
        r.worst_late = pr.worst;
        r.worst_late_time = pr.time;
      }
      r.profiles.push_back(std::move(pr));
      ++next;
    }
    if (progress) progress(m.time / c.end_time);
  }
  r.settlement = plate.displacement();
  r.settlement_ref = biot.settlement(load, m.time);
  // Removed particles are no longer owned, so what is not inside has left (removed or passing).
  r.outflow = (water_mass0 - plate.water_mass_inside(m)) / s.water.density;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace sphmix
