// A saturated column of one's own, from the library's public set-up API (no scenario file): a
// 2 m wide, 5 m deep layer between free-slip walls, loaded by 20 kPa through a servo-controlled
// drained plate, run for 1 s; the pore pressure at mid-depth against Biot's 1-D solution for the
// stress the plate applied. Exits 1 if they differ by more than 5 % of the load.
#include <sphmix/analysis/probes.hpp>
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/setup/servo.hpp>
#include <sphmix/step/run.hpp>
#include <sphmix/verification/biot1d.hpp>

#include <cmath>
#include <cstdio>
#include <exception>

int main() try {
  using namespace sphmix;
  using V = Vec<2, double>;
  const double width = 2.0, height = 5.0, spacing = 0.25, load = 20e3, end_time = 1.0;
  SoilMaterial soil;  // the paper's skeleton, less permeable
  soil.conductivity = 1e-3;
  const WaterMaterial water;  // the paper's water
  auto m = make_saturated_box<2>(soil, water, {V(0, 0), V(width, height), spacing});

  // Walls left, right and below; the plate on top, its servo matched to the layer and the step.
  using Step = PaperMixtureStep<WallsAndPlates<2>, VelocityVerlet>;  // the paper's terms
  const std::vector<WallPlane<2>> walls{{V(0, 0), V(1, 0)}, {V(width, 0), V(-1, 0)}, {V(0, 0), V(0, 1)}};
  const double dt = Step(WallsAndPlates<2>(GhostBox<2>(walls, {}, Slip::free))).time_step(m).dt;
  Plate<2>::Options top;
  top.point = V(0, height);
  top.normal = V(0, -1);
  top.area = width;
  top.contact_distance = 0.5 * spacing;
  top.porous = true;
  top.target = [load](double) { return load; };
  set_matched_servo<2>(top, soil, water, height, spacing, dt);
  Step step(WallsAndPlates<2>(GhostBox<2>(walls, {Plate<2>(top)}, Slip::free)));

  // The time loop with the health checks on (step/run.hpp), recording the stress applied.
  verification::LoadHistory applied;
  const RunSummary run_done =
      run(step, m, end_time, [&](const auto&, long) { applied.add(m.time, step.plate(0).measured_stress()); });

  const verification::Biot1D biot(height, soil.constrained_modulus(), water.bulk_modulus(), soil.porosity,
                                  soil.conductivity, water.density * 9.81);
  step.evaluate(m);  // the pressures of the state the probe reads
  const double p = probe_water_pressure(m, {V(0.5 * width, 0.5 * height)})[0];
  const double p_ref = biot.p(applied, 0.5 * height, m.time);
  const double error = std::abs(p - p_ref) / load;
  std::printf("t = %.3f s, %ld steps: plate %.0f Pa; mid-depth p = %.0f Pa, Biot %.0f Pa (%.2f %% of the load)\n",
              m.time, run_done.steps, step.plate(0).measured_stress(), p, p_ref, 100 * error);
  return error <= 0.05 ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "column: %s\n", e.what());
  return 2;
}
