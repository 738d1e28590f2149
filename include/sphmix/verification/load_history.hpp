#pragma once
/// \file
/// LoadHistory: a recorded load σ(t) as samples, piecewise linear between them, with jumps;
/// the form the 1-D consolidation reference (biot1d.hpp) integrates exactly by Duhamel
/// superposition, and what the consolidation example records of its plate stress (and keeps
/// in its checkpoints).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix::verification {

namespace detail {

inline void require(bool ok, const std::string& what) {
  if (!ok) {
    throw std::invalid_argument("sphmix::verification: " + what);
  }
}

inline std::string number(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

}  // namespace detail

/// A recorded load history σ(t): the applied total vertical stress at the top [Pa], compression
/// positive, as (time [s], stress [Pa]) samples in non-decreasing time.
///
/// Interpretation (the functional form Biot1D integrates exactly):
/// - σ = 0 before the first sample; at the first sample it jumps to that sample's stress (a step
///   load if non-zero). To ramp up from zero at t = 0, record (0, 0) first.
/// - σ is linear between consecutive samples.
/// - Two samples at the same time are a jump (σ is right-continuous: at that instant it takes
///   the later sample's value).
/// - σ stays at the last sample's stress after the last sample.
class LoadHistory {
 public:
  struct Sample {
    double time;    ///< [s]
    double stress;  ///< applied total stress, compression positive [Pa]
  };

  LoadHistory() = default;

  /// From samples in non-decreasing time; throws std::invalid_argument otherwise.
  explicit LoadHistory(std::span<const Sample> samples) {
    samples_.reserve(samples.size());
    for (const Sample& s : samples) {
      add(s.time, s.stress);
    }
  }

  /// A step to `stress` [Pa] at `time` [s].
  [[nodiscard]] static LoadHistory step(double stress, double time = 0.0) {
    LoadHistory h;
    h.add(time, stress);
    return h;
  }

  /// A linear ramp from 0 at `start` to `stress` at `start + duration`, then constant.
  [[nodiscard]] static LoadHistory ramp(double stress, double duration, double start = 0.0) {
    detail::require(duration > 0.0, "LoadHistory::ramp: duration must be > 0, got " + detail::number(duration));
    LoadHistory h;
    h.add(start, 0.0);
    h.add(start + duration, stress);
    return h;
  }

  /// Appends a sample. `time` must be finite and not earlier than the last sample's; equal
  /// times record a jump.
  void add(double time, double stress) {
    // The messages are built only on failure: a run adds a sample every step, and formatting
    // four numbers each time cost more than the rest of add.
    if (!(std::isfinite(time) && std::isfinite(stress))) {
      detail::require(false, "LoadHistory::add: time and stress must be finite, got (" + detail::number(time) + ", " +
                                 detail::number(stress) + ")");
    }
    if (!(samples_.empty() || time >= samples_.back().time)) {
      detail::require(false, "LoadHistory::add: time " + detail::number(time) + " is earlier than the last sample's " +
                                 detail::number(samples_.back().time));
    }
    samples_.push_back({time, stress});
  }

  [[nodiscard]] std::span<const Sample> samples() const { return samples_; }
  [[nodiscard]] std::size_t size() const { return samples_.size(); }
  [[nodiscard]] bool empty() const { return samples_.empty(); }
  void reserve(std::size_t n) { samples_.reserve(n); }
  void clear() { samples_.clear(); }

  /// σ(t) [Pa] under the interpretation above (right-continuous at jumps).
  [[nodiscard]] double stress(double t) const {
    if (samples_.empty() || !(t >= samples_.front().time)) {
      return 0.0;
    }
    // First sample strictly later than t: everything before it has time ≤ t.
    const auto later =
        std::upper_bound(samples_.begin(), samples_.end(), t, [](double x, const Sample& s) { return x < s.time; });
    if (later == samples_.end()) {
      return samples_.back().stress;
    }
    const Sample& b = *later;
    const Sample& a = *(later - 1);  // a.time ≤ t < b.time, so the segment is not degenerate
    return a.stress + (b.stress - a.stress) * ((t - a.time) / (b.time - a.time));
  }

  /// A subset of the samples whose piecewise-linear interpolant is within `tolerance` [Pa] of
  /// this one at every time (first, last and jump samples are always kept).
  ///
  /// Greedy in one pass, O(size): from each kept sample, the longest run of samples is skipped
  /// whose chord stays within the tolerance of every skipped sample, tracking the admissible
  /// chord slopes as an interval. Both histories are linear between their samples, so checking
  /// at the samples bounds the difference everywhere. A measured plate stress is smooth apart
  /// from servo noise, so this removes most of a long record.
  ///
  /// Effect on the Duhamel response (maximum principle for q = p − Bσ, which diffuses with
  /// boundary value −Bσ at the top and zero initial value): |Δp| ≤ 2 B tolerance, and
  /// |Δs| ≤ (H/M) tolerance, since the mean strain is (σ − p̄)/M.
  [[nodiscard]] LoadHistory compressed(double tolerance) const {
    detail::require(tolerance >= 0.0 && std::isfinite(tolerance),
                    "LoadHistory::compressed: tolerance must be finite and >= 0, got " + detail::number(tolerance));
    const std::size_t n = samples_.size();
    if (n <= 2) {
      return *this;
    }
    LoadHistory out;
    out.samples_.push_back(samples_[0]);
    std::size_t a = 0;  // last kept sample (the chord's anchor)
    std::size_t i = 1;  // first sample not yet decided
    while (i < n) {
      const Sample& anchor = samples_[a];
      if (samples_[i].time == anchor.time) {
        // A jump at the anchor: both sides of it must be kept.
        out.samples_.push_back(samples_[i]);
        a = i++;
        continue;
      }
      double lo = -std::numeric_limits<double>::infinity();
      double hi = std::numeric_limits<double>::infinity();
      std::size_t best = i;
      for (std::size_t k = i; k < n; ++k) {
        if (k > i && samples_[k].time == samples_[k - 1].time) {
          break;  // sample k − 1 starts a jump, so no chord may pass over it
        }
        const double dt = samples_[k].time - anchor.time;
        const double slope = (samples_[k].stress - anchor.stress) / dt;
        if (slope >= lo && slope <= hi) {
          best = k;  // the chord anchor → k is within tolerance of samples a+1 … k−1
        }
        lo = std::max(lo, (samples_[k].stress - tolerance - anchor.stress) / dt);
        hi = std::min(hi, (samples_[k].stress + tolerance - anchor.stress) / dt);
        if (lo > hi) {
          break;  // no chord from the anchor can pass within tolerance of all of a+1 … k
        }
      }
      out.samples_.push_back(samples_[best]);
      a = best;
      i = best + 1;
    }
    return out;
  }

 private:
  std::vector<Sample> samples_;
};

}  // namespace sphmix::verification
