// A coarse run of the consolidation case (Δd = 1 m: 200 soil + 200 water particles), as the
// example builds it, for the restart and health tests.
#pragma once

#include <sphmix/io/checkpoint.hpp>
#include <sphmix/scenario/consolidation_setup.hpp>

#include <cstdint>
#include <string>

namespace sphmix_test {

using namespace sphmix;

inline ConsolidationScenario coarse_scenario() {
  ConsolidationScenario s;
  s.geometry.spacing = 1.0;
  return s;
}

struct Run {
  explicit Run(const ConsolidationScenario& sc)
      : s(sc),
        m(make_consolidation_mixture(s)),
        dt(consolidation_time_step(s, m).dt),
        step(make_consolidation_step(s, dt)) {}
  ConsolidationScenario s;
  ConsolidationMixture m;
  double dt;
  ConsolidationStep step;
  long steps = 0;

  Plate<2>& plate() { return consolidation_plate(step); }

  /// n steps; every 50th is followed by an extra evaluation, as the example's outputs do (it
  /// can search again and so changes what the pair lists are refreshed from). After step
  /// `drain_after` the topmost water particle is put 3 m above the plate, so that the next
  /// step drains it (Plate::after_step removes it and books its mass): the consolidation case
  /// itself settles by millimetres and never moves a particle that far.
  void advance(long n) {
    for (long k = 0; k < n; ++k) {
      step.step(m, dt);
      if (++steps % 50 == 0) step.evaluate(m);
      if (steps == drain_after) {
        auto& x = m.water.get<field::Position>();
        std::size_t top = 0;
        for (std::size_t a = 0; a < m.water.owned_size(); ++a)
          if (x[a][1] > x[top][1]) top = a;
        x[top][1] = plate().point()[1] + 3.0;
        step.invalidate();  // the state changed between steps: no carried-over rates
      }
    }
  }
  long drain_after = 110;

  [[nodiscard]] std::string checkpoint() {
    CheckpointWriter w(mixture_checkpoint_header(m, fnv1a64(results_fingerprint_text(s))));
    w.put("run.steps", static_cast<std::int64_t>(steps));
    save_mixture(w, m);
    save_plate<2, double>(w, "plate", plate().state());
    save_integrator(w, step, m);
    return w.bytes();
  }

  /// Restores what checkpoint() wrote; `with_integrator = false` leaves the integrator to
  /// evaluate afresh (a control: velocity Verlet's restart then diverges).
  void restore(const std::string& bytes, bool with_integrator = true) {
    const CheckpointReader r(bytes, "memory",
                             mixture_checkpoint_expect<ConsolidationMixture>(fnv1a64(results_fingerprint_text(s))));
    steps = static_cast<long>(r.get<std::int64_t>("run.steps"));
    load_mixture(r, m);
    plate().set_state(load_plate<2, double>(r, "plate"));
    if (with_integrator) load_integrator(r, step, m);
  }
};

}  // namespace sphmix_test
