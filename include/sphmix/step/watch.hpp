#pragma once
/// \file
/// Checks that a loaded run makes sense while it runs, beyond the blow-up checks of
/// step/health.hpp (non-finite fields, particles outside the domain, a collapsing time step):
/// the symptoms of a run that goes wrong slowly and would otherwise end with exit 0 and wrong
/// numbers.
///   - departure: once the loading plate has reached its target, its stress leaves the target
///     by more than a fraction of the load, for longer than a hold time;
///   - heave: once the plate has reached its target, the layer under a compressive load rises
///     above its initial top by more than a tolerance;
///   - energy: the mixture's stored energy (analysis/energy.hpp) grows beyond the work done on
///     it through the plate, by more than a tolerance: drag, artificial viscosity and the
///     water that leaves only take energy out, so the scheme itself is feeding it.
/// RunWatch is a state machine over the numbers the caller passes in (it knows no mixture),
/// so that any run, with any boundary, can use it; check() returns the first problem found.
#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

namespace sphmix {

/// Tolerances of RunWatch. Lengths in m, stresses in Pa, energies in J (J/m in 2-D).
struct WatchCriteria {
  /// The plate counts as risen once |stress − target| ≤ rise_fraction × load.
  double rise_fraction = 0.01;
  /// Departure: |stress − target| > departure_fraction × load for longer than hold_time.
  double departure_fraction = 0.25;
  double hold_time = 0;
  /// Heave: settlement < −heave_tolerance once risen.
  double heave_tolerance = 0;
  /// The loaded area [m², or m in 2-D]: the target's work is target × area × settlement.
  double area = 0;
  /// Energy: once risen, E − E_rise − W > energy_fraction × (|W| + energy_scale), W the work
  /// the target stress does over the settlement since the rise, energy_scale a typical work of
  /// the load (e.g. load × area × undrained settlement).
  double energy_fraction = 0.25;
  double energy_scale = 0;
};

/// What a loaded run is watched for; see the file comment. The energy balance starts once the
/// plate has risen, against the work of its target: while a servo finds its load, the stress it
/// measures swings through the contact's impulses and is no measure of the work it does, and
/// once risen a plate that no longer holds its target is caught by the departure check.
class RunWatch {
 public:
  /// What the watch has seen so far (for checkpoints).
  struct State {
    bool risen = false;                 ///< the plate has reached its target
    double departed_since = -1;         ///< start of the current departure, or −1
    double rise_energy = std::nan("");  ///< stored energy at the first check with one after the rise
    double work = 0;                    ///< the target's work since then
    double last_target = 0;
    double last_settlement = 0;
  };

  explicit RunWatch(WatchCriteria c) : c_(c) {}

  [[nodiscard]] const State& state() const { return st_; }
  void set_state(const State& st) { st_ = st; }

  /// Checks the state at time t: plate stress and its current target, the full load (the
  /// target's final value, > 0), settlement (positive downwards) and, when known, the stored
  /// energy (at least now and then). Returns a message naming the problem, or nothing.
  std::optional<std::string> check(double t, double stress, double target, double load, double settlement,
                                   std::optional<double> energy = std::nullopt) {
    if (!(load > 0)) return std::nullopt;
    const double off = std::abs(stress - target);
    std::ostringstream msg;
    msg.precision(6);
    if (!st_.risen) {
      if (off > c_.rise_fraction * load) return std::nullopt;
      st_.risen = true;
      st_.last_target = target;
      st_.last_settlement = settlement;
    }
    if (off > c_.departure_fraction * load) {
      if (st_.departed_since < 0) st_.departed_since = t;
      if (t - st_.departed_since > c_.hold_time) {
        msg << "at t = " << t << " s the plate stress " << stress << " Pa has been off its target " << target
            << " Pa by more than " << 100 * c_.departure_fraction << " % of the load (" << load << " Pa) since t = "
            << st_.departed_since << " s, after it had reached the target: the plate no longer holds the load";
        return msg.str();
      }
    } else {
      st_.departed_since = -1;
    }
    if (settlement < -c_.heave_tolerance) {
      msg << "at t = " << t << " s the layer heaves under a compressive load: settlement " << settlement
          << " m (upwards beyond " << c_.heave_tolerance << " m)";
      return msg.str();
    }
    st_.work += 0.5 * (target + st_.last_target) * c_.area * (settlement - st_.last_settlement);
    st_.last_target = target;
    st_.last_settlement = settlement;
    if (energy) {
      if (std::isnan(st_.rise_energy)) {
        st_.rise_energy = *energy;
        st_.work = 0;
      }
      const double gain = *energy - st_.rise_energy;
      const double allowed = st_.work + c_.energy_fraction * (std::abs(st_.work) + c_.energy_scale);
      if (gain > allowed) {
        msg << "at t = " << t << " s the mixture's stored energy has grown by " << gain
            << " J/m since the plate reached its target, more than the work of the load (" << st_.work
            << " J/m) plus " << 100 * c_.energy_fraction << " % of its magnitude + " << c_.energy_scale
            << " J/m: the scheme is feeding energy into the mixture";
        return msg.str();
      }
    }
    return std::nullopt;
  }

  [[nodiscard]] bool risen() const { return st_.risen; }

 private:
  WatchCriteria c_;
  State st_;
};

}  // namespace sphmix
