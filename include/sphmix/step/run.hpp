#pragma once
/// \file
/// run(step, m, end_time, observe): the time loop of a stepping policy with the health checks
/// on. The step is the policy's stability limit at the start (or a fixed one, refused when it
/// is past that limit), shortened so that whole, equal steps end on end_time; after every step
/// the state is checked (step/health.hpp: every field finite, every particle within the domain
/// when one is given, the stability limit not collapsed below a fraction of the step in use)
/// and the observer sees it. A problem throws BlowUpError naming the phase, the particle, the
/// field, the time and the step.
///
/// A program that needs more between steps (checkpoints, a last good state to write when a
/// step fails, a run watch) writes its own loop around SteppingPolicyWith::step, as
/// examples/consolidation does; this is the loop every program would otherwise write first.

#include <sphmix/step/health.hpp>
#include <sphmix/step/stepping.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sphmix {

/// What run() checks, and the step it takes.
template <int Dim, class T = double>
struct RunOptions {
  /// A fixed time step [s]; 0: the policy's stability limit at the start (time_step(m)).
  double dt = 0;
  /// The stability limit may not fall below this fraction of the step in use (the step is
  /// fixed, so a limit below half of it means the run steps at twice its stable step).
  double min_dt_fraction = 0.5;
  /// Check the state every this many steps (0: never; the check costs about a tenth of a
  /// step: one pass over the particles and one over the time-step limit).
  long check_every = 1;
  /// The domain every particle must stay in, and the margin beyond it (e.g. the kernel's
  /// support); unbounded by default.
  Vec<Dim, T> lo = Vec<Dim, T>::Constant(-std::numeric_limits<T>::infinity());
  Vec<Dim, T> hi = Vec<Dim, T>::Constant(std::numeric_limits<T>::infinity());
  T margin = T(0);
};

/// What run() did.
struct RunSummary {
  long steps = 0;        ///< steps taken
  double dt = 0;         ///< the step used [s] (equal steps that end on end_time)
  double stable_dt = 0;  ///< the stability limit at the start [s]
  std::string binding;   ///< what set that limit (TimeStepChoice::binding)
};

/// An observer that does nothing.
struct NoObserver {
  template <class M>
  void operator()(const M&, long) const {}
};

/// Steps `m` from m.time to end_time with `step` (a SteppingPolicyWith), calling
/// observe(m, steps_done) after every step. Throws std::invalid_argument when end_time is not
/// after m.time or the fixed step is past the stability limit (naming both and what sets the
/// limit), BlowUpError when a check fails; whatever the policy or the observer throws passes
/// through.
template <class Step, class M, class Observer = NoObserver>
RunSummary run(Step& step, M& m, double end_time, Observer&& observe = {},
               const RunOptions<M::dim, typename M::scalar_type>& opt = {}) {
  const double t0 = double(m.time);
  if (!(end_time > t0) || !std::isfinite(end_time)) {
    std::ostringstream msg;
    msg << "run: end_time = " << end_time << " s is not after the mixture's time " << t0 << " s";
    throw std::invalid_argument(msg.str());
  }
  const TimeStepChoice limit = step.time_step(m);
  double dt = limit.dt;
  if (opt.dt > 0) {
    if (!(opt.dt <= limit.dt)) {
      std::ostringstream msg;
      msg.precision(6);
      msg << "run: the time step " << opt.dt << " s is past the stability limit " << limit.dt << " s (set by the "
          << limit.binding << ")";
      throw std::invalid_argument(msg.str());
    }
    dt = opt.dt;
  }
  // Whole, equal steps: the last one is not cut short (a plate's contact takes up the
  // penetration of the step before within the step it is given, so a short step kicks it).
  const double span = end_time - t0;
  const long n = std::max(1L, long(std::ceil(span / dt * (1.0 - 1e-12))));
  const double h = span / double(n);
  HealthCriteria<M::dim, typename M::scalar_type> health;
  health.lo = opt.lo;
  health.hi = opt.hi;
  health.margin = opt.margin;
  health.initial_dt = h;
  health.min_dt_fraction = opt.min_dt_fraction;
  for (long k = 1; k <= n; ++k) {
    step.step(m, typename M::scalar_type(h));
    if (opt.check_every > 0 && (k % opt.check_every == 0 || k == n)) {
      require_healthy(m, health, k, step.time_step(m).dt);
    }
    observe(m, k);
  }
  return {n, h, limit.dt, limit.binding};
}

}  // namespace sphmix
